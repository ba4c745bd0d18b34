"""Rut depth over the contact time (seed 003 eq. 1-8) and after repeated loads (seed 001 eq. 29-34).

Seed 003 models the wheel sinking against a soil resistance growing linearly with depth,
R = R0 + k l (eq. 1), m l'' = m g - S (R0 + k l) (eq. 2-3). With P = m g / S the general solution
is l = A + B sin(omega t + phase), A = (P - R0) / k, omega = sqrt(k g / P) (eq. 4, 8). The paper
fixes the constants by l = 0 at the start and a maximum equal to the measured l_max (eq. 5-7) and
takes "the first period in which the sine is in the positive half-period" (after eq. 8); measured
from the start of that half-period the depth is

    l(t) = A [1 + |q| sin(omega t - arcsin(1 / |q|))],  q = 1 - k l_max / (P - R0) <= -1,

rising from 0 to l_max at t_full = (pi / 2 + arcsin(1 / |q|)) / omega; after t_full the rut
stays at l_max. This branch starts with a non-zero sinking speed: eq. 8 cannot also meet the
stated dl/dt = 0 (from rest the same equation would stop at 2 A).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

G = 9.81


@dataclass(frozen=True)
class RutCase:
    """One column of seed 003 Table 1 (SI units).

    Parameters
    ----------
    inflation_pa : float
        Tire inflation pressure (Pa); the table's "0.14/0.18/0.22 kPa" are MPa.
    wheel_mass_kg : float
        Mass per rear wheel m (kg).
    r0_pa : float
        Initial soil resistance R0 (Pa).
    k_pa_per_m : float
        Proportionality coefficient of soil resistance k (Pa/m).
    contact_pressure_pa : float
        Pressure in the contact patch P = m g / S (Pa).
    contact_length_m : float
        Contact patch length (m).
    max_depth_m : float
        Maximum (measured) rut depth l_max (m).
    """

    inflation_pa: float
    wheel_mass_kg: float
    r0_pa: float
    k_pa_per_m: float
    contact_pressure_pa: float
    contact_length_m: float
    max_depth_m: float

    @property
    def contact_area_m2(self) -> float:
        """Contact area S = m g / P (m^2), seed 003 eq. 8."""
        return self.wheel_mass_kg * G / self.contact_pressure_pa


#: Seed 003 Table 1. The extracted table pairs k = 2742831, 2524858, 2234227 Pa/m with
#: P = 92523, 114764, 127880 Pa; only the reverse pairing below reproduces the paper's own
#: depth increments (e.g. 3.95, 3.82, 2.95, 1.57 cm at 0.14 MPa) and its ~0.13 s, so the k row
#: is taken as printed in reverse order.
SEED003_TABLE1: tuple[RutCase, ...] = (
    RutCase(0.14e6, 1825.0, 11000.0, 2234227.0, 92523.0, 0.45, 0.123),
    RutCase(0.18e6, 1825.0, 11000.0, 2524858.0, 114764.0, 0.39, 0.139),
    RutCase(0.22e6, 1825.0, 11000.0, 2742831.0, 127880.0, 0.35, 0.151),
)


def _rut_constants(pressure_pa, r0_pa, k_pa_per_m, max_depth_m, g):
    """Return (A, |q|, omega, arcsin(1/|q|)) of seed 003 eq. 8, validated."""
    positive = {
        "pressure_pa": pressure_pa,
        "k_pa_per_m": k_pa_per_m,
        "max_depth_m": max_depth_m,
        "g": g,
    }
    for key, value in positive.items():
        if not (math.isfinite(value) and value > 0.0):
            raise ValueError(f"{key} must be finite and > 0, got {value!r}")
    if not (math.isfinite(r0_pa) and r0_pa >= 0.0):
        raise ValueError(f"r0_pa must be finite and >= 0, got {r0_pa!r}")
    if pressure_pa <= r0_pa:
        raise ValueError(
            f"pressure_pa={pressure_pa!r} must exceed r0_pa={r0_pa!r} for the wheel to sink"
        )
    equilibrium = (pressure_pa - r0_pa) / k_pa_per_m
    amplitude = max_depth_m / equilibrium - 1.0
    if amplitude < 1.0:
        raise ValueError(
            f"max_depth_m={max_depth_m!r} must be >= 2 (P - R0) / k = {2 * equilibrium:.4g} m "
            "(eq. 8 needs |1 - k l_max / (P - R0)| >= 1)"
        )
    omega = math.sqrt(k_pa_per_m * g / pressure_pa)
    return equilibrium, amplitude, omega, math.asin(1.0 / amplitude)


def time_to_full_depth(pressure_pa, r0_pa, k_pa_per_m, max_depth_m, g: float = G) -> float:
    """Time from first contact to the full rut depth l_max (s), seed 003 eq. 8.

    Parameters
    ----------
    pressure_pa : float
        Contact pressure P = m g / S (Pa).
    r0_pa : float
        Initial soil resistance R0 (Pa), >= 0, < P.
    k_pa_per_m : float
        Growth of soil resistance with depth k (Pa/m).
    max_depth_m : float
        Maximum rut depth l_max (m), >= 2 (P - R0) / k.
    g : float
        Gravitational acceleration (m/s^2).

    Returns
    -------
    float
        t_full = (pi / 2 + arcsin(1 / |q|)) / sqrt(k g / P) (s).
    """
    _, _, omega, phase = _rut_constants(pressure_pa, r0_pa, k_pa_per_m, max_depth_m, g)
    return (math.pi / 2 + phase) / omega


def rut_depth(t_s, pressure_pa, r0_pa, k_pa_per_m, max_depth_m, g: float = G) -> np.ndarray:
    """Rut depth (m) after a contact time ``t_s`` (s), seed 003 eq. 8 (positive half-period).

    Parameters are those of `time_to_full_depth`; ``t_s`` (s, >= 0) may be an array. The depth
    rises from 0 to ``max_depth_m`` at `time_to_full_depth` and stays there.
    """
    t = np.asarray(t_s, dtype=float)
    if not np.all(np.isfinite(t)) or np.any(t < 0.0):
        raise ValueError(f"t_s must be finite and >= 0, got {t_s!r}")
    equilibrium, amplitude, omega, phase = _rut_constants(
        pressure_pa, r0_pa, k_pa_per_m, max_depth_m, g
    )
    t_full = (math.pi / 2 + phase) / omega
    rising = equilibrium * (1.0 + amplitude * np.sin(omega * np.minimum(t, t_full) - phase))
    return np.where(t >= t_full, max_depth_m, rising)


def contact_time(contact_length_m, speed_mps) -> np.ndarray:
    """Time a soil point spends under a contact patch of length L at speed v: L / v (s)."""
    length = np.asarray(contact_length_m, dtype=float)
    speed = np.asarray(speed_mps, dtype=float)
    if not (np.all(np.isfinite(length)) and np.all(length > 0.0)):
        raise ValueError(f"contact_length_m must be finite and > 0, got {contact_length_m!r}")
    if not (np.all(np.isfinite(speed)) and np.all(speed > 0.0)):
        raise ValueError(f"speed_mps must be finite and > 0, got {speed_mps!r}")
    return length / speed


def critical_speed(case: RutCase, g: float = G) -> float:
    """Speed (m/s) up to which travel speed does not change the rut depth (seed 003, Results).

    At or below L / t_full the contact lasts long enough for the full depth l_max; above it the
    rut is shallower (`rut_depth_at_speed`).
    """
    t_full = time_to_full_depth(
        case.contact_pressure_pa, case.r0_pa, case.k_pa_per_m, case.max_depth_m, g
    )
    return case.contact_length_m / t_full


def rut_depth_at_speed(case: RutCase, speed_mps, g: float = G) -> np.ndarray:
    """Rut depth (m) left at travel speed(s) ``speed_mps`` (m/s): eq. 8 at t = L / v."""
    t = contact_time(case.contact_length_m, speed_mps)
    return rut_depth(t, case.contact_pressure_pa, case.r0_pa, case.k_pa_per_m, case.max_depth_m, g)


@dataclass(frozen=True)
class RepeatedLoadSoil:
    """Soil constants of seed 001 eq. 29-34.

    Parameters
    ----------
    modulus_pa : float
        Deformation ("volume expansion") modulus E0 (Pa).
    poisson_ratio : float
        Coefficient of lateral expansion mu (-), 0 <= mu < 0.5.
    initial_density_kg_m3 : float
        Bulk density before compaction rho0 (kg/m^3).
    deformation_depth_m : float
        Depth H from the surface to the solid bedding layer (m).
    accumulation : float
        Accumulation intensity of irreversible deformation nu (-), 0.2-2.5; 1.0 if unknown.
    """

    modulus_pa: float
    poisson_ratio: float
    initial_density_kg_m3: float
    deformation_depth_m: float
    accumulation: float = 1.0

    def __post_init__(self) -> None:
        for key in ("modulus_pa", "initial_density_kg_m3", "deformation_depth_m", "accumulation"):
            value = getattr(self, key)
            if not (math.isfinite(value) and value > 0.0):
                raise ValueError(f"{key} must be finite and > 0, got {value!r}")
        if not 0.0 <= self.poisson_ratio < 0.5:
            raise ValueError(f"poisson_ratio must be in [0, 0.5), got {self.poisson_ratio!r}")


#: Seed 001 section 3 (T-170M1.03-55 on a field prepared for sowing).
SEED001_FIELD = RepeatedLoadSoil(
    modulus_pa=16e6, poisson_ratio=0.3, initial_density_kg_m3=950.0, deformation_depth_m=0.30
)


def support_shape_coefficient(length_m: float, width_m: float) -> float:
    """Shape coefficient omega of the support surface (seed 001, after eq. 30).

    omega = (0.92 + 0.3 L / b)^(2/3) for L / b < 7, else 2.15 (T-170M1.03-55: 1.9).
    """
    if not (math.isfinite(length_m) and math.isfinite(width_m) and length_m > 0 < width_m):
        raise ValueError(f"length_m and width_m must be > 0, got {length_m!r}, {width_m!r}")
    ratio = length_m / width_m
    return (0.92 + 0.3 * ratio) ** (2.0 / 3.0) if ratio < 7.0 else 2.15


def rut_depth_after_loads(
    peak_pressures_pa, length_m: float, width_m: float, soil: RepeatedLoadSoil
) -> np.ndarray:
    """Rut depth after N successive loads (seed 001 eq. 30-32).

    h = omega b (1 - mu^2) / E0 (p_1 + nu sum_{i=1}^{N-1} p_{i+1} [lg(i + 1) - lg i]); with all
    p_i equal this is eq. 30, h = omega b p (1 - mu^2)(1 + nu lg N) / E0.

    Parameters
    ----------
    peak_pressures_pa : array_like
        Maximum pressure of each load in order (Pa), shape (..., N): one peak for an elliptic
        support surface (eq. 34), two for a flat one (eq. 33).
    length_m, width_m : float
        Support surface length L and width b (m).
    soil : RepeatedLoadSoil
        E0, mu and nu.

    Returns
    -------
    numpy.ndarray
        Rut depth h (m), shape (...).
    """
    p = np.asarray(peak_pressures_pa, dtype=float)
    if p.ndim == 0 or p.shape[-1] == 0 or not np.all(np.isfinite(p)) or np.any(p < 0.0):
        raise ValueError(f"peak_pressures_pa must be finite, >= 0, shape (..., N), got {p!r}")
    count = np.arange(1, p.shape[-1])
    weights = np.log10(count + 1) - np.log10(count)
    effective = p[..., 0] + soil.accumulation * np.sum(p[..., 1:] * weights, axis=-1)
    omega = support_shape_coefficient(length_m, width_m)
    return omega * width_m * (1.0 - soil.poisson_ratio**2) / soil.modulus_pa * effective


def density_after_rut(rut_depth_m, soil: RepeatedLoadSoil) -> np.ndarray:
    """Bulk density after compaction rho_t = rho_0 H / (H - h) (kg/m^3), seed 001 eq. 29."""
    h = np.asarray(rut_depth_m, dtype=float)
    depth = soil.deformation_depth_m
    if not np.all(np.isfinite(h)) or np.any(h < 0.0) or np.any(h >= depth):
        raise ValueError(f"rut_depth_m must be finite and in [0, H={depth}), got {rut_depth_m!r}")
    return soil.initial_density_kg_m3 * depth / (depth - h)
