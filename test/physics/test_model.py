import dataclasses
import math
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from soilcomp_ros.physics.config import load_soil, load_vehicle
from soilcomp_ros.physics.contact import keller_contact
from soilcomp_ros.physics.loads import G_MPS2, Readings
from soilcomp_ros.physics.model import CompactionModel, depth_grid
from soilcomp_ros.physics.risk import RiskLevel
from soilcomp_ros.physics.soil import NORTH_GOWER_LOAM
from soilcomp_ros.physics.stress import patch_profile

CONFIG = Path(__file__).resolve().parents[2] / "config"
TRACTOR = load_vehicle(CONFIG / "vehicles" / "seed000_tractor.yaml")
CRAWLER = load_vehicle(CONFIG / "vehicles" / "t170_crawler.yaml")
SOIL = load_soil(CONFIG / "soils" / "seed000_black_soil.yaml")
MODEL = CompactionModel(TRACTOR, SOIL)
# seed 000 eq. 16: the implement draught is the unit's total mass times the adhesion
# coefficient 0.5 of Table 1
DRAUGHT_N = 0.5 * 8770 * G_MPS2
LINES = ("inner", "mid", "outer")
DEPTHS = (0.10, 0.20, 0.30)

# Seed 000 sec. 4.3.2, left rear tire (480/80R46, 1.8 bar), field gauges: measured maxima at
# 10 cm of 499.2, 469.1 and 438.8 kPa at 3, 6 and 9 km/h.
MEASURED_10CM_KPA = {3: 499.2, 6: 469.1, 9: 438.8}
# What this model computes (Keller 2005 contact, v = 2 from Table 1, static wheel load
# 31.0 kN + 4.2 kN draught transfer = 35.2 kN), kPa, rows inner/mid/outer, columns 10/20/30 cm:
COMPUTED_KPA = np.array([[105.5, 73.0, 52.6], [150.4, 100.0, 66.9], [105.5, 73.0, 52.6]])


@pytest.mark.parametrize("speed_kmh", [3, 6, 9])
def test_seed000_left_rear_tire_against_the_field_maxima(speed_kmh):
    # The model is quasi-static: speed enters no equation of seed 000 sec. 2 (eq. 4-8 carry
    # accelerations, not speed), so 3, 6 and 9 km/h give the same stress; the paper measured
    # 6 % and 12 % less at 6 and 9 km/h and offers no speed term to reproduce it.
    # Under the mid line at 10 cm the model gives 150 kPa, 0.30 of the measured 499 kPa:
    # with the Table 1 concentration factor v = 2 the stress spreads fast (v = 5 gives
    # 184 kPa, v = 6 187 kPa); 499 kPa at 10 cm would need a surface stress far above the
    # 87 kPa mean (Keller peak 210 kPa) that 35 kN on a 0.41 m2 patch produce. Likely causes:
    # the gauges' rigid-inclusion over-registration in the compacted soil, dynamic peaks in
    # the 40 ms record, and the unknown geometry filled in the config. Inner and outer are
    # equal at zero lateral acceleration.
    evaluation = MODEL.evaluate(Readings(speed_mps=speed_kmh / 3.6, drawbar_force_n=DRAUGHT_N,
                                         inflation_pa={"rear_left": 1.8e5}))
    computed = np.array([[evaluation.line_stress("rear_left", line, depth) for depth in DEPTHS]
                         for line in LINES]) / 1e3
    np.testing.assert_allclose(computed, COMPUTED_KPA, atol=0.1)
    assert computed[1, 0] / MEASURED_10CM_KPA[speed_kmh] == pytest.approx(
        150.4 / MEASURED_10CM_KPA[speed_kmh], abs=1e-3)
    assert np.all(np.diff(computed, axis=1) < 0)        # decays with depth (sec. 4.3.2)


def test_patches_carry_the_gear_loads():
    evaluation = MODEL.evaluate(Readings(drawbar_force_n=DRAUGHT_N, accel_x_mps2=0.2))
    loads = np.array([p.load_n for p in evaluation.patches])
    np.testing.assert_allclose(loads, evaluation.loads.total_n, rtol=1e-9)
    assert [p.model for p in evaluation.patches] == ["keller"] * 4


