"""What the four sensor bridges share: a managed node, reader thread -> queue -> guard condition.

A bridge is a managed (lifecycle) node, as rclpy.lifecycle defines them:

=============  ============================================================================
transition     what the bridge does
=============  ============================================================================
configure      checks its parameters (an empty device address refuses), opens its hardware
               (CAN bus, serial port, Modbus connection) and starts its reader thread; a
               device that cannot be opened gives FAILURE and one log line naming it
activate       publishes (its publishers are lifecycle publishers)
deactivate     stops publishing; the hardware stays open and its checks go on
cleanup        stops the reader and releases the hardware (so do shutdown, an error and
               destroying the node)
=============  ============================================================================

A bridge starts unconfigured: ``soilcomp monitor --bridges`` and the launch file bring it up
(:func:`soilcomp_ros.nodes.lifecycle.bring_up`, launch_ros lifecycle events); one started
alone with ``ros2 run`` is brought up with ``ros2 lifecycle set <node> configure``, then
``activate``.

The reader (a :class:`~soilcomp_ros.protocols.reader.ThreadedReader`: device I/O never runs in
a callback, and it reopens a transport that failed) puts every decoded record into a bounded
queue; each put triggers a guard condition, whose callback drains the queue in the executor
thread, so hand-over needs no polling timer and works under ``use_sim_time`` too.

Header stamps are the node clock at reception: the node clock when the record is drained,
minus the time the record waited in the queue (measured on the monotonic clock from the put
by the reader thread, right after the frame was read and decoded). Device time stamps are not
used, so they cannot go backwards or belong to another time base.

/diagnostics (name ``<node>: <check>``, hardware id the device, e.g. ``can:socketcan:can0``),
as diagnostic_updater's frequency and timestamp statuses
(:class:`~soilcomp_ros.pipeline.health.InputHealth`, rates and ages on the monotonic clock):

==============  ===========================================================================
check           meaning
==============  ===========================================================================
<stream>        one per published topic: WARN for a second in which samples were refused
                (the last reason), STALE without an accepted sample for its timeout
                parameter, WARN when its rate is off its expected rate parameter by more
                than ``rate_tolerance``, else OK; always the received and refused counts
                and the last reason
decode          WARN: checksum, truncated, unknown id or malformed input
values          WARN: NaN or a value outside the decoder's range
sensor          WARN: the sensor flags a fault or reports "not available"
transport       ERROR: the bus, port or Modbus link failed (read error, device exception)
device          lifecycle state, reader thread, records dropped from a full queue
==============  ===========================================================================

Each of decode, values, sensor and transport is OK again in the second after the last
problem, and keeps its count and last reason. A sample with a problem is never published.
"""

import math
import queue
import time
from dataclasses import dataclass
from functools import partial

import can
from rclpy.duration import Duration
from rclpy.lifecycle import LifecycleNode, TransitionCallbackReturn

from soilcomp_ros.nodes.common import ERROR, OK, WARN, Diagnostics, DynamicParams, Status, declare
from soilcomp_ros.pipeline.guards import InputGuard
from soilcomp_ros.pipeline.health import InputHealth
from soilcomp_ros.protocols.records import ErrorKind, ProtocolError

#: Diagnostic check and level of every protocol error kind. A check the bridge does not have
#: (``fix`` and ``sequence`` belong to the bridges whose input has them) falls back to sensor.
ERROR_CHECKS = {
    ErrorKind.CHECKSUM: ("decode", WARN),
    ErrorKind.TRUNCATED: ("decode", WARN),
    ErrorKind.UNKNOWN_ID: ("decode", WARN),
    ErrorKind.MALFORMED: ("decode", WARN),
    ErrorKind.NOT_A_NUMBER: ("values", WARN),
    ErrorKind.OUT_OF_RANGE: ("values", WARN),
    ErrorKind.NOT_AVAILABLE: ("sensor", WARN),
    ErrorKind.SENSOR_FAULT: ("sensor", WARN),
    ErrorKind.STALE: ("sensor", WARN),
    ErrorKind.NO_FIX: ("fix", WARN),
    ErrorKind.POOR_FIX: ("fix", WARN),
    ErrorKind.JUMP: ("fix", WARN),
    ErrorKind.SEQUENCE: ("sequence", WARN),
    ErrorKind.DEVICE: ("transport", ERROR),
    ErrorKind.TRANSPORT: ("transport", ERROR),
}
#: The input checks every bridge has, and their level.
INPUT_CHECKS = {"decode": WARN, "values": WARN, "sensor": WARN, "transport": ERROR}
SUCCESS, FAILURE = TransitionCallbackReturn.SUCCESS, TransitionCallbackReturn.FAILURE


