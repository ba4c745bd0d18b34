import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.integrate import quad

from soilcomp_ros.physics.contact import (
    CellLattice,
    keller_contact,
    keller_superellipse_n,
    lifted_patch,
    paper_contact,
    superellipse_area,
    track_contact,
)
from soilcomp_ros.physics.sinkage import BEKKER_PRESETS, BekkerParameters, bekker_sinkage
from soilcomp_ros.physics.tires import parse_tire_size, recommended_inflation_pa

REAR = parse_tire_size("480/80R46")  # seed 000 rear tire
FRONT = parse_tire_size("420/90R30")
BLACK_SOIL = BEKKER_PRESETS["black_soil_sandy_loam"]  # seed 000 Table 1
P_REAR = 180e3  # seed 000 section 4.1: 1.8 bar


def keller_sigma_max_pa(p_pa, p_rec_pa, load_n):
    return (34.4 + 1.13 * p_pa / 1e3 + 0.72 * load_n / 1e3
            - 33.4 * math.log(p_pa / p_rec_pa)) * 1e3


def held_sigma_max_pa(p_pa, p_rec_pa, load_n):
    """Keller's sigma_max with p / p_rec held to 0.5-2 (sigma_max* of keller_contact)."""
    held = min(max(p_pa / p_rec_pa, 0.5), 2.0)
    return keller_sigma_max_pa(p_pa, p_pa / held, load_n)


# ---- lattice and super-ellipse -------------------------------------------------------------

@settings(deadline=None, database=None)
@given(st.floats(0.01, 2.0), st.floats(0.01, 1.0), st.sampled_from([0.005, 0.01, 0.02]))
def test_lattice_covers_the_rectangle_with_a_centre_cell(length, width, cell):
    lattice = CellLattice.covering(length, width, cell)
    nx, ny = lattice.shape
    assert nx % 2 == 1 and ny % 2 == 1
    assert nx * cell >= length - 1e-12 and ny * cell >= width - 1e-12
    assert (nx - 2) * cell < length and (ny - 2) * cell < width  # smallest such lattice
    assert lattice.x_m[lattice.half_nx] == 0.0 and lattice.y_m[lattice.half_ny] == 0.0


@pytest.mark.parametrize("n", [1.5, 2.0, 3.81, 8.0])
def test_superellipse_area_is_seed_000_eq_13(n):
    a, c = 0.44, 0.24
    integral, _ = quad(lambda x: (1 - (x / a) ** n) ** (1 / n), 0, a)
    assert superellipse_area(a, c, n) == pytest.approx(4 * c * integral, rel=1e-6)


def test_superellipse_area_limits():
    assert superellipse_area(0.3, 0.2, 2.0) == pytest.approx(math.pi * 0.3 * 0.2)
    assert superellipse_area(0.3, 0.2, 200.0) == pytest.approx(4 * 0.3 * 0.2, rel=0.01)


# ---- Keller (2005) -------------------------------------------------------------------------

def test_keller_geometry_for_the_rear_tire_at_recommended_pressure():
    patch = keller_contact(30e3, REAR, P_REAR, P_REAR)
    d, b = REAR.diameter_m, REAR.width_m
    length = 0.47 + 0.11 * d**2  # ln(p / p_rec) = 0
    n = 2.1 * (b * d) ** 2 + 2
    assert keller_superellipse_n(REAR) == pytest.approx(n)
    assert patch.length_m == pytest.approx(length)
    assert patch.width_m == b
    assert patch.area_m2 == pytest.approx(superellipse_area(length / 2, b / 2, n))
    assert patch.mean_stress_pa == pytest.approx(30e3 / patch.area_m2)
    assert patch.load_n == pytest.approx(30e3, rel=1e-12)
    assert patch.model == "keller"
    assert math.isnan(patch.sinkage_m)
    loaded = patch.cell_load_n > 0
    assert np.abs(patch.cell_x_m[loaded]).max() <= length / 2
    assert np.abs(patch.cell_y_m[loaded]).max() <= b / 2


def test_keller_peak_is_sigma_max_when_alpha_is_in_range():
    # at 45 kN the closed-form alpha lies in [1, 16], so the discretised peak is Keller's
    # sigma_max = 34.4 + 1.13 * 180 + 0.72 * 45 = 270.2 kPa
    patch = keller_contact(45e3, REAR, P_REAR, P_REAR)
    assert keller_sigma_max_pa(P_REAR, P_REAR, 45e3) == pytest.approx(270.2e3)
    assert patch.peak_stress_pa == pytest.approx(270.2e3, rel=0.01)


