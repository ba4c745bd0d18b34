"""Pressure-sinkage relations of Bekker and Reece, and the sinkage of a tire under a load.

Bekker (seed 004 eq. 3): ``sigma = (kc / b + kphi) z^n``; Reece (seed 002 eq. 15):
``sigma = (kc'' + b kphi'') (z / b)^n``. Both are the same law with
``kc = kc'' b^(1-n)`` and ``kphi = kphi'' b^(1-n)`` (only the width scaling differs).
``b`` is the smaller dimension of the loaded area (the tire or track width). SI units:
kc in N/m^(n+1), kphi in N/m^(n+2), kc'' in Pa, kphi'' in Pa/m, pressure in Pa, sinkage in m.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class BekkerParameters:
    """Bekker soil constants (seed 004 eq. 3); ``soil.Soil`` carries the same three fields.

    Attributes
    ----------
    kc : float
        Cohesive modulus, N/m^(n+1) (>= 0).
    kphi : float
        Frictional modulus, N/m^(n+2) (>= 0, kc + kphi > 0).
    n : float
        Sinkage exponent, in (0, 3].
    """

    kc: float
    kphi: float
    n: float

    def __post_init__(self) -> None:
        for name in ("n", "kc", "kphi"):
            value = getattr(self, name)
            if not (isinstance(value, (int, float)) and math.isfinite(value) and value >= 0):
                raise ValueError(f"Bekker {name} must be finite and >= 0, got {value!r}")
        if self.kc + self.kphi <= 0.0:
            raise ValueError(f"Bekker kc + kphi must be > 0, got {self.kc!r} + {self.kphi!r}")
        if not 0.0 < self.n <= 3.0:
            raise ValueError(f"Bekker n must be in (0, 3], got {self.n!r}")

    def modulus(self, width_m: float) -> float:
        """Return kc / b + kphi for a loaded width b (m), N/m^(n+2)."""
        _check_positive("width_m", width_m)
        return self.kc / width_m + self.kphi


BEKKER_PRESETS: dict[str, BekkerParameters] = {
    "black_soil_sandy_loam": BekkerParameters(24.9e3, 3.573e6, 1.09),  # seed 000 Table 1
    "north_gower_loam": BekkerParameters(41.6e3, 2471e3, 0.73),  # seed 004 Table 4
    "upland_sandy_loam": BekkerParameters(65.5e3, 1418e3, 0.97),  # seed 004 Table 4
}
"""Bekker constants of the papers' soils, converted from kN to N."""


def _check_positive(name: str, value) -> np.ndarray:
    array = np.asarray(value, dtype=float)
    if not np.all(np.isfinite(array) & (array > 0.0)):
        raise ValueError(f"{name} must be finite and > 0, got {value!r}")
    return array


def _check_non_negative(name: str, value) -> np.ndarray:
    array = np.asarray(value, dtype=float)
    if not np.all(np.isfinite(array) & (array >= 0.0)):
        raise ValueError(f"{name} must be finite and >= 0, got {value!r}")
    return array


def bekker_pressure(sinkage_m, width_m: float, soil: BekkerParameters):
    """Return the normal pressure for a sinkage, seed 004 eq. 3: ``(kc / b + kphi) z^n``.

    Parameters
    ----------
    sinkage_m : float or array_like
        Sinkage z, m (>= 0).
    width_m : float
        Smaller dimension b of the loaded area, m (> 0).
    soil : BekkerParameters
        Bekker constants (any object with ``kc``, ``kphi``, ``n``).

    Returns
    -------
    float or ndarray
        Pressure, Pa.
    """
    z = _check_non_negative("sinkage_m", sinkage_m)
    return soil.modulus(width_m) * z**soil.n


def bekker_sinkage(pressure_pa, width_m: float, soil: BekkerParameters):
    """Return the sinkage under a pressure, seed 004 eq. 3 inverted.

    ``z = (sigma / (kc/b + kphi))^(1/n)``.

    Parameters
    ----------
    pressure_pa : float or array_like
        Normal pressure sigma, Pa (>= 0).
    width_m : float
        Smaller dimension b of the loaded area, m (> 0).
    soil : BekkerParameters
        Bekker constants.

    Returns
    -------
    float or ndarray
        Sinkage z, m.
    """
    sigma = _check_non_negative("pressure_pa", pressure_pa)
    return (sigma / soil.modulus(width_m)) ** (1.0 / soil.n)


