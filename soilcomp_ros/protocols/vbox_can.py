"""VBOX-style GNSS/IMU CAN output decoded with cantools from the shipped ``dbc/vbox.dbc``.

Wire format (Motorola byte order, 8-byte frames, default identifiers), written from the public
RACELOGIC channel tables ("Racelogic standard VBOX output, starting at 0x301", VBOX Micro /
VBOX Speed Sensor CAN output pages; IMU04 CAN output page):

* 0x301: satellites (u8), UTC time since midnight (u24, 10 ms), latitude (s32, minutes x 1e5,
  north positive). With fewer than 3 satellites only 0x301 is sent, bytes 2-8 zero.
* 0x302: longitude (s32, minutes x 1e5, WEST positive), speed (u16, 0.01 kn), heading (u16,
  0.01 deg).
* 0x303: altitude above the WGS 84 ellipsoid (s24, 0.01 m), vertical velocity (s16,
  0.01 m/s), status bytes.
* 0x304: brake-trigger distance (u32), longitudinal and lateral acceleration (s16, 0.01 g).
* 0x600-0x603 (IMU04): IEEE float32 yaw rate (deg/s, clockwise +), x accel (g); y accel (g,
  left +), temperature (degC); pitch rate, roll rate (deg/s); z accel (g, up +). Accelerations
  include gravity.
* 0x3A0 (ours, not RACELOGIC): wheel speed and slip ratio, for the seed 000 "slip rate".

Unconfirmed from the public tables, hence stated in the DBC too: the sign of the 0x304 lateral
acceleration (taken as left positive, REP 103) and the sense of the IMU roll rate (passed on
as sent). Yaw rate is negated to REP 103 (counter-clockwise +); pitch rate is negated because
the VBOX reports nose-down negative while REP 103 pitch is nose-down positive.

Frames of one cycle are merged: when the GNSS cycle's last frame (0x304 by default) arrives
the decoder emits a :class:`GnssFix` (latitude and satellites from 0x301, longitude from 0x302,
altitude from 0x303; only when the cycle had both 0x301 and 0x302) and a :class:`GnssMotion`
(speed and heading from 0x302, vertical velocity, acceleration, slip); on the IMU cycle's last
frame (0x603) an :class:`ImuSample`. Fields whose frame was not received in that cycle are
None, never stale values. The VBOX reports no fix quality or HDOP (``quality`` and ``hdop``
are None); a 0x301 with fewer than 3 satellites is a ``NO_FIX`` record.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping
from dataclasses import fields

from .dbc import decode_frame, load_dbc, unknown_frame
from .records import (
    KNOT_MPS,
    STANDARD_GRAVITY_MPS2,
    ErrorKind,
    GnssFix,
    GnssMotion,
    ImuSample,
    ProtocolError,
)

SOURCE = "vbox_can"
MIN_SATELLITES = 3

Signals = Mapping[str, float | None]


def _gnss_time_position(s: Signals) -> dict[str, float | None]:
    return {
        "satellites": int(s["Satellites"]),
        "time_of_day_s": s["TimeSinceMidnight"],
        "latitude_deg": s["LatitudeMinutes"] / 60.0,
    }


def _gnss_speed_heading(s: Signals) -> dict[str, float | None]:
    return {
        "longitude_deg": -s["LongitudeMinutesWest"] / 60.0,
        "speed_mps": s["SpeedKnots"] * KNOT_MPS,
        "course_rad": math.radians(s["HeadingDeg"]),
    }


def _gnss_vertical(s: Signals) -> dict[str, float | None]:
    return {"altitude_m": s["AltitudeWgs84"], "vertical_velocity_mps": s["VerticalVelocity"]}


def _gnss_accel(s: Signals) -> dict[str, float | None]:
    return {
        "accel_x_mps2": s["LongitudinalAccelG"] * STANDARD_GRAVITY_MPS2,
        "accel_y_mps2": s["LateralAccelG"] * STANDARD_GRAVITY_MPS2,
    }


def _slip(s: Signals) -> dict[str, float | None]:
    return {"slip": s["SlipRatio"]}


def _imu_1(s: Signals) -> dict[str, float | None]:
    return {
        "yaw_rate_radps": -math.radians(s["YawRate"]),
        "accel_x_mps2": s["AccelX"] * STANDARD_GRAVITY_MPS2,
    }


def _imu_2(s: Signals) -> dict[str, float | None]:
    return {"accel_y_mps2": s["AccelY"] * STANDARD_GRAVITY_MPS2, "temperature_c": s["Temperature"]}


def _imu_3(s: Signals) -> dict[str, float | None]:
    return {
        "pitch_rate_radps": -math.radians(s["PitchRate"]),
        "roll_rate_radps": math.radians(s["RollRate"]),
    }


def _imu_4(s: Signals) -> dict[str, float | None]:
    return {"accel_z_mps2": s["AccelZ"] * STANDARD_GRAVITY_MPS2}


_GNSS, _IMU = "gnss", "imu"
_FRAMES: dict[int, tuple[str, Callable[[Signals], dict[str, float | None]]]] = {
    0x301: (_GNSS, _gnss_time_position),
    0x302: (_GNSS, _gnss_speed_heading),
    0x303: (_GNSS, _gnss_vertical),
    0x304: (_GNSS, _gnss_accel),
    0x3A0: (_GNSS, _slip),
    0x600: (_IMU, _imu_1),
    0x601: (_IMU, _imu_2),
    0x602: (_IMU, _imu_3),
    0x603: (_IMU, _imu_4),
}
_FIX_FIELDS = frozenset(f.name for f in fields(GnssFix))


class VboxCanDecoder:
    """Stateful decoder of VBOX GNSS and IMU frames into SI samples.

    Parameters
    ----------
    gnss_cycle_end : int, optional
        Frame id that closes a GNSS cycle and emits a :class:`GnssFix` and a
        :class:`GnssMotion` (0x302 for boxes that send no 0x304).
    imu_cycle_end : int, optional
        Frame id that closes an IMU cycle and emits an :class:`ImuSample`.
    """

    def __init__(self, *, gnss_cycle_end: int = 0x304, imu_cycle_end: int = 0x603) -> None:
        for name, frame_id, group in (
            ("gnss_cycle_end", gnss_cycle_end, _GNSS),
            ("imu_cycle_end", imu_cycle_end, _IMU),
        ):
            if _FRAMES.get(frame_id, ("",))[0] != group:
                raise ValueError(f"{name} must be a {group} frame id, got 0x{frame_id:X}")
        self._db = load_dbc("vbox")
        self._cycle_end = {_GNSS: gnss_cycle_end, _IMU: imu_cycle_end}
        self._pending: dict[str, dict[str, float | None]] = {_GNSS: {}, _IMU: {}}
        self.frame_ids = frozenset(_FRAMES)

    def decode(
        self, frame_id: int, data: bytes, stamp_s: float, *, extended_id: bool = False
    ) -> tuple[GnssFix | GnssMotion | ImuSample | ProtocolError, ...]:
        """Decode one frame.

        Parameters
        ----------
        frame_id : int
            Arbitration id.
        data : bytes
            8-byte payload.
        stamp_s : float
            Reception time, s (POSIX).
        extended_id : bool, optional
            The frame came with a 29-bit identifier (not a VBOX frame).

        Returns
        -------
        tuple of GnssFix, GnssMotion, ImuSample or ProtocolError
            ``(GnssFix, GnssMotion)`` (or ``(GnssMotion,)`` without a position) when the frame
            closes a GNSS cycle, ``(ImuSample,)`` when it closes an IMU cycle, an error record
            for a bad frame (or a 0x301 reporting fewer than 3 satellites), else ``()``.
        """
        if frame_id not in _FRAMES:
            return (unknown_frame(frame_id, data, stamp_s, SOURCE, extended_id),)
        signals = decode_frame(self._db, frame_id, data, stamp_s, SOURCE, extended_id=extended_id)
        if isinstance(signals, ProtocolError):
            return (signals,)
        group, convert = _FRAMES[frame_id]
        if frame_id == 0x301 and signals["Satellites"] < MIN_SATELLITES:
            self._pending[_GNSS].clear()
            return (ProtocolError(stamp_s, SOURCE, ErrorKind.NO_FIX,
                                  f"satellites={int(signals['Satellites'])} < {MIN_SATELLITES}",
                                  bytes(data)),)
        self._pending[group].update(convert(signals))
        if frame_id != self._cycle_end[group]:
            return ()
        values, self._pending[group] = self._pending[group], {}
        if group == _IMU:
            return (ImuSample(stamp_s=stamp_s, source=SOURCE, **values),)
        position = {name: values.pop(name) for name in _FIX_FIELDS & values.keys()}
        motion = GnssMotion(stamp_s=stamp_s, source=SOURCE, **values)
        if "latitude_deg" in position and "longitude_deg" in position:
            return GnssFix(stamp_s=stamp_s, source=SOURCE, **position), motion
        return (motion,)
