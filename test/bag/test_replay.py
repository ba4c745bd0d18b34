"""Every bundled bag through the live graph: nodes in their own processes, over DDS.

Each test replays a bag as fast as possible without loss (``soilcomp replay --fast``), then
checks the verdict against the scenario's expected risk, the agreement of predicted with
measured gauge stress, that no message was lost, and that the recording reads back.

Gauge agreement threshold: seed 000 Tables 2-4 report r = 0.71-0.87 for its validated model
against field gauges. The synthesized gauges carry documented field errors (bags/README.md:
another concentration factor and soil stiffness, cell action factors 1.1-1.3, placement errors,
load fluctuation, lag, noise); offline their r is 0.69-0.99. Each bag's mean r must reach
0.7, the lowest r seed 000 accepts for its own model, and no gauge may fall below 0.6: a
prediction that has lost the passes (wrong position, wrong gear, wrong load) falls far below
either.
"""
from pathlib import Path

import numpy as np
import pytest
import yaml
from rosbags.highlevel import AnyReader

from soilcomp_ros.bag.analysis import from_recorded, offline, summarize
from soilcomp_ros.bag.replay import lost_messages, output_counts, replay

BAGS = Path(__file__).resolve().parents[2] / "bags"
NAMES = sorted(p.name for p in BAGS.iterdir() if (p / "scenario.yaml").exists())
LEVELS = {"no_risk": 0, "risk": 1, "high_risk": 2}
MIN_GAUGE_R, MIN_MEAN_R = 0.6, 0.7


def test_the_bundled_scenarios_are_all_there():
    assert NAMES == ["seed000_3kmh", "seed000_6kmh", "seed000_9kmh", "seed000_accel",
                     "seed000_lateral", "seed000_overload", "t170_0kN", "t170_80kN"]


@pytest.mark.parametrize("name", NAMES)
def test_bag_through_the_live_graph(ros, name, tmp_path):
    bag = BAGS / name
    scenario = yaml.safe_load((bag / "scenario.yaml").read_text())
    result = replay(bag, tmp_path, fast=True, progress=False)

    with AnyReader([bag]) as reader:
        in_bag = {c.topic: c.msgcount for c in reader.connections}
    assert result.played == in_bag, "the player must publish every message of the bag"

    expected = output_counts(offline(bag))
    assert expected["/soilcomp/risk"] > 0
    assert lost_messages(result, expected) == {}

    run = from_recorded([result.recording, bag])
    summary = summarize(run)
    assert summary.worst_level["overall"] == LEVELS[scenario["expected_risk"]], \
        summary.worst_level
    r = {g: a.r for g, a in summary.gauges.items()}
    assert len(r) == len(scenario["truth"]["gauges"]), "every gauge must be compared"
    assert min(r.values()) >= MIN_GAUGE_R, r
    assert np.mean(list(r.values())) >= MIN_MEAN_R, r

    with AnyReader([result.recording]) as reader:    # the recording reads back as recorded
        recorded = {c.topic: c.msgcount for c in reader.connections}
        assert sum(1 for _ in reader.messages()) == sum(recorded.values())
    assert {t: n for t, n in recorded.items() if n} == \
        {t: n for t, n in result.recorded.items() if n}


def test_default_bag_with_its_recorded_timing_loses_nothing(ros, tmp_path):
    """Timed playback (twice real time) into the live QoS: sensor-data, best effort."""
    bag = BAGS / "seed000_6kmh"
    result = replay(bag, tmp_path, rate=2.0, progress=False)
    assert 14.0 < result.play_wall_s < 30.0, "timed playback at rate 2 takes about 14.4 s"
    assert lost_messages(result, output_counts(offline(bag))) == {}


def test_the_graph_s_last_output_is_timed_at_its_arrival_not_at_the_drain(ros):
    # the replay's node is not spun while the bag plays: a risk that came during playback is
    # timed by its DDS reception, so the replay factor does not count the wait for the drain
    import time

    from rclpy.node import Node

    from soilcomp_ros.bag.replay import _drain, _OutputTimes
    from soilcomp_ros.msg import CompactionRisk

    node, comparator = Node("drain_test"), Node("drain_test_comparator")
    try:
        outputs = _OutputTimes(node)
        publisher = comparator.create_publisher(CompactionRisk, "/soilcomp/risk", 10)
        deadline = time.monotonic() + 10.0
        while not (outputs.matched() and publisher.get_subscription_count()):
            assert time.monotonic() < deadline, "the risk subscription never matched"
            time.sleep(0.02)
        time.sleep(0.2)
        sent_s = time.monotonic()
        publisher.publish(CompactionRisk())
        time.sleep(0.5)                                   # playback goes on, nothing spins
        last_s = _drain(node, [], [], outputs, quiet_s=0.3)
    finally:
        comparator.destroy_node()
        node.destroy_node()
    assert sent_s <= last_s < sent_s + 0.1


