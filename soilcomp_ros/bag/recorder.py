"""Bag recorder: subscribes raw to topics and writes an MCAP rosbag2 that survives a kill.

Run as ``python -m soilcomp_ros.bag.recorder OUTPUT [options]`` (``--help`` lists them).
The bag is split into one complete MCAP file per ``--split`` seconds (default 1 s, file names
``<bag>_<i>.mcap`` as rosbag2 splits them) and metadata.yaml is rewritten (atomically) after each
file is closed, so a recorder killed with SIGKILL leaves a readable bag that lacks only the file
being written, at most the last second. ``--reindex BAG`` salvages that last file (its complete
records) and rebuilds metadata.yaml from the MCAP files.
"""
from __future__ import annotations

import argparse
import json
import logging
import os
import signal
import sys
import threading
import time
from dataclasses import dataclass, field
from functools import cache
from io import StringIO
from pathlib import Path

from mcap.exceptions import McapError
from mcap.records import Channel, Message, Schema
from mcap.stream_reader import StreamReader
from mcap.writer import CompressionType
from mcap.writer import Writer as McapWriter
from rosbags.rosbag2.metadata import dump_qos_v9
from ruamel.yaml import YAML

from soilcomp_ros.bag.common import (
    EXIT_OK,
    LOG,
    BagError,
    BagReadError,
    build_typestore,
    message_class,
    message_definition,
    open_bag,
    qos_from_values,
)
from soilcomp_ros.graph import TOOLS_ENCLAVE, security_args

METADATA = "metadata.yaml"
ROOT_KEY = "rosbag2_bagfile_information"
IGNORED_TOPICS = ("/rosout", "/parameter_events")
#: Name of the recorder command's node.
NODE_NAME = "soilcomp_recorder"
PROGRESS_S = 0.05
"""Shortest wall time between two progress lines (s)."""


@dataclass
class TopicInfo:
    """A recorded topic: type, full definition, RIHS01 hash and the publishers' offered QoS."""

    name: str
    msgtype: str
    msgdef: str
    rihs01: str
    offered_qos: list = field(default_factory=list)


@dataclass
class FileInfo:
    """One closed MCAP file of the bag: name, messages per topic, first and last time (ns)."""

    path: str
    counts: dict[str, int] = field(default_factory=dict)
    start_ns: int = 2**63 - 1
    end_ns: int = 0

    def add(self, topic: str, stamp_ns: int) -> None:
        """Count one message of ``topic`` logged at ``stamp_ns`` (ns)."""
        self.counts[topic] = self.counts.get(topic, 0) + 1
        self.start_ns = min(self.start_ns, stamp_ns)
        self.end_ns = max(self.end_ns, stamp_ns)

    @property
    def message_count(self) -> int:
        """Messages in the file."""
        return sum(self.counts.values())