def test_keller_light_load_clips_alpha_and_keeps_the_load():
    # at 20 kN alpha would be < 1; it is clipped to 1, and the loads are scaled to F, so the
    # peak falls below sigma_max (recorded behaviour, see keller_contact's docstring)
    patch = keller_contact(20e3, REAR, P_REAR, P_REAR)
    assert patch.load_n == pytest.approx(20e3)
    assert patch.peak_stress_pa < 0.9 * keller_sigma_max_pa(P_REAR, P_REAR, 20e3)


def test_keller_profile_shape():
    patch = keller_contact(45e3, REAR, P_REAR, P_REAR)
    stress = patch.cell_load_n
    np.testing.assert_allclose(stress, stress[::-1, :], rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(stress, stress[:, ::-1], rtol=1e-12, atol=1e-12)
    centre_row = stress[patch.lattice.half_nx]
    delta = 9.3 - 7.3 * REAR.width_m
    y_peak = abs(patch.lattice.y_m[np.argmax(centre_row)])
    assert y_peak == pytest.approx(REAR.width_m / 2 - 1 / delta, abs=0.011)
    centre_column = stress[:, patch.lattice.half_ny + 5]
    half = centre_column[patch.lattice.half_nx:]
    assert np.all(np.diff(half) <= 1e-12)  # decreasing from the centre along x


def test_keller_underinflation_lengthens_and_raises_the_peak():
    # ln(p / p_rec) < 0 adds to sigma_max and L (Keller 2005)
    low = keller_contact(45e3, REAR, 120e3, 180e3)
    nominal = keller_contact(45e3, REAR, 180e3, 180e3)
    assert low.length_m == pytest.approx(0.47 + 0.11 * REAR.diameter_m**2
                                         - 0.16 * math.log(120 / 180))
    assert low.length_m > nominal.length_m


def test_keller_sinkage_uses_bekker_at_the_mean_stress():
    patch = keller_contact(30e3, REAR, P_REAR, P_REAR, soil=BLACK_SOIL)
    assert patch.sinkage_m == pytest.approx(
        float(bekker_sinkage(patch.mean_stress_pa, REAR.width_m, BLACK_SOIL)))


@settings(max_examples=30, deadline=None, database=None)
@given(st.floats(-0.15, 0.15))
def test_lateral_shift_moves_the_centroid(shift):
    patch = keller_contact(35e3, REAR, P_REAR, P_REAR, lateral_shift_m=shift)
    assert patch.centroid_y_m == pytest.approx(shift, abs=1e-7)
    assert patch.load_n == pytest.approx(35e3)
    assert np.all(patch.cell_load_n >= 0)


def test_lateral_shift_loads_the_left_edge_and_unloads_the_right():
    # seed 000 section 4.3.3: inner and outer stresses move in opposite directions
    centred = keller_contact(35e3, REAR, P_REAR, P_REAR)
    shifted = keller_contact(35e3, REAR, P_REAR, P_REAR, lateral_shift_m=0.05)
    left = shifted.lattice.y_m > 0.15
    right = shifted.lattice.y_m < -0.15
    assert shifted.cell_load_n[:, left].sum() > centred.cell_load_n[:, left].sum()
    assert shifted.cell_load_n[:, right].sum() < centred.cell_load_n[:, right].sum()


@pytest.mark.parametrize("shift", [0.24, -0.3, math.nan])
def test_lateral_shift_outside_the_tire_raises(shift):
    with pytest.raises(ValueError, match="lateral_shift_m"):
        keller_contact(35e3, REAR, P_REAR, P_REAR, lateral_shift_m=shift)


def test_patch_placed_on_a_given_lattice():
    big = CellLattice.covering(1.2, 0.7, 0.01)
    patch = keller_contact(30e3, FRONT, 160e3, 160e3, cells=big)
    assert patch.lattice is big and patch.cell_load_n.shape == big.shape
    assert patch.load_n == pytest.approx(30e3)
    small = CellLattice.covering(0.3, 0.3, 0.01)
    with pytest.raises(ValueError, match="does not fit"):
        keller_contact(30e3, FRONT, 160e3, 160e3, cells=small)


@pytest.mark.parametrize(("args", "name"), [
    ((-30e3, REAR, P_REAR, P_REAR), "load_n"),
    ((math.nan, REAR, P_REAR, P_REAR), "load_n"),
    ((30e3, REAR, 0.0, P_REAR), "inflation_pa"),
    ((30e3, REAR, P_REAR, math.inf), "recommended_inflation_pa"),
])
def test_keller_bad_inputs(args, name):
    with pytest.raises(ValueError, match=name):
        keller_contact(*args)


# ---- the whole load range: light loads, Keller's fitted range left, lifted gears ----------

# the seed000 tractor's static wheel loads and inflations, the reference of p_rec (TRA law)
STATIC = {REAR: (31050.0, P_REAR), FRONT: (11952.0, 160e3)}
TIRE_INFLATION_PA = (60e3, 250e3)   # agricultural radial tires' load tables span ~0.6-2.5 bar


def test_light_front_wheel_gets_the_held_keller_patch():
    # issue: p_rec of the TRA law falls with the load, p / p_rec = 83 at 0.9 kN, and
    # Keller's L = 0.47 + 0.11 D^2 - 0.16 ln(83) gave a 1.6 cm patch (0 near 0.75 kN)
    p_rec = recommended_inflation_pa(900.0, *STATIC[FRONT])
    patch = keller_contact(900.0, FRONT, 160e3, p_rec, cells=0.02)
    assert patch.extrapolated == "p/p_rec 83.2 above Keller's fitted range 0.5-2: held at 2"
    assert patch.length_m == pytest.approx(0.47 + 0.11 * FRONT.diameter_m**2
                                           - 0.16 * math.log(2.0))
    assert patch.load_n == pytest.approx(900.0)
    assert 0.0 < patch.mean_stress_pa <= patch.peak_stress_pa \
        <= held_sigma_max_pa(160e3, p_rec, 900.0)
    assert patch.peak_stress_pa < 10e3        # alpha held at 1: the stress follows the load


@pytest.mark.parametrize(("p_rec", "edge", "text"), [
    (1e3, 2.0, "p/p_rec 180 above Keller's fitted range 0.5-2: held at 2"),
    (1.8e6, 0.5, "p/p_rec 0.1 below Keller's fitted range 0.5-2: held at 0.5"),
])
def test_keller_holds_the_pressure_ratio_at_the_edge_of_its_range(p_rec, edge, text):
    outside = keller_contact(30e3, REAR, P_REAR, p_rec)
    at_edge = keller_contact(30e3, REAR, P_REAR, P_REAR / edge)
    assert outside.extrapolated == text and at_edge.extrapolated == ""
    np.testing.assert_array_equal(outside.cell_load_n, at_edge.cell_load_n)
    assert (outside.area_m2, outside.peak_stress_pa) == (at_edge.area_m2, at_edge.peak_stress_pa)


def test_lifted_patch_carries_nothing():
    patch = lifted_patch(0.02)
    assert patch.model == "lifted" and patch.extrapolated == ""
    assert (patch.area_m2, patch.length_m, patch.width_m, patch.mean_stress_pa,
            patch.peak_stress_pa, patch.sinkage_m, patch.load_n) == (0.0,) * 7
    assert patch.lattice == CellLattice(0.02, 0, 0)
    np.testing.assert_array_equal(patch.cell_load_n, [[0.0]])
    assert patch.centroid_y_m == 0.0


def _check_patch(patch, load):
    values = (patch.area_m2, patch.length_m, patch.width_m, patch.mean_stress_pa,
              patch.peak_stress_pa)
    assert all(math.isfinite(v) for v in values) and np.isfinite(patch.cell_load_n).all()
    assert patch.area_m2 > 0.0 and patch.cell_load_n.min() >= 0.0
    assert patch.mean_stress_pa <= patch.peak_stress_pa
    assert patch.load_n == pytest.approx(load, rel=1e-9)


LOADS = st.floats(1e-12, 2.0)   # of the static load: a gear just touching to twice it
WHEELS = st.sampled_from([REAR, FRONT])
INFLATIONS = st.floats(*TIRE_INFLATION_PA)
SHIFTS = st.floats(-0.25, 0.25)                         # of the tire width
CELLS = st.sampled_from([0.01, 0.02])


@settings(max_examples=200, deadline=None, database=None)
@given(WHEELS, LOADS, INFLATIONS, SHIFTS, CELLS)
def test_keller_over_the_load_and_inflation_range(tire, fraction, inflation, shift, cell):
    static, nominal = STATIC[tire]
    load = fraction * static
    p_rec = recommended_inflation_pa(load, static, nominal)
    patch = keller_contact(load, tire, inflation, p_rec, lateral_shift_m=shift * tire.width_m,
                           cells=cell)
    _check_patch(patch, load)
    assert patch.centroid_y_m == pytest.approx(shift * tire.width_m, abs=1e-7)
    assert (patch.extrapolated == "") == (0.5 <= inflation / p_rec <= 2.0)
    if shift == 0.0 and inflation / p_rec >= 0.5:        # alpha <= 16: the documented bound
        assert patch.peak_stress_pa <= 1.01 * held_sigma_max_pa(inflation, p_rec, load)


@settings(max_examples=200, deadline=None, database=None)
@given(WHEELS, LOADS, INFLATIONS, SHIFTS, CELLS)
def test_paper_contact_over_the_load_and_inflation_range(tire, fraction, inflation, shift,
                                                         cell):
    load = fraction * STATIC[tire][0]
    arguments = (load, tire, inflation, BLACK_SOIL)
    options = {"cone_index_pa": 1.5e6, "lateral_shift_m": shift * tire.width_m, "cells": cell}
    if load / (inflation * tire.width_m) >= tire.diameter_m:   # a flat tire: no model
        with pytest.raises(ValueError, match="inflation_pa .* too low"):
            paper_contact(*arguments, **options)
        return
    patch = paper_contact(*arguments, **options)
    _check_patch(patch, load)
    assert patch.mean_stress_pa <= 2.0 * inflation
    assert patch.extrapolated == ""


# ---- seed 000 eq. 10/19, 11-13, 20 ---------------------------------------------------------

def test_paper_contact_closes_eq_20_with_bekker_sinkage():
    load, theta_m, ci, pc, lam = 30e3, 0.5, 1500e3, 30e3, 1.2
    patch = paper_contact(load, REAR, P_REAR, BLACK_SOIL, cone_index_pa=ci,
                          carcass_stiffness_pa=pc, departure_exponent=lam,
                          hard_road_angle_rad=theta_m)
    r, b = REAR.radius_m, REAR.width_m
    # eq. 10 in kPa by hand: 0.25 * (1 - 210 / 1049.4) ** 1.2
    theta2 = theta_m / 2 * (1 - (180 + 30) / (0.7 * 1500 - 0.6)) ** lam
    assert theta2 == pytest.approx(0.25 * (1 - 210 / 1049.4) ** 1.2)
    theta1 = math.acos(math.cos(theta_m / 2) - patch.sinkage_m / r)
    assert patch.area_m2 == pytest.approx((theta1 + theta2) * r * b, rel=1e-8)
    assert patch.mean_stress_pa == pytest.approx(load / ((theta1 + theta2) * r * b), rel=1e-8)
    assert patch.sinkage_m == pytest.approx(
        float(bekker_sinkage(patch.mean_stress_pa, b, BLACK_SOIL)), rel=1e-6)
    assert patch.load_n == pytest.approx(load)
    n = keller_superellipse_n(REAR)
    assert superellipse_area(patch.length_m / 2, b / 2, n) == pytest.approx(patch.area_m2)
    # uniform on the super-ellipse: full cells all carry the eq. 20 pressure (boundary cells
    # carry their covered fraction)
    stresses = patch.cell_load_n / patch.lattice.cell_m**2
    full = stresses[stresses > 0.999 * stresses.max()]
    assert np.ptp(full) < 1e-9 * full.max() and full.size > 0.8 * np.count_nonzero(stresses)
    assert full.max() == pytest.approx(patch.mean_stress_pa, rel=1e-3)


def test_paper_contact_on_hard_ground_tends_to_the_hard_road_arc():
    hard = BekkerParameters(1e9, 1e12, 1.0)
    patch = paper_contact(30e3, REAR, P_REAR, hard, cone_index_pa=1e12,
                          hard_road_angle_rad=0.4)
    assert patch.area_m2 == pytest.approx(0.4 * REAR.radius_m * REAR.width_m, rel=1e-3)


def test_paper_contact_default_hard_road_angle():
    # theta_m = 2 asin(l / (2 r)) with l = F / ((p_i + p_c) b)
    load = 30e3
    length = load / (P_REAR * REAR.width_m)
    theta_m = 2 * math.asin(length / REAR.diameter_m)
    by_default = paper_contact(load, REAR, P_REAR, BLACK_SOIL, cone_index_pa=1e6)
    explicit = paper_contact(load, REAR, P_REAR, BLACK_SOIL, cone_index_pa=1e6,
                             hard_road_angle_rad=theta_m)
    assert by_default.area_m2 == pytest.approx(explicit.area_m2)


def test_paper_contact_softer_soil_sinks_deeper_and_spreads_wider():
    firm = paper_contact(30e3, REAR, P_REAR, BEKKER_PRESETS["north_gower_loam"],
                         cone_index_pa=1e6)
    soft = paper_contact(30e3, REAR, P_REAR, BekkerParameters(5e3, 3e5, 1.0),
                         cone_index_pa=1e6)
    assert soft.sinkage_m > firm.sinkage_m and soft.area_m2 > firm.area_m2


@pytest.mark.parametrize(("kwargs", "name"), [
    ({"vertical_load_n": -1.0}, "vertical_load_n"),
    ({"inflation_pa": math.nan}, "inflation_pa"),
    ({"cone_index_pa": 500.0}, "cone_index_pa"),
    ({"carcass_stiffness_pa": -1.0}, "carcass_stiffness_pa"),
    ({"hard_road_angle_rad": 4.0}, "hard_road_angle_rad"),
    ({"inflation_pa": 1e3}, "inflation_pa"),
    ({"superellipse_n": 0.0}, "superellipse_n"),
])
def test_paper_contact_bad_inputs(kwargs, name):
    arguments = {"vertical_load_n": 30e3, "tire": REAR, "inflation_pa": P_REAR,
                 "soil": BLACK_SOIL, "cone_index_pa": 1e6} | kwargs
    with pytest.raises(ValueError, match=name):
        paper_contact(**arguments)


def test_paper_contact_sinking_to_the_axle_raises():
    with pytest.raises(ValueError, match="axle"):
        paper_contact(100e3, REAR, P_REAR, BekkerParameters(1e2, 1e3, 1.0), cone_index_pa=1e6,
                      hard_road_angle_rad=0.5)


# ---- track ---------------------------------------------------------------------------------

def test_track_carries_its_stress_distribution():
    x = np.linspace(-1.4, 1.4, 15)
    stress = 40e3 + 8e3 * x  # linear, heavier in front (seed 002 eq. 8 shape)
    patch = track_contact(x, stress, 0.45, soil=BLACK_SOIL)
    assert patch.load_n == pytest.approx(0.45 * np.trapezoid(stress, x))
    assert patch.area_m2 == pytest.approx(2.8 * 0.45)
    assert patch.length_m == pytest.approx(2.8) and patch.model == "track"
    along = patch.cell_load_n.sum(axis=1) / (patch.lattice.cell_m * 0.45)
    inner = np.abs(patch.lattice.x_m) < 1.39
    np.testing.assert_allclose(along[inner], 40e3 + 8e3 * patch.lattice.x_m[inner], rtol=1e-9)
    across = patch.cell_load_n[patch.lattice.half_nx]
    assert np.ptp(across[across > 0][1:-1]) < 1e-6 * across.max()
    assert patch.sinkage_m == pytest.approx(
        float(bekker_sinkage(patch.mean_stress_pa, 0.45, BLACK_SOIL)))


def test_track_patch_is_centred_on_its_x_range():
    x = np.linspace(0.0, 2.0, 5)
    patch = track_contact(x, np.array([0, 1, 2, 3, 4]) * 1e4, 0.5)
    centroid = patch.cell_load_n.sum(axis=1) @ patch.lattice.x_m / patch.load_n
    # stress 2 (x' + 1) on x' in [-1, 1]: centroid = (4/3) / 4 = 1/3 m ahead of the centre
    assert centroid == pytest.approx(1 / 3, abs=1e-3)


def test_track_patch_takes_a_longitudinal_shift():
    x = np.linspace(-1.4, 1.4, 15)
    centred = track_contact(x, np.full(x.size, 40e3), 0.45, cells=0.04)
    shifted = track_contact(x, np.full(x.size, 40e3), 0.45, longitudinal_shift_m=0.3,
                            lateral_shift_m=0.05, cells=0.04)
    assert centred.centroid_x_m == pytest.approx(0.0, abs=1e-12)
    assert shifted.centroid_x_m == pytest.approx(0.3, abs=1e-12)
    assert shifted.centroid_y_m == pytest.approx(0.05, abs=1e-7)
    assert shifted.load_n == pytest.approx(centred.load_n)
    with pytest.raises(ValueError, match="tips over"):
        track_contact(x, np.full(x.size, 40e3), 0.45, longitudinal_shift_m=1.5, cells=0.04)


@pytest.mark.parametrize(("x", "stress", "width", "name"), [
    ([0.0, 1.0], [1e4, 1e4], 0.0, "width_m"),
    ([0.0], [1e4], 0.5, "x_m and normal_stress_pa"),
    ([0.0, 1.0], [1e4, -1.0], 0.5, "normal_stress_pa"),
    ([0.0, 1.0], [0.0, 0.0], 0.5, "normal_stress_pa"),
    ([1.0, 0.0], [1e4, 1e4], 0.5, "x_m"),
    ([0.0, math.nan], [1e4, 1e4], 0.5, "x_m"),
])
def test_track_bad_inputs(x, stress, width, name):
    with pytest.raises(ValueError, match=name):
        track_contact(x, stress, width)
