"""NMEA 0183 over serial (pyserial + pynmea2): position, speed and course, $PACC acceleration.

Sentences (NMEA 0183, any talker id; ``$`` first, printable ASCII, checksum mandatory: XOR of the
characters between ``$`` and ``*``). pynmea2 frames a sentence and checks its checksum; the
fields are parsed and range-checked here (pynmea2's properties return a string for a bad time
and read an unknown hemisphere as north):

* GGA -- UTC time, position, fix quality (0 = no fix), satellites in use, HDOP, altitude above
  mean sea level and geoid separation (m): one :class:`GnssFix`, whose altitude is the height
  above the WGS 84 ellipsoid (MSL altitude + geoid separation, None without the separation).
* RMC -- UTC time, status (A valid / V void), position, speed over ground (kn), course over
  ground (deg true), date, mode (NMEA 2.3; N = not valid): a :class:`GnssFix` (with the UTC
  date and time) and a :class:`GnssMotion` (speed and course).
* VTG -- course over ground (deg true), speed over ground (km/h, kn as fallback), mode
  (N = not valid): a :class:`GnssMotion`.
* $PACC,x,y,z,m -- proprietary acceleration sentence documented by Cypress Solutions (CTM-200
  report message 135): x, y, z acceleration and the vector magnitude, g. No standard NMEA
  sentence carries acceleration, and the VBOX documents none; a source that sends no $PACC
  gives speed and course only. $PACC axes are taken as the body axes (x forward, y left,
  z up) of the mounted unit; the values include gravity, like an accelerometer.

A GNSS box such as a VBOX emits GGA, RMC and VTG on its serial port. Other sentence types (GSV,
GSA, ...) give no record. A sentence the receiver marks invalid (GGA quality 0, RMC status V,
mode N) is a ``NO_FIX`` record; a time, date, position or number that does not parse is
``MALFORMED``; a latitude beyond 90 deg, a longitude beyond 180 deg, an altitude outside
:data:`~soilcomp_ros.protocols.records.ALTITUDE_RANGE_M`, a speed beyond ``max_speed_mps`` or an
acceleration beyond 16 g is ``OUT_OF_RANGE``.
"""

from __future__ import annotations

import math
import re
import time
from collections.abc import Iterable
from datetime import UTC, datetime
from typing import Any

import pynmea2
import serial

from .reader import Sink, ThreadedReader, guarded
from .records import (
    ALTITUDE_RANGE_M,
    HDOP_RANGE,
    KNOT_MPS,
    STANDARD_GRAVITY_MPS2,
    ErrorKind,
    FixQuality,
    GnssFix,
    GnssMotion,
    ImuSample,
    ProtocolError,
    check_value,
)

SOURCE = "nmea"
MAX_ACCEL_G = 16.0
MAX_SATELLITES = 99  # two digits in GGA
MAX_LINE_BYTES = 256  # NMEA allows 82 characters; anything much longer is line noise

_PRINTABLE = re.compile(r"\$[\x20-\x7e]*")
_NUMBER = re.compile(r"[-+]?(?:\d+\.?\d*|\.\d+)")
_CLOCK = re.compile(r"(\d\d)(\d\d)(\d\d(?:\.\d+)?)")
_DATE = re.compile(r"(\d\d)(\d\d)(\d\d)")
_DEGREES_MINUTES = re.compile(r"(\d+)(\d\d(?:\.\d*)?)")
#: RMC/VTG mode indicator (NMEA 2.3 and later) to fix quality; N (not valid) is no fix.
_MODES = {
    "A": FixQuality.GPS, "D": FixQuality.DGPS, "P": FixQuality.PPS, "R": FixQuality.RTK_FIXED,
    "F": FixQuality.RTK_FLOAT, "E": FixQuality.ESTIMATED, "M": FixQuality.MANUAL,
    "S": FixQuality.SIMULATION,
}


class _Invalid(Exception):
    """A field failed a check; carries the ProtocolError arguments (kind, detail)."""


def _field(sentence: pynmea2.NMEASentence, index: int) -> str:
    return sentence.data[index].strip() if index < len(sentence.data) else ""


def _number(sentence: pynmea2.NMEASentence, index: int, name: str) -> float | None:
    text = _field(sentence, index)
    if not text:
        return None
    if not _NUMBER.fullmatch(text):
        raise _Invalid(ErrorKind.MALFORMED, f"{name}={text!r} is not a number")
    return float(text)


