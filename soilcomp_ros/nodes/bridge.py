"""What the four sensor bridges share: reader thread -> queue -> guard condition -> publish.

A bridge owns one :class:`~soilcomp_ros.protocols.reader.ThreadedReader` (device I/O never runs
in a callback). The reader puts every decoded record into a bounded queue; each put triggers
a guard condition, whose callback drains the queue in the executor thread, so hand-over needs
no polling timer and works under ``use_sim_time`` too.

Header stamps are the node clock at reception: the node clock when the record is drained,
minus the time the record waited in the queue (measured on the monotonic clock from the put
by the reader thread, right after the frame was read and decoded). Device time stamps are not
used, so they cannot go backwards or belong to another time base.

/diagnostics checks of every bridge (name ``<node>: <check>``):

=============  =========================================================================
check          meaning
=============  =========================================================================
device         OK while valid samples arrive; WARN when none came for ``timeout_s``
decode         WARN: checksum, truncated, unknown id or malformed input (reason given)
values         WARN: NaN or value outside the decoder's or the node's plausible range
sensor         WARN: the sensor flags a fault, has no fix, reports "not available"
transport      ERROR: the bus, port or Modbus link failed (cannot open, read error)
=============  =========================================================================

A problem is latched for one review period (``timeout_s / 2``, steady clock) after its last
occurrence, then the check returns to OK. A sample with a problem is never published.
"""

import math
import queue
import time

import can
from rclpy.clock import Clock, ClockType
from rclpy.duration import Duration
from rclpy.node import Node

from soilcomp_ros.nodes.common import ERROR, OK, WARN, Diagnostics, declare
from soilcomp_ros.pipeline.guards import InputGuard, Limits
from soilcomp_ros.pipeline.params import Param
from soilcomp_ros.protocols.records import ErrorKind, ProtocolError

#: Diagnostic check and level for every protocol error kind.
ERROR_CHECKS = {
    ErrorKind.CHECKSUM: ("decode", WARN),
    ErrorKind.TRUNCATED: ("decode", WARN),
    ErrorKind.UNKNOWN_ID: ("decode", WARN),
    ErrorKind.MALFORMED: ("decode", WARN),
    ErrorKind.NOT_A_NUMBER: ("values", WARN),
    ErrorKind.OUT_OF_RANGE: ("values", WARN),
    ErrorKind.NOT_AVAILABLE: ("sensor", WARN),
    ErrorKind.NO_FIX: ("sensor", WARN),
    ErrorKind.SENSOR_FAULT: ("sensor", WARN),
    ErrorKind.STALE: ("sensor", WARN),
    ErrorKind.DEVICE: ("transport", ERROR),
    ErrorKind.TRANSPORT: ("transport", ERROR),
}
LATCHED_CHECKS = ("decode", "values", "sensor", "transport")

BRIDGE_PARAMS = (
    Param("timeout_s", 1.0, "device counts as silent (WARN) after this long without a valid "
          "sample; problems stay latched for half of it", "s", (0.05, 60.0)),
    Param("queue_size", 1000, "records buffered between reader thread and executor; the "
          "oldest is dropped when full", "", (1, 100000)),
)

CAN_PARAMS = (
    Param("can_interface", "socketcan", "python-can interface (socketcan, pcan, kvaser, "
          "virtual, ...)"),
    Param("can_channel", "can0", "python-can channel of the bus"),
    Param("can_bitrate", 0, "bus bit rate for interfaces that set it; 0 keeps the interface's "
          "configuration", "bit/s", (0, 1000000)),
)


def can_hardware_id(config: dict) -> str:
    """Return the id of the bus :data:`CAN_PARAMS` name, e.g. ``can:socketcan:can0``."""
    return f"can:{config['can_interface']}:{config['can_channel']}"


def open_can_bus(config: dict) -> can.BusABC:
    """Open the python-can bus named by the :data:`CAN_PARAMS` values in ``config``."""
    options = {"bitrate": config["can_bitrate"]} if config["can_bitrate"] else {}
    return can.Bus(interface=config["can_interface"], channel=config["can_channel"], **options)


class WakingQueue(queue.Queue):
    """Bounded queue of ``(monotonic put time, record)`` that calls ``wake()`` after each put."""

    def __init__(self, maxsize: int, wake) -> None:
        super().__init__(maxsize)
        self._wake = wake

    def _put(self, item) -> None:
        super()._put((time.monotonic(), item))

    def put(self, item, block: bool = True, timeout: float | None = None) -> None:
        """Put ``item`` (stamped with the monotonic clock) and wake the consumer."""
        super().put(item, block, timeout)
        self._wake()


