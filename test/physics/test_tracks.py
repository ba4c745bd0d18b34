import math
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from soilcomp_ros.physics import tracks
from soilcomp_ros.physics.config import load_vehicle
from soilcomp_ros.physics.loads import G_MPS2, Readings, gear_loads

CONFIG = Path(__file__).resolve().parents[2] / "config" / "vehicles"
A = 1.44                                   # seed 001: half support length U = 1.44 m
X = np.linspace(-A, A, 577)


def _integral(values, x=X):
    return float(np.sum((values[1:] + values[:-1]) * np.diff(x)) / 2)


@settings(max_examples=50, deadline=None)
@given(st.floats(1e3, 1e6), st.floats(-1.0, 1.0))
def test_roller_loads_balance_force_and_moment(load, resultant):
    x = np.linspace(-2.3, 2.3, 14)
    loads = tracks.roller_loads(x, load, resultant)
    assert np.all(loads >= 0)
    assert loads.sum() == pytest.approx(load)
    assert (loads * x).sum() == pytest.approx(load * resultant, abs=1e-9 * load)


def test_roller_loads_lift_off_rear_rollers():
    x = np.linspace(-1.3, 1.3, 6)
    loads = tracks.roller_loads(x, 100e3, 1.0)
    assert np.all(loads[:3] == 0) and np.all(loads[3:] > 0)
    assert (loads * x).sum() == pytest.approx(100e3)
    with pytest.raises(ValueError, match="tips over"):
        tracks.roller_loads(x, 100e3, 1.4)


def test_seed002_pipelayer_linear_stress_carries_the_machine():
    # Seed 002 eq. 4-8 on the 25.3 t machine, CoG 2839 mm from the drive wheel; roller loads
    # from the rigid-frame spring model (Fig. 5), both tracks summed as in eq. 5.
    machine = load_vehicle(CONFIG / "pipelayer_crawler.yaml")
    track = machine.gears[0]
    loads = gear_loads(machine, Readings())
    total = loads.total_n.sum()
    assert total == pytest.approx(25300 * G_MPS2)
    front_to_rear = np.array(track.roller_x_m)          # roller 1 = idler (front)
    rollers = tracks.roller_loads(front_to_rear, total, loads.longitudinal_shift_m[0])
    line = tracks.linear_track_stress(rollers, track.length_m, track.width_m, n_tracks=2)
    assert line.mean_roller_n == pytest.approx(total / 14)                        # eq. 4
    assert line.mean_pa == pytest.approx(total / (2 * 0.70 * 4.60))               # eq. 5
    assert line.offset_pa == pytest.approx(line.mean_pa * rollers[0] / (total / 14))  # eq. 6
    x = np.linspace(0, track.length_m, 461)
    sigma = line.at(x)
    # eq. 8 through both end rollers, and the stress integrated over both tracks is the load
    assert sigma[-1] == pytest.approx(line.mean_pa * rollers[-1] / line.mean_roller_n)
    assert 2 * track.width_m * _integral(sigma, x) == pytest.approx(total, rel=1e-9)
    assert sigma[0] > sigma[-1]          # CoG 0.539 m ahead of the track centre: front heavier


def test_seed002_eq7_printed_sign_misses_the_last_roller():
    # Eq. 7 as printed, m = (F(1) - F(14)) sigma_MW / (F_MW l), gives sigma(l) =
    # (2 F(1) - F(14)) sigma_MW / F_MW: it mirrors the slope. The implementation uses
    # F(14) - F(1) so sigma(l) is the last roller's stress, as the text says.
    rollers = np.linspace(30e3, 10e3, 14)
    line = tracks.linear_track_stress(rollers, 4.6, 0.7)
    scale = line.mean_pa / line.mean_roller_n
    printed_slope = (rollers[0] - rollers[-1]) * scale / 4.6
    assert printed_slope * 4.6 + line.offset_pa == pytest.approx((2 * 30e3 - 10e3) * scale)
    assert line.at(4.6) == pytest.approx(10e3 * scale)
    assert line.slope_pa_per_m == pytest.approx(-printed_slope)


