"""vbox_bridge over python-can's virtual bus and over a pty (NMEA), received over DDS."""

import math
import os
import struct
from functools import reduce

import pytest
from geometry_msgs.msg import TwistStamped
from sensor_msgs.msg import Imu

from soilcomp_ros.msg import WheelSlip
from soilcomp_ros.nodes.common import ERROR, OK, WARN
from soilcomp_ros.nodes.vbox_bridge import VboxBridge

from . import bridge_harness as harness
from .bridge_harness import send

probe, can_bus = harness.probe, harness.can_bus  # fixtures

G = 9.80665
KNOT = 1852 / 3600
# Hand-built VBOX GNSS payloads (Motorola): 12.34 kn, heading 90 deg; -0.25 m/s vertical.
GNSS_301 = bytes.fromhex("09 52260A 12979763")  # 9 satellites
GNSS_302 = bytes.fromhex("00B54F06 04D2 2328")
GNSS_303 = bytes.fromhex("003039 FFE7 00 08 00")
GNSS_304 = bytes.fromhex("00000000 000C FFFB")


def floats(*values):
    return b"".join(struct.pack(">f", v) for v in values)


def gnss_cycle(bus, speed_302=GNSS_302):
    for frame_id, data in ((0x301, GNSS_301), (0x302, speed_302), (0x303, GNSS_303),
                           (0x304, GNSS_304)):
        send(bus, frame_id, data)


def imu_cycle(bus, accel_z_g=1.0):
    # yaw 10 deg/s clockwise, ax 0.5 g, ay -0.25 g, 31.5 degC, pitch -2 deg/s (nose down),
    # roll 3 deg/s, az (gravity) 1 g
    send(bus, 0x600, floats(10.0, 0.5))
    send(bus, 0x601, floats(-0.25, 31.5))
    send(bus, 0x602, floats(-2.0, 3.0))
    send(bus, 0x603, floats(accel_z_g) + bytes(4))


@pytest.fixture
def can_bridge(probe, can_bus):
    bus, channel = can_bus
    bridge = probe.start(VboxBridge, source="can", can_interface="virtual",
                         can_channel=channel, timeout_s=0.4, frame_id="base_link",
                         imu_frame_id="vbox_imu")
    speeds = probe.listen(TwistStamped, "/vehicle/ground_speed")
    imus = probe.listen(Imu, "/vehicle/imu")
    return bridge, bus, speeds, imus


def test_can_speed_and_imu_arrive_in_si_and_rep103(probe, can_bridge):
    bridge, bus, speeds, imus = can_bridge
    before = bridge.get_clock().now().nanoseconds
    gnss_cycle(bus)
    imu_cycle(bus)
    assert probe.spin_until(lambda: speeds and imus)
    twist, imu = speeds[0], imus[0]
    after = bridge.get_clock().now().nanoseconds
    assert twist.header.frame_id == "base_link" and imu.header.frame_id == "vbox_imu"
    for msg in (twist, imu):  # node clock at reception
        stamp = msg.header.stamp.sec * 10**9 + msg.header.stamp.nanosec
        assert before <= stamp <= after
    assert twist.twist.linear.x == pytest.approx(12.34 * KNOT)  # 6.348 m/s
    assert twist.twist.linear.z == pytest.approx(-0.25)
    assert (twist.twist.linear.y, twist.twist.angular.z) == (0.0, 0.0)
    a, w = imu.linear_acceleration, imu.angular_velocity
    assert (a.x, a.y, a.z) == pytest.approx((0.5 * G, -0.25 * G, 1.0 * G))  # gravity kept
    # REP 103: yaw counter-clockwise +, pitch nose-down +, rad/s
    assert (w.x, w.y, w.z) == pytest.approx(
        (math.radians(3.0), math.radians(2.0), -math.radians(10.0)))
    assert imu.orientation_covariance[0] == -1.0
    assert imu.linear_acceleration_covariance[0] == 0.0
    assert imu.angular_velocity_covariance[0] == 0.0


def test_bad_frames_give_diagnostics_and_no_message(probe, can_bridge):
    bridge, bus, speeds, imus = can_bridge
    send(bus, 0x302, GNSS_302[:5])  # truncated
    send(bus, 0x304, GNSS_304)  # closes a cycle without speed: nothing to publish
    probe.wait_check(bridge, "decode", WARN, "truncated")
    imu_cycle(bus, accel_z_g=math.nan)  # NaN closes the IMU cycle: whole sample dropped
    probe.wait_check(bridge, "values", WARN, "AccelZ")
    fast = bytearray(GNSS_302)
    fast[4:6] = (10000).to_bytes(2, "big")  # 100 kn = 51 m/s > max_speed_mps 30
    gnss_cycle(bus, bytes(fast))
    probe.wait_check(bridge, "values", WARN, "speed_mps")
    probe.spin_for(0.1)
    assert speeds == [] and imus == []
    gnss_cycle(bus)  # the bridge keeps running
    assert probe.spin_until(lambda: speeds)
    assert speeds[0].twist.linear.x == pytest.approx(12.34 * KNOT)


