"""dynamics node, its own process, fed bad input over DDS: it drops or flags and keeps running.

One process serves the module (monitor.yaml, lossless QoS so that a single bad sample cannot
be lost on the way, hitch and tire timeouts shortened by a parameter file); every test streams
the standard sensor schedule from the current time with its bad samples inserted.
"""
import math
import time

import pytest

from soilcomp_ros.nodes.common import ERROR, OK, STALE, WARN
from soilcomp_ros.physics.vehicle import Track
from test.nodes.graph_harness import (
    MS,
    Harness,
    NodeProcesses,
    key,
    play,
    reference_model,
    run_node,
    schedule,
    stamp,
)

INPUTS = ["/vehicle/imu", "/vehicle/ground_speed", "/vehicle/hitch_force",
          "/vehicle/tire_pressure"]
OUTPUTS = ["/soilcomp/loads", "/soilcomp/contact_patches"]
# short sensor timeouts; an IMU timeout longer than the usual pause between two tests (a
# STALE imu at the start of a test must not hide its ERRORs: /diagnostics ranks ERROR higher)
TIMEOUTS = """dynamics:
  ros__parameters:
    hitch_timeout: 0.4
    tire_pressure_timeout: 0.4
    imu_timeout: 1.5
"""


@pytest.fixture(scope="module")
def model():
    return reference_model()


@pytest.fixture(scope="module")
def graph(ros, tmp_path_factory, model):
    folder = tmp_path_factory.mktemp("dynamics")
    (folder / "timeouts.yaml").write_text(TIMEOUTS)
    nodes = NodeProcesses(["dynamics"], folder, params_files=[folder / "timeouts.yaml"],
                          args=["lossless:=true"])
    harness = Harness()
    try:
        harness.wait_matched(INPUTS, OUTPUTS)
        for _ in range(20):                               # until the node answers
            stream(harness, model, 0.5)
            if len(harness.received["/soilcomp/loads"]) >= 2:
                break
        assert harness.received["/soilcomp/loads"], nodes.output()
        yield nodes, harness
    finally:
        codes = nodes.stop()
        harness.close()
    assert codes == [0], nodes.output()


def stream(harness, model, duration_s, drop=(), extra=()):
    """Stream the schedule (without the kinds in ``drop``) plus ``extra`` events from now.

    Events are (offset ns, kind, values[, stamp shift ns]): published at the offset, stamped
    offset + shift. Returns the start stamp (ns).
    """
    events = [e for e in schedule(model, duration_s) if e[1] not in drop]
    events = sorted([*events, *extra], key=lambda e: e[0])
    start_ns = harness.now_ns()

    def publish(event):
        offset, kind, values, *shift = event
        getattr(harness, kind)(start_ns + offset + sum(shift), *values)
    play(events, publish)
    return start_ns


def loads_after(harness, start_ns, settle_s=0.5):
    """Return the loads of the stream from ``start_ns``, ``settle_s`` s after its end."""
    time.sleep(settle_s)
    return [m for m in harness.received["/soilcomp/loads"]
            if m.header.stamp.sec * 10**9 + m.header.stamp.nanosec >= start_ns]


def all_finite(msg):
    return all(math.isfinite(getattr(g, f)) for g in msg.gears for f in (
        "static_load", "drawbar_transfer", "longitudinal_transfer", "lateral_transfer",
        "vertical_transfer", "total_load", "lateral_shift"))