def _time_of_day(sentence: pynmea2.NMEASentence, index: int, name: str) -> float | None:
    """UTC time ``hhmmss[.ss]`` as s since midnight (second 60 is a leap second)."""
    text = _field(sentence, index)
    if not text:
        return None
    match = _CLOCK.fullmatch(text)
    if match is None or int(match[1]) > 23 or int(match[2]) > 59 or float(match[3]) >= 61:
        raise _Invalid(ErrorKind.MALFORMED, f"{name}={text!r} is not a time hhmmss.ss")
    return int(match[1]) * 3600 + int(match[2]) * 60 + float(match[3])


def _coordinate(
    sentence: pynmea2.NMEASentence, index: int, name: str, hemispheres: str, limit_deg: float
) -> float | None:
    """Degrees and minutes ``[d]ddmm.mmm`` and the hemisphere letter after them, as degrees.

    ``hemispheres`` is the positive then the negative letter ("NS", "EW"); a value beyond
    ``limit_deg`` (90 or 180) is out of range.
    """
    text, hemisphere = _field(sentence, index), _field(sentence, index + 1)
    if not text and not hemisphere:
        return None
    match = _DEGREES_MINUTES.fullmatch(text)
    if match is None or float(match[2]) >= 60:
        raise _Invalid(ErrorKind.MALFORMED, f"{name}={text!r} is not degrees and minutes")
    if len(hemisphere) != 1 or hemisphere not in hemispheres:
        raise _Invalid(ErrorKind.MALFORMED,
                       f"{name} hemisphere={hemisphere!r}, expected one of {hemispheres!r}")
    degrees = int(match[1]) + float(match[2]) / 60.0
    if hemisphere == hemispheres[1]:
        degrees = -degrees
    return _checked(f"{name}_deg", degrees, -limit_deg, limit_deg)


def _checked(name: str, value: float | None, low: float, high: float) -> float | None:
    if value is not None:
        problem = check_value(name, value, low, high)
        if problem is not None:
            raise _Invalid(*problem)
    return value


def _count(sentence: pynmea2.NMEASentence, index: int, name: str, high: int) -> int | None:
    text = _field(sentence, index)
    if not text:
        return None
    if not text.isdigit():
        raise _Invalid(ErrorKind.MALFORMED, f"{name}={text!r} is not a count")
    return int(_checked(name, int(text), 0, high))


def _utc(sentence: pynmea2.NMEASentence, index: int, time_of_day_s: float | None) -> float | None:
    """POSIX time of date ``ddmmyy`` (years 80-99 are 19xx) at ``time_of_day_s``."""
    text = _field(sentence, index)
    if not text or time_of_day_s is None:
        return None
    match = _DATE.fullmatch(text)
    if match is None:
        raise _Invalid(ErrorKind.MALFORMED, f"RMC date={text!r} is not ddmmyy")
    day, month, year = int(match[1]), int(match[2]), int(match[3])
    year += 1900 if year >= 80 else 2000
    try:
        midnight = datetime(year, month, day, tzinfo=UTC)
    except ValueError:
        raise _Invalid(ErrorKind.MALFORMED, f"RMC date={text!r} is no calendar day") from None
    return midnight.timestamp() + time_of_day_s


def _mode(sentence: pynmea2.NMEASentence, index: int, name: str) -> FixQuality | None:
    """Fix quality of a mode indicator; None without one (NMEA before 2.3)."""
    text = _field(sentence, index)
    if not text:
        return None
    if text == "N":
        raise _Invalid(ErrorKind.NO_FIX, f"{name} mode='N'")
    if text not in _MODES:
        raise _Invalid(ErrorKind.MALFORMED, f"{name} mode={text!r}")
    return _MODES[text]


