"""Predicted stress at buried gauges while the vehicle drives over them (no ROS).

The vehicle's position along the track comes from integrating the ground speed from the start
of the run. The stress at a gauge is the Frohlich sum (seed 000 eq. 14) of the latest contact
patches of all running gears, each at its offset from the gauge along and across the track, so
a gauge under the left wheel line sees the front and then the rear tire pass. Used by the
comparator node and by the offline bag analysis, so both predict the same.
"""
import bisect
import heapq
import itertools
import math
from dataclasses import dataclass

import numpy as np

from soilcomp_ros.physics.stress import point_stress

PENDING_LIMIT = 20000
"""Readings kept waiting for speed and patches (90 s of nine gauges at 25 Hz); older are dropped."""
PATCH_HISTORY = 600
"""Contact patches kept for predicting late readings (60 s at the dynamics node's 10 Hz)."""


class Odometer:
    """Distance travelled along the track from ground-speed samples (m).

    Keeps the last ``history`` samples (5 min at 10 Hz by default) so that the distance at a
    past stamp is interpolated: readings of another topic may arrive well behind the speed.
    """

    def __init__(self, history: int = 3000):
        self.distance_m = 0.0
        self.stamp_s = None
        self.speed_mps = 0.0
        self._history = history
        self._stamps, self._distances = [], []

    def add(self, stamp_s: float, speed_mps: float) -> None:
        """Integrate up to ``stamp_s`` (s) with the trapezoid rule; ignore steps back in time."""
        if self.stamp_s is not None:
            if stamp_s < self.stamp_s:
                return
            self.distance_m += 0.5 * (speed_mps + self.speed_mps) * (stamp_s - self.stamp_s)
        self.stamp_s, self.speed_mps = stamp_s, speed_mps
        self._stamps.append(stamp_s)
        self._distances.append(self.distance_m)
        if len(self._stamps) > 2 * self._history:
            del self._stamps[:-self._history], self._distances[:-self._history]

    def at(self, stamp_s: float) -> float:
        """Return the distance at ``stamp_s`` (s), m; NaN before the first sample.

        Interpolated in the history when it is in the past, else extrapolated at the last speed.
        """
        if self.stamp_s is None:
            return math.nan
        if stamp_s >= self.stamp_s:
            return self.distance_m + self.speed_mps * (stamp_s - self.stamp_s)
        i = bisect.bisect_right(self._stamps, stamp_s)
        if i == 0:
            return self._distances[0]          # older than the history: its first distance
        t0, t1 = self._stamps[i - 1], self._stamps[i]
        d0, d1 = self._distances[i - 1], self._distances[i]
        return d0 + (d1 - d0) * (stamp_s - t0) / (t1 - t0) if t1 > t0 else d1


@dataclass(frozen=True)
class GaugeComparison:
    """One gauge reading beside the stress predicted at the gauge at its stamp (Pa)."""

    gauge_id: str
    stamp_s: float
    depth_m: float
    lateral_m: float
    measured_pa: float
    predicted_pa: float


