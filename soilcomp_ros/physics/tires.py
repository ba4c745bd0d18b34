"""Tire size designations and the recommended inflation pressure for a load.

Sizes follow the ETRTO/ISO designations printed on agricultural tires: metric
``<width mm>/<aspect %>R<rim in>`` (``480/80R46``, ``IF 710/70R42 173D``) and the older inch
series ``<width in>R<rim in>`` or ``<width in>-<rim in>`` (``18.4R38``), whose nominal aspect
ratio is 85 % (18.4R38 is the 460/85R38 equivalent). The unloaded outer diameter is
``rim + 2 * width * aspect`` (seed 000 Table 1 gives 420/90R30 and 480/80R46).

:class:`TireLoadTable` is a tire's load-carrying capacity by inflation pressure and speed, the
table of an agricultural tire data book, and the admissible inflation range it gives a load
at a speed (:meth:`TireLoadTable.inflation_range`).
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass

import numpy as np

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


@dataclass(frozen=True)
class InflationRange:
    """Inflation pressures a tire's table allows for one load at one speed.

    ``low_pa`` is the lowest pressure at which the table carries the load, ``high_pa`` the
    table's highest pressure (Pa). Both are NaN when no pressure of the table carries the load
    at that speed; ``reason`` then says why (empty otherwise).
    """

    low_pa: float
    high_pa: float
    reason: str = ""

    @property
    def admissible(self) -> bool:
        """Whether some pressure of the table carries the load."""
        return not self.reason

    def contains(self, inflation_pa: float) -> bool:
        """Return True when ``inflation_pa`` (Pa) lies within the range (to 1 Pa)."""
        return self.admissible and self.low_pa - 1.0 <= inflation_pa <= self.high_pa + 1.0


@dataclass(frozen=True)
class TireLoadTable:
    """Load-carrying capacity of a tire by inflation pressure and speed (a data book's table).

    The table is read as data books are: linearly between its pressures and its speeds; below
    its lowest speed the lowest speed's capacity holds (no more is claimed for slower work),
    above its highest speed, and outside its pressures, it allows nothing.

    Parameters
    ----------
    designation : str
        The tire with its service description, as on the sidewall (``"480/80R46 158A8"``).
    inflation_pa : tuple of float
        Inflation pressures of the rows, Pa, strictly increasing.
    speed_mps : tuple of float
        Speeds of the columns, m/s, strictly increasing.
    capacity_n : tuple of tuple of float
        Load carried per tire at each pressure (row) and speed (column), N, > 0: strictly
        increasing with pressure, not increasing with speed.
    source : str
        Where the table comes from.
    """

    designation: str
    inflation_pa: tuple[float, ...]
    speed_mps: tuple[float, ...]
    capacity_n: tuple[tuple[float, ...], ...]
    source: str = ""

    def __post_init__(self) -> None:
        where = f"of tire table {self.designation!r}"
        pressures = np.asarray(self.inflation_pa, dtype=float)
        speeds = np.asarray(self.speed_mps, dtype=float)
        try:
            capacity = np.asarray(self.capacity_n, dtype=float)
        except ValueError:
            raise ValueError(f"capacity_n {where} must be a table of numbers, one row per "
                             "pressure and one column per speed") from None
        for name, axis in (("inflation_pa", pressures), ("speed_mps", speeds)):
            if axis.ndim != 1 or not axis.size or not np.all(np.isfinite(axis)) \
                    or axis[0] < 0.0 or np.any(np.diff(axis) <= 0.0):
                raise ValueError(f"{name} {where} must be finite, >= 0 and strictly "
                                 f"increasing, got {getattr(self, name)!r}")
        if capacity.shape != (pressures.size, speeds.size):
            raise ValueError(f"capacity_n {where} must have {pressures.size} rows of "
                             f"{speeds.size} loads (pressures x speeds), got shape "
                             f"{capacity.shape}")
        if not (np.all(np.isfinite(capacity)) and np.all(capacity > 0.0)):
            raise ValueError(f"capacity_n {where}: every load must be finite and > 0")
        if np.any(np.diff(capacity, axis=0) <= 0.0):
            raise ValueError(f"capacity_n {where} must rise with inflation pressure in every "
                             "speed column")
        if np.any(np.diff(capacity, axis=1) > 0.0):
            raise ValueError(f"capacity_n {where} must not rise with speed in any pressure "
                             "row")
        for name, value in (("inflation_pa", pressures), ("speed_mps", speeds)):
            object.__setattr__(self, name, tuple(value.tolist()))
        object.__setattr__(self, "capacity_n", tuple(map(tuple, capacity.tolist())))

    def column_n(self, speed_mps: float) -> np.ndarray | None:
        """Capacity at each pressure of the table at ``speed_mps`` (m/s), N; None if too fast."""
        if not (math.isfinite(speed_mps) and speed_mps >= 0.0):
            raise ValueError(f"speed_mps must be finite and >= 0, got {speed_mps!r}")
        speeds = self.speed_mps
        if speed_mps > speeds[-1] * (1.0 + 1e-9):
            return None
        capacity = np.asarray(self.capacity_n)
        return np.array([np.interp(speed_mps, speeds, row) for row in capacity])

    def capacity(self, inflation_pa: float, speed_mps: float) -> float:
        """Load the table carries at ``inflation_pa`` (Pa) and ``speed_mps`` (m/s), N.

        0 outside the table's pressures and above its highest speed.
        """
        column = self.column_n(speed_mps)
        pressures = self.inflation_pa
        if column is None or not pressures[0] <= inflation_pa <= pressures[-1]:
            return 0.0
        return float(np.interp(inflation_pa, pressures, column))

    def inflation_range(self, load_n: float, speed_mps: float) -> InflationRange:
        """Pressures of the table that carry ``load_n`` (N) at ``speed_mps`` (m/s).

        The lowest is the pressure at which the capacity, interpolated linearly between the
        rows, reaches the load (the table's lowest pressure for a load it carries there); the
        highest is the table's highest pressure. Not admissible (NaN, with the reason) when
        the load is more than the table carries at its highest pressure, or the speed is
        above the table's.
        """
        if not (math.isfinite(load_n) and load_n >= 0.0):
            raise ValueError(f"load_n must be finite and >= 0, got {load_n!r}")
        column = self.column_n(speed_mps)
        pressures = self.inflation_pa
        kmh = 3.6
        if column is None:
            return InflationRange(math.nan, math.nan,
                                  f"{speed_mps * kmh:.0f} km/h is above the "
                                  f"{self.designation} table's {self.speed_mps[-1] * kmh:.0f} "
                                  "km/h")
        if load_n > column[-1]:
            return InflationRange(math.nan, math.nan,
                                  f"{load_n / 1e3:.1f} kN is more than the {self.designation} "
                                  f"carries at {speed_mps * kmh:.0f} km/h "
                                  f"({column[-1] / 1e3:.1f} kN at {pressures[-1] / 1e5:.1f} bar)")
        return InflationRange(float(np.interp(load_n, column, pressures)), pressures[-1])
