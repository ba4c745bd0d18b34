import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from soilcomp_ros.physics.risk import (
    HORN_FLEIGE,
    TERRANIMO,
    RiskClasses,
    RiskLevel,
    classify,
    exceeds_50_at_50,
    pc_class,
    stress_at_depth,
)
from soilcomp_ros.physics.soil import StrengthProfile

PC_150 = StrengthProfile.uniform(150e3)


def test_reason_text_and_worst_cell():
    depths = [0.1, 0.35, 0.6]
    stress = [[100e3, 120e3], [150e3, 182e3], [40e3, 60e3]]
    result = classify(depths, stress, PC_150)
    assert result.level is RiskLevel.HIGH_RISK
    assert (result.worst_depth_m, result.worst_index) == (0.35, (1, 1))
    assert result.worst_ratio == pytest.approx(182 / 150)
    assert (result.worst_stress_pa, result.worst_pc_pa) == (182e3, 150e3)
    assert result.reason.startswith("sigma 182 kPa at 0.35 m is 1.21 x Pc (150 kPa): high risk")
    np.testing.assert_array_equal(result.levels, [[1, 1], [1, 2], [0, 0]])  # 1.0 x Pc: risk


@pytest.mark.parametrize(
    ("ratio", "terranimo", "horn_fleige"),
    [
        (0.49, RiskLevel.NO_RISK, RiskLevel.NO_RISK),
        (0.50, RiskLevel.RISK, RiskLevel.NO_RISK),
        (0.65, RiskLevel.RISK, RiskLevel.NO_RISK),
        (0.66, RiskLevel.RISK, RiskLevel.RISK),
        (0.90, RiskLevel.RISK, RiskLevel.RISK),
        (1.10, RiskLevel.HIGH_RISK, RiskLevel.RISK),
        (1.24, RiskLevel.HIGH_RISK, RiskLevel.RISK),
        (1.25, RiskLevel.HIGH_RISK, RiskLevel.HIGH_RISK),
    ],
)
def test_class_bounds(ratio, terranimo, horn_fleige):
    stress = [[ratio * 150e3]]
    assert classify([0.3], stress, PC_150).level is terranimo
    assert classify([0.3], stress, PC_150, classes="horn_fleige").level is horn_fleige
    assert classify([0.3], stress, PC_150, classes=HORN_FLEIGE).level is horn_fleige


def test_worst_depth_follows_ratio_not_stress():
    # Pc falls faster with depth than the stress: the worst cell is the deepest one.
    strength = StrengthProfile([0.1, 0.5], [400e3, 60e3])
    result = classify([0.1, 0.3, 0.5], [300e3, 150e3, 70e3], strength)
    assert result.worst_depth_m == 0.5
    assert result.worst_ratio == pytest.approx(70 / 60)
    assert result.level is RiskLevel.HIGH_RISK
    np.testing.assert_allclose(result.ratios, [0.75, 150 / 230, 70 / 60])


def test_no_risk_reason():
    result = classify([0.2, 0.4], np.full((2, 5), 30e3), PC_150)
    assert result.level is RiskLevel.NO_RISK
    assert result.worst_depth_m == 0.2  # first of equal ratios
    assert "0.20 x Pc" in result.reason and "no risk" in result.reason


@pytest.mark.parametrize(
    ("depths", "stress", "match"),
    [
        ([0.1, 0.2], [1e5, np.nan], "NaN"),
        ([0.1, 0.2], [1e5, np.inf], "NaN or inf"),
        ([0.1, 0.2], [1e5, -1.0], ">= 0"),
        ([0.1, 0.2], [1e5, 1e5, 1e5], "shape"),
        ([0.1, np.nan], [1e5, 1e5], "depths_m"),
        ([], [], "depths_m"),
    ],
)
def test_bad_inputs(depths, stress, match):
    with pytest.raises(ValueError, match=match):
        classify(depths, stress, PC_150)


def test_unknown_class_name_and_bad_class_definitions():
    with pytest.raises(ValueError, match="classes must be one of"):
        classify([0.1], [1e5], PC_150, classes="soilflex")
    with pytest.raises(ValueError, match="bounds"):
        RiskClasses("x", (1.0, 0.5), (RiskLevel.NO_RISK,) * 3)
    with pytest.raises(ValueError, match="levels"):
        RiskClasses("x", (0.5,), (RiskLevel.HIGH_RISK, RiskLevel.NO_RISK))


@given(
    st.lists(st.floats(0.0, 1e6), min_size=1, max_size=8),
    st.floats(1.0, 10.0),
    st.sampled_from([TERRANIMO, HORN_FLEIGE]),
)
def test_more_stress_never_lowers_the_risk(stress, factor, classes):
    depths = np.linspace(0.0, 1.0, len(stress))
    strength = StrengthProfile([0.0, 1.0], [200e3, 80e3])
    low = classify(depths, stress, strength, classes)
    high = classify(depths, np.asarray(stress) * factor, strength, classes)
    assert high.level >= low.level
    assert np.all(high.levels >= low.levels)


def test_rule_of_thumb_50_kpa_at_50_cm():
    depths = [0.3, 0.4, 0.6, 0.8]
    stress = np.array([[90e3, 80e3], [70e3, 64e3], [40e3, 38e3], [20e3, 20e3]])
    assert stress_at_depth(depths, stress, 0.5) == pytest.approx(55e3)  # max lateral, then interp
    assert exceeds_50_at_50(depths, stress)
    assert not exceeds_50_at_50(depths, stress * 0.9)
    with pytest.raises(ValueError, match="outside depths_m"):
        exceeds_50_at_50([0.1, 0.3], [1e5, 1e5])


@pytest.mark.parametrize(
    ("pc_kpa", "name"),
    [
        (29.9, "very low"),
        (30, "low"),
        (75, "medium"),
        (90, "high"),
        (149, "very high"),
        (150, "extremely high"),
        (400, "extremely high"),
    ],
)
def test_pc_classes(pc_kpa, name):
    assert pc_class(pc_kpa * 1e3) == name


def test_pc_class_rejects_non_positive():
    with pytest.raises(ValueError, match="pc_pa"):
        pc_class([1e5, 0.0])