class BagWriter:
    """Writes a rosbag2 (version 9, MCAP) as a series of complete MCAP files.

    Parameters
    ----------
    path : Path
        Bag directory to create (must not exist).
    compression : str
        "none" or "zstd" (chunk compression).

    Raises
    ------
    BagError
        ``path`` exists already.
    """

    def __init__(self, path, compression: str = "none"):
        self.path = Path(path)
        if self.path.exists():
            raise BagError(f"output bag {self.path} exists already")
        self.path.mkdir(parents=True)
        self.compression = {"none": CompressionType.NONE, "zstd": CompressionType.ZSTD}[
            compression]
        self.topics: dict[str, TopicInfo] = {}
        self.files: list[FileInfo] = []
        self._current: FileInfo | None = None
        self._writer = self._stream = None
        self._channels: dict[str, int] = {}
        self._channel_metadata: dict[str, dict[str, str]] = {}
        write_metadata(self.path, self.topics.values(), self.files)

    def add_topic(self, info: TopicInfo) -> None:
        """Declare a topic; it enters each file with its first message there."""
        self.topics[info.name] = info
        self._channel_metadata[info.name] = {
            "offered_qos_profiles": _yaml(dump_qos_v9(info.offered_qos)).strip()}

    def write(self, topic: str, log_time_ns: int, data: bytes, publish_time_ns: int = 0) -> None:
        """Append one serialized message of a declared ``topic`` (times in ns)."""
        if self._writer is None:
            self._open_file()
        channel = self._channels.get(topic)
        if channel is None:
            info = self.topics[topic]
            schema = self._writer.register_schema(info.msgtype, "ros2msg", info.msgdef.encode())
            channel = self._writer.register_channel(topic, "cdr", schema,
                                                    self._channel_metadata[topic])
            self._channels[topic] = channel
        self._writer.add_message(channel, log_time_ns, data, publish_time_ns or log_time_ns)
        self._current.add(topic, log_time_ns)

    def _open_file(self) -> None:
        name = f"{self.path.name}_{len(self.files)}.mcap"
        self._stream = open(self.path / name, "wb")
        self._writer = McapWriter(self._stream, compression=self.compression)
        self._writer.start(profile="ros2", library="soilcomp_ros recorder")
        self._current = FileInfo(name)
        self._channels = {}

    def roll(self) -> None:
        """Close the current file (if it holds messages) and rewrite metadata.yaml."""
        if self._writer is None:
            return
        self._writer.finish()
        self._stream.close()
        self.files.append(self._current)
        self._writer = self._stream = self._current = None
        write_metadata(self.path, self.topics.values(), self.files)

    def close(self) -> None:
        """Close the bag: the last file and metadata.yaml."""
        self.roll()

    @property
    def counts(self) -> dict[str, int]:
        """Messages written per topic, the open file included."""
        counts = {name: 0 for name in self.topics}
        for info in self.files + ([self._current] if self._current else []):
            for topic, n in info.counts.items():
                counts[topic] += n
        return counts


_YAML = YAML(typ="safe")
_YAML.default_flow_style = False


def _yaml(data) -> str:
    out = StringIO()
    _YAML.dump(data, out)
    return out.getvalue()


def write_metadata(path: Path, topics, files) -> None:
    """Write ``path``/metadata.yaml (rosbag2 version 9, MCAP) for closed ``files``, atomically.

    The text is that of one YAML dump of the whole document, assembled from pieces cached per
    file and per topic (``_metadata_text``): a rewrite takes about 2 ms, where the whole dump
    took 12 ms plus 0.35 ms per file of the bag.

    Parameters
    ----------
    path : Path
        Bag directory.
    topics : iterable of TopicInfo
        Topics of the bag.
    files : list of FileInfo
        Closed MCAP files, in order.
    """
    topics = list(topics)
    start = min((f.start_ns for f in files if f.message_count), default=0)
    end = max((f.end_ns for f in files if f.message_count), default=0)
    totals = {t.name: sum(f.counts.get(t.name, 0) for f in files) for t in topics}
    entries = {
        "version": 9,
        "storage_identifier": "mcap",
        "relative_file_paths": [_path_yaml(f.path) for f in files],
        "duration": {"nanoseconds": max(0, end - start)},
        "starting_time": {"nanoseconds_since_epoch": start},
        "message_count": sum(totals.values()),
        "topics_with_message_count": [  # keys are sorted: message_count first
            f"  - message_count: {totals[t.name]}\n    topic_metadata:\n"
            + _topic_yaml(t.name, t.msgtype, t.rihs01, tuple(t.offered_qos)) for t in topics],
        "compression_format": "",
        "compression_mode": "",
        "files": [_file_yaml(f.path, f.start_ns, max(0, f.end_ns - f.start_ns), f.message_count)
                  for f in files if f.message_count],
        "custom_data": None,
        "ros_distro": "jazzy",
    }
    tmp = path / (METADATA + ".tmp")
    tmp.write_text(_metadata_text(entries), "utf8")
    os.replace(tmp, path / METADATA)


def _metadata_text(entries: dict) -> str:
    """Return the text of metadata.yaml holding ``entries``, whose lists hold item texts.

    In block style YAML renders an entry of the root mapping, or an item of a list, alone as
    within the whole document (nothing is shared, so there are no anchors): the text is a dump
    of each run of other entries, and each non-empty list's key line and item texts.
    """
    parts, plain = [f"{ROOT_KEY}:\n"], {}
    for key, value in sorted(entries.items()):
        if isinstance(value, list) and value:
            if plain:
                parts.append(_yaml({ROOT_KEY: plain}).split("\n", 1)[1])
                plain = {}
            parts += [f"  {key}:\n", *value]
        else:
            plain[key] = value
    if plain:
        parts.append(_yaml({ROOT_KEY: plain}).split("\n", 1)[1])
    return "".join(parts)


