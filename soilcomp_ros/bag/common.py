"""What the bag player and recorder share: errors and exit codes, typestore, QoS, bag opening.

No rclpy here: the QoS helpers work on plain values so the offline tools can use them too.
"""
from __future__ import annotations

import importlib
import logging
import os
import re
import struct
from dataclasses import dataclass, field
from pathlib import Path

from rosbags.highlevel import AnyReader
from rosbags.interfaces import (
    Qos,
    QosDurability,
    QosHistory,
    QosLiveliness,
    QosReliability,
    QosTime,
)
from rosbags.typesys import Stores, get_types_from_msg, get_typestore
from rosbags.typesys.store import Typestore

LOG = logging.getLogger("soilcomp_ros.bag")

EXIT_OK = 0
EXIT_ERROR = 1
EXIT_USAGE = 2
EXIT_BAG_UNREADABLE = 3
EXIT_NOTHING_TO_PLAY = 4
EXIT_UNKNOWN_TYPES = 5
EXIT_SUBSCRIBERS_MISSING = 6
EXIT_INTERRUPTED = 130

RELIABLE_QOS = Qos(
    QosHistory.KEEP_LAST, 1000, QosReliability.RELIABLE, QosDurability.VOLATILE,
    QosTime(0, 0), QosTime(0, 0), QosLiveliness.AUTOMATIC, QosTime(0, 0), False,
)

_NS = 1_000_000_000
_HEADER_STAMP = struct.Struct("<iI")


class BagError(ValueError):
    """A bag cannot be used as asked; ``exit_code`` is what a command returns for it."""

    exit_code = EXIT_ERROR


class BagReadError(BagError):
    """A bag is missing, truncated or corrupt (names the path)."""

    exit_code = EXIT_BAG_UNREADABLE


class NothingToPlayError(BagError):
    """A bag holds no message on the selected topics (empty bag, bad offset or topic list)."""

    exit_code = EXIT_NOTHING_TO_PLAY


class UnknownTypesError(BagError):
    """No selected topic has a message type that can be imported or defined."""

    exit_code = EXIT_UNKNOWN_TYPES


class SubscribersMissingError(BagError):
    """The expected subscribers did not match the player's publishers in time."""

    exit_code = EXIT_SUBSCRIBERS_MISSING


def open_bag(path: Path | str) -> AnyReader:
    """Open a rosbag2 (directory with metadata.yaml, or one .mcap/.db3 file) for reading.

    The bag is checked whole first (``soilcomp_ros.bag.integrity``): its files, its
    metadata against its files, every MCAP record and CRC, its definitions against the
    installed ones.

    Parameters
    ----------
    path : Path or str
        Bag directory or storage file.

    Returns
    -------
    AnyReader
        The open reader (close it, or use it as a context manager).

    Raises
    ------
    BagReadError
        The path is missing, or the bag is truncated, corrupt or inconsistent (one line
        naming the path and the cause).
    """
    from soilcomp_ros.bag.integrity import check_contents, check_files, one_line

    path = Path(path)
    if not path.exists():
        raise BagReadError(f"bag {path} does not exist")
    contents = check_files(path)
    try:
        reader = AnyReader([path])
        reader.open()
    except Exception as err:  # rosbags raises many kinds on what it cannot read
        raise BagReadError(f"bag {path} cannot be read: {one_line(err)}") from err
    try:
        check_contents(reader, path, contents, build_typestore())
    except BaseException:
        reader.close()
        raise
    return reader


TYPE_NAME = re.compile(r"[A-Za-z][A-Za-z0-9_]*/msg/[A-Za-z][A-Za-z0-9_]*")
"""A message type name: ``package/msg/Name``."""