class SensorBridge(Node):
    """Base node of a sensor bridge: parameters, reader hand-over, guards and diagnostics.

    Subclasses implement :meth:`open_reader` and :meth:`publish_sample`, optionally :meth:`setup`.

    Parameters
    ----------
    name : str
        Node name (also the ``ros__parameters`` section of its YAML file).
    params : sequence of Param
        The bridge's own parameters (added to :data:`BRIDGE_PARAMS`).
    limits : callable
        ``limits(config) -> dict of str to Limits``: plausible range of each value the
        bridge checks with :meth:`accept`, from the declared parameter values.
    **kwargs
        Passed to ``rclpy.node.Node`` (e.g. ``parameter_overrides``, ``cli_args``).
    """

    def __init__(self, name: str, params, limits, **kwargs) -> None:
        super().__init__(name, **kwargs)
        self.config = declare(self, tuple(BRIDGE_PARAMS) + tuple(params))
        self.diagnostics = Diagnostics(self, hardware_id=self.hardware_id())
        timeout_s = self.config["timeout_s"]
        self._guard = InputGuard(self.hardware_id(), limits(self.config), timeout_s)
        self._wake = self.create_guard_condition(self._drain)
        self._queue = WakingQueue(self.config["queue_size"], self._wake.trigger)
        self._problems = {}
        self._reader = None
        self._accepted = 0
        self._review_timer = self.create_timer(
            timeout_s / 2.0, self._review, clock=Clock(clock_type=ClockType.STEADY_TIME))
        self.setup()
        self._open()

    def setup(self) -> None:
        """Check parameter values and load configuration; raise ValueError to stop the node."""

    def hardware_id(self) -> str:
        """Return the device name for /diagnostics (override to name the transport)."""
        return self.get_name()

    def open_reader(self, sink):
        """Return an unstarted ThreadedReader that delivers to ``sink``.

        An exception (device missing, port busy) is reported on the transport check and the
        call is retried at every review.
        """
        raise NotImplementedError

    def publish_sample(self, record, stamp) -> None:
        """Turn one decoded sample into messages; ``stamp`` is its reception time (Time msg)."""
        raise NotImplementedError

    def review(self, now_s: float) -> None:
        """Add bridge-specific checks at every review; ``now_s`` is monotonic time (s)."""

    def accept(self, values: dict) -> bool:
        """Check ``values`` against the plausible ranges; report and return False when bad."""
        reason = self._guard.check(time.monotonic(), values)
        if reason is not None:
            self.problem("values", WARN, reason)
            return False
        self._accepted += 1
        return True

    def problem(self, check: str, level: int, reason: str) -> None:
        """Report ``reason`` on ``check``; it stays latched for one review period."""
        count = self._problems.get(check, (0,))[0] + 1
        self._problems[check] = (count, reason)
        self.diagnostics.set(check, level, reason, occurrences=count)

    def destroy_node(self) -> None:
        """Stop the reader thread and release the transport, then destroy the node."""
        if self._reader is not None:
            self._reader.stop()
            self._reader = None
        super().destroy_node()

    def _open(self) -> None:
        try:
            self._reader = self.open_reader(self._queue).start()
        except Exception as exc:  # a missing device must not kill the node: retried on review
            self.problem("transport", ERROR, f"cannot open: {type(exc).__name__}: {exc}")

    def _drain(self) -> None:
        while True:
            try:
                put_s, record = self._queue.get_nowait()
            except queue.Empty:
                return
            if isinstance(record, ProtocolError):
                check, level = ERROR_CHECKS.get(record.kind, ("decode", WARN))
                self.problem(check, level, f"{record.kind}: {record.detail}")
            else:
                self.publish_sample(record, self._reception_stamp(put_s))

    def _reception_stamp(self, put_s: float):
        now = self.get_clock().now()
        age_ns = max(0, int((time.monotonic() - put_s) * 1e9))
        return (now - Duration(nanoseconds=age_ns) if now.nanoseconds > age_ns else now).to_msg()

    def _review(self) -> None:
        if self._reader is None:
            self._open()
        for check in LATCHED_CHECKS:
            if check in self._problems:
                self._problems.pop(check)
            else:
                self.diagnostics.set(check, OK, "no problem in the last review period")
        now_s = time.monotonic()
        self.review(now_s)
        stale = self._guard.staleness(now_s)
        dropped = self._reader.dropped if self._reader is not None else 0
        if stale is not None:
            self.diagnostics.set("device", WARN, f"silent: {stale}", dropped=dropped)
        else:
            self.diagnostics.set("device", OK, "receiving", accepted=self._accepted,
                                 rejected=self._guard.rejected, dropped=dropped)


def symmetric_limits(magnitude: float, *names: str) -> dict:
    """Return ``{name: Limits(-magnitude, magnitude)}`` for every name."""
    if not magnitude > 0 or not math.isfinite(magnitude):
        raise ValueError(f"magnitude must be finite and > 0, got {magnitude!r}")
    return {name: Limits(-magnitude, magnitude) for name in names}
