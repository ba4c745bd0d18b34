"""Predicted stress at buried gauges while a running gear drives over them (no ROS).

The gear's position along the track comes from integrating the ground speed from the start of
the run; the stress at a gauge is the Frohlich sum (seed 000 eq. 14) of the gear's latest
contact patch at the gauge's offset along the track, lateral offset and depth. Used by the
comparator node and by the offline bag analysis, so both predict the same.
"""
import math

from soilcomp_ros.physics.stress import patch_profile


class Odometer:
    """Distance travelled along the track from ground-speed samples (m)."""

    def __init__(self):
        self.distance_m = 0.0
        self.stamp_s = None
        self.speed_mps = 0.0

    def add(self, stamp_s: float, speed_mps: float) -> None:
        """Integrate up to ``stamp_s`` (s) with the trapezoid rule; ignore steps back in time."""
        if self.stamp_s is not None:
            if stamp_s < self.stamp_s:
                return
            self.distance_m += 0.5 * (speed_mps + self.speed_mps) * (stamp_s - self.stamp_s)
        self.stamp_s, self.speed_mps = stamp_s, speed_mps

    def at(self, stamp_s: float) -> float:
        """Return the distance at ``stamp_s`` (s), extrapolated at the last speed (m)."""
        if self.stamp_s is None:
            return math.nan
        return self.distance_m + self.speed_mps * (stamp_s - self.stamp_s)


class GaugePredictor:
    """Predicts the vertical stress at each gauge of a layout under one running gear.

    Parameters
    ----------
    model : CompactionModel
        Builds the gear's contact patch from its load (the same model as the stress node).
    layout : GaugeLayout
        Gauges, their positions along the track and the gear that passes over them.
    window_m : float
        Predict only while the gear is this close to a gauge along the track (m); farther off
        the prediction is NaN (the gauge is not being passed).
    """

    def __init__(self, model, layout, window_m: float = 2.0):
        names = model.vehicle.gear_names
        if layout.gear not in names:
            raise ValueError(f"gauge layout {layout.name!r}: gear {layout.gear!r} is not a "
                             f"running gear of {model.vehicle.name!r} {names}")
        self.model, self.layout, self.window_m = model, layout, window_m
        self.gear_index = names.index(layout.gear)
        self.gear_x_m = model.vehicle.gears[self.gear_index].x_m
        self.sites = {s.calibration.gauge_id: s for s in layout.sites}
        self.odometer = Odometer()
        self._inputs = None
        self._patch = None

    def set_loads(self, total_n, lateral_shift_m, longitudinal_shift_m, inflation_pa) -> None:
        """Take the latest loads of all gears (as CompactionModel.patches takes them)."""
        self._inputs = (total_n, lateral_shift_m, longitudinal_shift_m, inflation_pa)
        self._patch = None

    def offset_m(self, gauge_id: str, stamp_s: float) -> float:
        """Return the gauge's position ahead of the gear's centre along the track (m)."""
        travelled = self.odometer.at(stamp_s)
        return self.sites[gauge_id].along_track_m - (travelled + self.gear_x_m)

    def predict(self, gauge_id: str, stamp_s: float, depth_m: float, lateral_m: float) -> float:
        """Return the predicted vertical stress at a gauge at ``stamp_s`` (Pa), NaN if none.

        Raises
        ------
        KeyError
            When ``gauge_id`` is not in the layout.
        ValueError
            When the latest loads give no contact patch.
        """
        dx = self.offset_m(gauge_id, stamp_s)
        if not abs(dx) <= self.window_m or self._inputs is None:
            return math.nan
        if self._patch is None:
            self._patch = self.model.patches(*self._inputs)[self.gear_index]
        profile = patch_profile(self._patch, [depth_m], [lateral_m],
                                self.model.concentration_factor, gauge_id, plane_x_m=dx)
        return float(profile.vertical_pa[0, 0])
