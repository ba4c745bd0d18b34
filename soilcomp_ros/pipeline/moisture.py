"""Soil strength from live soil-moisture readings (no ROS): the Pc of the suction measured.

Where the soil description's Pc is a pedotransfer function of matric suction (Severiano et al.
2013, Schjonning and Lamande 2018), a soil/moisture reading (soilcomp_ros/msg/SoilMoisture:
matric suction, or volumetric water content read through the soil's van Genuchten (1980)
water retention curve, per depth) gives the Pc profile at the suction measured: Pc at each
probe's depth, linear between them, held beyond the shallowest and the deepest. A reading out
of range (a suction outside [min_suction, max_suction], a water content outside the curve, a
depth that is not), or one that the soil cannot use (its Pc is a table), is rejected and
counted; when the last valid reading is older than ``timeout_s`` of sample time, Pc is the soil
description's again. The comparator (the verdict) and the advisor take the same readings.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from soilcomp_ros.physics.soil import Soil, StrengthProfile
from soilcomp_ros.pipeline.guards import InputGuard
from soilcomp_ros.pipeline.health import ERROR, OK, STALE, WARN, InputHealth, Status

MAX_PROBE_DEPTH_M = 2.0
"""Deepest plausible moisture probe, m."""


@dataclass(frozen=True)
class MoistureLimits:
    """Plausible readings and their timeout (SI: Pa, s)."""

    min_suction_pa: float = 1e3
    max_suction_pa: float = 1.5e6
    timeout_s: float = 900.0
    backwards_s: float = 0.0


def _stamp(header) -> float:
    return header.stamp.sec + header.stamp.nanosec * 1e-9


class MoistureStrength:
    """The Pc profile the latest valid soil-moisture reading gives, else the described one.

    Parameters
    ----------
    soil : Soil
        The soil description: its pedotransfer function, water retention and own Pc.
    limits : MoistureLimits
        Plausible suctions and the timeout of a reading.
    """

    NAME = "soil_moisture"

    def __init__(self, soil: Soil, limits: MoistureLimits = MoistureLimits()) -> None:
        self.soil, self.limits = soil, limits
        self.model = soil.pedotransfer_model
        try:
            self.described = soil.strength_profile()
        except ValueError:
            self.described = None
        # readings a soil cannot use are ignored, not lost: a warning, not an error
        self.health = InputHealth(self.NAME, rejection_level=ERROR if self.model else WARN)
        self.guard = InputGuard(self.NAME, {}, limits.timeout_s, limits.backwards_s)
        self._live: tuple[float, StrengthProfile, np.ndarray] | None = None

    def reading(self, msg) -> str | None:
        """Take a SoilMoisture message (header, depths, matric_suction, water_content).

        Returns
        -------
        str or None
            Why the reading was rejected, or None when it was taken.
        """
        stamp = _stamp(msg.header)
        try:
            problem = self.guard.stamp_problem(stamp)
            if problem:
                raise ValueError(problem)
            suction, profile = self._parse(msg)
        except ValueError as err:
            self.guard.rejected += 1
            self.health.reject(str(err))
            return str(err)
        self.guard.last_stamp_s = max(self.guard.last_stamp_s, stamp)
        self.health.accepted(stamp)
        self._live = (stamp, profile, suction)
        return None

    def _parse(self, msg) -> tuple[np.ndarray, StrengthProfile]:
        """Return the suction per depth (Pa) of a reading and its Pc profile.

        Raises
        ------
        ValueError
            Why the reading is unusable.
        """
        name = self.NAME
        if self.model is None:
            raise ValueError(f"{name}: the soil description's Pc is a table, not a function of "
                             "matric suction: readings not used")
        depths = np.asarray(msg.depths, dtype=float)
        suction = np.array(msg.matric_suction, dtype=float)
        water = np.asarray(msg.water_content, dtype=float)
        if not depths.size or suction.shape != depths.shape or water.shape != depths.shape:
            raise ValueError(f"{name}: {depths.size} depths, {suction.size} suctions and "
                             f"{water.size} water contents: one of each per depth expected")
        if not (np.all(np.isfinite(depths)) and depths.min() >= 0.0
                and depths.max() <= MAX_PROBE_DEPTH_M and np.all(np.diff(depths) > 0.0)):
            raise ValueError(f"{name}: depths {depths.tolist()} m must be increasing within "
                             f"[0, {MAX_PROBE_DEPTH_M:g}] m")
        measured = np.isfinite(suction)
        from_water = ~measured & np.isfinite(water)
        if not np.all(measured | from_water):
            i = int(np.flatnonzero(~(measured | from_water))[0])
            raise ValueError(f"{name}: neither suction nor water content at {depths[i]:g} m")
        if from_water.any():
            retention = self.soil.water_retention
            if retention is None:
                raise ValueError(f"{name}: water content at {depths[from_water].tolist()} m, "
                                 "but the soil description has no water retention curve")
            try:
                suction[from_water] = retention.suction_pa(water[from_water])
            except ValueError as err:
                raise ValueError(f"{name}: {err}") from None
        low, high = self.limits.min_suction_pa, self.limits.max_suction_pa
        outside = (suction < low) | (suction > high)
        if outside.any():
            i = int(np.flatnonzero(outside)[0])
            raise ValueError(f"{name}: matric suction {suction[i] / 1e3:.3g} kPa at "
                             f"{depths[i]:g} m outside the plausible range "
                             f"[{low / 1e3:g}, {high / 1e3:g}] kPa")
        try:
            return suction, self.soil.strength_at_suction(suction, depths)
        except ValueError as err:
            raise ValueError(f"{name}: {err}") from None

    def strength(self, now_s: float | None) -> StrengthProfile | None:
        """Return the Pc profile at sample time ``now_s`` (s): live while fresh, else described."""
        if self._live is None or now_s is None or not math.isfinite(now_s) \
                or now_s - self._live[0] > self.limits.timeout_s:
            return self.described
        return self._live[1]

    def suction(self, now_s: float | None) -> np.ndarray | None:
        """Return the suctions (Pa) of the live reading at ``now_s``, None when not live."""
        return None if self.strength(now_s) is self.described else self._live[2]

    def status(self, now_s: float | None) -> Status:
        """Judge the input at sample time ``now_s`` (s) and say which Pc is in use.

        ERROR while readings were rejected since the last call (WARN for a soil that cannot
        use them), STALE without a fresh reading (Pc from the soil description), else OK.
        """
        if self.model is None:
            status = self.health.status(now_s, None)
            message = status.message if status.level else \
                f"{self.NAME}: Pc from the soil description's table"
            return Status(status.level, message, status.values)
        status = self.health.status(now_s, self.limits.timeout_s)
        live = self.suction(now_s)
        if live is None:
            if status.level == OK:                     # no sample time to judge the age by
                return Status(STALE, f"{self.NAME}: no fresh reading: Pc from the soil "
                              "description", status.values)
            return Status(status.level, f"{status.message}: Pc from the soil description",
                          status.values)
        text = ", ".join(f"{h / 1e3:.3g} kPa" for h in live)
        return Status(status.level, f"{status.message}: Pc from matric suction {text} "
                      f"({self.model})", status.values)

    def set_timeout(self, timeout_s: float) -> None:
        """Take a new timeout (s)."""
        self.limits = MoistureLimits(self.limits.min_suction_pa, self.limits.max_suction_pa,
                                     timeout_s, self.limits.backwards_s)
        self.guard.timeout_s = timeout_s

    def reset(self) -> None:
        """Forget the readings (the clock was reset)."""
        self.guard.reset()
        self.health.reset()
        self._live = None