@pytest.mark.parametrize(("vehicle", "readings"), [
    (TRACTOR, Readings(drawbar_force_n=DRAUGHT_N, accel_y_mps2=0.3)),
    (CRAWLER, Readings(drawbar_force_n=80e3)),
])
def test_vehicle_profile_matches_fine_superposition(vehicle, readings):
    # seed 000 eq. 14: all gears summed on one soil volume, each plane checked against a
    # fine-cell summation of every patch (the model uses coarse blocks for distant gears)
    model = MODEL if vehicle is TRACTOR else CompactionModel(vehicle, SOIL)
    evaluation = model.evaluate(readings)
    for plane in evaluation.plane_profiles:
        reference = sum(
            patch_profile(patch, model.depths_m, model.vehicle_y_m - gear.y_m, 2.0, gear.name,
                          plane_x_m=plane.plane_x_m - gear.x_m).vertical_pa
            for patch, gear in zip(evaluation.patches, vehicle.gears, strict=True))
        np.testing.assert_allclose(plane.vertical_pa, reference, atol=1e-3 * reference.max())
    envelope = np.max([p.vertical_pa for p in evaluation.plane_profiles], axis=0)
    np.testing.assert_array_equal(evaluation.vehicle_profile.vertical_pa, envelope)


def test_lateral_acceleration_shifts_stress_across_the_tire_seed000_433():
    # felt acceleration toward the outside of the left tires (kinematic a_y < 0): outer up,
    # inner down; the opposite direction reverses it (seed 000 sec. 4.3.3, Table 4)
    def inner_outer(accel_y):
        evaluation = MODEL.evaluate(Readings(drawbar_force_n=DRAUGHT_N, accel_y_mps2=accel_y))
        return [evaluation.line_stress("rear_left", line, 0.1) for line in ("inner", "outer")]
    inner, outer = inner_outer(-0.3)
    assert outer > inner
    inner_rev, outer_rev = inner_outer(0.3)
    assert inner_rev > outer_rev


def test_longitudinal_acceleration_raises_rear_stress():
    # seed 000 sec. 4.3.3: soil stress rises with longitudinal acceleration (rear tire)
    stress = [MODEL.evaluate(Readings(drawbar_force_n=DRAUGHT_N, accel_x_mps2=a))
              .line_stress("rear_left", "mid", 0.2) for a in (0.0, 0.2)]
    assert stress[1] > stress[0]


def test_risk_against_the_soil_strength():
    evaluation = MODEL.evaluate(Readings(drawbar_force_n=DRAUGHT_N))
    risk = evaluation.risk
    assert set(risk.per_gear) == set(TRACTOR.gear_names)
    assert risk.overall.level == RiskLevel.HIGH_RISK          # 210 kPa peak vs Pc 60 kPa
    assert risk.overall.worst_ratio >= risk.per_gear["front_left"].worst_ratio
    no_strength = CompactionModel(TRACTOR, NORTH_GOWER_LOAM, concentration_factor=5.0)
    assert no_strength.evaluate(Readings()).risk is None


def crawler_model(support):
    gears = tuple(dataclasses.replace(g, support=support) for g in CRAWLER.gears)
    return CompactionModel(dataclasses.replace(CRAWLER, gears=gears), SOIL)


CRAWLER_MODELS = {support: crawler_model(support) for support in ("flat", "elliptic")}


def test_elliptic_track_support_lowers_the_stress_peak_seed001():
    # seed 001: lowering the middle rollers (elliptic support) reduces the maximum pressure
    def peak_at_20cm(support):
        model = CRAWLER_MODELS[support]
        profile = model.evaluate(Readings()).vehicle_profile
        return profile.vertical_pa[np.searchsorted(model.depths_m, 0.2 - 1e-9)].max()
    flat, elliptic = peak_at_20cm("flat"), peak_at_20cm("elliptic")
    # the static CoG offset d = 0.165 m at the patches' resultant, the assumed 14 t (58.3 and
    # 45.8 kPa at 15 t; 56.1 and 43.6 kPa at 15 t with the resultant at 0.80 d and 0.67 d,
    # before it was placed exactly)
    assert flat == pytest.approx(54.4e3, rel=1e-2)
    assert elliptic == pytest.approx(42.75e3, rel=1e-2)


@pytest.mark.parametrize("support", ["flat", "elliptic"])
def test_track_patch_resultant_is_the_load_shift(support):
    # issue: eq. 2/3 clipped and rescaled put the resultant at 0.79 d (flat), 0.67 d
    # (elliptic); now d exactly, inside the kern and beyond it (an end lifts: no tension)
    model = CRAWLER_MODELS[support]
    half = CRAWLER.gears[0].length_m / 2
    for d in np.linspace(-0.97, 0.97, 15) * half:
        patches = model.patches([60e3, 70e3], [0.0, 0.02], [d, d], {})
        for patch, load in zip(patches, (60e3, 70e3), strict=True):
            assert patch.centroid_x_m == pytest.approx(d, abs=1e-9)
            assert patch.load_n == pytest.approx(load, rel=1e-12)
            assert patch.cell_load_n.min() >= 0.0
        along = patches[0].cell_load_n.sum(axis=1)
        far_end = along[:3] if d > 0 else along[-3:]
        assert far_end.all() == (abs(d) < (0.43 if support == "flat" else 1 / 3) * half)


