import math

import numpy as np
import pytest

from soilcomp_ros.physics.rut import (
    SEED001_FIELD,
    SEED003_TABLE1,
    G,
    RepeatedLoadSoil,
    RutCase,
    contact_time,
    critical_speed,
    density_after_rut,
    rut_depth,
    rut_depth_after_loads,
    rut_depth_at_speed,
    support_shape_coefficient,
    time_to_full_depth,
)

# Seed 003 Results: depth reached after 0.03, 0.06, 0.09 and 0.13 s (cumulative sums of the
# printed increments 3.95 + 3.82 + 2.95 + 1.57 cm, ...), per tire inflation.
PAPER_CUMULATIVE_CM = {
    0.14e6: [3.95, 7.77, 10.72, 12.29],
    0.18e6: [4.27, 8.43, 11.76, 13.86],
    0.22e6: [4.62, 9.15, 12.77, 15.04],
}
TIMES_S = np.array([0.03, 0.06, 0.09, 0.13])


def _depth(case: RutCase, t):
    return rut_depth(t, case.contact_pressure_pa, case.r0_pa, case.k_pa_per_m, case.max_depth_m)


@pytest.mark.parametrize("case", SEED003_TABLE1, ids=lambda c: f"{c.inflation_pa / 1e6} MPa")
def test_eq8_reproduces_the_papers_depth_increments(case):
    # Largest gap 0.07 cm (3.88 vs 3.95 cm in the first 0.03 s at 0.14 MPa).
    got_cm = _depth(case, TIMES_S) * 100
    np.testing.assert_allclose(got_cm, PAPER_CUMULATIVE_CM[case.inflation_pa], atol=0.1)


def test_table1_k_row_as_extracted_does_not_reproduce_the_paper():
    # The extracted table pairs k = 2742831 Pa/m with P = 92523 Pa (0.14 MPa). That pairing
    # gives 4.71 cm after 0.03 s against the paper's 3.95 cm and reaches l_max in 0.111 s, not
    # ~0.13 s; the reversed k row (SEED003_TABLE1) gives 3.88 cm and 0.130 s.
    c = SEED003_TABLE1[0]
    as_extracted = rut_depth(0.03, c.contact_pressure_pa, c.r0_pa, 2742831.0, c.max_depth_m)
    assert as_extracted * 100 == pytest.approx(4.709, abs=0.005)
    t_full = time_to_full_depth(c.contact_pressure_pa, c.r0_pa, 2742831.0, c.max_depth_m)
    assert t_full == pytest.approx(0.1111, abs=1e-4)


def test_time_to_full_depth_is_about_013_s():
    # Paper: "the time to reach the maximum depth ... is almost unchanged and is about 0.13 s".
    # Formula: 0.1303, 0.1364, 0.1361 s.
    times = [
        time_to_full_depth(c.contact_pressure_pa, c.r0_pa, c.k_pa_per_m, c.max_depth_m)
        for c in SEED003_TABLE1
    ]
    np.testing.assert_allclose(times, [0.1303, 0.1364, 0.1361], atol=1e-4)


def test_critical_speed_paper_uses_013_s_for_all_three():
    # Paper: speed up to 12.46 / 10.8 / 9.69 km/h does not affect the rut depth; these are
    # L / 0.13 s (0.45, 0.39, 0.35 m). With each case's own t_full the formula gives
    # 12.43 / 10.29 / 9.25 km/h: the paper rounded t_full to 0.13 s.
    paper_kmh = [12.46, 10.8, 9.69]
    for case, printed in zip(SEED003_TABLE1, paper_kmh, strict=True):
        assert case.contact_length_m / 0.13 * 3.6 == pytest.approx(printed, abs=0.01)
    formula_kmh = [critical_speed(c) * 3.6 for c in SEED003_TABLE1]
    np.testing.assert_allclose(formula_kmh, [12.43, 10.29, 9.25], atol=0.01)


def test_speed_below_critical_gives_full_depth_above_gives_less():
    case = SEED003_TABLE1[2]
    v_crit = critical_speed(case)
    depths = rut_depth_at_speed(case, np.array([0.5, 0.999, 1.5, 3.0]) * v_crit)
    np.testing.assert_allclose(depths[:2], case.max_depth_m)
    assert case.max_depth_m > depths[2] > depths[3] > 0.0
    # 15 km/h gives 0.35 m / 4.17 m/s = 0.084 s of contact.
    assert rut_depth_at_speed(case, 15 / 3.6) == pytest.approx(_depth(case, 0.084), rel=1e-9)


