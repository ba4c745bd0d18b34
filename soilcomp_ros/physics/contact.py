"""Contact patches of tires and tracks, discretised on a square-cell lattice.

Three models, all returning a :class:`ContactPatch` whose cell loads sum to the vertical load,
and :func:`lifted_patch` for a gear off the ground:

* :func:`paper_contact`: seed 000 eq. 10/19 (departure angle), eq. 11-13 (super-ellipse) and
  eq. 20 (uniform contact pressure ``F cos(alpha) / ((theta1 + theta2) r b)``).
* :func:`keller_contact`: Keller (2005) stress distribution as used by SoilFlex and Terranimo
  (as transcribed in the compaction-models notes).
* :func:`track_contact`: a rectangular track patch carrying a normal-stress distribution along
  its length (from the tracks module, seed 002 eq. 4-8, seed 001 eq. 1-4).

Patch frame (docs/design.md): x forward, y left, origin at the patch centre. Cell centres sit at
integer multiples of the cell size, so every patch of one cell size embeds in any larger
:class:`CellLattice` of that size by an index offset (the stress kernel relies on it).
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass

import numpy as np

from soilcomp_ros.physics.checks import check_finite, check_positive
from soilcomp_ros.physics.sinkage import BekkerParameters, bekker_sinkage
from soilcomp_ros.physics.tires import TireSize
from soilcomp_ros.physics.tracks import eccentric_loads

DEFAULT_CELL_M = 0.01
"""Default cell side, m."""

KELLER_ALPHA_RANGE = (1.0, 16.0)
"""Range of Keller's along-length exponent alpha."""

KELLER_PRESSURE_RATIO_RANGE = (0.5, 2.0)
"""p / p_rec over which Keller's (2005) fit is used as it is (assumed, see keller_contact)."""

_Y_SUBSAMPLES = 4


@dataclass(frozen=True)
class CellLattice:
    """Square cells of side ``cell_m`` centred at ``(i cell_m, j cell_m)``.

    Attributes
    ----------
    cell_m : float
        Cell side, m.
    half_nx, half_ny : int
        Cells run over ``|i| <= half_nx`` (x, forward) and ``|j| <= half_ny`` (y, left).
    """

    cell_m: float
    half_nx: int
    half_ny: int

    @classmethod
    def covering(cls, length_m: float, width_m: float,
                 cell_m: float = DEFAULT_CELL_M) -> CellLattice:
        """Return the smallest lattice covering a centred ``length_m x width_m`` rectangle (m)."""
        for name, value in (("length_m", length_m), ("width_m", width_m), ("cell_m", cell_m)):
            check_positive(name, value)
        return cls(cell_m, _half_count(length_m, cell_m), _half_count(width_m, cell_m))

    @property
    def shape(self) -> tuple[int, int]:
        """Cell counts (n_x, n_y)."""
        return 2 * self.half_nx + 1, 2 * self.half_ny + 1

    @property
    def x_m(self) -> np.ndarray:
        """Cell-centre x coordinates, m, shape (n_x,)."""
        return np.arange(-self.half_nx, self.half_nx + 1) * self.cell_m

    @property
    def y_m(self) -> np.ndarray:
        """Cell-centre y coordinates, m, shape (n_y,)."""
        return np.arange(-self.half_ny, self.half_ny + 1) * self.cell_m

    def contains(self, other: CellLattice) -> bool:
        """Return True if ``other`` has the same cell size and fits inside this lattice."""
        return (math.isclose(other.cell_m, self.cell_m, rel_tol=1e-12)
                and other.half_nx <= self.half_nx and other.half_ny <= self.half_ny)


