"""The whole estimation graph over DDS against the physics core called directly.

dynamics, stress and comparator run as their own processes (the installed executables with
config/params/monitor.yaml); this process feeds IMU at 100 Hz, speed, hitch force and tire
pressure at 10 Hz and nine gauges at 25 Hz, and checks every output against CompactionModel and
ReadingsAssembler built from the same YAML files and fed the same samples.

The nodes run with ``lossless:=true`` (reliable keep-all QoS, the replay setting) on top of
monitor.yaml: best-effort sensor QoS drops samples when a node is descheduled on this shared
2-core machine, and the reference cannot know which. The slow sensors are published 50 ms off
the 10 Hz output grid and the gauges 10 ms or more off it.
"""
import dataclasses
import math
import re

import numpy as np
import pytest

from soilcomp_ros.graph import resolve_config
from soilcomp_ros.msg import RunningGearLoad
from soilcomp_ros.nodes.common import STALE
from soilcomp_ros.physics.gauge import load_gauge_layout
from soilcomp_ros.physics.vehicle import Track
from soilcomp_ros.pipeline.gauges import GaugePredictor
from soilcomp_ros.pipeline.readings import RateLimiter
from test.nodes.graph_harness import (
    MS,
    NS,
    Harness,
    NodeProcesses,
    key,
    monitor_params,
    reference_assembler,
    reference_model,
    run,
    schedule,
    stamp,
)

NODES = ("dynamics", "stress", "comparator")
SENSORS = ["/vehicle/imu", "/vehicle/ground_speed", "/vehicle/hitch_force",
           "/vehicle/tire_pressure", "/soil/earth_pressure"]
OUTPUTS = ["/soilcomp/loads", "/soilcomp/contact_patches", "/soilcomp/stress_profiles",
           "/soilcomp/risk", "/soilcomp/gauge_prediction"]
RTOL = 1e-9        # float64 all the way: loads, patch geometry
STRESS_RTOL = 1e-5  # the Frohlich kernels are float32: summation order may differ per process
LOSSLESS = ["lossless:=true"]


@pytest.fixture
def harness(ros):
    h = Harness()
    yield h
    h.close()


@pytest.fixture(scope="module")
def model():
    return reference_model()


class Reference:
    """The physics core and input pipeline fed the same samples in the same order."""

    def __init__(self, model, layout=None):
        self.model = model
        self.assembler = reference_assembler(model)
        self.rate = RateLimiter(monitor_params("dynamics")["publish_rate"])
        self.readings = {}          # stamp key -> (Readings, degraded reason) of every IMU
        self.due = []               # stamp keys of the IMU samples that give outputs
        self.compare_from = 0       # index in due of the first output to check
        self.predictor = GaugePredictor(model, layout, monitor_params("comparator")[
            "agreement_window"]) if layout else None
        self.gauge_stamps = {}      # (gauge id, stamp s) -> stamp key of the gauge readings
        self.predicted = {}         # (gauge id, stamp key) -> predicted stress (Pa) or NaN

    def feed(self, ns, kind, values):
        s = stamp(ns).sec + stamp(ns).nanosec * 1e-9      # as the nodes read a stamp
        if kind == "imu":
            readings, degraded = self.assembler.imu(s, *values)
            readings = dataclasses.replace(readings, inflation_pa=dict(readings.inflation_pa))
            self.readings[key(stamp(ns))] = (readings, degraded)
            if self.rate.due(s):
                self.due.append(key(stamp(ns)))
                if self.predictor:
                    patches = self.model.loads_and_patches(readings)[1]
                    self._compared(self.predictor.set_patches(patches, stamp_s=s))
        elif kind == "speed":
            assert self.assembler.speed(s, *values) is None
            if self.predictor:
                self._compared(self.predictor.speed(s, abs(values[0])))
        elif kind == "hitch":
            assert self.assembler.hitch(s, *values) is None
        elif kind == "tire":
            assert self.assembler.tire_pressure(s, *values) is None
        elif kind == "gauges" and self.predictor:
            for gauge_id, *reading in values[0]:
                self.gauge_stamps[(gauge_id, s)] = key(stamp(ns))
                self._compared(self.predictor.reading(gauge_id, s, *reading))

    def _compared(self, comparisons):
        for c in comparisons:
            self.predicted[(c.gauge_id, self.gauge_stamps[(c.gauge_id, c.stamp_s)])] = \
                c.predicted_pa


