"""Every bundled bag through the live graph: nodes in their own processes, over DDS.

Each test replays a bag as fast as possible without loss (``soilcomp replay --fast``), then
checks the verdict against the scenario's expected risk, the agreement of predicted with
measured gauge stress, that no message was lost, and that the recording reads back. A bag
replayed for several tests is replayed once (``fast_replay``).

Gauge agreement threshold: seed 000 Tables 2-4 report r = 0.71-0.87 for its validated model
against field gauges. The synthesized gauges carry documented field errors (bags/README.md:
another concentration factor and soil stiffness, cell action factors 1.1-1.3, placement errors,
load fluctuation, lag, noise); offline their r is 0.69-0.99. Each bag's mean r must reach
0.7, the lowest r seed 000 accepts for its own model, and no gauge may fall below 0.6: a
prediction that has lost the passes (wrong position, wrong gear, wrong load) falls far below
either.
"""
import math
import os
import shutil
import signal
import subprocess
import time
from contextlib import closing
from pathlib import Path

import numpy as np
import pytest
import yaml
from rosbags.highlevel import AnyReader

from soilcomp_ros.bag.offline import monitor_params, offline
from soilcomp_ros.bag.recorded import from_recorded
from soilcomp_ros.bag.replay import (
    DIAGNOSTICS,
    FINAL_DIAGNOSTICS_S,
    OUTPUT_TOPICS,
    GraphFailed,
    graph_ready,
    graph_topology,
    replay,
    replay_bag,
    replayed_run,
)
from soilcomp_ros.bag.summary import summarize
from soilcomp_ros.graph import executable_path, load_graph, start_process

from .recordings import check_recording

BAGS = Path(__file__).resolve().parents[2] / "bags"
NS = 1_000_000_000
NAMES = sorted(p.name for p in BAGS.iterdir() if (p / "scenario.yaml").exists())
LIVE = [n for n in NAMES if n != "field_day"]
"""Bags replayed through the live graph here; the field day (210 s) is mapped offline in
test/mapping and replayed live by the soak bench."""
LEVELS = {"no_risk": 0, "risk": 1, "high_risk": 2}
MIN_GAUGE_R, MIN_MEAN_R = 0.6, 0.7


MIN_GAUGE_R_OF = {"seed000_liftoff": 0.5}
"""Bags whose gauges may correlate less: the 65 kN rear tires of the lift-off run are beyond
Keller's fitted pressure ratio (extrapolated), with the draught's wander lifting the front."""


@pytest.fixture(scope="module")
def fast_replay(ros, tmp_path_factory):
    """Return replay_bag(bag, fast=True) of a bundled bag, replayed once for all its tests."""
    done = {}

    def replayed(name: str):
        if name not in done:
            done[name] = replay_bag(BAGS / name, tmp_path_factory.mktemp(name), fast=True,
                                    progress=False)
        return done[name]
    return replayed


def test_the_bundled_scenarios_are_all_there():
    assert NAMES == ["field_day", "seed000_3kmh", "seed000_6kmh", "seed000_9kmh", "seed000_accel",
                     "seed000_faults", "seed000_lateral", "seed000_liftoff", "seed000_overload",
                     "t170_0kN", "t170_80kN"]


