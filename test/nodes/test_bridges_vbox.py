"""vbox_bridge over python-can's virtual bus and over a pty (NMEA), received over DDS."""

import math
import os
import struct
from functools import reduce

import pytest
from geometry_msgs.msg import QuaternionStamped, TwistStamped
from sensor_msgs.msg import Imu, NavSatFix, NavSatStatus

from soilcomp_ros.msg import WheelSlip
from soilcomp_ros.nodes.common import OK, STALE, WARN
from soilcomp_ros.nodes.vbox_bridge import VboxBridge, enu_yaw

from . import bridge_harness as harness
from .bridge_harness import SUCCESS, assert_no_transmit, send

probe, can_bus = harness.probe, harness.can_bus  # fixtures
FAILURE = harness.TransitionCallbackReturn.FAILURE

G = 9.80665
KNOT = 1852 / 3600
# Hand-built VBOX GNSS payloads (Motorola): 9 satellites; 12.34 kn, heading 90 deg (east);
# 123.45 m above the ellipsoid, -0.25 m/s vertical.
GNSS_301 = bytes.fromhex("09 52260A 12979763")
GNSS_302 = bytes.fromhex("00B54F06 04D2 2328")
GNSS_303 = bytes.fromhex("003039 FFE7 00 08 00")
GNSS_304 = bytes.fromhex("00000000 000C FFFB")
LATITUDE = int.from_bytes(GNSS_301[4:8], "big", signed=True) / 1e5 / 60.0
LONGITUDE = -int.from_bytes(GNSS_302[0:4], "big", signed=True) / 1e5 / 60.0  # sent west +


def floats(*values):
    return b"".join(struct.pack(">f", v) for v in values)


def speed_302(knots, heading_deg):
    """0x302 with the hand-built longitude, ``knots`` and ``heading_deg``."""
    return GNSS_302[:4] + round(knots * 100).to_bytes(2, "big") + \
        round(heading_deg * 100).to_bytes(2, "big")


def position_301(latitude_deg):
    """0x301 with 9 satellites at ``latitude_deg``."""
    return GNSS_301[:4] + round(latitude_deg * 60 * 1e5).to_bytes(4, "big", signed=True)


def gnss_cycle(bus, speed=GNSS_302, position=GNSS_301):
    for frame_id, data in ((0x301, position), (0x302, speed), (0x303, GNSS_303),
                           (0x304, GNSS_304)):
        send(bus, frame_id, data)


def imu_cycle(bus, accel_z_g=1.0):
    # yaw 10 deg/s clockwise, ax 0.5 g, ay -0.25 g, 31.5 degC, pitch -2 deg/s (nose down),
    # roll 3 deg/s, az (gravity) 1 g
    send(bus, 0x600, floats(10.0, 0.5))
    send(bus, 0x601, floats(-0.25, 31.5))
    send(bus, 0x602, floats(-2.0, 3.0))
    send(bus, 0x603, floats(accel_z_g) + bytes(4))


def stamp_ns(msg):
    return msg.header.stamp.sec * 10**9 + msg.header.stamp.nanosec


@pytest.fixture
def can_bridge(probe, can_bus):
    bus, channel = can_bus
    bridge = probe.start(VboxBridge, source="can", can_interface="virtual",
                         can_channel=channel, imu_timeout=0.4, speed_timeout=0.4,
                         fix_timeout=0.4, fix_rate=0.0, speed_rate=0.0, imu_rate=0.0)
    topics = {name: probe.listen(msg_type, f"vehicle/{name}") for name, msg_type in (
        ("ground_speed", TwistStamped), ("imu", Imu), ("fix", NavSatFix),
        ("heading", QuaternionStamped))}
    return bridge, bus, topics


