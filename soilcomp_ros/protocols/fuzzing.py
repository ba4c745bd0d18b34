"""Fuzzing the decoders: valid, random and mutated inputs for each, and the judge of answers.

Used by ``test/protocols/test_fuzz.py`` (hypothesis drives the generators through
``st.randoms()``) and ``bench/bench_fuzz.py`` (10 000 or more inputs per decoder).

An input is a burst: a few messages (NMEA lines, CAN frames, VTN-416 register blocks) fed in
order to one decoder, 0.01 s apart. Every :class:`FuzzTarget` makes three kinds of burst:

* ``valid`` -- what a healthy sensor sends, with random plausible values;
* ``garbage`` -- random bytes and text, and structured garbage: the sensor's own framing and
  checksum around random field values, so that the field checks are reached;
* ``mutate`` -- a valid burst with one message hit by the error its checksum exists to catch
  (NMEA: one character substituted, inserted or deleted; project CAN frames: one bit flipped
  or one byte replaced; for the VBOX frames and register blocks, which carry no checksum, the
  same errors are made to test the range checks alone).

The judge is written from the documented ranges of the records, not from the decoders' code:
:func:`range_problems` lists the fields of a record outside their physical range,
:func:`judge_burst` adds a record completed by a frame the decoder does not define (a 29-bit
frame with the number of an 11-bit one), and :func:`changed_meaning` lists the records a
mutated burst has that its valid burst has not (on a checksummed protocol, a mutated input
must be refused or mean the same).
"""

from __future__ import annotations

import math
import random
import string
import struct
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from functools import reduce
from typing import Any

from .dbc import encode_frame, load_dbc, xor_checksum
from .load_pins import HitchForceSample, LoadPinDecoder
from .nmea import NmeaDecoder
from .records import FixQuality, GnssFix, GnssMotion, ImuSample, ProtocolError
from .tpms import TirePressureSample, TpmsDecoder
from .vbox_can import VboxCanDecoder
from .vtn416 import (
    FREQUENCY_FAULTS,
    ChannelStatus,
    GaugeChannelReading,
    GaugeScan,
    Vtn416RegisterMap,
)

STEP_S = 0.01
G = 9.80665
VTN_CHANNELS = 4

Burst = list[Any]

# Documented physical ranges, SI, per record type and field (records.py, the DBC comments, the
# module docstrings); None allowed wherever the field is optional.
_RANGES: dict[type, dict[str, tuple[float, float]]] = {
    GnssFix: {
        "latitude_deg": (-90.0, 90.0), "longitude_deg": (-180.0, 180.0),
        "altitude_m": (-1000.0, 10000.0), "satellites": (0, 255), "hdop": (0.0, 99.99),
        "time_of_day_s": (0.0, 86401.0),
        "utc_s": (315532800.0, 3471379200.0),  # 1980-01-01 to 2080-01-02
    },
    GnssMotion: {
        "speed_mps": (0.0, 655.35 * 1852 / 3600), "course_rad": (0.0, 2 * math.pi),
        "vertical_velocity_mps": (-327.68, 327.67), "accel_x_mps2": (-16 * G, 16 * G),
        "accel_y_mps2": (-16 * G, 16 * G), "slip": (-1.0, 1.0),
    },
    ImuSample: {
        **{f"accel_{a}_mps2": (-16 * G, 16 * G) for a in "xyz"},
        **{f"{r}_rate_radps": (-math.radians(1000), math.radians(1000))
           for r in ("yaw", "pitch", "roll")},
        "temperature_c": (-60.0, 150.0),
    },
    TirePressureSample: {
        "tire_index": (0, 15), "pressure_pa": (0.0, 1.0e6), "temperature_c": (-50.0, 150.0),
        "counter": (0, 255),
    },
    HitchForceSample: {
        "draft_force_n": (-400e3, 400e3), "vertical_force_n": (-400e3, 400e3),
    },
}
_PIN_RATING_N = 200e3
_GAUGE_BAND_HZ = (300.0, 7000.0)
_GAUGE_TEMPERATURE_C = (-50.0, 150.0)