def _item_yaml(key: str, item) -> str:
    """Return the text of ``item`` in the list ``key`` of metadata.yaml."""
    return _yaml({ROOT_KEY: {key: [item]}}).split("\n", 2)[2]


# The item texts are cached: one per file and topic of the bags this process writes.
@cache
def _path_yaml(path: str) -> str:
    """Return the item text of a file in relative_file_paths."""
    return _item_yaml("relative_file_paths", path)


@cache
def _file_yaml(path: str, start_ns: int, duration_ns: int, count: int) -> str:
    """Return the item text of a file in files (times in ns)."""
    return _item_yaml("files", {
        "path": path, "starting_time": {"nanoseconds_since_epoch": start_ns},
        "duration": {"nanoseconds": duration_ns}, "message_count": count})


@cache
def _topic_yaml(name: str, msgtype: str, rihs01: str, offered_qos: tuple) -> str:
    """Return the lines of a topic's topic_metadata below its key line."""
    return _item_yaml("topics_with_message_count", {"topic_metadata": {
        "name": name, "type": msgtype, "serialization_format": "cdr",
        "offered_qos_profiles": dump_qos_v9(list(offered_qos)),
        "type_description_hash": rihs01}}).split("\n", 1)[1]


def salvage_mcap(path: Path) -> int:
    """Rewrite a truncated MCAP file with its complete records; return the messages kept.

    Parameters
    ----------
    path : Path
        MCAP file whose end (summary, footer, maybe a chunk) is missing or corrupt.

    Returns
    -------
    int
        Messages recovered.
    """
    schemas, channels, messages = {}, {}, []
    with open(path, "rb") as stream:
        try:
            for record in StreamReader(stream, validate_crcs=True).records:
                if isinstance(record, Schema):
                    schemas[record.id] = record
                elif isinstance(record, Channel):
                    channels[record.id] = record
                elif isinstance(record, Message) and record.channel_id in channels:
                    messages.append(record)
        except (McapError, ValueError, EOFError, OSError, KeyError) as err:
            LOG.warning("%s: truncated or corrupt after %d messages (%s)", path, len(messages),
                        type(err).__name__)
    tmp = path.with_suffix(".mcap.tmp")
    with open(tmp, "wb") as stream:
        writer = McapWriter(stream, compression=CompressionType.NONE)
        writer.start(profile="ros2", library="soilcomp_ros reindex")
        ids = {}
        for cid, chan in channels.items():
            schema = schemas.get(chan.schema_id)
            sid = writer.register_schema(schema.name, schema.encoding, schema.data) \
                if schema else 0
            ids[cid] = writer.register_channel(chan.topic, chan.message_encoding, sid,
                                               chan.metadata)
        for msg in sorted(messages, key=lambda m: m.log_time):
            writer.add_message(ids[msg.channel_id], msg.log_time, msg.data, msg.publish_time,
                               msg.sequence)
        writer.finish()
    os.replace(tmp, path)
    return len(messages)


def reindex(bag) -> dict[str, int]:
    """Repair a bag left by a killed recorder: salvage unreadable MCAP files, rebuild metadata.

    Parameters
    ----------
    bag : Path or str
        Bag directory with ``*.mcap`` files (metadata.yaml may be missing or stale).

    Returns
    -------
    dict
        Messages per topic in the repaired bag.

    Raises
    ------
    BagReadError
        The directory holds no MCAP file.
    """
    bag = Path(bag)
    paths = sorted(bag.glob("*.mcap"), key=_split_index)
    if not paths:
        raise BagReadError(f"bag {bag} holds no .mcap file")
    topics, files = {}, []
    for path in paths:
        try:
            reader = open_bag(path)
        except BagReadError:
            salvage_mcap(path)
            reader = open_bag(path)
        try:
            info = FileInfo(path.name)
            for conn in reader.connections:
                topics.setdefault(conn.topic, TopicInfo(
                    conn.topic, conn.msgtype, conn.msgdef.data, conn.digest,
                    list(conn.ext.offered_qos_profiles)))
            for conn, stamp, _ in reader.messages():
                info.add(conn.topic, stamp)
            files.append(info)
        finally:
            reader.close()
    write_metadata(bag, topics.values(), files)
    return {t: sum(f.counts.get(t, 0) for f in files) for t in topics}