@pytest.mark.parametrize("name", LIVE)
def test_bag_through_the_live_graph(fast_replay, name):
    bag = BAGS / name
    scenario = yaml.safe_load((bag / "scenario.yaml").read_text())
    result, reference, _ = fast_replay(name)

    with AnyReader([bag]) as reader:
        in_bag = {c.topic: c.msgcount for c in reader.connections}
    assert result.played == in_bag, "the player must publish every message of the bag"
    assert result.expected == reference.output_counts() and result.expected["soilcomp/risk"]
    assert result.lost == {}

    run = replayed_run(result, bag, reference)
    summary = summarize(run)
    assert summary.worst_level["overall"] == LEVELS[scenario["expected_risk"]], \
        summary.worst_level
    dead = {f[2] for f in scenario["truth"].get("faults", []) if f[0] == "gauge_dies"}
    r = {g: a.r for g, a in summary.gauges.items() if g not in dead}
    assert len(r) + len(dead) == len(scenario["truth"]["gauges"]), "every gauge compared"
    assert min(r.values()) >= MIN_GAUGE_R_OF.get(name, MIN_GAUGE_R), r
    assert np.mean(list(r.values())) >= MIN_MEAN_R, r
    # the replay says what the offline analysis says, warnings and gaps included
    offline_summary = summarize(reference)
    assert summary.warnings == offline_summary.warnings
    assert summary.gaps == offline_summary.gaps
    assert bool(summary.gaps) == (name == "seed000_faults")
    for name_, seconds in summary.time_at_level_s.items():
        np.testing.assert_allclose(seconds, offline_summary.time_at_level_s[name_])
    assert summary.worst_depth_m == offline_summary.worst_depth_m    # as each verdict named it
    crawler = name.startswith("t170")           # the gears' kind, from their contact patches
    for source in (run, reference):
        assert source.info.get("tracks", ()) == (run.gear_names if crawler else ())
        assert source.info.get("tires", ()) == (() if crawler else run.gear_names)
    assert all(math.isfinite(d) for d in summary.worst_depth_m.values())
    # with GNSS, the map node's field map is the offline run's (no warning says otherwise)
    assert (run.field_map is None) == ("/vehicle/fix" not in in_bag)
    assert summary.field_map == offline_summary.field_map

    recorded = check_replay_recording(result, bag).counts
    with AnyReader([result.recording]) as reader:
        grids = [reader.deserialize(raw, c.msgtype) for c, _, raw in reader.messages(
            [c for c in reader.connections if c.topic == "/soilcomp/risk_map"])]
    assert bool(grids) == (run.field_map is not None)      # the map node's OccupancyGrid
    for grid in grids:
        assert grid.info.resolution == pytest.approx(0.5) and grid.header.frame_id == "map"
        assert set(np.unique(grid.data).tolist()) <= {-1, 0, 50, 100}
    assert recorded.get("/soilcomp/advice", 0) > 0      # the advisor advised, at its own rate
    assert {t.lstrip("/") if t != DIAGNOSTICS else t: n for t, n in recorded.items() if n} == \
        {t: n for t, n in result.recorded.items() if n}


def check_replay_recording(result, bag):
    """Check a replay's recording as rosbag2 writes one (one zstd file) and return it.

    Its log times are the outputs' header stamps, whatever the replay's speed: it starts at
    the bag's first stamp and ends at its last, or with the nodes' final /diagnostics.
    """
    recording = check_recording(result.recording)
    assert recording.compressions == {"zstd"}
    assert len(recording.metadata["relative_file_paths"]) == 1
    assert all(log == stamp for _, log, stamp in recording.messages)
    with AnyReader([bag]) as reader:
        first, last = reader.start_time, reader.end_time - 1
    start = recording.metadata["starting_time"]["nanoseconds_since_epoch"]
    end = start + recording.metadata["duration"]["nanoseconds"]
    assert first <= start < first + NS // 10
    assert last <= end <= last + 1 + round(FINAL_DIAGNOSTICS_S * NS)   # the player's end
    return recording


def test_the_estimation_nodes_in_one_process_give_what_they_give_apart(ros, tmp_path):
    # soilcomp replay --one-process: one executor for all, the same outputs and map
    bag = BAGS / "seed000_6kmh"
    result, reference, _ = replay_bag(bag, tmp_path, fast=True, progress=False,
                                      one_process=True)
    assert set(result.cpu_s) == {"estimation_graph", "recorder", "player"}
    assert result.lost == {}
    run = replayed_run(result, bag, reference)
    summary, offline_summary = summarize(run), summarize(reference)
    assert summary.warnings == offline_summary.warnings     # no map difference either
    assert summary.field_map == offline_summary.field_map and summary.field_map


def test_default_bag_with_its_recorded_timing_loses_nothing(ros, tmp_path):
    """Timed playback (twice real time) into the live QoS: sensor-data, best effort."""
    result, _, _ = replay_bag(BAGS / "seed000_6kmh", tmp_path, rate=2.0, progress=False)
    assert 14.0 < result.play_wall_s < 30.0, "timed playback at rate 2 takes about 14.4 s"
    assert result.lost == {}
    check_replay_recording(result, BAGS / "seed000_6kmh")