def test_table1_contact_times():
    # Table 1 "time of interaction": 0.45 m at 5.4 km/h = 0.30 s, 0.35 m at 3.6 km/h = 0.35 s.
    # (The extraction lists the speeds as 8.2, 5.4, 3.6 and the times as 0.3, 0.195, 0.35; the
    # middle column fits neither 0.39 m / 8.2 km/h = 0.171 s nor 0.195 s exactly.)
    np.testing.assert_allclose(contact_time([0.45, 0.35], [1.5, 1.0]), [0.30, 0.35])
    assert contact_time(0.39, 8.2 / 3.6) == pytest.approx(0.1712, abs=1e-4)


@pytest.mark.parametrize("case", SEED003_TABLE1)
def test_depth_satisfies_eq3_and_is_monotone(case):
    t = np.linspace(0.0, 0.2, 4001)
    depth = _depth(case, t)
    assert depth[0] == pytest.approx(0.0, abs=1e-15)
    assert np.all(np.diff(depth) >= 0.0) and depth.max() == pytest.approx(case.max_depth_m)
    # eq. 3: l'' = g - S / m (R0 + k l) with S / m = g / P, checked on the rising part.
    dt = t[1] - t[0]
    rising = t[1:-1] < 0.12
    accel = (depth[2:] - 2 * depth[1:-1] + depth[:-2]) / dt**2
    expected = G - G / case.contact_pressure_pa * (case.r0_pa + case.k_pa_per_m * depth[1:-1])
    np.testing.assert_allclose(accel[rising], expected[rising], atol=1e-3 * G)


def test_eq8_starts_with_a_sinking_speed_not_at_rest():
    # The stated initial conditions (l = 0 and dl/dt = 0 at t = 0, plus l = l_max) over-determine
    # eq. 4. Eq. 8 keeps l(0) = 0 and the maximum l_max, so it starts at 1.207 m/s (0.14 MPa:
    # A |q| omega cos(asin(1/|q|)) = 0.03649 * 2.371 * 15.39 * 0.9067); from rest the same
    # equation would stop at 2 (P - R0) / k = 7.30 cm, not 12.3 cm.
    case = SEED003_TABLE1[0]
    dt = 1e-7
    assert _depth(case, dt) / dt == pytest.approx(1.207, abs=0.001)
    from_rest_max = 2 * (case.contact_pressure_pa - case.r0_pa) / case.k_pa_per_m
    assert from_rest_max == pytest.approx(0.07298, abs=1e-5)


def test_contact_area_from_pressure():
    # S = m g / P: 0.1935, 0.1560, 0.1400 m^2 for the 1825 kg wheel load.
    areas = [c.contact_area_m2 for c in SEED003_TABLE1]
    np.testing.assert_allclose(areas, [0.1935, 0.1560, 0.1400], atol=1e-4)


@pytest.mark.parametrize(
    ("args", "match"),
    [
        ((0.1, 92523.0, 11000.0, 2234227.0, 0.05), "max_depth_m"),  # l_max < 2 (P - R0) / k
        ((0.1, 10000.0, 11000.0, 2234227.0, 0.123), "must exceed r0_pa"),
        ((-0.1, 92523.0, 11000.0, 2234227.0, 0.123), "t_s"),
        ((np.nan, 92523.0, 11000.0, 2234227.0, 0.123), "t_s"),
        ((0.1, 92523.0, 11000.0, 0.0, 0.123), "k_pa_per_m"),
        ((0.1, 92523.0, np.nan, 2234227.0, 0.123), "r0_pa"),
    ],
)
def test_rut_depth_bad_inputs(args, match):
    with pytest.raises(ValueError, match=match):
        rut_depth(*args)


def test_contact_time_bad_speed():
    with pytest.raises(ValueError, match="speed_mps"):
        contact_time(0.4, 0.0)


# --- seed 001 eq. 29-34 -------------------------------------------------------------------------

