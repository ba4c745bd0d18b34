import dataclasses
import math

import numpy as np
import pytest

from soilcomp_ros.physics.sinkage import BekkerParameters, wheel_sinkage
from soilcomp_ros.physics.soil import (
    BLACK_SOIL_SANDY_LOAM,
    NORTH_GOWER_LOAM,
    SOIL_PRESETS,
    UPLAND_SANDY_LOAM,
    Soil,
    StrengthProfile,
    pc_schjonning_lamande_2018,
    pc_severiano_2013,
    soil_preset,
)


def test_seed000_table1_black_soil_preset():
    s = soil_preset("black_soil_sandy_loam")
    assert (s.kc, s.kphi, s.n) == (24.9e3, 3.573e6, 1.09)
    assert s.cohesion_pa == 2.5e3
    assert s.friction_angle_rad == pytest.approx(0.492183, abs=1e-6)  # 28.2 deg
    assert (s.shear_modulus_k_m, s.concentration_factor) == (0.041, 2.0)


def test_seed004_table4_presets_in_si():
    assert (NORTH_GOWER_LOAM.kc, NORTH_GOWER_LOAM.kphi, NORTH_GOWER_LOAM.n) == (
        41.6e3,
        2471e3,
        0.73,
    )
    assert NORTH_GOWER_LOAM.cohesion_pa == 6.1e3
    assert math.degrees(NORTH_GOWER_LOAM.friction_angle_rad) == pytest.approx(26.6)
    assert (UPLAND_SANDY_LOAM.kc, UPLAND_SANDY_LOAM.kphi, UPLAND_SANDY_LOAM.n) == (
        65.5e3,
        1418e3,
        0.97,
    )
    assert UPLAND_SANDY_LOAM.cohesion_pa == 3.3e3
    assert math.degrees(UPLAND_SANDY_LOAM.friction_angle_rad) == pytest.approx(33.7)
    assert NORTH_GOWER_LOAM.shear_limit_m == UPLAND_SANDY_LOAM.shear_limit_m == 0.005


@pytest.mark.parametrize(
    ("soil", "width_m", "rim_in", "aspect", "table5_m"),
    [
        (NORTH_GOWER_LOAM, 0.54, 28, 0.65, 0.024),  # tire TA 540/65R28
        (NORTH_GOWER_LOAM, 0.42, 30, 0.70, 0.030),  # tire TB 420/70R30
        (UPLAND_SANDY_LOAM, 0.54, 28, 0.65, 0.063),
        (UPLAND_SANDY_LOAM, 0.42, 30, 0.70, 0.075),
    ],
)
def test_seed004_presets_reproduce_table5_sinkage_at_32kn(soil, width_m, rim_in, aspect, table5_m):
    # Seed 004 Table 5: sinkage of the slick rear tire under 32 kN by Bekker eq. 3. The slick-
    # wheel integration gives 0.0234/0.0291/0.0614/0.0732 m, within 4 % of the printed values.
    diameter = rim_in * 0.0254 + 2 * aspect * width_m
    bekker = BekkerParameters(soil.kc, soil.kphi, soil.n)
    assert wheel_sinkage(32e3, width_m, diameter, bekker) == pytest.approx(table5_m, rel=0.04)


def test_ngl_is_the_harder_soil():
    # Seed 004 sec. 4: "NGL is the harder soil whereas USL is the softer one".
    for width in (0.42, 0.54):
        ngl = NORTH_GOWER_LOAM.kc / width + NORTH_GOWER_LOAM.kphi
        usl = UPLAND_SANDY_LOAM.kc / width + UPLAND_SANDY_LOAM.kphi
        assert ngl > 1.5 * usl


def test_presets_are_keyed_by_name_and_unknown_name_fails():
    assert all(SOIL_PRESETS[name].name == name for name in SOIL_PRESETS)
    assert soil_preset("north_gower_loam") is NORTH_GOWER_LOAM
    with pytest.raises(ValueError, match="unknown soil preset 'clay'"):
        soil_preset("clay")


def test_schjonning_lamande_2018_golden():
    # BD 1.5 g/cm3, clay 0.20, h = 100 hPa (pF 2):
    # (-26.51 + 25.57*1.5 - 20.40*0.2 + 10.26*0.2*2)^2 = 11.869^2 = 140.873 kPa
    assert pc_schjonning_lamande_2018(1500.0, 0.20, 10e3) == pytest.approx(140.873e3, rel=1e-5)
    # vectorised over depths: BD 1.3 and 1.6 g/cm3, clay 0.1, pF 2.5 (h = 316.23 hPa):
    # (-26.51 + 33.241 - 2.04 + 2.565)^2 = 7.256^2 = 52.650 kPa; 14.927^2 = 222.815 kPa
    pc = pc_schjonning_lamande_2018([1300.0, 1600.0], 0.10, 10**2.5 * 100)
    np.testing.assert_allclose(pc, [52.6495e3, 222.8153e3], rtol=1e-5)


def test_schjonning_rejects_inputs_outside_its_range():
    with pytest.raises(ValueError, match="bracket is negative"):
        pc_schjonning_lamande_2018(900.0, 0.5, 1e3)
    with pytest.raises(ValueError, match="bulk_density_kg_m3"):
        pc_schjonning_lamande_2018(2700.0, 0.2, 1e4)
    with pytest.raises(ValueError, match="clay_fraction"):
        pc_schjonning_lamande_2018(1500.0, 20.0, 1e4)  # percent instead of a fraction
    with pytest.raises(ValueError, match="matric_suction_pa"):
        pc_schjonning_lamande_2018(1500.0, 0.2, float("nan"))