def test_nan_and_inf_samples_are_dropped_with_error(h, model):
    bad = [(355 * MS, "imu", (math.nan, 0.0, 9.81)), (455 * MS, "imu", (0.0, math.inf, 9.81)),
           (456 * MS, "hitch", (-math.inf, 0.0)), (457 * MS, "speed", (math.nan,))]
    start = stream(h, model, 1.0, extra=bad)
    imu = h.wait_check("dynamics: imu", ERROR, "ay is inf")     # the last of the two
    assert int(imu.values["rejected"]) >= 2
    hitch = h.wait_check("dynamics: hitch_force", ERROR, "fx is -inf")
    assert int(hitch.values["rejected"]) >= 1 and "fx is -inf" in hitch.values["last_rejection"]
    h.wait_check("dynamics: ground_speed", ERROR, "speed is nan")
    loads = loads_after(h, start)
    bad_stamps = {key(stamp(start + e[0])) for e in bad}
    assert not bad_stamps & {key(m.header.stamp) for m in loads}
    assert len(loads) >= 6 and all(all_finite(m) for m in loads)
    assert not any(m.degraded for m in loads)        # the good samples around stay fresh
    # once good samples resume, every input is OK again, its counts and last reason kept
    again = stream(h, model, 2.5) * 1e-9
    for check in ("imu", "hitch_force", "ground_speed"):
        ok = [s for s in h.checks(f"dynamics: {check}", OK, "receiving") if s.stamp_s > again]
        assert ok, [(s.level, s.message) for s in h.checks(f"dynamics: {check}")]
        assert int(ok[-1].values["rejected"]) >= 1 and ok[-1].values["last_rejection"]


def test_due_samples_that_are_rejected_give_patches_not_assessed(h, model):
    # every IMU sample from 600 to 800 ms is NaN: the two due then (10 Hz) are not assessed
    events = [(e[0], "imu", (math.nan, 0.0, 9.81)) if e[1] == "imu" and
              600 * MS <= e[0] < 800 * MS else e for e in schedule(model, 1.2)]
    start = h.now_ns()
    play(events, lambda e: getattr(h, e[1])(start + e[0], *e[2]))
    time.sleep(0.5)
    patches = [m for m in h.received["/soilcomp/contact_patches"]
               if m.header.stamp.sec * 10**9 + m.header.stamp.nanosec >= start]
    bad = [m for m in patches if m.not_assessed_reason]
    assert len(bad) == 2, [m.not_assessed_reason for m in patches]
    assert all("ax is nan" in m.not_assessed_reason and not m.patches for m in bad)
    loads = {key(m.header.stamp) for m in h.received["/soilcomp/loads"]}
    assert not {key(m.header.stamp) for m in bad} & loads
    assert len(patches) - len(bad) >= 6          # every other sample due is estimated
    h.wait_check("dynamics: estimate", WARN, "ax is nan")


def test_out_of_range_samples_are_dropped_with_error(h, model):
    rear_left = model.vehicle.gears[0]
    bad = [(355 * MS, "imu", (50.0, 0.0, 9.81)), (456 * MS, "speed", (30.0,)),
           (457 * MS, "tire", (rear_left.name, 101325.0 + 5e6)),
           (458 * MS, "hitch", (-1e7, 0.0))]
    start = stream(h, model, 1.0, extra=bad)
    h.wait_check("dynamics: imu", ERROR, "ax = 50 outside the plausible range")
    h.wait_check("dynamics: ground_speed", ERROR, "outside the plausible range")
    h.wait_check(f"dynamics: tire_pressure[{rear_left.name}]", ERROR,
                 "outside the plausible range")
    h.wait_check("dynamics: hitch_force", ERROR, "outside the plausible range")
    patches = [m for m in h.received["/soilcomp/contact_patches"]
               if m.header.stamp.sec * 10**9 + m.header.stamp.nanosec >= start]
    assert len(patches) >= 6
    assert all(m.patches[0].inflation_pressure < 1e6 for m in patches)
    assert all(abs(g.drawbar_transfer) < 1e5 for m in loads_after(h, start) for g in m.gears)


@pytest.mark.parametrize("silent, reason", [
    ("hitch", "hitch_force: last valid sample is"),
    ("tire", "tire_pressure[rear_left]: last valid sample is"),
])
def test_silent_hitch_or_tire_pressure_marks_outputs_degraded(h, model, silent, reason):
    start = stream(h, model, 1.2, drop=(silent,))
    loads = loads_after(h, start)
    assert len(loads) >= 8
    late = loads[-4:]                                 # more than the 0.4 s timeout in
    assert all(m.degraded and reason in m.degraded_reason for m in late), late[-1]
    h.wait_check("dynamics: estimate", WARN, reason)
    patches = {key(m.header.stamp): m for m in h.received["/soilcomp/contact_patches"]}
    for m in late:
        p = patches[key(m.header.stamp)]
        assert p.degraded and p.degraded_reason == m.degraded_reason
        if silent == "hitch":                         # the fallback: no hitch force
            assert all(g.drawbar_transfer == 0.0 for g in m.gears)
        else:                                         # the fallback: nominal inflation
            tires = [g for g in model.vehicle.gears if not isinstance(g, Track)]
            assert [x.inflation_pressure for x in p.patches] == [g.inflation_pa for g in tires]