def test_can_speed_and_imu_arrive_in_si_rep103_and_their_frames(probe, can_bridge):
    bridge, bus, topics = can_bridge
    before = bridge.get_clock().now().nanoseconds
    gnss_cycle(bus)
    imu_cycle(bus)
    assert probe.spin_until(lambda: topics["ground_speed"] and topics["imu"])
    twist, imu = topics["ground_speed"][0], topics["imu"][0]
    after = bridge.get_clock().now().nanoseconds
    assert twist.header.frame_id == "gnss_link" and imu.header.frame_id == "imu_link"
    assert before <= stamp_ns(twist) <= after and before <= stamp_ns(imu) <= after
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


def test_can_fix_and_heading(probe, can_bridge):
    bridge, bus, topics = can_bridge
    gnss_cycle(bus)
    assert probe.spin_until(lambda: topics["fix"] and topics["heading"])
    fix, heading = topics["fix"][0], topics["heading"][0]
    assert fix.header.frame_id == heading.header.frame_id == "gnss_link"
    assert (fix.latitude, fix.longitude) == pytest.approx((LATITUDE, LONGITUDE))
    assert (fix.latitude, fix.longitude) == pytest.approx((51.9874, -1.9804), abs=1e-4)
    assert fix.altitude == pytest.approx(123.45)
    assert fix.status.status == NavSatStatus.STATUS_FIX  # the VBOX reports no quality
    assert fix.status.service == NavSatStatus.SERVICE_GPS
    assert fix.position_covariance_type == NavSatFix.COVARIANCE_TYPE_UNKNOWN  # and no HDOP
    q = heading.quaternion
    assert (q.x, q.y, q.z, q.w) == pytest.approx((0.0, 0.0, 0.0, 1.0))  # east: ENU yaw 0
    assert heading.header == topics["ground_speed"][0].header
    # at standstill the box's course (here 200 deg) is noise: the heading is held
    gnss_cycle(bus, speed_302(0.0, 200.0))
    assert probe.spin_until(lambda: len(topics["heading"]) == 2)
    assert topics["heading"][1].quaternion.w == pytest.approx(1.0)
    gnss_cycle(bus, speed_302(5.0, 0.0))  # driving north: ENU yaw pi/2
    assert probe.spin_until(lambda: len(topics["heading"]) == 3)
    q = topics["heading"][2].quaternion
    assert 2 * math.atan2(q.z, q.w) == pytest.approx(math.pi / 2)


def test_enu_yaw_of_courses():
    assert [enu_yaw(math.radians(c)) for c in (0.0, 90.0, 180.0, 270.0)] == pytest.approx(
        [math.pi / 2, 0.0, -math.pi / 2, math.pi])


def test_a_jumping_fix_is_refused_until_a_second_one_confirms_it(probe, can_bridge):
    bridge, bus, topics = can_bridge
    gnss_cycle(bus)
    assert probe.spin_until(lambda: topics["fix"])
    gnss_cycle(bus, position=position_301(LATITUDE + 0.1))  # 11 km further within a frame
    entry = probe.wait_check(bridge, "fix", WARN, "jump:")
    assert "max_speed_mps=20" in entry[1] and entry[2]["rejected"] == "1"
    gnss_cycle(bus)  # back beside the last accepted fix: published
    assert probe.spin_until(lambda: len(topics["fix"]) == 2)
    gnss_cycle(bus, position=position_301(LATITUDE + 0.1))
    gnss_cycle(bus, position=position_301(LATITUDE + 0.1 + 1e-6))  # two agree: moved
    assert probe.spin_until(lambda: len(topics["fix"]) == 3)
    assert topics["fix"][2].latitude == pytest.approx(LATITUDE + 0.1 + 1e-6)
    probe.wait_value(bridge, "fix", "rejected", "2")


