"""Bag recorder: subscribes raw to topics and writes an MCAP rosbag2 as rosbag2 Jazzy does.

Run as ``python -m soilcomp_ros.bag.recorder OUTPUT [options]`` (``--help`` lists them).
The bag is one MCAP file per ``--split`` seconds of log time (default 5 min, file names
``<bag>_<i>.mcap`` as rosbag2 splits them), zstd-chunked, its channels carrying
``offered_qos_profiles`` and ``topic_type_hash`` as rosbag2 writes them. Every file is a
complete MCAP file after each flush (:mod:`soilcomp_ros.bag.mcap_file`), and metadata.yaml is
rewritten (atomically) after it: a flush comes once a message has waited ``FLUSH_S`` of wall
time or of its topic's log time, so a recorder killed with SIGKILL leaves a bag that rosbags,
mcap and ``ros2 bag`` read as it is, lacking at most the last half second. ``--reindex BAG``
salvages a file cut short in the middle of a flush (its complete chunks) and rebuilds
metadata.yaml from the MCAP files.

The log time of a message is the recorder's clock at its arrival (``--log-time receive``, as
``ros2 bag record``), or its header stamp (``--log-time header``, the replay's: outputs carry
the stamps of their inputs, so in a fast replay the log time is the message time, not the time
the clock has run ahead to). A message without a header stamp (or stamped 0) that arrives before
the clock runs (sim time 0 before the first /clock) waits for the clock's first time: no message
is logged at 0.
"""
from __future__ import annotations

import argparse
import contextlib
import json
import logging
import math
import os
import signal
import sys
import threading
import time
from dataclasses import dataclass, field
from functools import lru_cache
from io import StringIO
from pathlib import Path

from mcap.records import Channel, Message, Metadata, Schema
from mcap.stream_reader import StreamReader
from rosbags.rosbag2.metadata import dump_qos_v9
from ruamel.yaml import YAML

from soilcomp_ros.bag.common import (
    EXIT_OK,
    LOG,
    BagError,
    BagReadError,
    build_typestore,
    header_stamp_ns,
    message_class,
    message_definition,
    open_bag,
    qos_from_values,
    starts_with_header,
)
from soilcomp_ros.bag.integrity import METADATA, check_mcap
from soilcomp_ros.bag.mcap_file import CHUNK_BYTES, COMPRESSIONS, McapFile
from soilcomp_ros.graph import TOOLS_ENCLAVE, security_args