@dataclass(frozen=True, eq=False)
class ContactPatch:
    """A contact patch and its discretised vertical load.

    Attributes
    ----------
    area_m2 : float
        Contact area of the model, m^2.
    length_m, width_m : float
        Extent along x (travel) and y, m.
    mean_stress_pa : float
        Vertical load over ``area_m2``, Pa.
    peak_stress_pa : float
        Largest cell stress (cell load over cell area), Pa, and never below the mean: a
        cell averages the stress over its area, so a patch shorter than a cell, or the
        uniform pressure of the paper model on cells it covers in part, would show less.
    sinkage_m : float
        Bekker sinkage at the mean stress, m (NaN when no soil constants were given).
    model : str
        ``"paper"``, ``"keller"``, ``"track"`` or ``"lifted"`` (:func:`lifted_patch`).
    lattice : CellLattice
        Cell lattice of ``cell_load_n``.
    cell_load_n : ndarray
        Vertical load per cell, N, shape ``lattice.shape`` (x, y); zero outside the patch.
    extrapolated : str
        Empty inside the range the contact model was fitted over; otherwise why and how it
        was left, e.g. ``"p/p_rec 3.1 above Keller's fitted range 0.5-2: held at 2"``.
    """

    area_m2: float
    length_m: float
    width_m: float
    mean_stress_pa: float
    peak_stress_pa: float
    sinkage_m: float
    model: str
    lattice: CellLattice
    cell_load_n: np.ndarray
    extrapolated: str = ""

    @property
    def cell_x_m(self) -> np.ndarray:
        """Cell-centre x (forward), m, shape of ``cell_load_n``."""
        return np.broadcast_to(self.lattice.x_m[:, None], self.lattice.shape)

    @property
    def cell_y_m(self) -> np.ndarray:
        """Cell-centre y (left), m, shape of ``cell_load_n``."""
        return np.broadcast_to(self.lattice.y_m[None, :], self.lattice.shape)

    @property
    def load_n(self) -> float:
        """Total vertical load, N."""
        return float(self.cell_load_n.sum())

    @property
    def centroid_x_m(self) -> float:
        """Position of the load resultant along the patch, m (+ forward); 0 without load."""
        load = self.load_n
        return float(self.cell_load_n.sum(axis=1) @ self.lattice.x_m / load) if load else 0.0

    @property
    def centroid_y_m(self) -> float:
        """Lateral position of the load resultant, m (+ left); 0 without load."""
        load = self.load_n
        return float(self.cell_load_n.sum(axis=0) @ self.lattice.y_m / load) if load else 0.0


def lifted_patch(cell_m: float = DEFAULT_CELL_M) -> ContactPatch:
    """Return the patch of a gear lifted off the ground: no load and no contact.

    ``model == "lifted"``; area, length, width, mean and peak stress and sinkage are 0; the
    lattice is one cell of side ``cell_m`` (m) at the gear centre, carrying 0 N. It embeds in
    every lattice of that cell size, so a stress kernel sums it like any patch (to zero).
    """
    check_positive("cell_m", cell_m)
    return ContactPatch(0.0, 0.0, 0.0, 0.0, 0.0, 0.0, "lifted", CellLattice(cell_m, 0, 0),
                        np.zeros((1, 1)))


def _half_count(extent_m: float, cell_m: float) -> int:
    """Half count m of cells at k cell_m, |k| <= m, whose span covers ``extent_m``."""
    return max(0, math.ceil(extent_m / (2.0 * cell_m) - 0.5 - 1e-9))


def _lattice_for(length_m: float, width_m: float, cells: float | CellLattice) -> CellLattice:
    """Return ``cells`` if it is a lattice (checked to fit the patch), else a new lattice."""
    if not isinstance(cells, CellLattice):
        return CellLattice.covering(length_m, width_m, cells)
    needed = CellLattice.covering(length_m, width_m, cells.cell_m)
    if not cells.contains(needed):
        raise ValueError(f"a {length_m:.3f} m x {width_m:.3f} m patch does not fit the lattice "
                         f"{cells} (needs half counts {needed.half_nx}, {needed.half_ny})")
    return cells


@functools.lru_cache(maxsize=64)
def _centres(lattice: CellLattice) -> tuple[np.ndarray, np.ndarray]:
    """``lattice.x_m`` and ``lattice.y_m``, computed once per lattice (read-only)."""
    x, y = lattice.x_m, lattice.y_m
    x.flags.writeable = y.flags.writeable = False
    return x, y


