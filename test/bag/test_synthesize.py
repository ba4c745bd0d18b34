"""The bundled field bags and their generator (soilcomp_ros.bag.synthesize)."""
import math
from pathlib import Path

import numpy as np
import pytest
import yaml

from soilcomp_ros.bag import synthesize as syn
from soilcomp_ros.bag.common import open_bag
from soilcomp_ros.physics.config import load_soil, load_vehicle
from soilcomp_ros.physics.gauge import gauge_stress, load_gauge_layout
from soilcomp_ros.physics.loads import G_MPS2, Readings
from soilcomp_ros.physics.vehicle import Wheel
from soilcomp_ros.pipeline.readings import RateLimiter, ReadingsAssembler

ROOT = Path(__file__).resolve().parents[2]
BAGS = ROOT / "bags"
CONFIG = ROOT / "config"
NS = 1_000_000_000
RATES = {syn.IMU: 100.0, syn.SPEED: 10.0, syn.HITCH: 10.0, syn.TIRES: 1.0, syn.GAUGES: 25.0}
GNSS = (syn.FIX, syn.HEADING)
GAUGED = tuple(s.name for s in syn.SCENARIOS if s.gauge_layout)
LEVELS = ("no_risk", "risk", "high_risk")


def record(name):
    return yaml.safe_load((BAGS / name / "scenario.yaml").read_text())


def read(name):
    """Return {topic: [(log time ns, message)]} of a bundled bag."""
    out = {}
    reader = open_bag(BAGS / name)
    try:
        for conn, stamp, raw in reader.messages():
            out.setdefault(conn.topic, []).append((stamp, reader.deserialize(raw, conn.msgtype)))
    finally:
        reader.close()
    return out


@pytest.fixture(scope="module")
def bags():
    return {name: read(name) for name in syn.SCENARIO_NAMES}


def near(messages, t_s, half_s, value):
    """Mean of value(msg) over messages within half_s of t_s (s from the bag start)."""
    return np.mean([value(m) for stamp, m in messages
                    if abs((stamp - syn.START_NS) / NS - t_s) <= half_s])


# ------------------------------------------------------------------ generator
def test_generator_rewrites_the_bundled_bag_byte_for_byte(tmp_path):
    # same seed, same bytes: the shortest bundled bag, regenerated through the command line
    assert syn.main(["--out", str(tmp_path), "--only", "seed000_9kmh"]) == 0
    made, bundled = tmp_path / "seed000_9kmh", BAGS / "seed000_9kmh"
    files = sorted(p.name for p in made.iterdir())
    assert files == ["metadata.yaml", "scenario.yaml", "seed000_9kmh_0.mcap"]
    for name in files:
        assert (made / name).read_bytes() == (bundled / name).read_bytes(), name


def test_other_seed_other_draws():
    item = syn.scenario("seed000_9kmh")
    runs = [syn.simulate(item, CONFIG, seed) for seed in (None, 7)]
    assert runs[0].scenario.seed == item.seed and runs[1].scenario.seed == 7
    gauges = [[r[1] for m in run.messages if m[2] == syn.GAUGES for r in m[3][1]]
              for run in runs]
    assert len(gauges[0]) == len(gauges[1]) and gauges[0] != gauges[1]
    assert runs[0].truth["gauges"] != runs[1].truth["gauges"]


def test_cli_lists_and_rejects(capsys):
    assert syn.main(["--list"]) == 0
    listed = capsys.readouterr().out
    assert all(name in listed for name in syn.SCENARIO_NAMES)
    with pytest.raises(SystemExit) as exc:
        syn.main(["--only", "seed999"])
    assert exc.value.code == 2
    with pytest.raises(ValueError, match="'seed999' is unknown"):
        syn.scenario("seed999")


