"""What a field map gives the world: statistics, GeoJSON, GeoTIFF, OccupancyGrid data, a picture.

A cell's level is the worst of its depths: the risk classes (``RiskClasses``) of its largest
sigma_z / Pc. The functions take the map and the classes; none changes the map.

* :func:`statistics` and :func:`summary_lines`: the worked area (cells a gear loaded), its
  share at each level, the area passed more than once, the compaction done per depth.
* :func:`write_geojson`: WGS 84 (RFC 7946) polygons of connected cells with equal level and
  passes, each with its level, passes, area, last pass (UTC) and worst ratio per depth.
* :func:`write_geotiff`: the largest sigma_z / Pc, one float32 band per depth, in the map's CRS
  (north-up, the cells' own grid), NaN where nobody drove.
* :func:`occupancy`: the level per cell as nav_msgs/OccupancyGrid data (-1 not driven on, 0 no
  risk, 50 risk, 100 high risk; rows from the south, in the map's frame whose origin is
  ``FieldMap.origin_m``).
* :func:`picture`: the cells coloured by level and the vehicle's tracks, on matplotlib axes.
"""
from __future__ import annotations

import datetime
import json
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from soilcomp_ros.mapping.field_map import FieldMap
from soilcomp_ros.physics.risk import RISK_CLASSES, RiskClasses

LEVEL_NAMES = ("no risk", "risk", "high risk")
"""RiskLevel 0, 1, 2."""
LEVEL_COLOURS = ("#2e7d32", "#f9a825", "#c62828")
OCCUPANCY_OF_LEVEL = np.array([0, 50, 100], dtype=np.int8)
"""OccupancyGrid value of each level (-1: not driven on)."""
COORDINATE_DIGITS = 8
"""Decimals of the GeoJSON degrees (about 1 mm)."""


def _classes(classes) -> RiskClasses:
    return RISK_CLASSES[classes] if isinstance(classes, str) else classes


@dataclass(frozen=True)
class Raster:
    """The worked cells' box as dense arrays; row 0 is the northernmost (GeoTIFF order).

    ``west_m``, ``north_m``: the box's corner in the map's CRS (m); ``ratio`` (n_depth, rows,
    columns) float32, NaN where not driven on; ``passes`` (rows, columns); ``level`` int8, -1
    where not driven on; ``last_s`` float32 (s since the map's epoch), -inf there.
    """

    west_m: float
    north_m: float
    cell_m: float
    ratio: np.ndarray
    passes: np.ndarray
    level: np.ndarray
    last_s: np.ndarray

    @property
    def transform(self):
        """The affine transform of pixel (column, row) corners to the CRS (north-up)."""
        from rasterio.transform import Affine

        return Affine(self.cell_m, 0.0, self.west_m, 0.0, -self.cell_m, self.north_m)

    @property
    def worked(self) -> np.ndarray:
        """Cells driven on (rows, columns)."""
        return self.passes > 0


def raster(field_map: FieldMap, classes=None) -> Raster | None:
    """Return the worked cells of ``field_map`` as a Raster (None when none was driven on).

    Without ``classes`` every worked cell's ``level`` is 0.
    """
    bounds = field_map.bounds
    if bounds is None:
        return None
    cells = field_map.cells()
    c0, r0, c1, r1 = bounds
    rows, columns = r1 - r0 + 1, c1 - c0 + 1
    row, column = r1 - cells.row, cells.column - c0
    ratio = np.full((field_map.depths_m.size, rows, columns), np.nan, np.float32)
    ratio[:, row, column] = cells.ratio.T
    passes = np.zeros((rows, columns), np.uint16)
    passes[row, column] = cells.passes
    level = np.full((rows, columns), -1, np.int8)
    level[row, column] = 0 if classes is None else \
        _classes(classes).level_of(cells.ratio.max(axis=1))
    last = np.full((rows, columns), -np.inf, np.float32)
    last[row, column] = cells.last_s
    c = field_map.cell_m
    return Raster(c0 * c, (r1 + 1) * c, c, ratio, passes, level, last)


@dataclass(frozen=True)
class MapStatistics:
    """The map in numbers (m^2, -, kg/m^3), per level and per depth.

    ``level_area_m2``: worked area at no risk, risk, high risk; ``passed_more_than_once_m2``:
    worked area with two passes or more; per depth (``depths_m``): ``worst_ratio`` (largest
    sigma_z / Pc), ``compacted_area_m2`` (Pc raised above the soil's), ``density_increase``
    (largest bulk-density increase, kg/m^3; NaN without a compression line).
    """

    cells: int
    worked_area_m2: float
    level_area_m2: tuple[float, float, float]
    passed_more_than_once_m2: float
    max_passes: int
    depths_m: tuple[float, ...]
    worst_ratio: tuple[float, ...]
    compacted_area_m2: tuple[float, ...]
    density_increase: tuple[float, ...]

    @property
    def level_share(self) -> tuple[float, float, float]:
        """Share of the worked area at each level (-); NaN when nothing was worked."""
        area = self.worked_area_m2
        return tuple(a / area if area else math.nan for a in self.level_area_m2)

    def as_dict(self) -> dict:
        """Return the statistics as plain numbers and lists (for JSON)."""
        return {"cells": self.cells, "worked_area_m2": self.worked_area_m2,
                "level_area_m2": dict(zip(LEVEL_NAMES, self.level_area_m2, strict=True)),
                "level_share": dict(zip(LEVEL_NAMES, self.level_share, strict=True)),
                "passed_more_than_once_m2": self.passed_more_than_once_m2,
                "max_passes": self.max_passes, "depths_m": list(self.depths_m),
                "worst_ratio": list(self.worst_ratio),
                "compacted_area_m2": list(self.compacted_area_m2),
                "density_increase_kg_m3": list(self.density_increase)}