def test_playback_waits_for_the_recorder_not_for_the_replay_s_own_subscription(ros, tmp_path):
    # the replay's node subscribes to the risk itself (to time it); that must not pass for
    # the recorder's subscription, nor may the recorder start without an output whose
    # publisher shows late: a short fast bag would play out before it is recorded
    import time

    from diagnostic_msgs.msg import DiagnosticArray
    from geometry_msgs.msg import TwistStamped
    from rclpy.executors import SingleThreadedExecutor
    from rclpy.node import Node
    from sensor_msgs.msg import Imu

    from soilcomp_ros.bag.recorder import NODE_NAME, Recorder
    from soilcomp_ros.bag.replay import (
        RECORDED_TOPICS,
        _OutputTimes,
        graph_ready,
        graph_subscribers,
    )
    from soilcomp_ros.msg import (
        CompactionRisk,
        ContactPatches,
        EarthPressure,
        StressProfiles,
        VehicleLoads,
    )

    types = {**dict(zip(RECORDED_TOPICS, (VehicleLoads, ContactPatches, StressProfiles,
                                          CompactionRisk, EarthPressure, DiagnosticArray),
                        strict=True)),
             "/vehicle/imu": Imu, "/vehicle/ground_speed": TwistStamped,
             "/soil/earth_pressure": EarthPressure}
    subscribers = graph_subscribers(gauges=False)
    node, graph, recorder_node = Node("soilcomp_replay"), Node("graph"), Node(NODE_NAME)
    executor = SingleThreadedExecutor()

    def ready():
        return graph_ready(node, subscribers, graph_nodes=1)

    try:
        outputs = _OutputTimes(node)
        for topic, n in subscribers.items():
            for _ in range(n):
                graph.create_subscription(types[topic], topic, lambda _: None, 10)
        late = "/soilcomp/stress_profiles"
        for topic in RECORDED_TOPICS:
            if topic != late:
                graph.create_publisher(types[topic], topic, 10)
        deadline = time.monotonic() + 10.0
        while not outputs.matched() or not node.count_subscribers(late):
            assert time.monotonic() < deadline, "the graph's endpoints never showed"
            time.sleep(0.02)
        time.sleep(0.3)
        assert not ready(), "ready without a recorder"

        recorder = Recorder(recorder_node, tmp_path / "recording", list(RECORDED_TOPICS))
        executor.add_node(recorder_node)
        while len(recorder.topics) < len(RECORDED_TOPICS) - 1:
            assert time.monotonic() < deadline, "the recorder never subscribed"
            executor.spin_once(timeout_sec=0.05)
        assert not ready(), "ready while an output has no publisher yet"

        graph.create_publisher(types[late], late, 10)
        while not ready():
            assert time.monotonic() < deadline, "the recorder's subscription never showed"
            executor.spin_once(timeout_sec=0.05)
        assert recorder.topics == sorted(RECORDED_TOPICS)
        recorder.close()
    finally:
        executor.shutdown()
        for each in (recorder_node, graph, node):
            each.destroy_node()


def test_a_scenario_without_gauges_replays_without_gauge_predictions(ros, tmp_path):
    # the comparator then subscribes to neither gauges nor speed: the replay must not wait
    import shutil

    bag = tmp_path / "no_gauges"
    shutil.copytree(BAGS / "seed000_9kmh", bag)
    scenario = yaml.safe_load((bag / "scenario.yaml").read_text())
    scenario["gauge_layout"] = ""
    (bag / "scenario.yaml").write_text(yaml.safe_dump(scenario))
    result = replay(bag, tmp_path / "out", fast=True, progress=False)
    expected = output_counts(offline(bag))
    assert expected["/soilcomp/gauge_prediction"] == 0 and expected["/soilcomp/risk"] > 0
    assert lost_messages(result, expected) == {}
