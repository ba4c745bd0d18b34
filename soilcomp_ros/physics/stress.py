"""Stress in the soil below contact patches: Frohlich/Sohne point-load summation.

Each contact cell carries a vertical point load P (seed 000 eq. 14 and 21). With R the
distance from the cell to the point, ``cos(theta) = z / R`` and concentration factor v:

* radial stress ``sigma_R = v P cos^(v-2)(theta) / (2 pi R^2)``;
* vertical stress ``sigma_z = sigma_R cos^2(theta) = v P z^v / (2 pi R^(v+2))`` (eq. 21);
* mean normal stress ``p = (sigma_x + sigma_y + sigma_z) / 3 = sigma_R / 3`` (the radial stress
  is the only non-zero principal stress, so the trace equals sigma_R).

v = 3 is Boussinesq; seed 000 Table 1 uses v = 2. At the surface (z = 0) the point-load sum is
singular, so there both stresses are the contact stress itself (bilinear interpolation of the
cell stresses); the Frohlich limit of the mean normal stress would be ``q v / (3 (v - 2))``,
unbounded for v <= 2. Depths between 0 and about two cell sides are dominated by the
discretisation.

The fast path is :class:`InfluenceKernel`: for a fixed cell lattice and a fixed set of points,
``stresses = K @ cell_loads`` is a matrix-vector product or two per sample.
"""

from __future__ import annotations

import functools
import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from soilcomp_ros.physics.contact import CellLattice, ContactPatch

CONCENTRATION_RANGE = (1.0, 10.0)
"""Accepted concentration factors: 1 < v <= 10."""

_BUILD_ELEMENTS = 1 << 20


def _check_concentration(v: float) -> float:
    low, high = CONCENTRATION_RANGE
    if not (isinstance(v, (int, float, np.floating)) and math.isfinite(v) and low < v <= high):
        raise ValueError(f"concentration_factor must be in ({low}, {high}], got {v!r}")
    return float(v)


def _as_grid(name: str, values, minimum: float | None = None) -> np.ndarray:
    array = np.atleast_1d(np.asarray(values, dtype=float))
    if array.ndim != 1 or array.size == 0 or not np.all(np.isfinite(array)):
        raise ValueError(f"{name} must be a non-empty 1-D array of finite numbers, got {values!r}")
    if minimum is not None and np.any(array < minimum):
        raise ValueError(f"{name} must be >= {minimum}, got {values!r}")
    return array


def circular_axis_stress(q_pa: float, radius_m: float, z_m, concentration_factor: float):
    """Vertical stress on the axis of a uniform circular load, seed 000 eq. 15.

    ``sigma_z = q [1 - (z / sqrt(R^2 + z^2))^v]``.

    Parameters
    ----------
    q_pa : float
        Uniform contact stress sigma_0, Pa (>= 0).
    radius_m : float
        Radius R of the loaded circle, m (> 0).
    z_m : float or array_like
        Depth, m (>= 0).
    concentration_factor : float
        Frohlich concentration factor v, in (1, 10].

    Returns
    -------
    float or ndarray
        Vertical stress, Pa.
    """
    v = _check_concentration(concentration_factor)
    if not (math.isfinite(q_pa) and q_pa >= 0.0):
        raise ValueError(f"q_pa must be finite and >= 0, got {q_pa!r}")
    if not (math.isfinite(radius_m) and radius_m > 0.0):
        raise ValueError(f"radius_m must be finite and > 0, got {radius_m!r}")
    z = np.asarray(z_m, dtype=float)
    if not np.all(np.isfinite(z) & (z >= 0.0)):
        raise ValueError(f"z_m must be finite and >= 0, got {z_m!r}")
    return q_pa * (1.0 - (z / np.sqrt(radius_m**2 + z**2)) ** v)