@pytest.mark.parametrize(
    ("clay", "suction_pa", "pc_kpa"),
    [
        (0.15, 10e3, 182.217),  # 129 * 10^0.15
        (0.20, 10e3, 182.217),  # 20 % belongs to the <= 20 % class
        (0.25, 100e3, 224.369),  # 123.3 * 100^0.13
        (0.35, 33e3, 154.016),  # 85 * 33^0.17
        (0.45, 1500e3, 225.888),  # 70.1 * 1500^0.16
        (0.60, 10e3, 88.566),  # 62.7 * 10^0.15
    ],
)
def test_severiano_2013_classes(clay, suction_pa, pc_kpa):
    assert pc_severiano_2013(clay, suction_pa) == pytest.approx(pc_kpa * 1e3, rel=1e-4)


def test_severiano_is_vectorised_across_class_bounds():
    pc = pc_severiano_2013([0.2, 0.2 + 1e-9, 0.31, 0.37, 0.52, 0.53], 10e3)
    np.testing.assert_allclose(
        pc / 1e3, [182.217, 166.327, 166.327, 125.724, 101.325, 88.566], rtol=1e-4
    )


def test_profile_interpolates_and_holds_end_values():
    p = StrengthProfile([0.1, 0.3], [100e3, 140e3])
    assert isinstance(p.depths_m, tuple)
    np.testing.assert_allclose(p.at([0.0, 0.1, 0.2, 0.3, 1.0]), [100e3, 100e3, 120e3, 140e3, 140e3])
    assert StrengthProfile.uniform(90e3).at(0.7) == 90e3


def test_profile_from_pedotransfer_per_depth():
    p = StrengthProfile.from_pedotransfer(
        [0.1, 0.3, 0.5],
        clay_fraction=[0.15, 0.25, 0.60],
        matric_suction_pa=[10e3, 100e3, 10e3],
        model="severiano_2013",
    )
    assert p.source == "severiano_2013"
    np.testing.assert_allclose(np.array(p.pc_pa) / 1e3, [182.217, 224.369, 88.566], rtol=1e-4)
    q = StrengthProfile.from_pedotransfer([0.1, 0.4], 0.2, 10e3, bulk_density_kg_m3=1500.0)
    np.testing.assert_allclose(q.pc_pa, [140.873e3] * 2, rtol=1e-5)


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"depths_m": [0.3, 0.1], "pc_pa": [1e5, 1e5]}, "strictly increasing"),
        ({"depths_m": [-0.1], "pc_pa": [1e5]}, "depths_m"),
        ({"depths_m": [0.1], "pc_pa": [0.0]}, "pc_pa must be > 0"),
        ({"depths_m": [0.1, 0.2], "pc_pa": [1e5]}, "equal length"),
        ({"depths_m": [], "pc_pa": []}, "non-empty"),
        ({"depths_m": [0.1], "pc_pa": [float("nan")]}, "pc_pa must be finite"),
    ],
)
def test_profile_rejects_bad_tables(kwargs, match):
    with pytest.raises(ValueError, match=match):
        StrengthProfile(**kwargs)


def test_pedotransfer_rejects_unknown_model_and_missing_density():
    with pytest.raises(ValueError, match="model must be one of"):
        StrengthProfile.from_pedotransfer([0.1], 0.2, 1e4, 1500.0, model="horn")
    with pytest.raises(ValueError, match="bulk_density_kg_m3 is required"):
        StrengthProfile.from_pedotransfer([0.1], 0.2, 1e4)


def test_soil_strength_profile_configured_computed_or_missing():
    configured = StrengthProfile([0.1, 0.5], [80e3, 120e3])
    soil = dataclasses.replace(BLACK_SOIL_SANDY_LOAM, precompression=configured)
    assert soil.strength_profile() is configured
    computed = dataclasses.replace(
        BLACK_SOIL_SANDY_LOAM, bulk_density_kg_m3=1500.0, clay_fraction=0.2, matric_suction_pa=1e4
    ).strength_profile()
    assert computed.at(0.4) == pytest.approx(140.873e3, rel=1e-5)
    with pytest.raises(ValueError, match="no precompression profile"):
        BLACK_SOIL_SANDY_LOAM.strength_profile()


@pytest.mark.parametrize(
    ("field", "value"),
    [
        ("kc", float("nan")),
        ("kphi", -1.0),
        ("n", 0.0),
        ("cohesion_pa", -1.0),
        ("friction_angle_rad", math.pi / 2),
        ("friction_angle_rad", 28.2),  # degrees by mistake
        ("shear_modulus_k_m", 0.0),
        ("concentration_factor", 0.5),
        ("bulk_density_kg_m3", 2700.0),
        ("clay_fraction", 1.5),
        ("matric_suction_pa", -10.0),
        ("shear_limit_m", float("inf")),
    ],
)
def test_soil_rejects_impossible_values_naming_the_field(field, value):
    with pytest.raises(ValueError, match=f"^{field} must"):
        dataclasses.replace(BLACK_SOIL_SANDY_LOAM, **{field: value})


def test_soil_is_frozen_and_plain():
    soil = Soil("x", 1e3, 1e6, 1.0, 0.0, 0.5)
    with pytest.raises(dataclasses.FrozenInstanceError):
        soil.n = 2.0  # type: ignore[misc]
    assert soil.precompression is None and soil.concentration_factor is None
