"""Small rosbag2 bags for the player and recorder tests, written with rosbags."""
from pathlib import Path

import numpy as np
from rosbags.rosbag2 import StoragePlugin, Writer

from soilcomp_ros.bag.common import RELIABLE_QOS, build_typestore

NS = 1_000_000_000
START_NS = 1_700_000_000 * NS
# topic: (type, rate in Hz)
STREAMS = {
    "/imu": ("sensor_msgs/msg/Imu", 100.0),
    "/twist": ("geometry_msgs/msg/TwistStamped", 50.0),
    "/gauge": ("soilcomp_ros/msg/EarthPressureScan", 10.0),
}
STORE = build_typestore()


def sample(msgtype: str, stamp_ns: int, i: int):
    """Return a rosbags message of ``msgtype`` stamped ``stamp_ns`` (ns), with values from ``i``."""
    types = STORE.types
    header = types["std_msgs/msg/Header"](
        stamp=types["builtin_interfaces/msg/Time"](sec=stamp_ns // NS, nanosec=stamp_ns % NS),
        frame_id="base_link")
    vec = types["geometry_msgs/msg/Vector3"]
    if msgtype == "sensor_msgs/msg/Imu":
        cov = np.zeros(9)
        return types[msgtype](
            header=header, orientation=types["geometry_msgs/msg/Quaternion"](x=0, y=0, z=0, w=1),
            orientation_covariance=cov, angular_velocity=vec(x=0.0, y=0.0, z=0.01 * i),
            angular_velocity_covariance=cov, linear_acceleration=vec(x=0.1, y=0.0, z=9.81),
            linear_acceleration_covariance=cov)
    if msgtype == "geometry_msgs/msg/TwistStamped":
        return types[msgtype](header=header, twist=types["geometry_msgs/msg/Twist"](
            linear=vec(x=1.67, y=0.0, z=0.0), angular=vec(x=0.0, y=0.0, z=0.0)))
    return types[msgtype](header=header, gauge_ids=["g20mid"], depths=np.array([0.2]),
                          lateral_offsets=np.zeros(1), stress=np.array([1000.0 * i]),
                          frequency=np.array([np.nan]), temperature=np.array([12.5]))


def schedule(duration_s: float, streams=None):
    """Return sorted (time ns, topic, index) of every message of ``streams`` over ``duration_s``."""
    events = []
    for topic, (_, rate) in (streams or STREAMS).items():
        n = int(round(duration_s * rate))
        events += [(START_NS + round(i * NS / rate), topic, i) for i in range(n)]
    return sorted(events)


def write_bag(path: Path, duration_s: float = 1.0, streams=None, storage=StoragePlugin.MCAP,
              events=None) -> dict[str, int]:
    """Write a bag of ``streams`` (default STREAMS); return the messages per topic.

    ``events``: (log time ns, topic, index[, header stamp ns]) to write instead of the streams
    at their rates over ``duration_s``.
    """
    streams = streams or STREAMS
    events = schedule(duration_s, streams) if events is None else events
    counts = dict.fromkeys(streams, 0)
    with Writer(path, version=9, storage_plugin=storage) as writer:
        conns = {topic: writer.add_connection(topic, msgtype, typestore=STORE,
                                              offered_qos_profiles=[RELIABLE_QOS])
                 for topic, (msgtype, _) in streams.items()}
        for stamp, topic, i, *header in events:
            msgtype = streams[topic][0]
            msg = sample(msgtype, header[0] if header else stamp, i)
            writer.write(conns[topic], stamp, STORE.serialize_cdr(msg, msgtype))
            counts[topic] += 1
    return counts
