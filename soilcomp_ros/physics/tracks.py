"""Crawler tracks: roller loads and normal stress along the track.

Seed 002 eq. 4-8 (linear law from roller loads); seed 001 eq. 2-4 and 28 (flat and elliptic
support surfaces, eccentricity) and the number of pressure peaks per pass.

Along-track coordinates: ``x_m`` is measured from the track centre, forward positive, except in
seed 002's linear law where the running coordinate starts at roller 1 (front) and runs rearward
(``0 <= x <= l_CT``), as in the paper.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from soilcomp_ros.physics.checks import check_finite, check_positive


def roller_loads(roller_x_m, vertical_n: float, resultant_x_m: float) -> np.ndarray:
    """Roller loads of a rigid track frame on equally stiff roller contacts (seed 002, Fig. 5).

    Seed 002 solves the 14 statically indeterminate roller forces with elastic contacts
    (100 kN/mm) that may lift off; with equal stiffness the loads are linear in the roller
    position and set by force and moment balance. Rollers that would pull are lifted off and
    the rest re-solved.

    Parameters
    ----------
    roller_x_m : array_like
        Roller positions along the track, m (any origin, same as ``resultant_x_m``).
    vertical_n : float
        Total vertical load on the rollers, N (> 0).
    resultant_x_m : float
        Position of the load resultant, m; must lie within the roller span.

    Returns
    -------
    numpy.ndarray
        Load per roller, N, >= 0, summing to ``vertical_n``.
    """
    x = np.asarray(roller_x_m, dtype=float)
    check_positive("vertical_n", vertical_n)
    check_finite("resultant_x_m", resultant_x_m)
    if x.size < 2 or not np.all(np.isfinite(x)):
        raise ValueError(f"roller_x_m must hold >= 2 finite positions, got {roller_x_m!r}")
    if not x.min() <= resultant_x_m <= x.max():
        raise ValueError(f"resultant_x_m={resultant_x_m!r} outside the roller span "
                         f"[{x.min():g}, {x.max():g}] m: the track tips over")
    active = np.ones(x.size, dtype=bool)
    while True:
        xa = x[active]
        mean = xa.mean()
        spread = ((xa - mean) ** 2).sum()
        slope = vertical_n * (resultant_x_m - mean) / spread if spread > 0 else 0.0
        loads = np.where(active, vertical_n / xa.size + slope * (x - mean), 0.0)
        if np.all(loads >= -1e-9 * vertical_n):
            return np.clip(loads, 0.0, None)
        active &= loads > 0


@dataclass(frozen=True)
class LinearTrackStress:
    """Seed 002 eq. 8: sigma_N(x) = m_sigma x + n_sigma along 0 <= x <= l_CT (from roller 1).

    Attributes
    ----------
    slope_pa_per_m : float
        m_sigma, Pa/m.
    offset_pa : float
        n_sigma = sigma_N at roller 1, Pa.
    mean_pa : float
        sigma_N,MW, the mean normal stress (eq. 5), Pa.
    mean_roller_n : float
        F_R,v,MW, the mean roller force (eq. 4), N.
    length_m : float
        l_CT, m.
    """

    slope_pa_per_m: float
    offset_pa: float
    mean_pa: float
    mean_roller_n: float
    length_m: float

    def at(self, x_m) -> np.ndarray:
        """Return the normal stress, Pa, at running coordinate(s) ``x_m`` (m, 0 = roller 1)."""
        x = np.asarray(x_m, dtype=float)
        if np.any((x < 0) | (x > self.length_m)):
            raise ValueError(f"x_m must lie in [0, {self.length_m:g}] m, got {x_m!r}")
        return self.slope_pa_per_m * x + self.offset_pa


def linear_track_stress(roller_loads_n, track_length_m: float, track_width_m: float,
                        n_tracks: int = 2) -> LinearTrackStress:
    """Linear normal-stress law under crawler tracks from roller loads (seed 002 eq. 4-8).

    Eq. 7 as printed, m_sigma = (F(1) - F(14)) sigma_MW / (F_MW l_CT), makes the stress at
    the last roller 2 F(1) - F(14) instead of F(14) (in units of sigma_MW / F_MW); the sign
    is taken here as F(last) - F(1) so the line runs through both end rollers, as the text
    describes (see test_tracks).

    Parameters
    ----------
    roller_loads_n : array_like
        Roller forces from front (roller 1) to rear, summed over the ``n_tracks`` tracks, N.
    track_length_m, track_width_m : float
        l_CT and b_CT of one track, m.
    n_tracks : int
        Number of tracks the loads are summed over (2 in seed 002 eq. 5).

    Returns
    -------
    LinearTrackStress
        The line sigma_N(x), Pa.
    """
    loads = np.asarray(roller_loads_n, dtype=float)
    check_positive("track_length_m", track_length_m)
    check_positive("track_width_m", track_width_m)
    if n_tracks < 1:
        raise ValueError(f"n_tracks must be >= 1, got {n_tracks!r}")
    if loads.size < 2 or not np.all(np.isfinite(loads)) or np.any(loads < 0) \
            or loads.sum() <= 0:
        raise ValueError(f"roller_loads_n must be >= 2 finite loads >= 0 with a positive sum, "
                         f"got {roller_loads_n!r}")
    mean_roller = loads.sum() / loads.size                                   # eq. 4
    mean_stress = loads.sum() / (n_tracks * track_width_m * track_length_m)  # eq. 5
    scale = mean_stress / mean_roller
    offset = scale * loads[0]                                                # eq. 6
    slope = (loads[-1] - loads[0]) * scale / track_length_m                  # eq. 7
    return LinearTrackStress(slope, offset, mean_stress, mean_roller, track_length_m)


def uniform_cog_offset_m(hook_force_n: float, load_n: float, hitch_height_m: float,
                         hook_angle_rad: float = 0.0, hook_distance_m: float = 0.0,
                         rolling_coefficient: float = 0.1, rolling_shift_m: float = 0.022
                         ) -> float:
    """Return the CoG offset that makes the track pressure uniform (seed 001 eq. 4).

    e = phi_hk (h_hk cos gamma + C sin gamma) + f h_f, the forward offset of the centre of
    gravity from the track centre.

    The paper prints e = -[...] in its x-rearward convention; here forward is positive.

    Parameters
    ----------
    hook_force_n : float
        P_hk, force on the hook, N.
    load_n : float
        P, normal load on the tracks, N; phi_hk = P_hk / P.
    hitch_height_m : float
        h_hk, hitch height above the support surface, m.
    hook_angle_rad : float
        gamma, angle of the hook force below the horizontal, rad.
    hook_distance_m : float
        C, distance from the contact centre to the hook force's vertical component, m.
    rolling_coefficient : float
        f, resistance to motion, 0.07-0.15.
    rolling_shift_m : float
        h_f, offset of the rolling-resistance force, 0.015-0.029 m.

    Returns
    -------
    float
        e, m (forward of the track centre).
    """
    check_positive("load_n", load_n)
    for name, value in (("hook_force_n", hook_force_n), ("hitch_height_m", hitch_height_m),
                        ("hook_angle_rad", hook_angle_rad), ("hook_distance_m", hook_distance_m),
                        ("rolling_coefficient", rolling_coefficient),
                        ("rolling_shift_m", rolling_shift_m)):
        check_finite(name, value)
    phi = hook_force_n / load_n
    lever = hitch_height_m * math.cos(hook_angle_rad) + hook_distance_m * math.sin(hook_angle_rad)
    return phi * lever + rolling_coefficient * rolling_shift_m


def eccentric_loads(loads_n, x_m, offset_m: float) -> np.ndarray:
    """Return loads ``loads_n f(x)``, f linear and >= 0, of the same total, resultant at d.

    The classical no-tension treatment of an eccentric load, on a base distribution: the
    loads ``w_i`` at ``x_i`` (e.g. a centred pressure law summed over cells) are weighted by
    a linear factor chosen so that the resultant ``sum f w x / sum f w`` is exactly
    ``offset_m`` (d) and the total is kept:

    * while the factor stays >= 0 at every loaded position (d within the kern),
      ``f = c0 + c1 x`` from the force and moment balance: on a uniform base over |x| <= a,
      ``1 + 3 x d / a^2``, non-negative for |d| <= a / 3 = L / 6 (seed 001 eq. 3 prints the
      factor 2, whose first moment is only (2/3) P d; the rigid punch of eq. 2 has this form
      too, ``1 + 2 x d / a_c^2`` over its whole contact |x| <= a_c);
    * beyond, the end away from d lifts: ``f = (x - x0)+`` (or ``(x0 - x)+`` for d behind
      the base's resultant), the contact shortened to the positions past x0, chosen so
      that the resultant is at d; on a uniform base the triangle over ``3 (a - |d|)``.

    Parameters
    ----------
    loads_n : array_like
        Base loads w_i, N (>= 0, not all zero), shape (n,).
    x_m : array_like
        Their positions, m, shape (n,), distinct where loaded.
    offset_m : float
        d, position of the resultant, m; strictly inside the loaded positions.

    Returns
    -------
    numpy.ndarray
        Loads, N, shape (n,), >= 0, summing to ``sum(loads_n)``, resultant at ``offset_m``.

    Raises
    ------
    ValueError
        If d is not strictly inside the loaded positions (the track tips over its end).
    """
    w, x = np.asarray(loads_n, dtype=float), np.asarray(x_m, dtype=float)
    check_finite("offset_m", offset_m)
    loaded = w > 0.0
    if not loaded.any() or not x[loaded].min() < offset_m < x[loaded].max():
        raise ValueError(f"offset_m {offset_m!r} m is not inside the loaded length "
                         f"({x[loaded].min():.3f} m to {x[loaded].max():.3f} m): the track "
                         "tips over its end")
    total = w.sum()
    centroid = w @ x / total
    slope = (offset_m - centroid) / (w @ (x - centroid) ** 2 / total)
    factor = 1.0 + slope * (x - centroid)      # about the base's resultant: keeps the total
    if not factor[loaded].min() >= 0.0:        # beyond the kern: an end lifts
        factor = _lifted_end_factor(w[loaded], x[loaded], x, offset_m, slope > 0.0)
    shifted = w * factor
    return shifted * (total / shifted.sum())


def _lifted_end_factor(w: np.ndarray, x: np.ndarray, x_all: np.ndarray, offset_m: float,
                       forward: bool) -> np.ndarray:
    """``(x - x0)+`` (forward) or ``(x0 - x)+`` at ``x_all`` that puts the resultant at d.

    In u = +-(x - d), toward d's side and from d, the loads past u0 have their resultant at
    u = 0 when ``u0 = S2 / S1``, S_k the sums of w u^k over them: with the loads sorted by u,
    descending, each count (two or more) of loads past u0 gives u0 in closed form; the one
    that lies below them and at or above the next is the answer (the resultant grows
    monotonically with u0).
    """
    sign = 1.0 if forward else -1.0
    order = np.argsort(-sign * x)
    u, w = sign * (x[order] - offset_m), w[order]
    with np.errstate(divide="ignore", invalid="ignore"):
        u0 = np.cumsum(w * u * u) / np.cumsum(w * u)
    u0[0] = math.nan            # one load alone has its resultant at its own position
    below = np.append(u[1:], -np.inf)
    count = np.flatnonzero((below <= u0) & (u0 < u))
    if not count.size:              # rounding: loads too unequal to carry d (e.g. 1e-300 N)
        raise ValueError(f"offset_m {offset_m!r} m cannot be carried by these loads")
    return np.maximum(sign * (x_all - offset_m) - u0[count[0]], 0.0)


def _check_profile(x_m, load_n: float, width_m: float, half_length_m: float,
                   offset_m: float) -> np.ndarray:
    check_positive("load_n", load_n)
    check_positive("width_m", width_m)
    check_positive("half_length_m", half_length_m)
    check_finite("offset_m", offset_m)
    x = np.asarray(x_m, dtype=float)
    if not np.all(np.isfinite(x)) or np.any(np.abs(x) > half_length_m):
        raise ValueError(f"x_m must be finite and within +-{half_length_m:g} m, got {x_m!r}")
    return x


def flat_track_pressure(x_m, load_n: float, width_m: float, half_length_m: float,
                        offset_m: float, k: float = 1.041) -> np.ndarray:
    """Return the pressure under a flat support surface (seed 001 eq. 2, rigid punch).

    p(x) = P / (pi b sqrt(a_c^2 - x^2)) (1 + 2 x d / a_c^2), with the contact half-length
    a_c = k a (k = 1.041 in the paper) so that the edge singularity stays outside the track.

    Parameters
    ----------
    x_m : array_like
        Positions from the track centre, forward positive, |x| <= half_length_m, m.
    load_n : float
        P, normal load on the track, N.
    width_m : float
        Shoe width b, m.
    half_length_m : float
        a = L / 2, half the support length, m.
    offset_m : float
        d, forward offset of the load resultant from the track centre, m (the paper's
        -(e + phi_hk(...) + f h_f) in its x-rearward convention).
    k : float
        Contact-to-body length ratio (seed 001: 1.041), >= 1.

    Returns
    -------
    numpy.ndarray
        Pressure, Pa.
    """
    x = _check_profile(x_m, load_n, width_m, half_length_m, offset_m)
    if not (math.isfinite(k) and k > 1):
        raise ValueError(f"k must be > 1, got {k!r}")
    contact = k * half_length_m
    return load_n / (math.pi * width_m * np.sqrt(contact**2 - x**2)) \
        * (1 + 2 * x * offset_m / contact**2)


def elliptic_track_pressure(x_m, load_n: float, width_m: float, half_length_m: float,
                            offset_m: float) -> np.ndarray:
    """Return the pressure under the elliptic support surface (seed 001 eq. 3).

    p(x) = p_av (1 + 2 x d / a^2), p_av = P / (2 a b). As printed, the factor 2 gives the
    distribution a first moment of (2/3) P d, not P d (see test_tracks).

    Parameters
    ----------
    x_m : array_like
        Positions from the track centre, forward positive, m.
    load_n, width_m, half_length_m, offset_m : float
        As in :func:`flat_track_pressure`.

    Returns
    -------
    numpy.ndarray
        Pressure, Pa.
    """
    x = _check_profile(x_m, load_n, width_m, half_length_m, offset_m)
    mean = load_n / (2 * half_length_m * width_m)
    return mean * (1 + 2 * x * offset_m / half_length_m**2)


EQ28_COEFFICIENTS_KPA = np.array([[94.29, -0.556], [88.301, 0.116], [45.124, 1.21]])
"""Seed 001 eq. 28 (elliptic support h = 0.011 m, h_hk = 0.35 m): p = a + b P_hk at points
A1 (first roller, front), A2 (middle), A3 (sixth roller, rear); p in kPa, P_hk in kN."""


def eq28_point_pressures(hook_force_n: float) -> np.ndarray:
    """Pressures at the front, middle and rear of the T-170M1.03-55 track (seed 001 eq. 28).

    Parameters
    ----------
    hook_force_n : float
        Force on the hook, N (the regression covers 0-80 kN).

    Returns
    -------
    numpy.ndarray
        Pressure at A1 (front), A2 (middle), A3 (rear), Pa.
    """
    check_finite("hook_force_n", hook_force_n)
    if not 0 <= hook_force_n <= 80e3:
        raise ValueError(f"hook_force_n must be in [0, 80e3] N (the regression's range), "
                         f"got {hook_force_n!r}")
    a, b = EQ28_COEFFICIENTS_KPA.T
    return (a + b * hook_force_n / 1e3) * 1e3


def eq28_pressure_profile(x_m, hook_force_n: float, half_length_m: float = 1.44) -> np.ndarray:
    """Quadratic through the eq. 28 point pressures at x = +a, 0, -a (seed 001).

    Parameters
    ----------
    x_m : array_like
        Positions from the track centre, forward positive, |x| <= half_length_m, m.
    hook_force_n : float
        Force on the hook, N.
    half_length_m : float
        a, m (seed 001: U = 1.44 m).

    Returns
    -------
    numpy.ndarray
        Pressure, Pa.
    """
    front, middle, rear = eq28_point_pressures(hook_force_n)
    x = _check_profile(x_m, 1.0, 1.0, half_length_m, 0.0)
    u = x / half_length_m
    return middle + 0.5 * (front - rear) * u + (0.5 * (front + rear) - middle) * u**2


def pressure_peaks(pressure_pa) -> int:
    """Count the pressure peaks (impacts on the soil) in one pass (seed 001 sec. 3, eq. 30).

    Counts local maxima of a pressure profile sampled along the track, the ends included;
    a constant profile counts as one impact. Seed 001: two for the flat support surface
    (1st and 6th rollers), one for the elliptic.

    Parameters
    ----------
    pressure_pa : array_like
        Pressure along the track, Pa (>= 3 samples).

    Returns
    -------
    int
        Number of peaks N.
    """
    p = np.asarray(pressure_pa, dtype=float)
    if p.ndim != 1 or p.size < 3 or not np.all(np.isfinite(p)):
        raise ValueError(f"pressure_pa must be >= 3 finite samples, got shape {p.shape}")
    step = np.sign(np.diff(p))
    step = step[step != 0]
    if step.size == 0:
        return 1
    rises_then_falls = np.count_nonzero((step[:-1] > 0) & (step[1:] < 0))
    return int(rises_then_falls + (step[0] < 0) + (step[-1] > 0))