@dataclass(frozen=True)
class FuzzTarget:
    """One decoder under fuzz.

    Attributes
    ----------
    name : str
        Name in reports.
    new : callable
        Make a fresh decoder.
    feed : callable
        ``feed(decoder, message, stamp_s)`` returns the decoder's tuple of records.
    valid, garbage : callable
        ``f(rnd)`` returns a burst (a list of messages) from a ``random.Random``.
    mutate : callable
        ``mutate(rnd, burst)`` returns a copy of a valid burst with one message corrupted.
    checksummed : bool
        The protocol carries a checksum: a mutated burst must not change meaning.
    foreign : callable
        ``foreign(decoder, message)``: the message is none of the decoder's, so it must not
        complete a sample.
    """

    name: str
    new: Callable[[], Any]
    feed: Callable[[Any, Any, float], tuple[Any, ...]]
    valid: Callable[[random.Random], Burst]
    garbage: Callable[[random.Random], Burst]
    mutate: Callable[[random.Random, Burst], Burst]
    checksummed: bool
    foreign: Callable[[Any, Any], bool] = lambda decoder, message: False


def _outside(name: str, value: Any, bounds: tuple[float, float]) -> list[str]:
    if value is None:
        return []
    if isinstance(value, bool) or not isinstance(value, int | float) or not math.isfinite(value):
        return [f"{name}={value!r}"]
    low, high = bounds
    slack = 1e-12 * max(abs(low), abs(high))  # the decoders' unit conversions round
    if low - slack <= value <= high + slack:
        return []
    return [f"{name}={value!r} outside [{low}, {high}]"]


def range_problems(record: Any) -> list[str]:
    """Return the fields of ``record`` outside their documented physical range (empty: fine)."""
    if isinstance(record, ProtocolError):
        return [] if record.detail else ["ProtocolError without detail"]
    problems = [p for name, bounds in _RANGES.get(type(record), {}).items()
                for p in _outside(name, getattr(record, name), bounds)]
    if isinstance(record, GnssFix):
        problems += [] if record.quality is None or isinstance(record.quality, FixQuality) \
            else [f"quality={record.quality!r}"]
        problems += [] if record.quality is not FixQuality.NONE else ["a fix with quality NONE"]
    elif isinstance(record, HitchForceSample):
        for side, pin in (("left", record.left), ("right", record.right)):
            for axis in ("x", "z"):
                problems += _outside(f"{side}.force_{axis}_n", getattr(pin, f"force_{axis}_n"),
                                     (-_PIN_RATING_N, _PIN_RATING_N))
        if record.draft_force_n != record.left.force_x_n + record.right.force_x_n:
            problems.append("draft_force_n is not the sum of the pins")
    elif isinstance(record, GaugeScan):
        problems += _outside("scan_counter", record.scan_counter, (0, 0xFFFF))
        for c in record.channels:
            problems += _channel_problems(c)
    elif type(record) not in _RANGES:
        problems.append(f"unknown record type {type(record).__name__}")
    return problems


def _channel_problems(c: GaugeChannelReading) -> list[str]:
    problems = [] if int(c.status) & ~0x1F == 0 else [f"channel {c.channel} status {c.status!r}"]
    if bool(c.status & FREQUENCY_FAULTS) != math.isnan(c.frequency_hz):
        problems.append(f"channel {c.channel}: frequency {c.frequency_hz} with {c.status!r}")
    elif not math.isnan(c.frequency_hz):
        problems += _outside(f"channel {c.channel} frequency_hz", c.frequency_hz, _GAUGE_BAND_HZ)
    if bool(c.status & ChannelStatus.THERMISTOR_FAULT) != math.isnan(c.temperature_c):
        problems.append(f"channel {c.channel}: temperature {c.temperature_c} with {c.status!r}")
    elif not math.isnan(c.temperature_c):
        problems += _outside(f"channel {c.channel} temperature_c", c.temperature_c,
                             _GAUGE_TEMPERATURE_C)
    return problems


