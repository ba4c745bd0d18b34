"""Rolling counters of a sender (scan counters, frame counters): repeats, regressions, jumps.

A sender counts 0, 1, ..., modulus - 1, 0, ... and a receiver reads it now and then. Between
two reads the counter may stand still (read again before the sender moved: ``REPEATED``) or
advance by 1 to ``max_step`` (``NEXT``). Anything else is a discontinuity: the counter went
back (it moved more than half the circle ahead, taken as a step backwards: ``BACKWARD``) or
jumped further ahead (``JUMP``). A discontinuous value is refused, but remembered: when the
value after it continues it, the sender restarted or re-synchronised and that value is
accepted as ``NEXT``; when the value after it continues the last accepted one instead, the odd
value was a one-off and the sequence goes on.
"""

from __future__ import annotations

from enum import Enum


class CounterStep(Enum):
    """How a counter value follows the last accepted one."""

    NEXT = "next"
    REPEATED = "repeated"
    BACKWARD = "backward"
    JUMP = "jump"


class RollingCounter:
    """Follow the wrapping counter of one sender.

    Parameters
    ----------
    modulus : int
        Number of counter values (65536 for a 16-bit counter), at least 4.
    max_step : int
        Largest advance between two reads that is accepted, 1 <= max_step < modulus / 2.
    """

    def __init__(self, *, modulus: int, max_step: int) -> None:
        if not (isinstance(modulus, int) and modulus >= 4):
            raise ValueError(f"modulus must be an int >= 4, got {modulus!r}")
        if not (isinstance(max_step, int) and 1 <= max_step < modulus // 2):
            raise ValueError(f"max_step must be an int in 1..{modulus // 2 - 1}, got {max_step!r}")
        self.modulus = modulus
        self.max_step = max_step
        self.last: int | None = None
        self._refused: int | None = None

    def reset(self) -> None:
        """Forget the sequence (the sender's link was lost): the next value is accepted."""
        self.last = self._refused = None

    def step(self, value: int) -> CounterStep:
        """Classify ``value`` (0..modulus-1) and accept it when it is ``NEXT``.

        Returns
        -------
        CounterStep
            ``NEXT`` (accepted; also the first value and a confirmed restart), ``REPEATED``
            (the last accepted or the last refused value again), ``BACKWARD`` or ``JUMP``
            (refused).
        """
        if self.last is None or self._follows(self.last, value) or (
            self._refused is not None and self._follows(self._refused, value)
        ):
            self.last, self._refused = value, None
            return CounterStep.NEXT
        if value in (self.last, self._refused):
            return CounterStep.REPEATED
        self._refused = value
        ahead = (value - self.last) % self.modulus
        return CounterStep.BACKWARD if ahead > self.modulus // 2 else CounterStep.JUMP

    def _follows(self, previous: int, value: int) -> bool:
        return 1 <= (value - previous) % self.modulus <= self.max_step
