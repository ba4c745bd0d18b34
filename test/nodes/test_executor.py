"""The executor sweep takes messages left in subscription queues, over real DDS."""
import time
import uuid

import pytest
from rclpy.executors import SingleThreadedExecutor
from rclpy.node import Node
from rclpy.subscription import Subscription
from std_msgs.msg import String

from soilcomp_ros.nodes.executor import make_executor, spin_once, take_left_behind

RELIABLE_DEPTH = 10


@pytest.fixture
def pair(ros):
    """Yield a publishing node, a subscribing node and a topic of their own."""
    topic = f"/test/sweep_{uuid.uuid4().hex[:8]}"
    talker = Node(f"talker_{uuid.uuid4().hex[:8]}")
    listener = Node(f"listener_{uuid.uuid4().hex[:8]}")
    yield talker, listener, topic
    talker.destroy_node()
    listener.destroy_node()


def _queue(talker, sub, topic, texts):
    """Publish ``texts`` once ``sub`` is matched; wait until DDS delivered them (no spin)."""
    pub = talker.create_publisher(String, topic, RELIABLE_DEPTH)
    deadline = time.monotonic() + 10.0
    while not (pub.get_subscription_count() and sub.get_publisher_count()):
        assert time.monotonic() < deadline, "publisher and subscription never matched"
        time.sleep(0.02)
    for text in texts:
        pub.publish(String(data=text))
    time.sleep(0.5)


def test_take_left_behind_runs_every_queued_message_through_its_callback(pair):
    talker, listener, topic = pair
    plain, with_info, raw = [], [], []
    subs = [listener.create_subscription(String, topic, lambda m: plain.append(m.data),
                                         RELIABLE_DEPTH),
            listener.create_subscription(String, topic, lambda m, info: with_info.append(
                (m.data, info["source_timestamp"])), RELIABLE_DEPTH),
            listener.create_subscription(String, topic, raw.append, RELIABLE_DEPTH, raw=True)]
    _queue(talker, subs[0], topic, ["a", "b", "c"])
    assert take_left_behind(listener) == 9
    assert plain == ["a", "b", "c"]
    assert [text for text, _ in with_info] == ["a", "b", "c"]
    assert all(stamp > 0 for _, stamp in with_info)
    assert len(raw) == 3 and all(isinstance(data, bytes) for data in raw) and b"b" in raw[1]
    assert take_left_behind(listener) == 0, "a message must be taken once"


def test_spin_once_sweeps_after_an_idle_wait_of_the_events_executor_only(pair):
    talker, listener, topic = pair
    got = []
    sub = listener.create_subscription(String, topic, lambda m: got.append(m.data),
                                       RELIABLE_DEPTH)
    _queue(talker, sub, topic, ["x", "y"])
    # the listener is not on the executor: its messages stay queued like missed ones
    waits = SingleThreadedExecutor()
    waits.add_node(talker)
    assert spin_once(waits, listener, 0.05) == 0 and got == []
    waits.shutdown()
    events = make_executor()
    if isinstance(events, SingleThreadedExecutor):
        pytest.skip("this rclpy has no EventsExecutor")
    events.add_node(talker)
    taken = 0
    deadline = time.monotonic() + 5.0
    while not taken and time.monotonic() < deadline:   # the first spins may have work to do
        taken = spin_once(events, listener, 0.05)
    events.shutdown()
    assert taken == 2 and got == ["x", "y"]


def test_a_callback_longer_than_the_timeout_is_no_idle_spin(pair):
    talker, listener, topic = pair
    got = []

    def slow(msg):
        got.append(msg.data)
        time.sleep(0.15)

    sub = listener.create_subscription(String, topic, slow, RELIABLE_DEPTH)
    with_info = listener.create_subscription(String, topic + "_quiet", lambda m, info: None,
                                             RELIABLE_DEPTH)
    events = make_executor()
    if isinstance(events, SingleThreadedExecutor):
        pytest.skip("this rclpy has no EventsExecutor")
    events.add_node(listener)
    spin_once(events, listener, 0.05)                    # wraps the callbacks to count them
    _queue(talker, sub, topic, ["a", "b"])
    swept = [spin_once(events, listener, 0.1) for _ in range(8)]
    events.shutdown()
    assert got == ["a", "b"] and swept == [0] * 8, "the executor's own queue, in order"
    # counting keeps what rclpy reads from a callback's signature
    assert with_info.callback.counter is not None
    assert with_info._callback_type is Subscription.CallbackType.WithMessageInfo