def warm_up(harness, reference, model, sim_ns=None) -> int:
    """Feed standstill samples until every output flows; return the last stamp (ns).

    Discovery seen from this side (matched counts) does not mean that the nodes' readers have
    matched our writers yet: samples published before are lost. At standstill a lost sample
    changes nothing the checked outputs depend on (the odometer stays at 0); the outputs of
    the warm-up are not checked.
    """
    chunk = schedule(model, 0.5, speed_mps=0.0, imu_start_s=0.0)
    flowing = 0
    for _ in range(30):
        start_ns = harness.now_ns() if sim_ns is None else sim_ns
        sim_ns = run(harness, chunk, start_ns, sim_ns is not None, reference.feed) + 10 * MS
        flowing = flowing + 1 if all(harness.received[t] for t in OUTPUTS[:4]) else 0
        if flowing == 2:
            reference.compare_from = len(reference.due)
            return sim_ns
    raise AssertionError(f"the graph does not answer: {harness.counts()}")


def assert_loads(msg, model, readings, degraded):
    loads = model.loads(readings)
    assert [g.name for g in msg.gears] == list(model.vehicle.gear_names)
    for i, (gear, out) in enumerate(zip(model.vehicle.gears, msg.gears, strict=True)):
        kind = RunningGearLoad.TRACK if isinstance(gear, Track) else RunningGearLoad.WHEEL
        assert out.kind == kind
        for field, expected in [("static_load", loads.static_n), ("drawbar_transfer",
                                loads.drawbar_n), ("longitudinal_transfer", loads.longitudinal_n),
                                ("lateral_transfer", loads.lateral_n),
                                ("vertical_transfer", loads.vertical_n),
                                ("total_load", loads.total_n),
                                ("lateral_shift", loads.lateral_shift_m)]:
            assert getattr(out, field) == pytest.approx(expected[i], rel=RTOL, abs=1e-9), field
    assert msg.degraded == bool(degraded) and msg.degraded_reason == degraded
    return loads


def assert_patches(msg, model, loads, readings):
    patches = model.patches(loads.total_n, loads.lateral_shift_m, loads.longitudinal_shift_m,
                            readings.inflation_pa)
    for gear, out, patch, i in zip(model.vehicle.gears, msg.patches, patches,
                                   range(len(patches)), strict=True):
        assert out.gear_name == gear.name and out.model == patch.model
        for field, expected in [("area", patch.area_m2), ("length", patch.length_m),
                                ("width", patch.width_m), ("mean_stress", patch.mean_stress_pa),
                                ("peak_stress", patch.peak_stress_pa),
                                ("sinkage", patch.sinkage_m), ("load", loads.total_n[i]),
                                ("lateral_shift", loads.lateral_shift_m[i]),
                                ("longitudinal_shift", loads.longitudinal_shift_m[i])]:
            assert getattr(out, field) == pytest.approx(expected, rel=RTOL, abs=1e-12), field
        pressure = math.nan if isinstance(gear, Track) else readings.inflation_pa[gear.name]
        assert out.inflation_pressure == pytest.approx(pressure, nan_ok=True)
    return patches


def assert_profiles(msg, profiles):
    expected = [*profiles.per_gear, profiles.vehicle]
    assert [p.name for p in msg.profiles] == [p.name for p in expected]
    for out, ref in zip(msg.profiles, expected, strict=True):
        np.testing.assert_allclose(out.depths, ref.depths_m, rtol=STRESS_RTOL)
        np.testing.assert_allclose(out.lateral_offsets, ref.lateral_m, rtol=STRESS_RTOL, atol=1e-12)
        np.testing.assert_allclose(out.vertical_stress, ref.vertical_pa.ravel(), rtol=STRESS_RTOL,
                                   atol=1e-6)
        np.testing.assert_allclose(out.mean_normal_stress, ref.mean_normal_pa.ravel(),
                                   rtol=STRESS_RTOL, atol=1e-6)
        assert out.concentration_factor == ref.concentration_factor


def assert_risk(msg, model, risk, degraded):
    def same(out, ref, name):
        assert out.name == name and out.level == int(ref.level)
        assert out.worst_depth == pytest.approx(ref.worst_depth_m, rel=STRESS_RTOL)
        assert out.worst_ratio == pytest.approx(ref.worst_ratio, rel=STRESS_RTOL)
        assert out.worst_stress == pytest.approx(ref.worst_stress_pa, rel=STRESS_RTOL)

    same(msg.overall, risk.overall, "overall")
    assert [g.name for g in msg.gears] == list(risk.per_gear)
    for out, (name, ref) in zip(msg.gears, risk.per_gear.items(), strict=True):
        same(out, ref, name)
    np.testing.assert_allclose(msg.strength_depths, model.strength.depths_m)
    np.testing.assert_allclose(msg.precompression_stress, model.strength.pc_pa)
    assert msg.risk_classes == monitor_params("comparator")["risk_classes"]
    assert msg.degraded == bool(degraded) and msg.degraded_reason == degraded


