"""Tire size designations and the recommended inflation pressure for a load.

Sizes follow the ETRTO/ISO designations printed on agricultural tires: metric
``<width mm>/<aspect %>R<rim in>`` (``480/80R46``, ``IF 710/70R42 173D``) and the older inch
series ``<width in>R<rim in>`` or ``<width in>-<rim in>`` (``18.4R38``), whose nominal aspect
ratio is 85 % (18.4R38 is the 460/85R38 equivalent). The unloaded outer diameter is
``rim + 2 * width * aspect`` (seed 000 Table 1 gives 420/90R30 and 480/80R46).
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass

INCH_M = 0.0254
INCH_SERIES_ASPECT = 0.85
"""Nominal aspect ratio of the inch-series sizes (18.4R38 = 460/85R38)."""

TRA_PRESSURE_EXPONENT = 0.585
"""Exponent of the inflation pressure in the Tire and Rim Association load formula."""

_PREFIX = r"(?:(?:IF|VF|CFO|HF)\s*)?"
_SERVICE = r"(?:\s+\d{2,3}[A-G]\d?(?:/\d{2,3}[A-G]\d?)?)?"
_METRIC = re.compile(
    rf"^{_PREFIX}(\d{{3}})\s*/\s*(\d{{2,3}})\s*(?:R|-|B|D)\s*(\d{{2}}(?:\.\d)?){_SERVICE}$"
)
_INCH = re.compile(rf"^{_PREFIX}(\d{{1,2}}\.\d{{1,2}})\s*(?:R|-)\s*(\d{{2}}(?:\.\d)?){_SERVICE}$")


@dataclass(frozen=True)
class TireSize:
    """Geometry of a tire parsed from its size designation.

    Attributes
    ----------
    designation : str
        The size as written, e.g. ``"480/80R46"``.
    width_m : float
        Nominal section width b, m.
    aspect_ratio : float
        Section height over section width (0.80 for a /80 tire).
    rim_diameter_m : float
        Nominal rim diameter, m.
    """

    designation: str
    width_m: float
    aspect_ratio: float
    rim_diameter_m: float

    @property
    def section_height_m(self) -> float:
        """Nominal section height, width times aspect ratio, m."""
        return self.width_m * self.aspect_ratio

    @property
    def diameter_m(self) -> float:
        """Unloaded outer diameter D = rim + 2 section height, m."""
        return self.rim_diameter_m + 2.0 * self.section_height_m

    @property
    def radius_m(self) -> float:
        """Unloaded outer radius r = D / 2, m (seed 000 eq. 20)."""
        return self.diameter_m / 2.0


def parse_tire_size(designation: str) -> TireSize:
    """Parse a tire size designation into its geometry.

    Parameters
    ----------
    designation : str
        Metric ``"480/80R46"`` (optionally ``"IF 710/70R42"``-style prefixes and a service
        description such as ``"158A8"``) or inch-series ``"18.4R38"`` / ``"18.4-38"``.

    Returns
    -------
    TireSize
        Width, aspect ratio and rim diameter in SI units.

    Raises
    ------
    ValueError
        If the designation is not a recognised size or its numbers are implausible.
    """
    text = designation.strip().upper() if isinstance(designation, str) else None
    if text and (match := _METRIC.match(text)):
        width_m = int(match.group(1)) * 1e-3
        aspect = int(match.group(2)) / 100.0
        rim_m = float(match.group(3)) * INCH_M
    elif text and (match := _INCH.match(text)):
        width_m = float(match.group(1)) * INCH_M
        aspect = INCH_SERIES_ASPECT
        rim_m = float(match.group(2)) * INCH_M
    else:
        raise ValueError(f"tire size {designation!r} is not a recognised designation "
                         "(expected e.g. '480/80R46', 'IF 710/70R42' or '18.4R38')")
    if not (0.2 <= aspect <= 1.2 and width_m > 0.0 and rim_m > 0.0):
        raise ValueError(f"tire size {designation!r} has an implausible aspect ratio, "
                         f"width or rim ({aspect}, {width_m} m, {rim_m} m)")
    return TireSize(designation.strip(), width_m, aspect, rim_m)


def recommended_inflation_pa(load_n: float, reference_load_n: float,
                             reference_inflation_pa: float,
                             exponent: float = TRA_PRESSURE_EXPONENT) -> float:
    """Recommended inflation pressure p_rec for a wheel load (Keller 2005's ln(p / p_rec)).

    The Tire and Rim Association load formula makes a tire's load capacity proportional to
    ``p ** 0.585`` at fixed size, so from one point of the manufacturer's load-inflation table
    (``reference_load_n`` carried at ``reference_inflation_pa``)
    ``p_rec = p_ref * (F / F_ref) ** (1 / exponent)``. ``exponent = 1`` gives the plain
    proportional rule. Without a table, the nominal inflation at the static load is a usable
    reference (an assumption: it takes the operator's setting as the recommended one).

    Parameters
    ----------
    load_n : float
        Wheel load F, N (> 0).
    reference_load_n : float
        Load of the reference point F_ref, N (> 0).
    reference_inflation_pa : float
        Inflation pressure of the reference point p_ref, Pa (> 0).
    exponent : float
        Pressure exponent of the load capacity, in (0, 2].

    Returns
    -------
    float
        Recommended inflation pressure, Pa.

    Raises
    ------
    ValueError
        If an argument is not finite or out of range.
    """
    for name, value in (("load_n", load_n), ("reference_load_n", reference_load_n),
                        ("reference_inflation_pa", reference_inflation_pa)):
        if not (math.isfinite(value) and value > 0.0):
            raise ValueError(f"{name} must be finite and > 0, got {value!r}")
    if not (math.isfinite(exponent) and 0.0 < exponent <= 2.0):
        raise ValueError(f"exponent must be in (0, 2], got {exponent!r}")
    return reference_inflation_pa * (load_n / reference_load_n) ** (1.0 / exponent)