@dataclass(frozen=True)
class Stream:
    """A published topic's check: name, expected rate (Hz, 0: not checked), timeout parameter.

    ``timeout`` names the parameter after which the stream is STALE; "" for a stream that
    need not come at all (e.g. wheel slip, which not every box sends).
    """

    name: str
    expected_hz: float = 0.0
    timeout: str = ""


def can_hardware_id(config: dict) -> str:
    """Return the id of the bus the CAN parameters name, e.g. ``can:socketcan:can0``."""
    return f"can:{config['can_interface']}:{config['can_channel']}"


def open_can_bus(config: dict) -> can.BusABC:
    """Open the python-can bus named by the CAN parameter values in ``config``."""
    options = {"bitrate": config["can_bitrate"]} if config["can_bitrate"] else {}
    return can.Bus(interface=config["can_interface"], channel=config["can_channel"], **options)


def required(config: dict, name: str, what: str) -> None:
    """Refuse an empty device address: raise ValueError naming parameter ``name`` and ``what``.

    No default names a network address (a bridge must not reach out to a host nobody chose).
    """
    if not config[name]:
        raise ValueError(f"parameter {name} is empty: set {what} "
                         f"(--ros-args -p {name}:=... or a parameter file)")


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


class SensorBridge(LifecycleNode):
    """Base of a sensor bridge: lifecycle, reader hand-over, value checks and diagnostics.

    Subclasses set ``PARAMS`` (the table's entry) and ``TOPICS``, create their publishers with
    ``create_lifecycle_publisher`` and implement :meth:`streams`, :meth:`limits`,
    :meth:`open_reader` and :meth:`publish_sample`, optionally :meth:`configure` and
    :meth:`hardware_id`.

    Parameters
    ----------
    name : str
        Node name (also the ``ros__parameters`` section of its YAML file).
    **kwargs
        Passed to ``rclpy.lifecycle.LifecycleNode`` (``parameter_overrides``, ``cli_args``).
    """

    PARAMS: tuple = ()
    TOPICS: tuple = ()
    CHECKS: dict = INPUT_CHECKS

    def __init__(self, name: str, **kwargs) -> None:
        super().__init__(name, **kwargs)
        self.config = declare(self, self.PARAMS)
        DynamicParams(self, [p for p in self.PARAMS if p.dynamic], self.config, lambda _: None)
        self.diagnostics = Diagnostics(self, hardware_id=self.hardware_id())
        self.health = {}
        for stream in self.streams():
            self.health[stream.name] = InputHealth(
                stream.name, stream.expected_hz, self.config["rate_tolerance"],
                rejection_level=WARN)
            self.diagnostics.add(stream.name, partial(self._stream_status, stream))
        for check, level in self.CHECKS.items():
            self.health[check] = InputHealth(check, rejection_level=level)
            self.diagnostics.add(check, partial(self.health[check].status, None, None))
        self.diagnostics.add("device", self._device_status)
        self._guard = InputGuard(name, self.limits(), timeout_s=math.inf)
        self._wake = self.create_guard_condition(self._drain)
        self._queue = None
        self._reader = None
        self._state = "unconfigured"
        self._dropped_reported = 0

    # --- what a bridge defines ----------------------------------------------------------------
    def streams(self) -> tuple:
        """Return the :class:`Stream` of every published topic (from ``self.config``)."""
        raise NotImplementedError

    def limits(self) -> dict:
        """Return the plausible range (Limits) of each value :meth:`refused` checks."""
        return {}

    def hardware_id(self) -> str:
        """Return the device name for /diagnostics (override to name the transport)."""
        return self.get_name()

    def configure(self) -> None:
        """Check parameters and load set-up files; raise ValueError (or OSError) to refuse."""

    def open_reader(self, sink):
        """Open the hardware and return an unstarted ThreadedReader that delivers to ``sink``."""
        raise NotImplementedError

    def publish_sample(self, record, stamp) -> None:
        """Turn one decoded sample into messages; ``stamp`` is its reception time (Time msg)."""
        raise NotImplementedError

    @property
    def state(self) -> str:
        """The lifecycle state: unconfigured, inactive, active or finalized."""
        return self._state

    @property
    def reading(self) -> bool:
        """True from configure to cleanup: the hardware is open and read."""
        return self._reader is not None

    # --- helpers for publish_sample -------------------------------------------------------------
    def refused(self, stream: str, values: dict) -> bool:
        """Refuse (and report on ``stream``) values that are not finite or not plausible."""
        reason = self._guard.value_problem(values)
        if reason is not None:
            self.refuse(stream, reason)
        return reason is not None

    def refuse(self, stream: str, reason: str) -> None:
        """Count a sample of ``stream`` that is not published, and why."""
        self.health[stream].reject(reason)

    def publish(self, stream: str, publisher, msg) -> None:
        """Publish ``msg`` (while active) and count it on ``stream``."""
        publisher.publish(msg)
        self.health[stream].accepted(time.monotonic())

    # --- lifecycle ------------------------------------------------------------------------------
    def on_configure(self, state) -> TransitionCallbackReturn:
        """Check the parameters, open the hardware and start reading (FAILURE when it fails)."""
        try:
            self.configure()
        except (ValueError, OSError) as exc:
            return self._fail(f"configure refused: {exc}")
        self._queue = WakingQueue(self.config["queue_size"], self._wake.trigger)
        try:
            self._reader = self.open_reader(self._queue)
        except Exception as exc:  # any driver error: the device cannot be opened
            return self._fail(f"cannot open {self.hardware_id()}: {type(exc).__name__}: {exc}")
        self._reader.start()
        self._state = "inactive"
        self.get_logger().info(f"configured: reading {self.hardware_id()}")
        return super().on_configure(state)

    def on_activate(self, state) -> TransitionCallbackReturn:
        """Publish from now on."""
        self._state = "active"
        self.get_logger().info("activated: publishing")
        return super().on_activate(state)

    def on_deactivate(self, state) -> TransitionCallbackReturn:
        """Stop publishing; keep reading (the checks go on)."""
        self._state = "inactive"
        self.get_logger().info("deactivated: not publishing")
        return super().on_deactivate(state)

    def on_cleanup(self, state) -> TransitionCallbackReturn:
        """Stop the reader and release the hardware."""
        self._release()
        return super().on_cleanup(state)

    def on_shutdown(self, state) -> TransitionCallbackReturn:
        """Release the hardware."""
        self._release()
        self._state = "finalized"
        return super().on_shutdown(state)

    def on_error(self, state) -> TransitionCallbackReturn:
        """Release the hardware (back to unconfigured)."""
        self._release()
        return super().on_error(state)

    def destroy_node(self) -> None:
        """Stop the reader thread and release the hardware, then destroy the node."""
        self._release()
        super().destroy_node()

    def _fail(self, message: str) -> TransitionCallbackReturn:
        self.get_logger().error(message)
        self._release()
        return FAILURE

    def _release(self) -> None:
        reader, self._reader, self._queue = self._reader, None, None
        if reader is not None:
            reader.stop()
        self._state = "unconfigured"
        self._dropped_reported = 0

    # --- hand-over and checks -------------------------------------------------------------------
    def _drain(self) -> None:
        while self._queue is not None:
            try:
                put_s, record = self._queue.get_nowait()
            except queue.Empty:
                return
            if isinstance(record, ProtocolError):
                check, _ = ERROR_CHECKS.get(record.kind, ("decode", WARN))
                health = self.health.get(check, self.health["sensor"])
                health.reject(f"{record.kind}: {record.detail}")
            else:
                self.publish_sample(record, self._reception_stamp(put_s))

    def _reception_stamp(self, put_s: float):
        now = self.get_clock().now()
        age_ns = max(0, int((time.monotonic() - put_s) * 1e9))
        return (now - Duration(nanoseconds=age_ns) if now.nanoseconds > age_ns else now).to_msg()

    def _stream_status(self, stream: Stream) -> Status:
        timeout = self.config[stream.timeout] if stream.timeout else None
        return self.health[stream.name].status(time.monotonic(), timeout)

    def _device_status(self) -> Status:
        reader = self._reader
        dropped = reader.dropped if reader is not None else 0
        values = {"state": self._state, "dropped": dropped}
        if reader is None:
            return Status(OK, f"{self._state}: hardware closed", values)
        if not reader.running:
            return Status(ERROR, "reader thread ended", values)
        fresh, self._dropped_reported = dropped - self._dropped_reported, dropped
        if fresh > 0:
            return Status(WARN, f"{fresh} record(s) dropped: the queue of "
                          f"{self.config['queue_size']} was full", values)
        publishing = "publishing" if self._state == "active" else "not publishing"
        return Status(OK, f"{self._state}: reading, {publishing}", values)