def statistics(field_map: FieldMap, classes) -> MapStatistics:
    """Return the MapStatistics of ``field_map`` judged with ``classes``."""
    cells = field_map.cells()
    area = field_map.cell_m ** 2
    levels = _classes(classes).level_of(cells.ratio.max(axis=1)) if cells.passes.size \
        else np.zeros(0, np.int8)
    compacted = cells.pc_pa > field_map.pc0_pa * (1.0 + 1e-6)
    density = field_map.bulk_density(cells.pc_pa)
    if density is None or not cells.passes.size:
        increase = np.full(field_map.depths_m.size, math.nan)
    else:
        increase = (density - field_map.compression.initial_bulk_density_kg_m3).max(axis=0)
    worst = cells.ratio.max(axis=0) if cells.passes.size else \
        np.full(field_map.depths_m.size, math.nan)
    return MapStatistics(
        int(cells.passes.size), cells.passes.size * area,
        tuple(float(np.count_nonzero(levels == level)) * area for level in range(3)),
        float(np.count_nonzero(cells.passes > 1)) * area,
        int(cells.passes.max()) if cells.passes.size else 0,
        tuple(field_map.depths_m.tolist()), tuple(float(r) for r in worst),
        tuple(float(n) * area for n in compacted.sum(axis=0)),
        tuple(float(d) for d in increase))


def summary_lines(field_map: FieldMap, classes) -> list[str]:
    """Return the summary's lines about the map (area per level, passed twice, compaction)."""
    s = statistics(field_map, classes)
    head = (f"field map {field_map.field!r} ({field_map.crs}, {field_map.cell_m:g} m cells): "
            f"{s.worked_area_m2:.0f} m2 worked")
    if not s.cells:
        return [f"{head}: no position with a verdict"]
    shares = ", ".join(f"{name} {share:.1%} ({area:.0f} m2)" for name, share, area in
                       zip(LEVEL_NAMES, s.level_share, s.level_area_m2, strict=True))
    lines = [head, f"  area per level: {shares}",
             f"  passed more than once: {s.passed_more_than_once_m2:.0f} m2 "
             f"({s.passed_more_than_once_m2 / s.worked_area_m2:.1%} of the worked area; up to "
             f"{s.max_passes} passes)"]
    for depth, ratio, compacted, increase in zip(s.depths_m, s.worst_ratio, s.compacted_area_m2,
                                                 s.density_increase, strict=True):
        density = "" if math.isnan(increase) else f", bulk density up to +{increase:.0f} kg/m3"
        lines.append(f"  {depth:.2f} m: worst sigma_z/Pc {ratio:.2f}, Pc raised on "
                     f"{compacted:.0f} m2{density}")
    return lines


def _utc(field_map: FieldMap, seconds: float) -> str:
    moment = datetime.datetime.fromtimestamp(field_map.epoch_s + float(seconds),
                                             datetime.UTC)
    return moment.isoformat(timespec="seconds").replace("+00:00", "Z")


def geojson(field_map: FieldMap, classes) -> dict:
    """Return the map as a GeoJSON FeatureCollection in WGS 84 (see the module docstring)."""
    from rasterio.features import shapes
    from scipy import ndimage

    grid = raster(field_map, classes)
    features = []
    if grid is not None:
        group = np.where(grid.worked, grid.level.astype(np.int64) * 65536 + grid.passes, -1)
        components = np.zeros(group.shape, np.int32)
        for value in np.unique(group[grid.worked]):
            labels, count = ndimage.label(group == value)
            components[labels > 0] = labels[labels > 0] + components.max()
        index = np.arange(1, components.max() + 1)
        ratio = [ndimage.maximum(band, components, index) for band in grid.ratio]
        last = ndimage.maximum(grid.last_s, components, index)
        count = ndimage.sum(grid.worked, components, index)
        first = ndimage.minimum_position(components, components, index)
        for geometry, value in shapes(components, mask=components > 0,
                                      transform=grid.transform):
            k = int(value) - 1
            level, passes = int(grid.level[first[k]]), int(grid.passes[first[k]])
            rings = [np.round(field_map.projection.lonlat(*np.asarray(ring).T),
                              COORDINATE_DIGITS).tolist() for ring in geometry["coordinates"]]
            features.append({"type": "Feature",
                             "geometry": {"type": "Polygon", "coordinates": rings},
                             "properties": {
                                 "level": level, "level_name": LEVEL_NAMES[level],
                                 "passes": passes,
                                 "area_m2": float(count[k]) * grid.cell_m ** 2,
                                 "last_pass": _utc(field_map, last[k]),
                                 "worst_ratio": {f"{d:.2f}": round(float(r[k]), 4) for d, r in
                                                 zip(field_map.depths_m, ratio, strict=True)}}})
    return {"type": "FeatureCollection", "name": field_map.field, "features": features}


