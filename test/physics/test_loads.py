import dataclasses
import math
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from soilcomp_ros.physics.config import load_vehicle
from soilcomp_ros.physics.loads import G_MPS2, LoadDistribution, Readings, gear_loads

CONFIG = Path(__file__).resolve().parents[2] / "config" / "vehicles"
TRACTOR = load_vehicle(CONFIG / "seed000_tractor.yaml")
CRAWLER = load_vehicle(CONFIG / "t170_crawler.yaml")
PIPELAYER = load_vehicle(CONFIG / "pipelayer_crawler.yaml")
SPLIT = LoadDistribution(TRACTOR)

X = np.array([g.x_m for g in TRACTOR.gears])
Y = np.array([g.y_m for g in TRACTOR.gears])
MASS = TRACTOR.total_mass_kg
MASS_HEIGHT = TRACTOR.mass_kg * TRACTOR.cog_height_m \
    + TRACTOR.implement.mass_kg * TRACTOR.implement.height_m

readings = st.builds(
    Readings,
    accel_x_mps2=st.floats(-1.0, 1.0), accel_y_mps2=st.floats(-1.0, 1.0),
    accel_z_mps2=st.floats(-1.5, 1.5), drawbar_force_n=st.floats(0.0, 40e3),
    drawbar_vertical_n=st.floats(-5e3, 10e3),
)


@settings(max_examples=60, deadline=None)
@given(readings)
def test_total_load_is_weight_times_1_plus_az_over_g_plus_hitch_force(r):
    loads = SPLIT(r)
    expected = MASS * G_MPS2 * (1 + r.accel_z_mps2 / G_MPS2) + r.drawbar_vertical_n
    assert loads.total_n.sum() == pytest.approx(expected, rel=1e-12)
    parts = loads.static_n + loads.drawbar_n + loads.longitudinal_n + loads.lateral_n \
        + loads.vertical_n
    np.testing.assert_allclose(parts, loads.total_n, rtol=1e-12)


@settings(max_examples=60, deadline=None)
@given(readings)
def test_pitch_and_roll_moments_balance(r):
    loads = SPLIT(r)
    imp, hitch = TRACTOR.implement, TRACTOR.hitch
    # seed 000 eq. 5 with J_T alpha'' = 0, moments about the ground point below the CoG
    pitch = imp.mass_kg * (G_MPS2 + r.accel_z_mps2) * imp.x_m \
        + r.drawbar_vertical_n * hitch.x_m - r.drawbar_force_n * hitch.height_m \
        - MASS_HEIGHT * r.accel_x_mps2
    roll = -MASS_HEIGHT * r.accel_y_mps2
    scale = MASS * G_MPS2
    assert (loads.total_n * X).sum() == pytest.approx(pitch, abs=1e-9 * scale)
    assert (loads.total_n * Y).sum() == pytest.approx(roll, abs=1e-9 * scale)


def test_static_axle_loads_match_lever_rule():
    loads = SPLIT(Readings())
    wheelbase, a_rear = 2.85, 1.10          # config: CoG 1.10 m ahead of the rear axle
    rear = 7770 * G_MPS2 * (wheelbase - a_rear) / wheelbase \
        + 1000 * G_MPS2 * (wheelbase + 1.60) / wheelbase
    assert loads.static_n[:2].sum() == pytest.approx(rear)
    assert loads.static_n[0] == pytest.approx(loads.static_n[1])
    assert loads.static_n.sum() == pytest.approx(8770 * G_MPS2)
    assert not np.any(loads.drawbar_n) and not np.any(loads.lateral_shift_m)


def test_drawbar_pull_moves_fz_h_over_wheelbase_to_the_rear():
    loads = SPLIT(Readings(drawbar_force_n=43e3))
    # seed 000 eq. 16: draught = total mass x adhesion coefficient 0.5 (8770 kg -> 43 kN)
    transfer = 43e3 * 0.55 / 2.85
    assert loads.drawbar_n[:2].sum() == pytest.approx(transfer)
    assert loads.drawbar_n[2:].sum() == pytest.approx(-transfer)


