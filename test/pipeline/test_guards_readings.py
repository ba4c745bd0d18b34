"""Input guards, ReadingsAssembler (conversions, fallbacks, lookup by stamp) and RateLimiter."""
import math

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from soilcomp_ros.graph import resolve_config
from soilcomp_ros.physics.config import load_vehicle
from soilcomp_ros.physics.loads import G_MPS2
from soilcomp_ros.pipeline.guards import InputGuard, Limits
from soilcomp_ros.pipeline.readings import (
    History,
    InputLimits,
    RateLimiter,
    ReadingsAssembler,
    Rejected,
)

VEHICLE = load_vehicle(resolve_config("vehicles/seed000_tractor.yaml"))
AMBIENT = InputLimits().ambient_pressure_pa


def guard(backwards_s=0.0):
    return InputGuard("imu", {"ax": Limits(-20.0, 20.0)}, timeout_s=0.5,
                      backwards_s=backwards_s)


def fed(**skip):
    """Return an assembler with one valid sample of every slow input at t = 0."""
    a = ReadingsAssembler(VEHICLE)
    if "speed" not in skip:
        assert a.speed(0.0, 2.5) is None
    if "hitch" not in skip:
        assert a.hitch(0.0, -18e3, -2e3) is None
    if "tire" not in skip:
        for g in VEHICLE.gears:
            assert a.tire_pressure(0.0, g.name, AMBIENT + 1.5e5) is None
    return a


# --- InputGuard -------------------------------------------------------------------------
@pytest.mark.parametrize("value, reason", [
    (math.nan, "imu: ax is nan"), (math.inf, "imu: ax is inf"), (-math.inf, "imu: ax is -inf"),
    (20.5, "imu: ax = 20.5 outside the plausible range [-20, 20]"),
])
def test_guard_rejects_non_finite_and_out_of_range_values(value, reason):
    g = guard()
    assert g.check(1.0, {"ax": value}) == reason
    assert g.rejected == 1 and g.last_stamp_s == -math.inf     # nothing valid yet
    assert g.check(1.0, {"ax": 20.0}) is None                  # the bound itself is plausible


def test_guard_rejects_any_step_back_beyond_its_tolerance_until_reset():
    g = guard()
    assert g.check(10.0, {"ax": 0.0}) is None
    assert g.check(9.8, {"ax": 0.0}) == ("imu: stamp 9.800 s is 0.200 s before the last one "
                                         "(tolerance 0 s)")
    assert g.last_stamp_s == 10.0 and g.rejected == 1
    assert g.check(10.0, {"ax": 0.0}) is None                  # the same stamp again is fine
    assert "8.000 s before the last one" in g.check(2.0, {"ax": 0.0})   # not taken as a jump
    g.reset()                                                   # a clock reset, said so
    assert g.check(2.0, {"ax": 0.0}) is None and g.last_stamp_s == 2.0
    lenient = guard(backwards_s=0.05)
    assert lenient.check(1.0, {"ax": 0.0}) is None
    assert lenient.check(0.97, {"ax": 0.0}) is None and lenient.last_stamp_s == 1.0
    assert "before the last one" in lenient.check(0.9, {"ax": 0.0})


def test_non_finite_stamps_are_rejected():
    assert guard().check(math.nan, {"ax": 0.0}) == "imu: stamp is nan"


def test_guard_staleness_by_node_time():
    g = guard()
    assert g.staleness(5.0) == "imu: no valid sample received yet"
    g.check(5.0, {"ax": 1.0})
    assert g.staleness(5.5) is None                            # at the timeout: fresh
    assert g.staleness(5.6) == "imu: last valid sample is 0.60 s old (timeout 0.5 s)"


# --- ReadingsAssembler: conventions --------------------------------------------------------
def test_imu_gravity_hitch_sign_and_absolute_tire_pressure_are_converted():
    a = fed()
    readings, degraded = a.imu(0.1, 0.4, -0.3, G_MPS2 + 0.2)
    assert degraded == ""
    assert (readings.accel_x_mps2, readings.accel_y_mps2) == (0.4, -0.3)
    assert readings.accel_z_mps2 == pytest.approx(0.2)          # REP 145: g removed
    # the implement pulls the tractor back (force.x = -draft) and down (force.z < 0)
    assert (readings.drawbar_force_n, readings.drawbar_vertical_n) == (18e3, 2e3)
    assert readings.speed_mps == 2.5
    assert readings.inflation_pa == {g.name: pytest.approx(1.5e5) for g in VEHICLE.gears}