def test_bad_frames_give_diagnostics_and_no_message(probe, can_bridge):
    bridge, bus, topics = can_bridge
    send(bus, 0x302, GNSS_302[:5])  # truncated
    send(bus, 0x304, GNSS_304)  # closes a cycle without speed: nothing to publish
    probe.wait_check(bridge, "decode", WARN, "truncated")
    imu_cycle(bus, accel_z_g=math.nan)  # NaN closes the IMU cycle: whole sample dropped
    probe.wait_check(bridge, "values", WARN, "AccelZ")
    imu_cycle(bus, accel_z_g=4.0)  # 39 m/s2 > max_acceleration 20 + g
    probe.wait_check(bridge, "imu", WARN, "accel_z_mps2 = 39.2")
    gnss_cycle(bus, speed_302(50.0, 90.0))  # 50 kn = 25.7 m/s > max_speed 20
    probe.wait_check(bridge, "ground_speed", WARN, "speed_mps")
    probe.spin_for(0.1)
    assert topics["ground_speed"] == [] and topics["imu"] == []
    probe.feed_until(lambda: gnss_cycle(bus),  # the bridge keeps running, the status recovers
                     lambda: probe.has_check(bridge, "ground_speed", OK, "receiving"))
    level, message, values, hardware = probe.checks(bridge, "ground_speed")[-1]
    assert (values["rejected"], hardware) == ("1", bridge.hardware_id())
    assert "speed_mps = 25.7" in values["last_rejection"]
    assert topics["ground_speed"][0].twist.linear.x == pytest.approx(12.34 * KNOT)
    probe.wait_check(bridge, "decode", OK)
    assert probe.checks(bridge, "decode")[-1][2]["last_rejection"].startswith("truncated")


def slip_frame(ratio):
    """Build the project's 0x3A0 frame: wheel speed 0, SlipRatio 0.0001 per bit (Motorola)."""
    return bytes(2) + round(ratio * 10000).to_bytes(2, "big", signed=True) + bytes(4)


def test_slip_is_published_with_the_speed_of_its_cycle(probe, can_bridge):
    bridge, bus, topics = can_bridge
    speeds = topics["ground_speed"]
    slips = probe.listen(WheelSlip, "vehicle/wheel_slip")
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


def test_streams_go_stale_when_silent_and_recover(probe, can_bridge):
    bridge, bus, _ = can_bridge
    probe.feed_until(lambda: gnss_cycle(bus),
                     lambda: probe.has_check(bridge, "ground_speed", OK, "receiving"))
    probe.statuses.clear()
    entry = probe.wait_check(bridge, "ground_speed", STALE, "old", timeout_s=3.0)
    assert "(timeout 0.4 s)" in entry[1]
    assert probe.has_check(bridge, "fix", STALE) and probe.has_check(bridge, "imu", STALE)
    probe.statuses.clear()
    probe.feed_until(lambda: gnss_cycle(bus),
                     lambda: probe.has_check(bridge, "ground_speed", OK, "receiving"))


def test_rate_is_judged_against_the_expected_rate(probe, can_bus):
    bus, channel = can_bus
    bridge = probe.start(VboxBridge, can_interface="virtual", can_channel=channel,
                         speed_rate=50.0, fix_rate=0.0)
    probe.feed_until(lambda: gnss_cycle(bus),
                     lambda: probe.has_check(bridge, "ground_speed", WARN, "expected 50 Hz"),
                     period_s=0.1, timeout_s=8.0)
    values = probe.checks(bridge, "ground_speed")[-1][2]
    assert 5.0 < float(values["rate_hz"]) < 12.0 and values["expected_rate_hz"] == "50"


