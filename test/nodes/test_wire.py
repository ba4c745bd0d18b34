"""wire: IMU and gauge fields read from serialized CDR equal the messages' (both byte orders)."""
import math

import pytest
from geometry_msgs.msg import TwistStamped, WrenchStamped
from hypothesis import given, settings
from hypothesis import strategies as st
from rclpy.serialization import serialize_message
from sensor_msgs.msg import FluidPressure, Imu

from soilcomp_ros.bag.common import build_typestore
from soilcomp_ros.msg import EarthPressure
from soilcomp_ros.nodes import wire

NAMES = st.text(st.characters(codec="utf-8", exclude_characters="\x00"), max_size=12)
FLOATS = st.floats(allow_nan=False, width=64)
STAMPS = (st.integers(-2**31, 2**31 - 1), st.integers(0, 2**32 - 1))


def imu(sec, nanosec, frame_id, a):
    msg = Imu()
    msg.header.stamp.sec, msg.header.stamp.nanosec, msg.header.frame_id = sec, nanosec, frame_id
    msg.linear_acceleration.x, msg.linear_acceleration.y, msg.linear_acceleration.z = a
    msg.angular_velocity.z = 7.0                      # neighbours that must not be read
    msg.linear_acceleration_covariance[0] = 8.0
    return msg


@settings(max_examples=60, deadline=None)
@given(*STAMPS, NAMES, st.tuples(FLOATS, FLOATS, FLOATS))
def test_imu_fields_from_cdr_equal_the_message(sec, nanosec, frame_id, a):
    data = serialize_message(imu(sec, nanosec, frame_id, a))
    assert wire.stamped(data, wire.IMU_ACCELERATION) == (sec, nanosec, frame_id, *a)


@settings(max_examples=60, deadline=None)
@given(*STAMPS, NAMES, NAMES, st.tuples(FLOATS, FLOATS, FLOATS))
def test_earth_pressure_fields_from_cdr_equal_the_message(sec, nanosec, frame_id, gauge_id,
                                                          values):
    msg = EarthPressure(gauge_id=gauge_id, depth=values[0], lateral_offset=values[1],
                        stress=values[2], frequency=1.5, temperature=-2.5)
    msg.header.stamp.sec, msg.header.stamp.nanosec, msg.header.frame_id = sec, nanosec, frame_id
    got = wire.stamped(serialize_message(msg), wire.EARTH_PRESSURE)
    assert got == (sec, nanosec, frame_id, gauge_id, *values)


@settings(max_examples=30, deadline=None)
@given(*STAMPS, NAMES, st.tuples(FLOATS, FLOATS, FLOATS))
def test_speed_hitch_and_tire_pressure_fields_from_cdr(sec, nanosec, frame_id, v):
    speed, wrench, pressure = TwistStamped(), WrenchStamped(), FluidPressure()
    speed.twist.linear.x, speed.twist.angular.z = v[0], 5.0
    wrench.wrench.force.x, wrench.wrench.force.y, wrench.wrench.force.z = v
    pressure.fluid_pressure, pressure.variance = v[1], 3.0
    for msg, layout, values in ((speed, wire.TWIST_LINEAR_X, v[:1]),
                                (wrench, wire.WRENCH_FORCE, v),
                                (pressure, wire.FLUID_PRESSURE, v[1:2])):
        msg.header.stamp.sec, msg.header.stamp.nanosec = sec, nanosec
        msg.header.frame_id = frame_id
        assert wire.stamped(serialize_message(msg), layout) == (sec, nanosec, frame_id, *values)


def test_big_endian_cdr_is_read_too():
    store = build_typestore()
    Time = store.types["builtin_interfaces/msg/Time"]
    Header = store.types["std_msgs/msg/Header"]
    reading = store.types["soilcomp_ros/msg/EarthPressure"](
        header=Header(stamp=Time(sec=5, nanosec=7), frame_id="vtn416"), gauge_id="g_20cm",
        depth=0.2, lateral_offset=-0.16, stress=41e3, frequency=math.nan, temperature=12.0)
    for little in (True, False):
        data = store.serialize_cdr(reading, "soilcomp_ros/msg/EarthPressure",
                                   little_endian=little)
        assert data[1] == int(little)
        got = wire.stamped(data, wire.EARTH_PRESSURE)
        assert got == (5, 7, "vtn416", "g_20cm", 0.2, -0.16, 41e3)


@pytest.mark.parametrize("cut", [0, 3, 10, 30, 240])   # 240: within the acceleration
def test_truncated_or_foreign_data_raise_value_error(cut):
    data = serialize_message(imu(1, 2, "imu_link", (0.1, 0.2, 9.8)))
    with pytest.raises(ValueError, match="unreadable message"):
        wire.stamped(data[:cut], wire.IMU_ACCELERATION)
    with pytest.raises(ValueError, match="not plain CDR"):
        wire.stamped(b"\x00\x03" + data[2:], wire.IMU_ACCELERATION)   # parameter-list CDR