def test_acceleration_transfers_have_rigid_body_signs():
    forward = SPLIT(Readings(accel_x_mps2=0.2))
    assert forward.longitudinal_n[:2].sum() == pytest.approx(MASS_HEIGHT * 0.2 / 2.85)
    down = SPLIT(Readings(accel_z_mps2=-0.3))    # seed 000 Fig. 15: a_z in -0.3..0 m/s2
    np.testing.assert_allclose(down.vertical_n, -0.3 / G_MPS2 * down.static_n, rtol=1e-12)


def test_pendulum_front_axle_leaves_roll_moment_to_rear():
    loads = SPLIT(Readings(accel_y_mps2=0.5))     # turning left: load to the right wheels
    rear_left, rear_right, front_left, front_right = loads.lateral_n
    assert front_left == front_right == pytest.approx(0.0, abs=1e-9)
    assert rear_right == pytest.approx(MASS_HEIGHT * 0.5 / 1.90)
    assert rear_left == pytest.approx(-rear_right)


def test_lateral_shift_across_the_tire_seed000_section_433():
    # Seed 000 sec. 4.3.3: 'lateral acceleration directed toward the outside of the tire'
    # raises stress on the outer side. Read as the felt (centrifugal) acceleration, which the
    # rigid-body couple reproduces: a kinematic a_y < 0 (turning right) means a felt
    # acceleration toward +y, the outside of the left tires, and shifts their load resultant
    # outward (+y) by r a_y / (g + a_z) per unit of load.
    right_turn = SPLIT(Readings(accel_y_mps2=-0.04))      # Table 4 range: -0.04..0.04 m/s2
    left_rear = TRACTOR.gear("rear_left")
    shift = right_turn.lateral_shift_m[0]
    assert shift > 0
    assert shift == pytest.approx(left_rear.tire.diameter_m / 2 * 0.04 / G_MPS2)
    left_turn = SPLIT(Readings(accel_y_mps2=0.04))
    np.testing.assert_allclose(left_turn.lateral_shift_m, -right_turn.lateral_shift_m)


def test_crawler_eccentricity_from_cog_and_hook():
    # Two tracks share one x: the pitch moment moves the resultant along the tracks.
    idle = gear_loads(CRAWLER, Readings())
    np.testing.assert_allclose(idle.longitudinal_shift_m, 0.165)     # CoG offset (seed 001)
    hooked = gear_loads(CRAWLER, Readings(drawbar_force_n=80e3))
    weight = CRAWLER.mass_kg * G_MPS2
    np.testing.assert_allclose(hooked.longitudinal_shift_m, 0.165 - 80e3 * 0.40 / weight)
    np.testing.assert_allclose(hooked.total_n, weight / 2)


def test_pipelayer_tool_force_below_ground():
    # Seed 002: the vertical pull-in force on the buried tool loads the rear of the tracks,
    # the horizontal force acting below ground shifts the resultant forward.
    weight = PIPELAYER.mass_kg * G_MPS2
    pull_in = gear_loads(PIPELAYER, Readings(drawbar_vertical_n=30e3))
    assert pull_in.total_n.sum() == pytest.approx(weight + 30e3)
    static_shift = 2.839 - 2.30
    lever = PIPELAYER.hitch.x_m             # body frame: 1.5 m behind the drive wheel
    assert lever == pytest.approx(-1.5 - 2.839)
    assert pull_in.longitudinal_shift_m[0] == pytest.approx(
        static_shift + 30e3 * lever / (weight + 30e3))
    pull = gear_loads(PIPELAYER, Readings(drawbar_force_n=60e3))
    assert pull.longitudinal_shift_m[0] == pytest.approx(static_shift + 60e3 * 1.0 / weight)


@pytest.mark.parametrize(("kwargs", "name"), [
    ({"accel_x_mps2": math.nan}, "accel_x_mps2"), ({"drawbar_force_n": math.inf}, "drawbar"),
    ({"speed_mps": -1.0}, "speed_mps"), ({"accel_z_mps2": -10.0}, "accel_z_mps2"),
    ({"inflation_pa": {"rear_left": 0.0}}, "inflation_pa"),
])
def test_bad_readings_raise(kwargs, name):
    with pytest.raises(ValueError, match=name):
        Readings(**kwargs)