@pytest.mark.parametrize("manoeuvre", ["cruise", "accelerate"])
def test_run_starts_and_stops_at_rest_after_the_passes(manoeuvre):
    phases = syn.plan_phases(6 / 3.6, manoeuvre, 28.25, 31.1, 33.1)
    t = np.arange(0, sum(p.duration_s for p in phases), 0.01)
    s, v, a = syn.motion(phases, t)
    assert v[0] == 0 and v[-1] == pytest.approx(0, abs=1e-9)
    assert np.all(np.diff(s) >= -1e-12) and s[-1] >= 33.1 - 1e-6
    at_first, at_last = (a[np.searchsorted(s, x)] for x in (28.25, 31.1))
    if manoeuvre == "cruise":
        assert np.max(v) == pytest.approx(6 / 3.6) and at_first == at_last == 0.0
    else:     # seed 000 Table 3: 0-0.2 m/s2 while the axles pass
        assert 0.0 < at_first < syn.ACCEL_PEAK and at_last == pytest.approx(syn.ACCEL_PEAK)
    assert np.max(a) <= syn.A_START + 1e-12 and np.min(a) >= -syn.A_STOP - 1e-12


# ------------------------------------------------------------------ the bundled bags
def test_sizes_within_budget():
    sizes = {name: sum(f.stat().st_size for f in (BAGS / name).iterdir())
             for name in syn.SCENARIO_NAMES}
    assert max(sizes.values()) < 5e6 and sum(sizes.values()) < 50e6


@pytest.mark.parametrize("name", syn.SCENARIO_NAMES)
def test_scenario_file_names_existing_configs(name):
    rec = record(name)
    assert rec["format"] == 1 and rec["name"] == name and rec["synthesized"] is True
    vehicle = load_vehicle(CONFIG / rec["vehicle_config"])
    load_soil(CONFIG / rec["soil_config"])
    assert rec["expected_risk"] in LEVELS
    assert set(rec["expected_risk_per_gear"]) == set(vehicle.gear_names)
    assert sum(rec["expected_risk_fraction"].values()) == pytest.approx(1.0, abs=1e-3)
    if not rec["gauge_layout"]:                          # the field day: no gauges
        assert rec["truth"]["gauges"] == {} and rec["gauge_passes_s"] == {}
        return
    layout = load_gauge_layout(CONFIG / rec["gauge_layout"])
    assert layout.gear in vehicle.gear_names
    assert set(rec["truth"]["gauges"]) == {s.calibration.gauge_id for s in layout.sites}
    assert rec["parameters"] == syn.monitor_parameters(CONFIG)


@pytest.mark.parametrize("name", syn.SCENARIO_NAMES)
def test_counts_rates_and_stamps_as_documented(name, bags):
    rec, topics = record(name), bags[name]
    metadata = yaml.safe_load((BAGS / name / "metadata.yaml").read_text())
    meta_counts = {t["topic_metadata"]["name"]: t["message_count"]
                   for t in metadata["rosbag2_bagfile_information"]["topics_with_message_count"]}
    counts = {topic: len(items) for topic, items in topics.items()}
    assert counts == meta_counts == {t: v["count"] for t, v in rec["topics"].items()}
    assert topics[syn.IMU][0][0] == syn.START_NS
    duration = rec["duration_s"]
    shifted = {f[1]: f[2] for f in rec["truth"]["faults"] if f[0] == "hitch_back"}
    for topic, items in topics.items():
        off = [(stamp, m.header.stamp.sec * NS + m.header.stamp.nanosec - stamp)
               for stamp, m in items if m.header.stamp.sec * NS + m.header.stamp.nanosec != stamp]
        if topic == syn.HITCH and shifted:      # the one sample a fault stamped early
            (at, shift), = off
            start, back = next(iter(shifted.items()))
            assert shift == -round(back * NS) and start <= (at - syn.START_NS) / NS < start + 0.2
        else:
            assert not off, topic
        if topic in GNSS:
            continue                              # test_gnss_streams
        per_source = {}
        for stamp, m in items:
            per_source.setdefault(m.header.frame_id, []).append(stamp)
        for stamps in per_source.values():
            period = np.diff(stamps) / NS
            assert np.allclose(period, 1 / RATES[topic]), topic
            assert len(stamps) == pytest.approx(duration * RATES[topic], abs=1), topic


