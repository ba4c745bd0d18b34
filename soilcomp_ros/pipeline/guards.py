"""Input guards for the nodes (no rclpy): finite, in range, fresh, and time moving forward.

A guard never raises on bad data: it returns the reason a sample is unusable, so that the node
can drop or flag it and report on /diagnostics.
"""
import math
from dataclasses import dataclass, field


@dataclass(frozen=True)
class Limits:
    """Plausible range of one input value (SI units of that value)."""

    low: float
    high: float


@dataclass
class InputGuard:
    """Checks the samples of one input topic.

    Parameters
    ----------
    name : str
        Input name used in the reasons, e.g. ``"imu"``.
    limits : dict of str to Limits
        Plausible range per value name.
    timeout_s : float
        A sample older than this (node clock minus sample stamp) is stale (s).
    jump_s : float
        A stamp this far behind the last one is a clock jump (a bag replay looping, a clock
        reset): the guard starts afresh instead of rejecting everything after it (s).
    """

    name: str
    limits: dict
    timeout_s: float
    jump_s: float = 1.0
    last_stamp_s: float = field(default=-math.inf, init=False)
    rejected: int = field(default=0, init=False)
    clock_jumps: int = field(default=0, init=False)

    def check(self, stamp_s: float, values: dict) -> str | None:
        """Return why the sample at ``stamp_s`` (s) with ``values`` is unusable, or None.

        A clock jump backwards by more than ``jump_s`` is accepted (and counted in
        ``clock_jumps``); a smaller step backwards is rejected as out of order.
        """
        if stamp_s < self.last_stamp_s - self.jump_s:
            self.clock_jumps += 1
            self.last_stamp_s = -math.inf
        reason = self._reason(stamp_s, values)
        if reason is None:
            self.last_stamp_s = stamp_s
        else:
            self.rejected += 1
        return reason

    def _reason(self, stamp_s, values):
        if stamp_s < self.last_stamp_s:
            return (f"{self.name}: time went backwards by {self.last_stamp_s - stamp_s:.3f} s "
                    f"(stamp {stamp_s:.3f} s)")
        for key, value in values.items():
            if not math.isfinite(value):
                return f"{self.name}: {key} is {value}"
            limit = self.limits.get(key)
            if limit is not None and not limit.low <= value <= limit.high:
                return (f"{self.name}: {key} = {value:g} outside the plausible range "
                        f"[{limit.low:g}, {limit.high:g}]")
        return None

    def staleness(self, now_s: float) -> str | None:
        """Return why the input is stale at node time ``now_s`` (s), or None when fresh."""
        if self.last_stamp_s == -math.inf:
            return f"{self.name}: no valid sample received yet"
        age = now_s - self.last_stamp_s
        if age > self.timeout_s:
            return (f"{self.name}: last valid sample is {age:.2f} s old "
                    f"(timeout {self.timeout_s:g} s)")
        return None
