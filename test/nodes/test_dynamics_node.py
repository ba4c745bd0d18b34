"""dynamics node, its own process, fed bad input over DDS: it drops or flags and keeps running.

One process serves the module (monitor.yaml, lossless QoS so that a single bad sample cannot
be lost on the way, hitch and tire timeouts shortened by a parameter file); every test streams
the standard sensor schedule from the current time with its bad samples inserted.
"""
import math
import time

import pytest

from soilcomp_ros.nodes.common import ERROR, STALE, WARN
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
    h.wait_check("dynamics: imu", ERROR, "ax is nan")
    h.wait_check("dynamics: imu", ERROR, "ay is inf")
    h.wait_check("dynamics: hitch_force", ERROR, "fx is -inf")
    h.wait_check("dynamics: ground_speed", ERROR, "speed is nan")
    loads = loads_after(h, start)
    bad_stamps = {key(stamp(start + e[0])) for e in bad}
    assert not bad_stamps & {key(m.header.stamp) for m in loads}
    assert len(loads) >= 6 and all(all_finite(m) for m in loads)
    assert not any(m.degraded for m in loads)        # the good samples around stay fresh


def test_out_of_range_samples_are_dropped_with_error(h, model):
    rear_left = model.vehicle.gears[0]
    bad = [(355 * MS, "imu", (50.0, 0.0, 9.81)), (456 * MS, "speed", (30.0,)),
           (457 * MS, "tire", (rear_left.name, 101325.0 + 5e6)),
           (458 * MS, "hitch", (-1e7, 0.0))]
    start = stream(h, model, 1.0, extra=bad)
    h.wait_check("dynamics: imu", ERROR, "ax = 50 outside the plausible range")
    h.wait_check("dynamics: ground_speed", ERROR, "outside the plausible range")
    h.wait_check("dynamics: tire_pressure", ERROR, "outside the plausible range")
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


def test_time_going_backwards_drops_the_sample_with_error(h, model):
    back = (405 * MS, "imu", (0.3, 0.0, 9.81), -200 * MS)   # 0.195 s before the previous one
    start = stream(h, model, 1.0, extra=[back])
    h.wait_check("dynamics: imu", ERROR, "time went backwards by 0.195 s")
    loads = loads_after(h, start)
    assert key(stamp(start + 205 * MS)) not in {key(m.header.stamp) for m in loads}
    assert len(loads) >= 6 and not loads[-1].degraded   # and the node goes on


def test_clock_jump_back_is_accepted_and_counted(h, model):
    def jumps():
        return max((int(s.values.get("clock_jumps", 0)) for s in h.checks("dynamics: imu")),
                   default=-1)
    h.wait_for(lambda: jumps() >= 0, 3.0, "the imu status")
    before = jumps()
    start = stream(h, model, 1.2, extra=[(505 * MS, "imu", (0.2, 0.0, 9.81), -10_000 * MS)])
    jumped = key(stamp(start + 505 * MS - 10_000 * MS))
    h.wait_for(lambda: jumped in {key(m.header.stamp) for m in h.received["/soilcomp/loads"]},
               3.0, "an output for the sample 10 s back")
    h.wait_for(lambda: jumps() == before + 1, 3.0, lambda: f"clock_jumps {before} + 1: {jumps()}")
    loads = loads_after(h, start)
    jump_msg = next(m for m in h.received["/soilcomp/loads"] if key(m.header.stamp) == jumped)
    assert jump_msg.degraded           # nothing of the other sensors is fresh at that stamp
    assert len(loads) >= 6 and not loads[-1].degraded  # fresh again once the stream goes on


def test_unknown_tire_frame_id_is_a_warning(h, model):
    start = stream(h, model, 0.8, extra=[(457 * MS, "tire", ("spare_wheel", 2.8e5))])
    status = h.wait_check("dynamics: tire_pressure", WARN, "'spare_wheel' names no tire")
    assert "rear_left" in status.message
    loads = loads_after(h, start)
    assert len(loads) >= 4 and not any(m.degraded for m in loads)


def test_silent_imu_is_stale_and_nothing_is_published(h, model):
    start = stream(h, model, 2.0, drop=("imu",))
    status = h.wait_check("dynamics: imu", STALE, "no loads published")
    assert "timeout" in status.message
    assert loads_after(h, start, 0.2) == []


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