def test_seed001_eq4_eccentricity_implies_a_heavier_tractor_than_assumed():
    # Seed 001: 80 kN on the hook at h_hk = 0.4 m gives e = 0.165 m (eq. 4). The paper gives
    # no mass; eq. 4 then implies P = P_hk h_hk / (e - f h_f) = 195-199 kN over f = 0.07-0.15,
    # h_f = 0.015-0.029 m. The config's assumed 14 t (137 kN, p_av 47 kPa within the paper's
    # 45-60 kPa) gives e = 0.23 m instead.
    implied = [80e3 * 0.4 / (0.165 - f * hf) for f, hf in ((0.07, 0.015), (0.15, 0.029))]
    assert implied == pytest.approx([195.18e3, 199.19e3], rel=1e-4)
    for load in implied:
        e = tracks.uniform_cog_offset_m(80e3, load, 0.4, rolling_coefficient=0.07,
                                        rolling_shift_m=0.015) if load < 197e3 else \
            tracks.uniform_cog_offset_m(80e3, load, 0.4, rolling_coefficient=0.15,
                                        rolling_shift_m=0.029)
        assert e == pytest.approx(0.165)
    assumed = tracks.uniform_cog_offset_m(80e3, 14000 * G_MPS2, 0.4)
    assert assumed == pytest.approx(0.2353, abs=1e-4)
    # with the CoG at that offset the rigid-body balance puts the resultant at the centre
    crawler = load_vehicle(CONFIG / "t170_crawler.yaml")
    shift = gear_loads(crawler, Readings(drawbar_force_n=80e3)).longitudinal_shift_m[0]
    assert shift + 80e3 * 0.4 / (14000 * G_MPS2) == pytest.approx(0.165)


