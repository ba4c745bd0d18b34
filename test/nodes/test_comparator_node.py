"""comparator node, its own process, fed stress profiles, patches, speed and gauges over DDS.

One process serves the module (monitor.yaml, lossless QoS so that a single bad message cannot
be lost on the way). Every stress profile gives a verdict: NOT_ASSESSED, with the reason, when
the profiles are unusable.
"""
import math
import time

import numpy as np
import pytest
from rclpy.serialization import serialize_message

from soilcomp_ros.msg import EarthPressureScan, RiskAssessment, StressProfile
from soilcomp_ros.nodes import convert
from soilcomp_ros.nodes.common import ERROR, WARN
from soilcomp_ros.pipeline.chain import StressEstimate
from test.nodes.graph_harness import (
    Harness,
    NodeProcesses,
    instant_patches,
    reference_model,
    run_node,
)

PROFILES, PATCHES, RISK = "/soilcomp/stress_profiles", "/soilcomp/contact_patches", "/soilcomp/risk"
INPUTS = [PROFILES, PATCHES, "/vehicle/ground_speed", "/soil/earth_pressure"]


@pytest.fixture(scope="module")
def model():
    return reference_model()


@pytest.fixture(scope="module")
def graph(ros, tmp_path_factory, model):
    nodes = NodeProcesses(["comparator"], tmp_path_factory.mktemp("comparator"),
                          args=["lossless:=true"])
    harness = Harness()
    try:
        harness.wait_matched(INPUTS, [RISK, "/soilcomp/gauge_prediction"])
        harness.wait_for(lambda: answered(harness, model), 20.0, "first risk")
        yield nodes, harness
    finally:
        codes = nodes.stop()
        harness.close()
    assert codes == [0], nodes.output()


def instant(model, ns, degraded="", accel_y=0.8):
    """Return (patches message, profiles message, physics profiles) of one instant at ``ns``."""
    patches_msg, patches = instant_patches(model, ns, degraded, accel_y)
    profiles = model.profiles(patches)
    stress = StressEstimate(ns * 1e-9, [*profiles.per_gear, profiles.vehicle], degraded)
    return patches_msg, convert.profiles_msg(patches_msg.header, stress), profiles


def answered(harness, model, timeout_s=0.3) -> bool:
    ns = harness.now_ns()
    harness.publish(PROFILES, instant(model, ns)[1])
    time.sleep(timeout_s)
    return bool(harness.stamped(RISK, ns))


def risk_at(harness, ns):
    return harness.wait_stamped(RISK, ns)


def not_assessed_at(harness, ns, message=""):
    """Check that the verdict stamped ``ns`` is NOT_ASSESSED everywhere, naming ``message``."""
    out = risk_at(harness, ns)
    levels = [out.overall.level, *(g.level for g in out.gears)]
    assert levels == [RiskAssessment.NOT_ASSESSED] * len(levels), levels
    assert message in out.overall.reason.lower(), out.overall.reason
    return out


def test_risk_equals_the_physics_core_with_the_input_stamp(h, model):
    ns = h.now_ns()
    _, msg, profiles = instant(model, ns, accel_y=-2.0)
    h.publish(PROFILES, msg)
    out = risk_at(h, ns)
    expected = model.risk(profiles)
    assert out.overall.level == int(expected.overall.level) and not out.degraded
    assert out.overall.worst_ratio == pytest.approx(expected.overall.worst_ratio, rel=1e-5)
    assert out.overall.worst_depth == pytest.approx(expected.overall.worst_depth_m)
    assert [g.name for g in out.gears] == list(model.vehicle.gear_names)
    assert [g.level for g in out.gears] == [int(a.level) for a in expected.per_gear.values()]
    np.testing.assert_allclose(out.precompression_stress, model.strength.pc_pa)


def test_degraded_profiles_give_degraded_risk_and_a_warning(h, model):
    reason = "tire_pressure[rear_left]: no valid sample before this one: nominal inflation"
    ns = h.now_ns()
    h.publish(PROFILES, instant(model, ns, degraded=reason)[1])
    out = risk_at(h, ns)
    assert out.degraded and out.degraded_reason == reason
    h.wait_check("comparator: risk", WARN, f"verdicts degraded: {reason}")


def test_unknown_gauge_and_nan_gauge_stress_are_reported(h, model):
    ns = h.now_ns()
    h.gauges(ns, [("gauge_99cm_nowhere", 0.99, 0.0, 5e4)])
    h.wait_check("comparator: earth_pressure", WARN, "'gauge_99cm_nowhere' is not in the layout")
    h.gauges(ns, [("gauge_20cm_mid", 0.2, 0.0, math.nan)])
    status = h.wait_check("comparator: gauge gauge_20cm_mid", ERROR, "stress nan")
    assert int(status.values["rejected"]) >= 1


def test_a_truncated_gauge_scan_is_dropped_and_the_next_one_read(h, model):
    reading = EarthPressureScan(gauge_ids=["gauge_20cm_mid"], depths=[0.2], stress=[5e4],
                                lateral_offsets=[0.0], frequency=[0.0], temperature=[0.0])
    h.publish("/soil/earth_pressure", serialize_message(reading)[:30])   # raw CDR bytes
    h.gauges(h.now_ns(), [("gauge_99cm_nowhere", 0.99, 0.0, 5e4)])   # the next one is read
    h.wait_check("comparator: earth_pressure", WARN, "'gauge_99cm_nowhere' is not in the layout")


