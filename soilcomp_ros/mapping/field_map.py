"""The field's compaction map: cells of the UTM grid, per cell and depth, pass after pass.

Cells are squares of ``cell_m`` aligned on the CRS's own grid (cell (i, j) spans easting
i c .. (i + 1) c and northing j c .. (j + 1) c), so that maps of one field from several runs
share their cells. They are stored in tiles of ``TILE`` x ``TILE`` cells, made when a gear first
touches them: a field costs the memory of the area driven on, about 70 bytes per cell at 8
depths (a 100 ha field at 0.5 m, 4 million cells: bench/bench_map.py).

Per cell and depth (the map's depths: the assessed ones, ``risk_min_depth`` and deeper):

``ratio``   the largest sigma_z / Pc of any loading so far (-), Pc the cell's own at the time
``pc``      its precompression stress now (Pa): Pc of the soil, raised by each loading that
            exceeded it to the stress reached (:func:`~soilcomp_ros.physics.soil_memory.pass_over`),
            so that every loading is judged on the state the earlier ones left; the bulk density
            follows from it (:class:`~soilcomp_ros.physics.soil_memory.CompressionLine`)

and per cell: ``passes`` (crossings of the vehicle: a cell loaded again within ``pass_gap_s``
of its last loading is the same pass, so a gear standing or rolling over a cell, and the rear
wheel in the front wheel's track, count once; the vehicle back on the track later counts again)
and ``last_s`` (time of the last loading, s since ``epoch_s``, float32: 2 ms resolution over
the first 8 hours, 0.25 s over a year).

Maps of one field from runs analysed apart are taken together by :func:`merged`.

A map is saved as one ``.npz`` file (:meth:`FieldMap.save`) that the next run on the same field
loads and continues (:meth:`FieldMap.load`); a file of another field, CRS, cell size, depths or
soil is refused, naming both.
"""
from __future__ import annotations

import array
import json
import math
import os
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from soilcomp_ros.mapping.projection import FieldProjection, crs_metres, utm_crs
from soilcomp_ros.physics.soil_memory import CompressionLine, pass_over

TILE = 64
"""Cells along a tile's side."""
FORMAT = 1
"""Version of the saved file."""


@dataclass
class Tile:
    """The state of TILE x TILE cells; arrays indexed [depth, row (north), column (east)]."""

    ratio: np.ndarray
    pc: np.ndarray
    passes: np.ndarray
    last_s: np.ndarray

    @classmethod
    def empty(cls, pc0_pa: np.ndarray) -> Tile:
        """Return a tile nobody drove on: ratio 0, Pc of the soil, 0 passes, last -inf."""
        depths = pc0_pa.size
        return cls(np.zeros((depths, TILE, TILE), np.float32),
                   np.repeat(pc0_pa.astype(np.float32), TILE * TILE).reshape(depths, TILE, TILE),
                   np.zeros((TILE, TILE), np.uint16), np.full((TILE, TILE), -np.inf, np.float32))


class FieldMapError(ValueError):
    """A field-map file that cannot be used for this run (names both sides)."""


@dataclass(frozen=True)
class Cells:
    """The worked cells (passes > 0) of a map, one entry per cell.

    ``column``, ``row``: the CRS grid indices (easting / cell, northing / cell, floored);
    ``ratio``, ``pc_pa`` (n, n_depth); ``passes``, ``last_s`` (s since the map's epoch).
    """

    column: np.ndarray
    row: np.ndarray
    ratio: np.ndarray
    pc_pa: np.ndarray
    passes: np.ndarray
    last_s: np.ndarray


