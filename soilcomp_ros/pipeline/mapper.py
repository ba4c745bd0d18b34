"""The field map's stage of the chain (no ROS): fixes, heading, patches and stress into the map.

The map node and the offline chain both run a :class:`FieldMapper`, so that a bag mapped live
and offline gives equal cells. What it takes:

* ``vehicle/fix`` (NavSatFix): the GNSS antenna's WGS 84 position. Refused (counted, with the
  reason, on the ``fix`` health): no fix (status STATUS_NO_FIX), a position that is not
  finite, and a fix farther than ``max_field_distance`` from the map's worked cells (from its
  origin before any), the fix of another field. The first accepted fix of a run without a map
  file makes the map: its CRS is the UTM zone of that fix unless ``crs`` names one.
* ``vehicle/heading`` (QuaternionStamped): the yaw of travel in ENU.
* the contact patches of a sample (:class:`~soilcomp_ros.pipeline.chain.Estimate`): each gear's
  patch length and width.
* the stress profiles of the same sample (same stamp, :class:`StressEstimate`): each gear's
  sigma_z across its width, at the map's depths (interpolated linearly in depth).

A sample is mapped at its stamp t with the antenna position and the yaw interpolated linearly
between the fixes (and headings) on either side of t, when those are at most ``max_gap`` apart:
a longer gap is a GNSS outage, and the samples in it are not mapped (the map keeps the gap;
the verdicts go on, and the counts say so). A sample waits until a fix and a heading stamped
at t or later have come, or until samples stamped more than ``max_gap`` after it have come
without one; so the map depends on the stamps alone, not on the order the topics arrive in.
Each gear's patch is placed at the gear's position in the body frame (the antenna at
``antenna_x_m``, ``antenna_y_m`` in it), turned by the yaw (:mod:`soilcomp_ros.mapping.footprint`).
"""
from __future__ import annotations

import math
from bisect import bisect_left
from collections import Counter
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from soilcomp_ros.mapping.field_map import FieldMap
from soilcomp_ros.mapping.footprint import body_pose, depth_weights, patch_points
from soilcomp_ros.physics.soil_memory import CompressionLine
from soilcomp_ros.pipeline.health import OK, WARN, InputHealth, Status

STATUS_NO_FIX = -1
"""sensor_msgs/NavSatStatus.STATUS_NO_FIX (STATUS_UNKNOWN, -2, is taken as a position)."""
PENDING_LIMIT = 1000
"""Most samples kept waiting for a position (100 s at 10 Hz); the oldest then go unmapped."""
PAIR_WAIT_S = 10.0
"""A sample's patches wait this long (s of stamps) for its profiles, and its profiles for its
patches: they come from two nodes, in either order."""
GNSS_HISTORY_S = 100.0
"""Fixes and headings kept for samples that come later than they do (s of stamps): behind a
busy graph the samples lag the GNSS topics, which the player or the receiver sends directly."""
NO_POSITION = "no position (GNSS outage or no fix)"
NO_HEADING = "no heading"
UNMAPPED_KEYS = {NO_POSITION: "no_position", NO_HEADING: "no_heading"}
"""Key of each reason's count in :meth:`FieldMapper.run_counts` (and on /diagnostics)."""


def stamp_of(header) -> float:
    """Header stamp in s (rclpy or rosbags messages)."""
    return header.stamp.sec + header.stamp.nanosec * 1e-9


@dataclass(frozen=True)
class MapSettings:
    """How a FieldMapper maps (SI units; the map node's parameters of the same names).

    ``field``: the field's name; ``crs``: "" for the UTM zone of the first fix; ``cell_m``;
    ``depth_step_m``: spacing of the map's depths from ``min_depth_m`` to the profiles' deepest;
    ``classes``: risk classes name; ``pass_gap_s``; ``max_gap_s``: longest gap between two fixes
    (or headings) a sample is interpolated across; ``max_field_distance_m``;
    ``antenna_x_m``, ``antenna_y_m``: the antenna in the body frame.
    """

    field: str = "field"
    crs: str = ""
    cell_m: float = 0.5
    depth_step_m: float = 0.1
    min_depth_m: float = 0.3
    classes: str = "terranimo"
    pass_gap_s: float = 10.0
    max_gap_s: float = 1.0
    max_field_distance_m: float = 1000.0
    antenna_x_m: float = 0.0
    antenna_y_m: float = 0.0