def test_front_axle_lifted_by_draught_leaves_the_rear_axle_carrying_all():
    # 400 kN of draught at 0.55 m would load the front axle with -53 kN: it lifts off, the
    # rear axle carries the whole vertical force and the tractor pitches back onto it
    loads = SPLIT(Readings(drawbar_force_n=400e3, accel_y_mps2=0.5))
    np.testing.assert_array_equal(loads.lifted, [False, False, True, True])
    np.testing.assert_array_equal(loads.total_n[2:], 0.0)
    for part in (loads.static_n, loads.drawbar_n, loads.longitudinal_n, loads.lateral_n,
                 loads.vertical_n, loads.lateral_shift_m, loads.longitudinal_shift_m):
        np.testing.assert_array_equal(part[2:], 0.0)
    assert loads.total_n.sum() == pytest.approx(MASS * G_MPS2, rel=1e-12)
    roll = -MASS_HEIGHT * 0.5                  # the rear axle alone still carries the roll
    assert (loads.total_n * Y).sum() == pytest.approx(roll, abs=1e-9 * MASS * G_MPS2)
    assert loads.lateral_shift_m[0] == pytest.approx(
        -TRACTOR.gears[0].lateral_lever_m * MASS * 0.5 / (MASS * G_MPS2))


def test_tipping_crawler_puts_the_whole_load_on_one_track():
    loads = gear_loads(CRAWLER, Readings(accel_y_mps2=12.0))   # beyond 0.94 m / 1 m x g
    np.testing.assert_array_equal(loads.lifted, [True, False])
    assert loads.total_n[1] == pytest.approx(CRAWLER.mass_kg * G_MPS2)
    assert loads.longitudinal_shift_m.tolist() == [0.0, pytest.approx(0.165)]


wide_readings = st.builds(
    Readings,
    accel_x_mps2=st.floats(-20.0, 20.0), accel_y_mps2=st.floats(-20.0, 20.0),
    accel_z_mps2=st.floats(-9.0, 20.0), drawbar_force_n=st.floats(0.0, 300e3),
    drawbar_vertical_n=st.floats(-5e3, 300e3),
)


@settings(max_examples=200, deadline=None, database=None)
@given(st.sampled_from([TRACTOR, CRAWLER, PIPELAYER]), wide_readings)
def test_lift_off_conserves_the_vertical_load(vehicle, r):
    # over the dynamics node's whole input range (20 m/s2, 300 kN): no gear carries a
    # negative load, a lifted gear carries nothing, and the gears on the ground carry the
    # whole vertical force; the causes still add up to the total
    loads = gear_loads(vehicle, r)
    expected = vehicle.total_mass_kg * (G_MPS2 + r.accel_z_mps2) + r.drawbar_vertical_n
    assert loads.total_n.min() >= 0.0
    assert loads.total_n.sum() == pytest.approx(expected, rel=1e-9)
    parts = loads.static_n + loads.drawbar_n + loads.longitudinal_n + loads.lateral_n \
        + loads.vertical_n
    np.testing.assert_allclose(parts, loads.total_n, rtol=1e-9, atol=1e-9 * expected)
    np.testing.assert_array_equal(loads.lifted, loads.total_n == 0.0)
    assert not loads.lateral_shift_m[loads.lifted].any()
    assert not loads.lifted.all()


def test_vehicle_pulled_off_the_ground_raises():
    with pytest.raises(ValueError, match="off the ground"):
        SPLIT(Readings(accel_z_mps2=-9.0, drawbar_vertical_n=-20e3))


def test_inflation_for_unknown_gear_raises():
    with pytest.raises(ValueError, match="unknown gears"):
        SPLIT(Readings(inflation_pa={"rear_middle": 1.8e5}))


def test_drawbar_force_without_hitch_raises():
    no_hitch = dataclasses.replace(TRACTOR, hitch=None)
    with pytest.raises(ValueError, match="no hitch"):
        gear_loads(no_hitch, Readings(drawbar_force_n=1e3))
