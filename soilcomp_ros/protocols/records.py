"""Records shared by all protocol decoders: position, motion, IMU samples and the error record.

Decoders never raise on bad data: a bad checksum, unknown id, truncated frame, NaN or
out-of-range value comes back as a :class:`ProtocolError` so that a reader loop keeps running
and a node can turn it into a /diagnostics entry. Every record carries ``stamp_s``, POSIX
seconds of reception (``time.time()``, or the frame's own receive timestamp), and ``source``,
the name of the wire format that produced it.

Units are SI (m, m/s, m/s2, rad, rad/s); latitude and longitude are in degrees and
temperatures in degC, like sensor_msgs/NavSatFix and sensor_msgs/Temperature. Axes follow
REP 103 (x forward, y left, z up).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from enum import IntEnum, StrEnum

STANDARD_GRAVITY_MPS2 = 9.80665
KNOT_MPS = 1852.0 / 3600.0
#: Heights above the WGS 84 ellipsoid a ground vehicle can have, m (the lowest land is about
#: 430 m below sea level, the geoid up to 106 m below the ellipsoid).
ALTITUDE_RANGE_M = (-1000.0, 10000.0)
#: Horizontal dilution of precision as receivers report it (99.99 in GGA when they give up).
HDOP_RANGE = (0.0, 99.99)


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
    POOR_FIX = "poor_fix"
    JUMP = "jump"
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


class FixQuality(IntEnum):
    """GNSS fix quality, numbered as the GGA fix quality field (NMEA 0183 4.1; 9 = WAAS)."""

    NONE = 0
    GPS = 1
    DGPS = 2
    PPS = 3
    RTK_FIXED = 4
    RTK_FLOAT = 5
    ESTIMATED = 6
    MANUAL = 7
    SIMULATION = 8
    WAAS = 9

    @property
    def nav_sat_status(self) -> int:
        """sensor_msgs/NavSatStatus status: -1 no fix, 0 fix, 1 SBAS fix, 2 GBAS fix."""
        if self is FixQuality.NONE:
            return -1
        if self in (FixQuality.DGPS, FixQuality.WAAS):
            return 1
        if self in (FixQuality.RTK_FIXED, FixQuality.RTK_FLOAT):
            return 2
        return 0


@dataclass(frozen=True)
class GnssFix:
    """A position fix from a GNSS receiver; fields the source did not send are None.

    Attributes
    ----------
    stamp_s : float
        Reception time, s (POSIX).
    source : str
        ``"vbox_can"`` or ``"nmea"``.
    latitude_deg : float
        WGS 84 latitude, degrees, north positive, in [-90, 90] (sensor_msgs/NavSatFix).
    longitude_deg : float
        WGS 84 longitude, degrees, east positive, in [-180, 180].
    altitude_m : float or None
        Height above the WGS 84 ellipsoid, m (NavSatFix.altitude), in
        :data:`ALTITUDE_RANGE_M`.
    quality : FixQuality or None
        Fix quality, None when the source does not report it (VBOX CAN; RMC before NMEA 2.3).
    satellites : int or None
        Satellites used in the solution.
    hdop : float or None
        Horizontal dilution of precision, dimensionless, in :data:`HDOP_RANGE`.
    time_of_day_s : float or None
        UTC time of day of the fix, s since midnight, in [0, 86401) (a leap second).
    utc_s : float or None
        UTC time of the fix, s (POSIX), when the source sends the date (RMC).
    """

    stamp_s: float
    source: str
    latitude_deg: float
    longitude_deg: float
    altitude_m: float | None = None
    quality: FixQuality | None = None
    satellites: int | None = None
    hdop: float | None = None
    time_of_day_s: float | None = None
    utc_s: float | None = None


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
        Speed over ground, m/s, >= 0.
    course_rad : float or None
        Course over ground (the heading of travel), rad clockwise from true north, in
        [0, 2 pi] (navigation convention); noise at standstill, see
        :class:`~soilcomp_ros.protocols.gnss.HeadingHold`.
    vertical_velocity_mps : float or None
        Vertical velocity, m/s, up positive.
    accel_x_mps2, accel_y_mps2 : float or None
        GNSS-derived (kinematic, gravity-free) longitudinal and lateral acceleration, m/s2.
    slip : float or None
        Longitudinal wheel slip ratio, dimensionless (1 - v_ground / v_wheel).
    """

    stamp_s: float
    source: str
    speed_mps: float | None = None
    course_rad: float | None = None
    vertical_velocity_mps: float | None = None
    accel_x_mps2: float | None = None
    accel_y_mps2: float | None = None
    slip: float | None = None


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
