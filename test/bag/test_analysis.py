"""Run analysis: summary numbers by hand, offline chain against the physics core, bad bags."""
import math
from pathlib import Path

import numpy as np
import pytest
import yaml
from rosbags.rosbag2 import StoragePlugin, Writer

from soilcomp_ros.bag import analysis
from soilcomp_ros.bag.common import (
    EXIT_BAG_UNREADABLE,
    EXIT_NOTHING_TO_PLAY,
    EXIT_UNKNOWN_TYPES,
    EXIT_USAGE,
    RELIABLE_QOS,
    BagReadError,
    NothingToPlayError,
)
from soilcomp_ros.bag.offline import ScenarioError, monitor_params, offline
from soilcomp_ros.bag.reading import MissingTopicError, TopicTypeError
from soilcomp_ros.bag.recorded import from_recorded
from soilcomp_ros.bag.run import INPUT_TOPICS, OUTPUT_TOPICS, GaugeSeries, Run
from soilcomp_ros.bag.summary import hold_durations, summarize
from soilcomp_ros.graph import config_dir, resolve_config
from soilcomp_ros.physics.config import load_soil, load_vehicle
from soilcomp_ros.physics.loads import G_MPS2, Readings
from soilcomp_ros.physics.model import CompactionModel, depth_grid

from .bags import NS, STORE

T = STORE.types
T0_NS = 1_700_000_000 * NS
AMBIENT_PA = 101325.0
INFLATION_PA = 150e3
LAYOUT = """name: test_layout
gear: rear_left
along_track: "1.2 m"
lines: {inner: "-0.16 m", mid: "0 m"}
gauges:
  - {id: g20mid, channel: 1, line: mid, depth: "20 cm", k_mpa_per_hz2: 2.8e-7, f0_hz: 1800,
     kt_mpa_per_degc: 0, t0_degc: 20}
  - {id: g30in, channel: 2, line: inner, depth: "30 cm", k_mpa_per_hz2: 2.8e-7, f0_hz: 1800,
     kt_mpa_per_degc: 0, t0_degc: 20}
"""
TYPES = {f"/{topic}": msgtype for topic, msgtype in {**INPUT_TOPICS, **OUTPUT_TOPICS}.items()}


# --- small bags --------------------------------------------------------------------------------