def test_reverse_speed_is_taken_as_its_magnitude():
    a = ReadingsAssembler(VEHICLE)
    a.speed(0.0, -1.2)
    assert a.imu(0.05, 0.0, 0.0, G_MPS2)[0].speed_mps == 1.2


@pytest.mark.parametrize("call, name, text", [
    (lambda a: a.speed(0.2, math.nan), "ground_speed", "speed is nan"),
    (lambda a: a.speed(0.2, 16.0), "ground_speed", "outside the plausible range"),
    (lambda a: a.hitch(0.2, 0.0, math.inf), "hitch_force", "fz is inf"),
    (lambda a: a.hitch(0.2, -4e5, 0.0), "hitch_force", "fx = -400000 outside"),
    (lambda a: a.tire_pressure(0.2, "rear_left", AMBIENT + 1.5e6), "tire_pressure",
     "tire_pressure[rear_left]: p = 1.5e+06 outside"),
    (lambda a: a.tire_pressure(0.2, "rear_left", AMBIENT), "tire_pressure",
     "p = 0 outside"),                                        # a flat tire reads ambient
    (lambda a: a.tire_pressure(0.2, "spare", AMBIENT + 1e5), "tire_pressure",
     "'spare' names no tire of the vehicle (rear_left, rear_right, front_left, front_right)"),
    (lambda a: a.hitch(-2.5, -30e3, 0.0), "hitch_force", "2.500 s before the last one"),
    (lambda a: a.imu(0.2, 0.0, 0.0, math.nan), "imu", "az is nan"),
])
def test_bad_samples_are_rejected_and_leave_the_last_valid_value(call, name, text):
    a = fed()
    rejected = call(a)
    assert isinstance(rejected, Rejected) and rejected.input.startswith(name)
    assert text in rejected.reason
    health = a.health.get(rejected.input)
    if health is not None:                         # counted, the reason kept
        assert health.rejected == 1 and health.last_rejection == rejected.reason
    readings, degraded = a.imu(0.3, 0.0, 0.0, G_MPS2)
    assert degraded == "" and readings.speed_mps == 2.5 and readings.drawbar_force_n == 18e3
    assert readings.inflation_pa["rear_left"] == pytest.approx(1.5e5)


# --- ReadingsAssembler: fallbacks ---------------------------------------------------------
@pytest.mark.parametrize("missing, expected", [
    ("speed", "ground_speed: no valid sample before this one: speed taken as 0"),
    ("hitch", "hitch_force: no valid sample before this one: no hitch force"),
    ("tire", "tire_pressure[front_left]: no valid sample before this one: nominal inflation"),
])
def test_missing_inputs_fall_back_to_nominal_values_with_the_reason(missing, expected):
    readings, degraded = fed(**{missing: True}).imu(0.1, 0.0, 0.0, G_MPS2)
    assert expected in degraded
    if missing == "speed":
        assert readings.speed_mps == 0.0
    elif missing == "hitch":
        assert (readings.drawbar_force_n, readings.drawbar_vertical_n) == (0.0, 0.0)
    else:
        assert readings.inflation_pa == {g.name: g.inflation_pa for g in VEHICLE.gears}


def test_stale_inputs_fall_back_after_their_timeouts():
    a = fed()
    readings, degraded = a.imu(1.0, 0.0, 0.0, G_MPS2)        # speed, hitch: timeout 1 s
    assert degraded == ""
    readings, degraded = a.imu(1.2, 0.0, 0.0, G_MPS2)
    assert degraded == ("ground_speed: last valid sample is 1.20 s old (timeout 1 s): speed "
                        "taken as 0; hitch_force: last valid sample is 1.20 s old (timeout "
                        "1 s): no hitch force")
    assert readings.speed_mps == 0.0 and readings.drawbar_force_n == 0.0
    assert readings.inflation_pa["rear_left"] == pytest.approx(1.5e5)   # tires: 5 s
    assert "tire_pressure[rear_left]: last valid" in a.imu(5.1, 0.0, 0.0, G_MPS2)[1]