def accepted(records: Sequence[Any]) -> list[Any]:
    """Return the records of an answer that are samples, not error records."""
    return [r for r in records if not isinstance(r, ProtocolError)]


def changed_meaning(target: FuzzTarget, valid: Burst, mutated: Burst) -> list[Any]:
    """Return the samples decoded from ``mutated`` that ``valid`` did not give.

    Each burst goes to a fresh decoder of ``target``.
    """
    original = accepted(judge_burst(target, target.new(), valid)[0])
    return [r for r in accepted(judge_burst(target, target.new(), mutated)[0])
            if r not in original]


def judge_burst(target: FuzzTarget, decoder: Any, burst: Burst) -> tuple[list[Any], list[str]]:
    """Feed a burst to ``decoder``, messages ``STEP_S`` apart.

    Returns
    -------
    tuple of (list, list of str)
        All records, and what is wrong with them: fields outside their range, a record
        completed by a message the decoder does not define.
    """
    records, problems = [], []
    for i, message in enumerate(burst):
        answer = target.feed(decoder, message, 100.0 + STEP_S * i)
        if not isinstance(answer, tuple):
            problems.append(f"answer {answer!r} is not a tuple")
            continue
        records += answer
        problems += [p for r in answer for p in range_problems(r)]
        if accepted(answer) and target.foreign(decoder, message):
            problems.append(f"{message!r} is not the decoder's, yet gave {accepted(answer)}")
    return records, problems


# -- NMEA ----------------------------------------------------------------------------------

_TALKERS = ("GP", "GN", "GL", "GA")


def _sentence(body: str) -> str:
    return f"${body}*{reduce(lambda a, c: a ^ ord(c), body, 0):02X}"


def _lat(rnd: random.Random) -> tuple[str, str]:
    return f"{rnd.randint(0, 89):02d}{rnd.uniform(0, 59.9999):07.4f}", rnd.choice("NS")


def _lon(rnd: random.Random) -> tuple[str, str]:
    return f"{rnd.randint(0, 179):03d}{rnd.uniform(0, 59.9999):07.4f}", rnd.choice("EW")


def _clock(rnd: random.Random) -> str:
    return f"{rnd.randint(0, 23):02d}{rnd.randint(0, 59):02d}{rnd.uniform(0, 59.99):05.2f}"


def _nmea_body(rnd: random.Random) -> list[str]:
    kind = rnd.choice(("GGA", "RMC", "VTG", "PACC"))
    talker = rnd.choice(_TALKERS)
    if kind == "GGA":
        return [f"{talker}GGA", _clock(rnd), *_lat(rnd), *_lon(rnd), str(rnd.randint(1, 9)),
                f"{rnd.randint(4, 40):02d}", f"{rnd.uniform(0.5, 9):.1f}",
                f"{rnd.uniform(-100, 3000):.1f}", "M", f"{rnd.uniform(-100, 80):.1f}", "M", "", ""]
    if kind == "RMC":
        date = f"{rnd.randint(1, 28):02d}{rnd.randint(1, 12):02d}{rnd.randint(0, 99):02d}"
        return [f"{talker}RMC", _clock(rnd), "A", *_lat(rnd), *_lon(rnd),
                f"{rnd.uniform(0, 50):.2f}", f"{rnd.uniform(0, 359.9):.1f}", date, "", "",
                rnd.choice("ADEFMPRS")]
    if kind == "VTG":
        knots = rnd.uniform(0, 50)
        return [f"{talker}VTG", f"{rnd.uniform(0, 359.9):.2f}", "T", "", "M", f"{knots:.2f}",
                "N", f"{knots * 1.852:.2f}", "K", rnd.choice("ADE")]
    accel = [rnd.uniform(-2, 2) for _ in range(3)]
    return ["PACC", *(f"{a:.2f}" for a in accel), f"{math.hypot(*accel):.2f}"]


