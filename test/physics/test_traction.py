import math

import numpy as np
import pytest
from scipy.integrate import quad

from soilcomp_ros.physics.soil import BLACK_SOIL_SANDY_LOAM as SOIL
from soilcomp_ros.physics.traction import (
    ShearLaw,
    compaction_resistance,
    max_tractive_force,
    shear_ratio_janosi_hanamoto,
    shear_ratio_oida,
    shear_ratio_wong,
    traction_slip_curve,
    tractive_force,
)

# Seed 002's pipe-laying crawler: 25.3 t on two tracks. The paper gives no track size; 4.6 m x
# 0.70 m are the assumed values of config/vehicles/pipelayer_crawler.yaml.
MASS_KG, LENGTH_M, WIDTH_M = 25.3e3, 4.6, 0.70
TRACK_LOAD_N = MASS_KG * 9.81 / 2
MEAN_STRESS_PA = TRACK_LOAD_N / (LENGTH_M * WIDTH_M)  # eq. 5: 38.54 kPa
X_M = np.linspace(0.0, LENGTH_M, 2001)


def oida_as_printed(j, kw, kr):
    """Seed 002 eq. 11 transcribed literally."""
    s = math.sqrt(1 - kr)
    base = (1 + (s - 1) / kr) ** (j / kw)
    return kr * (1 - s * base / (s * (1 - 2 / kr) + 2 / kr - 2)) * (1 - base)


@pytest.mark.parametrize("kr", [0.1, 0.5, 0.8, 0.95])
def test_oida_simplification_equals_printed_eq11(kr):
    j = np.linspace(0.0, 0.2, 41)
    expected = [oida_as_printed(value, 0.02, kr) for value in j]
    np.testing.assert_allclose(shear_ratio_oida(j, 0.02, kr), expected, rtol=1e-12, atol=1e-15)


def test_oida_peak_and_residual():
    kw, kr = 0.02, 0.6
    j = np.linspace(0.0, 1.0, 100001)
    ratio = shear_ratio_oida(j, kw, kr)
    assert j[np.argmax(ratio)] == pytest.approx(kw, abs=1e-5)
    assert ratio.max() == pytest.approx(1.0, abs=1e-9)
    assert shear_ratio_oida(10.0, kw, kr) == pytest.approx(kr)


def test_janosi_and_wong_shapes():
    assert shear_ratio_janosi_hanamoto(0.041, 0.041) == pytest.approx(1 - math.exp(-1))
    assert shear_ratio_janosi_hanamoto(5.0, 0.041) == pytest.approx(1.0)
    assert shear_ratio_wong(0.03, 0.03) == pytest.approx(1.0)
    assert shear_ratio_wong(0.015, 0.03) == pytest.approx(0.5 * math.exp(0.5))
    assert shear_ratio_wong(3.0, 0.03) < 1e-40
    assert shear_ratio_janosi_hanamoto(0.0, 0.041) == shear_ratio_wong(0.0, 0.03) == 0.0


def test_uniform_stress_matches_wongs_closed_form():
    # Janosi-Hanamoto with uniform sigma: F = b L (c + sigma tan phi)
    #   [1 - K / (i L) (1 - exp(-i L / K))]   (Wong 2010, the source seed 002 builds eq. 14 on)
    slip = np.array([0.02, 0.05, 0.2, 1.0])
    got = tractive_force(X_M, np.full_like(X_M, MEAN_STRESS_PA), WIDTH_M, slip, SOIL)
    k = SOIL.shear_modulus_k_m
    strength = SOIL.cohesion_pa + MEAN_STRESS_PA * math.tan(SOIL.friction_angle_rad)
    il = slip * LENGTH_M
    expected = WIDTH_M * LENGTH_M * strength * (1 - k / il * (1 - np.exp(-il / k)))
    np.testing.assert_allclose(got, expected, rtol=1e-5)


def test_25t_machine_tends_to_eq9_maximum_and_golden_values():
    # eq. 9 per track: A c + W tan(phi) = 3.22 * 2500 + 124096.5 * tan(28.2 deg) = 74.59 kN.
    f_max = max_tractive_force(LENGTH_M * WIDTH_M, MEAN_STRESS_PA, SOIL)
    assert f_max == pytest.approx(74.59e3, rel=1e-3)
    uniform = np.full_like(X_M, MEAN_STRESS_PA)
    # slip 5 %: factor 1 - 0.041/0.23 (1 - e^-5.61) = 0.8224 -> 61.34 kN per track.
    assert tractive_force(X_M, uniform, WIDTH_M, 0.05, SOIL) == pytest.approx(61.34e3, rel=1e-3)
    assert tractive_force(X_M, uniform, WIDTH_M, 1.0, SOIL) == pytest.approx(f_max, rel=0.01)


