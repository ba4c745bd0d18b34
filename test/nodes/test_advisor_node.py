"""advisor node and the comparator's soil moisture, their own processes, fed over DDS.

Both run on the pedotransfer soil (config/soils/seed000_black_soil_pedotransfer.yaml: Pc from
Severiano et al. 2013 of matric suction) with lossless QoS. The advice is checked against the
physics core on the same operating point, its timing (once per advice_period of sample time,
at once when an input changes), a sample not assessed, and soil moisture moving the Pc of the
verdict and of the advice alike, bad readings rejected with the reason.
"""
import math

import numpy as np
import pytest

from soilcomp_ros.msg import Advice, ContactPatches, GearAdvice, RiskAssessment
from soilcomp_ros.nodes import advice_msg, convert
from soilcomp_ros.nodes.common import ERROR
from soilcomp_ros.physics.advice import AdviceReason, Advisor
from soilcomp_ros.physics.loads import Readings
from soilcomp_ros.physics.risk import RiskLevel
from soilcomp_ros.physics.soil import pc_severiano_2013, suction_for_pc
from soilcomp_ros.pipeline.chain import Estimate, StressEstimate
from soilcomp_ros.pipeline.params import build_model
from test.nodes.graph_harness import NS, Harness, NodeProcesses, monitor_params, stamp

SOIL = "soils/seed000_black_soil_pedotransfer.yaml"
PATCHES, PROFILES = "/soilcomp/contact_patches", "/soilcomp/stress_profiles"
ADVICE, RISK = "/soilcomp/advice", "/soilcomp/risk"
INPUTS = [PATCHES, PROFILES, "/vehicle/ground_speed", "/vehicle/hitch_force", "/soil/moisture"]
SPEED_MPS, HITCH_DOWN_N = 1.5, 20e3


@pytest.fixture(scope="module")
def model():
    return build_model({**monitor_params("advisor"), "soil_config": SOIL})


class Stamps:
    """Sample times for the tests: each starts well after the last one used (s apart)."""

    def __init__(self):
        self.last = 0

    def fresh(self, harness, gap_s=3.0) -> int:
        self.last = max(harness.now_ns(), self.last + round(gap_s * NS))
        return self.last


@pytest.fixture(scope="module")
def stamps():
    return Stamps()


@pytest.fixture(scope="module")
def graph(ros, tmp_path_factory, model, stamps):
    nodes = NodeProcesses(["comparator", "advisor"], tmp_path_factory.mktemp("advisor"),
                          args=["lossless:=true", f"soil_config:={SOIL}"])
    harness = Harness()
    try:
        harness.wait_matched(INPUTS, [ADVICE, RISK])
        harness.wait_for(lambda: advised(harness, model, stamps), 30.0, "first advice")
        yield nodes, harness
    finally:
        codes = nodes.stop()
        harness.close()
    assert codes == [0, 0], nodes.output()


def working(model, inflation=None):
    return Readings(speed_mps=SPEED_MPS, drawbar_force_n=30e3, drawbar_vertical_n=HITCH_DOWN_N,
                    inflation_pa=inflation or {g.name: g.inflation_pa
                                               for g in model.vehicle.gears})


def patches_msg(model, ns, readings) -> tuple[ContactPatches, list]:
    loads, patches = model.loads_and_patches(readings)
    estimate = Estimate(ns / NS, loads, patches, readings.inflation_pa)
    msg = convert.patches_msg(convert.header(ns / NS, "base_footprint"), model.vehicle, estimate)
    msg.header.stamp = stamp(ns)
    return msg, patches