def _unit_influence(dx: np.ndarray, dy: np.ndarray, z: np.ndarray, v: float,
                    cell_m: float) -> tuple[np.ndarray, np.ndarray]:
    """Vertical and mean normal stress per newton of cell load (seed 000 eq. 21), 1/m^2.

    Rows with z = 0 hold bilinear interpolation weights of the cell stress (1/cell_m^2 scale).
    """
    r2 = dx * dx + dy * dy + z * z
    surface = z == 0.0
    r2_safe = np.where(surface, 1.0, r2)
    cos2 = np.where(surface, 1.0, z * z / r2_safe)
    radial = v / (2.0 * math.pi * r2_safe) * cos2 ** (0.5 * v - 1.0)
    tent = (np.clip(1.0 - np.abs(dx) / cell_m, 0.0, None)
            * np.clip(1.0 - np.abs(dy) / cell_m, 0.0, None) / cell_m**2)
    return np.where(surface, tent, radial * cos2), np.where(surface, tent, radial / 3.0)


@dataclass(frozen=True, eq=False)
class StressProfile:
    """Stress on a depth x lateral grid in one vertical plane across the travel direction.

    Attributes
    ----------
    name : str
        Label (gear or vehicle).
    depths_m : ndarray
        Depths z, m (>= 0, positive down), shape (n_depth,).
    lateral_m : ndarray
        Lateral offsets y, m (+ left), shape (n_lateral,).
    vertical_pa : ndarray
        Vertical stress sigma_z, Pa, shape (n_depth, n_lateral).
    mean_normal_pa : ndarray
        Mean normal stress (sigma_x + sigma_y + sigma_z) / 3, Pa, shape (n_depth, n_lateral).
    concentration_factor : float
        Frohlich v used.
    plane_x_m : float
        Position of the plane along x relative to the origin of ``lateral_m``'s frame, m.
    """

    name: str
    depths_m: np.ndarray
    lateral_m: np.ndarray
    vertical_pa: np.ndarray
    mean_normal_pa: np.ndarray
    concentration_factor: float
    plane_x_m: float = 0.0


def superpose(name: str, profiles: Sequence[StressProfile]) -> StressProfile:
    """Sum profiles of several gears on one soil volume (same grid and v).

    Parameters
    ----------
    name : str
        Label of the result.
    profiles : sequence of StressProfile
        Profiles on identical depth, lateral and plane grids with the same v.

    Returns
    -------
    StressProfile
        Element-wise sums of vertical and mean normal stress.
    """
    if not profiles:
        raise ValueError("profiles must not be empty")
    first = profiles[0]
    for other in profiles[1:]:
        if not (np.array_equal(other.depths_m, first.depths_m)
                and np.array_equal(other.lateral_m, first.lateral_m)
                and other.concentration_factor == first.concentration_factor
                and other.plane_x_m == first.plane_x_m):
            raise ValueError(f"profile {other.name!r} has a different grid or v than "
                             f"{first.name!r}")
    return StressProfile(name, first.depths_m, first.lateral_m,
                         sum(p.vertical_pa for p in profiles),
                         sum(p.mean_normal_pa for p in profiles),
                         first.concentration_factor, first.plane_x_m)