def test_lifecycle_publishes_only_while_active(probe, can_bus):
    bus, channel = can_bus
    bridge = probe.build(VboxBridge, can_interface="virtual", can_channel=channel)
    speeds = probe.listen(TwistStamped, "vehicle/ground_speed")
    probe.wait_check(bridge, "device", OK, "unconfigured: hardware closed")
    assert bridge.trigger_configure() == SUCCESS
    probe.feed_until(lambda: gnss_cycle(bus),  # read and checked while inactive ...
                     lambda: probe.has_check(bridge, "device", OK, "inactive: reading, not"))
    probe.feed_until(lambda: gnss_cycle(bus),
                     lambda: probe.checks(bridge, "ground_speed")[-1][2]["received"] != "0")
    assert speeds == []  # ... but not published
    assert bridge.trigger_activate() == SUCCESS
    probe.feed_until(lambda: gnss_cycle(bus), lambda: speeds)
    assert bridge.trigger_deactivate() == SUCCESS
    probe.spin_for(0.2)
    count = len(speeds)
    for _ in range(3):
        gnss_cycle(bus)
        probe.spin_for(0.05)
    probe.spin_for(0.2)
    assert len(speeds) == count
    assert bridge.trigger_cleanup() == SUCCESS
    probe.statuses.clear()
    probe.wait_check(bridge, "device", OK, "unconfigured: hardware closed")
    assert bridge.trigger_configure() == SUCCESS  # the bus opens again after a cleanup
    assert bridge.trigger_activate() == SUCCESS
    probe.feed_until(lambda: gnss_cycle(bus), lambda: len(speeds) > count)


def test_missing_can_interface_fails_configure_with_a_log_line(probe, capfd):
    bridge = probe.build(VboxBridge, source="can", can_interface="no_such_interface")
    assert bridge.trigger_configure() == FAILURE
    err = capfd.readouterr().err
    assert "cannot open can:no_such_interface:can0:" in err
    probe.wait_check(bridge, "device", OK, "unconfigured")


def test_empty_device_refuses_to_configure(probe, capfd):
    bridge = probe.build(VboxBridge, source="nmea", serial_port="")
    assert bridge.trigger_configure() == FAILURE
    assert "parameter serial_port is empty" in capfd.readouterr().err


def test_unknown_source_is_rejected(ros):
    from rclpy.parameter import Parameter
    with pytest.raises(ValueError, match="source: 'usb' is not one of can, nmea"):
        VboxBridge(parameter_overrides=[Parameter("source", value="usb")])


def test_the_bridge_transmits_nothing_on_the_bus(probe, can_bus):
    _, channel = can_bus

    def run(sender):
        bridge = probe.build(VboxBridge, can_interface="virtual", can_channel=channel)
        speeds = probe.listen(TwistStamped, "vehicle/ground_speed")
        for transition in (bridge.trigger_configure, bridge.trigger_activate):
            assert transition() == SUCCESS
        probe.feed_until(lambda: (gnss_cycle(sender), imu_cycle(sender)), lambda: speeds)
        send(sender, 0x7DF, bytes(8))  # a frame for nobody
        probe.spin_for(0.2)
        for transition in (bridge.trigger_deactivate, bridge.trigger_cleanup):
            assert transition() == SUCCESS

    assert_no_transmit(channel, run)


def nmea(body, corrupt=False):
    checksum = reduce(lambda c, ch: c ^ ord(ch), body, 0) ^ (0x5A if corrupt else 0)
    return f"${body}*{checksum:02X}\r\n".encode()


GGA = "GPGGA,123519.00,4807.038,N,01131.000,E,{quality},08,{hdop},545.4,M,46.9,M,,"
RMC = "GPRMC,123519.00,A,4807.038,N,01131.000,E,5.40,084.4,230394,,,A"


@pytest.fixture
def nmea_bridge(probe):
    master, slave = os.openpty()
    bridge = probe.start(VboxBridge, source="nmea", serial_port=os.ttyname(slave),
                         serial_baud=115200, fix_rate=0.0, speed_rate=0.0, imu_rate=0.0)
    topics = {name: probe.listen(msg_type, f"vehicle/{name}") for name, msg_type in (
        ("ground_speed", TwistStamped), ("imu", Imu), ("fix", NavSatFix),
        ("heading", QuaternionStamped))}
    yield bridge, master, topics
    for bridge in probe.bridges:  # close the port before the pty goes away
        probe.executor.remove_node(bridge)
        bridge.destroy_node()
    probe.bridges.clear()
    os.close(master)
    os.close(slave)