STAGED_METADATA = METADATA + ".tmp"
"""metadata.yaml written beside it, then renamed over it."""
ROOT_KEY = "rosbag2_bagfile_information"
ROS_DISTRO = "jazzy"
IGNORED_TOPICS = ("/rosout", "/parameter_events")
#: Name of the recorder command's node.
NODE_NAME = "soilcomp_recorder"
PROGRESS_S = 0.05
"""Shortest wall time between two progress lines (s)."""
SPLIT_S = 300.0
"""Default log time (s) one MCAP file of a bag covers."""
FLUSH_S = 0.5
"""Longest a message waits unflushed, in wall time and in its topic's log time (s): what a
killed recorder loses."""
LOG_TIMES = ("receive", "header")
_NS = 1_000_000_000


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
    """One MCAP file of the bag: name, messages per topic, first and last log time (ns)."""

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
    """Writes a rosbag2 (version 9, MCAP) that reads whole at every moment but a flush.

    Parameters
    ----------
    path : Path
        Bag directory to create (must not exist).
    compression : str
        Chunk compression, "zstd" or "none".
    split_s : float
        Log time (s) a file covers: a message logged this long after the first of its file
        begins the next file (inf: one file).
    flush_s : float or None
        Flush the file (its chunk, summary and metadata.yaml) once a topic's unflushed
        messages span this much log time (s); None: only when the chunk holds CHUNK_BYTES
        (always a flush), and at the end. The recorder flushes by wall time too
        (:meth:`flush`).

    Raises
    ------
    BagError
        ``path`` exists already.
    """

    def __init__(self, path, compression: str = "zstd", split_s: float = SPLIT_S,
                 flush_s: float | None = FLUSH_S):
        self.path = Path(path)
        if compression not in COMPRESSIONS:
            raise ValueError(f"compression must be one of {COMPRESSIONS}, got {compression!r}")
        if self.path.exists():
            raise BagError(f"output bag {self.path} exists already")
        self.path.mkdir(parents=True)
        self.compression = compression
        self._split_ns = round(split_s * _NS) if math.isfinite(split_s) else math.inf
        self._flush_ns = None if flush_s is None else round(flush_s * _NS)
        self.topics: dict[str, TopicInfo] = {}
        self.files: list[FileInfo] = []
        """The closed files, then the open one."""
        self._file: McapFile | None = None
        self._channels: dict[str, int] = {}
        self._schemas: dict[str, int] = {}
        self._waiting_since: dict[str, int] = {}
        """Per topic, the log time (ns) of its oldest message not yet flushed."""
        self.write_error: OSError | None = None
        """Why the last flush failed; None when it succeeded."""
        self._retry_at = 0.0
        write_metadata(self.path, self.topics.values(), self.files)

    def add_topic(self, info: TopicInfo) -> None:
        """Declare a topic; it enters each file with its first message there."""
        self.topics[info.name] = info

    def write(self, topic: str, log_time_ns: int, data: bytes, publish_time_ns: int = 0) -> None:
        """Append one serialized message of a declared ``topic`` (times in ns)."""
        if self._file is not None and log_time_ns >= self.files[-1].start_ns + self._split_ns \
                and self._may_flush():
            self.roll()
        if self._file is None:
            self._open_file()
        channel = self._channels.get(topic)
        if channel is None:
            channel = self._channels[topic] = self._add_channel(self.topics[topic])
        self._file.add_message(channel, log_time_ns, data, publish_time_ns or log_time_ns)
        self.files[-1].add(topic, log_time_ns)
        since = self._waiting_since.setdefault(topic, log_time_ns)
        if (self._file.chunk_bytes >= CHUNK_BYTES or self._flush_ns is not None
                and log_time_ns - since >= self._flush_ns) and self._may_flush():
            self.flush()

    def _may_flush(self) -> bool:
        """Whether a flush may be tried now: not within FLUSH_S of one that failed."""
        return self.write_error is None or time.monotonic() >= self._retry_at

    def _add_channel(self, info: TopicInfo) -> int:
        schema = self._schemas.get(info.msgtype)
        if schema is None:
            schema = self._schemas[info.msgtype] = self._file.add_schema(
                info.msgtype, "ros2msg", info.msgdef.encode())
        return self._file.add_channel(info.name, "cdr", schema, channel_metadata(info))

    def _open_file(self) -> None:
        name = f"{self.path.name}_{len(self.files)}.mcap"
        self._file = McapFile(self.path / name, self.compression,
                              library="soilcomp_ros recorder",
                              metadata={"rosbag2": {"ROS_DISTRO": ROS_DISTRO}})
        self.files.append(FileInfo(name))
        self._channels, self._schemas = {}, {}

    def flush(self) -> bool:
        """Write what waits to the open file and rewrite metadata.yaml; return whether it did.

        metadata.yaml is staged before the file's write and put in place right after it, so
        that the two disagree for no more than the microseconds between. When the disk takes
        no more (OSError: full, a size limit), an error is logged once, the file and
        metadata.yaml stay as after the last flush that succeeded, the messages wait in
        memory, and the next flush (not sooner than FLUSH_S later) tries again.
        """
        if self._file is None or not self._file.pending:
            return True
        staged = self.path / STAGED_METADATA
        try:
            staged = stage_metadata(self.path, self.topics.values(), self.files)
            self._file.flush()
            os.replace(staged, self.path / METADATA)
        except OSError as err:
            staged.unlink(missing_ok=True)
            if self.write_error is None:
                LOG.error("cannot write %s: %s; its %d message(s) since wait in memory and are "
                          "written once it can", self._file.path, err,
                          self._file.pending_messages)
            self.write_error, self._retry_at = err, time.monotonic() + FLUSH_S
            return False
        if self.write_error is not None:
            LOG.warning("%s written again", self._file.path)
            self.write_error = None
        self._waiting_since.clear()
        return True

    def roll(self) -> None:
        """Close the open file (flushed) and rewrite metadata.yaml; the next message opens one.

        A file that cannot be flushed stays open (its messages wait in memory).
        """
        if self._file is None or not self.flush():
            return
        self._file.close()
        self._file = None

    def close(self) -> None:
        """Close the bag: the last file and metadata.yaml.

        Raises
        ------
        BagError
            The last messages cannot be written (the disk takes no more): the bag holds
            what was written before, and the error says how many are missing.
        """
        self.roll()
        if self._file is not None:
            file, self._file = self._file, None
            lost = file.pending_messages
            with contextlib.suppress(OSError):
                file.close()
            raise BagError(f"cannot write {file.path}: {self.write_error}: its last {lost} "
                           "message(s) are not in the bag, which holds those written before")

    @property
    def counts(self) -> dict[str, int]:
        """Messages written per topic, the unflushed ones included."""
        counts = {name: 0 for name in self.topics}
        for info in self.files:
            for topic, n in info.counts.items():
                counts[topic] += n
        return counts