@functools.lru_cache(maxsize=64)
def _quadrant(lattice: CellLattice) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Cell positions on the lattice quadrant x >= 0, y >= 0, computed once per lattice.

    Returns the cell centres x and rear cell edges x - h/2 as columns (n, 1), and a stack
    (1 + ``_Y_SUBSAMPLES``, m) of |y| rows: the cell centres, then ``_Y_SUBSAMPLES`` positions
    spread evenly across each cell. Read-only.
    """
    h = lattice.cell_m
    x, y = _centres(lattice)
    x, y = x[lattice.half_nx:, None], y[lattice.half_ny:]
    rear = x - h / 2.0
    offsets = h * ((np.arange(_Y_SUBSAMPLES) + 0.5) / _Y_SUBSAMPLES - 0.5)
    abs_y = np.abs(np.vstack([y, y + offsets[:, None]]))
    x.flags.writeable = rear.flags.writeable = abs_y.flags.writeable = False
    return x, rear, abs_y


def superellipse_area(half_length_m: float, half_width_m: float, n: float) -> float:
    """Area of the super-ellipse ``|x/a|^n + |y/c|^n <= 1``, seed 000 eq. 12-13 in closed form.

    ``A = 4 a c Gamma(1 + 1/n)^2 / Gamma(1 + 2/n)`` (pi a c for n = 2, 4 a c as n -> inf).

    Parameters
    ----------
    half_length_m, half_width_m : float
        Half axes a (along x) and c (along y), m.
    n : float
        Super-ellipse exponent (> 0).

    Returns
    -------
    float
        Area, m^2.
    """
    return 4.0 * half_length_m * half_width_m * math.gamma(1.0 + 1.0 / n) ** 2 / \
        math.gamma(1.0 + 2.0 / n)


def _half_length_at(abs_y_m: np.ndarray, half_length_m: float, half_width_m: float,
                    n: float) -> np.ndarray:
    """Super-ellipse half-length l(y) = a (1 - |y/c|^n)^(1/n) at |y|, zero beyond |y| >= c."""
    ratio = np.minimum(abs_y_m / half_width_m, 1.0)
    return half_length_m * (1.0 - ratio**n) ** (1.0 / n)


@functools.lru_cache(maxsize=64)
def _unit_half_length(lattice: CellLattice, half_width_m: float, n: float) -> np.ndarray:
    """:func:`_half_length_at` for a = 1 on the |y| rows of :func:`_quadrant`, read-only.

    Cached: l(y) is a times it, and a tire keeps its width and super-ellipse exponent.
    """
    profile = _half_length_at(_quadrant(lattice)[2], 1.0, half_width_m, n)
    profile.flags.writeable = False
    return profile


def _lateral_tilt(column_n: np.ndarray, y_m: np.ndarray, shift_m: float) -> np.ndarray:
    """Return the tilt exp(k y) that moves the centroid of ``column_n`` by ``shift_m``.

    The tilt is up to a constant factor; ``y_m`` ascends. k is found by a safeguarded Newton
    iteration on the column loads (the centroid is monotone in k, its derivative the variance
    of y), from the moments of the tilted loads about the target centroid: the first over the
    zeroth is the centroid error.
    """
    loaded = column_n > 0.0
    y_loaded, weight = y_m[loaded], column_n[loaded]
    if not y_loaded.size:
        raise ValueError("no loaded column to shift")
    load = weight.sum()
    centroid = weight @ y_loaded / load
    target = centroid + shift_m
    if not y_loaded[0] < target < y_loaded[-1]:
        raise ValueError(f"lateral_shift_m {shift_m!r} moves the load resultant outside the "
                         f"loaded width ({y_loaded[0]:.3f} m to {y_loaded[-1]:.3f} m)")
    offset = y_loaded - target
    moments = np.array([weight, weight * offset, weight * offset**2])
    from_top, from_bottom = y_loaded - y_loaded[-1], y_loaded - y_loaded[0]
    tolerance = 1e-9 * (y_loaded[-1] - y_loaded[0])
    # the first Newton step in closed form: at k = 0 the error is -shift_m and the derivative
    # the variance of the untilted loads; the loop below safeguards the steps after it
    k, low, high = 0.0, -math.inf, math.inf
    if abs(shift_m) > tolerance:
        low, high = (0.0, high) if shift_m > 0.0 else (low, 0.0)
        variance = float(weight @ (y_loaded - centroid) ** 2) / load
        if variance > 0.0:
            k = shift_m / variance
    for _ in range(100):
        # k (y - y_edge) <= 0, y_edge the loaded edge where k y is largest: no overflow
        exponent = k * (from_top if k >= 0.0 else from_bottom)
        total, first, second = np.dot(moments, np.exp(exponent)).tolist()
        error = first / total
        if abs(error) <= tolerance:
            break
        low, high = (low, k) if error > 0.0 else (k, high)
        variance = second / total - error**2  # <= 0 only if one column takes all: bisect
        k_next = k - error / variance if variance > 0.0 else math.nan
        k = k_next if low < k_next < high else 0.5 * (low + high)
    exponent = k * y_m
    return np.exp(exponent - exponent[-1 if k >= 0.0 else 0])  # k y is largest at an end


def _column_scale(column_n: np.ndarray, lattice: CellLattice, load_n: float,
                  lateral_shift_m: float) -> float | np.ndarray:
    """Scale per lattice column that brings weights with column sums ``column_n`` to ``load_n``.

    A lateral shift tilts the loads by exp(k y) across the width so that their centroid
    moves by ``lateral_shift_m`` (:func:`_lateral_tilt`); total load is kept. Without a shift
    the scale is one number.
    """
    check_finite("lateral_shift_m", lateral_shift_m)
    if lateral_shift_m == 0.0:
        return load_n / column_n.sum()
    tilt = _lateral_tilt(column_n, _centres(lattice)[1], lateral_shift_m)
    return tilt * (load_n / (column_n @ tilt))


def _column_sums(weight: np.ndarray) -> np.ndarray:
    """``weight.sum(axis=0)``, as a product (faster on small arrays)."""
    return np.ones(len(weight)) @ weight


def _patch(model: str, load_n: float, area_m2: float, length_m: float, width_m: float,
           lattice: CellLattice, cell_load_n: np.ndarray, soil: BekkerParameters | None,
           sinkage_width_m: float, extrapolated: str = "") -> ContactPatch:
    """Fill a ContactPatch with its mean and peak stress and Bekker sinkage."""
    mean = load_n / area_m2
    sinkage = math.nan if soil is None else _bekker_sinkage(mean, sinkage_width_m, soil)
    peak = max(float(cell_load_n.max() / lattice.cell_m**2), mean)
    return ContactPatch(area_m2, length_m, width_m, mean, peak, sinkage, model, lattice,
                        cell_load_n, extrapolated)


def _bekker_sinkage(pressure_pa: float, width_m: float, soil: BekkerParameters) -> float:
    """Sinkage ``(sigma / (kc / b + kphi))^(1/n)`` of one pressure, seed 004 eq. 3 inverted.

    sinkage.bekker_sinkage in scalar arithmetic for valid arguments; anything else goes to it
    (which checks and reports).
    """
    if isinstance(soil, BekkerParameters) and 0.0 <= pressure_pa < math.inf \
            and 0.0 < width_m < math.inf:
        return float((pressure_pa / (soil.kc / width_m + soil.kphi)) ** (1.0 / soil.n))
    return float(bekker_sinkage(pressure_pa, width_m, soil))


def _superellipse_quadrant(lattice: CellLattice, half_length_m: float, half_width_m: float,
                           n: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Return (x, l(y), covered fraction) on the lattice quadrant x >= 0, y >= 0.

    The fraction of each cell inside the super-ellipse is exact along x and averaged over
    ``_Y_SUBSAMPLES`` positions across the cell in y (the boundary is steep at y = +-c). Along
    x, a cell [x - h/2, x + h/2] off the centre holds ``l - (x - h/2)`` of the patch, clipped
    to [0, h]; the centre cell holds ``2 min(l, h/2)``.
    """
    h = lattice.cell_m
    x, rear, _ = _quadrant(lattice)
    half_length = half_length_m * _unit_half_length(lattice, half_width_m, n)
    sub_half = half_length[1:, None, :]
    inside = sub_half - rear
    np.minimum(np.maximum(inside, 0.0, out=inside), h, out=inside)  # clip, cheaper when small
    np.minimum(2.0 * sub_half[:, 0, :], h, out=inside[:, 0, :])
    cover = inside.sum(axis=0) / (_Y_SUBSAMPLES * h)
    if not cover[0, 0] > 0.0:  # the centre cell is covered most
        raise ValueError(f"the patch ({2 * half_length_m:.4f} m x {2 * half_width_m:.4f} m) "
                         f"is smaller than one cell of {lattice.cell_m} m")
    return x, half_length[0], cover


