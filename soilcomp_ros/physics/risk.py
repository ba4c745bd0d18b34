"""Compaction risk: stress at depth against soil strength (precompression stress Pc).

Risk classes are bands of the ratio stress / Pc (compaction-models notes):

- `TERRANIMO` (default): ratio < 0.5 no risk, 0.5 <= ratio < 1.1 risk, ratio >= 1.1 high risk.
- `HORN_FLEIGE`: Horn and Fleige's bands at 0.66, 0.83 and 1.25 mapped onto the three levels as
  < 0.66 no risk; 0.66-0.83 and 0.83-1.25 risk (stress approaching or just exceeding Pc, within
  the uncertainty of Pc); >= 1.25 high risk. A ratio equal to a bound falls in the upper band.
"""

from __future__ import annotations

import math
from bisect import bisect_right
from dataclasses import dataclass
from enum import IntEnum

import numpy as np

from soilcomp_ros.physics.soil import StrengthProfile


class RiskLevel(IntEnum):
    """Compaction risk level."""

    NO_RISK = 0
    RISK = 1
    HIGH_RISK = 2


@dataclass(frozen=True)
class RiskClasses:
    """Bands of the ratio stress / Pc and the risk level of each band.

    Parameters
    ----------
    name : str
        Label of the scheme.
    bounds : tuple of float
        Increasing ratio bounds (-); a ratio equal to a bound falls in the upper band.
    levels : tuple of RiskLevel
        Level of each band, ``len(bounds) + 1`` entries, non-decreasing.
    """

    name: str
    bounds: tuple[float, ...]
    levels: tuple[RiskLevel, ...]

    def __post_init__(self) -> None:
        bounds = np.asarray(self.bounds, dtype=float)
        if bounds.size == 0 or not np.all(np.isfinite(bounds)) or np.any(np.diff(bounds) <= 0):
            raise ValueError(f"bounds must be finite and increasing, got {self.bounds!r}")
        if len(self.levels) != bounds.size + 1 or np.any(np.diff(self.levels) < 0):
            raise ValueError(
                f"levels must have len(bounds) + 1 non-decreasing entries, got {self.levels!r}"
            )

    def level_of(self, ratio):
        """Return the level of a stress / Pc ratio (RiskLevel), or of each of an array (int8).

        A ratio equal to a bound falls in the upper band.
        """
        if np.ndim(ratio) == 0:             # one ratio: no array call (a node's hot path)
            return RiskLevel(self.levels[bisect_right(self.bounds, ratio)])
        band = np.searchsorted(np.asarray(self.bounds), ratio, side="right")
        return np.asarray(self.levels, dtype=np.int8)[band]


TERRANIMO = RiskClasses(
    "terranimo", (0.5, 1.1), (RiskLevel.NO_RISK, RiskLevel.RISK, RiskLevel.HIGH_RISK)
)
HORN_FLEIGE = RiskClasses(
    "horn_fleige",
    (0.66, 0.83, 1.25),
    (RiskLevel.NO_RISK, RiskLevel.RISK, RiskLevel.RISK, RiskLevel.HIGH_RISK),
)
RISK_CLASSES: dict[str, RiskClasses] = {c.name: c for c in (TERRANIMO, HORN_FLEIGE)}

_LEVEL_TEXT = {
    RiskLevel.NO_RISK: "no risk",
    RiskLevel.RISK: "risk",
    RiskLevel.HIGH_RISK: "high risk",
}


@dataclass(frozen=True, eq=False)
class RiskAssessment:
    """Outcome of `classify`.

    Attributes
    ----------
    level : RiskLevel
        Level of the worst cell.
    worst_depth_m : float
        Depth of the cell with the highest stress / Pc ratio (m).
    worst_ratio : float
        That ratio (-).
    worst_stress_pa : float
        Stress in that cell (Pa).
    worst_pc_pa : float
        Pc at that depth (Pa).
    worst_index : tuple of int
        Index of that cell in the stress array.
    ratios : numpy.ndarray
        Stress / Pc per cell.
    reason : str
        Human-readable verdict.
    classes : RiskClasses
        The ratio classes used.
    """

    level: RiskLevel
    worst_depth_m: float
    worst_ratio: float
    worst_stress_pa: float
    worst_pc_pa: float
    worst_index: tuple[int, ...]
    ratios: np.ndarray
    reason: str
    classes: RiskClasses

    @property
    def levels(self) -> np.ndarray:
        """Risk level per cell (int8, shape of the stress array)."""
        return self.classes.level_of(self.ratios)