def _split_index(path: Path):
    stem = path.stem.rsplit("_", 1)
    return (int(stem[1]) if len(stem) == 2 and stem[1].isdigit() else -1, path.name)


class Recorder:
    """Records topics of the ROS graph seen by ``node`` into a rosbag2 (MCAP).

    Parameters
    ----------
    node : rclpy.node.Node
        Node to subscribe with; spin it (the recorder works from its callbacks and timers).
    output : Path or str
        Bag directory to create.
    topics : list of str or None
        Topics to record (they may appear later).
    namespace : str or None
        Record every topic under this namespace (with ``topics``, both).
    split_s : float
        Close an MCAP file and rewrite metadata.yaml every this many seconds (s, > 0).
    discovery_period_s : float
        How often the graph is searched for new topics (s, > 0); without ``namespace`` the
        search stops once every one of ``topics`` is subscribed (or rejected).
    compression : str
        "none" or "zstd".

    Raises
    ------
    ValueError
        No topic and no namespace, or a period <= 0.
    BagError
        ``output`` exists.
    """

    def __init__(self, node, output, topics=None, namespace=None, split_s: float = 1.0,
                 discovery_period_s: float = 0.2, compression: str = "none"):
        from rclpy.clock import Clock, ClockType

        if not topics and namespace is None:
            raise ValueError("Recorder needs topics or a namespace (namespace='/' for all)")
        for name, value in (("split_s", split_s), ("discovery_period_s", discovery_period_s)):
            if not value > 0:
                raise ValueError(f"Recorder {name} must be > 0, got {value!r}")
        self.node = node
        self.wanted = set(topics or ())
        self.namespace = None if namespace is None else namespace.rstrip("/") + "/"
        self.writer = BagWriter(output, compression)
        self.typestore = build_typestore()
        self._subscriptions = {}
        self._writers: dict[str, _MessageWriter] = {}
        self._rejected = set()
        steady = Clock(clock_type=ClockType.STEADY_TIME)
        self._discovery = node.create_timer(discovery_period_s, self.discover, clock=steady)
        self._timers = [self._discovery, node.create_timer(split_s, self.writer.roll,
                                                           clock=steady)]
        self.discover()

    @property
    def counts(self) -> dict[str, int]:
        """Messages recorded per topic so far."""
        return self.writer.counts

    @property
    def topics(self) -> list[str]:
        """Topics subscribed so far."""
        return sorted(self._subscriptions)

    @property
    def last_arrival_s(self) -> float:
        """Monotonic time (s) the latest message arrived; 0 before the first."""
        return max((w.arrived for w in self._writers.values()), default=0.0)

    def _selected(self, topic: str) -> bool:
        if topic in self.wanted:
            return True
        return (self.namespace is not None and topic not in IGNORED_TOPICS
                and (self.namespace == "/" or topic.startswith(self.namespace)))

    def discover(self) -> None:
        """Subscribe to selected topics that have appeared in the graph.

        Without a namespace the discovery timer is cancelled once every wanted topic is
        subscribed or rejected: nothing is left to find, and each search lists the graph.
        """
        for topic, types in self.node.get_topic_names_and_types():
            if topic in self._subscriptions or topic in self._rejected or \
                    not self._selected(topic):
                continue
            publishers = self.node.get_publishers_info_by_topic(topic)
            if publishers:
                self._subscribe(topic, types, publishers)
        if self.namespace is None and self.wanted <= self._subscriptions.keys() | self._rejected:
            self._discovery.cancel()

    def _subscribe(self, topic, types, publishers) -> None:
        from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy

        msgtype = types[0]
        if len(types) > 1:
            LOG.warning("topic %s has several types %s; recording %s", topic, types, msgtype)
        try:
            cls = message_class(msgtype, self.typestore)
        except ValueError as err:
            LOG.warning("topic %s not recorded: %s", topic, err)
            self._rejected.add(topic)
            return
        offered = [_rosbags_qos(p.qos_profile) for p in publishers]
        msgdef, rihs01 = message_definition(self.typestore, msgtype)
        self.writer.add_topic(TopicInfo(topic, msgtype, msgdef, rihs01, offered))
        best_effort = any(p.qos_profile.reliability == ReliabilityPolicy.BEST_EFFORT
                          for p in publishers)
        latched = all(p.qos_profile.durability == DurabilityPolicy.TRANSIENT_LOCAL
                      for p in publishers)
        qos = QoSProfile(
            history=HistoryPolicy.KEEP_ALL,
            reliability=ReliabilityPolicy.BEST_EFFORT if best_effort
            else ReliabilityPolicy.RELIABLE,
            durability=DurabilityPolicy.TRANSIENT_LOCAL if latched
            else DurabilityPolicy.VOLATILE)
        self._writers[topic] = _MessageWriter(topic, self.node.get_clock(), self.writer)
        self._subscriptions[topic] = self.node.create_subscription(
            cls, topic, self._writers[topic], qos, raw=True)
        LOG.info("recording %s (%s)", topic, msgtype)

    def drain(self, executor, idle_s: float = 0.3, timeout_s: float = 10.0) -> None:
        """Spin ``executor`` until no message has arrived for ``idle_s`` (s), at most ``timeout_s``.

        Call before ``close`` so that what DDS delivered (and acknowledged to the publishers)
        is written too.
        """
        end = time.monotonic() + timeout_s
        idle_since = time.monotonic()
        while time.monotonic() < end and time.monotonic() - idle_since < idle_s:
            before = sum(self.counts.values())
            executor.spin_once(timeout_sec=idle_s / 4)
            if sum(self.counts.values()) != before:
                idle_since = time.monotonic()

    def close(self) -> None:
        """Stop recording and close the bag (last file and metadata.yaml)."""
        for timer in self._timers:
            self.node.destroy_timer(timer)
        for sub in self._subscriptions.values():
            self.node.destroy_subscription(sub)
        self.writer.close()


