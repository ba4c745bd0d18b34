"""Track traction versus slip and compaction resistance (seed 002 eq. 9-14 and 16-20).

Shear stress-displacement laws give tau / tau_max as a function of the shear displacement j:
Janosi-Hanamoto (eq. 12), Oida (eq. 11, peak and residual) and Wong (eq. 13, peak then decay to
zero). Along a track with slip i the displacement grows linearly from the front, j = i x (eq. 10),
and the tractive force of one track of width b is (eq. 14, per track; the paper's factor 2
counts both tracks)

    F(i) = b * integral_0^L (c + sigma_N(x) tan(phi)) tau/tau_max(i x) dx.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from soilcomp_ros.physics.checks import check_positive
from soilcomp_ros.physics.sinkage import BekkerParameters, bekker_sinkage
from soilcomp_ros.physics.soil import Soil

SHEAR_LAWS = ("janosi_hanamoto", "oida", "wong")


def _displacement(j_m) -> np.ndarray:
    j = np.asarray(j_m, dtype=float)
    if not np.all(np.isfinite(j)) or np.any(j < 0.0):
        raise ValueError(f"j_m must be finite and >= 0, got {j_m!r}")
    return j


def shear_ratio_janosi_hanamoto(j_m, k_m: float) -> np.ndarray:
    """Janosi-Hanamoto tau / tau_max = 1 - exp(-j / K) (seed 002 eq. 12).

    Parameters
    ----------
    j_m : array_like
        Shear displacement j (m), >= 0.
    k_m : float
        Shear deformation modulus K (m), > 0.
    """
    check_positive("k_m", k_m)
    return -np.expm1(-_displacement(j_m) / k_m)


def shear_ratio_wong(j_m, kw_m: float) -> np.ndarray:
    """Wong (fens) tau / tau_max = (j / K_W) exp(1 - j / K_W), peak 1 at j = K_W (eq. 13).

    Parameters
    ----------
    j_m : array_like
        Shear displacement j (m), >= 0.
    kw_m : float
        Shear displacement at the maximum shear stress K_W (m), > 0.
    """
    check_positive("kw_m", kw_m)
    u = _displacement(j_m) / kw_m
    return u * np.exp(1.0 - u)


def shear_ratio_oida(j_m, kw_m: float, kr: float) -> np.ndarray:
    """Oida tau / tau_max with a peak at K_W and residual ratio K_R (seed 002 eq. 11).

    Eq. 11 simplifies exactly, with s = sqrt(1 - K_R) and a = s / (1 + s) (the base
    1 + (s - 1) / K_R of eq. 11), to tau / tau_max = K_R (1 + (1 + s) / (1 - s) a^u)(1 - a^u),
    u = j / K_W: 0 at j = 0, 1 at j = K_W, K_R as j grows.

    Parameters
    ----------
    j_m : array_like
        Shear displacement j (m), >= 0.
    kw_m : float
        Shear displacement at the maximum shear stress K_W (m), > 0.
    kr : float
        Ratio of residual to maximum shear strength K_R (-), 0 < K_R < 1.
    """
    check_positive("kw_m", kw_m)
    if not (math.isfinite(kr) and 0.0 < kr < 1.0):
        raise ValueError(f"kr must be in (0, 1), got {kr!r}")
    s = math.sqrt(1.0 - kr)
    decay = (s / (1.0 + s)) ** (_displacement(j_m) / kw_m)
    return kr * (1.0 + (1.0 + s) / (1.0 - s) * decay) * (1.0 - decay)


@dataclass(frozen=True)
class ShearLaw:
    """A shear stress-displacement law with its parameters.

    Parameters
    ----------
    name : str
        One of `SHEAR_LAWS`: "janosi_hanamoto" (eq. 12), "oida" (eq. 11), "wong" (eq. 13).
    k_m : float
        K (Janosi-Hanamoto) or K_W (Oida, Wong), m.
    kr : float, optional
        Residual ratio K_R, Oida only.
    """

    name: str
    k_m: float
    kr: float | None = None

    def __post_init__(self) -> None:
        if self.name not in SHEAR_LAWS:
            raise ValueError(f"shear law name must be one of {SHEAR_LAWS}, got {self.name!r}")
        check_positive("k_m", self.k_m)
        if (self.name == "oida") != (self.kr is not None):
            raise ValueError(f"kr is required by 'oida' and only by it, got kr={self.kr!r}")
        if self.kr is not None and not (math.isfinite(self.kr) and 0.0 < self.kr < 1.0):
            raise ValueError(f"kr must be in (0, 1), got {self.kr!r}")

    def ratio(self, j_m) -> np.ndarray:
        """Return tau / tau_max at shear displacement(s) ``j_m`` (m)."""
        if self.name == "janosi_hanamoto":
            return shear_ratio_janosi_hanamoto(j_m, self.k_m)
        if self.name == "wong":
            return shear_ratio_wong(j_m, self.k_m)
        return shear_ratio_oida(j_m, self.k_m, self.kr)


def _default_law(soil: Soil) -> ShearLaw:
    if soil.shear_modulus_k_m is None:
        raise ValueError(f"soil {soil.name!r} has no shear_modulus_k_m; pass a ShearLaw")
    return ShearLaw("janosi_hanamoto", soil.shear_modulus_k_m)


def _track_profile(x_m, normal_stress_pa, width_m) -> tuple[np.ndarray, np.ndarray]:
    x = np.asarray(x_m, dtype=float)
    sigma = np.asarray(normal_stress_pa, dtype=float)
    if x.ndim != 1 or x.size < 2 or x.shape != sigma.shape:
        raise ValueError(
            f"x_m and normal_stress_pa must be 1-D of equal length >= 2, got {x.shape}, "
            f"{sigma.shape}"
        )
    if not (np.all(np.isfinite(x)) and np.all(np.isfinite(sigma))):
        raise ValueError("x_m and normal_stress_pa must be finite")
    if x[0] < 0.0 or np.any(np.diff(x) <= 0.0):
        raise ValueError(f"x_m must start >= 0 and increase (m from the track front), got {x!r}")
    if np.any(sigma < 0.0):
        raise ValueError(f"normal_stress_pa must be >= 0, got min {sigma.min()!r}")
    check_positive("width_m", width_m)
    return x, sigma


def max_tractive_force(area_m2: float, normal_stress_pa: float, soil: Soil) -> float:
    """Maximum tractive force A (c + sigma_N tan(phi)) (N), seed 002 eq. 9 (Mohr-Coulomb).

    Parameters
    ----------
    area_m2 : float
        Contact area A (m^2).
    normal_stress_pa : float
        Mean normal stress sigma_N (Pa).
    soil : Soil
        Cohesion and friction angle.
    """
    check_positive("area_m2", area_m2)
    if not (math.isfinite(normal_stress_pa) and normal_stress_pa >= 0.0):
        raise ValueError(f"normal_stress_pa must be finite and >= 0, got {normal_stress_pa!r}")
    return area_m2 * (soil.cohesion_pa + normal_stress_pa * math.tan(soil.friction_angle_rad))


def tractive_force(
    x_m, normal_stress_pa, width_m: float, slip, soil: Soil, law: ShearLaw | None = None
) -> np.ndarray:
    """Tractive force of one track versus slip (N), seed 002 eq. 10 and 14.

    Parameters
    ----------
    x_m : array_like
        Positions along the track from its front (m), shape (n_x,), increasing; the integral
        runs over [x_m[0], x_m[-1]] by the trapezoidal rule.
    normal_stress_pa : array_like
        Normal stress sigma_N at those positions (Pa), shape (n_x,), e.g. seed 002 eq. 8.
    width_m : float
        Track width b (m).
    slip : array_like
        Slip i (-), 0 <= i <= 1, any shape.
    soil : Soil
        Cohesion c and friction angle phi; its shear_modulus_k_m gives the default law.
    law : ShearLaw, optional
        Shear stress-displacement law; default Janosi-Hanamoto with the soil's K.

    Returns
    -------
    numpy.ndarray
        Tractive force (N), shape of ``slip``.
    """
    x, sigma = _track_profile(x_m, normal_stress_pa, width_m)
    i = np.asarray(slip, dtype=float)
    if not np.all(np.isfinite(i)) or np.any((i < 0.0) | (i > 1.0)):
        raise ValueError(f"slip must be in [0, 1], got {slip!r}")
    law = law or _default_law(soil)
    shear_strength = soil.cohesion_pa + sigma * math.tan(soil.friction_angle_rad)
    ratio = law.ratio(i[..., np.newaxis] * x)
    return width_m * np.trapezoid(shear_strength * ratio, x, axis=-1)


def traction_slip_curve(
    x_m,
    normal_stress_pa,
    width_m: float,
    soil: Soil,
    law: ShearLaw | None = None,
    n_points: int = 101,
) -> tuple[np.ndarray, np.ndarray]:
    """Traction-slip curve of one track: slips 0..1 and their tractive forces (N), eq. 14.

    Parameters are those of `tractive_force`; ``n_points`` (>= 2) slips are spaced evenly.

    Returns
    -------
    tuple of numpy.ndarray
        (slip (-), tractive force (N)), each of shape (n_points,).
    """
    if n_points < 2:
        raise ValueError(f"n_points must be >= 2, got {n_points!r}")
    slip = np.linspace(0.0, 1.0, n_points)
    return slip, tractive_force(x_m, normal_stress_pa, width_m, slip, soil, law)


def compaction_resistance(x_m, normal_stress_pa, width_m: float, soil: Soil) -> float:
    """Compaction resistance of one track (N), seed 002 eq. 16-18 with Bekker's moduli.

    Each strip sinks to z(x) = (sigma_N(x) / (k_c / b + k_phi))^(1/n) (eq. 16 written with the
    Bekker moduli of `Soil`, seed 004 eq. 3); the work per unit length is
    b integral_0^z sigma dz = b sigma z / (n + 1) (eq. 17-18), averaged along the track:
    F_V = (b / L) integral_0^L sigma_N z / (n + 1) dx. Eq. 19-20 as printed sum sigma_i z_i
    without the 1 / (n + 1) of the integral and so give (n + 1) times this value.

    Parameters
    ----------
    x_m, normal_stress_pa, width_m
        As in `tractive_force`.
    soil : Soil
        Bekker kc, kphi, n.

    Returns
    -------
    float
        Compaction resistance F_V (N).
    """
    x, sigma = _track_profile(x_m, normal_stress_pa, width_m)
    sinkage = bekker_sinkage(sigma, width_m, BekkerParameters(soil.kc, soil.kphi, soil.n))
    work_per_area = sigma * sinkage / (soil.n + 1.0)
    length = x[-1] - x[0]
    return float(width_m * np.trapezoid(work_per_area, x) / length)