def message_class(msgtype: str, store: Typestore):
    """Import the rclpy class of ``msgtype`` ("pkg/msg/Name"), a type of ``store``.

    Only the types of the known store (:func:`build_typestore`: ROS 2 Jazzy's and
    soilcomp_ros's) are imported: a type name read from a bag or from the graph never chooses
    a module that is not an interface package.

    Raises
    ------
    ValueError
        The type name is malformed, not in ``store``, or cannot be imported.
    """
    if not TYPE_NAME.fullmatch(msgtype):
        raise ValueError(f"message type {msgtype!r} is not of the form pkg/msg/Name")
    if msgtype not in store.fielddefs:
        raise ValueError(f"message type {msgtype!r} is not a known ROS 2 Jazzy or soilcomp_ros "
                         "type: not imported")
    package, _, name = msgtype.split("/")
    try:
        return getattr(importlib.import_module(f"{package}.msg"), name)
    except (ImportError, AttributeError) as err:
        raise ValueError(f"message type {msgtype!r} cannot be imported: {err}") from err


def build_typestore() -> Typestore:
    """Return the known types: the ROS 2 Jazzy typestore plus soilcomp_ros's messages.

    Returns
    -------
    Typestore
        A rosbags typestore.
    """
    store = get_typestore(Stores.ROS2_JAZZY)
    from soilcomp_ros.graph import share_dir

    msg_dir = share_dir() / "msg"  # colcon share (rosidl installs the .msg), pip copy, source
    _register_msg_files(store, "soilcomp_ros", sorted(msg_dir.glob("*.msg")))
    return store


def _nested_type_names(fieldtype) -> list[str]:
    kind, detail = fieldtype
    if kind.name == "NAME":
        return [detail]
    if kind.name in ("ARRAY", "SEQUENCE") and detail[0][0].name == "NAME":
        return [detail[0][1]]
    return []


def _register_msg_files(store: Typestore, package: str, paths) -> None:
    types = {}
    for path in paths:
        types.update(get_types_from_msg(path.read_text(), f"{package}/msg/{path.stem}"))
    store.register(types)


def message_definition(store: Typestore, msgtype: str) -> tuple[str, str]:
    """Return the full ROS 2 message definition (nested types included) and its RIHS01 hash.

    Parameters
    ----------
    store : Typestore
        Typestore that defines ``msgtype``.
    msgtype : str
        Type name, "pkg/msg/Name".

    Returns
    -------
    tuple of str
        (definition text with ``MSG:`` separators, "RIHS01_..." hash).
    """
    text, _ = store.generate_msgdef(msgtype, ros_version=2)
    return text, store.hash_rihs01(msgtype)