def _checked_depths(depths_m) -> np.ndarray:
    depths = np.asarray(depths_m, dtype=float)
    if depths.ndim != 1 or depths.size == 0 or not np.all(np.isfinite(depths)):
        raise ValueError(f"depths_m must be a non-empty finite 1-D array, got {depths_m!r}")
    if np.any(depths < 0.0):
        raise ValueError(f"depths_m must be >= 0, got {depths_m!r}")
    return depths


def _checked_stress(depths: np.ndarray, stress_pa) -> np.ndarray:
    stress = np.asarray(stress_pa, dtype=float)
    if stress.ndim == 0 or stress.shape[0] != depths.size:
        raise ValueError(
            f"stress_pa must have shape (n_depth={depths.size}, ...), got {stress.shape}"
        )
    if not np.all(np.isfinite(stress)):
        raise ValueError("stress_pa contains NaN or inf")
    if np.any(stress < 0.0):
        raise ValueError(f"stress_pa must be >= 0 (compression positive), min {stress.min()!r}")
    return stress


def _checked_profile(depths_m, stress_pa) -> tuple[np.ndarray, np.ndarray]:
    depths = _checked_depths(depths_m)
    return depths, _checked_stress(depths, stress_pa)


def classify(
    depths_m,
    stress_pa,
    strength: StrengthProfile,
    classes: RiskClasses | str = TERRANIMO,
) -> RiskAssessment:
    """Classify a stress field against the soil strength profile.

    Parameters
    ----------
    depths_m : array_like
        Depths (m), shape (n_depth,).
    stress_pa : array_like
        Stress (Pa, compression positive), shape (n_depth, ...), e.g. (n_depth, n_lateral); the
        vertical stress sigma_z is the usual choice.
    strength : StrengthProfile
        Precompression stress Pc per depth.
    classes : RiskClasses or str
        Ratio classes, or the name of one in `RISK_CLASSES` (default Terranimo 0.5 / 1.1).

    Returns
    -------
    RiskAssessment
        Worst cell (highest stress / Pc), its level, per-cell levels and a reason text such as
        "sigma 182 kPa at 0.35 m is 1.21 x Pc (150 kPa): high risk".

    Raises
    ------
    ValueError
        On NaN/inf or negative stress, shape mismatch, or an unknown class name.
    """
    return Classifier(depths_m, strength, classes)(stress_pa)