def test_a_gauge_that_sends_nothing_is_stale_by_name(h, model):
    status = h.wait_check("comparator: gauge gauge_30cm_outer", 3, "no valid sample")
    assert "left out of the agreement" in status.message
    summary = h.wait_check("comparator: gauges", WARN, "STALE")
    assert "gauge_30cm_outer" in summary.message


def test_nan_speed_and_time_going_backwards_are_ignored(h, model):
    ns = h.now_ns()
    h.speed(ns, math.nan)
    h.speed(ns - 10**9, 3.0)
    h.speed(ns, math.inf)
    assert answered(h, model, 1.0)


@pytest.mark.parametrize("change, message", [
    ("nan", "nan"),
    ("inf", "inf"),
    ("negative", "-100000"),
    ("size", "stresses for"),
])
def test_nan_inf_and_out_of_range_profiles_are_not_assessed(h, model, change, message):
    ns = h.now_ns()
    msg = instant(model, ns)[1]
    vehicle = msg.profiles[-1]
    stress = np.array(vehicle.vertical_stress)
    if change == "nan":
        stress[7] = math.nan
    elif change == "inf":
        stress[7] = math.inf
    elif change == "negative":
        stress[7] = -1e5
    else:
        stress = stress[:-3]
    vehicle.vertical_stress = stress
    h.publish(PROFILES, msg)
    not_assessed_at(h, ns, message)
    h.wait_check("comparator: risk", WARN, "not assessed")
    assert answered(h, model, 1.0)


@pytest.mark.parametrize("change", ["empty", "renamed", "missing"])
def test_profiles_for_the_wrong_gears_are_not_assessed(h, model, change):
    ns = h.now_ns()
    msg = instant(model, ns)[1]
    if change == "empty":
        msg.profiles = []
    elif change == "renamed":
        msg.profiles = [StressProfile(**{f: getattr(p, f) for f in (
            "depths", "lateral_offsets", "vertical_stress", "mean_normal_stress",
            "concentration_factor")}, name=f"other_{p.name}") for p in msg.profiles]
    else:
        msg.profiles = list(msg.profiles[1:])
    h.publish(PROFILES, msg)
    not_assessed_at(h, ns, "stress profiles for" if change != "empty" else "")
    assert answered(h, model, 1.0)


def test_profiles_not_assessed_upstream_give_a_verdict_not_assessed(h, model):
    ns = h.now_ns()
    msg = instant(model, ns)[1]
    msg.profiles, msg.not_assessed_reason = [], "sample rejected: imu: ax is nan"
    h.publish(PROFILES, msg)
    not_assessed_at(h, ns, "ax is nan")


def test_patches_for_the_wrong_gears_and_truncated_ones_leave_the_node_answering(h, model):
    ns = h.now_ns()
    msg = instant(model, ns)[0]
    msg.patches = list(reversed(msg.patches))
    h.publish(PATCHES, msg)
    h.publish(PATCHES, serialize_message(instant(model, ns)[0])[:200])   # raw bytes, cut short
    h.publish(PATCHES, instant(model, ns)[0])
    assert answered(h, model, 1.0)


def test_a_repeated_gauge_reading_does_not_stop_the_node(h, model):
    ns = h.now_ns()
    h.publish(PATCHES, instant(model, ns)[0])
    h.speed(ns, 1.0)
    for _ in range(2):                               # the same reading twice (a resent sample)
        h.gauges(ns + 10**6, [("gauge_20cm_mid", 0.2, 0.0, 5e4)])
    h.speed(ns + 10**8, 1.0)                         # speed and loads after the readings
    h.publish(PATCHES, instant(model, ns + 10**8)[0])   # complete them
    assert answered(h, model, 1.0)


@pytest.mark.parametrize("args, names", [
    (["gauge_layout:=/nonexistent/gauges.yaml"], "/nonexistent/gauges.yaml"),
    (["agreement_window:=1000.0"], "agreement_window"),
    (["risk_classes:=lenient"], "risk_classes"),
    (["gauge_layout:={bad}"], "gauges[0]"),
])
def test_malformed_config_exits_with_a_clear_message(tmp_path, args, names):
    bad = tmp_path / "bad_gauges.yaml"
    bad.write_text('name: x\ngear: rear_left\nalong_track: "30 m"\nlines: {mid: "0 m"}\n'
                   'gauges:\n  - {id: g, channel: 99, line: mid, depth: "10 cm", '
                   'k_mpa_per_hz2: 2.8e-7, f0_hz: 1800.0, kt_mpa_per_degc: 0.0, t0_degc: 20.0}\n')
    params = tmp_path / "params.yaml"
    params.write_text("comparator:\n  ros__parameters:\n" + "".join(
        f"    {a.split(':=')[0]}: {a.split(':=')[1].format(bad=bad)}\n" for a in args))
    done = run_node("comparator", [params])
    assert done.returncode == 2, done.stderr
    assert "comparator_node: cannot start:" in done.stderr and names in done.stderr
    assert "Traceback" not in done.stderr + done.stdout
