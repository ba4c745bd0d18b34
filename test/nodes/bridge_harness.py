"""Test harness for the sensor bridges: the bridge and a probe node in one executor, real DDS.

python-can's virtual bus only connects Bus objects of one process, so the bridge runs in the
test process; a second node (the probe) receives its topics and /diagnostics over DDS.
"""

import time
import uuid

import can
import pytest
from diagnostic_msgs.msg import DiagnosticArray
from rclpy.executors import SingleThreadedExecutor
from rclpy.lifecycle import TransitionCallbackReturn
from rclpy.node import Node
from rclpy.parameter import Parameter

from soilcomp_ros.protocols.dbc import encode_frame, load_dbc

SENSORS_DB = load_dbc("soilcomp_sensors")
SUCCESS = TransitionCallbackReturn.SUCCESS


class Probe:
    """A receiving node sharing one executor with the bridge under test."""

    def __init__(self):
        self.node = Node(f"bridge_probe_{uuid.uuid4().hex[:8]}")
        self.executor = SingleThreadedExecutor()
        self.executor.add_node(self.node)
        self.statuses = []
        self.node.create_subscription(DiagnosticArray, "/diagnostics",
                                      lambda m: self.statuses.extend(m.status), 100)
        self.bridges = []

    def build(self, bridge_class, **params):
        """Build an unconfigured bridge with parameter overrides and add it to the executor."""
        overrides = [Parameter(k, value=v) for k, v in params.items()]
        bridge = bridge_class(parameter_overrides=overrides)
        self.bridges.append(bridge)
        self.executor.add_node(bridge)
        return bridge

    def start(self, bridge_class, **params):
        """Build a bridge, configure and activate it (its trigger methods)."""
        return self.activate(self.build(bridge_class, **params))

    @staticmethod
    def activate(bridge):
        """Configure and activate ``bridge``; return it."""
        assert bridge.trigger_configure() == SUCCESS
        assert bridge.trigger_activate() == SUCCESS
        return bridge

    def listen(self, msg_type, topic):
        """Subscribe to ``topic``; wait until the bridge's publisher is matched."""
        received = []
        sub = self.node.create_subscription(msg_type, topic, received.append, 100)
        assert self.spin_until(lambda: sub.get_publisher_count() > 0, 10.0), topic
        return received

    def spin_until(self, condition, timeout_s=5.0) -> bool:
        """Spin the executor until ``condition()`` holds or ``timeout_s`` passes."""
        deadline = time.monotonic() + timeout_s
        while not condition():
            if time.monotonic() > deadline:
                return False
            self.executor.spin_once(timeout_sec=0.02)
        return True

    def spin_for(self, seconds):
        """Spin the executor for ``seconds``."""
        self.spin_until(lambda: False, seconds)

    def checks(self, bridge, check):
        """All statuses received for ``<bridge>: <check>``: list of (level, message, values)."""
        name = f"{bridge.get_name()}: {check}"
        return [(int.from_bytes(s.level, "little"), s.message,
                 {kv.key: kv.value for kv in s.values}, s.hardware_id)
                for s in self.statuses if s.name == name]

    def has_check(self, bridge, check, level, contains=""):
        """Return whether a status of ``check`` at ``level`` containing ``contains`` arrived."""
        return any(c[0] == level and contains in c[1] for c in self.checks(bridge, check))

    def feed_until(self, feed, condition, period_s=0.05, timeout_s=5.0):
        """Call ``feed()`` every ``period_s`` while spinning, until ``condition()`` holds."""
        deadline = time.monotonic() + timeout_s
        while not condition():
            assert time.monotonic() < deadline, "condition not reached while feeding"
            feed()
            self.spin_for(period_s)

    def wait_check(self, bridge, check, level, contains="", timeout_s=5.0):
        """Wait for a status of ``check`` at ``level`` whose message contains ``contains``."""
        def seen():
            return self.has_check(bridge, check, level, contains)
        assert self.spin_until(seen, timeout_s), (
            f"no {check} status at level {level} containing {contains!r}; got "
            f"{self.checks(bridge, check)}")
        return next(c for c in reversed(self.checks(bridge, check))
                    if c[0] == level and contains in c[1])

    def wait_value(self, bridge, check, key, value, timeout_s=5.0):
        """Wait for a status of ``check`` whose value ``key`` is ``value`` (a string)."""
        def seen():
            return any(c[2].get(key) == value for c in self.checks(bridge, check))
        assert self.spin_until(seen, timeout_s), (
            f"no {check} status with {key}={value!r}; got {self.checks(bridge, check)}")

    def close(self):
        """Destroy the bridges (stopping their readers) and the probe."""
        for bridge in self.bridges:
            self.executor.remove_node(bridge)
            bridge.destroy_node()
        self.bridges.clear()
        self.executor.shutdown()
        self.node.destroy_node()


@pytest.fixture
def probe(ros):
    """Give each test a fresh probe; its bridges are destroyed afterwards."""
    p = Probe()
    yield p
    p.close()


@pytest.fixture
def can_bus():
    """(sender Bus, channel name) of a private python-can virtual channel."""
    channel = f"bridge-{uuid.uuid4().hex}"
    bus = can.Bus(interface="virtual", channel=channel)
    yield bus, channel
    bus.shutdown()


def send(bus, frame_id, data):
    """Send one frame on a python-can bus."""
    bus.send(can.Message(arbitration_id=frame_id, data=data, is_extended_id=False))


def sensors_frame(message_name, **signals):
    """(frame id, payload) of a soilcomp_sensors.dbc message with its XOR checksum."""
    return encode_frame(SENSORS_DB, message_name, signals)


def assert_no_transmit(channel, run):
    """Run ``run(sender)`` beside a listening bus: every frame on the bus is the sender's.

    A bridge that transmitted anything (a request, an acknowledgement) would put a frame on
    the channel that the listener receives and the sender did not send.
    """
    sender = can.Bus(interface="virtual", channel=channel)
    listener = can.Bus(interface="virtual", channel=channel)
    sent = []
    original = sender.send

    def send_and_note(message, timeout=None):
        sent.append((message.arbitration_id, bytes(message.data)))
        original(message, timeout)

    sender.send = send_and_note
    try:
        run(sender)
        seen = []
        while (message := listener.recv(timeout=0.2)) is not None:
            seen.append((message.arbitration_id, bytes(message.data)))
    finally:
        sender.shutdown()
        listener.shutdown()
    assert sent, "the test sent no frame"
    assert seen == sent, "a frame on the bus that the test did not send"
