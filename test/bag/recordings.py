"""A recording checked as rosbag2 Jazzy writes one: read by rosbags and by mcap (mcap-ros2-support).

:func:`publish_gauges` publishes numbered messages into a recorder at a paced rate;
:func:`check_recording` reads every MCAP file of a bag twice, with rosbags (through metadata.yaml)
and with mcap's indexed reader (every message; mcap-ros2-support decodes each channel's first and
last one of a file: it decodes arrays element by element, 1.5 s for a replay's recording), and
holds metadata.yaml (start, duration, counts per topic and per file, the files) against the
messages and the channels' metadata (``offered_qos_profiles``, ``topic_type_hash``) against the
topics'.
"""
import time
from collections import Counter
from dataclasses import dataclass, field
from pathlib import Path

import yaml
from mcap.reader import make_reader
from mcap_ros2.decoder import DecoderFactory
from rosbags.highlevel import AnyReader
from rosbags.rosbag2.metadata import parse_qos

from soilcomp_ros.bag.common import header_stamp_ns, starts_with_header

from .bags import NS, START_NS, STORE


@dataclass
class Recording:
    """What a checked recording holds: per message (topic, log time, header stamp or None)."""

    metadata: dict
    messages: list = field(default_factory=list)
    compressions: set = field(default_factory=set)

    @property
    def counts(self) -> Counter:
        """Messages per topic."""
        return Counter(topic for topic, _, _ in self.messages)


def check_recording(bag: Path) -> Recording:
    """Check ``bag`` (see the module docstring) and return what it holds."""
    info = yaml.safe_load((bag / "metadata.yaml").read_text())["rosbag2_bagfile_information"]
    assert info["version"] == 9 and info["storage_identifier"] == "mcap"
    assert info["ros_distro"] == "jazzy"
    recording = Recording(info)
    names = info["relative_file_paths"]
    assert sorted(p.name for p in bag.glob("*.mcap")) == sorted(names)
    topics = {t["topic_metadata"]["name"]: t for t in info["topics_with_message_count"]}
    per_file = {f["path"]: f for f in info["files"]}
    for name in names:
        times = []
        with open(bag / name, "rb") as stream:
            reader = make_reader(stream, decoder_factories=[DecoderFactory()])
            summary = reader.get_summary()
            assert reader.get_header().profile == "ros2"
            assert {m.name: m.metadata for m in reader.iter_metadata()} == {
                "rosbag2": {"ROS_DISTRO": "jazzy"}}
            recording.compressions |= {c.compression for c in summary.chunk_indexes}
            for channel in summary.channels.values():
                meta = topics[channel.topic]["topic_metadata"]
                schema = summary.schemas[channel.schema_id]
                assert (schema.name, schema.encoding, channel.message_encoding) == (
                    meta["type"], "ros2msg", "cdr")
                assert channel.metadata["topic_type_hash"] == meta["type_description_hash"] \
                    == STORE.hash_rihs01(meta["type"])
                assert parse_qos(channel.metadata["offered_qos_profiles"]) == \
                    parse_qos(meta["offered_qos_profiles"])
            ends = {}                  # per channel its first and last message, decoded below
            for schema, channel, message in reader.iter_messages(log_time_order=False):
                stamp = header_stamp_ns(message.data) \
                    if starts_with_header(STORE, schema.name) else None
                recording.messages.append((channel.topic, message.log_time, stamp))
                times.append(message.log_time)
                ends.setdefault(channel.id, [message, None])[1] = message
            for channel_id, messages in ends.items():
                channel = summary.channels[channel_id]
                decode = DecoderFactory().decoder_for(channel.message_encoding,
                                                      summary.schemas[channel.schema_id])
                for message in messages:
                    decoded = decode(message.data)
                    if hasattr(decoded, "header"):
                        assert decoded.header.stamp.sec * 10**9 + \
                            decoded.header.stamp.nanosec == header_stamp_ns(message.data)
        if times:
            assert per_file[name]["message_count"] == len(times)
            assert per_file[name]["starting_time"]["nanoseconds_since_epoch"] == min(times)
            assert per_file[name]["duration"]["nanoseconds"] == max(times) - min(times)
    times = [t for _, t, _ in recording.messages]
    assert info["message_count"] == len(times)
    assert {t: n["message_count"] for t, n in topics.items() if n["message_count"]} == \
        dict(recording.counts)
    if times:
        assert info["starting_time"]["nanoseconds_since_epoch"] == min(times) > 0
        assert info["duration"]["nanoseconds"] == max(times) - min(times)
    with AnyReader([bag]) as reader:                    # rosbags: the same messages
        assert Counter(c.topic for c, _, _ in reader.messages()) == recording.counts
        assert all(c.digest == STORE.hash_rihs01(c.msgtype) for c in reader.connections)
    return recording


def publish_gauges(node, topic, seconds, rate_hz, speed=1.0):
    """Publish EarthPressureScan (stress = index); return (publish time s, stamp ns) of each.

    At ``rate_hz`` of wall time, the header stamps ``speed`` times faster.
    """
    from builtin_interfaces.msg import Time
    from rclpy.qos import HistoryPolicy, QoSProfile, ReliabilityPolicy

    from soilcomp_ros.msg import EarthPressureScan

    pub = node.create_publisher(EarthPressureScan, topic, QoSProfile(
        depth=1000, reliability=ReliabilityPolicy.RELIABLE, history=HistoryPolicy.KEEP_LAST))
    end = time.monotonic() + 20
    while pub.get_subscription_count() < 1 and time.monotonic() < end:
        time.sleep(0.02)
    time.sleep(0.5)
    sent = []
    start = time.monotonic()
    for i in range(round(seconds * rate_hz)):
        delay = start + i / rate_hz - time.monotonic()
        if delay > 0:
            time.sleep(delay)
        stamp = START_NS + round(i * speed * NS / rate_hz)
        msg = EarthPressureScan(gauge_ids=["g"], stress=[float(i)])
        msg.header.stamp = Time(sec=stamp // NS, nanosec=stamp % NS)
        pub.publish(msg)
        sent.append((time.monotonic(), stamp))
    node.destroy_publisher(pub)
    return sent