def _mirror_quadrant(quadrant: np.ndarray) -> np.ndarray:
    """Full lattice array from its x >= 0, y >= 0 quadrant, symmetric in x and y."""
    half = np.concatenate([quadrant[:0:-1], quadrant], axis=0)
    return np.concatenate([half[:, :0:-1], half], axis=1)


def keller_superellipse_n(tire: TireSize) -> float:
    """Keller (2005) super-ellipse exponent ``n = 2.1 (b D)^2 + 2`` (b, D in m)."""
    return 2.1 * (tire.width_m * tire.diameter_m) ** 2 + 2.0


def _departure_angle(theta_m: float, inflation_pa: float, carcass_stiffness_pa: float,
                     cone_index_pa: float, departure_exponent: float) -> float:
    """Seed 000 eq. 10/19 in the paper's units (kPa); the bracket is clipped to [0, 1]."""
    denominator_kpa = 0.7 * cone_index_pa / 1e3 - 0.6
    if denominator_kpa <= 0.0:
        raise ValueError(f"cone_index_pa {cone_index_pa!r} gives 0.7 CI - 0.6 <= 0 (kPa) "
                         "in seed 000 eq. 10")
    ratio = (inflation_pa + carcass_stiffness_pa) / 1e3 / denominator_kpa
    return theta_m / 2.0 * (1.0 - min(max(ratio, 0.0), 1.0)) ** departure_exponent


