"""Records shared by all protocol decoders: motion samples and the typed error record.

Decoders never raise on bad data: a bad checksum, unknown id, truncated frame, NaN or
out-of-range value comes back as a :class:`ProtocolError` so that a reader loop keeps running
and a node can turn it into a /diagnostics entry. Every record carries ``stamp_s``, POSIX
seconds of reception (``time.time()``, or the frame's own receive timestamp), and ``source``,
the name of the wire format that produced it.

Units are SI (m/s, m/s2, rad, rad/s); temperatures are in degC like sensor_msgs/Temperature.
Axes follow REP 103 (x forward, y left, z up).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from enum import StrEnum

STANDARD_GRAVITY_MPS2 = 9.80665
KNOT_MPS = 1852.0 / 3600.0


class ErrorKind(StrEnum):
    """Why a frame, sentence or register block was rejected."""

    CHECKSUM = "checksum"
    TRUNCATED = "truncated"
    UNKNOWN_ID = "unknown_id"
    MALFORMED = "malformed"
    NOT_A_NUMBER = "not_a_number"
    OUT_OF_RANGE = "out_of_range"
    NOT_AVAILABLE = "not_available"
    NO_FIX = "no_fix"
    SENSOR_FAULT = "sensor_fault"
    STALE = "stale"
    SEQUENCE = "sequence"
    DEVICE = "device"
    TRANSPORT = "transport"


@dataclass(frozen=True)
class ProtocolError:
    """A rejected input, reported instead of raised.

    Attributes
    ----------
    stamp_s : float
        Reception time, s (POSIX).
    source : str
        Wire format or reader that rejected the input, e.g. ``"vbox_can"``.
    kind : ErrorKind
        Category of the failure.
    detail : str
        Human-readable reason naming the field and value.
    raw : bytes or str
        The offending frame payload or sentence, for logs.
    """

    stamp_s: float
    source: str
    kind: ErrorKind
    detail: str
    raw: bytes | str = b""


@dataclass(frozen=True)
class GnssMotion:
    """Ground motion from a GNSS receiver; fields the source did not send are None.

    Attributes
    ----------
    stamp_s : float
        Reception time, s (POSIX).
    source : str
        ``"vbox_can"`` or ``"nmea"``.
    speed_mps : float or None
        Speed over ground, m/s.
    course_rad : float or None
        Course over ground, rad clockwise from true north (navigation convention).
    vertical_velocity_mps : float or None
        Vertical velocity, m/s, up positive.
    accel_x_mps2, accel_y_mps2 : float or None
        GNSS-derived (kinematic, gravity-free) longitudinal and lateral acceleration, m/s2.
    slip : float or None
        Longitudinal wheel slip ratio, dimensionless (1 - v_ground / v_wheel).
    satellites : int or None
        Satellites in use.
    time_of_day_s : float or None
        UTC time of day of the fix, s since midnight.
    latitude_deg, longitude_deg : float or None
        WGS 84 position, degrees, north and east positive.
    """

    stamp_s: float
    source: str
    speed_mps: float | None = None
    course_rad: float | None = None
    vertical_velocity_mps: float | None = None
    accel_x_mps2: float | None = None
    accel_y_mps2: float | None = None
    slip: float | None = None
    satellites: int | None = None
    time_of_day_s: float | None = None
    latitude_deg: float | None = None
    longitude_deg: float | None = None


@dataclass(frozen=True)
class ImuSample:
    """Accelerometer and gyro reading in the body frame (REP 103); absent fields are None.

    Accelerations are specific force as an accelerometer reads it, gravity included (+g on z
    at rest), as sensor_msgs/Imu (REP 145) expects; nodes remove g for the physics core.

    Attributes
    ----------
    stamp_s : float
        Reception time, s (POSIX).
    source : str
        ``"vbox_can"`` or ``"nmea"``.
    accel_x_mps2, accel_y_mps2, accel_z_mps2 : float or None
        Specific force along x (forward), y (left), z (up), m/s2.
    yaw_rate_radps, pitch_rate_radps, roll_rate_radps : float or None
        Angular rates about z, y, x, rad/s, right-hand rule (REP 103).
    temperature_c : float or None
        Sensor temperature, degC.
    """

    stamp_s: float
    source: str
    accel_x_mps2: float | None = None
    accel_y_mps2: float | None = None
    accel_z_mps2: float | None = None
    yaw_rate_radps: float | None = None
    pitch_rate_radps: float | None = None
    roll_rate_radps: float | None = None
    temperature_c: float | None = None


def check_value(
    name: str, value: float, low: float | None, high: float | None
) -> tuple[ErrorKind, str] | None:
    """Return why ``value`` is unusable, or None when it is finite and inside [low, high].

    Parameters
    ----------
    name : str
        Field name used in the message.
    value : float
        Decoded value, in the field's unit.
    low, high : float or None
        Inclusive bounds, same unit; None means unbounded.

    Returns
    -------
    tuple of (ErrorKind, str) or None
        ``(NOT_A_NUMBER | OUT_OF_RANGE, detail)``, or None when the value is usable; unpack
        it into ``ProtocolError(stamp_s, source, *problem, raw)``.
    """
    if not math.isfinite(value):
        return ErrorKind.NOT_A_NUMBER, f"{name}={value!r}"
    if (low is not None and value < low) or (high is not None and value > high):
        return ErrorKind.OUT_OF_RANGE, f"{name}={value!r} outside [{low}, {high}]"
    return None