@pytest.mark.parametrize("name", syn.SCENARIO_NAMES)
def test_sensor_conventions_of_the_bridges(name, bags):
    rec, topics = record(name), bags[name]
    vehicle = load_vehicle(CONFIG / rec["vehicle_config"])
    slope = math.radians(rec["inputs"]["side_slope_deg"])
    imu = topics[syn.IMU]
    assert all(m.orientation_covariance[0] == -1.0 and m.header.frame_id == "imu_link"
               for _, m in imu)
    at_rest = [m for stamp, m in imu if stamp < syn.START_NS + 1.5 * NS]
    assert np.mean([m.linear_acceleration.z for m in at_rest]) == pytest.approx(
        G_MPS2 * math.cos(slope), abs=0.02)           # REP 145: gravity included
    assert np.mean([m.linear_acceleration.y for m in at_rest]) == pytest.approx(
        -G_MPS2 * math.sin(slope), abs=0.02)          # left side down
    speed_t = np.array([stamp for stamp, _ in topics[syn.SPEED]])
    speed = [m.twist.linear.x for _, m in topics[syn.SPEED]]
    if rec["inputs"]["manoeuvre"] != "accelerate":
        assert max(speed) == pytest.approx(rec["cruise_speed_mps"], abs=0.1)
    assert speed[0] == speed[-1] == 0.0
    hitch = np.array([(m.wrench.force.x, m.wrench.force.z) for _, m in topics[syn.HITCH]])
    hitch_t = np.array([stamp for stamp, _ in topics[syn.HITCH]])
    working = np.interp(hitch_t, speed_t, speed) > 0.9 * rec["cruise_speed_mps"]
    assert -np.mean(hitch[working, 0]) == pytest.approx(rec["inputs"]["draught_n"], rel=0.05,
                                                        abs=300)
    assert -np.mean(hitch[working, 1]) == pytest.approx(rec["inputs"]["hitch_down_n"], rel=0.05,
                                                        abs=300)
    tires = {g.name for g in vehicle.gears if isinstance(g, Wheel)}
    pressures = topics.get(syn.TIRES, [])
    assert {m.header.frame_id for _, m in pressures} == tires
    glitches = [f[3] for f in rec["truth"]["faults"] if f[0] == "tire_glitch"]
    for _, m in pressures:      # absolute pressure = inflation + standard atmosphere
        if m.fluid_pressure in glitches:
            continue
        assert m.fluid_pressure - 101325.0 == pytest.approx(
            rec["inputs"]["inflation_pa"][m.header.frame_id], abs=2500)