class _MessageWriter:
    """Raw subscription callback of one topic: writes each message, stamped with ``clock``.

    The log time is the clock's time at arrival (sim time under use_sim_time), the publish
    time the publisher's source timestamp (ns). Messages that arrive before the clock runs
    (sim time 0 before the first /clock) wait and are written with its first time, so that
    no message is logged at 0. ``arrived`` is the monotonic time (s) of the latest message.
    """

    def __init__(self, topic: str, clock, writer: BagWriter):
        self._topic, self._now, self._write = topic, clock.now, writer.write
        self._waiting = []
        self.arrived = 0.0

    def __call__(self, data, info) -> None:
        """Write one message (serialized ``data``, its message ``info``)."""
        self.arrived = time.monotonic()
        now = self._now().nanoseconds
        published = info.get("source_timestamp", 0) if info else 0
        if not now:
            self._waiting.append((data, published))
            return
        for waiting, at in self._waiting:
            self._write(self._topic, now, waiting, at)
        self._waiting.clear()
        self._write(self._topic, now, data, published)


def _rosbags_qos(profile):
    return qos_from_values(
        profile.history.value, profile.depth, profile.reliability.value,
        profile.durability.value, profile.deadline.nanoseconds, profile.lifespan.nanoseconds,
        profile.liveliness.value, profile.liveliness_lease_duration.nanoseconds)


