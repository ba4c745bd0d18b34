"""Checks of scalar arguments shared by the physics modules: a ValueError naming the argument."""
import math

import numpy as np

_REAL = (int, float, np.floating)


def check_finite(name: str, value: float) -> None:
    """Raise ValueError unless ``value`` is a finite real number."""
    if not (isinstance(value, _REAL) and math.isfinite(value)):
        raise ValueError(f"{name} must be finite, got {value!r}")


def check_positive(name: str, value: float) -> None:
    """Raise ValueError unless ``value`` is a finite real number > 0."""
    if not (isinstance(value, _REAL) and math.isfinite(value) and value > 0):
        raise ValueError(f"{name} must be finite and > 0, got {value!r}")
