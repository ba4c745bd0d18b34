"""The chain's inputs decoded in bulk: the values rosbags gives, the same messages left out."""
import math
from collections import Counter
from contextlib import closing

import numpy as np
from rosbags.rosbag2 import StoragePlugin, Writer

from soilcomp_ros.bag.common import RELIABLE_QOS, open_bag
from soilcomp_ros.bag.reading import CHAIN_FIELDS, connections, messages

from .bags import NS, STORE

T = STORE.types
T0_NS = 1_700_000_000 * NS
TOPICS = {"imu": "sensor_msgs/msg/Imu", "speed": "geometry_msgs/msg/TwistStamped",
          "hitch": "geometry_msgs/msg/WrenchStamped", "tire": "sensor_msgs/msg/FluidPressure",
          "heading": "geometry_msgs/msg/QuaternionStamped"}
FRAMES = ["", "a", "ab", "abc", "abcd", "abcdefg", "abcdefgh", "imu_link", "räder_vl"]
"""frame_id lengths 0-9 bytes, so that the first float64 lands on every padding."""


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


def read(bag, chain_fields):
    counts, skipped = Counter(), Counter()
    with closing(open_bag(bag)) as reader:
        found = connections(reader, bag, TOPICS)
        got = list(messages(reader, found, bag, STORE, counts, False, skipped=skipped,
                            chain_fields=chain_fields))
    return got, counts, skipped


def assert_same_fields(record, msg, where):
    """Every field of the light record equals the rosbags message's (NaN equal to NaN)."""
    for name in record._fields:
        ours, theirs = getattr(record, name), getattr(msg, name)
        if hasattr(ours, "_fields"):
            assert_same_fields(ours, theirs, f"{where}.{name}")
        else:
            assert type(ours) is type(theirs), f"{where}.{name}"
            assert ours == theirs or ours != ours and theirs != theirs, f"{where}.{name}"


def test_the_chain_fields_are_those_rosbags_decodes(tmp_path):
    bag = write(tmp_path / "inputs")
    bulk, bulk_counts, bulk_skipped = read(bag, True)
    whole, counts, skipped = read(bag, False)
    assert [t for t, _ in bulk] == [t for t, _ in whole]
    assert bulk_counts == counts and bulk_skipped == skipped
    # rosbags leaves out the cut, the too long and the bad UTF-8 messages; so must the bulk
    assert sum(skipped.values()) == len(TOPICS) * (3 * len(FRAMES) - 1)
    assert sum(counts.values()) == len(TOPICS) * 3 * len(FRAMES)
    light = 0
    for i, ((topic, ours), (_, theirs)) in enumerate(zip(bulk, whole, strict=True)):
        if hasattr(ours, "_fields"):              # a light record (else rosbags' own message)
            light += 1
            assert_same_fields(ours, theirs, f"message {i} on {topic}")
    # little-endian messages, padded or not, are decoded in bulk; big-endian ones by rosbags
    assert light == 2 * len(TOPICS) * len(FRAMES)
    assert set(CHAIN_FIELDS) == set(TOPICS.values())