def build_parser() -> argparse.ArgumentParser:
    """Return the argument parser of the recorder command."""
    parser = argparse.ArgumentParser(
        prog="soilcomp record",
        description="Record topics to an MCAP rosbag2 that loses at most the last second "
                    "when the recorder is killed.",
        epilog="exit codes: 0 ok, 1 other error (e.g. output exists), 2 usage, "
               "3 bag unreadable (--reindex); SIGINT/SIGTERM stop it normally (0)")
    parser.add_argument("output", type=Path, help="bag directory to create (or repair)")
    parser.add_argument("-t", "--topics", nargs="+", default=[], metavar="TOPIC",
                        help="topics to record")
    parser.add_argument("-n", "--namespace", help="record every topic under this namespace")
    parser.add_argument("-a", "--all", action="store_true",
                        help="record every topic (but /rosout, /parameter_events)")
    parser.add_argument("--split", type=float, default=1.0, metavar="S",
                        help="close an MCAP file every S seconds (default 1)")
    parser.add_argument("--duration", type=float, metavar="S", help="stop after S seconds")
    parser.add_argument("--compression", choices=("none", "zstd"), default="none")
    parser.add_argument("--use-sim-time", action="store_true",
                        help="stamp messages with /clock time instead of the system clock")
    parser.add_argument("--progress", action="store_true",
                        help="print a line 'progress <time> <counts as JSON>' on stdout when "
                             "the counts change (time: monotonic s of the latest message)")
    parser.add_argument("--reindex", action="store_true",
                        help="repair OUTPUT (a bag of a killed recorder) instead of recording")
    return parser


def main(argv=None) -> int:
    """Run the recorder command with ``argv`` (default: the command line); return the exit code.

    It records until SIGINT/SIGTERM (exit code 0) or ``--duration``, writes what has arrived
    until the topics fall silent for 0.3 s, closes the bag and prints the messages per topic.
    """
    parser = build_parser()
    args = parser.parse_args(argv)
    for option, value in (("--split", args.split), ("--duration", args.duration)):
        if value is not None and not value > 0:       # also NaN
            parser.error(f"{option} must be a time > 0 s, got {value:g}")
    logging.basicConfig(level=logging.INFO, format="%(levelname)s: %(message)s")
    if args.reindex:
        try:
            counts = reindex(args.output)
        except BagError as err:
            LOG.error("%s", err)
            return err.exit_code
        _print_counts(counts)
        return EXIT_OK
    if not (args.topics or args.namespace or args.all):
        parser.error("give --topics, --namespace or --all")
    import rclpy
    from rclpy.executors import SingleThreadedExecutor
    from rclpy.node import Node
    from rclpy.parameter import Parameter
    from rclpy.signals import SignalHandlerOptions

    stop = threading.Event()
    for sig in (signal.SIGINT, signal.SIGTERM):
        signal.signal(sig, lambda *_: stop.set())
    rclpy.init(args=security_args(TOOLS_ENCLAVE), signal_handler_options=SignalHandlerOptions.NO)
    node = Node(NODE_NAME, parameter_overrides=[
        Parameter("use_sim_time", Parameter.Type.BOOL, args.use_sim_time)])
    recorder, code = None, EXIT_OK
    try:
        recorder = Recorder(node, args.output, args.topics,
                            "/" if args.all else args.namespace, args.split,
                            compression=args.compression)
        print(f"recording to {args.output}", flush=True)
        executor = SingleThreadedExecutor()
        executor.add_node(node)
        deadline = time.monotonic() + args.duration if args.duration else None
        reported, reported_s = None, 0.0
        while not stop.is_set() and (deadline is None or time.monotonic() < deadline):
            executor.spin_once(timeout_sec=PROGRESS_S)
            if args.progress and time.monotonic() - reported_s >= PROGRESS_S and \
                    (progress := _progress(recorder)) != reported:
                print(progress, flush=True)
                reported, reported_s = progress, time.monotonic()
        recorder.drain(executor)
    except BagError as err:
        LOG.error("%s", err)
        code = err.exit_code
    finally:
        if recorder is not None:
            recorder.close()
            _print_counts(recorder.counts)
        node.destroy_node()
        rclpy.try_shutdown()
    return code


def _progress(recorder: Recorder) -> str:
    """Return a progress line: ``progress <monotonic time of the last message> <counts>``."""
    return f"progress {recorder.last_arrival_s:.6f} {json.dumps(recorder.counts)}"


def _print_counts(counts) -> None:
    for topic, count in sorted(counts.items()):
        print(f"{topic}\t{count}")
    print(f"total\t{sum(counts.values())}", flush=True)


if __name__ == "__main__":
    sys.exit(main())