def map_depths(profile_depths_m, min_depth_m: float, step_m: float) -> np.ndarray:
    """Return the map's depths (m): ``min_depth_m`` and every ``step_m`` deeper, to the deepest."""
    deepest = float(np.max(profile_depths_m))
    if min_depth_m > deepest:
        raise ValueError(f"risk_min_depth {min_depth_m!r} m is below the deepest profile "
                         f"depth ({deepest:g} m)")
    count = math.floor((deepest - min_depth_m) / step_m + 1e-9) + 1
    return np.round(min_depth_m + step_m * np.arange(count), 9)


class _Series:
    """Stamped values of one input, in stamp order, interpolated between neighbours."""

    def __init__(self, wrap: bool = False) -> None:
        self.t: list[float] = []
        self.values: list[tuple] = []
        self.wrap = wrap

    def add(self, t: float, value: tuple) -> None:
        i = bisect_left(self.t, t)
        self.t.insert(i, t)
        self.values.insert(i, value)

    def at(self, t: float, max_gap_s: float):
        """Return the value at t, interpolated; "later" or None when it cannot be (yet).

        "later": no value stamped at t or later has come; None: no value before t, or the two
        around t are farther apart than ``max_gap_s``.
        """
        i = bisect_left(self.t, t)
        if i == len(self.t):
            return "later"
        if self.t[i] == t:
            return self.values[i]
        if i == 0 or self.t[i] - self.t[i - 1] > max_gap_s:
            return None
        w = (t - self.t[i - 1]) / (self.t[i] - self.t[i - 1])
        a, b = np.asarray(self.values[i - 1]), np.asarray(self.values[i])
        step = b - a
        if self.wrap:
            step = (step + math.pi) % (2.0 * math.pi) - math.pi
        return tuple(a + w * step)

    def forget_before(self, t: float) -> None:
        """Drop all but the last value stamped before t."""
        i = bisect_left(self.t, t) - 1
        if i > 0:
            del self.t[:i], self.values[:i]