def test_the_graph_is_ready_only_with_every_publisher_and_the_recorder(ros, tmp_path):
    # subscribers the graph's nodes and the recorder must have, publishers of every output
    from nav_msgs.msg import OccupancyGrid
    from rclpy.executors import SingleThreadedExecutor
    from rclpy.node import Node

    from soilcomp_ros.bag.recorder import Recorder
    from soilcomp_ros.msg import (
        Advice,
        CompactionRisk,
        ContactPatches,
        EarthPressureScan,
        StressProfiles,
        VehicleLoads,
    )

    types = {"soilcomp/loads": VehicleLoads, "soilcomp/contact_patches": ContactPatches,
             "soilcomp/stress_profiles": StressProfiles, "soilcomp/risk": CompactionRisk,
             "soilcomp/gauge_prediction": EarthPressureScan, "soilcomp/risk_map": OccupancyGrid,
             "soilcomp/advice": Advice}
    subscribers, publishers = graph_topology({**monitor_params(), "gauge_layout": ""})
    assert subscribers["soilcomp/contact_patches"] == 4   # stress, map, advisor, recorder
    assert set(publishers) == set(types)
    node, graph, recorder_node = Node("ready_test"), Node("graph"), Node("ready_recorder")
    executor = SingleThreadedExecutor()
    namespace = "/ready"

    def ready():
        return graph_ready(node, namespace, subscribers, publishers, graph_nodes=0)

    try:
        late = "soilcomp/stress_profiles"
        for topic, cls in types.items():
            if topic != late:
                graph.create_publisher(cls, f"{namespace}/{topic}", 10)
        for _ in range(3):                        # patches: stress, map and advisor
            graph.create_subscription(ContactPatches, f"{namespace}/soilcomp/contact_patches",
                                      lambda _: None, 10)
        for _ in range(2):                        # profiles: comparator and map
            graph.create_subscription(StressProfiles, f"{namespace}/{late}", lambda _: None, 10)
        deadline = time.monotonic() + 10.0
        while node.count_publishers(f"{namespace}/soilcomp/risk") < 1:
            assert time.monotonic() < deadline, "the graph's endpoints never showed"
            time.sleep(0.02)
        time.sleep(0.3)
        assert not ready(), "ready without a recorder"
        recorder = Recorder(recorder_node, tmp_path / "recording",
                            [f"{namespace}/{t}" for t in OUTPUT_TOPICS])
        executor.add_node(recorder_node)
        while len(recorder.topics) < len(OUTPUT_TOPICS) - 1:
            assert time.monotonic() < deadline, "the recorder never subscribed"
            executor.spin_once(timeout_sec=0.05)
        assert not ready(), "ready while an output has no publisher yet"
        graph.create_publisher(types[late], f"{namespace}/{late}", 10)
        while not ready():
            assert time.monotonic() < deadline, "the recorder's subscription never showed"
            executor.spin_once(timeout_sec=0.05)
        recorder.close()
    finally:
        executor.shutdown()
        for each in (recorder_node, graph, node):
            each.destroy_node()


def test_a_scenario_without_gauges_replays_without_gauge_predictions(ros, tmp_path):
    # the comparator then subscribes to neither gauges nor speed: the replay must not wait
    bag = tmp_path / "no_gauges"
    shutil.copytree(BAGS / "seed000_9kmh", bag)
    scenario = yaml.safe_load((bag / "scenario.yaml").read_text())
    scenario["gauge_layout"] = ""
    (bag / "scenario.yaml").write_text(yaml.safe_dump(scenario))
    result, _, _ = replay_bag(bag, tmp_path / "out", fast=True, progress=False)
    assert result.expected["soilcomp/gauge_prediction"] == 0
    assert result.expected["soilcomp/risk"] > 0 and result.lost == {}