def _nmea_valid(rnd: random.Random) -> Burst:
    lines = [_sentence(",".join(_nmea_body(rnd))) for _ in range(rnd.randint(1, 3))]
    return [line.encode() + b"\r\n" if rnd.random() < 0.5 else line for line in lines]


_TOKENS = ("", "0", "-1", "99999999", "1e9", "nan", "inf", ".", "-", "+5", "A", "V", "N", "E",
           "W", "S", "M", "Z", "12a", "000000", "245959", "236099", "9999.9999", "18100.0",
           "0000.0000", "3200", "99.99", "-0.0", "1_0", " 5", "29022", "310299", "320114")


def _garbage_field(rnd: random.Random, field: str) -> str:
    """Return a field in its own format with random digits (hour 47, 95 deg), a token or noise."""
    form = rnd.random()
    if form < 0.5:
        return "".join(str(rnd.randrange(10)) if c.isdigit() else c for c in field)
    if form < 0.85:
        return rnd.choice(_TOKENS)
    return "".join(rnd.choice(string.ascii_letters + string.digits + ".-+ ")
                   for _ in range(rnd.randint(0, 12)))


def _nmea_garbage(rnd: random.Random) -> Burst:
    burst: Burst = []
    for _ in range(rnd.randint(1, 3)):
        form = rnd.random()
        if form < 0.2:  # raw bytes
            burst.append(rnd.randbytes(rnd.randint(0, 90)))
        elif form < 0.35:  # printable text after a '$'
            text = "".join(rnd.choice(string.printable) for _ in range(rnd.randint(0, 90)))
            burst.append("$" + text)
        else:  # a real sentence's framing and checksum around garbage fields
            body = _nmea_body(rnd)
            for _ in range(rnd.randint(1, 3)):
                index = rnd.randrange(1, len(body))
                body[index] = _garbage_field(rnd, body[index])
            if rnd.random() < 0.2:
                body = body[: rnd.randint(1, len(body))]
            burst.append(_sentence(",".join(body)))
    return burst


def _nmea_mutate(rnd: random.Random, burst: Burst) -> Burst:
    burst = list(burst)
    index = rnd.randrange(len(burst))
    line = burst[index]
    text = line.decode() if isinstance(line, bytes) else line
    body = text.rstrip("\r\n")
    at = rnd.randrange(len(body))
    edit = rnd.choice(("substitute", "insert", "delete"))
    if edit == "substitute":
        new = rnd.choice([c for c in string.printable if c != body[at]])
        body = body[:at] + new + body[at + 1:]
    elif edit == "insert":
        body = body[:at] + rnd.choice(string.printable) + body[at:]
    else:
        body = body[:at] + body[at + 1:]
    mutated = body + text[len(text.rstrip("\r\n")):]
    burst[index] = mutated.encode() if isinstance(line, bytes) else mutated
    return burst


# -- CAN -----------------------------------------------------------------------------------

def _frame(frame_id: int, data: bytes, extended_id: bool = False) -> tuple[int, bool, bytes]:
    return frame_id, extended_id, data


def _feed_frame(decoder: Any, message: tuple[int, bool, bytes], stamp_s: float) -> tuple:
    frame_id, extended_id, data = message
    return decoder.decode(frame_id, data, stamp_s, extended_id=extended_id)


def _foreign_frame(decoder: Any, message: tuple[int, bool, bytes]) -> bool:
    frame_id, extended_id, _ = message
    return extended_id or frame_id not in decoder.frame_ids


def _raw_value(rnd: random.Random, signal: Any) -> float:
    """Return a raw signal value anywhere in its field, near an end of its range, or all ones."""
    if signal.is_float:
        return rnd.choice((math.nan, math.inf, -math.inf, 1e30, -0.0,
                           rnd.uniform(-2, 2) * max(abs(signal.minimum), abs(signal.maximum))))
    low, high = (-(1 << (signal.length - 1)), (1 << (signal.length - 1)) - 1) \
        if signal.is_signed else (0, (1 << signal.length) - 1)
    form = rnd.random()
    if form < 0.4:
        return rnd.randint(low, high)
    if form < 0.85:
        end = rnd.choice((signal.minimum, signal.maximum))
        raw = round(signal.conversion.scaled_to_raw(end)) + rnd.randint(-3, 3)
        return min(high, max(low, raw * rnd.choice((1, 1, 1, 2))))
    return rnd.choice((high, low, 0))