def test_seed001_eq2_flat_support_two_peaks_and_lost_edge_load():
    # Eq. 2 evaluated over the track (|x| <= a) with the contact half-length k a, k = 1.041:
    # the edges carry the two pressure peaks (1st and 6th rollers, two impacts per pass), and
    # the distribution carries only (2/pi) arcsin(1/k) = 82.1 % of P, the rest lying beyond the
    # rollers in the paper's contact model.
    load = 15000 * G_MPS2 / 2
    p = tracks.flat_track_pressure(X, load, 0.51, A, 0.0)
    assert tracks.pressure_peaks(p) == 2
    assert p[0] == pytest.approx(p[-1]) and p.min() == pytest.approx(p[len(X) // 2])
    share = 2 / math.pi * math.asin(1 / 1.041)
    assert 0.51 * _integral(p) == pytest.approx(share * load, rel=1e-3)
    assert share == pytest.approx(0.821, abs=1e-3)
    shifted = tracks.flat_track_pressure(X, load, 0.51, A, -0.1)
    assert shifted[0] > shifted[-1] and tracks.pressure_peaks(shifted) == 2


def test_seed001_eq3_elliptic_support_one_peak_and_two_thirds_moment():
    # Eq. 3 p = p_av (1 + 2 x d / a^2) carries P, has one peak, and its first moment is
    # (2/3) P d: the factor 2 (right for the rigid punch of eq. 2) would have to be 3 for a
    # linear law to put the resultant at d.
    load, d = 70e3, 0.1
    p = tracks.elliptic_track_pressure(X, load, 0.51, A, d)
    assert 0.51 * _integral(p) == pytest.approx(load, rel=1e-9)
    assert 0.51 * _integral(p * X) == pytest.approx(2 / 3 * load * d, rel=1e-4)
    assert tracks.pressure_peaks(p) == 1
    np.testing.assert_allclose(tracks.elliptic_track_pressure(X, load, 0.51, A, 0.0),
                               load / (2 * A * 0.51))


@pytest.mark.parametrize("d", [0.0, 0.2, -0.45])
def test_eccentric_loads_within_the_kern_are_linear_with_factor_3(d):
    # no tension within |d| <= a / 3: p_av (1 + 3 x d / a^2), eq. 3's form with 3 for 2
    uniform = np.full(X.size, 70e3 / X.size)
    loads = tracks.eccentric_loads(uniform, X, d)
    # to the sampling of X: its variance is a^2 / 3 (1 + 2 / (n - 1))
    np.testing.assert_allclose(loads, uniform * (1 + 3 * X * d / A**2), atol=5e-3 * uniform[0])
    assert loads @ X / loads.sum() == pytest.approx(d, abs=1e-12)


@pytest.mark.parametrize("d", [0.6, -1.0, 1.4])
def test_eccentric_loads_beyond_the_kern_are_a_triangle_over_3_a_minus_d(d):
    uniform = np.full(X.size, 70e3 / X.size)
    loads = tracks.eccentric_loads(uniform, X, d)
    contact = X[loads > 0]
    step = X[1] - X[0]
    assert contact.max() - contact.min() == pytest.approx(3 * (A - abs(d)), abs=2 * step)
    assert loads @ X / loads.sum() == pytest.approx(d, abs=1e-12)
    assert loads.sum() == pytest.approx(70e3, rel=1e-12)
    loaded_end = loads[-1] if d > 0 else loads[0]
    assert loaded_end == loads.max()                       # the peak at the loaded end


@settings(max_examples=200, deadline=None, database=None)
@given(st.lists(st.one_of(st.just(0.0), st.floats(1e-3, 1e4)), min_size=3, max_size=40).filter(
    lambda w: sum(v > 0 for v in w) >= 2), st.floats(0.001, 0.999))
def test_eccentric_loads_put_the_resultant_at_d(weights, where):
    # any base (e.g. eq. 2's rigid punch at d = 0 on cells), any d inside its loaded length
    w = np.array(weights)
    x = np.linspace(-1.0, 1.0, w.size)
    loaded = x[w > 0]
    d = loaded.min() + where * (loaded.max() - loaded.min())
    loads = tracks.eccentric_loads(w, x, d)
    assert loads.min() >= 0.0 and not loads[w == 0].any()
    assert loads.sum() == pytest.approx(w.sum(), rel=1e-12)
    assert loads @ x / loads.sum() == pytest.approx(d, abs=1e-8)   # rounding: 7 decades


@pytest.mark.parametrize("d", [1.44, -1.5, math.nan])
def test_eccentric_loads_outside_the_loaded_length_raise(d):
    with pytest.raises(ValueError, match="offset_m"):
        tracks.eccentric_loads(np.ones(X.size), X, d)


@pytest.mark.parametrize(("hook_kn", "kpa"), [
    (0, (94.29, 88.301, 45.124)), (40, (72.05, 92.941, 93.524)), (80, (49.81, 97.581, 141.924)),
])
def test_seed001_eq28_point_pressures(hook_kn, kpa):
    np.testing.assert_allclose(tracks.eq28_point_pressures(hook_kn * 1e3), np.array(kpa) * 1e3)
    profile = tracks.eq28_pressure_profile(np.array([A, 0.0, -A]), hook_kn * 1e3)
    np.testing.assert_allclose(profile, np.array(kpa) * 1e3)
    # elliptic bypass: one impact per pass at every hook force (seed 001 abstract)
    assert tracks.pressure_peaks(tracks.eq28_pressure_profile(X, hook_kn * 1e3)) == 1


def test_seed001_printed_parabolas_disagree_with_eq28():
    # After eq. 28 the paper prints p = 63.09 + 49.795 X - 18.594 X^2 (P_hk = 0) etc. as its
    # 'approximation' over X (U = 1.44 m). At the middle X = 0 it gives 63.09 kPa where eq. 28
    # gives 88.30 kPa, and it is negative at one end (-47 kPa at X = -1.44): the printed
    # parabolas cannot be fits of eq. 28's three points; the quadratic through them is used.
    printed = np.polynomial.Polynomial([63.09, 49.795, -18.594])
    assert printed(0.0) == pytest.approx(63.09)
    assert printed(-A) == pytest.approx(-47.2, abs=0.1)
    assert tracks.eq28_pressure_profile(0.0, 0.0) == pytest.approx(88.301e3)


@pytest.mark.parametrize(("call", "name"), [
    (lambda: tracks.eq28_point_pressures(100e3), "hook_force_n"),
    (lambda: tracks.flat_track_pressure(X, -1.0, 0.51, A, 0.0), "load_n"),
    (lambda: tracks.flat_track_pressure(2.0, 1.0, 0.51, A, 0.0), "x_m"),
    (lambda: tracks.flat_track_pressure(X, 1.0, 0.51, A, 0.0, k=1.0), "k"),
    (lambda: tracks.linear_track_stress([1.0, math.nan], 4.6, 0.7), "roller_loads_n"),
    (lambda: tracks.roller_loads([0.0, 1.0], 0.0, 0.5), "vertical_n"),
    (lambda: tracks.pressure_peaks([1.0, 2.0]), "pressure_pa"),
    (lambda: tracks.uniform_cog_offset_m(80e3, 0.0, 0.4), "load_n"),
])
def test_bad_inputs_raise(call, name):
    with pytest.raises(ValueError, match=name):
        call()


def test_pressure_peaks_counts():
    assert tracks.pressure_peaks([1, 1, 1]) == 1
    assert tracks.pressure_peaks([3, 1, 2, 1, 3]) == 3
    assert tracks.pressure_peaks([1, 2, 2, 1]) == 1
