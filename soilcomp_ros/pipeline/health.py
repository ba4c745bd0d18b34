"""Health of one input stream (no ROS): received and rejected counts, last reason, rate, age.

The nodes publish it on /diagnostics, one status per input (as diagnostic_updater's
frequency and timestamp statuses do); the offline analysis turns the same counts into its
warnings, so that a replay and an offline run of one bag report alike. All times are sample
time (the stamps of the input), so a replay at any speed and the offline analysis measure the
same rate.
"""
from __future__ import annotations

import math
from collections import deque
from dataclasses import dataclass

OK, WARN, ERROR, STALE = 0, 1, 2, 3
"""Levels of diagnostic_msgs/DiagnosticStatus (STALE is reported last of all)."""

RATE_WINDOW_S = 2.0
"""Sample time the rate is measured over (s), or five expected periods when that is longer."""
MAX_STAMPS = 1000
"""Most stamps kept for the rate."""


@dataclass(frozen=True)
class Status:
    """One check's verdict: level, message and key values (str -> str or number)."""

    level: int
    message: str
    values: dict


class InputHealth:
    """Counts and rate of one input; :meth:`status` judges them.

    Parameters
    ----------
    name : str
        Input name used in messages, e.g. ``"imu"``.
    expected_hz : float
        Rate the input should arrive at, Hz of sample time; 0 leaves the rate unchecked.
    tolerance : float
        Relative deviation of the measured rate from ``expected_hz`` that is still OK.
    rejection_level : int
        Level of a review period with rejections (ERROR; WARN for samples that are ignored
        rather than lost, such as another vehicle's tire).
    """

    def __init__(self, name: str, expected_hz: float = 0.0, tolerance: float = 0.2,
                 rejection_level: int = ERROR) -> None:
        if not (math.isfinite(expected_hz) and expected_hz >= 0.0):
            raise ValueError(f"{name}: expected rate must be finite and >= 0, got "
                             f"{expected_hz!r}")
        if not (math.isfinite(tolerance) and 0.0 <= tolerance < 1.0):
            raise ValueError(f"{name}: rate tolerance must be in [0, 1), got {tolerance!r}")
        self.name, self.expected_hz, self.tolerance = name, expected_hz, tolerance
        self.rejection_level = rejection_level
        self.received = 0
        self.rejected = 0
        self.last_rejection = ""
        self._rejected_since_review = 0
        self._stamps: deque[float] = deque(maxlen=MAX_STAMPS)
        self._window_s = max(RATE_WINDOW_S, 5.0 / expected_hz) if expected_hz else RATE_WINDOW_S

    def accepted(self, stamp_s: float) -> None:
        """Count a sample that was used (stamp in s)."""
        self.received += 1
        self._stamps.append(stamp_s)

    def reject(self, reason: str) -> None:
        """Count a sample that was dropped, and why."""
        self.received += 1
        self.rejected += 1
        self._rejected_since_review += 1
        self.last_rejection = reason

    def reset(self) -> None:
        """Forget the stamps (the clock was reset); the counts stay."""
        self._stamps.clear()

    def rate_hz(self) -> float:
        """Rate of the samples accepted in the last window of sample time, Hz; NaN below 2.

        The window is ``RATE_WINDOW_S`` or five expected periods, whichever is longer, so a
        silence in it shows as a low rate.
        """
        stamps = self._stamps
        while len(stamps) > 2 and stamps[0] < stamps[-1] - self._window_s:
            stamps.popleft()
        if len(stamps) < 2 or stamps[-1] <= stamps[0]:
            return math.nan
        return (len(stamps) - 1) / (stamps[-1] - stamps[0])

    def status(self, now_s: float | None, timeout_s: float | None) -> Status:
        """Judge the input at sample time ``now_s`` (s; None when no clock has run yet).

        ERROR (``rejection_level``) while samples were rejected since the last call (the
        reason is the last one); STALE when no sample was accepted for ``timeout_s`` (s; None
        for an input that need not arrive at all); WARN when the rate is off ``expected_hz``
        by more than the tolerance; else OK. Counts and the last rejection are always among
        the values. Each call starts a new review period.
        """
        rate = self.rate_hz()
        values = {"received": self.received, "rejected": self.rejected,
                  "last_rejection": self.last_rejection, "rate_hz": rate,
                  "expected_rate_hz": self.expected_hz}
        fresh = self._rejected_since_review
        self._rejected_since_review = 0
        if fresh:
            return Status(self.rejection_level, f"{fresh} sample(s) rejected: "
                          f"{self.last_rejection}", values)
        if timeout_s is None:
            return Status(OK, f"{self.name}: nothing rejected", values)
        if not self._stamps:
            return Status(STALE, f"{self.name}: no valid sample received yet", values)
        age = math.nan if now_s is None else now_s - self._stamps[-1]
        if age > timeout_s:
            return Status(STALE, f"{self.name}: last valid sample is {age:.2f} s old "
                          f"(timeout {timeout_s:g} s)", values)
        if self.expected_hz and math.isfinite(rate) and \
                abs(rate - self.expected_hz) > self.tolerance * self.expected_hz:
            return Status(WARN, f"{self.name}: {rate:.3g} Hz, expected {self.expected_hz:g} Hz "
                          f"+- {100 * self.tolerance:g} %", values)
        return Status(OK, f"{self.name}: receiving", values)

    def warning(self) -> str:
        """Return the summary line of the rejections ("" when none)."""
        return rejection_warning(self.name, self.rejected, self.last_rejection)


def rejection_warning(name: str, rejected: int, last_reason: str) -> str:
    """Return the summary line of ``rejected`` samples of input ``name`` ("" when none).

    One text for the offline analysis (from the chain's counts) and for a recorded run (from
    the last /diagnostics of the input), so that both say the same.
    """
    if not rejected:
        return ""
    return f"{name}: {rejected} sample(s) rejected (last: {last_reason})"


class OutputHealth:
    """Counts of one output stream: published, degraded and not assessed, with the last reasons.

    :meth:`status` is WARN for a review period in which a sample was not assessed or
    degraded (naming the last reason), else OK; the counts are kept over the whole run.
    """

    def __init__(self, what: str) -> None:
        self.what = what
        self.published = self.degraded = self.not_assessed = 0
        self._period = {"not assessed": 0, "degraded": 0}
        self._reasons = {"not assessed": "", "degraded": ""}

    def add(self, degraded_reason: str = "", not_assessed_reason: str = "") -> None:
        """Count one published output and why it is degraded or not assessed ("" if not)."""
        self.published += 1
        for kind, reason in (("not assessed", not_assessed_reason),
                             ("degraded", degraded_reason)):
            if reason:
                self._period[kind] += 1
                self._reasons[kind] = reason
                break
        self.not_assessed += bool(not_assessed_reason)
        self.degraded += bool(degraded_reason) and not not_assessed_reason

    def status(self) -> Status:
        """Judge the outputs since the last call (see the class); start a new period."""
        values = {"published": self.published, "degraded": self.degraded,
                  "not_assessed": self.not_assessed}
        period, self._period = self._period, dict.fromkeys(self._period, 0)
        for kind, n in period.items():
            if n:
                return Status(WARN, f"{n} {self.what} {kind}: {self._reasons[kind]}", values)
        if not self.published:
            return Status(OK, f"no {self.what} yet", values)
        return Status(OK, f"{self.what} from fresh inputs", values)