class Classifier:
    """`classify` on a fixed depth grid, with Pc and the classes looked up once.

    Parameters
    ----------
    depths_m : array_like
        Depths (m), shape (n_depth,).
    strength : StrengthProfile
        Precompression stress Pc per depth.
    classes : RiskClasses or str
        Ratio classes, or the name of one in `RISK_CLASSES`.
    """

    def __init__(self, depths_m, strength: StrengthProfile,
                 classes: RiskClasses | str = TERRANIMO) -> None:
        if isinstance(classes, str):
            if classes not in RISK_CLASSES:
                raise ValueError(
                    f"classes must be one of {sorted(RISK_CLASSES)}, got {classes!r}")
            classes = RISK_CLASSES[classes]
        self.classes = classes
        self.depths_m = _checked_depths(depths_m)
        self.pc_pa = strength.at(self.depths_m)

    def __call__(self, stress_pa) -> RiskAssessment:
        """Return the RiskAssessment of a stress field (Pa), shape (n_depth, ...)."""
        stress = np.asarray(stress_pa, dtype=float)
        if stress.ndim == 0 or stress.shape[0] != self.depths_m.size:
            _checked_stress(self.depths_m, stress)          # raises, naming the shapes
        ratios = stress / self.pc_pa.reshape((-1,) + (1,) * (stress.ndim - 1))
        flat = int(ratios.argmax())                          # the first NaN, if any
        worst_ratio = float(ratios.flat[flat])
        if not (worst_ratio < math.inf and ratios.min() >= 0.0):
            _checked_stress(self.depths_m, stress)          # raises: NaN, inf or < 0
        worst_index = _unravel(flat, ratios.shape)
        level = self.classes.level_of(worst_ratio)
        worst_stress = float(stress[worst_index])
        worst_pc = float(self.pc_pa[worst_index[0]])
        worst_depth = float(self.depths_m[worst_index[0]])
        reason = (
            f"sigma {worst_stress / 1e3:.0f} kPa at {worst_depth:.2f} m is {worst_ratio:.2f} x "
            f"Pc ({worst_pc / 1e3:.0f} kPa): {_LEVEL_TEXT[level]} ({self.classes.name})"
        )
        return RiskAssessment(
            level=level,
            worst_depth_m=worst_depth,
            worst_ratio=worst_ratio,
            worst_stress_pa=worst_stress,
            worst_pc_pa=worst_pc,
            worst_index=worst_index,
            ratios=ratios,
            reason=reason,
            classes=self.classes,
        )


def _unravel(flat: int, shape: tuple) -> tuple[int, ...]:
    """``np.unravel_index`` of one flat index, in Python ints."""
    index = []
    for size in shape[:0:-1]:
        flat, i = divmod(flat, size)
        index.append(i)
    return (flat, *index[::-1])


def stress_at_depth(depths_m, stress_pa, depth_m: float) -> float:
    """Return the largest stress (Pa) at ``depth_m`` (m), interpolated linearly in depth.

    ``depths_m`` must be increasing and bracket ``depth_m``; the maximum is taken over the
    trailing (e.g. lateral) axes of ``stress_pa`` (n_depth, ...).
    """
    depths, stress = _checked_profile(depths_m, stress_pa)
    if np.any(np.diff(depths) <= 0.0):
        raise ValueError(f"depths_m must be strictly increasing, got {depths_m!r}")
    if not depths[0] <= depth_m <= depths[-1]:
        raise ValueError(f"depth_m={depth_m!r} outside depths_m [{depths[0]}, {depths[-1]}]")
    column_max = stress.reshape(depths.size, -1).max(axis=1)
    return float(np.interp(depth_m, depths, column_max))


def exceeds_50_at_50(depths_m, stress_pa, limit_pa: float = 50e3, depth_m: float = 0.5) -> bool:
    """Check the wet-soil rule of thumb: vertical stress at 50 cm depth above 50 kPa.

    Parameters
    ----------
    depths_m : array_like
        Depths (m), increasing, bracketing ``depth_m``.
    stress_pa : array_like
        Vertical stress (Pa), shape (n_depth, ...).
    limit_pa : float
        Limit (Pa), default 50 kPa.
    depth_m : float
        Depth of the check (m), default 0.5 m.

    Returns
    -------
    bool
        True if the largest interpolated stress at ``depth_m`` exceeds ``limit_pa``.
    """
    return stress_at_depth(depths_m, stress_pa, depth_m) > limit_pa


def pc_class(pc_pa) -> np.ndarray:
    """Return the strength class name(s) of Pc (Pa): very low < 30 kPa ... extremely high >= 150."""
    names = np.array(["very low", "low", "medium", "high", "very high", "extremely high"])
    pc = np.asarray(pc_pa, dtype=float)
    if not np.all(np.isfinite(pc)) or np.any(pc <= 0):
        raise ValueError(f"pc_pa must be finite and > 0, got {pc_pa!r}")
    return names[np.searchsorted(np.array([30e3, 60e3, 90e3, 120e3, 150e3]), pc, side="right")]