def qos_time(nanoseconds: int) -> QosTime:
    """Split ``nanoseconds`` (ns, >= 0) into a rosbags QosTime (s, ns)."""
    return QosTime(int(nanoseconds) // _NS, int(nanoseconds) % _NS)


def qos_from_values(history: int, depth: int, reliability: int, durability: int,
                    deadline_ns: int, lifespan_ns: int, liveliness: int,
                    lease_ns: int) -> Qos:
    """Build a rosbags Qos from the numeric policy values rmw and rclpy use.

    The enum values of rmw (history, reliability, durability, liveliness) equal those of
    rosbags.interfaces; durations are in ns.
    """
    return Qos(QosHistory(history), int(depth), QosReliability(reliability),
               QosDurability(durability), qos_time(deadline_ns), qos_time(lifespan_ns),
               QosLiveliness(liveliness), qos_time(lease_ns), False)


def playback_qos(offered: list[Qos], lossless: bool) -> Qos:
    """Choose the QoS a player offers for a topic from the QoS recorded in the bag.

    Parameters
    ----------
    offered : list of Qos
        Offered QoS profiles recorded for the topic (may be empty).
    lossless : bool
        As-fast-as-possible mode: reliable, keep-all history, whatever was recorded.

    Returns
    -------
    Qos
        Reliability and durability as recorded (reliable when unknown or mixed), keep-last
        history at least 1000 deep, or keep-all when ``lossless``.
    """
    reliability = QosReliability.RELIABLE
    durability = QosDurability.VOLATILE
    depth = RELIABLE_QOS.depth
    if offered:
        if all(q.reliability == QosReliability.BEST_EFFORT for q in offered):
            reliability = QosReliability.BEST_EFFORT
        if all(q.durability == QosDurability.TRANSIENT_LOCAL for q in offered):
            durability = QosDurability.TRANSIENT_LOCAL
        depth = max([depth] + [q.depth for q in offered])
    history = QosHistory.KEEP_LAST
    if lossless:
        reliability, history = QosReliability.RELIABLE, QosHistory.KEEP_ALL
    return RELIABLE_QOS._replace(history=history, depth=depth, reliability=reliability,
                                 durability=durability)


def header_stamp_ns(raw: bytes | memoryview) -> int:
    """Return header.stamp (ns) of a little-endian CDR message that starts with std_msgs/Header.

    Parameters
    ----------
    raw : bytes
        Serialized message: 4-byte encapsulation header, then stamp.sec (int32),
        stamp.nanosec (uint32).

    Returns
    -------
    int
        The stamp in ns.
    """
    sec, nanosec = _HEADER_STAMP.unpack_from(raw, 4)
    return sec * _NS + nanosec


def starts_with_header(store: Typestore, msgtype: str) -> bool:
    """Tell whether the first field of ``msgtype`` in ``store`` is a std_msgs/msg/Header."""
    fields = store.fielddefs.get(msgtype, ((), ()))[1]
    return bool(fields) and _nested_type_names(fields[0][1]) == ["std_msgs/msg/Header"] \
        and fields[0][1][0].name == "NAME"


@dataclass
class ClockJumpDetector:
    """Warns where a bag's time jumps: recording-time gaps and header stamps going backwards.

    Parameters
    ----------
    bag : str
        Bag name used in the warnings.
    max_gap_ns : int
        Gap (ns) between consecutive messages, or between consecutive header stamps of a topic,
        above which a jump is reported.
    """

    bag: str
    max_gap_ns: int
    gaps: int = 0
    backwards: dict[str, int] = field(default_factory=dict)
    _last_log: int | None = None
    _last_stamp: dict[str, int] = field(default_factory=dict)

    def recording_gap(self, topic: str, log_time_ns: int) -> bool:
        """Record a message's recording time (ns); True (and a warning) after a long gap."""
        last, self._last_log = self._last_log, log_time_ns
        if last is None or log_time_ns - last <= self.max_gap_ns:
            return False
        self.gaps += 1
        LOG.warning("bag %s: clock jumps %.3f s forward before %s at t=%.3f s (gap limit %.3f s)",
                    self.bag, (log_time_ns - last) / _NS, topic, log_time_ns / _NS,
                    self.max_gap_ns / _NS)
        return True

    def header_stamp(self, topic: str, stamp_ns: int) -> None:
        """Record a topic's header stamp (ns); warn the first time it goes backwards or jumps."""
        last = self._last_stamp.get(topic)
        self._last_stamp[topic] = stamp_ns
        if last is None:
            return
        if stamp_ns < last:
            count = self.backwards.get(topic, 0) + 1
            self.backwards[topic] = count
            if count == 1:
                LOG.warning("bag %s: header.stamp of %s goes backwards by %.3f s at %.3f s",
                            self.bag, topic, (last - stamp_ns) / _NS, stamp_ns / _NS)
        elif stamp_ns - last > self.max_gap_ns:
            LOG.warning("bag %s: header.stamp of %s jumps %.3f s forward at %.3f s",
                        self.bag, topic, (stamp_ns - last) / _NS, stamp_ns / _NS)


def is_url(bag) -> bool:
    """Whether a bag is given as a URL (``s3://bucket/season/bag1``, ``file:///...``)."""
    return "://" in str(bag)


def shown_path(path) -> str:
    """Return a bag's path as the reader knows it, never an install path.

    A bag in a folder named bags (the bundled ones, installed or not) as bags/<name>, one
    under the working directory relative to it, any other as given.
    """
    path = Path(path)
    if path.parent.name == "bags":
        return f"bags/{path.name}"
    return os.path.relpath(path) if path.is_absolute() and path.is_relative_to(Path.cwd()) \
        else str(path)
