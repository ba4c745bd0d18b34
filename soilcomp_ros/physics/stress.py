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
``stresses = K @ cell_loads`` is one matrix-vector product per sample.
"""

from __future__ import annotations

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


FOLD_CACHE = 8
"""Sub-lattices whose kernel columns an InfluenceKernel keeps (a few patch sizes recur)."""


@dataclass(frozen=True)
class _Fold:
    """The kernel columns one sub-lattice uses, and the map of its cells onto them."""

    even_columns: np.ndarray
    """Columns of K in ``even_kernel``, ascending."""
    even_kernel: np.ndarray
    even_index: np.ndarray
    odd_columns: np.ndarray | None = None
    odd_kernel: np.ndarray | None = None
    odd_index: np.ndarray | None = None
    ahead: np.ndarray | None = None
    """Flat indices of the cells off the centre row (the odd part's loads)."""
    sign: np.ndarray | None = None
    """+1 for the cells ahead, -1 for those behind, in ``ahead`` order."""
    mirror_index: np.ndarray | None = None
    """Column of each cell's mirror image across y = 0 (a mirrored kernel only)."""


SHARE_MARGIN = 1.25
"""Largest ratio of a shared copy's columns to those a sub-lattice uses itself."""


def _columns_of(ids: np.ndarray, kernel: np.ndarray, hosts) -> tuple:
    """Return (columns, their copy of ``kernel``, the index of every id in them).

    The columns and copy of the first ``hosts`` entry ``(columns, copy)`` that holds every id,
    with at most ``SHARE_MARGIN`` times as many columns, are shared: two patches on slightly
    different sub-lattices (the left and right wheels of an axle) then read the same memory,
    once per sample. Otherwise ``ids``' own columns are copied.
    """
    own = np.unique(ids)
    for columns, copy in hosts:
        if _holds(columns, own):
            return columns, copy, np.searchsorted(columns, ids)
    return own, kernel[:, own], np.searchsorted(own, ids)


def _holds(columns: np.ndarray, other: np.ndarray) -> bool:
    """Whether ``columns`` hold all of ``other``, with at most ``SHARE_MARGIN`` times more."""
    return other.size <= columns.size <= SHARE_MARGIN * other.size and \
        bool(np.isin(other, columns).all())


class InfluenceKernel:
    """Precomputed Frohlich influence of every lattice cell on a fixed set of points.

    The points are ``planes x depths x lateral``: vertical planes across the travel direction
    at ``x_planes_m``, depths z and lateral offsets ``lateral_m``, all in a profile frame in
    which the patch centre sits at (``gear_x_m``, ``gear_y_m``): the patch's own frame by
    default, or e.g. the vehicle body frame, so that the profiles of all gears share one grid
    and :func:`superpose` adds them (front and rear axle on one soil volume). Building costs
    O(points x cells) once; :meth:`stresses` is then one matrix-vector product over half the
    lattice for patches symmetric in x (all tire models; see ``_split_even_odd``), and two for
    others (tracks) unless every plane passes through the patch centre, where K(x) = K(-x).
    Where, in addition, the lateral offsets are symmetric about the patch centre, K holds only
    those >= 0 and the product takes the patch and its mirror image (see ``_mirror_take``).

    Parameters
    ----------
    lattice : CellLattice
        Lattice of the largest patch to evaluate (e.g. ``CellLattice.covering(L, b)``); smaller
        patches of the same cell size embed in it.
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
        centred = bool(np.all(self.x_planes_m == gear_x_m))
        x_cells = lattice.x_m[lattice.half_nx:] if centred else lattice.x_m
        y = self.lateral_m - gear_y_m
        mirror = _mirror_of(y) if centred else None
        kept = np.arange(y.size) if mirror is None else np.flatnonzero(y >= 0.0)
        px, pz, py = (a.reshape(-1, 1) for a in
                      np.meshgrid(self.x_planes_m - gear_x_m, self.depths_m, y[kept],
                                  indexing="ij"))
        cx = np.repeat(x_cells, lattice.y_m.size)[None, :]
        cy = np.tile(lattice.y_m, x_cells.size)[None, :]
        parts = []
        chunk = max(1, _BUILD_ELEMENTS // cx.size)  # bounds the temporaries of the build
        for start in range(0, px.size, chunk):
            rows = slice(start, start + chunk)
            vertical, mean = _unit_influence(cx - px[rows], cy - py[rows], pz[rows],
                                             self.concentration_factor, lattice.cell_m)
            both = np.stack([vertical, mean]).reshape(-1, x_cells.size, lattice.y_m.size)
            parts.append([None if part is None else part.reshape(2, vertical.shape[0], -1)
                          for part in _split_even_odd(both, None if centred
                                                      else lattice.half_nx)])
        even, odd = zip(*parts, strict=True)
        self._even = np.concatenate(even, axis=1).reshape(2 * px.size, -1).astype(dtype)
        self._odd = (None if odd[0] is None else
                     np.concatenate(odd, axis=1).reshape(2 * px.size, -1).astype(dtype))
        self._take = None if mirror is None else _mirror_take(self.shape, y, kept, mirror)
        """Where each point's stress is in the product of a mirrored kernel (None: not one)."""
        self._folds: dict[tuple[float, int, int], _Fold] = {}

    def _fold(self, sub: CellLattice) -> _Fold:
        """Return the columns of K a patch on ``sub`` uses and how its cells sum into them.

        A cell goes to the kernel cell its centre falls in: the same cell on a lattice of the
        kernel's cell size (an embedding), a block of cells on a coarser kernel lattice. The
        even load vector holds ``L_0`` and ``L_i + L_-i``, the odd one ``L_i - L_-i`` (i >= 1,
        see ``_split_even_odd``); ``sign`` is +1 ahead, -1 behind, 0 on the centre row. Only
        the kernel columns that some cell of ``sub`` reaches are kept, as contiguous copies:
        the product reads no column of a kernel grown with a margin, or of a coarse lattice
        larger than the patch. A sub-lattice whose columns a cached copy holds, with at most
        ``SHARE_MARGIN`` times as many, shares that copy, and a new copy replaces the cached
        folds it so holds: patches a cell longer or shorter (the two wheels of an axle) read
        the same memory. Cached per sub-lattice (a patch keeps its lattice from one sample to
        the next), the ``FOLD_CACHE`` latest.
        """
        key = (sub.cell_m, sub.half_nx, sub.half_ny)
        fold = self._folds.pop(key, None)
        if fold is None:
            fold = self._new_fold(sub)
            for other_key, other in list(self._folds.items()):
                if other.even_kernel is not fold.even_kernel and \
                        _holds(fold.even_columns, other.even_columns):
                    del self._folds[other_key]   # next used, it shares the new copy
            while len(self._folds) >= FOLD_CACHE:
                del self._folds[next(iter(self._folds))]
        self._folds[key] = fold                  # the most recent last
        return fold

    def _new_fold(self, sub: CellLattice) -> _Fold:
        own = self.lattice
        if sub.cell_m > own.cell_m * (1.0 + 1e-9):
            raise ValueError(f"patch lattice {sub} is coarser than the kernel lattice {own}")
        ix = np.rint(sub.x_m / own.cell_m).astype(int)
        iy = np.rint(sub.y_m / own.cell_m).astype(int) + own.half_ny
        if np.abs(ix).max() > own.half_nx or iy.min() < 0 or iy.max() >= own.shape[1]:
            raise ValueError(f"patch lattice {sub} does not fit the kernel lattice {own}")
        ny = own.shape[1]
        folds = list(self._folds.values())[::-1]          # the most recent first
        even_columns, even_kernel, even = _columns_of(
            (np.abs(ix)[:, None] * ny + iy[None, :]).ravel(), self._even,
            [(f.even_columns, f.even_kernel) for f in folds])
        if self._odd is None:
            mirror = None
            if self._take is not None:           # each cell's mirror image across y = 0
                mirror = np.searchsorted(even_columns, (np.abs(ix)[:, None] * ny
                                                        + (ny - 1 - iy)[None, :]).ravel())
            return _Fold(even_columns, even_kernel, even, mirror_index=mirror)
        ahead = np.abs(ix) > 0                   # the centre row has no odd part
        odd_columns, odd_kernel, odd = _columns_of(
            ((np.abs(ix[ahead]) - 1)[:, None] * ny + iy[None, :]).ravel(), self._odd,
            [(f.odd_columns, f.odd_kernel) for f in folds])
        sign = np.sign(ix)[:, None] * np.ones(iy.size)
        return _Fold(even_columns, even_kernel, even, odd_columns, odd_kernel, odd,
                     np.flatnonzero(np.broadcast_to(ahead[:, None], sub.shape).ravel()),
                     sign[ahead].ravel())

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
        fold = self._fold(patch.lattice)
        loads = patch.cell_load_n.ravel()
        columns = fold.even_kernel.shape[1]
        even = np.bincount(fold.even_index, loads, columns)
        if fold.mirror_index is not None:        # the stress at -y is that of the mirror image
            mirrored = np.bincount(fold.mirror_index, loads, columns)
            both = fold.even_kernel @ np.stack([even, mirrored], axis=1).astype(
                fold.even_kernel.dtype)
            return both.ravel()[self._take].astype(float).reshape((2, *self.shape))
        both = fold.even_kernel @ even.astype(fold.even_kernel.dtype)
        cells = patch.cell_load_n
        # the odd part of a patch symmetric in x is zero: tested exactly, since its sum in
        # floating point would only be rounding noise, not worth a product
        if fold.odd_kernel is not None and not (cells == cells[::-1]).all():
            odd = np.bincount(fold.odd_index, loads[fold.ahead] * fold.sign,
                              fold.odd_kernel.shape[1])
            both += fold.odd_kernel @ odd.astype(fold.odd_kernel.dtype)
        return both.astype(float).reshape((2, *self.shape))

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


def _mirror_of(y: np.ndarray) -> np.ndarray | None:
    """Return the index of -y[j] for each y[j], or None if the offsets are not symmetric."""
    mirror = np.abs(y[None, :] + y[:, None]).argmin(axis=1)
    return mirror if np.allclose(y[mirror], -y, rtol=0.0, atol=1e-12) else None


def _mirror_take(shape: tuple, y: np.ndarray, kept: np.ndarray, mirror: np.ndarray
                 ) -> np.ndarray:
    """Flat index of every point (component, plane, depth, lateral) in a mirrored product.

    A mirrored kernel keeps the lateral offsets ``kept`` (y >= 0) only, and its product has two
    columns: the patch and its mirror image across y = 0. Frohlich's kernel depends on dy
    through dy**2 and |dy| alone, so the stress at -y is the mirror image's at +y: the kernel
    over a lateral grid symmetric about the patch centre is half as large.
    """
    row = np.full(y.size, -1)
    row[kept] = np.arange(kept.size)
    half = np.where(y >= 0.0, row, row[mirror])
    rows = np.arange(2 * shape[0] * shape[1])[:, None] * kept.size + half[None, :]
    return (2 * rows + (y < 0.0)[None, :]).ravel()


def _split_even_odd(matrix: np.ndarray,
                    half_nx: int | None) -> tuple[np.ndarray, np.ndarray | None]:
    """Split K over x cells into parts acting on the even and odd halves of the loads.

    With cells at x_i, i = -m..m, ``K_i L_i + K_-i L_-i = E_i (L_i + L_-i) + O_i (L_i - L_-i)``
    for ``E_i = (K_i + K_-i) / 2`` and ``O_i = (K_i - K_-i) / 2`` (i >= 1; E_0 = K_0). An
    x-symmetric patch (every tire model) needs E only, half the product. ``half_nx`` None
    means ``matrix`` already holds only i >= 0 of a kernel symmetric in x (O = 0).
    """
    if half_nx is None:
        return matrix, None
    ahead, behind = matrix[:, half_nx + 1:], matrix[:, half_nx - 1::-1]
    even = np.concatenate([matrix[:, half_nx:half_nx + 1], 0.5 * (ahead + behind)], axis=1)
    return even, 0.5 * (ahead - behind)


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