@pytest.mark.parametrize("name", [s.name for s in syn.SCENARIOS if s.gnss])
def test_gnss_streams(name, bags):
    """10 Hz fixes on the field's UTM grid but in the outage; headings once moving, ENU yaw."""
    item, topics = syn.scenario(name), bags[name]
    fixes, headings = topics[syn.FIX], topics[syn.HEADING]
    t = (np.array([stamp for stamp, _ in fixes]) - syn.START_NS) / NS
    gaps = np.diff(t)
    outage = item.outage_s[1] - item.outage_s[0] if item.outage_s else 0.0
    assert np.allclose(gaps[gaps < 0.15], 0.1)
    assert np.allclose(gaps[gaps >= 0.15], outage + 0.1, atol=0.11)
    assert all(m.status.status == 2 and m.header.frame_id == "gnss_link" for _, m in fixes)
    speed = {stamp: m.twist.linear.x for stamp, m in topics[syn.SPEED]}
    first_moving = min(stamp for stamp, v in speed.items() if v >= syn.HEADING_MIN_SPEED_MPS)
    assert headings[0][0] >= first_moving - 0.2 * NS
    yaw = [2 * math.atan2(m.quaternion.z, m.quaternion.w) for _, m in headings]
    assert abs(np.median(yaw[: len(yaw) // 10])) < 0.05    # east (grid east, 1.8 deg off true)
    if item.pattern == "field_day":
        assert min(yaw) < -math.pi / 2 and max(yaw) > math.pi / 2   # and the second west


@pytest.mark.parametrize("name", GAUGED)
def test_gauge_frequencies_invert_through_eq22(name, bags):
    rec = record(name)
    sites = {s.calibration.gauge_id: s for s in
             load_gauge_layout(CONFIG / rec["gauge_layout"]).sites}
    scans = bags[name][syn.GAUGES]
    layout = load_gauge_layout(CONFIG / rec["gauge_layout"])
    assert all(m.header.frame_id == layout.name for _, m in scans)
    dead = {f[2]: syn.START_NS + f[1] * NS for f in rec["truth"]["faults"] if f[0] == "gauge_dies"}
    assert all(list(m.gauge_ids) == [g for g in sites if stamp < dead.get(g, math.inf)]
               for stamp, m in scans)                   # every gauge each scan, but a dead one
    readings = [(stamp, gauge_id, m.depths[i], m.lateral_offsets[i], m.stress[i],
                 m.frequency[i], m.temperature[i])
                for stamp, m in scans for i, gauge_id in enumerate(m.gauge_ids)]
    for _, gauge_id, depth, lateral, stress, frequency, temperature in readings:
        cal = sites[gauge_id].calibration
        assert (depth, lateral) == (cal.depth_m, cal.lateral_m)
        assert frequency == pytest.approx(round(frequency, 2), abs=1e-9)   # 0.01 Hz
        assert temperature == pytest.approx(round(temperature, 1), abs=1e-9)
        assert stress == float(gauge_stress(cal, frequency, temperature))
    peaks = {g: max(r[4] for r in readings if r[1] == g) for g in sites}
    quiet = [r[4] for r in readings if r[0] < syn.START_NS + 2 * NS]
    # no load yet: zero offset (clipped at 2 sd) plus frequency noise and thermal residual
    assert max(abs(q) for q in quiet) < 2 * syn.ZERO_OFFSET_PA + 1.5e3
    assert min(p for g, p in peaks.items() if g not in dead) > 8e3   # every gauge sees the pass


def test_longitudinal_acceleration_rises_while_passing(bags):
    rec = record("seed000_accel")
    imu = bags["seed000_accel"][syn.IMU]
    passes = rec["gauge_passes_s"]
    front = near(imu, passes["front_left"], 0.5, lambda m: m.linear_acceleration.x)
    rear = near(imu, passes["rear_left"], 0.5, lambda m: m.linear_acceleration.x)
    assert 0.05 < front < rear and rear == pytest.approx(0.2, abs=0.03)   # Table 3: 0-0.2


def test_lateral_acceleration_changes_sign_between_the_axles(bags):
    rec = record("seed000_lateral")
    imu = bags["seed000_lateral"][syn.IMU]
    passes = rec["gauge_passes_s"]
    front = near(imu, passes["front_left"], 0.1, lambda m: m.linear_acceleration.y)
    rear = near(imu, passes["rear_left"], 0.1, lambda m: m.linear_acceleration.y)
    assert front == pytest.approx(0.3, abs=0.06) and rear == pytest.approx(-0.3, abs=0.06)
    early = [m.linear_acceleration.y for stamp, m in imu
             if 8 * NS < stamp - syn.START_NS < 12 * NS]
    assert 0.02 < np.max(early) - np.mean(early) < 0.25   # the +-0.04 m/s2 weave, plus noise


def test_expected_risk_levels():
    expected = {name: record(name)["expected_risk"] for name in syn.SCENARIO_NAMES}
    assert expected["seed000_overload"] == "high_risk"
    assert all(expected[n] == "risk" for n in ("seed000_3kmh", "seed000_6kmh", "seed000_9kmh",
                                               "seed000_accel", "seed000_lateral"))
    assert all(record(n)["risk_class_margin"] > 0.05 for n in syn.SCENARIO_NAMES)
    readme = (BAGS / "README.md").read_text()
    for name, level in expected.items():
        assert f"`{name}`" in readme and level.replace("_", " ") in readme


# t170_0kN is the closest to a class bound (0.467 against 0.5) and is checked at the dynamics
# node's 10 Hz; seed000_overload is high risk throughout, 2 Hz suffices (its 0.8 bar patches
# make the model rebuild its kernel often: ~25 ms per sample)
@pytest.mark.parametrize(("name", "rate_hz"), [("seed000_overload", 2.0), ("t170_0kN", 10.0)])
def test_replayed_inputs_give_the_expected_risk(name, rate_hz, bags):
    # the noisy bag through the pipeline's readings assembly and the monitor's model
    rec = record(name)
    vehicle = load_vehicle(CONFIG / rec["vehicle_config"])
    model = syn.monitor_model(CONFIG, syn.scenario(name), rec["parameters"])
    assembler, limiter, worst = ReadingsAssembler(vehicle), RateLimiter(rate_hz), 0
    events = sorted(((stamp, topic, m) for topic in (syn.IMU, syn.SPEED, syn.HITCH, syn.TIRES)
                     for stamp, m in bags[name].get(topic, [])), key=lambda e: e[:2])
    for stamp, topic, m in events:
        t = stamp / NS
        if topic == syn.SPEED:
            assembler.speed(t, m.twist.linear.x)
        elif topic == syn.HITCH:
            assembler.hitch(t, m.wrench.force.x, m.wrench.force.z)
        elif topic == syn.TIRES:
            assembler.tire_pressure(t, m.header.frame_id, m.fluid_pressure)
        elif limiter.due(t):
            a = m.linear_acceleration
            readings, _ = assembler.imu(t, a.x, a.y, a.z)
            worst = max(worst, int(model.evaluate(readings).risk.overall.level))
    assert LEVELS[worst] == rec["expected_risk"]


def test_gauges_are_not_the_monitors_prediction(bags):
    # peak published stress against the monitor model's stress under each line at cruise: the
    # field soil (v = 2.5) and the cell action factor (1.1-1.3) make the gauges read higher
    rec = record("seed000_3kmh")
    model = syn.monitor_model(CONFIG, syn.scenario("seed000_3kmh"), rec["parameters"])
    inputs = rec["inputs"]
    evaluation = model.evaluate(Readings(
        speed_mps=rec["cruise_speed_mps"], drawbar_force_n=inputs["draught_n"],
        drawbar_vertical_n=inputs["hitch_down_n"], inflation_pa=inputs["inflation_pa"]))
    layout = load_gauge_layout(CONFIG / rec["gauge_layout"])
    scans = bags["seed000_3kmh"][syn.GAUGES]
    ratios = []
    for site in layout.sites:
        cal = site.calibration
        peak = max(m.stress[list(m.gauge_ids).index(cal.gauge_id)] for _, m in scans)
        predicted = evaluation.line_stress(layout.gear, site.line, cal.depth_m)
        ratios.append(peak / predicted)
        assert rec["truth"]["gauges"][cal.gauge_id]["peak_published_stress_pa"] == \
            pytest.approx(peak, abs=0.1)
    assert 0.8 < min(ratios) and max(ratios) < 2.0
    assert np.mean(ratios) > 1.15 and np.std(ratios) > 0.03     # biased and scattered


def test_the_faults_scenario_holds_its_faults(bags):
    rec, topics = record("seed000_faults"), bags["seed000_faults"]
    faults = {f[0]: f[1:] for f in rec["truth"]["faults"]}
    start, length = faults["imu_nan"]
    nan = [stamp for stamp, m in topics[syn.IMU] if math.isnan(m.linear_acceleration.x)]
    assert len(nan) == round(length * 100)
    assert (nan[0] - syn.START_NS) / NS == pytest.approx(start, abs=0.011)
    t_glitch, gear, absolute = faults["tire_glitch"]
    glitches = [m for _, m in topics[syn.TIRES] if m.fluid_pressure == absolute]
    assert len(glitches) == 1 and glitches[0].header.frame_id == gear
    t_dead, gauge = faults["gauge_dies"]
    scans = topics[syn.GAUGES]
    assert all(gauge in m.gauge_ids for stamp, m in scans if stamp < syn.START_NS + t_dead * NS)
    assert not any(gauge in m.gauge_ids for stamp, m in scans
                   if stamp >= syn.START_NS + t_dead * NS)


def test_the_liftoff_scenario_lifts_the_front_axle_while_the_rear_carries_the_load(bags):
    rec = record("seed000_liftoff")
    model = syn.monitor_model(CONFIG, syn.scenario("seed000_liftoff"), rec["parameters"])
    inputs = rec["inputs"]
    loads = model.loads(Readings(speed_mps=rec["cruise_speed_mps"],
                                 drawbar_force_n=inputs["draught_n"],
                                 drawbar_vertical_n=inputs["hitch_down_n"],
                                 inflation_pa=inputs["inflation_pa"]))
    front = [i for i, g in enumerate(model.vehicle.gears) if g.name.startswith("front")]
    rear = [i for i, g in enumerate(model.vehicle.gears) if g.name.startswith("rear")]
    assert all(loads.total_n[i] < 1e3 for i in front)
    assert all(loads.total_n[i] > 60e3 for i in rear)
    assert rec["expected_risk"] == "high_risk"
