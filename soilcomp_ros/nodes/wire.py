"""Fields of the high-rate input messages, read straight from their serialized CDR.

The dynamics node takes 100 IMU samples a second and the comparator nine gauge readings 25
times a second; building an rclpy message object for each (an Imu makes seven Python objects
and three arrays) costs more than the node's own work on most of them. Their subscriptions to
sensor topics are raw: rmw hands over the CDR bytes (a 4-byte encapsulation header, then XCDR1
plain CDR in the byte order the header names) and these functions unpack the few fields the
nodes use. Alignment is relative to the end of the encapsulation header.
"""
import struct

ENCAPSULATION = {0: ">", 1: "<"}
"""Byte order of CDR_BE and CDR_LE (the second byte of the encapsulation header)."""
IMU_ACCELERATION = (0, 25, 3)
"""sensor_msgs/Imu: after the header, 25 float64 (orientation, its covariance, angular velocity
and its covariance), then linear_acceleration x, y, z."""
TWIST_LINEAR_X = (0, 0, 1)
"""geometry_msgs/TwistStamped: twist.linear.x first after the header."""
WRENCH_FORCE = (0, 0, 3)
"""geometry_msgs/WrenchStamped: wrench.force x, y, z first after the header."""
FLUID_PRESSURE = (0, 0, 1)
"""sensor_msgs/FluidPressure: fluid_pressure first after the header."""
EARTH_PRESSURE = (1, 0, 3)
"""soilcomp_ros/EarthPressure: gauge_id after the header, then depth, lateral_offset, stress."""


def _order(data: bytes) -> str:
    if len(data) < 4 or data[0] != 0 or data[1] not in ENCAPSULATION:
        raise ValueError(f"not plain CDR: encapsulation {bytes(data[:4]).hex() or 'missing'}")
    return ENCAPSULATION[data[1]]


def read_string(data: bytes, order: str, offset: int) -> tuple[str, int]:
    """Return the string at ``offset`` (of the CDR body) and the offset after it."""
    offset = (offset + 3) & ~3
    (size,) = struct.unpack_from(order + "I", data, 4 + offset)
    start = 4 + offset + 4
    if size == 0 or start + size > len(data):
        raise ValueError(f"a string of {size} bytes at {offset} runs past the end")
    return bytes(data[start:start + size - 1]).decode(), offset + 4 + size


def read_header(data: bytes) -> tuple[str, int, int, str, int]:
    """Return (byte order, stamp sec, nanosec, frame_id, offset after the std_msgs/Header)."""
    order = _order(data)
    sec, nanosec = struct.unpack_from(order + "iI", data, 4)
    frame_id, offset = read_string(data, order, 8)
    return order, sec, nanosec, frame_id, offset


def _doubles(data: bytes, order: str, offset: int, skip: int, count: int) -> tuple:
    """Return ``count`` float64 after ``skip`` others from ``offset`` (aligned to 8)."""
    start = 4 + ((offset + 7) & ~7) + 8 * skip
    return struct.unpack_from(f"{order}{count}d", data, start)


def stamped(data: bytes, layout: tuple[int, int, int]) -> tuple:
    """Return (stamp sec, nanosec, frame_id, *strings, *values) of a serialized message.

    Parameters
    ----------
    data : bytes
        The message as CDR: a std_msgs/Header first.
    layout : (int, int, int)
        Strings to read after the header, then float64 values to skip and to read, e.g.
        `IMU_ACCELERATION`.

    Raises
    ------
    ValueError
        On data that is not a whole plain-CDR message.
    """
    strings, skip, count = layout
    try:
        order, sec, nanosec, frame_id, offset = read_header(data)
        texts = []
        for _ in range(strings):
            text, offset = read_string(data, order, offset)
            texts.append(text)
        return (sec, nanosec, frame_id, *texts, *_doubles(data, order, offset, skip, count))
    except (struct.error, ValueError) as err:
        raise ValueError(f"unreadable message ({len(data)} bytes): {err}") from None
