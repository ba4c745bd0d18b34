"""hitch_bridge over python-can's virtual bus, received over DDS."""

import pytest
from geometry_msgs.msg import WrenchStamped

from soilcomp_ros.nodes.common import OK, STALE, WARN
from soilcomp_ros.nodes.hitch_bridge import HitchBridge

from . import bridge_harness as harness
from .bridge_harness import SUCCESS, assert_no_transmit, send, sensors_frame

probe, can_bus = harness.probe, harness.can_bus  # fixtures
PIN = {"Overload": 0, "SensorFault": 0, "Counter": 1}


def pins(bus, left, right, **flags):
    """Send a left and a right pin frame: (Fx, Fz) each, N (+ rearward draft, + down)."""
    for name, (fx, fz) in (("LOADPIN_LEFT", left), ("LOADPIN_RIGHT", right)):
        send(bus, *sensors_frame(name, **{**PIN, "ForceX": fx, "ForceZ": fz, **flags}))


@pytest.fixture
def bridge(probe, can_bus):
    bus, channel = can_bus
    node = probe.start(HitchBridge, can_interface="virtual", can_channel=channel,
                       max_skew=0.05, hitch_timeout=0.4, hitch_rate=0.0)
    return node, bus, probe.listen(WrenchStamped, "vehicle/hitch_force")


def test_force_on_the_tractor_in_the_hitch_frame(probe, bridge):
    node, bus, received = bridge
    pins(bus, (12_000, 3_000), (10_500, 2_500))  # 22.5 kN draft, 5.5 kN pushing down
    assert probe.spin_until(lambda: received)
    msg = received[-1]
    assert msg.header.frame_id == "hitch"
    f, t = msg.wrench.force, msg.wrench.torque
    assert (f.x, f.y, f.z) == pytest.approx((-22_500.0, 0.0, -5_500.0))
    assert (t.x, t.y, t.z) == (0.0, 0.0, 0.0)


def test_faults_overload_and_implausible_force_publish_nothing(probe, bridge):
    node, bus, received = bridge
    frame_id, data = sensors_frame("LOADPIN_LEFT", **PIN, ForceX=1, ForceZ=1)
    send(bus, frame_id, data[:4])
    probe.wait_check(node, "decode", WARN, "truncated")
    pins(bus, (12_000, 0), (12_000, 0), SensorFault=1)
    probe.wait_check(node, "sensor", WARN, "sensor fault")
    pins(bus, (12_000, 0), (12_000, 0), Overload=1)
    probe.wait_check(node, "hitch_force", WARN, "overload")
    pins(bus, (250_000, 0), (10_000, 0))  # beyond the pin's rated_force 200 kN
    probe.wait_check(node, "values", WARN, "left pin: force_x_n=250000")
    pins(bus, (160_000, 0), (160_000, 0))  # 320 kN > max_hitch_force 300 kN
    probe.wait_check(node, "hitch_force", WARN, "draft_force_n = 320000")
    probe.spin_for(0.1)
    assert received == []
    pins(bus, (1_000, 0), (1_000, 0))  # the left pin alone is too late for the old right one
    probe.wait_check(node, "sensor", WARN, "max_skew_s")
    assert probe.spin_until(lambda: received)
    assert [m.wrench.force.x for m in received] == [-2_000.0]
    probe.feed_until(lambda: pins(bus, (1_000, 0), (1_000, 0)),
                     lambda: probe.has_check(node, "hitch_force", OK, "receiving"))
    values = probe.checks(node, "hitch_force")[-1][2]
    assert values["rejected"] == "2" and "320000" in values["last_rejection"]


def test_silent_pins_go_stale(probe, bridge):
    node, bus, _ = bridge
    probe.feed_until(lambda: pins(bus, (1_000, 0), (1_000, 0)),
                     lambda: probe.has_check(node, "hitch_force", OK, "receiving"))
    probe.wait_check(node, "hitch_force", STALE, "last valid sample is", timeout_s=3.0)


def test_the_bridge_transmits_nothing(probe, can_bus):
    _, channel = can_bus

    def run(sender):
        node = probe.build(HitchBridge, can_interface="virtual", can_channel=channel)
        received = probe.listen(WrenchStamped, "vehicle/hitch_force")
        assert node.trigger_configure() == SUCCESS and node.trigger_activate() == SUCCESS
        probe.feed_until(lambda: pins(sender, (5_000, 0), (5_000, 0)), lambda: received)
        assert node.trigger_deactivate() == SUCCESS and node.trigger_cleanup() == SUCCESS

    assert_no_transmit(channel, run)