def reece_sinkage(pressure_pa, width_m: float, kc_pa: float, kphi_pa_per_m: float, n: float):
    """Return the sinkage under a pressure, seed 002 eq. 15/16.

    ``z = b (sigma / (kc'' + b kphi''))^(1/n)``.

    Parameters
    ----------
    pressure_pa : float or array_like
        Normal stress sigma_N, Pa (>= 0); an array gives the sinkage along a track (eq. 16).
    width_m : float
        Track or tire width b, m (> 0).
    kc_pa : float
        Reece cohesive constant kc'', Pa (>= 0).
    kphi_pa_per_m : float
        Reece frictional constant kphi'', Pa/m (>= 0).
    n : float
        Sinkage exponent, in (0, 3].

    Returns
    -------
    float or ndarray
        Sinkage z, m.
    """
    _check_positive("width_m", width_m)
    scale = width_m ** (1.0 - n) if math.isfinite(n) else math.nan
    bekker = BekkerParameters(kc_pa * scale, kphi_pa_per_m * scale, n)
    return bekker_sinkage(pressure_pa, width_m, bekker)


def _wheel_load_n(sinkage_m: float, width_m: float, diameter_m: float,
                  soil: BekkerParameters) -> float:
    chord_m = 2.0 * math.sqrt(max(diameter_m * sinkage_m - sinkage_m**2, 0.0))
    return float(bekker_pressure(sinkage_m, width_m, soil)) * width_m * chord_m


def wheel_sinkage(load_n: float, width_m: float, diameter_m: float,
                  soil: BekkerParameters) -> float:
    """Sinkage of a slick tire pressed into the soil by a load (seed 004 Table 5 method).

    The load is carried by the eq. 3 pressure on the flat area ``b x 2 sqrt(D z - z^2)`` (the
    chord of the tire circle at the sinkage z); this reproduces seed 004 Table 5 within 3 %
    (see the tests). Solved by a bracketed root search on 0 < z < D / 2.

    Parameters
    ----------
    load_n : float
        Vertical wheel load, N (> 0).
    width_m : float
        Tire width b, m (> 0).
    diameter_m : float
        Tire outer diameter D, m (> 0).
    soil : BekkerParameters
        Bekker constants.

    Returns
    -------
    float
        Sinkage z, m.

    Raises
    ------
    ValueError
        If an input is invalid or the soil cannot carry the load above the axle (z >= D / 2).
    """
    for name, value in (("load_n", load_n), ("width_m", width_m), ("diameter_m", diameter_m)):
        _check_positive(name, value)
    deepest_m = diameter_m / 2.0
    if _wheel_load_n(deepest_m, width_m, diameter_m, soil) < load_n:
        raise ValueError(f"load_n {load_n!r} sinks the tire beyond its axle on this soil")
    from scipy.optimize import brentq  # 0.7 s to import: only where a root is sought

    return brentq(lambda z: _wheel_load_n(z, width_m, diameter_m, soil) - load_n,
                  0.0, deepest_m, xtol=1e-9)


def wheel_contact_stiffness(load_n: float, width_m: float, diameter_m: float,
                            soil: BekkerParameters) -> float:
    """Equivalent contact stiffness dF/dz at the sinkage of ``load_n`` (seed 004 Table 5).

    With ``F(z) = (kc/b + kphi) z^n b 2 sqrt(D z - z^2)`` (see :func:`wheel_sinkage`),
    ``dF/dz = F (n / z + (D - 2 z) / (2 (D z - z^2)))``.

    Parameters
    ----------
    load_n : float
        Vertical wheel load, N (> 0).
    width_m : float
        Tire width b, m (> 0).
    diameter_m : float
        Tire outer diameter D, m (> 0).
    soil : BekkerParameters
        Bekker constants.

    Returns
    -------
    float
        Stiffness, N/m.
    """
    z = wheel_sinkage(load_n, width_m, diameter_m, soil)
    return load_n * (soil.n / z + (diameter_m - 2.0 * z) / (2.0 * (diameter_m * z - z * z)))
