"""Input guards (no ROS): finite, in range, fresh, and time moving forward.

A guard never raises on bad data: it returns the reason a sample is unusable, so that the node
can drop it and report it on /diagnostics.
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
    backwards_s : float
        A stamp earlier than the last accepted one by more than this is rejected (s). A clock
        that is really reset (a bag replayed from its start) is not a sample going back in
        time: the node resets its state explicitly (:meth:`reset`) and says so.
    """

    name: str
    limits: dict
    timeout_s: float
    backwards_s: float = 0.0
    last_stamp_s: float = field(default=-math.inf, init=False)
    rejected: int = field(default=0, init=False)

    def check(self, stamp_s: float, values: dict) -> str | None:
        """Return why the sample at ``stamp_s`` (s) with ``values`` is unusable, or None."""
        reason = self.stamp_problem(stamp_s) or self.value_problem(values)
        if reason is None:
            self.last_stamp_s = max(self.last_stamp_s, stamp_s)
        else:
            self.rejected += 1
        return reason

    def stamp_problem(self, stamp_s: float) -> str | None:
        """Return why ``stamp_s`` (s) is unusable (not finite, or too far back), or None."""
        if not math.isfinite(stamp_s):
            return f"{self.name}: stamp is {stamp_s}"
        if stamp_s < self.last_stamp_s - self.backwards_s:
            return (f"{self.name}: stamp {stamp_s:.3f} s is {self.last_stamp_s - stamp_s:.3f} s "
                    f"before the last one (tolerance {self.backwards_s:g} s)")
        return None

    def value_problem(self, values: dict) -> str | None:
        """Return why ``values`` are unusable (not finite, outside their limits), or None."""
        for key, value in values.items():
            if not math.isfinite(value):
                return f"{self.name}: {key} is {value}"
            limit = self.limits.get(key)
            if limit is not None and not limit.low <= value <= limit.high:
                return (f"{self.name}: {key} = {value:g} outside the plausible range "
                        f"[{limit.low:g}, {limit.high:g}]")
        return None

    def reset(self) -> None:
        """Forget the last stamp (the clock was reset)."""
        self.last_stamp_s = -math.inf

    def staleness(self, now_s: float) -> str | None:
        """Return why the input is stale at node time ``now_s`` (s), or None when fresh."""
        if self.last_stamp_s == -math.inf:
            return f"{self.name}: no valid sample received yet"
        age = now_s - self.last_stamp_s
        if age > self.timeout_s:
            return (f"{self.name}: last valid sample is {age:.2f} s old "
                    f"(timeout {self.timeout_s:g} s)")
        return None