def check_outputs(harness, reference, model):
    """Every output of the graph after the warm-up equals the physics core's for its stamp."""
    by_stamp = {t: {key(m.header.stamp): m for m in harness.received[t]} for t in OUTPUTS[:4]}
    checked = reference.due[reference.compare_from:]
    for topic in OUTPUTS[:4]:
        stamps = set(by_stamp[topic])
        assert stamps <= set(reference.due), f"{topic}: stamps of no due IMU sample"
        assert len(harness.received[topic]) == len(stamps), f"{topic}: duplicate stamps"
        assert set(checked) <= stamps, f"{topic}: {len(set(checked) - stamps)} outputs missing"
    for t in checked:
        readings, degraded = reference.readings[t]
        loads = assert_loads(by_stamp["/soilcomp/loads"][t], model, readings, degraded)
        patches = assert_patches(by_stamp["/soilcomp/contact_patches"][t], model, loads,
                                 readings)
        profiles = model.profiles(patches)
        assert_profiles(by_stamp["/soilcomp/stress_profiles"][t], profiles)
        assert_risk(by_stamp["/soilcomp/risk"][t], model, model.risk(profiles), degraded)


def test_graph_outputs_equal_the_physics_core_on_the_same_inputs(harness, model, tmp_path):
    layout = load_gauge_layout(resolve_config(monitor_params("comparator")["gauge_layout"]))
    nodes = NodeProcesses(NODES, tmp_path, args=LOSSLESS)
    try:
        harness.wait_matched(SENSORS, OUTPUTS)
        reference = Reference(model, layout)
        warm_up(harness, reference, model)
        run(harness, schedule(model, 3.9, layout.sites), harness.now_ns(), on_event=reference.feed)
        wait_for_every_risk(harness, reference, nodes)
        assert nodes.alive(), nodes.output()
        assert len(reference.due) - reference.compare_from == 36   # 10 Hz over 3.6 s of IMU
        check_outputs(harness, reference, model)
        check_gauges(harness, reference, layout)
    finally:
        codes = nodes.stop()
    assert codes == [0, 0, 0], nodes.output()


def check_gauges(harness, reference, layout):
    """Gauge predictions: stamps of the readings, values of the Frohlich sum at each gauge."""
    predictions = harness.received["/soilcomp/gauge_prediction"]
    expected = {k: p for k, p in reference.predicted.items() if not math.isnan(p)}
    assert len(expected) >= 50                        # the rear-left tire passed the gauges
    got = {(g, key(m.header.stamp)): s for m in predictions
           for g, s in zip(m.gauge_ids, m.stress, strict=True)}
    assert len(got) == sum(len(m.gauge_ids) for m in predictions) and set(got) == set(expected)
    assert len({key(m.header.stamp) for m in predictions}) == len(predictions)  # one per scan
    for k, stress in got.items():
        assert stress == pytest.approx(expected[k], rel=STRESS_RTOL), k
    # the running agreement per gauge counts every prediction (diagnostics come once a second)
    counts = {s.calibration.gauge_id: sum(g == s.calibration.gauge_id for g, _ in got)
              for s in layout.sites}

    def agreement_counts():
        statuses = {g: harness.checks(f"comparator: gauge {g}") for g in counts}
        return {g: int(s[-1].values["n"]) for g, s in statuses.items() if s}
    harness.wait_for(lambda: agreement_counts() == counts, 3.0,
                     lambda: f"gauge counts {agreement_counts()} != {counts}")


def wait_for_every_risk(harness, reference, nodes) -> None:
    """Wait for a risk for every sample due after the warm-up; else fail with logs and stacks.

    Samples of the warm-up may be lost between two nodes whose reader and writer had not
    matched yet (durability volatile): the harness matching the nodes says nothing of that.
    """
    due = set(reference.due[reference.compare_from:])

    def missing():
        return due - {key(m.header.stamp) for m in harness.received["/soilcomp/risk"]}

    harness.wait_for(lambda: not missing(), 5.0,
                     lambda: f"risk for {len(missing())} of the {len(due)} samples due after "
                     f"the warm-up: {harness.counts()}; nodes alive: {nodes.alive()}; their "
                     f"logs:\n{nodes.output(stacks=True)[-8000:]}")