@pytest.mark.parametrize("kind, values, check", [
    ("imu", (0.3, 0.0, 9.81), "imu"),
    ("hitch", (-30e3, -5e3), "hitch_force"),
])
def test_a_sample_stamped_back_in_time_is_rejected_not_taken_as_a_jump(h, model, kind, values,
                                                                       check):
    back = (505 * MS, kind, values, -2_500 * MS)         # 2.5 s before the previous one
    start = stream(h, model, 1.2, extra=[back])
    status = h.wait_check(f"dynamics: {check}", ERROR, "s before the last one")
    assert "2.4" in status.message or "2.5" in status.message
    loads = loads_after(h, start)
    stamps = {key(m.header.stamp) for m in loads}
    assert key(stamp(start + 505 * MS - 2_500 * MS)) not in stamps
    assert len(loads) >= 8 and not any(m.degraded for m in loads)   # the hitch force is kept


def test_unknown_tire_frame_id_is_a_warning(h, model):
    start = stream(h, model, 0.8, extra=[(457 * MS, "tire", ("spare_wheel", 2.8e5))])
    status = h.wait_check("dynamics: tire_pressure", WARN, "'spare_wheel' names no tire")
    assert "rear_left" in status.message
    loads = loads_after(h, start)
    assert len(loads) >= 4 and not any(m.degraded for m in loads)


def test_silent_imu_is_stale_and_nothing_is_published(h, model):
    start = stream(h, model, 2.5, drop=("imu",))
    status = h.wait_check("dynamics: imu", STALE, "last valid sample is")
    assert "timeout 1.5 s" in status.message
    assert loads_after(h, start, 0.2) == []


def test_every_input_reports_its_rate_against_the_expected_one(h, model):
    stream(h, model, 2.5)
    imu = h.wait_check("dynamics: imu", OK, "receiving")
    assert 80.0 < float(imu.values["rate_hz"]) < 120.0
    assert float(imu.values["expected_rate_hz"]) == 100.0
    speed = h.wait_check("dynamics: ground_speed", OK, "receiving")
    assert 8.0 < float(speed.values["rate_hz"]) < 12.0
    # tire pressures come at 10 Hz in the schedule, ten times their expected 1 Hz
    tire = h.wait_check("dynamics: tire_pressure[rear_left]", WARN, "expected 1 Hz")
    assert float(tire.values["rate_hz"]) > 5.0


@pytest.mark.parametrize("params, args, names", [
    ("", ["vehicle_config:=/nonexistent/tractor.yaml"], "/nonexistent/tractor.yaml"),
    ("dynamics:\n  ros__parameters:\n    publish_rate: 5000.0\n", [], "publish_rate"),
    ("dynamics:\n  ros__parameters:\n    imu_timeout: -1.0\n", [], "imu_timeout"),
    ("", ["contact_model:=magic"], "contact_model"),
    ("", ["vehicle_config:={bad}"], "mass"),
])
def test_malformed_config_exits_with_a_clear_message(tmp_path, params, args, names):
    bad_vehicle = tmp_path / "bad_vehicle.yaml"
    bad_vehicle.write_text('name: broken\nmass: "heavy"\n')
    files = []
    if params:
        files.append(tmp_path / "params.yaml")
        files[0].write_text(params)
    done = run_node("dynamics", files, [a.format(bad=bad_vehicle) for a in args])
    assert done.returncode == 2, done.stderr
    assert "dynamics_node: cannot start:" in done.stderr and names in done.stderr
    assert "Traceback" not in done.stderr + done.stdout