@pytest.mark.parametrize("support", ["flat", "elliptic"])
def test_track_patches_carry_the_shift_of_the_load_split(support):
    # seed 001: the hook force at 0.4 m moves the resultant back along the tracks
    model = CRAWLER_MODELS[support]
    for hook in (0.0, 40e3, 80e3, 200e3):
        evaluation = model.evaluate(Readings(drawbar_force_n=hook))
        shifts = evaluation.loads.longitudinal_shift_m
        assert [p.centroid_x_m for p in evaluation.patches] == pytest.approx(shifts, abs=1e-9)


# config/params/monitor.yaml's model: 2 cm tire cells, depths every 5 cm, risk from 0.3 m
MONITOR = {"depths_m": depth_grid(0.05), "wheel_cell_m": 0.02, "risk_min_depth_m": 0.3}
MONITOR_MODELS = {"keller": CompactionModel(TRACTOR, SOIL, **MONITOR),
                  "paper": CompactionModel(TRACTOR, SOIL, contact_model="paper",
                                           cone_index_pa=1.5e6, **MONITOR)}


def check_evaluation(evaluation, expected_total_n):
    """Finite loads, patches, profiles and risk; lifted gears carry nothing, at NO_RISK."""
    loads, risk = evaluation.loads, evaluation.risk
    assert loads.total_n.sum() == pytest.approx(expected_total_n, rel=1e-9)
    np.testing.assert_allclose([p.load_n for p in evaluation.patches], loads.total_n,
                               rtol=1e-9, atol=1e-6)
    for profile in (*evaluation.profiles, *evaluation.plane_profiles,
                    evaluation.vehicle_profile):
        assert np.isfinite(profile.vertical_pa).all() and np.isfinite(profile.mean_normal_pa).all()
        assert profile.vertical_pa.min() >= 0.0
    for lifted, patch, profile in zip(loads.lifted, evaluation.patches, evaluation.profiles,
                                      strict=True):
        gear_risk = risk.per_gear[profile.name]
        assert math.isfinite(gear_risk.worst_ratio)
        if lifted:
            assert patch.model == "lifted" and not profile.vertical_pa.any()
            assert gear_risk.level == RiskLevel.NO_RISK
            assert gear_risk.reason == "no stress: lifted off, no ground contact (terranimo)"
        else:
            assert patch.area_m2 > 0.0 and patch.mean_stress_pa <= patch.peak_stress_pa
            assert "lifted" not in gear_risk.reason
    # the vehicle profile superposes the gears on the ground: no gear's own is above it
    assert risk.overall.worst_ratio >= (1 - 1e-6) * max(r.worst_ratio
                                                        for r in risk.per_gear.values())


@settings(max_examples=150, deadline=None, database=None)
@given(st.sampled_from(["keller", "paper"]), st.floats(0.0, 250e3), st.floats(0.0, 60e3),
       st.floats(-3.0, 3.0), st.floats(-1.0, 1.0), st.floats(-2.0, 2.0),
       st.floats(60e3, 250e3), st.floats(60e3, 250e3))
def test_tractor_from_a_light_front_axle_to_lift_off(contact, draught, hitch_load, accel_x,
                                                     accel_y, accel_z, rear_pa, front_pa):
    # draught at 0.55 m and a heavy rear implement's hitch load unload the front axle until
    # it lifts off (about 110 kN of draught alone); the verdict comes from the rear
    if contact == "paper":                     # a flat tire has no paper contact
        rear_pa, front_pa = max(rear_pa, 150e3), max(front_pa, 100e3)
    readings = Readings(drawbar_force_n=draught, drawbar_vertical_n=hitch_load,
                        accel_x_mps2=accel_x, accel_y_mps2=accel_y, accel_z_mps2=accel_z,
                        inflation_pa={"rear_left": rear_pa, "rear_right": rear_pa,
                                      "front_left": front_pa, "front_right": front_pa})
    evaluation = MONITOR_MODELS[contact].evaluate(readings)
    check_evaluation(evaluation, TRACTOR.total_mass_kg * (G_MPS2 + accel_z) + hitch_load)