class FieldMapper:
    """Builds a FieldMap from the chain's samples and the GNSS inputs (module docstring).

    Parameters
    ----------
    model : CompactionModel
        The vehicle (gear positions), the profiles' depth grid and the soil (Pc, compression).
    settings : MapSettings
        How to map.
    field_map : FieldMap, optional
        A map to continue (:meth:`FieldMap.load`); None starts one at the first fix.

    Raises
    ------
    ValueError
        The soil has no precompression-stress profile, or the depths do not fit the profiles.
    """

    def __init__(self, model, settings: MapSettings, field_map: FieldMap | None = None) -> None:
        if model.strength is None:
            raise ValueError(f"soil {model.soil.name!r} has no precompression-stress profile: "
                             "no field map")
        self.settings = settings
        self.gears = [(g.name, g.x_m, g.y_m) for g in model.vehicle.gears]
        self.depths_m = map_depths(model.depths_m, settings.min_depth_m, settings.depth_step_m)
        self._weights = depth_weights(model.depths_m, self.depths_m)
        self.pc0_pa = model.strength.at(self.depths_m)
        self.compression = CompressionLine.of(model.soil)
        self.map = field_map
        if field_map is not None:
            field_map.start_track()
        self.fix_health = InputHealth("fix")
        self.heading_health = InputHealth("heading")
        self._fixes, self._headings = _Series(), _Series(wrap=True)
        self._patches: dict[float, list | None] = {}
        self._profiles: dict[float, object] = {}
        self._pending: list[tuple[float, list]] = []
        self._latest_s = -math.inf
        self._give_up_s = -math.inf
        self.mapped = 0
        self.cells_loaded = 0
        self.unmapped: Counter = Counter()
        self._period: Counter = Counter()
        self.longest_outage_s = 0.0

    def expected(self) -> dict:
        """Return what a map file must have to be continued here (FieldMap.load keywords)."""
        return {"cell_m": self.settings.cell_m, "depths_m": self.depths_m,
                "pc0_pa": self.pc0_pa, "pass_gap_s": self.settings.pass_gap_s}

    # --- inputs ------------------------------------------------------------------------------
    def fix(self, msg) -> None:
        """Take a NavSatFix (the antenna's WGS 84 position)."""
        t, lat, lon = stamp_of(msg.header), msg.latitude, msg.longitude
        if msg.status.status == STATUS_NO_FIX:
            return self.fix_health.reject(f"status {msg.status.status}: no fix")
        if not (math.isfinite(lat) and math.isfinite(lon) and math.isfinite(t)):
            return self.fix_health.reject(f"latitude {lat!r}, longitude {lon!r} deg")
        if self.map is None:
            s = self.settings
            self.map = FieldMap.at_fix(s.field, lat, lon, s.crs, cell_m=s.cell_m,
                                       depths_m=self.depths_m, pc0_pa=self.pc0_pa,
                                       compression=self.compression, pass_gap_s=s.pass_gap_s,
                                       epoch_s=math.floor(t))
            self.map.start_track()
        easting, northing = self.map.projection.to_metres(lat, lon)
        distance = self.map.distance_m(easting, northing)
        if distance > self.settings.max_field_distance_m:
            return self.fix_health.reject(
                f"fix {distance:.0f} m from field {self.map.field!r} (max_field_distance "
                f"{self.settings.max_field_distance_m:g} m): another field?")
        self.fix_health.accepted(t)
        self._fixes.add(t, (easting, northing))
        self._resolve()

    def heading(self, msg) -> None:
        """Take a QuaternionStamped (yaw of travel in ENU; roll and pitch are ignored)."""
        t, q = stamp_of(msg.header), msg.quaternion
        yaw = math.atan2(2.0 * (q.w * q.z + q.x * q.y), 1.0 - 2.0 * (q.y * q.y + q.z * q.z))
        if not (math.isfinite(yaw) and math.isfinite(t)):
            return self.heading_health.reject(f"quaternion {q.x}, {q.y}, {q.z}, {q.w}")
        self.heading_health.accepted(t)
        self._headings.add(t, (yaw,))
        self._resolve()

    def patches(self, estimate) -> None:
        """Take a sample's Estimate (its patches' length and width, m)."""
        self._patches[estimate.stamp_s] = None if estimate.patches is None else \
            [(p.length_m, p.width_m) for p in estimate.patches]
        self._pair(estimate.stamp_s)

    def stress(self, stress) -> None:
        """Take the sample's StressEstimate; it is mapped once its position is known."""
        self._profiles[stress.stamp_s] = stress
        self._pair(stress.stamp_s)

    def _pair(self, t: float) -> None:
        """Queue sample t once its patches and its profiles have both come (in either order)."""
        if t not in self._patches or t not in self._profiles:
            for waiting in (self._patches, self._profiles):
                for old in [s for s in waiting if s < t - PAIR_WAIT_S]:
                    del waiting[old]                     # the other half never came
            return
        patches, stress = self._patches.pop(t), self._profiles.pop(t)
        if stress.not_assessed_reason or patches is None:
            return
        profiles = stress.profiles[:len(self.gears)]
        work = [(patch, p.lateral_m, self._weights @ p.vertical_pa)
                for patch, p in zip(patches, profiles, strict=True)]
        self._pending.append((t, work))
        self._latest_s = max(self._latest_s, t)
        if len(self._pending) > PENDING_LIMIT:
            self._count(NO_POSITION, self._pending.pop(0)[0])
        self._resolve()

    def flush(self) -> None:
        """Map or give up every waiting sample (the end of a run)."""
        self._resolve(final=True)

    def give_up_before(self, t_s: float) -> None:
        """Map or give up the samples stamped before ``t_s`` (s) that still wait.

        Live, a sample waits for a later fix and heading while the clock is within
        ``max_gap`` of its stamp, no longer (the map node calls this with its clock).
        """
        self._give_up_s = max(self._give_up_s, t_s)
        self._resolve()

    # --- mapping -----------------------------------------------------------------------------
    def _resolve(self, final: bool = False) -> None:
        gap = self.settings.max_gap_s
        while self._pending:
            t, work = self._pending[0]
            position = self._fixes.at(t, gap)
            yaw = self._headings.at(t, gap)
            if "later" in (position, yaw) and not final and self._latest_s <= t + gap \
                    and t >= self._give_up_s:
                return                                      # wait for the fix or heading
            self._pending.pop(0)
            if position is None or position == "later":
                self._count(NO_POSITION, t)
            elif yaw is None or yaw == "later":
                self._count(NO_HEADING, t)
            else:
                self._map(t, position, yaw[0], work)
        for series in (self._fixes, self._headings):
            if series.t:        # samples come in stamp order: none will need what is older
                needed = self._pending[0][0] if self._pending else self._latest_s
                series.forget_before(max(needed - gap, series.t[-1] - GNSS_HISTORY_S))

    def _count(self, reason: str, t: float) -> None:
        self.unmapped[reason] += 1
        self._period[reason] += 1
        previous = self._fixes.t[bisect_left(self._fixes.t, t) - 1] \
            if self._fixes.t and self._fixes.t[0] < t else None
        if previous is not None:
            self.longest_outage_s = max(self.longest_outage_s, t - previous)

    def _map(self, t: float, position, enu_yaw: float, work) -> None:
        s, field_map = self.settings, self.map
        yaw = field_map.projection.grid_yaw(enu_yaw)
        pose = body_pose(position[0], position[1], yaw, s.antenna_x_m, s.antenna_y_m)
        points = [patch_points(pose, x, y, length, width, lateral, stress, s.cell_m / 2.0)
                  for (_, x, y), ((length, width), lateral, stress) in zip(self.gears, work,
                                                                          strict=True)
                  if length > 0.0 and width > 0.0]
        if points:
            easting, northing, stress = (np.concatenate(a) for a in zip(*points, strict=True))
            self.cells_loaded += field_map.mark(t, easting, northing, stress)
        field_map.add_to_track(t, pose.easting_m, pose.northing_m)
        self.mapped += 1

    # --- health ------------------------------------------------------------------------------
    def status(self) -> Status:
        """Return the mapping's check: WARN for a period with samples not mapped (and why)."""
        values = {"not_mapped": sum(self.unmapped.values()),
                  "cells": 0 if self.map is None else self.map.cells().passes.size,
                  **self.run_counts()}
        period, self._period = self._period, Counter()
        if period:
            reasons = ", ".join(f"{n} {reason}" for reason, n in period.items())
            return Status(WARN, f"samples not mapped: {reasons}; verdicts go on without "
                          "position", values)
        if self.map is None:
            return Status(OK, "no fix yet: no map", values)
        return Status(OK, f"mapping field {self.map.field!r} in {self.map.crs}", values)

    def warnings(self) -> list[str]:
        """Return the summary's warnings about the samples not mapped (see unmapped_warnings).

        None without any fix: a run without GNSS has no map, and nothing is missing from it.
        """
        return [] if self.map is None else unmapped_warnings(self.run_counts())

    def run_counts(self) -> dict:
        """Return the run's counts: samples mapped, not mapped by reason, the longest outage."""
        return {"mapped": self.mapped, "longest_outage_s": self.longest_outage_s,
                **{key: self.unmapped[reason] for reason, key in UNMAPPED_KEYS.items()}}


def unmapped_warnings(counts: dict) -> list[str]:
    """Return one summary line per reason samples went unmapped (FieldMapper.run_counts).

    One text for the offline analysis (from the mapper) and a replay (from the counts the map
    node writes into its field-map file), so that both say the same.
    """
    total = counts["mapped"] + sum(counts[key] for key in UNMAPPED_KEYS.values())
    return [f"{counts[key]} of {total} samples not mapped: {reason} (longest gap "
            f"{counts['longest_outage_s']:.1f} s); their verdicts stand, without position"
            for reason, key in UNMAPPED_KEYS.items() if counts[key]]


def open_mapper(model, settings: MapSettings, field_map_path: str = "") -> FieldMapper:
    """Return a FieldMapper continuing the map file ``field_map_path`` when it exists.

    Raises
    ------
    ValueError
        (FieldMapError) the file is of another field, CRS, cell size, depths or soil; or the
        soil cannot be mapped.
    """
    mapper = FieldMapper(model, settings)
    if field_map_path and Path(field_map_path).exists():
        mapper = FieldMapper(model, settings, FieldMap.load(
            field_map_path, settings.field, settings.crs, **mapper.expected()))
    return mapper