def channel_metadata(info: TopicInfo) -> dict[str, str]:
    """Return the MCAP channel metadata of a topic as rosbag2 writes it."""
    return {"offered_qos_profiles": _yaml(dump_qos_v9(info.offered_qos)).strip(),
            "topic_type_hash": info.rihs01}


_YAML = YAML(typ="safe")
_YAML.default_flow_style = False


def _yaml(data) -> str:
    out = StringIO()
    _YAML.dump(data, out)
    return out.getvalue()


def write_metadata(path: Path, topics, files) -> None:
    """Write ``path``/metadata.yaml (rosbag2 version 9, MCAP) for ``files``, atomically.

    Parameters
    ----------
    path : Path
        Bag directory.
    topics : iterable of TopicInfo
        Topics of the bag.
    files : list of FileInfo
        The bag's MCAP files, in order.
    """
    os.replace(stage_metadata(path, topics, files), path / METADATA)


def stage_metadata(path: Path, topics, files) -> Path:
    """Write the metadata.yaml of ``files`` beside it (``metadata.yaml.tmp``); return that path.

    The text is that of one YAML dump of the whole document, assembled from pieces cached per
    file and per topic (``_metadata_text``): a rewrite takes about 2 ms, where the whole dump
    took 12 ms plus 0.35 ms per file of the bag.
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
        "ros_distro": ROS_DISTRO,
    }
    staged = path / STAGED_METADATA
    staged.write_text(_metadata_text(entries), "utf8")
    return staged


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


# The item texts are cached: one per file and topic of the bags this process writes (the
# open file's entry changes with each flush: the least recently used go).
@lru_cache(maxsize=1024)
def _path_yaml(path: str) -> str:
    """Return the item text of a file in relative_file_paths."""
    return _item_yaml("relative_file_paths", path)


@lru_cache(maxsize=1024)
def _file_yaml(path: str, start_ns: int, duration_ns: int, count: int) -> str:
    """Return the item text of a file in files (times in ns)."""
    return _item_yaml("files", {
        "path": path, "starting_time": {"nanoseconds_since_epoch": start_ns},
        "duration": {"nanoseconds": duration_ns}, "message_count": count})


@lru_cache(maxsize=1024)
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
    schemas, channels, metadata, messages = {}, {}, {}, []
    with open(path, "rb") as stream:
        try:
            for record in StreamReader(stream, validate_crcs=True).records:
                if isinstance(record, Schema):
                    schemas[record.id] = record
                elif isinstance(record, Channel):
                    channels[record.id] = record
                elif isinstance(record, Metadata):
                    metadata[record.name] = record.metadata
                elif isinstance(record, Message) and record.channel_id in channels:
                    messages.append(record)
        except Exception as err:  # the mcap reader raises many kinds on a file cut short
            LOG.warning("%s: truncated or corrupt after %d messages (%s)", path, len(messages),
                        type(err).__name__)
    tmp = path.with_suffix(".mcap.tmp")
    tmp.unlink(missing_ok=True)
    out = McapFile(tmp, library="soilcomp_ros reindex", metadata=metadata)
    schema_ids, ids = {}, {}
    for cid, chan in channels.items():
        schema = schemas.get(chan.schema_id)
        if schema is not None and schema.id not in schema_ids:
            schema_ids[schema.id] = out.add_schema(schema.name, schema.encoding, schema.data)
        ids[cid] = out.add_channel(chan.topic, chan.message_encoding,
                                   schema_ids.get(chan.schema_id, 0), chan.metadata)
    for msg in sorted(messages, key=lambda m: m.log_time):
        out.add_message(ids[msg.channel_id], msg.log_time, msg.data, msg.publish_time,
                        msg.sequence)
        if out.chunk_bytes >= CHUNK_BYTES:
            out.flush()
    out.close()
    os.replace(tmp, path)
    return len(messages)


def reindex(bag) -> dict[str, int]:
    """Repair a bag left by a killed recorder: salvage broken MCAP files, rebuild metadata.

    A file is rewritten only when its structure or a checksum is broken
    (:func:`~soilcomp_ros.bag.integrity.check_mcap`); a whole file that cannot be read for
    another reason (a message definition other than the installed one) is left untouched.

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
        The directory holds no MCAP file, or a whole one cannot be read (said why).
    """
    bag = Path(bag)
    paths = sorted(bag.glob("*.mcap"), key=_split_index)
    if not paths:
        raise BagReadError(f"bag {bag} holds no .mcap file")
    topics, files = {}, []
    for path in paths:
        try:
            reader = open_bag(path)
        except BagReadError as refused:
            try:
                check_mcap(path)
            except BagReadError:                # cut short or corrupt: its records saved
                salvage_mcap(path)
                reader = open_bag(path)
            else:                               # whole, refused for another reason: untouched
                raise refused from None
        try:
            info = FileInfo(path.name)
            for conn in reader.connections:
                topics.setdefault(conn.topic, TopicInfo(
                    conn.topic, conn.msgtype, conn.msgdef.data,
                    conn.digest or reader.typestore.hash_rihs01(conn.msgtype),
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
        Log time one MCAP file covers (s, > 0).
    discovery_period_s : float
        How often the graph is searched for new topics (s, > 0); without ``namespace`` the
        search stops once every one of ``topics`` is subscribed (or rejected).
    compression : str
        Chunk compression, "zstd" or "none".
    log_time : str
        "receive": the node's clock at arrival; "header": the header stamp of the messages
        that have one (the clock's time for those that have none, or stamp 0).

    Raises
    ------
    ValueError
        No topic and no namespace, a period <= 0, an unknown compression or log time.
    BagError
        ``output`` exists.
    """

    def __init__(self, node, output, topics=None, namespace=None, split_s: float = SPLIT_S,
                 discovery_period_s: float = 0.2, compression: str = "zstd",
                 log_time: str = "receive"):
        from rclpy.clock import Clock, ClockType

        if not topics and namespace is None:
            raise ValueError("Recorder needs topics or a namespace (namespace='/' for all)")
        for name, value in (("split_s", split_s), ("discovery_period_s", discovery_period_s)):
            if not value > 0:
                raise ValueError(f"Recorder {name} must be > 0, got {value!r}")
        if log_time not in LOG_TIMES:
            raise ValueError(f"Recorder log_time must be one of {LOG_TIMES}, got {log_time!r}")
        self.node = node
        self.wanted = set(topics or ())
        self.namespace = None if namespace is None else namespace.rstrip("/") + "/"
        self.log_time = log_time
        self.writer = BagWriter(output, compression, split_s)
        self.typestore = build_typestore()
        self._subscriptions = {}
        self._writers: dict[str, _MessageWriter] = {}
        self._rejected = set()
        steady = Clock(clock_type=ClockType.STEADY_TIME)
        self._discovery = node.create_timer(discovery_period_s, self.discover, clock=steady)
        self._timers = [self._discovery, node.create_timer(FLUSH_S, self.writer.flush,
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
        self._writers[topic] = _MessageWriter(
            topic, self.node.get_clock(), self.writer,
            self.log_time == "header" and starts_with_header(self.typestore, msgtype))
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
        """Stop recording and close the bag (last file and metadata.yaml).

        Messages that still wait for the clock are written with its time if it runs now;
        otherwise a warning counts them (they have no time to be logged at).
        """
        for timer in self._timers:
            self.node.destroy_timer(timer)
        for sub in self._subscriptions.values():
            self.node.destroy_subscription(sub)
        for topic, writer in self._writers.items():
            if left := writer.write_waiting():
                LOG.warning("%s: %d message(s) arrived before the clock ran and it never did: "
                            "not recorded", topic, left)
        self.writer.close()


class _MessageWriter:
    """Raw subscription callback of one topic: writes each message with its log time.

    The log time is the header stamp when ``stamped`` (and the stamp is > 0), else the clock's
    time at arrival (sim time under use_sim_time); the publish time is the publisher's source
    timestamp (ns). A message to be logged by a clock that does not run yet (sim time 0 before
    the first /clock) waits, and is written with its first time. ``arrived`` is the monotonic
    time (s) of the latest message.
    """

    def __init__(self, topic: str, clock, writer: BagWriter, stamped: bool = False):
        self._topic, self._now, self._write = topic, clock.now, writer.write
        self._stamped = stamped
        self._waiting = []
        self.arrived = 0.0

    def __call__(self, data, info) -> None:
        """Write one message (serialized ``data``, its message ``info``)."""
        self.arrived = time.monotonic()
        published = info.get("source_timestamp", 0) if info else 0
        if self._stamped and (stamp := header_stamp_ns(data)) > 0:
            self._write(self._topic, stamp, data, published)
            return
        self._waiting.append((data, published))
        self.write_waiting()

    def write_waiting(self) -> int:
        """Write the messages that wait, if the clock runs; return how many still wait."""
        now = self._now().nanoseconds
        if now:
            for data, published in self._waiting:
                self._write(self._topic, now, data, published)
            self._waiting.clear()
        return len(self._waiting)


def _rosbags_qos(profile):
    return qos_from_values(
        profile.history.value, profile.depth, profile.reliability.value,
        profile.durability.value, profile.deadline.nanoseconds, profile.lifespan.nanoseconds,
        profile.liveliness.value, profile.liveliness_lease_duration.nanoseconds)


def build_parser() -> argparse.ArgumentParser:
    """Return the argument parser of the recorder command."""
    parser = argparse.ArgumentParser(
        prog="soilcomp record",
        description="Record topics to an MCAP rosbag2 (as rosbag2 Jazzy writes it: zstd "
                    "chunks, split by log time) that loses at most the last half second when "
                    "the recorder is killed.",
        epilog="exit codes: 0 ok, 1 other error (e.g. output exists), 2 usage, "
               "3 bag unreadable (--reindex); SIGINT/SIGTERM stop it normally (0)")
    parser.add_argument("output", type=Path, help="bag directory to create (or repair)")
    parser.add_argument("-t", "--topics", nargs="+", default=[], metavar="TOPIC",
                        help="topics to record")
    parser.add_argument("-n", "--namespace", help="record every topic under this namespace")
    parser.add_argument("-a", "--all", action="store_true",
                        help="record every topic (but /rosout, /parameter_events)")
    parser.add_argument("--split", type=float, default=SPLIT_S, metavar="S",
                        help="begin a new MCAP file every S seconds of log time "
                             f"(default {SPLIT_S:g})")
    parser.add_argument("--duration", type=float, metavar="S", help="stop after S seconds")
    parser.add_argument("--compression", choices=COMPRESSIONS, default="zstd",
                        help="chunk compression (default zstd)")
    parser.add_argument("--use-sim-time", action="store_true",
                        help="the recorder's clock is /clock instead of the system clock")
    parser.add_argument("--log-time", choices=LOG_TIMES, default="receive",
                        help="log time of a message: the recorder's clock at its arrival "
                             "(receive, the default, as ros2 bag record) or its header stamp "
                             "(header; the clock for messages without one)")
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
                            compression=args.compression, log_time=args.log_time)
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
            try:
                recorder.close()
            except BagError as err:             # the disk took no more
                LOG.error("%s", err)
                code = err.exit_code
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
