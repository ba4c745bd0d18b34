"""Where each running gear's contact patch lies on the field, and the stress under it.

A gear's patch (length along the heading, width across, centred on the gear's position in the
body frame, docs/design.md) is sampled by points at most half a map cell apart, so that every
cell the patch covers by more than about a quarter of a cell gets at least one point. Each
point carries the gear's own vertical-stress profile at its lateral offset from the gear's
centreline (the stress node's profile: the largest over the gear's planes, linear between its
lateral offsets), at the map's depths. The map keeps the largest stress of the points in a cell.

At 10 samples a second the patches of successive samples overlap as long as the vehicle drives
less than a patch length in 0.1 s (18 km/h for a 0.5 m tire patch); faster, cells between them
are left out.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class Pose:
    """The vehicle on the field: its body origin in the map CRS (m) and grid yaw (rad)."""

    easting_m: float
    northing_m: float
    yaw_rad: float

    def place(self, x_m, y_m) -> tuple[np.ndarray, np.ndarray]:
        """Return the map coordinates (m) of body-frame points (x forward, y left, m)."""
        c, s = math.cos(self.yaw_rad), math.sin(self.yaw_rad)
        x, y = np.asarray(x_m), np.asarray(y_m)
        return self.easting_m + c * x - s * y, self.northing_m + s * x + c * y


def body_pose(antenna_easting_m: float, antenna_northing_m: float, yaw_rad: float,
              antenna_x_m: float, antenna_y_m: float) -> Pose:
    """Return the Pose of the body origin from the GNSS antenna's position (m) and the yaw.

    ``antenna_x_m``, ``antenna_y_m``: the antenna in the body frame (m).
    """
    c, s = math.cos(yaw_rad), math.sin(yaw_rad)
    return Pose(antenna_easting_m - (c * antenna_x_m - s * antenna_y_m),
                antenna_northing_m - (s * antenna_x_m + c * antenna_y_m), yaw_rad)


def depth_weights(profile_depths_m, map_depths_m) -> np.ndarray:
    """Return W (n_map_depth, n_profile_depth): stress at the map's depths = W @ profile.

    Linear interpolation in depth; ``map_depths_m`` must lie within the profile's depths.
    """
    depths = np.asarray(profile_depths_m, dtype=float)
    targets = np.asarray(map_depths_m, dtype=float)
    if targets.min() < depths[0] - 1e-9 or targets.max() > depths[-1] + 1e-9:
        raise ValueError(f"map depths {targets.tolist()} m outside the stress profiles' "
                         f"{depths[0]:g}..{depths[-1]:g} m")
    weights = np.zeros((targets.size, depths.size))
    for row, depth in enumerate(targets):
        upper = int(np.clip(np.searchsorted(depths, depth), 1, depths.size - 1))
        span = depths[upper] - depths[upper - 1]
        w = float(np.clip((depth - depths[upper - 1]) / span, 0.0, 1.0))
        weights[row, upper - 1], weights[row, upper] = 1.0 - w, w
    return weights


def axis_points(extent_m: float, spacing_m: float) -> np.ndarray:
    """Return points at the centres of equal steps of at most ``spacing_m`` over an extent."""
    count = max(1, math.ceil(extent_m / spacing_m - 1e-9))
    return (np.arange(count) + 0.5) * (extent_m / count) - extent_m / 2.0


def patch_points(pose: Pose, gear_x_m: float, gear_y_m: float, length_m: float,
                 width_m: float, lateral_m, stress_pa, spacing_m: float):
    """Return the map coordinates (m) of a patch's points and the stress under each.

    Parameters
    ----------
    pose : Pose
        The body origin and yaw.
    gear_x_m, gear_y_m : float
        The gear's centre in the body frame (m).
    length_m, width_m : float
        Its contact patch (m).
    lateral_m : array_like
        Lateral offsets of the gear's profile from its centreline (m, increasing).
    stress_pa : array_like
        The profile's vertical stress at the map's depths (Pa), (n_depth, n_lateral).
    spacing_m : float
        Largest distance between points (m): half a map cell.

    Returns
    -------
    easting_m, northing_m : numpy.ndarray
        The points, (n_points,).
    stress_pa : numpy.ndarray
        Vertical stress under each point (Pa), (n_points, n_depth).
    """
    along = axis_points(length_m, spacing_m)
    across = axis_points(width_m, spacing_m)
    lateral = np.asarray(lateral_m, dtype=float)
    offsets = np.clip(across, lateral[0], lateral[-1])
    upper = np.clip(np.searchsorted(lateral, offsets), 1, lateral.size - 1)
    w = (offsets - lateral[upper - 1]) / (lateral[upper] - lateral[upper - 1])
    stress = np.asarray(stress_pa, dtype=float)
    under = (stress[:, upper - 1] * (1.0 - w) + stress[:, upper] * w).T      # (across, depth)
    x = np.repeat(gear_x_m + along, across.size)
    y = np.tile(gear_y_m + across, along.size)
    easting, northing = pose.place(x, y)
    return easting, northing, np.tile(under, (along.size, 1))