class FieldMap:
    """The compaction map of one field (see the module docstring).

    Parameters
    ----------
    field : str
        The field's name (a loaded file must be of the same field).
    crs : str
        Projected CRS of the cells, e.g. "EPSG:32633".
    origin_m : (float, float)
        A point of the field (easting, northing, m, on the tile grid): the convergence of the
        projection is taken there and the OccupancyGrid's frame is placed there.
    cell_m : float
        Side of a cell (m).
    depths_m : array_like
        The map's depths (m).
    pc0_pa : array_like
        The soil's precompression stress at those depths (Pa).
    compression : CompressionLine or None
        The soil's virgin compression line; None: no bulk density (the soil gives none).
    pass_gap_s : float
        Loadings of a cell further apart than this are separate passes (s).
    epoch_s : float
        Time that ``last_s`` counts from (s, e.g. Unix time of the first sample).
    """

    def __init__(self, field: str, crs: str, origin_m, cell_m: float, depths_m, pc0_pa,
                 compression: CompressionLine | None, pass_gap_s: float, epoch_s: float) -> None:
        if not (math.isfinite(cell_m) and cell_m > 0):
            raise ValueError(f"cell_m must be > 0, got {cell_m!r}")
        self.field, self.crs, self.cell_m = field, crs, float(cell_m)
        self.origin_m = (float(origin_m[0]), float(origin_m[1]))
        self.depths_m = np.asarray(depths_m, dtype=float)
        self.pc0_pa = np.asarray(pc0_pa, dtype=float)
        if self.pc0_pa.shape != self.depths_m.shape or not self.depths_m.size:
            raise ValueError(f"{self.pc0_pa.size} Pc values for {self.depths_m.size} depths")
        self.compression = compression
        self.pass_gap_s = float(pass_gap_s)
        self.epoch_s = float(epoch_s)
        self.tiles: dict[tuple[int, int], Tile] = {}
        self.last_run: dict = {}
        """What the run that last wrote the map counted (samples mapped, not mapped by reason)."""
        self._tracks: list[array.array] = []
        self._bounds = [math.inf, math.inf, -math.inf, -math.inf]   # columns, rows of cells
        self.projection = FieldProjection(crs, self.origin_m)

    @classmethod
    def at_fix(cls, field: str, latitude_deg: float, longitude_deg: float, crs: str = "",
               **kwargs) -> FieldMap:
        """Return an empty map whose origin is the tile corner below a first fix.

        ``crs`` "" takes the UTM zone of the fix; ``kwargs`` as the constructor's.
        """
        crs = crs or utm_crs(latitude_deg, longitude_deg)
        easting, northing = crs_metres(crs, latitude_deg, longitude_deg)
        side = TILE * kwargs["cell_m"]
        origin = (math.floor(easting / side) * side, math.floor(northing / side) * side)
        return cls(field, crs, origin, **kwargs)

    # --- marking -----------------------------------------------------------------------------
    def mark(self, time_s: float, easting_m, northing_m, stress_pa) -> int:
        """Load the cells under points with the stress under each; return the cells loaded.

        Parameters
        ----------
        time_s : float
            The sample's time (s, the same clock as ``epoch_s``).
        easting_m, northing_m : array_like
            Points in the map's CRS (m), (n,).
        stress_pa : array_like
            Vertical stress under each point at the map's depths (Pa), (n, n_depth); a cell
            takes the largest of its points.
        """
        column = np.floor(np.asarray(easting_m) / self.cell_m).astype(np.int64)
        row = np.floor(np.asarray(northing_m) / self.cell_m).astype(np.int64)
        if not column.size:
            return 0
        key = (column - column.min()) * (int(row.max() - row.min()) + 1) + (row - row.min())
        keys, first, inverse = np.unique(key, return_index=True, return_inverse=True)
        stress = np.zeros((keys.size, self.depths_m.size))
        np.maximum.at(stress, inverse, stress_pa)
        column, row = column[first], row[first]
        elapsed = np.float32(time_s - self.epoch_s)
        tile_x, tile_y = column // TILE, row // TILE
        for tx, ty in set(zip(tile_x.tolist(), tile_y.tolist(), strict=True)):
            inside = (tile_x == tx) & (tile_y == ty)
            self._load(self._tile(tx, ty), column[inside] % TILE, row[inside] % TILE,
                       stress[inside].T.astype(np.float32), elapsed)
        b = self._bounds
        self._bounds = [min(b[0], int(column.min())), min(b[1], int(row.min())),
                        max(b[2], int(column.max())), max(b[3], int(row.max()))]
        return int(keys.size)

    def _tile(self, tx: int, ty: int) -> Tile:
        tile = self.tiles.get((tx, ty))
        if tile is None:
            tile = self.tiles[(tx, ty)] = Tile.empty(self.pc0_pa)
        return tile

    def _load(self, tile: Tile, x, y, stress, elapsed) -> None:
        """One loading of cells (x, y) of a tile by stress (n_depth, n) (soil memory, passes)."""
        ratio, tile.pc[:, y, x] = pass_over(tile.pc[:, y, x], stress)
        tile.ratio[:, y, x] = np.maximum(tile.ratio[:, y, x], ratio)
        tile.passes[y, x] += (elapsed - tile.last_s[y, x]) > self.pass_gap_s
        tile.last_s[y, x] = elapsed

    def start_track(self) -> None:
        """Start a new track: a new run on this map (:meth:`add_to_track` appends to it)."""
        self._tracks.append(array.array("d"))

    def add_to_track(self, time_s: float, easting_m: float, northing_m: float) -> None:
        """Append a position of the vehicle (s, m) to the current track."""
        if not self._tracks:
            self.start_track()
        self._tracks[-1].extend((time_s - self.epoch_s, easting_m, northing_m))

    @property
    def track(self) -> list[np.ndarray]:
        """The vehicle's tracks: per run, (n, 3) s since the epoch, easting, northing (m)."""
        return [np.array(t, dtype=np.float64).reshape(-1, 3) for t in self._tracks if t]

    # --- reading -----------------------------------------------------------------------------
    def cells(self) -> Cells:
        """Return the worked cells (passes > 0), tile by tile."""
        parts = []
        for (tx, ty), tile in self.tiles.items():
            y, x = np.nonzero(tile.passes)
            parts.append((tx * TILE + x, ty * TILE + y, tile.ratio[:, y, x].T,
                          tile.pc[:, y, x].T, tile.passes[y, x], tile.last_s[y, x]))
        if not parts:
            depths = self.depths_m.size
            return Cells(np.zeros(0, np.int64), np.zeros(0, np.int64),
                         np.zeros((0, depths), np.float32), np.zeros((0, depths), np.float32),
                         np.zeros(0, np.uint16), np.zeros(0, np.float32))
        return Cells(*(np.concatenate(column) for column in zip(*parts, strict=True)))

    @property
    def bounds(self) -> tuple[int, int, int, int] | None:
        """(first column, first row, last column, last row) of the worked cells; None if none."""
        return None if self._bounds[0] > self._bounds[2] else tuple(self._bounds)

    def distance_m(self, easting_m: float, northing_m: float) -> float:
        """Return the distance (m) of a point from the worked cells' box (the origin if none)."""
        bounds = self.bounds
        if bounds is None:
            return math.hypot(easting_m - self.origin_m[0], northing_m - self.origin_m[1])
        c = self.cell_m
        de = max(bounds[0] * c - easting_m, 0.0, easting_m - (bounds[2] + 1) * c)
        dn = max(bounds[1] * c - northing_m, 0.0, northing_m - (bounds[3] + 1) * c)
        return math.hypot(de, dn)

    def bulk_density(self, pc_pa) -> np.ndarray | None:
        """Return the bulk density (kg/m^3) at Pc ``pc_pa`` (n, n_depth); None without a line."""
        return None if self.compression is None else \
            self.compression.bulk_density(self.pc0_pa, pc_pa)

    # --- the file ----------------------------------------------------------------------------
    def meta(self) -> dict:
        """Return what identifies the map and its grid (the file's header)."""
        line = self.compression
        return {"format": FORMAT, "field": self.field, "crs": self.crs,
                "origin_m": list(self.origin_m), "cell_m": self.cell_m, "tile": TILE,
                "depths_m": self.depths_m.tolist(), "pc0_pa": self.pc0_pa.tolist(),
                "compression_index": None if line is None else line.compression_index,
                "initial_bulk_density_kg_m3":
                    None if line is None else line.initial_bulk_density_kg_m3,
                "pass_gap_s": self.pass_gap_s, "epoch_s": self.epoch_s,
                "last_run": self.last_run}

    def save(self, path) -> Path:
        """Write the map to ``path`` (.npz, replaced atomically); return the path."""
        path = Path(path)
        path.parent.mkdir(parents=True, exist_ok=True)
        keys = list(self.tiles)
        tiles = [self.tiles[k] for k in keys]
        blank = Tile.empty(self.pc0_pa)
        arrays = {name: np.stack([getattr(t, name) for t in tiles]) if tiles
                  else getattr(blank, name)[None][:0]
                  for name in ("ratio", "pc", "passes", "last_s")}
        track = np.concatenate([np.vstack([t, np.full((1, 3), np.nan)]) for t in self.track]) \
            if self.track else np.zeros((0, 3))
        partial = path.with_name(path.name + ".partial")
        with open(partial, "wb") as stream:
            np.savez_compressed(stream, meta=np.array(json.dumps(self.meta())),
                                keys=np.array(keys, dtype=np.int64).reshape(-1, 2),
                                bounds=np.array(self._bounds, dtype=float), track=track,
                                **arrays)
        os.replace(partial, path)
        return path

    @classmethod
    def load(cls, path, field: str, crs: str = "", **expected) -> FieldMap:
        """Read a map written by :meth:`save` to continue it.

        Parameters
        ----------
        path : path
            The file.
        field : str
            The field this run maps; ``crs`` the CRS it must be in ("" takes the file's).
        expected
            ``cell_m``, ``depths_m``, ``pc0_pa`` of this run (compared with the file's), and
            ``pass_gap_s`` (this run's, replaces the file's).

        Raises
        ------
        FieldMapError
            Unreadable, or of another field, CRS, cell size, depths or soil (naming both).
        """
        try:
            with np.load(path, allow_pickle=False) as data:
                arrays = {name: data[name] for name in data.files}
            meta = json.loads(str(arrays.pop("meta")))
        except (OSError, ValueError, KeyError) as err:
            raise FieldMapError(f"field map {path}: cannot read it: {err}") from err
        if meta.get("format") != FORMAT or meta.get("tile") != TILE:
            raise FieldMapError(f"field map {path}: format {meta.get('format')!r} with tiles "
                                f"of {meta.get('tile')!r} cells; this version reads format "
                                f"{FORMAT} with {TILE}")
        where = f"field map {path} is of field {meta['field']!r} in {meta['crs']}"
        if meta["field"] != field or (crs and meta["crs"] != crs):
            raise FieldMapError(f"{where}; this run maps field {field!r} in "
                                f"{crs or 'the UTM zone of its first fix'}: refused")
        for key, unit in (("cell_m", "m"), ("depths_m", "m"), ("pc0_pa", "Pa")):
            if not np.allclose(meta[key], expected[key], rtol=1e-9, atol=0.0) or \
                    np.shape(meta[key]) != np.shape(expected[key]):
                raise FieldMapError(f"{where} with {key} {meta[key]} {unit}; this run has "
                                    f"{np.asarray(expected[key]).tolist()} {unit}: refused")
        line = None if meta["compression_index"] is None else \
            CompressionLine(meta["compression_index"], meta["initial_bulk_density_kg_m3"])
        result = cls(meta["field"], meta["crs"], meta["origin_m"], meta["cell_m"],
                     meta["depths_m"], meta["pc0_pa"], line,
                     expected.get("pass_gap_s", meta["pass_gap_s"]), meta["epoch_s"])
        for i, key in enumerate(map(tuple, arrays["keys"].tolist())):
            result.tiles[key] = Tile(*(arrays[n][i] for n in ("ratio", "pc", "passes",
                                                             "last_s")))
        result.last_run = dict(meta.get("last_run", {}))
        result._bounds = [float(b) if not math.isfinite(b) else int(b)
                          for b in arrays["bounds"]]
        track = arrays["track"]
        runs = np.split(track, np.flatnonzero(np.isnan(track[:, 0])))
        result._tracks = [array.array("d", run[~np.isnan(run[:, 0])].ravel()) for run in runs
                          if np.isfinite(run[:, 0]).any()]
        return result