def paper_contact(vertical_load_n: float, tire: TireSize, inflation_pa: float,
                  soil: BekkerParameters, *, cone_index_pa: float,
                  carcass_stiffness_pa: float = 0.0, departure_exponent: float = 1.0,
                  hard_road_angle_rad: float | None = None,
                  superellipse_n: float | None = None, lateral_shift_m: float = 0.0,
                  cells: float | CellLattice = DEFAULT_CELL_M) -> ContactPatch:
    """Contact patch of seed 000 (eq. 10/19, 11-13, 20) with a uniform contact pressure.

    * Departure angle (eq. 10/19): ``theta2 = theta_m / 2 [1 - (p_i + p_c) / (0.7 CI - 0.6)]^
      lambda`` in kPa as printed (the bracket is clipped to [0, 1]).
    * Approach angle: the paper only states vertical equilibrium; here theta1 closes it with
      the soil: the pressure of eq. 20 sinks the tire by the Bekker sinkage z (seed 004 eq. 3,
      b = tire width), and the tire circle, flattened over theta_m as on a hard road, meets
      the soil surface at ``cos(theta1) = cos(theta_m / 2) - z / r`` (theta1 = theta_m / 2
      without sinkage). Solved by a bracketed scalar root search.
    * Pressure (eq. 20): ``p = F cos(alpha) / ((theta1 + theta2) r b)``.
    * Shape (eq. 11-13): a super-ellipse of half-width b / 2 whose area equals the eq. 20
      surface ``(theta1 + theta2) r b``; the load is spread uniformly over its cells.

    Light loads need no extension: the area shrinks with the load (the sinkage closes
    theta1), and since ``theta1 >= theta_m / 2 >= l / (2 r)`` with the default hard-road
    length l, the uniform pressure is bounded, ``mean_stress_pa <= 2 (p_i + p_c)``; without
    a lateral shift it is the peak too, to the discretisation of the cells (0.1 %).

    Parameters
    ----------
    vertical_load_n : float
        Vertical load ``F cos(alpha)``, N (> 0).
    tire : TireSize
        Tire geometry (width b, radius r).
    inflation_pa : float
        Inflation pressure p_i, Pa (> 0).
    soil : BekkerParameters
        Bekker constants for the sinkage (``soil.Soil`` works too).
    cone_index_pa : float
        Soil cone index CI, Pa (eq. 10).
    carcass_stiffness_pa : float
        Tire sidewall (carcass) stiffness p_c expressed as a pressure, Pa (>= 0; the paper
        states N/mm and adds it to p_i; it prints no value).
    departure_exponent : float
        Test constant lambda of eq. 10 (> 0; the paper prints no value).
    hard_road_angle_rad : float, optional
        Centre angle theta_m of the contact length on a hard road, rad. Default: from the
        hard-road contact length ``F / ((p_i + p_c) b)`` (load over inflation plus carcass
        pressure), ``theta_m = 2 asin(l / (2 r))``.
    superellipse_n : float, optional
        Super-ellipse exponent n (eq. 11); default Keller's ``2.1 (b D)^2 + 2`` (the paper gives
        none).
    lateral_shift_m : float
        Shift of the load resultant across the tire, m (+ left); see :func:`keller_contact`.
    cells : float or CellLattice
        Cell side in m, or the lattice to place the patch on.

    Returns
    -------
    ContactPatch
        ``mean_stress_pa`` is the eq. 20 pressure; ``model == "paper"``.

    Raises
    ------
    ValueError
        On invalid inputs, or if the tire would sink to its axle.
    """
    for name, value in (("vertical_load_n", vertical_load_n), ("inflation_pa", inflation_pa),
                        ("cone_index_pa", cone_index_pa),
                        ("departure_exponent", departure_exponent)):
        check_positive(name, value)
    if not (math.isfinite(carcass_stiffness_pa) and carcass_stiffness_pa >= 0.0):
        raise ValueError(f"carcass_stiffness_pa must be finite and >= 0, "
                         f"got {carcass_stiffness_pa!r}")
    radius, width = tire.radius_m, tire.width_m
    if hard_road_angle_rad is None:
        hard_length = vertical_load_n / ((inflation_pa + carcass_stiffness_pa) * width)
        if hard_length >= 2.0 * radius:
            raise ValueError(f"inflation_pa {inflation_pa!r} is too low for vertical_load_n "
                             f"{vertical_load_n!r}: hard-road contact longer than the tire")
        hard_road_angle_rad = 2.0 * math.asin(hard_length / (2.0 * radius))
    if not (math.isfinite(hard_road_angle_rad) and 0.0 < hard_road_angle_rad < math.pi):
        raise ValueError(f"hard_road_angle_rad must be in (0, pi), got {hard_road_angle_rad!r}")
    theta2 = _departure_angle(hard_road_angle_rad, inflation_pa, carcass_stiffness_pa,
                              cone_index_pa, departure_exponent)
    cos_half = math.cos(hard_road_angle_rad / 2.0)

    def sinkage(theta1: float) -> float:
        pressure = vertical_load_n / ((theta1 + theta2) * radius * width)
        return _bekker_sinkage(pressure, width, soil)

    def equilibrium(theta1: float) -> float:
        return cos_half - sinkage(theta1) / radius - math.cos(theta1)

    if equilibrium(math.pi / 2.0) <= 0.0:
        raise ValueError(f"vertical_load_n {vertical_load_n!r} sinks the tire to its axle")
    from scipy.optimize import brentq  # 0.7 s to import: only where a root is sought

    theta1 = brentq(equilibrium, hard_road_angle_rad / 2.0, math.pi / 2.0, xtol=1e-10)
    area = (theta1 + theta2) * radius * width
    n = keller_superellipse_n(tire) if superellipse_n is None else superellipse_n
    check_positive("superellipse_n", n)
    half_length = area / superellipse_area(1.0, width / 2.0, n)
    lattice = _lattice_for(2.0 * half_length, width, cells)
    _, _, cover = _superellipse_quadrant(lattice, half_length, width / 2.0, n)
    weight = _mirror_quadrant(cover)
    cell_load = weight * _column_scale(_column_sums(weight), lattice, vertical_load_n,
                                       lateral_shift_m)
    return _patch("paper", vertical_load_n, area, 2.0 * half_length, width, lattice, cell_load,
                  soil, width)