def slip_frame(ratio):
    """Build the project's 0x3A0 frame: wheel speed 0, SlipRatio 0.0001 per bit (Motorola)."""
    return bytes(2) + round(ratio * 10000).to_bytes(2, "big", signed=True) + bytes(4)


def test_slip_is_published_with_the_speed_of_its_cycle(probe, can_bridge):
    bridge, bus, speeds, _ = can_bridge
    slips = probe.listen(WheelSlip, "/vehicle/wheel_slip")
    gnss_cycle(bus)  # a cycle without the slip frame: speed only
    assert probe.spin_until(lambda: speeds)
    send(bus, 0x3A0, slip_frame(0.125))
    gnss_cycle(bus)
    assert probe.spin_until(lambda: slips and len(speeds) == 2)  # two topics: either first
    assert slips[0].slip_ratio == pytest.approx(0.125)
    assert slips[0].header == speeds[1].header
    send(bus, 0x3A0, slip_frame(1.5))  # beyond the range of a ratio (vbox.dbc: [-1, 1])
    gnss_cycle(bus)
    probe.wait_check(bridge, "values", WARN, "SlipRatio=1.5")
    assert probe.spin_until(lambda: len(speeds) == 3)  # the frame is dropped, not the cycle
    probe.spin_for(0.1)
    assert len(slips) == 1


def test_silent_device_goes_warn_and_recovers(probe, can_bridge):
    bridge, bus, speeds, _ = can_bridge
    probe.feed_until(lambda: gnss_cycle(bus), lambda: probe.has_check(bridge, "device", OK))
    probe.statuses.clear()
    probe.wait_check(bridge, "device", WARN, "silent", timeout_s=3.0)
    assert "(timeout 0.4 s)" in probe.checks(bridge, "device")[-1][1]
    probe.statuses.clear()
    probe.feed_until(lambda: gnss_cycle(bus), lambda: probe.has_check(bridge, "device", OK))
    assert "receiving" in probe.checks(bridge, "device")[-1][1]


def test_missing_can_interface_is_a_transport_error_not_a_crash(probe):
    bridge = probe.start(VboxBridge, source="can", can_interface="no_such_interface",
                         timeout_s=0.2)
    probe.wait_check(bridge, "transport", ERROR, "cannot open")


def test_unknown_source_is_rejected(ros):
    from rclpy.parameter import Parameter
    with pytest.raises(ValueError, match="source must be one of"):
        VboxBridge(parameter_overrides=[Parameter("source", value="usb")])


def nmea(body, corrupt=False):
    checksum = reduce(lambda c, ch: c ^ ord(ch), body, 0) ^ (0x5A if corrupt else 0)
    return f"${body}*{checksum:02X}\r\n".encode()


def test_nmea_over_a_pty(probe):
    master, slave = os.openpty()
    try:
        bridge = probe.start(VboxBridge, source="nmea", serial_port=os.ttyname(slave),
                             serial_baud=115200, timeout_s=0.4)
        speeds = probe.listen(TwistStamped, "/vehicle/ground_speed")
        imus = probe.listen(Imu, "/vehicle/imu")
        os.write(master, nmea("GPRMC,123519.00,A,4807.038,N,01131.000,E,5.40,084.4,230394,,,A"))
        os.write(master, nmea("PACC,0.10,-0.05,1.00,1.01"))
        os.write(master, nmea("GPVTG,084.4,T,,M,5.40,N,10.0,K,A", corrupt=True))
        assert probe.spin_until(lambda: speeds and imus)
        assert speeds[0].twist.linear.x == pytest.approx(5.40 * KNOT)
        a = imus[0].linear_acceleration
        assert (a.x, a.y, a.z) == pytest.approx((0.10 * G, -0.05 * G, 1.00 * G))
        assert imus[0].angular_velocity_covariance[0] == -1.0  # NMEA gives no rates
        probe.wait_check(bridge, "decode", WARN, "checksum")
        probe.spin_for(0.1)
        assert len(speeds) == 1  # the VTG with the bad checksum published nothing
    finally:
        for bridge in probe.bridges:  # close the port before the pty goes away
            probe.executor.remove_node(bridge)
            bridge.destroy_node()
        probe.bridges.clear()
        os.close(master)
        os.close(slave)
