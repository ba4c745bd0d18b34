"""comparator node, its own process, fed stress profiles, patches, speed and gauges over DDS.

One process serves the module (monitor.yaml, lossless QoS so that a single bad message cannot
be lost on the way). /diagnostics reports the worst status of each second and check, so the
tests that expect OK or WARN come before those that cause an ERROR of the same check.
"""
import math
import time

import numpy as np
import pytest
from rclpy.serialization import deserialize_message, serialize_message

from soilcomp_ros.msg import EarthPressure, StressProfile, StressProfiles
from soilcomp_ros.nodes import graph_wire
from soilcomp_ros.nodes.common import ERROR, WARN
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
    data = graph_wire.profiles_cdr((ns // 10**9, ns % 10**9, "base_link"),
                                   [*profiles.per_gear, profiles.vehicle], degraded)
    return patches_msg, deserialize_message(data, StressProfiles), profiles


def answered(harness, model, timeout_s=0.3) -> bool:
    ns = harness.now_ns()
    harness.publish(PROFILES, instant(model, ns)[1])
    time.sleep(timeout_s)
    return bool(harness.stamped(RISK, ns))


def risk_at(harness, ns):
    return harness.wait_stamped(RISK, ns)


def none_at(harness, ns):
    return not harness.stamped(RISK, ns)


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
    h.wait_check("comparator: risk", WARN, f"(degraded: {reason})")


def test_unknown_gauge_and_nan_gauge_stress_are_warnings(h, model):
    ns = h.now_ns()
    h.gauge(ns, "gauge_99cm_nowhere", 0.99, 0.0, 5e4)
    h.wait_check("comparator: gauges", WARN, "'gauge_99cm_nowhere' is not in the layout")
    time.sleep(1.1)                                   # the next second of /diagnostics
    h.gauge(ns, "gauge_20cm_mid", 0.2, 0.0, math.nan)
    h.wait_check("comparator: gauges", WARN, "gauge_20cm_mid: stress nan")


def test_a_truncated_gauge_message_is_dropped_with_a_warning(h, model):
    time.sleep(1.1)                                   # the next second of /diagnostics
    reading = EarthPressure(gauge_id="gauge_20cm_mid", depth=0.2, stress=5e4)
    h.publish("/soil/earth_pressure", serialize_message(reading)[:30])   # raw CDR bytes
    h.wait_check("comparator: gauges", WARN, "gauge reading dropped: unreadable message")
    h.gauge(h.now_ns(), "gauge_99cm_nowhere", 0.99, 0.0, 5e4)   # the next one is still read
    h.wait_check("comparator: gauges", WARN, "'gauge_99cm_nowhere' is not in the layout")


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
    ("size", "reshape"),
])
def test_nan_inf_and_out_of_range_profiles_are_dropped_with_error(h, model, change, message):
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
    status = h.wait_check("comparator: risk", ERROR, "no verdict for this sample")
    assert message in status.message.lower()
    assert answered(h, model, 1.0) and none_at(h, ns)


@pytest.mark.parametrize("change", ["empty", "renamed", "missing"])
def test_profiles_for_the_wrong_gears_are_dropped_with_error(h, model, change):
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
    h.wait_check("comparator: risk", ERROR, "no verdict for this sample")
    assert answered(h, model, 1.0) and none_at(h, ns)


def test_patches_for_the_wrong_gears_are_an_error(h, model):
    ns = h.now_ns()
    msg = instant(model, ns)[0]
    msg.patches = list(reversed(msg.patches))
    h.publish(PATCHES, msg)
    status = h.wait_check("comparator: gauges", ERROR, "contact patches unusable")
    assert str(model.vehicle.gear_names) in status.message
    assert answered(h, model, 1.0)


def test_truncated_patches_are_an_error_and_the_node_answers_on(h, model):
    ns = h.now_ns()
    good = instant(model, ns)[0]
    h.publish(PATCHES, serialize_message(good)[:200])            # raw CDR bytes, cut short
    h.wait_check("comparator: gauges", ERROR, "contact patches unusable: unreadable ContactPatches")
    h.publish(PATCHES, good)
    assert answered(h, model, 1.0)


def test_a_repeated_gauge_reading_does_not_stop_the_node(h, model):
    ns = h.now_ns()
    h.publish(PATCHES, instant(model, ns)[0])
    h.speed(ns, 1.0)
    for _ in range(2):                               # the same reading twice (a resent sample)
        h.gauge(ns + 10**6, "gauge_20cm_mid", 0.2, 0.0, 5e4)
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