def test_linear_stress_distribution_matches_quadrature():
    # Seed 002 eq. 8: sigma_N(x) = m x + n; tool load shifts stress to the rear (positive m).
    n_sigma, m_sigma = 20e3, 8e3  # Pa, Pa/m
    sigma = m_sigma * X_M + n_sigma
    law = ShearLaw("oida", 0.025, kr=0.5)
    tan_phi = math.tan(SOIL.friction_angle_rad)
    for slip in (0.03, 0.3):
        got = tractive_force(X_M, sigma, WIDTH_M, slip, SOIL, law)

        def integrand(x, slip=slip):
            return (SOIL.cohesion_pa + (m_sigma * x + n_sigma) * tan_phi) * law.ratio(slip * x)

        expected = WIDTH_M * quad(integrand, 0.0, LENGTH_M, limit=200)[0]
        assert got == pytest.approx(expected, rel=1e-4)


def test_traction_slip_curves():
    sigma = np.full_like(X_M, MEAN_STRESS_PA)
    slip, force = traction_slip_curve(X_M, sigma, WIDTH_M, SOIL, n_points=51)
    assert slip.shape == force.shape == (51,) and force[0] == 0.0
    assert np.all(np.diff(force) > 0)  # Janosi-Hanamoto: monotone
    _, peaked = traction_slip_curve(X_M, sigma, WIDTH_M, SOIL, ShearLaw("oida", 0.02, kr=0.4))
    assert 0 < np.argmax(peaked) < peaked.size - 1  # Oida: a peak, then towards the residual
    _, fen = traction_slip_curve(X_M, sigma, WIDTH_M, SOIL, ShearLaw("wong", 0.05))
    assert fen[-1] < 0.2 * fen.max()  # Wong eq. 13 decays to zero


def test_compaction_resistance_uniform_and_eq20_disagreement():
    sigma = np.full_like(X_M, MEAN_STRESS_PA)
    # z = (38541 / (24.9e3 / 0.7 + 3.573e6))^(1 / 1.09) = 15.54 mm (eq. 16 with Bekker moduli);
    # eq. 18: F_V = b sigma z / (n + 1) = 0.7 * 38541 * 0.01554 / 2.09 = 200.6 N per track.
    modulus = SOIL.kc / WIDTH_M + SOIL.kphi
    z = (MEAN_STRESS_PA / modulus) ** (1 / SOIL.n)
    assert z == pytest.approx(15.54e-3, abs=1e-5)
    f_v = compaction_resistance(X_M, sigma, WIDTH_M, SOIL)
    assert f_v == pytest.approx(200.6, abs=0.2)
    # Eq. 19-20 as printed sum sigma_i z_i dx without the integral's 1 / (n + 1); per track they
    # would give (2 b / l_CT) / 2 * sigma z l_CT = 419.2 N, 2.09 times eq. 17-18.
    printed_eq20_per_track = WIDTH_M / LENGTH_M * np.trapezoid(sigma * z, X_M)
    assert printed_eq20_per_track == pytest.approx(419.2, abs=0.5)
    assert printed_eq20_per_track / f_v == pytest.approx(SOIL.n + 1)


def test_compaction_resistance_grows_with_load():
    light = compaction_resistance(X_M, 20e3 + 0 * X_M, WIDTH_M, SOIL)
    heavy = compaction_resistance(X_M, 20e3 + 5e3 * X_M, WIDTH_M, SOIL)
    assert heavy > light > 0


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"slip": 1.5}, "slip"),
        ({"slip": np.nan}, "slip"),
        ({"width_m": 0.0}, "width_m"),
        ({"normal_stress_pa": np.full(3, np.nan)}, "finite"),
        ({"normal_stress_pa": np.full(3, -1.0)}, "normal_stress_pa"),
        ({"x_m": np.array([0.0, 2.0, 1.0])}, "increase"),
        ({"x_m": np.array([0.0, 1.0])}, "equal length"),
    ],
)
def test_tractive_force_bad_inputs(kwargs, match):
    args = {
        "x_m": np.array([0.0, 1.0, 2.0]),
        "normal_stress_pa": np.full(3, 3e4),
        "width_m": 0.7,
        "slip": 0.1,
    } | kwargs
    with pytest.raises(ValueError, match=match):
        tractive_force(soil=SOIL, **args)


def test_shear_law_validation():
    with pytest.raises(ValueError, match="shear law name"):
        ShearLaw("bekker", 0.02)
    with pytest.raises(ValueError, match="kr is required"):
        ShearLaw("oida", 0.02)
    with pytest.raises(ValueError, match="kr must be in"):
        ShearLaw("oida", 0.02, kr=1.0)
    with pytest.raises(ValueError, match="k_m"):
        ShearLaw("wong", -0.02)
    with pytest.raises(ValueError, match="j_m"):
        shear_ratio_janosi_hanamoto(-0.1, 0.04)


def test_soil_without_k_needs_an_explicit_law():
    from soilcomp_ros.physics.soil import NORTH_GOWER_LOAM

    with pytest.raises(ValueError, match="no shear_modulus_k_m"):
        tractive_force([0.0, 1.0], [3e4, 3e4], 0.7, 0.1, NORTH_GOWER_LOAM)
    law = ShearLaw("janosi_hanamoto", 0.02)
    assert tractive_force([0.0, 1.0], [3e4, 3e4], 0.7, 0.1, NORTH_GOWER_LOAM, law) > 0
