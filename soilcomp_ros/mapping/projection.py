"""WGS 84 positions to metres on the field's plane (a UTM zone, with pyproj) and back.

The map's coordinate reference system is the UTM zone of the field (WGS 84 / UTM, EPSG 326zz
north of the equator, 327zz south; zone = floor((lon + 180) / 6) + 1, without the Norway and
Svalbard exceptions, which only change which of two valid zones is taken): easting and northing
in metres, so that a field map is a raster in a standard CRS that GIS software reads. A yaw in
ENU (0 = true east, counter-clockwise +, REP 103) turns into the grid's by the meridian
convergence at the field, which pyproj gives through the projection of a short step north.
"""
from __future__ import annotations

import math

import numpy as np
from pyproj import CRS, Transformer

NORTH_STEP_DEG = 1e-4
"""Step north (deg latitude, about 11 m) whose projection gives the grid convergence."""


def utm_crs(latitude_deg: float, longitude_deg: float) -> str:
    """Return the WGS 84 / UTM zone of a position as ``"EPSG:326zz"`` (north) or ``327zz``."""
    if not (math.isfinite(latitude_deg) and math.isfinite(longitude_deg)
            and -80.0 <= latitude_deg <= 84.0 and -180.0 <= longitude_deg <= 180.0):
        raise ValueError(f"no UTM zone for latitude {latitude_deg!r}, longitude "
                         f"{longitude_deg!r} deg (UTM covers -80..84 deg)")
    zone = min(int((longitude_deg + 180.0) // 6.0) + 1, 60)
    return f"EPSG:{(32600 if latitude_deg >= 0 else 32700) + zone}"


class FieldProjection:
    """Fixes to metres in ``crs`` and back; yaw from ENU to the grid.

    Parameters
    ----------
    crs : str
        A projected CRS in metres that pyproj knows, e.g. ``"EPSG:32633"``.
    at_m : (float, float)
        A point of the field (easting, northing, m) where the grid convergence is taken
        (constant over a field: it changes by about 0.01 deg per km).
    """

    def __init__(self, crs: str, at_m) -> None:
        parsed = CRS.from_user_input(crs)
        if not parsed.is_projected or parsed.axis_info[0].unit_name not in ("metre", "meter"):
            raise ValueError(f"CRS {crs!r} is not a projected CRS in metres")
        self.crs = crs
        self._forward = Transformer.from_crs("EPSG:4326", parsed, always_xy=True)
        self._inverse = Transformer.from_crs(parsed, "EPSG:4326", always_xy=True)
        latitude, longitude = self.to_wgs84(*at_m)
        e0, n0 = self.to_metres(latitude, longitude)
        e1, n1 = self.to_metres(latitude + NORTH_STEP_DEG, longitude)
        self.convergence_rad = math.atan2(float(n1 - n0), float(e1 - e0)) - math.pi / 2.0
        """Grid yaw minus ENU yaw (rad): the angle of true north east of grid north."""

    def to_metres(self, latitude_deg, longitude_deg):
        """Return (easting, northing) in m of WGS 84 positions in degrees (arrays or floats)."""
        return self._forward.transform(longitude_deg, latitude_deg)

    def to_wgs84(self, easting_m, northing_m):
        """Return (latitude, longitude) in degrees of positions in the CRS (m)."""
        longitude, latitude = self._inverse.transform(easting_m, northing_m)
        return latitude, longitude

    def lonlat(self, easting_m, northing_m) -> np.ndarray:
        """Return (n, 2) longitude, latitude pairs (GeoJSON order) of positions in m."""
        longitude, latitude = self._inverse.transform(np.asarray(easting_m, dtype=float),
                                                      np.asarray(northing_m, dtype=float))
        return np.column_stack([longitude, latitude])

    def grid_yaw(self, enu_yaw_rad: float) -> float:
        """Return the yaw in the grid (rad, 0 = grid east) of an ENU yaw."""
        return enu_yaw_rad + self.convergence_rad


def crs_metres(crs: str, latitude_deg: float, longitude_deg: float) -> tuple[float, float]:
    """Return (easting, northing) in m of one WGS 84 position in ``crs``."""
    return Transformer.from_crs("EPSG:4326", CRS.from_user_input(crs),
                                always_xy=True).transform(longitude_deg, latitude_deg)