class GaugePredictor:
    """Predicts the vertical stress at the gauges of a layout under the whole vehicle.

    Parameters
    ----------
    model : CompactionModel
        The vehicle and the concentration factor (the same model as the stress node).
    layout : GaugeLayout
        Gauges, their positions along the track, and the running gear whose centreline their
        lateral offsets are measured from.
    window_m : float
        A running gear contributes while it is this close to the gauge along the track (m);
        with none that close the prediction is NaN (the gauge is not being passed).
    """

    def __init__(self, model, layout, window_m: float = 2.0):
        names = model.vehicle.gear_names
        if layout.gear not in names:
            raise ValueError(f"gauge layout {layout.name!r}: gear {layout.gear!r} is not a "
                             f"running gear of {model.vehicle.name!r} {names}")
        self.model, self.layout, self.window_m = model, layout, window_m
        gears = model.vehicle.gears
        self.gear_x_m = np.array([g.x_m for g in gears])
        self.gear_y_m = np.array([g.y_m for g in gears])
        self.reference_y_m = gears[names.index(layout.gear)].y_m
        self.sites = {s.calibration.gauge_id: s for s in layout.sites}
        self.odometer = Odometer()
        self._patch_stamps, self._patches = [], []   # contact patches by stamp
        self._pending = []             # heap of (stamp_s, arrival, reading)
        self._arrivals = itertools.count()
        self.dropped = 0               # readings that waited too long (PENDING_LIMIT)

    def set_patches(self, patches, stamp_s: float = -math.inf) -> list:
        """Take the contact patches of all gears (gear order) valid from ``stamp_s`` (s).

        A reading is predicted from the latest patches at or before its stamp (the first ones
        when it is older), so the result does not depend on the order topics arrive in.
        Returns the comparisons these patches complete.
        """
        if self._patch_stamps and stamp_s < self._patch_stamps[-1]:
            self._patch_stamps, self._patches = [], []       # clock jumped back: start afresh
        self._patch_stamps.append(stamp_s)
        self._patches.append(patches)
        if len(self._patch_stamps) > 2 * PATCH_HISTORY:
            del self._patch_stamps[:-PATCH_HISTORY], self._patches[:-PATCH_HISTORY]
        return self._resolve()

    def _slot_at(self, stamp_s: float) -> int:
        """Return the index of the patches valid at ``stamp_s`` (the first ones when older)."""
        return max(bisect.bisect_right(self._patch_stamps, stamp_s) - 1, 0)

    def predict(self, gauge_id: str, stamp_s: float, depth_m: float, lateral_m: float) -> float:
        """Return the predicted vertical stress at a gauge at ``stamp_s`` (Pa), NaN if none.

        ``lateral_m`` is the gauge's offset from the layout gear's centreline (m, + left).

        Raises
        ------
        KeyError
            When ``gauge_id`` is not in the layout.
        """
        return float(self._predict([(gauge_id, stamp_s, depth_m, lateral_m)])[0])

    def _predict(self, readings) -> np.ndarray:
        """Return the predicted stress (Pa) at readings (gauge_id, stamp_s, depth_m, lateral_m).

        The gears near each reading are summed by Frohlich, all readings that share a set of
        patches and a gear in one call; NaN where no gear is within the window or no patches
        have arrived.
        """
        n = len(readings)
        if not self._patches:
            return np.full(n, math.nan)
        along = np.array([self.sites[r[0]].along_track_m - self.odometer.at(r[1])
                          for r in readings])
        depth = np.array([r[2] for r in readings])
        dx = along[:, None] - self.gear_x_m[None, :]
        dy = self.reference_y_m + np.array([r[3] for r in readings])[:, None] - self.gear_y_m
        near = np.abs(dx) <= self.window_m
        slots = np.array([self._slot_at(r[1]) for r in readings])
        predicted = np.where(near.any(axis=1), 0.0, math.nan)
        v = self.model.concentration_factor
        for slot in np.unique(slots[near.any(axis=1)]):
            patches = self._patches[slot]
            for gear in range(len(patches)):
                rows = np.flatnonzero((slots == slot) & near[:, gear])
                if rows.size:
                    predicted[rows] += point_stress(patches[gear], dx[rows, gear],
                                                    dy[rows, gear], depth[rows], v)[0]
        return predicted

    def reading(self, gauge_id: str, stamp_s: float, depth_m: float, lateral_m: float,
                measured_pa: float) -> list:
        """Take a gauge reading; return the comparisons that are now complete.

        A reading waits until a ground-speed sample and patches at or after its stamp have
        arrived, so that its distance is interpolated and its patches are those valid at its
        stamp, whatever order the topics arrive in.

        Raises
        ------
        KeyError
            When ``gauge_id`` is not in the layout.
        """
        if gauge_id not in self.sites:
            raise KeyError(gauge_id)
        heapq.heappush(self._pending, (stamp_s, next(self._arrivals),
                                      (gauge_id, stamp_s, depth_m, lateral_m, measured_pa)))
        if len(self._pending) > PENDING_LIMIT:     # no speed or no patches for a long time
            heapq.heappop(self._pending)
            self.dropped += 1
        return self._resolve()

    def speed(self, stamp_s: float, speed_mps: float) -> list:
        """Take a ground-speed sample (m/s); return the comparisons that are now complete."""
        self.odometer.add(stamp_s, speed_mps)
        return self._resolve()

    def _resolve(self) -> list:
        if self.odometer.stamp_s is None or not self._patch_stamps:
            return []
        known = min(self.odometer.stamp_s, self._patch_stamps[-1])
        ready = []
        while self._pending and self._pending[0][0] <= known:
            ready.append(heapq.heappop(self._pending)[2])
        if not ready:
            return []
        predicted = self._predict(ready)
        return [GaugeComparison(*r, float(p)) for r, p in zip(ready, predicted, strict=True)]