def test_sim_time_stamps_and_staleness_follow_clock(harness, model, tmp_path):
    nodes = NodeProcesses(NODES, tmp_path, use_sim_time=True, args=LOSSLESS)
    try:
        harness.wait_matched(SENSORS[:4] + ["/clock"], OUTPUTS[:4])
        reference = Reference(model)
        sim_ns = warm_up(harness, reference, model, sim_ns=5000 * NS)  # far from wall time
        harness.statuses.clear()
        fed_from_s = sim_ns / NS + 1.0
        sim_ns = run(harness, schedule(model, 1.5), sim_ns, True, reference.feed) + 10 * MS
        # the hitch falls silent: stale after hitch_timeout of sample time
        no_hitch = [e for e in schedule(model, 1.5, imu_start_s=0.0) if e[1] != "hitch"]
        sim_ns = run(harness, no_hitch, sim_ns, True, reference.feed)
        wait_for_every_risk(harness, reference, nodes)
        fed = [s for s in harness.statuses if s.stamp_s >= fed_from_s]
        check_outputs(harness, reference, model)
        # the IMU falls silent while /clock runs on: STALE after imu_timeout of sim time
        for k in range(1, 16):
            harness.clock(sim_ns + 100 * MS * k)
            harness.speed(sim_ns + 100 * MS * k, 0.0)
            time_out = harness.checks("dynamics: imu", STALE, "last valid sample is")
            if time_out:
                break
            import time
            time.sleep(0.1)
        status = harness.wait_check("dynamics: imu", STALE, "last valid sample is", 3.0)
        last_ns = sim_ns + 100 * MS * k
        assert nodes.alive(), nodes.output()
    finally:
        codes = nodes.stop()
    assert codes == [0, 0, 0], nodes.output()
    assert "timeout 0.5 s" in status.message
    # while fed with sim stamps, the IMU was never stale; the silent hitch was, in sim seconds
    assert fed and not [s for s in fed if s.name == "dynamics: imu" and s.level == STALE]
    risks = harness.received["/soilcomp/risk"]
    assert not any(m.degraded for m in risks[-25:-15])
    degraded = [m.degraded_reason for m in risks[-5:]]
    assert all(re.search(r"hitch_force: last valid sample is 1\.[0-9]+ s old", r) for r in degraded)
    # /diagnostics is stamped with sim time
    stamps = [s.stamp_s for s in harness.statuses]
    assert stamps and all(5000 <= s <= last_ns / NS + 2 for s in stamps)


def test_a_clock_reset_is_reported_and_the_graph_starts_afresh(harness, model, tmp_path):
    nodes = NodeProcesses(NODES, tmp_path, use_sim_time=True, args=LOSSLESS)
    try:
        harness.wait_matched(SENSORS[:4] + ["/clock"], OUTPUTS[:4])
        reference = Reference(model)
        sim_ns = warm_up(harness, reference, model, sim_ns=5000 * NS)
        run(harness, schedule(model, 1.0), sim_ns, True)
        # the bag starts again: /clock and every stamp go back 60 s
        before = len(harness.received["/soilcomp/risk"])    # more may still be on the way
        again_ns = sim_ns - 60 * NS
        run(harness, schedule(model, 1.5), again_ns, True)
        for topic in ("dynamics: clock", "comparator: clock"):
            status = harness.wait_check(topic, 1, "clock went back by", 5.0)
            assert "every sample before it forgotten" in status.message

        def stamps():
            return [m.header.stamp.sec * NS + m.header.stamp.nanosec
                    for m in harness.received["/soilcomp/risk"][before:]]
        harness.wait_for(lambda: sum(s < sim_ns - 30 * NS for s in stamps()) >= 10, 5.0,
                         "verdicts after the reset")
        late = next(i for i, s in enumerate(stamps()) if s < sim_ns - 30 * NS)
        assert all(again_ns <= s < again_ns + 2 * NS for s in stamps()[late:]), \
            "after the first verdict of the new run, only verdicts of the new run"
        risks = harness.received["/soilcomp/risk"][before + late:]
        assert not any(m.degraded for m in risks[3:])   # the inputs fresh again, not rejected
        assert nodes.alive(), nodes.output()
    finally:
        codes = nodes.stop()
    assert codes == [0, 0, 0], nodes.output()