def test_two_namespaced_graphs_replay_side_by_side_without_cross_talk(ros, tmp_path):
    # one graph under /tractor1 replays the 9 km/h bag while another graph under /tractor2
    # runs idle: the second records none of the first's outputs, the first loses nothing
    bag = BAGS / "seed000_9kmh"
    reference = offline(bag, progress=False)
    idle_out = tmp_path / "idle"
    idle_out.mkdir()
    idle = start_process([str(executable_path("soilcomp")), "monitor", "--use-sim-time",
                          "--namespace", "/tractor2"], stdout=subprocess.DEVNULL,
                         stderr=subprocess.DEVNULL)
    record = start_process([str(executable_path("soilcomp")), "record",
                            str(idle_out / "recording"), "--namespace", "/tractor2"],
                           stdout=subprocess.PIPE, text=True)
    try:
        assert record.stdout.readline().startswith("recording to")
        result = replay(bag, tmp_path / "busy", reference.output_counts(), {}, fast=True,
                        progress=False, namespace="/tractor1")
        assert result.lost == {} and result.recorded["soilcomp/risk"] > 0
    finally:
        idle.send_signal(signal.SIGINT)
        record.send_signal(signal.SIGINT)
        idle.wait(timeout=20)
        out, _ = record.communicate(timeout=20)
    counts = {line.split("\t")[0]: int(line.split("\t")[1]) for line in out.splitlines()
              if "\t" in line}
    assert not any(n for t, n in counts.items() if t.startswith("/tractor2/soilcomp")), counts


def test_a_recorder_that_dies_ends_the_replay_within_a_second_naming_it(ros, tmp_path):
    from soilcomp_ros.bag.replay import Graph

    killed, noticed = [], []
    real_check = Graph.check

    def check_and_kill(graph):          # kill -9 of the recorder once the bag plays
        if not killed and graph.recording.counts:
            os.kill(graph.recording.process.pid, signal.SIGKILL)
            killed.append(time.monotonic())
        try:
            return real_check(graph)
        except GraphFailed:
            noticed.append(time.monotonic())
            raise

    Graph.check = check_and_kill
    try:
        with pytest.raises(GraphFailed, match="the recorder exited with code -9"):
            replay(BAGS / "seed000_6kmh", tmp_path, {"soilcomp/risk": 10**6}, {}, rate=1.0,
                   progress=False)
    finally:
        Graph.check = real_check
    ended = time.monotonic()
    assert killed and noticed[0] - killed[0] < 1.0       # the playback's watch saw it
    # then the graph stops: the nodes on SIGINT in about a second, or, where a node's DDS
    # teardown hangs (now and then, in rclpy's native node destruction), killed after 10 s
    assert ended - noticed[0] < 15.0


def test_the_replay_s_children_die_with_it_and_ctrl_c_exits_130(tmp_path):
    env = {**os.environ, "ROS_DOMAIN_ID": str(int(os.environ.get("ROS_DOMAIN_ID", 0)) + 50)}
    replay = start_process([str(executable_path("soilcomp")), "replay", "seed000_6kmh",
                            "-o", str(tmp_path)], stdout=subprocess.PIPE,
                           stderr=subprocess.PIPE, text=True, env=env)

    def children():
        out = subprocess.run(["pgrep", "-P", str(replay.pid)], capture_output=True, text=True)
        return [int(p) for p in out.stdout.split()]
    metadata = tmp_path / "seed000_6kmh" / "recording" / "metadata.yaml"
    deadline = time.monotonic() + 90
    while not (metadata.exists() and yaml.safe_load(metadata.read_text())[
            "rosbag2_bagfile_information"]["message_count"]):      # outputs are recorded
        assert time.monotonic() < deadline and replay.poll() is None, replay.stderr.read()
        time.sleep(0.2)
    started = children()
    assert len(started) == len(load_graph(["monitor"])) + 1      # the nodes and the recorder
    replay.send_signal(signal.SIGINT)
    out, err = replay.communicate(timeout=60)
    assert replay.returncode == 130, err
    assert "Traceback" not in err + out and "interrupted" in err
    with AnyReader([tmp_path / "seed000_6kmh" / "recording"]) as reader:   # readable
        assert reader.message_count > 0
    # kill -9 of a replay: its children go too (parent-death signal)
    replay = start_process([str(executable_path("soilcomp")), "replay", "seed000_6kmh",
                            "-o", str(tmp_path / "killed")], stdout=subprocess.DEVNULL,
                           stderr=subprocess.DEVNULL, env=env)
    deadline = time.monotonic() + 60
    while len(children()) < len(started):
        assert time.monotonic() < deadline and replay.poll() is None
        time.sleep(0.2)
    orphans = children()
    replay.kill()
    replay.wait()
    deadline = time.monotonic() + 15
    while any(_alive(pid) for pid in orphans):
        assert time.monotonic() < deadline, f"children left running: {orphans}"
        time.sleep(0.2)
    assert not any(_alive(pid) for pid in started)


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    stat = Path(f"/proc/{pid}/stat")
    return stat.exists() and stat.read_text().split(")")[-1].split()[0] != "Z"


