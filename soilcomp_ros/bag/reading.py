"""Reading the project's topics out of a bag (no ROS): connections checked, messages decoded.

Topics are matched by their name relative to a namespace (``/tractor1/vehicle/imu`` is
``vehicle/imu`` under ``/tractor1``), so a recording of a namespaced graph reads like any other.

The estimation chain's fixed-layout inputs (IMU, ground speed, hitch force, tire pressure,
heading) can be decoded in bulk to the fields the chain reads (:data:`CHAIN_FIELDS`), as
light records with the messages' attribute names; every other message, and any whose bytes
are not laid out as expected, is decoded whole by rosbags.
"""
from __future__ import annotations

import sys
from typing import NamedTuple

import numpy as np

from soilcomp_ros.bag.common import (
    BagError,
    BagReadError,
    NothingToPlayError,
    UnknownTypesError,
)
from soilcomp_ros.bag.run import relative_topic

PROGRESS_MIN_MESSAGES = 5000
"""Bags with fewer messages than this get no progress bar."""
BATCH_MESSAGES = 10_000
"""Messages read before they are decoded together (bounds the raw bytes held)."""


class MissingTopicError(NothingToPlayError):
    """A bag lacks the topics an analysis needs (names the bag and the topics)."""


class TopicTypeError(UnknownTypesError):
    """A topic has another message type than the analysis expects (names bag, topic, types)."""


def connections(reader, path, expected: dict, required=(), namespace: str = "/") -> dict:
    """Return the connections on the expected topics by relative name, types checked.

    Parameters
    ----------
    reader : AnyReader
        The open bag.
    path : path
        The bag, for messages.
    expected : dict
        Relative topic name -> message type.
    required : sequence of str
        Relative topics that must hold messages.
    namespace : str
        The namespace the topics are under.

    Raises
    ------
    NothingToPlayError
        The bag is empty; MissingTopicError when a required topic holds no message.
    TopicTypeError
        A topic has another type than expected.
    """
    if not reader.connections or not reader.message_count:
        raise NothingToPlayError(f"bag {path} is empty (no messages)")
    found = {}
    for conn in reader.connections:
        name = relative_topic(conn.topic, namespace)
        want = expected.get(name)
        if want is None:
            continue
        if conn.msgtype != want:
            raise TopicTypeError(f"bag {path}: topic {conn.topic} has type {conn.msgtype}, "
                                 f"expected {want}")
        found.setdefault(name, []).append(conn)
    present = {name for name, conns in found.items() if any(c.msgcount for c in conns)}
    missing = [t for t in required if t not in present]
    if missing:
        topics = sorted({c.topic for c in reader.connections})
        raise MissingTopicError(f"bag {path} has no messages on {', '.join(missing)} under "
                                f"namespace {namespace} (its topics: "
                                f"{', '.join(topics) or 'none'})")
    return found


def _progress(total: int, enabled: bool | None):
    """Return a tqdm bar on stderr (a no-op when disabled or short)."""
    if enabled is False or total < PROGRESS_MIN_MESSAGES:
        return _NoBar()
    from tqdm import tqdm

    return tqdm(total=total, file=sys.stderr, unit="msg", desc="analysis", leave=False,
                disable=None if enabled is None else not enabled, mininterval=0.5)


class _NoBar:
    def update(self, n=1):
        """Do nothing."""

    def close(self):
        """Do nothing."""


# --- the chain's fields, decoded in bulk -------------------------------------------------------

class Time(NamedTuple):
    """builtin_interfaces/Time."""

    sec: int
    nanosec: int


class Header(NamedTuple):
    """std_msgs/Header."""

    stamp: Time
    frame_id: str


class Vector3(NamedTuple):
    """geometry_msgs/Vector3."""

    x: float
    y: float
    z: float


class Quaternion(NamedTuple):
    """geometry_msgs/Quaternion."""

    x: float
    y: float
    z: float
    w: float


class ImuFields(NamedTuple):
    """sensor_msgs/Imu without orientation and covariances (rad/s, m/s2)."""

    header: Header
    angular_velocity: Vector3
    linear_acceleration: Vector3


class Twist(NamedTuple):
    """geometry_msgs/Twist (m/s, rad/s)."""

    linear: Vector3
    angular: Vector3


class TwistStamped(NamedTuple):
    """geometry_msgs/TwistStamped."""

    header: Header
    twist: Twist


class Wrench(NamedTuple):
    """geometry_msgs/Wrench (N, N m)."""

    force: Vector3
    torque: Vector3


class WrenchStamped(NamedTuple):
    """geometry_msgs/WrenchStamped."""

    header: Header
    wrench: Wrench


class FluidPressure(NamedTuple):
    """sensor_msgs/FluidPressure (Pa, Pa^2)."""

    header: Header
    fluid_pressure: float
    variance: float


class QuaternionStamped(NamedTuple):
    """geometry_msgs/QuaternionStamped."""

    header: Header
    quaternion: Quaternion


CHAIN_FIELDS = {
    "sensor_msgs/msg/Imu": (37, lambda h, d: ImuFields(h, Vector3(*d[13:16]),
                                                       Vector3(*d[25:28]))),
    "geometry_msgs/msg/TwistStamped": (6, lambda h, d: TwistStamped(
        h, Twist(Vector3(*d[0:3]), Vector3(*d[3:6])))),
    "geometry_msgs/msg/WrenchStamped": (6, lambda h, d: WrenchStamped(
        h, Wrench(Vector3(*d[0:3]), Vector3(*d[3:6])))),
    "sensor_msgs/msg/FluidPressure": (2, lambda h, d: FluidPressure(h, d[0], d[1])),
    "geometry_msgs/msg/QuaternionStamped": (4, lambda h, d: QuaternionStamped(
        h, Quaternion(*d))),
}
"""Types made of a std_msgs/Header and float64 fields only: number of float64 after the
header (CDR: the first at the next multiple of 8), and the record of the header and them."""