def write_geojson(field_map: FieldMap, classes, path) -> Path:
    """Write :func:`geojson` to ``path``; return the path."""
    path = Path(path)
    path.write_text(json.dumps(geojson(field_map, classes)), "utf8")
    return path


def write_geotiff(field_map: FieldMap, path) -> Path:
    """Write the largest sigma_z / Pc, one band per depth, as a GeoTIFF; return the path.

    Raises
    ------
    ValueError
        When nobody drove on the map (an empty raster has no extent).
    """
    import rasterio

    grid = raster(field_map)
    if grid is None:
        raise ValueError(f"field map {field_map.field!r} has no worked cell: no GeoTIFF")
    path = Path(path)
    depths, rows, columns = grid.ratio.shape
    with rasterio.open(path, "w", driver="GTiff", height=rows, width=columns, count=depths,
                       dtype="float32", crs=field_map.crs, nodata=math.nan, compress="deflate",
                       transform=grid.transform) as dataset:
        dataset.write(grid.ratio)
        for band, depth in enumerate(field_map.depths_m, start=1):
            dataset.set_band_description(band, f"largest sigma_z / Pc at {depth:.2f} m")
        dataset.update_tags(field=field_map.field, quantity="largest sigma_z / Pc",
                            depths_m=",".join(f"{d:g}" for d in field_map.depths_m))
    return path


@dataclass(frozen=True)
class Occupancy:
    """The content of a nav_msgs/OccupancyGrid.

    ``data`` (rows from the south, row-major, int8), ``width``, ``height`` (cells),
    ``resolution`` (m), ``origin_m``: the first cell's south-west corner in the map's frame (m
    from ``FieldMap.origin_m``).
    """

    data: np.ndarray
    width: int
    height: int
    resolution: float
    origin_m: tuple[float, float]


def occupancy(field_map: FieldMap, classes) -> Occupancy | None:
    """Return the level per cell as OccupancyGrid data (None when nobody drove on the map)."""
    grid = raster(field_map, classes)
    if grid is None:
        return None
    levels = grid.level[::-1]                                     # rows from the south
    data = np.where(levels < 0, np.int8(-1), OCCUPANCY_OF_LEVEL[np.maximum(levels, 0)])
    rows, columns = levels.shape
    south = grid.north_m - rows * grid.cell_m
    return Occupancy(np.ascontiguousarray(data, np.int8).ravel(), columns, rows, grid.cell_m,
                     (grid.west_m - field_map.origin_m[0], south - field_map.origin_m[1]))


def picture(field_map: FieldMap, classes, ax) -> None:
    """Draw the cells coloured by level and the vehicle's tracks on matplotlib axes ``ax``.

    Metres east and north of the map's origin; the title names the field and its CRS.
    """
    from matplotlib.colors import ListedColormap
    from matplotlib.patches import Patch

    grid = raster(field_map, classes)
    e0, n0 = field_map.origin_m
    if grid is not None:
        rows, columns = grid.level.shape
        extent = (grid.west_m - e0, grid.west_m - e0 + columns * grid.cell_m,
                  grid.north_m - n0 - rows * grid.cell_m, grid.north_m - n0)
        ax.imshow(np.ma.masked_less(grid.level, 0), cmap=ListedColormap(LEVEL_COLOURS),
                  vmin=-0.5, vmax=2.5, extent=extent, interpolation="nearest", origin="upper")
    for track in field_map.track:
        ax.plot(track[:, 1] - e0, track[:, 2] - n0, color="0.25", linewidth=0.6)
    ax.set_aspect("equal")
    ax.set_xlabel(f"east of {e0:.0f} m (m)")
    ax.set_ylabel(f"north of {n0:.0f} m (m)")
    ax.set_title(f"field {field_map.field!r}, {field_map.crs}: worst level per cell")
    ax.legend(handles=[Patch(color=c, label=n) for c, n in zip(LEVEL_COLOURS, LEVEL_NAMES,
                                                                 strict=True)],
              loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize="small")


def file_stem(field: str) -> str:
    """Return a field's name as a file name: letters, digits, "-", "_" and "." kept."""
    return "".join(c if c.isalnum() or c in "-_." else "_" for c in field) or "field"


def write_outputs(field_map: FieldMap, classes, folder) -> list[Path]:
    """Write ``<field>.geojson`` and ``<field>.tif`` (when cells were worked) into ``folder``."""
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    stem = file_stem(field_map.field)
    written = [write_geojson(field_map, classes, folder / f"{stem}.geojson")]
    if field_map.bounds is not None:
        written.append(write_geotiff(field_map, folder / f"{stem}.tif"))
    return written