def sample(harness, model, ns, readings=None, inputs=True):
    """Publish speed and hitch force just before ``ns``, then patches and profiles at ``ns``."""
    readings = readings or working(model)
    if inputs:
        harness.speed(ns - NS // 20, readings.speed_mps)
        harness.hitch(ns - NS // 20, -readings.drawbar_force_n, -readings.drawbar_vertical_n)
    msg, patches = patches_msg(model, ns, readings)
    profiles = model.profiles(patches)
    stress = StressEstimate(ns / NS, [*profiles.per_gear, profiles.vehicle])
    harness.publish(PROFILES, convert.profiles_msg(msg.header, stress))
    harness.publish(PATCHES, msg)
    return msg


def advised(harness, model, stamps) -> bool:
    ns = stamps.fresh(harness)
    sample(harness, model, ns)
    harness.wait_for(lambda: harness.stamped(RISK, ns), 5.0, "a verdict")
    return bool(harness.stamped(ADVICE, ns))


def test_advice_equals_the_physics_core_on_the_same_point(h, model, stamps):
    ns = stamps.fresh(h)
    msg = sample(h, model, ns)
    out = h.wait_stamped(ADVICE, ns)
    _, point, _, _ = advice_msg.point_from_msg(msg, model.vehicle)
    point = type(point)(point.load_n, point.lateral_shift_m, point.longitudinal_shift_m,
                        point.inflation_pa, SPEED_MPS, point.patches, HITCH_DOWN_N)
    expected = Advisor(model, "terranimo", 0.3).advise(point)
    assert not out.not_assessed_reason and not out.degraded
    assert out.level == int(expected.level)
    assert out.worst_ratio == pytest.approx(expected.worst_ratio, rel=1e-6)
    assert out.speed == pytest.approx(SPEED_MPS) and out.site_load == pytest.approx(HITCH_DOWN_N)
    assert out.load_site == "hitch" and out.pc_source == "severiano_2013"
    assert out.suction == pytest.approx(3e3)                  # the soil description's
    for got, want in zip(out.gears, expected.gears, strict=True):
        assert got.name == want.name and got.reason == int(want.reason)
        assert got.max_load_no_risk == pytest.approx(want.max_load_n[RiskLevel.NO_RISK],
                                                     rel=1e-6)
        assert got.max_load_risk == pytest.approx(want.max_load_n[RiskLevel.RISK], rel=1e-6)
        if want.has_inflation_advice:
            assert got.advised_inflation == pytest.approx(want.advised_inflation_pa)
            assert got.min_inflation == pytest.approx(want.allowed.low_pa)
    assert out.summary[0].startswith("Overall") and len(out.summary) >= 2
    assert (out.load_change_no_risk == pytest.approx(
        expected.load_change_n[RiskLevel.NO_RISK], rel=1e-6)
        or math.isnan(out.load_change_no_risk))


def test_advice_once_per_period_and_at_once_when_an_input_changes(h, model, stamps):
    start = stamps.fresh(h)
    for k in range(21):                       # 2 s of samples at 10 Hz, the same inputs
        sample(h, model, start + k * NS // 10, inputs=k == 0)
    h.wait_for(lambda: h.stamped(ADVICE, start + 2 * NS), 10.0, "the advice at 2 s")
    stamped = sorted(m.header.stamp.sec * NS + m.header.stamp.nanosec
                     for m in h.received[ADVICE] if m.header.stamp.sec >= start // NS)
    assert stamped == [start, start + NS, start + 2 * NS]
    # the rear tires let down to 0.8 bar: a change of the inputs, advised at once (once the
    # advice_min_gap of 0.25 s since the last advice is over)
    soft = {g.name: 0.8e5 for g in model.vehicle.gears}
    ns = start + 2 * NS + 3 * NS // 10
    sample(h, model, ns, working(model, soft), inputs=False)
    out = h.wait_stamped(ADVICE, ns)
    assert [g.inflation for g in out.gears] == pytest.approx([0.8e5] * 4)


def test_a_sample_not_assessed_gives_advice_not_assessed_with_the_reason(h, model, stamps):
    ns = stamps.fresh(h)
    msg = ContactPatches(not_assessed_reason="sample rejected: imu: ax is nan")
    msg.header.stamp, msg.header.frame_id = stamp(ns), "base_footprint"
    h.publish(PATCHES, msg)
    out = h.wait_stamped(ADVICE, ns)
    assert out.level == RiskAssessment.NOT_ASSESSED and not out.gears
    assert out.not_assessed_reason == "sample rejected: imu: ax is nan"
    assert out.summary == ["No advice: sample rejected: imu: ax is nan."]
    assert math.isnan(out.worst_ratio)


def test_soil_moisture_moves_the_pc_of_the_verdict_and_the_advice(h, model, stamps):
    ns = stamps.fresh(h)
    depths, suction = [0.2, 0.8], [12e3, 40e3]
    h.moisture(ns - NS // 10, depths, suction)
    sample(h, model, ns)
    risk, advice = h.wait_stamped(RISK, ns), h.wait_stamped(ADVICE, ns)
    pc = pc_severiano_2013(0.15, suction)
    assert list(risk.strength_depths) == depths
    assert list(risk.precompression_stress) == pytest.approx(pc)
    # the advice reads the same Pc, and the suction that gives it at its limiting depth
    assert advice.pc == pytest.approx(np.interp(advice.limiting_depth, depths, pc))
    assert advice.suction == pytest.approx(float(suction_for_pc(advice.pc, 0.15,
                                                                model="severiano_2013")))
    # a reading out of range is rejected by both, with the reason; the last one's Pc holds
    h.moisture(ns + NS // 10, [0.3], [200.0])
    for node in ("comparator", "advisor"):
        status = h.wait_check(f"{node}: soil_moisture", ERROR, "0.2 kPa at 0.3 m outside the "
                              "plausible range [1, 1500] kPa")
        assert int(status.values["rejected"]) == 1
    later = ns + NS // 5
    sample(h, model, later, inputs=False)
    assert list(h.wait_stamped(RISK, later).precompression_stress) == pytest.approx(pc)
    # 900 s on, the reading is stale: the soil description's Pc again
    stale = ns + 1000 * NS
    sample(h, model, stale)
    assert list(h.wait_stamped(RISK, stale).precompression_stress) == \
        pytest.approx(model.strength.pc_pa)
    assert h.wait_stamped(ADVICE, stale).suction == pytest.approx(3e3)
    stamps.last = stale


def test_messages_carry_the_reason_codes_of_the_physics():
    assert {r.name: int(r) for r in AdviceReason} == {
        name: getattr(GearAdvice, name) for name in AdviceReason.__members__}
    assert Advice().level == 0