def _can_garbage(rnd: random.Random, db: Any, valid: Callable[[random.Random], Burst]) -> Burst:
    """Return a valid burst with garbage in some fields (checksums right) or whole frames."""
    burst: Burst = []
    for frame_id, extended_id, data in valid(rnd):
        form = rnd.random()
        if form < 0.15:  # any bytes, any length, maybe with a right checksum
            data = rnd.randbytes(8 if rnd.random() < 0.5 else rnd.randint(0, 12))
            if rnd.random() < 0.5 and data:
                data = data[:-1] + bytes([xor_checksum(data[:-1])])
        elif form < 0.8:  # the frame's own layout and checksum around garbage values
            message = db.get_message_by_frame_id(frame_id)
            values = message.decode(data, decode_choices=False, scaling=False)
            for signal in rnd.sample(message.signals, rnd.randint(1, min(2, len(message.signals)))):
                values[signal.name] = _raw_value(rnd, signal)
            data = encode_frame(db, message.name, values, raw=True)[1]
        if rnd.random() < 0.1:  # a 29-bit frame, or a frame of another id
            frame_id, extended_id = rnd.choice(((frame_id, True), (rnd.randrange(1 << 29), True),
                                                (rnd.randrange(0x800), False)))
        burst.append(_frame(frame_id, data, extended_id))
    return burst


def _can_mutate(rnd: random.Random, burst: Burst) -> Burst:
    burst = list(burst)
    index = rnd.randrange(len(burst))
    frame_id, extended_id, data = burst[index]
    data = bytearray(data)
    at = rnd.randrange(len(data))
    if rnd.random() < 0.5:
        data[at] ^= 1 << rnd.randrange(8)
    else:
        data[at] = rnd.choice([b for b in range(256) if b != data[at]])
    burst[index] = _frame(frame_id, bytes(data), extended_id)
    return burst


_SENSORS = load_dbc("soilcomp_sensors")
_VBOX = load_dbc("vbox")


def _tpms_valid(rnd: random.Random) -> Burst:
    return [_frame(*encode_frame(_SENSORS, "TPMS_TIRE", {
        "TireIndex": rnd.randint(0, 15), "Pressure": 100 * rnd.randint(0, 10_000),
        "Temperature": rnd.randint(-50, 150), "SensorFault": int(rnd.random() < 0.1),
        "LowBattery": rnd.randint(0, 1), "RapidLeak": rnd.randint(0, 1),
        "Counter": rnd.randint(0, 255)})) for _ in range(rnd.randint(1, 3))]


def _pins_valid(rnd: random.Random) -> Burst:
    return [_frame(*encode_frame(_SENSORS, name, {
        "ForceX": rnd.randint(-200_000, 200_000), "ForceZ": rnd.randint(-200_000, 200_000),
        "Overload": int(rnd.random() < 0.1), "SensorFault": int(rnd.random() < 0.05),
        "Counter": rnd.randint(0, 15)})) for name in ("LOADPIN_LEFT", "LOADPIN_RIGHT")]