def header(ns, frame="base_link"):
    return T["std_msgs/msg/Header"](
        stamp=T["builtin_interfaces/msg/Time"](sec=ns // NS, nanosec=ns % NS), frame_id=frame)


def vec(x=0.0, y=0.0, z=0.0):
    return T["geometry_msgs/msg/Vector3"](x=x, y=y, z=z)


def accel_x(t_s):
    """Longitudinal acceleration of the test run (m/s2): a slow sine."""
    return 1.5 * math.sin(2.0 * t_s)


def input_events(duration_s=1.5, speed=1.5, with_imu=True, with_gauges=True):
    """(log ns, topic, message) of a small run: IMU 100 Hz, speed/hitch 20 Hz, tires, gauges."""
    events = []
    lead = 10_000_000  # the slow inputs start 10 ms before the first IMU sample
    for i in range(int(duration_s * 20) + 1):
        ns = T0_NS - lead + i * NS // 20
        events.append((ns, "/vehicle/ground_speed", T["geometry_msgs/msg/TwistStamped"](
            header=header(ns), twist=T["geometry_msgs/msg/Twist"](linear=vec(speed),
                                                                   angular=vec()))))
        events.append((ns, "/vehicle/hitch_force", T["geometry_msgs/msg/WrenchStamped"](
            header=header(ns, "hitch"), wrench=T["geometry_msgs/msg/Wrench"](
                force=vec(-9000.0, 0.0, -3000.0), torque=vec()))))
    for i in range(int(duration_s) + 1):
        ns = T0_NS - lead + i * NS
        for tire in ("rear_left", "rear_right", "front_left", "front_right"):
            events.append((ns, "/vehicle/tire_pressure", T["sensor_msgs/msg/FluidPressure"](
                header=header(ns, tire), fluid_pressure=AMBIENT_PA + INFLATION_PA,
                variance=0.0)))
    if with_imu:
        for i in range(int(duration_s * 100)):
            ns = T0_NS + i * NS // 100
            events.append((ns, "/vehicle/imu", T["sensor_msgs/msg/Imu"](
                header=header(ns, "imu_link"), orientation=T["geometry_msgs/msg/Quaternion"](
                    x=0.0, y=0.0, z=0.0, w=1.0),
                orientation_covariance=np.zeros(9), angular_velocity=vec(),
                angular_velocity_covariance=np.zeros(9),
                linear_acceleration=vec(accel_x((ns - T0_NS) / NS), 0.3, G_MPS2),
                linear_acceleration_covariance=np.zeros(9))))
    if with_gauges:
        for i in range(int(duration_s * 25)):
            ns = T0_NS + i * NS // 25
            stress = 80e3 * math.exp(-(((ns - T0_NS) / NS - 0.8) / 0.15) ** 2)
            events.append((ns, "/soil/earth_pressure", gauge_msg(
                ns, [("g20mid", 0.2, 0.0, stress), ("g30in", 0.3, -0.16, stress)])))
    return sorted(events, key=lambda e: e[0])


def gauge_msg(ns, readings):
    """Return a gauge scan of readings (gauge id, depth m, lateral m, stress Pa) at ``ns``."""
    ids, depths, laterals, stress = zip(*readings, strict=True)
    return T["soilcomp_ros/msg/EarthPressureScan"](
        header=header(ns, "test_layout"), gauge_ids=list(ids), depths=np.array(depths),
        lateral_offsets=np.array(laterals), stress=np.array(stress),
        frequency=np.full(len(ids), math.nan), temperature=np.full(len(ids), math.nan))


def write(path, events, types=None):
    """Write (log ns, topic, message) events to an MCAP bag; topic types from TYPES."""
    types = {**TYPES, **(types or {})}
    with Writer(path, version=9, storage_plugin=StoragePlugin.MCAP) as writer:
        conns = {}
        for ns, topic, msg in events:
            if topic not in conns:
                conns[topic] = writer.add_connection(topic, types[topic], typestore=STORE,
                                                     offered_qos_profiles=[RELIABLE_QOS])
            writer.write(conns[topic], ns, STORE.serialize_cdr(msg, types[topic]))
    return path


@pytest.fixture(scope="module")
def input_bag(tmp_path_factory):
    return write(tmp_path_factory.mktemp("inputs") / "run", input_events())


@pytest.fixture(scope="module")
def layout(tmp_path_factory):
    path = tmp_path_factory.mktemp("layout") / "layout.yaml"
    path.write_text(LAYOUT)
    return path


# --- summary numbers by hand -----------------------------------------------------------------

def hand_run():
    """Return a Run of two gears with numbers small enough to summarise by hand."""
    depths = np.array([0.0, 0.5, 1.0])
    peak = np.array([  # (sample, profile a/b/vehicle, depth), Pa
        [[100e3, 40e3, 10e3], [50e3, 20e3, 5e3], [100e3, 45e3, 14e3]],
        [[120e3, 30e3, 12e3], [60e3, 25e3, 4e3], [120e3, 38e3, 15e3]],
        [[90e3, 45e3, 8e3], [55e3, 22e3, 6e3], [95e3, 50e3, 13e3]]])
    risk_t = np.array([0.0, 0.1, 0.2, 0.3, 1.3])  # a 1 s gap before the last verdict
    levels = np.array([[0, 0, 0], [1, 1, 0], [1, 1, 0], [2, 2, 1], [0, 0, 0]])
    gauge = GaugeSeries("g", 0.2, 0.0, np.array([0.0, 1.0, 2.0, 3.0]),
                        np.array([10e3, 20e3, 30e3, 40e3]), np.array([1.0, 2.0, 3.0, 5.0]),
                        np.array([12e3, 18e3, 33e3, 50e3]))
    return Run("recorded", ("hand",), ("a", "b"), 0.0, 5.0,
               np.array([0.0, 0.1]), np.array([[20e3, 10e3], [25e3, 9e3]]),
               np.array([0.0, 0.1]), np.array([[80e3, 40e3], [90e3, 35e3]]),
               np.array([0.0, 0.1, 0.2]), ("a", "b", "vehicle"), depths, peak,
               risk_t, ("overall", "a", "b"), levels, levels * 0.6, [], "terranimo",
               np.array([0.0, 1.0]), np.array([60e3, 100e3]), {"g": gauge},
               risk_depth_m=np.array([[0.0, 0.0, 0.0], [0.5, 0.5, 1.0], [0.5, 0.5, 0.5],
                                      [1.0, 0.5, 0.25], [0.0, 0.0, 0.0]]))


def test_hold_durations_cap_gaps_at_twice_the_median_interval():
    # diffs 0.1, 0.1, 0.1, 1.0: median 0.1, the 1 s gap counts 0.2 s, the last holds 0.1 s
    assert hold_durations([0.0, 0.1, 0.2, 0.3, 1.3]) == pytest.approx([0.1, 0.1, 0.1, 0.2, 0.1])
    assert hold_durations([4.0]).tolist() == [0.0]


def test_summary_of_a_hand_made_run():
    s = summarize(hand_run())
    assert s.duration_s == 5.0
    assert s.peak_stress_pa["a"] == pytest.approx([120e3, 45e3, 12e3])
    assert s.peak_stress_pa["vehicle"] == pytest.approx([120e3, 50e3, 15e3])
    assert s.peak_at("b", 0.25) == pytest.approx((60e3 + 25e3) / 2)
    assert s.pc_pa == pytest.approx([60e3, 80e3, 100e3])
    # overall levels 0, 1, 1, 2, 0 held 0.1, 0.1, 0.1, 0.2, 0.1 s; nothing not assessed
    assert s.time_at_level_s["overall"] == pytest.approx([0.2, 0.2, 0.2, 0.0])
    assert s.time_at_level_s["b"] == pytest.approx([0.4, 0.2, 0.0, 0.0])
    # the 1 s step before the last verdict: 0.2 s of it held, 0.8 s without a verdict
    assert len(s.gaps) == 1 and s.gaps[0].start_s == pytest.approx(0.5)
    assert s.gaps[0].length_s == pytest.approx(0.8) and "no verdict came" in s.gaps[0].reason
    assert s.worst_level == {"overall": 2, "a": 2, "b": 1}
    assert s.worst_ratio["a"] == pytest.approx(1.2)
    # the depth the worst verdict named (at 0.3 s for all three)
    assert s.worst_depth_m == {"overall": 1.0, "a": 0.5, "b": 0.25}
    assert s.peak_load_n == {"a": 25e3, "b": 10e3}
    assert s.peak_contact_stress_pa == {"a": 90e3, "b": 40e3}
    g = s.gauges["g"]
    # pairs (12, 20), (18, 30), (33, 40) kPa; the prediction at 5 s has no reading
    assert g.n == 3
    assert g.bias_pa == pytest.approx((-8e3 - 12e3 - 7e3) / 3)
    # deviations from the means 21 and 30 kPa: (-9, -3, 12) and (-10, 0, 10)
    assert g.r == pytest.approx(210 / math.sqrt(234 * 200))
    assert g.rmse_pa == pytest.approx(math.sqrt((8e3**2 + 12e3**2 + 7e3**2) / 3))
    assert (g.peak_measured_pa, g.peak_predicted_pa) == (40e3, 50e3)


def recorded_events():
    """Return recorded outputs: 3 stress profiles (2 x 3 grids), 3 verdicts, gauge pairs."""
    events = []
    names = ("rear_left", "vehicle")
    for k in range(3):
        ns = T0_NS + k * NS // 10
        grids = [np.array([[1.0, 5.0, 2.0], [0.5, 2.0, 1.0]]) * 1e3 * (k + 1) * (i + 1)
                 for i in range(2)]
        if k == 2:
            grids[0][1, 0] = 9e3  # a peak off the centreline at 0.5 m
        profiles = [T["soilcomp_ros/msg/StressProfile"](
            name=name, depths=np.array([0.0, 0.5]), lateral_offsets=np.array([-0.2, 0.0, 0.2]),
            vertical_stress=grid.ravel(), mean_normal_stress=grid.ravel() / 2,
            concentration_factor=5.0) for name, grid in zip(names, grids, strict=True)]
        events.append((ns, "/soilcomp/stress_profiles", T["soilcomp_ros/msg/StressProfiles"](
            header=header(ns), profiles=profiles, degraded=False, degraded_reason="",
            not_assessed_reason="")))
        verdicts = [T["soilcomp_ros/msg/RiskAssessment"](
            name=name, level=level, worst_depth=0.5, worst_ratio=0.4 * level + 0.1,
            worst_stress=1.0, reason="") for name, level in (("overall", k), ("rear_left", k))]
        events.append((ns, "/soilcomp/risk", T["soilcomp_ros/msg/CompactionRisk"](
            header=header(ns), overall=verdicts[0], gears=verdicts[1:],
            strength_depths=np.array([0.0, 0.5]), precompression_stress=np.array([50e3, 90e3]),
            risk_classes="terranimo", degraded=False, degraded_reason="")))
        events.append((ns, "/soil/earth_pressure", gauge_msg(ns, [("g", 0.5, 0.0, 10e3 * k)])))
        events.append((ns, "/soilcomp/gauge_prediction",
                       gauge_msg(ns, [("g", 0.5, 0.0, 12e3 * k + 1e3)])))
    return sorted(events, key=lambda e: e[0])


def test_recorded_bag_summary_by_hand(tmp_path):
    run = from_recorded(write(tmp_path / "rec", recorded_events()))
    assert run.profile_names == ("rear_left", "vehicle")
    assert run.depths_m.tolist() == [0.0, 0.5]
    s = summarize(run)
    # rear_left: the largest grid is the third, x3: 15 kPa at 0 m; the 9 kPa cell beats 6 kPa
    assert s.peak_stress_pa["rear_left"] == pytest.approx([15e3, 9e3])
    assert s.peak_stress_pa["vehicle"] == pytest.approx([30e3, 12e3])
    assert s.pc_pa == pytest.approx([50e3, 90e3])
    # levels 0, 1, 2 every 0.1 s: each held 0.1 s
    assert s.time_at_level_s["overall"] == pytest.approx([0.1, 0.1, 0.1, 0.0], abs=1e-6)
    assert s.worst_ratio["rear_left"] == pytest.approx(0.9)
    assert s.worst_depth_m == {"overall": 0.5, "rear_left": 0.5}   # as the verdicts said
    g = s.gauges["g"]
    # predicted = 1.2 measured + 1 kPa: a straight line, r = 1, bias = mean(0.2 m + 1 kPa)
    assert (g.n, g.r) == (3, pytest.approx(1.0))
    assert g.bias_pa == pytest.approx(0.2 * 10e3 + 1e3)
    assert "no messages on soilcomp/loads" not in run.warnings  # only stress and risk needed


# --- offline: the nodes' chain without ROS ---------------------------------------------------

def node_model():
    """Return the physics core built directly, with the model settings of monitor.yaml."""
    params = yaml.safe_load((config_dir() / "params/monitor.yaml").read_text())
    p = params["/**"]["ros__parameters"]
    return CompactionModel(load_vehicle(resolve_config(p["vehicle_config"])),
                           load_soil(resolve_config(p["soil_config"])),
                           wheel_cell_m=p["contact_cell"],
                           risk_min_depth_m=p["risk_min_depth"],
                           depths_m=depth_grid(p["depth_step"]))


def test_monitor_params_are_read_from_the_config(tmp_path):
    params = monitor_params()
    raw = yaml.safe_load((config_dir() / "params/monitor.yaml").read_text())
    assert params["publish_rate"] == raw["/**/dynamics"]["ros__parameters"]["publish_rate"]
    assert params["gauge_layout"] == raw["/**/comparator"]["ros__parameters"]["gauge_layout"]
    assert params["contact_cell"] == raw["/**"]["ros__parameters"]["contact_cell"]
    for text, message in (("dynamics: {ros__parameters: {publish_rate: -5.0}}\n", "publish_rate"),
                          ("dynamics: {ros__parameters: {nosuch: 1}}\n", "nosuch"),
                          ("- a list\n", "expected node sections"),
                          ("dynamics: [1, 2\n", "bad.yaml")):
        bad = tmp_path / "bad.yaml"
        bad.write_text(text)
        with pytest.raises(ScenarioError, match=message):
            monitor_params(bad)


def test_offline_gives_the_loads_and_risk_of_the_physics_core(input_bag, layout):
    run = offline(input_bag, gauge_layout=str(layout))
    model = node_model()
    # publish_rate 10 Hz of sample time: every 10th IMU sample of the 1.5 s run
    t = run.load_t_s - T0_NS / NS
    assert t == pytest.approx(np.arange(15) * 0.1, abs=1e-6)
    assert run.risk_t_s.size == run.stress_t_s.size == 15
    assert run.degraded == 0, run.warnings
    for i, ti in enumerate(t):
        readings = Readings(speed_mps=1.5, accel_x_mps2=accel_x(round(ti, 2)), accel_y_mps2=0.3,
                            accel_z_mps2=0.0, drawbar_force_n=9000.0, drawbar_vertical_n=3000.0,
                            inflation_pa={g: INFLATION_PA for g in model.vehicle.gear_names})
        direct = model.evaluate(readings)
        assert run.load_n[i] == pytest.approx(direct.loads.total_n, rel=1e-12)
        assert run.contact_stress_pa[i] == pytest.approx(
            [p.mean_stress_pa for p in direct.patches], rel=1e-12)
        assert run.peak_stress_pa[i, -1] == pytest.approx(
            direct.vehicle_profile.vertical_pa.max(axis=1), rel=1e-6)
        verdicts = [direct.risk.overall, *direct.risk.per_gear.values()]
        assert run.risk_level[i].tolist() == [int(v.level) for v in verdicts]
        assert run.risk_ratio[i] == pytest.approx([v.worst_ratio for v in verdicts], rel=1e-9)
    assert np.ptp(run.load_n[:, 0]) > 100.0  # the acceleration moves load: not a constant run
    s = summarize(run)
    assert set(s.gauges) == {"g20mid", "g30in"}
    # the rear left tire passes the gauges at 1.2 m (x = rear axle) within the 2 m window
    assert all(g.n > 10 and g.peak_predicted_pa > 5e3 for g in s.gauges.values())


def test_offline_without_gauges_and_with_a_scenario(tmp_path, input_bag):
    scenario = tmp_path / "scenario.yaml"
    scenario.write_text("name: tiny\ndescription: test\nvehicle_config: "
                        "vehicles/seed000_tractor.yaml\nsoil_config: soils/seed000_black_soil.yaml"
                        "\ngauge_layout: ''\nexpected_risk: risk\n")
    run = offline(input_bag, scenario=scenario)
    assert run.info["name"] == "tiny" and run.info["expected_risk"] == "risk"
    assert all(g.predicted_pa.size == 0 for g in run.gauges.values())
    assert any("no gauge layout" in w for w in run.warnings)


def test_offline_warns_of_missing_inputs(tmp_path):
    events = [e for e in input_events(duration_s=0.5, with_gauges=False)
              if e[1] != "/vehicle/tire_pressure"]
    run = offline(write(tmp_path / "no_tires", events), gauge_layout="")
    assert any("vehicle/tire_pressure" in w for w in run.warnings)
    assert run.degraded == run.load_t_s.size == 5
    assert any("degraded" in w and "nominal inflation" in w for w in run.warnings)


# --- bad bags --------------------------------------------------------------------------------

def mcap(bag: Path) -> Path:
    return next(bag.glob("*.mcap"))


def run_main(*argv):
    return analysis.main([*map(str, argv), "--no-report", "--no-progress"])


def test_truncated_bag(tmp_path, input_bag, capsys):
    bag = tmp_path / "truncated"
    write(bag, input_events(duration_s=0.5))
    data = mcap(bag).read_bytes()
    mcap(bag).write_bytes(data[: len(data) // 2])
    with pytest.raises(BagReadError, match="truncated"):
        offline(bag)
    assert run_main(bag) == EXIT_BAG_UNREADABLE
    assert "Traceback" not in capsys.readouterr().err


def test_garbage_file_and_missing_bag(tmp_path, caplog):
    garbage = tmp_path / "garbage.mcap"
    garbage.write_bytes(np.random.default_rng(1).bytes(4096))
    with pytest.raises(BagReadError, match="garbage.mcap"):
        from_recorded(garbage)
    assert run_main(garbage) == EXIT_BAG_UNREADABLE
    assert run_main(tmp_path / "nowhere") == EXIT_BAG_UNREADABLE
    assert "nowhere does not exist" in caplog.text


def test_bag_corrupt_inside_a_chunk(tmp_path):
    events = [(T0_NS + i * NS // 10, "/soil/earth_pressure",
               gauge_msg(T0_NS + i * NS // 10, [("g", 0.2, 0.0, 1e3 * i)])) for i in range(30)]
    bag = write(tmp_path / "corrupt", events)
    data = bytearray(mcap(bag).read_bytes())
    # 30 message records (opcode 5) of equal length in one uncompressed chunk: break the
    # length field of the 21st so that the reader cannot go on
    size = 22 + len(STORE.serialize_cdr(events[0][2], "soilcomp_ros/msg/EarthPressureScan"))
    records = [i for i in range(len(data) - 9) if data[i] == 0x05
               and int.from_bytes(data[i + 1:i + 9], "little") == size]
    assert len(records) == 30, "layout of the test bag changed"
    data[records[20] + 1:records[20] + 9] = (2**40).to_bytes(8, "little")
    mcap(bag).write_bytes(bytes(data))
    # the reader of the check takes the broken record for the chunk's last: 21 of 30 are left
    with pytest.raises(BagReadError, match=r"counts 30 messages, its file\(s\) hold 21"):
        from_recorded(bag)


def test_readings_in_two_bags_count_once(tmp_path):
    events = recorded_events()
    gauges = [e for e in events if e[1] == "/soil/earth_pressure"]
    run = from_recorded([write(tmp_path / "rec", events), write(tmp_path / "in", gauges)])
    assert run.gauges["g"].measured_pa.tolist() == [0.0, 10e3, 20e3]
    assert summarize(run).gauges["g"].n == 3


def test_empty_bag(tmp_path):
    bag = tmp_path / "empty"
    with Writer(bag, version=9, storage_plugin=StoragePlugin.MCAP) as writer:
        writer.add_connection("/vehicle/imu", "sensor_msgs/msg/Imu", typestore=STORE)
    with pytest.raises(NothingToPlayError, match="empty"):
        offline(bag)
    assert run_main(bag) == EXIT_NOTHING_TO_PLAY


def test_missing_topics(tmp_path, caplog):
    bag = write(tmp_path / "no_imu", input_events(duration_s=0.5, with_imu=False))
    with pytest.raises(MissingTopicError, match="vehicle/imu"):
        offline(bag)
    with pytest.raises(MissingTopicError, match="--offline"):
        from_recorded(bag)
    assert run_main(bag) == EXIT_NOTHING_TO_PLAY
    assert str(bag) in caplog.text and "vehicle/imu" in caplog.text


def test_topic_of_an_unexpected_type(tmp_path):
    events = [(T0_NS, "/vehicle/imu", T["geometry_msgs/msg/TwistStamped"](
        header=header(T0_NS), twist=T["geometry_msgs/msg/Twist"](linear=vec(), angular=vec())))]
    bag = write(tmp_path / "wrong", events, {"/vehicle/imu": "geometry_msgs/msg/TwistStamped"})
    with pytest.raises(TopicTypeError, match="/vehicle/imu has type geometry_msgs"):
        offline(bag)
    assert run_main(bag, "--offline") == EXIT_UNKNOWN_TYPES


def test_bad_scenario_and_config(tmp_path, input_bag, caplog):
    scenario = tmp_path / "scenario.yaml"
    scenario.write_text("- not a mapping\n")
    assert run_main(input_bag, "--scenario", scenario) == EXIT_USAGE
    assert "scenario.yaml" in caplog.text
    assert run_main(input_bag, "--vehicle", "vehicles/no_such_tractor.yaml") == EXIT_USAGE
    assert "no_such_tractor" in caplog.text


def test_help_lists_the_exit_codes(capsys):
    with pytest.raises(SystemExit) as stop:
        analysis.main(["--help"])
    assert stop.value.code == 0
    out = capsys.readouterr().out
    assert "--offline" in out and "exit codes" in out and "truncated or corrupt" in out


def test_main_prints_the_summary_and_writes_the_report(tmp_path, input_bag, layout, capsys):
    out = tmp_path / "report"
    assert analysis.main([str(input_bag), "--gauges", str(layout), "--out", str(out),
                          "--no-progress"]) == 0
    text = capsys.readouterr().out
    assert "rear_left" in text and "g20mid" in text and "analysed offline" in text
    assert (out / "report.html").is_file() and (out / "depth_profile.png").is_file()


def test_a_soil_moisture_reading_in_a_bag_moves_pc_and_the_verdicts(tmp_path):
    # the 6 km/h inputs on the pedotransfer soil (3 kPa), and again with a reading of 12 kPa
    # at the start: Pc = a h^b, so every verdict's ratio is divided by 4^b
    from rosbags.rosbag2 import Reader, Writer

    from soilcomp_ros.bag.common import RELIABLE_QOS, build_typestore
    from soilcomp_ros.physics.soil import SEVERIANO_2013_CLASSES

    source = Path(__file__).resolve().parents[2] / "bags" / "seed000_6kmh"
    soil = "soils/seed000_black_soil_pedotransfer.yaml"
    store = build_typestore()
    moist = tmp_path / "moist"
    with Reader(source) as reader, Writer(moist, version=9) as writer:
        conns = {c.id: writer.add_connection(c.topic, c.msgtype, typestore=store,
                                             offered_qos_profiles=[RELIABLE_QOS])
                 for c in reader.connections}
        moisture = writer.add_connection("/soil/moisture", "soilcomp_ros/msg/SoilMoisture",
                                         typestore=store, offered_qos_profiles=[RELIABLE_QOS])
        types = store.types
        start = reader.start_time
        header = types["std_msgs/msg/Header"](stamp=types["builtin_interfaces/msg/Time"](
            sec=start // 10**9, nanosec=start % 10**9), frame_id="probe")
        msg = types["soilcomp_ros/msg/SoilMoisture"](
            header=header, depths=np.array([0.0, 1.0]), matric_suction=np.array([12e3, 12e3]),
            water_content=np.full(2, np.nan))
        writer.write(moisture, start, store.serialize_cdr(msg, msg.__msgtype__))
        for conn, t, raw in reader.messages():
            writer.write(conns[conn.id], t, raw)
    wet = offline(source, soil_config=soil, progress=False)
    dry = offline(moist, soil_config=soil, progress=False)
    b = SEVERIANO_2013_CLASSES[0][2]                  # the soil's clay fraction is below 20 %
    assert len(dry.risk_t_s) == len(wet.risk_t_s) > 100
    np.testing.assert_allclose(dry.risk_ratio, wet.risk_ratio / 4.0**b, rtol=1e-9)
    assert dry.counts["soil/moisture"] == 1 and not any("moisture" in w for w in dry.warnings)