def test_inputs_are_looked_up_at_the_imu_stamp_whatever_the_arrival_order():
    a = fed()
    a.hitch(0.5, -30e3, 0.0)           # arrives before the IMU sample of 0.4 s
    a.speed(0.5, 4.0)
    early = a.imu(0.4, 0.0, 0.0, G_MPS2)[0]
    late = a.imu(0.6, 0.0, 0.0, G_MPS2)[0]
    assert (early.drawbar_force_n, early.speed_mps) == (18e3, 2.5)
    assert (late.drawbar_force_n, late.speed_mps) == (30e3, 4.0)


def test_history_keeps_stamp_order_stays_bounded_and_clears():
    h = History(size=3)
    for t in range(8):
        h.add(float(t), t)
    assert len(h.stamps) <= 6 and h.at(7.5) == (7.0, 7) and h.at(-1.0) is None
    h.add(6.5, "late")                          # within a guard's tolerance: in its place
    assert h.at(6.7) == (6.5, "late") and h.at(7.5) == (7.0, 7)
    h.clear()
    assert h.at(7.5) is None


def test_assembler_reset_forgets_every_input():
    a = fed()
    a.reset()
    readings, degraded = a.imu(0.1, 0.0, 0.0, G_MPS2)
    assert "ground_speed: no valid sample before this one" in degraded
    assert a.speed(-5.0, 1.0) is None           # earlier than before the reset: fine now


# --- RateLimiter --------------------------------------------------------------------------
def test_rate_limiter_keeps_to_the_period_grid_of_sample_time():
    r = RateLimiter(10.0)
    stamps = [round(0.01 * k, 2) for k in range(100)]           # 100 Hz for 1 s
    due = [t for t in stamps if r.due(t)]
    assert len(due) == 10 and due[0] == 0.0
    assert all(0.09 <= b - a <= 0.11 for a, b in zip(due, due[1:], strict=False))


def test_rate_limiter_zero_rate_passes_everything_and_bad_rates_raise():
    r = RateLimiter(0.0)
    assert all(r.due(t) for t in (0.0, 0.0, 0.001))
    for bad in (-1.0, math.nan, math.inf):
        with pytest.raises(ValueError, match="rate_hz"):
            RateLimiter(bad)


def test_rate_limiter_restarts_after_a_reset_and_after_a_gap():
    r = RateLimiter(10.0)
    assert r.due(100.0) and not r.due(100.05)
    assert not r.due(50.0)                                      # back in time: not due
    r.reset()                                                   # the clock was reset
    assert r.due(50.0) and not r.due(50.05) and r.due(50.1)
    assert r.due(80.0) and not r.due(80.01)                     # after a gap: a new grid


def test_imu_with_a_rate_limiter_checks_every_sample_and_assembles_only_those_let_through():
    a, r = fed(), RateLimiter(10.0)
    assert isinstance(a.imu(0.30, 0.0, 0.0, G_MPS2, r), tuple)
    assert a.imu(0.35, 0.0, 0.0, G_MPS2, r) is None             # held back: no readings
    assert a.imu(0.36, math.nan, 0.0, G_MPS2, r) is None        # not due: dropped quietly
    assert a.health["imu"].rejected == 1                        # but checked and counted
    rejected = a.imu(0.40, math.nan, 0.0, G_MPS2, r)            # due and bad: said so
    assert isinstance(rejected, Rejected) and "ax is nan" in rejected.reason
    readings, degraded = a.imu(0.50, 0.0, 0.0, G_MPS2, r)      # the next slot
    assert degraded == "" and readings.speed_mps == 2.5


@settings(max_examples=50, deadline=None)
@given(rate=st.floats(1.0, 50.0), dt=st.floats(0.001, 0.02), n=st.integers(50, 400))
def test_rate_limiter_never_exceeds_its_rate(rate, dt, n):
    r = RateLimiter(rate)
    due = sum(r.due(k * dt) for k in range(n))
    duration = (n - 1) * dt
    assert due <= duration * rate + 1 + 1e-9
    if dt * rate <= 1.0:              # samples denser than outputs: one on every grid point
        assert due >= math.floor(duration * rate - 1e-9)