def test_the_lifted_front_axle_leaves_no_gap_and_the_rear_at_high_risk(fast_replay):
    result, _, _ = fast_replay("seed000_liftoff")
    assert result.lost == {}
    run = from_recorded([result.recording, BAGS / "seed000_liftoff"])
    names = list(run.risk_names)
    front, rear = names.index("front_left"), names.index("rear_left")
    lifted = run.load_n[:, run.gear_names.index("front_left")] <= 0.0
    assert lifted.sum() > 100                          # the front wheels were off the ground
    assert run.risk_t_s.size == run.load_t_s.size == 288   # a verdict for every sample
    assert summarize(run).gaps == ()
    assert (run.risk_level[lifted, rear] == 2).all()   # the rear at HIGH throughout
    assert (run.risk_level[lifted, front] == 0).all()  # a lifted wheel: no risk, no stress
    assert run.info["tires"] == run.gear_names and "tracks" not in run.info   # by the patches
    # the vehicle and soil, from the chain nodes' /diagnostics in the recording
    assert (run.info["vehicle"], run.info["soil"]) == ("seed000_tractor", "black_soil_sandy_loam")


def test_the_faults_show_in_the_summary_and_on_diagnostics(fast_replay):
    from soilcomp_ros.bag.common import build_typestore, open_bag

    bag = BAGS / "seed000_faults"
    result, _, _ = fast_replay("seed000_faults")
    assert result.lost == {}
    summary = summarize(from_recorded([result.recording, bag]))
    (gap,) = summary.gaps                              # the NaN burst: 1 s, said why
    assert gap.start_s == pytest.approx(8.0, abs=0.11) and gap.length_s == pytest.approx(1.0)
    assert "imu: ax is nan" in gap.reason
    lines = "\n".join(summary.warnings)
    for text in ("imu: 100 sample(s) rejected", "hitch_force: 1 sample(s) rejected",
                 "2.400 s before the last one", "tire_pressure[rear_left]: 1 sample(s) rejected",
                 "gauge gauge_30cm_outer sent nothing"):
        assert text in lines, lines
    store, statuses = build_typestore(), {}
    with closing(open_bag(result.recording)) as reader:
        conns = [c for c in reader.connections if c.topic == "/diagnostics"]
        for _, _, raw in reader.messages(connections=conns):
            msg = store.deserialize_cdr(raw, "diagnostic_msgs/msg/DiagnosticArray")
            for s in msg.status:
                statuses.setdefault(s.name, []).append((msg.header.stamp.sec, s.level, s.message,
                                                        {v.key: v.value for v in s.values}))
    tire = statuses["dynamics: tire_pressure[rear_left]"]
    assert any(level == 2 for _, level, _, _ in tire)           # ERROR at the glitch
    assert tire[-1][1] == 0 and tire[-1][3]["rejected"] == "1"  # then OK, the count kept
    assert tire[-1][3]["last_rejection"]
    dead = statuses["comparator: gauge gauge_30cm_outer"]
    assert dead[-1][1] == 3 and "left out of the agreement" in dead[-1][2]   # STALE by name
    assert "gauge_30cm_outer" in statuses["comparator: gauges"][-1][2]