class NmeaDecoder:
    """Decode NMEA sentences into :class:`GnssFix`, :class:`GnssMotion` and :class:`ImuSample`.

    Parameters
    ----------
    max_speed_mps : float, optional
        Largest plausible speed over ground, m/s.
    """

    def __init__(self, *, max_speed_mps: float = 60.0) -> None:
        if not max_speed_mps > 0:
            raise ValueError(f"max_speed_mps must be > 0, got {max_speed_mps!r}")
        self._max_speed_mps = max_speed_mps

    def decode(self, line: str | bytes | bytearray, stamp_s: float) -> tuple[Any, ...]:
        """Decode one sentence.

        Parameters
        ----------
        line : str, bytes or bytearray
            One sentence, with or without the trailing CR LF; any text or bytes (anything
            else is a ``MALFORMED`` record too).
        stamp_s : float
            Reception time, s (POSIX).

        Returns
        -------
        tuple of GnssFix, GnssMotion, ImuSample or ProtocolError
            ``(GnssFix,)`` for GGA, ``(GnssFix, GnssMotion)`` for RMC, ``(GnssMotion,)`` for VTG,
            ``(ImuSample,)`` for $PACC, ``(ProtocolError,)`` for a bad sentence, ``()`` for a
            blank line or a sentence type this decoder does not use. Never raises.
        """
        if isinstance(line, bytes | bytearray):
            try:
                line = bytes(line).decode("ascii")
            except UnicodeDecodeError:
                return (ProtocolError(stamp_s, SOURCE, ErrorKind.MALFORMED, "non-ASCII bytes",
                                      bytes(line[:MAX_LINE_BYTES])),)
        if not isinstance(line, str):
            return (ProtocolError(stamp_s, SOURCE, ErrorKind.MALFORMED,
                                  f"{type(line).__name__} is neither text nor bytes"),)
        text = line.strip()
        if not text:
            return ()
        if len(text) > MAX_LINE_BYTES:
            return (ProtocolError(stamp_s, SOURCE, ErrorKind.MALFORMED,
                                  f"line longer than {MAX_LINE_BYTES} bytes", text[:40]),)
        if not _PRINTABLE.fullmatch(text):
            return (ProtocolError(stamp_s, SOURCE, ErrorKind.MALFORMED,
                                  "not '$' and printable ASCII", text),)
        try:
            sentence = pynmea2.parse(text, check=True)
        except pynmea2.ChecksumError as exc:
            return (ProtocolError(stamp_s, SOURCE, ErrorKind.CHECKSUM, str(exc.args[0]), text),)
        except pynmea2.ParseError as exc:
            return (ProtocolError(stamp_s, SOURCE, ErrorKind.MALFORMED, str(exc.args[0]), text),)
        try:
            return self._convert(sentence, stamp_s)
        except _Invalid as exc:
            return (ProtocolError(stamp_s, SOURCE, *exc.args, text),)

    def _convert(self, sentence: pynmea2.NMEASentence, stamp_s: float) -> tuple[Any, ...]:
        if isinstance(sentence, pynmea2.types.talker.GGA):
            return (self._gga(sentence, stamp_s),)
        if isinstance(sentence, pynmea2.types.talker.RMC):
            return self._rmc(sentence, stamp_s)
        if isinstance(sentence, pynmea2.types.talker.VTG):
            return (self._vtg(sentence, stamp_s),)
        if isinstance(sentence, pynmea2.ProprietarySentence) and sentence.manufacturer == "ACC":
            return (self._pacc(sentence, stamp_s),)
        return ()

    def _motion(
        self, stamp_s: float, knots: float | None, course_deg: float | None
    ) -> GnssMotion:
        speed = None if knots is None else knots * KNOT_MPS
        _checked("speed_mps", speed, 0.0, self._max_speed_mps)
        _checked("course_deg", course_deg, 0.0, 360.0)
        course = None if course_deg is None else math.radians(course_deg)
        return GnssMotion(stamp_s=stamp_s, source=SOURCE, speed_mps=speed, course_rad=course)

    def _gga(self, s: pynmea2.NMEASentence, stamp_s: float) -> GnssFix:
        value = _count(s, 5, "GGA fix quality", max(FixQuality))
        if value is None:
            raise _Invalid(ErrorKind.MALFORMED, "GGA without fix quality")
        quality = FixQuality(value)
        if quality is FixQuality.NONE:
            raise _Invalid(ErrorKind.NO_FIX, "GGA fix quality=0")
        latitude = _coordinate(s, 1, "GGA latitude", "NS", 90.0)
        longitude = _coordinate(s, 3, "GGA longitude", "EW", 180.0)
        if latitude is None or longitude is None:
            raise _Invalid(ErrorKind.MALFORMED, f"GGA fix quality={quality.value} without position")
        msl, separation = _number(s, 8, "GGA altitude"), _number(s, 10, "GGA geoid separation")
        for index, name, height in ((9, "altitude", msl), (11, "geoid separation", separation)):
            if height is not None and _field(s, index) != "M":
                raise _Invalid(ErrorKind.MALFORMED,
                               f"GGA {name} unit={_field(s, index)!r}, expected 'M'")
        altitude = None if msl is None or separation is None else msl + separation
        return GnssFix(
            stamp_s=stamp_s, source=SOURCE, latitude_deg=latitude, longitude_deg=longitude,
            altitude_m=_checked("GGA altitude_m", altitude, *ALTITUDE_RANGE_M),
            quality=quality, satellites=_count(s, 6, "GGA satellites", MAX_SATELLITES),
            hdop=_checked("GGA hdop", _number(s, 7, "GGA hdop"), *HDOP_RANGE),
            time_of_day_s=_time_of_day(s, 0, "GGA time"),
        )

    def _rmc(self, s: pynmea2.NMEASentence, stamp_s: float) -> tuple[GnssFix, GnssMotion]:
        status = _field(s, 1)
        if status == "V":
            raise _Invalid(ErrorKind.NO_FIX, "RMC status='V'")
        if status != "A":
            raise _Invalid(ErrorKind.MALFORMED, f"RMC status={status!r}")
        quality = _mode(s, 11, "RMC")
        latitude = _coordinate(s, 2, "RMC latitude", "NS", 90.0)
        longitude = _coordinate(s, 4, "RMC longitude", "EW", 180.0)
        if latitude is None or longitude is None:
            raise _Invalid(ErrorKind.MALFORMED, "RMC status='A' without position")
        motion = self._motion(stamp_s, _number(s, 6, "RMC speed"), _number(s, 7, "RMC course"))
        time_of_day = _time_of_day(s, 0, "RMC time")
        fix = GnssFix(stamp_s=stamp_s, source=SOURCE, latitude_deg=latitude,
                      longitude_deg=longitude, quality=quality, time_of_day_s=time_of_day,
                      utc_s=_utc(s, 8, time_of_day))
        return fix, motion

    def _vtg(self, s: pynmea2.NMEASentence, stamp_s: float) -> GnssMotion:
        _mode(s, 8, "VTG")  # refuses mode N
        kmh = _number(s, 6, "VTG speed km/h")
        knots = _number(s, 4, "VTG speed kn") if kmh is None else kmh / 3.6 / KNOT_MPS
        return self._motion(stamp_s, knots, _number(s, 0, "VTG course"))

    def _pacc(self, s: pynmea2.NMEASentence, stamp_s: float) -> ImuSample:
        # pynmea2 keeps an empty first field after the manufacturer code "ACC"
        accel = []
        for index, axis in enumerate("xyz", start=1):
            value = _number(s, index, f"PACC {axis}")
            if value is None:
                raise _Invalid(ErrorKind.MALFORMED, f"PACC {axis} missing")
            accel.append(_checked(f"PACC {axis}", value, -MAX_ACCEL_G, MAX_ACCEL_G))
        ax, ay, az = (a * STANDARD_GRAVITY_MPS2 for a in accel)
        return ImuSample(stamp_s=stamp_s, source=SOURCE,
                         accel_x_mps2=ax, accel_y_mps2=ay, accel_z_mps2=az)