def _vbox_valid(rnd: random.Random) -> Burst:
    if rnd.random() < 0.5:
        cycle = [
            ("VBOX_GNSS_1", {"Satellites": rnd.randint(3, 30),
                             "TimeSinceMidnight": rnd.uniform(0, 86399),
                             "LatitudeMinutes": rnd.uniform(-5399, 5399)}),
            ("VBOX_GNSS_2", {"LongitudeMinutesWest": rnd.uniform(-10799, 10799),
                             "SpeedKnots": rnd.uniform(0, 60), "HeadingDeg": rnd.uniform(0, 359)}),
            ("VBOX_GNSS_3", {"AltitudeWgs84": rnd.uniform(-100, 3000),
                             "VerticalVelocity": rnd.uniform(-5, 5), "MemorySpaceUsed": 0,
                             "LoggerStatus": 0, "HemisphereStatus": 0}),
            ("SOILCOMP_SLIP", {"WheelSpeed": rnd.uniform(0, 60), "SlipRatio": rnd.uniform(-1, 1)}),
            ("VBOX_GNSS_4", {"BrakeTriggerDistance": 0, "LongitudinalAccelG": rnd.uniform(-1, 1),
                             "LateralAccelG": rnd.uniform(-1, 1)}),
        ]
        return [_frame(*encode_frame(_VBOX, name, values)) for name, values in cycle]
    floats = [rnd.uniform(-100, 100), rnd.uniform(-2, 2), rnd.uniform(-2, 2),
              rnd.uniform(-20, 60), rnd.uniform(-100, 100), rnd.uniform(-100, 100),
              rnd.uniform(0, 2)]
    payloads = [floats[0:2], floats[2:4], floats[4:6], floats[6:7]]
    return [_frame(0x600 + i, struct.pack(">" + "f" * len(p), *p).ljust(8, b"\0"))
            for i, p in enumerate(payloads)]


# -- VTN-416 register blocks -----------------------------------------------------------------

def _vtn_map() -> Vtn416RegisterMap:
    return Vtn416RegisterMap(VTN_CHANNELS)


def _vtn_valid(rnd: random.Random) -> Burst:
    statuses = list(ChannelStatus)
    readings = [GaugeChannelReading(c + 1, rnd.uniform(300, 7000), rnd.uniform(-40, 80),
                                    rnd.choice(statuses) if rnd.random() < 0.2 else
                                    ChannelStatus.OK) for c in range(VTN_CHANNELS)]
    return [_vtn_map().encode(readings, scan_counter=rnd.randrange(0x10000))]


def _vtn_garbage(rnd: random.Random) -> Burst:
    count = _vtn_map().register_count
    if rnd.random() < 0.15:  # any length, any integers
        return [[rnd.randint(-5, 70_000) for _ in range(rnd.randint(0, count + 4))]]
    registers = _vtn_valid(rnd)[0]  # a valid block with a few words of garbage
    for _ in range(rnd.randint(1, 4)):
        registers[rnd.randrange(count)] = rnd.choice(
            (0, 1, 0x7FFF, 0x8000, 0x8001, 0xFFFF, rnd.randrange(0x10000)))
    return [registers]


def _vtn_mutate(rnd: random.Random, burst: Burst) -> Burst:
    registers = list(burst[0])
    at = rnd.randrange(len(registers))
    registers[at] = (registers[at] + rnd.randrange(1, 0x10000)) % 0x10000
    return [registers]


TARGETS: tuple[FuzzTarget, ...] = (
    FuzzTarget("nmea", NmeaDecoder, lambda d, line, t: d.decode(line, t), _nmea_valid,
               _nmea_garbage, _nmea_mutate, checksummed=True),
    FuzzTarget("vbox_can", VboxCanDecoder, _feed_frame, _vbox_valid,
               lambda rnd: _can_garbage(rnd, _VBOX, _vbox_valid),
               _can_mutate, checksummed=False, foreign=_foreign_frame),
    FuzzTarget("tpms_can", TpmsDecoder, _feed_frame, _tpms_valid,
               lambda rnd: _can_garbage(rnd, _SENSORS, _tpms_valid), _can_mutate,
               checksummed=True,
               foreign=_foreign_frame),
    FuzzTarget("load_pin_can", LoadPinDecoder, _feed_frame, _pins_valid,
               lambda rnd: _can_garbage(rnd, _SENSORS, _pins_valid), _can_mutate,
               checksummed=True, foreign=_foreign_frame),
    FuzzTarget("vtn416_registers", _vtn_map,
               lambda m, registers, t: (m.decode(registers, t),), _vtn_valid, _vtn_garbage,
               _vtn_mutate, checksummed=False),
)