def keller_contact(load_n: float, tire: TireSize, inflation_pa: float,
                   recommended_inflation_pa: float, *, soil: BekkerParameters | None = None,
                   lateral_shift_m: float = 0.0,
                   cells: float | CellLattice = DEFAULT_CELL_M) -> ContactPatch:
    """Keller (2005) contact-stress distribution on a cell lattice (SoilFlex, Terranimo).

    In Keller's units (kPa, kN, m), with ``q = ln(p / p_rec)``:
    peak ``sigma_max = 34.4 + 1.13 p + 0.72 F - 33.4 q``; length ``L = 0.47 + 0.11 D^2 - 0.16 q``;
    super-ellipse exponent ``n = 2.1 (b D)^2 + 2`` with half-length at y
    ``l(y) = L/2 (1 - |2y/b|^n)^(1/n)``. Across the width the stress follows
    ``u exp(-delta u)``, ``u = b/2 - |y|``, ``delta = 9.3 - 7.3 b``, scaled to peak 1; along the
    length ``1 - (|x| / l(y))^alpha``. The integral of the latter over the length is
    ``2 l(y) alpha / (alpha + 1)``, so alpha follows in closed form from
    ``F = sigma_max sum_y g(y) 2 l(y) dy alpha / (alpha + 1)``; it is clipped to [1, 16] and the
    cell loads are then scaled to sum to F exactly (the peak then departs from sigma_max).

    Outside the fitted range. The notes this follows (Keller 2005 as transcribed in
    compaction-models.md) state alpha's range [1, 16] but no range of p / p_rec; assumed here
    is ``KELLER_PRESSURE_RATIO_RANGE`` 0.5-2, a halving to a doubling of the recommended
    pressure. Beyond it the fit fails: L and sigma_max fall linearly in ln(p / p_rec) and
    reach zero (a lightly loaded wheel whose p_rec follows its load, p / p_rec = 83 at 0.9 kN
    on a 420/90R30 at 1.6 bar, got a 1.6 cm patch). There the ratio is held at the edge in
    both terms (q = ln 0.5 or ln 2; p and F enter sigma_max as they are) and the patch says
    so in ``extrapolated``. The load has no range of its own: it enters sigma_max linearly
    (positive for every F >= 0) and fixes alpha. So a light wheel keeps the held patch
    (``L >= 0.47 + 0.11 D^2 - 0.16 ln 2 > 0.35 m``, many cells long) and its stress falls
    with its load (alpha held at 1, loads scaled to F).

    Peak bound (no lateral shift): with sigma_max* the Keller peak at the held ratio,
    ``peak_stress_pa <= sigma_max*`` (to the lattice's discretisation, about 1 %) while
    F <= (16/17) sigma_max* I, I the row integral above (alpha <= 16); a heavier load
    raises it to ``(17/16) F / I``. Below sigma_max* whenever alpha is held at 1. A
    lateral shift raises the peak on the loaded side by the tilt.

    A lateral shift tilts the distribution by ``exp(k y)`` across the width, k chosen so the
    load resultant moves by ``lateral_shift_m`` (seed 000 section 4.3.3: inner and outer
    stresses change in opposite directions under lateral acceleration).

    Parameters
    ----------
    load_n : float
        Vertical wheel load F, N (> 0).
    tire : TireSize
        Tire geometry (width b, diameter D).
    inflation_pa : float
        Inflation pressure p, Pa (> 0).
    recommended_inflation_pa : float
        Recommended inflation pressure for the load p_rec, Pa (> 0), see
        ``tires.recommended_inflation_pa``.
    soil : BekkerParameters, optional
        Bekker constants for ``sinkage_m`` (NaN without).
    lateral_shift_m : float
        Shift of the load resultant across the tire, m (+ left).
    cells : float or CellLattice
        Cell side in m, or the lattice to place the patch on.

    Returns
    -------
    ContactPatch
        ``model == "keller"``; ``area_m2`` is the exact super-ellipse area; ``extrapolated``
        e.g. ``"p/p_rec 83.2 above Keller's fitted range 0.5-2: held at 2"``.

    Raises
    ------
    ValueError
        On invalid inputs.
    """
    for name, value in (("load_n", load_n), ("inflation_pa", inflation_pa),
                        ("recommended_inflation_pa", recommended_inflation_pa)):
        check_positive(name, value)
    p_kpa, load_kn = inflation_pa / 1e3, load_n / 1e3
    ratio, extrapolated = _held_pressure_ratio(inflation_pa / recommended_inflation_pa)
    log_ratio = math.log(ratio)
    width, diameter = tire.width_m, tire.diameter_m
    sigma_max = (34.4 + 1.13 * p_kpa + 0.72 * load_kn - 33.4 * log_ratio) * 1e3
    length = 0.47 + 0.11 * diameter**2 - 0.16 * log_ratio
    n = keller_superellipse_n(tire)
    half_width = width / 2.0
    lattice = _lattice_for(length, width, cells)
    x, half_length, cover = _superellipse_quadrant(lattice, length / 2.0, half_width, n)
    across = _keller_across_width(lattice, half_width)
    # sum over the full width of the row integrals g(y) 2 l(y) dy, from the y >= 0 half
    row = float(across @ half_length)
    column_integral = (2.0 * row - across[0] * half_length[0]) * 2.0 * lattice.cell_m
    fraction = min(load_n / (sigma_max * column_integral), 1.0 - 1e-12)
    alpha = min(max(fraction / (1.0 - fraction), KELLER_ALPHA_RANGE[0]), KELLER_ALPHA_RANGE[1])
    ratio = np.minimum(x / np.maximum(half_length, lattice.cell_m * 1e-9), 1.0)
    weight = _mirror_quadrant(across * (1.0 - ratio**alpha) * cover)
    area = superellipse_area(length / 2.0, half_width, n)
    cell_load = weight * _column_scale(_column_sums(weight), lattice, load_n, lateral_shift_m)
    return _patch("keller", load_n, area, length, width, lattice, cell_load, soil,
                  min(width, length), extrapolated)