_HEADER_END = 12
"""Bytes of a Header before its frame_id's characters, after the 4-byte encapsulation."""


def _decode_chain_fields(raws: list, n_doubles: int, record) -> list:
    """Return the records of little-endian CDR messages of one CHAIN_FIELDS type; None where not.

    None (left to rosbags) for a message that is not little-endian CDR or whose length does
    not fit its frame_id's length: rosbags then decodes it, or names why not.
    """
    records = [None] * len(raws)
    lengths = np.fromiter(map(len, raws), dtype=np.int64, count=len(raws))
    frames: dict[bytes, str] = {}
    for length in np.unique(lengths):
        rows = np.flatnonzero(lengths == length)
        if length < 4 + _HEADER_END:
            continue
        data = np.frombuffer(b"".join(raws[i] for i in rows), np.uint8).reshape(rows.size, -1)
        head = np.ascontiguousarray(data[:, :4 + _HEADER_END]).view("<u4")  # encaps, sec, ns, n
        strlen = head[:, 3].astype(np.int64)
        body = 4 + (_HEADER_END + strlen + 7) // 8 * 8
        end = body + 8 * n_doubles
        # rosbags takes up to 3 bytes of padding after the last field
        usable = (data[:, 0] == 0) & (data[:, 1] == 1) & (strlen >= 1) & (end <= length) \
            & (end + 3 >= length)
        sec = head[:, 1].view("<i4").tolist()
        nanosec = head[:, 2].tolist()
        for start in np.unique(body[usable]).tolist():
            these = np.flatnonzero(usable & (body == start))
            values = np.ascontiguousarray(data[these, start:start + 8 * n_doubles]) \
                .view("<f8").tolist()
            for j, doubles in zip(these.tolist(), values, strict=True):
                raw = raws[rows[j]]
                frame = bytes(raw[4 + _HEADER_END:4 + _HEADER_END + strlen[j] - 1])
                name = frames.get(frame)
                if name is None:
                    try:
                        name = frames[frame] = frame.decode()
                    except UnicodeDecodeError:
                        continue
                records[rows[j]] = record(Header(Time(sec[j], nanosec[j]), name), doubles)
    return records


_UNDECODABLE = object()


def _decoded(batch: list, store, chain_fields: bool) -> list:
    """Return the messages of a batch of (topic, msgtype, raw), _UNDECODABLE where not."""
    out = [None] * len(batch)
    if chain_fields:
        by_type: dict[str, list[int]] = {}
        for i, (_, msgtype, _) in enumerate(batch):
            if msgtype in CHAIN_FIELDS:
                by_type.setdefault(msgtype, []).append(i)
        for msgtype, rows in by_type.items():
            records = _decode_chain_fields([batch[i][2] for i in rows], *CHAIN_FIELDS[msgtype])
            for i, msg in zip(rows, records, strict=True):
                out[i] = msg
    for i, (_, msgtype, raw) in enumerate(batch):
        if out[i] is None:
            try:
                out[i] = store.deserialize_cdr(raw, msgtype)
            except Exception:  # rosbags raises several kinds on bytes it cannot decode
                out[i] = _UNDECODABLE
    return out


def messages(reader, found: dict, path, store, counts, progress: bool | None = None,
             start_ns: int | None = None, *, skipped, chain_fields: bool = False):
    """Yield (relative topic, message) in log-time order, from log time ``start_ns`` on.

    ``counts`` (a Counter) counts the messages per relative topic; a message whose bytes do
    not decode as its topic's type is left out and counted in ``skipped`` (a Counter, by
    "<topic> (not decodable as <type>)"). With ``chain_fields``, messages of the
    :data:`CHAIN_FIELDS` types come as light records of the fields the estimation chain
    reads, decoded in bulk; all others as rosbags decodes them.

    Raises
    ------
    BagReadError
        A record cannot be read (names the bag and the message).
    """
    conns = [c for cs in found.values() for c in cs]
    if not conns:                    # rosbags reads every connection when given none
        return
    names = {c.topic: name for name, cs in found.items() for c in cs}
    bar = _progress(sum(c.msgcount for c in conns), progress)
    raws, topic = iter(reader.messages(connections=conns, start=start_ns)), None
    try:
        while True:
            batch, error = [], None
            try:
                for conn, _, raw in raws:
                    batch.append((names[conn.topic], conn.msgtype, raw))
                    if len(batch) == BATCH_MESSAGES:
                        break
            except BagError:
                raise
            except Exception as err:  # rosbags raises many kinds on corrupt records
                error = err
            bar.update(len(batch))
            for (topic, msgtype, _), msg in zip(batch, _decoded(batch, store, chain_fields),
                                                strict=True):
                if msg is _UNDECODABLE:
                    skipped[f"{topic} (not decodable as {msgtype})"] += 1
                    continue
                counts[topic] += 1
                yield topic, msg
            if error is not None:
                after = f", after one of {topic}" if topic else ""
                raise BagReadError(f"bag {path} is corrupt: cannot read message "
                                   f"{sum(counts.values()) + 1}{after}: "
                                   f"{' '.join(str(error).split())}") from error
            if len(batch) < BATCH_MESSAGES:
                return
    finally:
        bar.close()
