"""Parse quantities written with units ("7770 kg", "1.8 bar", "42 cm") into SI floats."""

from __future__ import annotations

import math
import re

UNITS: dict[str, dict[str, float]] = {
    "mass": {"kg": 1.0, "t": 1000.0, "g": 1e-3},
    "length": {"m": 1.0, "cm": 1e-2, "mm": 1e-3, "km": 1e3, "in": 0.0254},
    "pressure": {"Pa": 1.0, "kPa": 1e3, "MPa": 1e6, "bar": 1e5, "psi": 6894.757293168},
    "force": {"N": 1.0, "kN": 1e3},
    "speed": {"m/s": 1.0, "km/h": 1 / 3.6},
    "acceleration": {"m/s2": 1.0, "m/s^2": 1.0},
    "angle": {"rad": 1.0, "deg": math.pi / 180.0},
    "density": {"kg/m3": 1.0, "g/cm3": 1000.0, "Mg/m3": 1000.0},
    "stiffness_c": {"N/m^(n+1)": 1.0, "kN/m^(n+1)": 1e3},
    "stiffness_phi": {"N/m^(n+2)": 1.0, "kN/m^(n+2)": 1e3},
}
"""Accepted unit spellings per dimension and their factor to SI."""

_QUANTITY = re.compile(r"^\s*([-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?)\s*(\S+)\s*$")


class UnitError(ValueError):
    """A quantity string is malformed or has a unit of the wrong dimension."""


def parse_quantity(text: object, dimension: str) -> float:
    """Convert ``"<number> <unit>"`` to SI.

    Parameters
    ----------
    text : str
        Quantity with its unit, e.g. ``"1.8 bar"``.
    dimension : str
        Expected dimension, a key of :data:`UNITS` (``"mass"``, ``"length"``, ...).

    Returns
    -------
    float
        The value in SI units (kg, m, Pa, N, m/s, m/s2, rad, kg/m3).

    Raises
    ------
    UnitError
        If ``text`` is not a string with a number and a unit of ``dimension``, or the number is
        not finite.
    """
    units = UNITS[dimension]
    if not isinstance(text, str):
        raise UnitError(f"expected a {dimension} with a unit such as "
                        f"'{next(iter(units))}', got {text!r}")
    match = _QUANTITY.match(text)
    if match is None:
        raise UnitError(f"expected '<number> <unit>' for a {dimension}, got {text!r}")
    number, unit = float(match.group(1)), match.group(2)
    if unit not in units:
        raise UnitError(f"unit {unit!r} in {text!r} is not a {dimension} unit "
                        f"(one of {', '.join(units)})")
    if not math.isfinite(number):
        raise UnitError(f"{text!r} is not finite")
    return number * units[unit]
