"""NMEA 0183 over serial (pyserial + pynmea2): speed and course, plus $PACC acceleration.

Sentences (NMEA 0183, any talker id; checksum mandatory, XOR of the characters between ``$``
and ``*``):

* RMC -- status (A valid / V void), UTC time, position, speed over ground (kn), course over
  ground (deg true). A GNSS box such as a VBOX emits RMC and VTG on its serial port.
* VTG -- course over ground (deg true), speed over ground (km/h, kn as fallback), FAA mode
  (N = not valid).
* $PACC,x,y,z,m -- proprietary acceleration sentence documented by Cypress Solutions (CTM-200
  report message 135): x, y, z acceleration and the vector magnitude, g. No standard NMEA
  sentence carries acceleration, and the VBOX documents none; a source that sends no $PACC
  gives speed and course only. $PACC axes are taken as the body axes (x forward, y left,
  z up) of the mounted unit; the values include gravity, like an accelerometer.

Other sentence types (GGA, GSV, ...) are ignored (None). Speed beyond ``max_speed_mps`` or
acceleration beyond 16 g come back as ``OUT_OF_RANGE`` records.
"""

from __future__ import annotations

import math
import re
import time
from collections.abc import Iterable
from typing import Any

import pynmea2
import serial

from .reader import Sink, ThreadedReader, guarded
from .records import (
    KNOT_MPS,
    STANDARD_GRAVITY_MPS2,
    ErrorKind,
    GnssMotion,
    ImuSample,
    ProtocolError,
    check_value,
)

SOURCE = "nmea"
MAX_ACCEL_G = 16.0
MAX_LINE_BYTES = 256  # NMEA allows 82 characters; anything much longer is line noise


_NUMBER = re.compile(r"[-+]?(?:\d+\.?\d*|\.\d+)")
_CLOCK = re.compile(r"(\d\d)(\d\d)(\d\d(?:\.\d+)?)")
_DEGREES_MINUTES = re.compile(r"(\d+)(\d\d(?:\.\d*)?)")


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


class NmeaDecoder:
    """Decode NMEA sentences into :class:`GnssMotion` and :class:`ImuSample` records.

    Parameters
    ----------
    max_speed_mps : float, optional
        Largest plausible speed over ground, m/s.
    """

    def __init__(self, *, max_speed_mps: float = 60.0) -> None:
        if not max_speed_mps > 0:
            raise ValueError(f"max_speed_mps must be > 0, got {max_speed_mps!r}")
        self._max_speed_mps = max_speed_mps

    def decode(
        self, line: str | bytes, stamp_s: float
    ) -> GnssMotion | ImuSample | ProtocolError | None:
        """Decode one sentence.

        Parameters
        ----------
        line : str or bytes
            One sentence, with or without the trailing CR LF.
        stamp_s : float
            Reception time, s (POSIX).

        Returns
        -------
        GnssMotion, ImuSample, ProtocolError or None
            A sample for RMC, VTG or $PACC, an error record for a bad sentence, None for a
            blank line or a sentence type this decoder does not use.
        """
        if isinstance(line, bytes):
            try:
                line = line.decode("ascii")
            except UnicodeDecodeError:
                return ProtocolError(stamp_s, SOURCE, ErrorKind.MALFORMED, "non-ASCII bytes", line)
        text = line.strip()
        if not text:
            return None
        try:
            sentence = pynmea2.parse(text, check=True)
        except pynmea2.ChecksumError as exc:
            return ProtocolError(stamp_s, SOURCE, ErrorKind.CHECKSUM, str(exc.args[0]), text)
        except pynmea2.ParseError as exc:
            return ProtocolError(stamp_s, SOURCE, ErrorKind.MALFORMED, str(exc.args[0]), text)
        try:
            return self._convert(sentence, stamp_s)
        except _Invalid as exc:
            return ProtocolError(stamp_s, SOURCE, *exc.args, text)

    def _convert(
        self, sentence: pynmea2.NMEASentence, stamp_s: float
    ) -> GnssMotion | ImuSample | ProtocolError | None:
        if isinstance(sentence, pynmea2.types.talker.RMC):
            return self._rmc(sentence, stamp_s)
        if isinstance(sentence, pynmea2.types.talker.VTG):
            return self._vtg(sentence, stamp_s)
        if isinstance(sentence, pynmea2.ProprietarySentence) and sentence.manufacturer == "ACC":
            return self._pacc(sentence, stamp_s)
        return None

    def _speed_course(self, knots: float | None, course_deg: float | None) -> dict[str, Any]:
        speed = None if knots is None else knots * KNOT_MPS
        _checked("speed_mps", speed, 0.0, self._max_speed_mps)
        _checked("course_deg", course_deg, 0.0, 360.0)
        course = None if course_deg is None else math.radians(course_deg)
        return {"speed_mps": speed, "course_rad": course}

    def _rmc(self, s: pynmea2.NMEASentence, stamp_s: float) -> GnssMotion | ProtocolError:
        if s.status != "A":
            return ProtocolError(stamp_s, SOURCE, ErrorKind.NO_FIX,
                                 f"RMC status={s.status!r}", str(s))
        fields = self._speed_course(_number(s, 6, "RMC speed"), _number(s, 7, "RMC course"))
        return GnssMotion(stamp_s=stamp_s, source=SOURCE,
                          time_of_day_s=_time_of_day(s, 0, "RMC time"),
                          latitude_deg=_coordinate(s, 2, "RMC latitude", "NS", 90.0),
                          longitude_deg=_coordinate(s, 4, "RMC longitude", "EW", 180.0),
                          **fields)

    def _vtg(self, s: pynmea2.NMEASentence, stamp_s: float) -> GnssMotion | ProtocolError:
        if s.faa_mode == "N":
            return ProtocolError(stamp_s, SOURCE, ErrorKind.NO_FIX, "VTG mode='N'", str(s))
        kmh = _number(s, 6, "VTG speed km/h")
        knots = _number(s, 4, "VTG speed kn") if kmh is None else kmh / 3.6 / KNOT_MPS
        fields = self._speed_course(knots, _number(s, 0, "VTG course"))
        return GnssMotion(stamp_s=stamp_s, source=SOURCE, **fields)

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
        if len(self._buffer) > MAX_LINE_BYTES:
            lines.append(self._buffer)
            self._buffer = b""
        records = [
            guarded(lambda line=line: self._decoder.decode(line, stamp_s),
                    stamp_s=stamp_s, source=SOURCE, raw=line)
            if len(line) <= MAX_LINE_BYTES
            else ProtocolError(stamp_s, SOURCE, ErrorKind.MALFORMED,
                               f"line longer than {MAX_LINE_BYTES} bytes", line[:40])
            for line in lines
        ]
        return [r for r in records if r is not None]

    def failed(self) -> None:
        """Close the port (the next read opens it) and drop the partial line held."""
        self._port.close()
        self._buffer = b""

    def close(self) -> None:
        """Close the serial port."""
        self._port.close()