T170_LENGTH_M, T170_WIDTH_M = 2.88, 0.51


def test_shape_coefficient_t170():
    # Seed 001: L/b = 2.88/0.51 = 5.65, omega = (0.92 + 0.3 * 5.65)^(2/3) = 1.9
    assert support_shape_coefficient(T170_LENGTH_M, T170_WIDTH_M) == pytest.approx(1.9, abs=0.005)
    assert support_shape_coefficient(4.0, 0.5) == 2.15  # L/b > 7
    with pytest.raises(ValueError, match="width_m"):
        support_shape_coefficient(2.88, 0.0)


def test_uniform_loads_reduce_to_eq30():
    # eq. 32 with p_i = p telescopes to eq. 30: h = omega b p (1 - mu^2)(1 + nu lg N) / E0.
    p, n_loads = 100e3, 6
    soil = RepeatedLoadSoil(16e6, 0.3, 950.0, 0.30, accumulation=1.4)
    omega = (0.92 + 0.3 * T170_LENGTH_M / T170_WIDTH_M) ** (2 / 3)
    eq30 = omega * T170_WIDTH_M * p * (1 - 0.09) * (1 + 1.4 * math.log10(n_loads)) / 16e6
    got = rut_depth_after_loads([p] * n_loads, T170_LENGTH_M, T170_WIDTH_M, soil)
    assert got == pytest.approx(eq30, rel=1e-12)


def test_eq33_flat_and_eq34_elliptic_density_golden():
    # Elliptic support (one peak, eq. 34), p1 = 85 kPa (seed 001's elliptic maximum):
    # h = 1.8977 * 0.51 * 0.91 * 85e3 / 16e6 = 4.679 mm, rho = 950 * 0.3 / (0.3 - h) = 965.05.
    h_elliptic = rut_depth_after_loads([85e3], T170_LENGTH_M, T170_WIDTH_M, SEED001_FIELD)
    assert h_elliptic == pytest.approx(4.679e-3, abs=1e-6)
    assert density_after_rut(h_elliptic, SEED001_FIELD) == pytest.approx(965.05, abs=0.01)
    # Flat support (two peaks, eq. 33), p1 = p2 = 120 kPa: h = 6.605 mm * (1 + lg 2) = 8.594 mm,
    # rho = 978.02 kg/m^3. The paper prints no computed densities (Fig. 11 only); its measured
    # 15-25 % density differences are far above these 1.6-2.9 % increases.
    h_flat = rut_depth_after_loads([120e3, 120e3], T170_LENGTH_M, T170_WIDTH_M, SEED001_FIELD)
    assert h_flat == pytest.approx(8.594e-3, abs=1e-6)
    assert density_after_rut(h_flat, SEED001_FIELD) == pytest.approx(978.02, abs=0.01)


def test_later_peaks_weigh_less_and_batches_vectorise():
    # eq. 32 weights: p_2 lg 2, p_3 (lg 3 - lg 2), ...: moving load to later peaks lowers h.
    batch = np.array([[100e3, 50e3, 50e3], [50e3, 100e3, 50e3], [50e3, 50e3, 100e3]])
    h = rut_depth_after_loads(batch, T170_LENGTH_M, T170_WIDTH_M, SEED001_FIELD)
    assert h.shape == (3,) and h[0] > h[1] > h[2]


@pytest.mark.parametrize("h", [0.30, -0.01, np.nan])
def test_density_bad_rut_depth(h):
    with pytest.raises(ValueError, match="rut_depth_m"):
        density_after_rut(h, SEED001_FIELD)


def test_bad_repeated_load_inputs():
    with pytest.raises(ValueError, match="peak_pressures_pa"):
        rut_depth_after_loads([], T170_LENGTH_M, T170_WIDTH_M, SEED001_FIELD)
    with pytest.raises(ValueError, match="peak_pressures_pa"):
        rut_depth_after_loads([1e5, -1.0], T170_LENGTH_M, T170_WIDTH_M, SEED001_FIELD)
    with pytest.raises(ValueError, match="poisson_ratio"):
        RepeatedLoadSoil(16e6, 0.5, 950.0, 0.3)
    with pytest.raises(ValueError, match="modulus_pa"):
        RepeatedLoadSoil(0.0, 0.3, 950.0, 0.3)
