"""A bag's messages read: each decoded, or left out and counted when its bytes do not decode."""
import math
from collections import Counter
from contextlib import closing

import numpy as np
from rosbags.rosbag2 import StoragePlugin, Writer

from soilcomp_ros.bag.common import RELIABLE_QOS, open_bag
from soilcomp_ros.bag.reading import connections, messages

from .bags import NS, STORE

T = STORE.types
T0_NS = 1_700_000_000 * NS
TOPICS = {"imu": "sensor_msgs/msg/Imu", "speed": "geometry_msgs/msg/TwistStamped",
          "hitch": "geometry_msgs/msg/WrenchStamped", "tire": "sensor_msgs/msg/FluidPressure",
          "heading": "geometry_msgs/msg/QuaternionStamped"}
FRAMES = ["", "a", "ab", "abc", "abcd", "abcdefg", "abcdefgh", "imu_link", "räder_vl"]
"""frame_id lengths 0-9 bytes: the float64s after it come after every CDR padding (0-7)."""


def vec(rng):
    return T["geometry_msgs/msg/Vector3"](*rng.normal(size=3))


def message(msgtype, ns, frame, rng):
    header = T["std_msgs/msg/Header"](T["builtin_interfaces/msg/Time"](ns // NS, ns % NS), frame)
    cov = rng.normal(size=9)
    if msgtype == "sensor_msgs/msg/Imu":
        q = T["geometry_msgs/msg/Quaternion"](*rng.normal(size=4))
        return T[msgtype](header, q, cov, vec(rng), cov, vec(rng), cov)
    if msgtype == "geometry_msgs/msg/TwistStamped":
        return T[msgtype](header, T["geometry_msgs/msg/Twist"](vec(rng), vec(rng)))
    if msgtype == "geometry_msgs/msg/WrenchStamped":
        return T[msgtype](header, T["geometry_msgs/msg/Wrench"](vec(rng), vec(rng)))
    if msgtype == "sensor_msgs/msg/FluidPressure":
        return T[msgtype](header, float(rng.normal()) * 1e5, math.nan)
    return T[msgtype](header, T["geometry_msgs/msg/Quaternion"](math.inf, *rng.normal(size=3)))


def raws(msgtype, ns, frame, rng):
    """Return the CDR bytes of a message, and variants: big-endian, padded, long, cut, bad UTF-8."""
    msg = message(msgtype, ns, frame, rng)
    raw = bytes(STORE.serialize_cdr(msg, msgtype))
    variants = [raw, bytes(STORE.serialize_cdr(msg, msgtype, little_endian=False)),
                raw + b"\0\0\0", raw + b"\0\0\0\0", raw[:-1]]
    if frame:
        variants.append(raw[:16] + b"\xff" + raw[17:])     # the frame_id's first byte
    return variants


def write(path):
    rng = np.random.default_rng(7)
    with Writer(path, version=9, storage_plugin=StoragePlugin.MCAP) as writer:
        conns = {topic: writer.add_connection(f"/{topic}", msgtype, typestore=STORE,
                                              offered_qos_profiles=[RELIABLE_QOS])
                 for topic, msgtype in TOPICS.items()}
        ns = T0_NS
        for frame in FRAMES:
            for topic, msgtype in TOPICS.items():
                for raw in raws(msgtype, ns, frame, rng):
                    ns += NS // 100
                    writer.write(conns[topic], ns, raw)
    return path


def test_messages_that_do_not_decode_are_left_out_and_counted(tmp_path):
    bag = write(tmp_path / "inputs")
    counts, skipped = Counter(), Counter()
    with closing(open_bag(bag)) as reader:
        found = connections(reader, bag, TOPICS)
        got = list(messages(reader, found, bag, STORE, counts, False, skipped=skipped))
    # per topic and frame: the message, big-endian, padded by 3 decode; padded by 4, cut and
    # with a bad UTF-8 frame_id (not for the empty one) do not
    assert sum(counts.values()) == len(got) == len(TOPICS) * 3 * len(FRAMES)
    assert sum(skipped.values()) == len(TOPICS) * (3 * len(FRAMES) - 1)
    assert set(skipped) == {f"{t} (not decodable as {m})" for t, m in TOPICS.items()}
    assert [t for t, _ in got[:3]] == ["imu"] * 3
    stamps = [msg.header.stamp.sec * NS + msg.header.stamp.nanosec for _, msg in got]
    assert stamps == sorted(stamps) and stamps[0] == T0_NS
    assert {msg.header.frame_id for _, msg in got} == set(FRAMES)