def test_nmea_fix_heading_speed_and_acceleration(probe, nmea_bridge):
    bridge, master, topics = nmea_bridge
    os.write(master, nmea(GGA.format(quality=4, hdop="1.2")))
    os.write(master, nmea(RMC))  # the same epoch's fix again, without HDOP: not published
    os.write(master, nmea("PACC,0.10,-0.05,1.00,1.01"))
    os.write(master, nmea("GPVTG,084.4,T,,M,5.40,N,10.0,K,A", corrupt=True))
    assert probe.spin_until(lambda: topics["fix"] and topics["heading"] and topics["imu"])
    probe.wait_check(bridge, "decode", WARN, "checksum")
    probe.spin_for(0.1)
    assert len(topics["fix"]) == 1 and len(topics["ground_speed"]) == 1  # from the RMC
    fix = topics["fix"][0]
    assert (fix.latitude, fix.longitude) == pytest.approx((48 + 7.038 / 60, 11 + 31.0 / 60))
    assert fix.altitude == pytest.approx(545.4 + 46.9)  # above the ellipsoid
    assert fix.status.status == NavSatStatus.STATUS_GBAS_FIX  # RTK fixed
    assert fix.position_covariance_type == NavSatFix.COVARIANCE_TYPE_APPROXIMATED
    sigma = 1.2 * 4.0  # HDOP x uere
    assert list(fix.position_covariance) == pytest.approx(
        [sigma**2, 0, 0, 0, sigma**2, 0, 0, 0, (2 * sigma) ** 2])
    assert topics["ground_speed"][0].twist.linear.x == pytest.approx(5.40 * KNOT)
    q = topics["heading"][0].quaternion
    assert 2 * math.atan2(q.z, q.w) == pytest.approx(math.radians(90.0 - 84.4))
    a = topics["imu"][0].linear_acceleration
    assert (a.x, a.y, a.z) == pytest.approx((0.10 * G, -0.05 * G, 1.00 * G))
    assert topics["imu"][0].angular_velocity_covariance[0] == -1.0  # NMEA gives no rates


def test_the_nmea_bridge_writes_nothing_to_its_serial_port(probe, nmea_bridge):
    """The box is only read: no command, poll or acknowledgement goes back on the line."""
    bridge, master, topics = nmea_bridge
    os.set_blocking(master, False)
    for body in (GGA.format(quality=1, hdop="0.9"), RMC, "PACC,0.10,-0.05,1.00,1.01"):
        os.write(master, nmea(body))
    assert probe.spin_until(lambda: topics["fix"] and topics["imu"])
    probe.spin_for(0.3)
    with pytest.raises(BlockingIOError):
        os.read(master, 4096)     # nothing the bridge wrote to its end of the line


def test_nmea_fixes_without_solution_or_with_poor_hdop_are_refused(probe, nmea_bridge):
    bridge, master, topics = nmea_bridge
    os.write(master, nmea(GGA.format(quality=0, hdop="1.2")))
    probe.wait_check(bridge, "fix", WARN, "no_fix: GGA fix quality=0")
    os.write(master, nmea(GGA.format(quality=6, hdop="1.2")))  # dead reckoning
    probe.wait_check(bridge, "fix", WARN, "ESTIMATED is no satellite solution")
    os.write(master, nmea(GGA.format(quality=1, hdop="7.5")))
    probe.wait_check(bridge, "fix", WARN, "poor_fix: hdop=7.5 > max_hdop=5")
    probe.spin_for(0.1)
    assert topics["fix"] == []
    probe.feed_until(lambda: os.write(master, nmea(GGA.format(quality=1, hdop="0.9"))),
                     lambda: probe.has_check(bridge, "fix", OK, "receiving"))
    assert topics["fix"][0].status.status == NavSatStatus.STATUS_FIX
    values = probe.checks(bridge, "fix")[-1][2]
    assert values["rejected"] == "3" and values["last_rejection"].startswith("poor_fix")