class InfluenceKernel:
    """Precomputed Frohlich influence of every lattice cell on a fixed set of points.

    The points are ``planes x depths x lateral``: vertical planes across the travel direction
    at ``x_planes_m``, depths z and lateral offsets ``lateral_m``, all in a profile frame in
    which the patch centre sits at (``gear_x_m``, ``gear_y_m``): the patch's own frame by
    default, or e.g. the vehicle body frame, so that the profiles of all gears share one grid
    and :func:`superpose` adds them (front and rear axle on one soil volume). Building costs
    O(points x cells) once; :meth:`stresses` is then a matrix-vector product or two.

    Even and odd parts in x (``_split_even_odd``): Frohlich's kernel depends on dx only
    through dx^2, so the plane at -x_p has the even part of the plane at x_p and the opposite
    odd part; one row of each serves both planes of a pair (a track's planes at -+x_p), and a
    plane through the patch centre has no odd part (a tire's own plane): its product reads the
    even part alone, half the lattice.

    Parameters
    ----------
    lattice : CellLattice
        Lattice of the largest patch to evaluate (e.g. ``CellLattice.covering(L, b)``); smaller
        patches of the same cell size embed in it, finer ones are summed into its cells.
    depths_m : array_like
        Depths z, m (>= 0).
    lateral_m : array_like
        Lateral offsets y, m (+ left).
    concentration_factor : float
        Frohlich v, in (1, 10].
    x_planes_m : array_like
        Plane positions along x, m.
    gear_x_m, gear_y_m : float
        Position of the patch centre in the profile frame, m.
    dtype : numpy dtype
        Storage type of K. The default float32 halves the memory traffic of the product (the
        hot path); its relative rounding, ~1e-6, is far below the model's uncertainty. Use
        float64 for reference computations.
    """

    def __init__(self, lattice: CellLattice, depths_m, lateral_m, concentration_factor: float,
                 x_planes_m=(0.0,), gear_x_m: float = 0.0, gear_y_m: float = 0.0,
                 dtype=np.float32) -> None:
        self.lattice = lattice
        self.concentration_factor = _check_concentration(concentration_factor)
        self.depths_m = _as_grid("depths_m", depths_m, minimum=0.0)
        self.lateral_m = _as_grid("lateral_m", lateral_m)
        self.x_planes_m = _as_grid("x_planes_m", x_planes_m)
        for name, value in (("gear_x_m", gear_x_m), ("gear_y_m", gear_y_m)):
            if not (isinstance(value, (int, float, np.floating)) and math.isfinite(value)):
                raise ValueError(f"{name} must be finite, got {value!r}")
        self.shape = (self.x_planes_m.size, self.depths_m.size, self.lateral_m.size)
        x = self.x_planes_m - gear_x_m
        kept, row, sign = _plane_pairs(x)
        px, pz, py = (a.reshape(-1, 1) for a in np.meshgrid(
            x[kept], self.depths_m, self.lateral_m - gear_y_m, indexing="ij"))
        cx = np.repeat(lattice.x_m, lattice.shape[1])[None, :]
        cy = np.tile(lattice.y_m, lattice.shape[0])[None, :]
        full = np.empty((2, px.size, cx.size))
        chunk = max(1, _BUILD_ELEMENTS // cx.size)  # bounds the temporaries of the build
        for start in range(0, px.size, chunk):
            rows = slice(start, start + chunk)
            full[:, rows] = _unit_influence(cx - px[rows], cy - py[rows], pz[rows],
                                            self.concentration_factor, lattice.cell_m)
        even, odd = _split_even_odd(full.reshape(2, kept.size, -1, *lattice.shape),
                                    lattice.half_nx)
        # stored cell by cell, (cells, points): ``loads @ K`` runs along contiguous points,
        # up to twice as fast as ``K @ loads`` on these few-cells-many-points kernels
        self._even = np.ascontiguousarray(even.reshape(even[..., 0, 0].size, -1).T, dtype)
        # each point's stress: its row of the even product, plus (times its plane's sign) its
        # row of the odd product, where a plane through the centre reads an appended zero
        points = (2, -1, *self.shape[1:])
        self._even_take = np.arange(self._even.shape[1]).reshape(points)[:, row].ravel()
        odd_planes = np.flatnonzero(x[kept] != 0.0)
        self._odd = None
        if odd_planes.size and lattice.half_nx:
            odd = odd[:, odd_planes]
            self._odd = np.ascontiguousarray(odd.reshape(odd[..., 0, 0].size, -1).T, dtype)
            odd_of = np.full(kept.size, -1)
            odd_of[odd_planes] = np.arange(odd_planes.size)
            rows = np.arange(self._odd.shape[1]).reshape(points)
            self._odd_take = np.where(odd_of[row][None, :, None, None] >= 0,
                                      rows[:, np.maximum(odd_of[row], 0)], rows.size).ravel()
            self._odd_sign = np.broadcast_to(sign[None, :, None, None],
                                             (2, *self.shape)).astype(dtype).ravel()

    def stresses(self, patch: ContactPatch) -> tuple[np.ndarray, np.ndarray]:
        """Vertical and mean normal stress of a patch at the kernel's points.

        Parameters
        ----------
        patch : ContactPatch
            Patch on a lattice of the kernel's cell size, or finer, that fits the kernel
            lattice (finer cells are summed into the kernel's, as blocks).

        Returns
        -------
        vertical_pa, mean_normal_pa : ndarray
            Stresses, Pa, each of shape (n_planes, n_depth, n_lateral).
        """
        both = self.stacked(patch)
        return both[0], both[1]

    def stacked(self, patch: ContactPatch) -> np.ndarray:
        """:meth:`stresses` as one array, Pa, shape (2, n_planes, n_depth, n_lateral)."""
        even_index, odd_index, sign = _folding(patch.lattice, self.lattice)
        loads = patch.cell_load_n.ravel()
        even = np.bincount(even_index, loads, self._even.shape[0]).astype(self._even.dtype)
        both = (even @ self._even)[self._even_take]
        if self._odd is not None:
            odd = np.bincount(odd_index, loads * sign, self._odd.shape[0])
            odd = odd.astype(self._odd.dtype) @ self._odd
            both += self._odd_sign * np.append(odd, odd.dtype.type(0))[self._odd_take]
        return both.astype(float).reshape(2, *self.shape)

    def profile(self, patch: ContactPatch, name: str, plane: int = 0) -> StressProfile:
        """Stress profile of a patch in one of the kernel's planes.

        Parameters
        ----------
        patch : ContactPatch
            The patch (see :meth:`stresses`).
        name : str
            Label of the profile.
        plane : int
            Index into ``x_planes_m``.

        Returns
        -------
        StressProfile
            Vertical and mean normal stress, Pa.
        """
        vertical, mean = self.stresses(patch)
        return StressProfile(name, self.depths_m, self.lateral_m, vertical[plane], mean[plane],
                             self.concentration_factor, float(self.x_planes_m[plane]))


@functools.lru_cache(maxsize=64)
def _folding(sub: CellLattice, own: CellLattice) -> tuple[np.ndarray, ...]:
    """Return where the cells of ``sub`` go among the even and odd columns of a kernel on ``own``.

    A cell goes to the kernel cell its centre falls in: the same cell on a lattice of the same
    cell size (an embedding), a block of cells on a coarser one; at x index i, to the even
    column of |i| and, with ``sign(i)``, to the odd column of |i| - 1 (``_split_even_odd``).
    Returns (even column, odd column, sign) per cell of ``sub``, flat, read-only. Cached: a
    gear's patches take a few lattices, sample after sample.
    """
    if sub.cell_m > own.cell_m * (1.0 + 1e-9):
        raise ValueError(f"patch lattice {sub} is coarser than the kernel lattice {own}")
    ix = np.rint(sub.x_m / own.cell_m).astype(int)
    iy = np.rint(sub.y_m / own.cell_m).astype(int) + own.half_ny
    if np.abs(ix).max() > own.half_nx or iy.min() < 0 or iy.max() >= own.shape[1]:
        raise ValueError(f"patch lattice {sub} does not fit the kernel lattice {own}")
    ny = own.shape[1]
    even = (np.abs(ix)[:, None] * ny + iy[None, :]).ravel()
    odd = (np.maximum(np.abs(ix) - 1, 0)[:, None] * ny + iy[None, :]).ravel()
    sign = np.repeat(np.sign(ix).astype(float), iy.size)
    for array in (even, odd, sign):
        array.flags.writeable = False
    return even, odd, sign


def _plane_pairs(x: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Return the planes that get rows, each plane's row among them, and its odd part's sign.

    A plane at -x_p < 0 whose mirror x_p is a plane too reads x_p's row with the odd part
    negated (sign -1); every other plane has its own row (sign +1).
    """
    mirror = np.abs(x[None, :] + x[:, None]).argmin(axis=1)
    paired = (x < 0.0) & (x[mirror] > 0.0) & np.isclose(x[mirror], -x, rtol=0.0, atol=1e-12)
    kept = np.flatnonzero(~paired)
    row = np.empty(x.size, dtype=int)
    row[kept] = np.arange(kept.size)
    row[paired] = row[mirror[paired]]
    return kept, row, np.where(paired, -1.0, 1.0)


def _split_even_odd(kernel: np.ndarray, half_nx: int) -> tuple[np.ndarray, np.ndarray]:
    """Split a kernel over x cells (axis -2, i = -m..m) into its even and odd parts.

    With cells at x_i, ``K_i L_i + K_-i L_-i = E_i (L_i + L_-i) + O_i (L_i - L_-i)`` for
    ``E_i = (K_i + K_-i) / 2`` and ``O_i = (K_i - K_-i) / 2`` (i >= 1; E_0 = K_0).
    """
    centre = kernel[..., half_nx:half_nx + 1, :]
    ahead, behind = kernel[..., half_nx + 1:, :], kernel[..., :half_nx, :][..., ::-1, :]
    return (np.concatenate([centre, 0.5 * (ahead + behind)], axis=-2),
            0.5 * (ahead - behind))


def patch_profile(patch: ContactPatch, depths_m, lateral_m, concentration_factor: float,
                  name: str, plane_x_m: float = 0.0) -> StressProfile:
    """One-off stress profile of a patch (a throw-away float64 :class:`InfluenceKernel`).

    Parameters
    ----------
    patch : ContactPatch
        The contact patch.
    depths_m : array_like
        Depths z, m (>= 0).
    lateral_m : array_like
        Lateral offsets y, m (+ left), relative to the patch centreline.
    concentration_factor : float
        Frohlich v, in (1, 10].
    name : str
        Label of the profile.
    plane_x_m : float
        Plane position along x relative to the patch centre, m.

    Returns
    -------
    StressProfile
        Vertical and mean normal stress, Pa.
    """
    kernel = InfluenceKernel(patch.lattice, depths_m, lateral_m, concentration_factor,
                             x_planes_m=(plane_x_m,), dtype=np.float64)
    return kernel.profile(patch, name)


def point_stress(patch: ContactPatch, x_m, y_m, z_m,
                 concentration_factor: float) -> tuple[np.ndarray, np.ndarray]:
    """Vertical and mean normal stress of a patch at points (seed 000 eq. 14, 21), Pa.

    The same sum as :class:`InfluenceKernel` over the loaded cells only, without building a
    kernel: the cheap way to evaluate a few points that move from one call to the next (the
    buried gauges as the vehicle passes).

    Parameters
    ----------
    patch : ContactPatch
        The contact patch.
    x_m, y_m : float or array_like
        Point positions relative to the patch centre (m, x forward, y left).
    z_m : float or array_like
        Depths (m, >= 0); ``x_m``, ``y_m`` and ``z_m`` broadcast together.
    concentration_factor : float
        Frohlich v, in (1, 10].

    Returns
    -------
    vertical_pa, mean_normal_pa : ndarray
        Stresses, Pa, of the broadcast shape of the points (0-d for scalars).
    """
    v = _check_concentration(concentration_factor)
    x, y, z = np.broadcast_arrays(*(np.asarray(a, dtype=float) for a in (x_m, y_m, z_m)))
    if not (np.all(np.isfinite(z)) and np.all(z >= 0.0)):
        raise ValueError(f"z_m must be finite and >= 0, got {z_m!r}")
    loaded = patch.cell_load_n > 0.0
    loads = patch.cell_load_n[loaded]
    dx = patch.cell_x_m[loaded] - x[..., None]
    dy = patch.cell_y_m[loaded] - y[..., None]
    vertical, mean = _unit_influence(dx, dy, np.broadcast_to(z[..., None], dx.shape), v,
                                     patch.lattice.cell_m)
    return vertical @ loads, mean @ loads
