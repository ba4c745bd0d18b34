"""DBC access for the CAN decoders: load the shipped databases, encode and check frames.

Two DBC files ship in ``soilcomp_ros/protocols/dbc/``:

* ``vbox.dbc`` -- VBOX-style GNSS output (0x301-0x304), the IMU04-style IMU output
  (0x600-0x603) and the project slip frame 0x3A0; see :mod:`soilcomp_ros.protocols.vbox_can`.
* ``soilcomp_sensors.dbc`` -- project-defined TPMS (0x4F0) and hitch load-pin (0x4E0/0x4E1)
  frames; byte 8 is the XOR of bytes 1-7, an all-ones value field means "not available".

:func:`decode_frame` does the checks common to all CAN decoders (unknown id, an 11-bit id
received as a 29-bit one or the reverse, payload length, checksum, not-available sentinel, NaN,
value outside the DBC signal range) and returns the signals in DBC units or a
:class:`~soilcomp_ros.protocols.records.ProtocolError`. Every frame of the shipped databases
has an 11-bit (standard) identifier; a 29-bit frame with the same number is another frame.
"""

from __future__ import annotations

import math
from collections.abc import Collection, Mapping
from functools import cache
from pathlib import Path

import cantools
from cantools.database.can import Database, Message, Signal

from .records import ErrorKind, ProtocolError, check_value

DBC_DIR = Path(__file__).with_name("dbc")
DBC_NAMES = ("vbox", "soilcomp_sensors")
CHECKSUM_SIGNAL = "Checksum"


@cache
def load_dbc(name: str) -> Database:
    """Load a shipped DBC by name.

    Parameters
    ----------
    name : str
        One of :data:`DBC_NAMES`.

    Returns
    -------
    cantools.database.can.Database
        The parsed database (cached).
    """
    if name not in DBC_NAMES:
        raise ValueError(f"name must be one of {DBC_NAMES}, got {name!r}")
    return cantools.database.load_file(DBC_DIR / f"{name}.dbc")


def format_frame_id(frame_id: int, extended_id: bool = False) -> str:
    """Name a CAN id for messages: ``0x4F0`` (11-bit) or ``0x000004F0 (29-bit)``."""
    return f"0x{frame_id:08X} (29-bit)" if extended_id else f"0x{frame_id:X}"


def unknown_frame(
    frame_id: int, data: bytes, stamp_s: float, source: str, extended_id: bool = False
) -> ProtocolError:
    """Return the ``UNKNOWN_ID`` record of a frame that no decoder (or DBC message) defines."""
    return ProtocolError(stamp_s, source, ErrorKind.UNKNOWN_ID,
                         f"frame_id={format_frame_id(frame_id, extended_id)}", bytes(data))


def xor_checksum(data: bytes) -> int:
    """XOR of all bytes of ``data`` (bytes 1-7 of a project frame give its byte 8)."""
    value = 0
    for byte in data:
        value ^= byte
    return value


def encode_frame(
    db: Database, message_name: str, signals: Mapping[str, float], *, raw: bool = False
) -> tuple[int, bytes]:
    """Encode a frame with cantools, filling in the XOR checksum when the message has one.

    Parameters
    ----------
    db : Database
        A database from :func:`load_dbc`.
    message_name : str
        DBC message name, e.g. ``"TPMS_TIRE"``.
    signals : mapping of str to float
        Signal values in DBC units (raw integers when ``raw``); the checksum may be omitted.
    raw : bool, optional
        Encode unscaled raw values without range checks (to build sentinel or faulty frames).

    Returns
    -------
    tuple of (int, bytes)
        Arbitration id and payload.
    """
    message = db.get_message_by_name(message_name)
    values = dict(signals)
    has_checksum = any(s.name == CHECKSUM_SIGNAL for s in message.signals)
    if has_checksum:
        values.setdefault(CHECKSUM_SIGNAL, 0)
    data = bytearray(message.encode(values, scaling=not raw, strict=not raw))
    if has_checksum:
        data[-1] = xor_checksum(data[:-1])
    return message.frame_id, bytes(data)


def decode_frame(
    db: Database,
    frame_id: int,
    data: bytes,
    stamp_s: float,
    source: str,
    *,
    extended_id: bool = False,
    not_available: Collection[str] = (),
) -> dict[str, float | None] | ProtocolError:
    """Decode and check one CAN frame against the DBC.

    Parameters
    ----------
    db : Database
        A database from :func:`load_dbc`.
    frame_id : int
        Arbitration id.
    data : bytes
        Payload.
    stamp_s : float
        Reception time, s, copied into an error record.
    source : str
        Wire format name for error records.
    extended_id : bool, optional
        The frame came with a 29-bit identifier.
    not_available : collection of str, optional
        Signals whose all-ones raw value (max positive when signed) means "not available";
        such signals decode to None.

    Returns
    -------
    dict of str to float or None, or ProtocolError
        Signal values in the DBC units, or the reason the frame was rejected.
    """
    data = bytes(data)
    try:
        message = db.get_message_by_frame_id(frame_id)
    except KeyError:
        return unknown_frame(frame_id, data, stamp_s, source, extended_id)
    if message.is_extended_frame != extended_id:
        return unknown_frame(frame_id, data, stamp_s, source, extended_id)
    if len(data) < message.length:
        return ProtocolError(
            stamp_s, source, ErrorKind.TRUNCATED,
            f"{message.name}: {len(data)} of {message.length} bytes", data,
        )
    if len(data) > message.length:
        return ProtocolError(
            stamp_s, source, ErrorKind.MALFORMED,
            f"{message.name}: {len(data)} bytes, expected {message.length}", data,
        )
    raw_values = message.decode(data, decode_choices=False, scaling=False)
    if CHECKSUM_SIGNAL in raw_values and raw_values[CHECKSUM_SIGNAL] != xor_checksum(data[:-1]):
        return ProtocolError(
            stamp_s, source, ErrorKind.CHECKSUM,
            f"{message.name}: checksum 0x{raw_values[CHECKSUM_SIGNAL]:02X}, "
            f"expected 0x{xor_checksum(data[:-1]):02X}", data,
        )
    return _scaled(message, raw_values, stamp_s, source, not_available, data)


def _scaled(
    message: Message,
    raw_values: Mapping[str, float],
    stamp_s: float,
    source: str,
    not_available: Collection[str],
    data: bytes,
) -> dict[str, float | None] | ProtocolError:
    values: dict[str, float | None] = {}
    for signal in message.signals:
        raw = raw_values[signal.name]
        if signal.name in not_available and raw == _all_ones(signal):
            values[signal.name] = None
            continue
        value = float(signal.conversion.raw_to_scaled(raw, decode_choices=False))
        name = f"{message.name}.{signal.name}"
        problem = check_value(name, value, signal.minimum, signal.maximum)
        if problem is not None:
            return ProtocolError(stamp_s, source, *problem, data)
        values[signal.name] = value
    return values


def _all_ones(signal: Signal) -> float:
    bits = signal.length - 1 if signal.is_signed else signal.length
    return math.ldexp(1.0, bits) - 1.0