def _held_pressure_ratio(ratio: float) -> tuple[float, str]:
    """Return p / p_rec held to ``KELLER_PRESSURE_RATIO_RANGE`` and why (empty if inside)."""
    low, high = KELLER_PRESSURE_RATIO_RANGE
    held = min(max(ratio, low), high)
    if held == ratio:
        return ratio, ""
    side = "above" if ratio > high else "below"
    return held, (f"p/p_rec {ratio:.3g} {side} Keller's fitted range {low:g}-{high:g}: "
                  f"held at {held:g}")


@functools.lru_cache(maxsize=64)
def _keller_across_width(lattice: CellLattice, half_width_m: float) -> np.ndarray:
    """Keller's across-width factor u exp(-delta u), u = b/2 - |y|, scaled to peak 1.

    On the cell centres y >= 0 of the lattice; cached per tire and lattice (read-only).
    """
    delta = 9.3 - 7.3 * 2.0 * half_width_m
    u = np.maximum(half_width_m - _quadrant(lattice)[2][0], 0.0)
    u_peak = half_width_m if delta <= 0.0 else min(1.0 / delta, half_width_m)
    across = u * np.exp(-delta * u) / (u_peak * math.exp(-delta * u_peak))
    across.flags.writeable = False
    return across


def track_contact(x_m, normal_stress_pa, width_m: float, *,
                  soil: BekkerParameters | None = None, lateral_shift_m: float = 0.0,
                  longitudinal_shift_m: float | None = None,
                  cells: float | CellLattice = DEFAULT_CELL_M) -> ContactPatch:
    """Rectangular track patch carrying a normal-stress distribution along its length.

    The stress (e.g. seed 002 eq. 4-8 or seed 001 eq. 1-4 from the tracks module) is
    interpolated linearly at the cell centres and taken uniform across the width; edge cells
    carry their covered fraction. The cell loads are scaled to ``width * trapz(stress, x)``.
    With ``longitudinal_shift_m``, the cells' loads along x are then weighted by the linear
    no-tension factor of ``tracks.eccentric_loads`` that puts the resultant of the cell loads
    exactly there (a centred base law, e.g. seed 001 eq. 2 or 3 with d = 0, takes the
    eccentricity d of the load split).

    Parameters
    ----------
    x_m : array_like
        Positions along the track, m, strictly increasing (at least 2); the patch centre is
        their midpoint.
    normal_stress_pa : array_like
        Normal stress at ``x_m``, Pa (>= 0, not all zero).
    width_m : float
        Track (shoe) width, m (> 0).
    soil : BekkerParameters, optional
        Bekker constants for ``sinkage_m`` at the mean stress (NaN without).
    lateral_shift_m : float
        Shift of the load resultant across the track, m (+ left).
    longitudinal_shift_m : float, optional
        Position of the load resultant along the track, m (+ forward) from the patch centre;
        None keeps that of the stress given.
    cells : float or CellLattice
        Cell side in m, or the lattice to place the patch on.

    Returns
    -------
    ContactPatch
        ``model == "track"``.

    Raises
    ------
    ValueError
        On invalid inputs, or a longitudinal shift outside the loaded cells.
    """
    x = np.asarray(x_m, dtype=float)
    stress = np.asarray(normal_stress_pa, dtype=float)
    if x.ndim != 1 or x.size < 2 or stress.shape != x.shape:
        raise ValueError(f"x_m and normal_stress_pa must be 1-D of equal length >= 2, got "
                         f"shapes {x.shape} and {stress.shape}")
    # finite ends and steps > 0 (not NaN) make all positions finite
    if not (math.isfinite(x[0]) and math.isfinite(x[-1]) and (x[1:] > x[:-1]).all()):
        raise ValueError(f"x_m must be finite and strictly increasing, got {x_m!r}")
    if not (stress.min() >= 0.0 and 0.0 < stress.max() < math.inf):
        raise ValueError(f"normal_stress_pa must be finite, >= 0 and not all zero, "
                         f"got {normal_stress_pa!r}")
    check_positive("width_m", width_m)
    length = float(x[-1] - x[0])
    lattice = _lattice_for(length, width_m, cells)
    centre = 0.5 * (x[0] + x[-1])
    cover_x, cover_y = _rectangle_cover(lattice, length / 2.0, width_m / 2.0)
    along = np.interp(_centres(lattice)[0] + centre, x, stress) * cover_x
    if longitudinal_shift_m is not None:
        along = eccentric_loads(along, _centres(lattice)[0], longitudinal_shift_m)
    load = width_m * float((x[1:] - x[:-1]) @ (stress[1:] + stress[:-1])) / 2.0  # trapezoidal
    # cell weights along[i] cover_y[j]: their column sums are cover_y times along.sum()
    across = cover_y * _column_scale(along.sum() * cover_y, lattice, load, lateral_shift_m)
    return _patch("track", load, length * width_m, length, width_m, lattice,
                  along[:, None] * across[None, :], soil, width_m)


@functools.lru_cache(maxsize=64)
def _rectangle_cover(lattice: CellLattice, half_length_m: float,
                     half_width_m: float) -> tuple[np.ndarray, np.ndarray]:
    """Fractions of the lattice's cells along x and across y inside a centred rectangle.

    Cached (read-only): a track's patch keeps its size from sample to sample.
    """
    x, y = _centres(lattice)
    cover_x = _covered_fraction(x, half_length_m, lattice.cell_m)
    cover_y = _covered_fraction(y, half_width_m, lattice.cell_m)
    cover_x.flags.writeable = cover_y.flags.writeable = False
    return cover_x, cover_y


def _covered_fraction(centres_m: np.ndarray, half_extent_m, cell_m: float) -> np.ndarray:
    """Fraction of each cell [c - h/2, c + h/2] inside [-half, half]."""
    low = np.maximum(centres_m - cell_m / 2.0, -half_extent_m)
    high = np.minimum(centres_m + cell_m / 2.0, half_extent_m)
    return np.maximum(high - low, 0.0) / cell_m