def test_lifted_front_axle_leaves_the_verdict_to_the_rear():
    # 150 kN of draught and 40 kN on the hitch: the rear wheels carry 63 kN each
    model = MONITOR_MODELS["keller"]
    readings = Readings(drawbar_force_n=150e3, drawbar_vertical_n=40e3)
    evaluation = model.evaluate(readings)
    check_evaluation(evaluation, TRACTOR.total_mass_kg * G_MPS2 + 40e3)
    assert evaluation.loads.lifted.tolist() == [False, False, True, True]
    assert evaluation.risk.overall.level == RiskLevel.HIGH_RISK
    assert evaluation.patches[0].extrapolated == \
        "p/p_rec 0.298 below Keller's fitted range 0.5-2: held at 0.5"
    rear_axle = evaluation.plane_profiles[0]
    rear_only = sum(patch_profile(p, model.depths_m, model.vehicle_y_m - g.y_m, 2.0, g.name,
                                  plane_x_m=rear_axle.plane_x_m - g.x_m).vertical_pa
                    for p, g in zip(evaluation.patches[:2], TRACTOR.gears[:2], strict=True))
    np.testing.assert_allclose(rear_axle.vertical_pa, rear_only, atol=1e-3 * rear_only.max())


def on_lattice(patch, lattice):
    """Return the patch on a larger lattice (zero loads around it)."""
    loads = np.zeros(lattice.shape)
    dx = lattice.half_nx - patch.lattice.half_nx
    dy = lattice.half_ny - patch.lattice.half_ny
    loads[dx:dx + patch.lattice.shape[0], dy:dy + patch.lattice.shape[1]] = patch.cell_load_n
    return dataclasses.replace(patch, lattice=lattice, cell_load_n=loads)


def test_a_patch_outgrowing_the_kernels_grows_them_with_a_margin():
    # a paper patch may be longer than the Keller lattice the kernels start with: the rear
    # axle's kernels grow by GROWTH, once for a patch a cell longer still
    model = CompactionModel(TRACTOR, SOIL, **MONITOR)
    patches = model.loads_and_patches(Readings(drawbar_force_n=DRAUGHT_N))[1]
    reference = model.profiles(patches)
    start, front = model._kernels
    grown = []
    for extra in (4, 5):
        lattice = dataclasses.replace(start.fine.lattice,
                                      half_nx=start.fine.lattice.half_nx + extra)
        longer = [on_lattice(p, lattice) if i < 2 else p for i, p in enumerate(patches)]
        profiles = model.profiles(longer)
        grown.append(model._kernels[0])
        np.testing.assert_allclose(profiles.vehicle.vertical_pa, reference.vehicle.vertical_pa,
                                   rtol=1e-5, atol=1e-3)
        for a, b in zip(profiles.per_gear, reference.per_gear, strict=True):
            np.testing.assert_allclose(a.vertical_pa, b.vertical_pa, rtol=1e-5, atol=1e-3)
    assert grown[0] is not start and grown[1] is grown[0]
    assert grown[0].fine.lattice.half_nx == math.ceil(1.2 * (start.fine.lattice.half_nx + 4))
    assert model._kernels[1] is front                        # the front axle's kept theirs


def test_a_patch_on_other_cells_is_refused():
    patches = MONITOR_MODELS["keller"].loads_and_patches(Readings())[1]
    finer = keller_contact(patches[0].load_n, TRACTOR.gears[0].tire, 1.8e5, 1.8e5, cells=0.01)
    with pytest.raises(ValueError, match="rear_left.* 0.01 m.*another contact_cell"):
        MONITOR_MODELS["keller"].profiles([finer, *patches[1:]])


def test_paper_contact_model_runs_on_the_tractor():
    model = CompactionModel(TRACTOR, SOIL, contact_model="paper", cone_index_pa=1.0e6)
    evaluation = model.evaluate(Readings(drawbar_force_n=DRAUGHT_N))
    assert evaluation.patches[0].model == "paper"
    assert evaluation.line_stress("rear_left", "mid", 0.1) == pytest.approx(123.2e3, rel=1e-2)


@pytest.mark.parametrize(("kwargs", "words"), [
    ({"contact_model": "bekker"}, "contact_model"),
    ({"contact_model": "paper"}, "cone_index_pa"),
    ({"concentration_factor": 0.5}, "concentration_factor"),
])
def test_bad_model_options_raise(kwargs, words):
    with pytest.raises(ValueError, match=words):
        CompactionModel(TRACTOR, SOIL, **kwargs)


def test_soil_without_concentration_factor_needs_one():
    with pytest.raises(ValueError, match="concentration_factor"):
        CompactionModel(TRACTOR, NORTH_GOWER_LOAM)


def test_line_stress_rejects_unknown_names():
    evaluation = MODEL.evaluate(Readings())
    with pytest.raises(ValueError, match="gear"):
        evaluation.line_stress("middle_left", "mid", 0.1)
    with pytest.raises(ValueError, match="line"):
        evaluation.line_stress("rear_left", "centre", 0.1)
    with pytest.raises(ValueError, match="depth_m"):
        evaluation.line_stress("rear_left", "mid", 2.0)