class NmeaSerialReader(ThreadedReader):
    """Read NMEA lines from a serial port in a thread and deliver decoded records.

    Parameters
    ----------
    port : serial.Serial or str
        An open port, or a device path / pyserial URL to open (e.g. ``"/dev/ttyUSB0"``).
    sink : callable or queue.Queue
        Receives samples and error records.
    baudrate : int, optional
        Used when ``port`` is a path, bit/s.
    decoder : NmeaDecoder, optional
        Decoder to use (default limits otherwise).
    poll_s : float, optional
        Read timeout, s (bounds the stop latency).
    """

    def __init__(
        self,
        port: serial.Serial | str,
        sink: Sink,
        *,
        baudrate: int = 115200,
        decoder: NmeaDecoder | None = None,
        poll_s: float = 0.05,
    ) -> None:
        super().__init__(sink, source=SOURCE)
        if not poll_s > 0:
            raise ValueError(f"poll_s must be > 0, got {poll_s!r}")
        if isinstance(port, str):
            port = serial.serial_for_url(port, baudrate=baudrate, timeout=poll_s)
        else:
            port.timeout = poll_s
        self._port = port
        self._decoder = decoder or NmeaDecoder()
        self._buffer = b""

    def read_once(self) -> Iterable[Any]:
        """Read what arrived within one poll and decode every complete line.

        A port closed after a failure (:meth:`failed`) is opened again first: a USB adapter
        unplugged and plugged back in (or a ``/dev/serial/by-id`` link that udev points at the
        new device) is read again without restarting the node.
        """
        if not self._port.is_open:
            self._port.open()
        chunk = self._port.read(max(1, self._port.in_waiting))
        if not chunk:
            return []
        stamp_s = time.time()
        *lines, self._buffer = (self._buffer + chunk).split(b"\n")
        if len(self._buffer) > MAX_LINE_BYTES:  # no line end in sight: line noise
            lines.append(self._buffer)
            self._buffer = b""
        return [
            record for line in lines
            for record in guarded(lambda line=line: self._decoder.decode(line, stamp_s),
                                  stamp_s=stamp_s, source=SOURCE, raw=line)
        ]

    def failed(self) -> None:
        """Close the port (the next read opens it) and drop the partial line held."""
        self._port.close()
        self._buffer = b""

    def close(self) -> None:
        """Close the serial port."""
        self._port.close()