def merged(maps) -> FieldMap:
    """Return one map of the cells of several maps of one field: their runs taken together.

    Per cell and depth the largest ratio and the largest Pc, the passes summed (at most
    65,535), the latest pass; the epoch is the earliest of the maps', the tracks are all of
    theirs. Each run was judged from the soil's own Pc, not from the state another left, so
    the merged Pc is what the hardest of them did to the cell (a lower bound of what they did
    one after the other). The result does not depend on the order of ``maps``.

    Raises
    ------
    FieldMapError
        When the maps are not of one field, CRS, cell size, depths and soil (naming both).
    ValueError
        When ``maps`` is empty.
    """
    maps = list(maps)
    if not maps:
        raise ValueError("no field map to merge")
    first = maps[0]
    for other in maps[1:]:
        for key in ("field", "crs", "cell_m", "depths_m", "pc0_pa"):
            mine, theirs = getattr(first, key), getattr(other, key)
            if np.shape(mine) != np.shape(theirs) or not np.all(np.asarray(mine) == theirs):
                raise FieldMapError(f"field maps of {first.field!r} and {other.field!r} differ in "
                                    f"{key}: {np.asarray(mine).tolist()} and "
                                    f"{np.asarray(theirs).tolist()}: not merged")
    epoch = min(m.epoch_s for m in maps)
    result = FieldMap(first.field, first.crs, min(m.origin_m for m in maps), first.cell_m,
                      first.depths_m, first.pc0_pa, first.compression,
                      max(m.pass_gap_s for m in maps), epoch)
    for other in maps:
        shift = np.float32(other.epoch_s - epoch)
        for key, tile in other.tiles.items():
            mine = result.tiles.get(key)
            if mine is None:
                mine = result.tiles[key] = Tile.empty(result.pc0_pa)
            np.maximum(mine.ratio, tile.ratio, out=mine.ratio)
            np.maximum(mine.pc, tile.pc, out=mine.pc)
            mine.passes[:] = np.minimum(mine.passes.astype(np.int64) + tile.passes,
                                        np.iinfo(np.uint16).max)
            np.maximum(mine.last_s, tile.last_s + shift, out=mine.last_s)
        for track in other.track:
            result._tracks.append(array.array("d", (track + [float(shift), 0.0, 0.0]).ravel()))
        if other.bounds is not None:
            b, o = result._bounds, other.bounds
            result._bounds = [min(b[0], o[0]), min(b[1], o[1]), max(b[2], o[2]),
                              max(b[3], o[3])]
    result._tracks.sort(key=lambda track: tuple(track[:3]))
    return result
