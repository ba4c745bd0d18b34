"""tpms_bridge over python-can's virtual bus, received over DDS."""

import pytest
from sensor_msgs.msg import FluidPressure

from soilcomp_ros.nodes.common import OK, STALE, WARN
from soilcomp_ros.nodes.tpms_bridge import TpmsBridge
from soilcomp_ros.pipeline.params import AMBIENT_PRESSURE, NODE_PARAMS

from . import bridge_harness as harness
from .bridge_harness import SUCCESS, assert_no_transmit, send, sensors_frame

probe, can_bus = harness.probe, harness.can_bus  # fixtures
NAMES = ["front_left", "front_right", "rear_left", "rear_right"]
TIRE = {"Temperature": 25, "SensorFault": 0, "LowBattery": 0, "RapidLeak": 0, "Counter": 1}
AMBIENT = 101325.0


def tire(index, pressure_pa, **flags):
    return sensors_frame("TPMS_TIRE", **{**TIRE, "TireIndex": index, "Pressure": pressure_pa,
                                         **flags})


@pytest.fixture
def bridge(probe, can_bus):
    bus, channel = can_bus
    node = probe.start(TpmsBridge, can_interface="virtual", can_channel=channel,
                       tire_names=NAMES, tire_pressure_timeout=0.4, tire_pressure_rate=0.0,
                       max_tire_pressure=600e3)
    return node, bus, probe.listen(FluidPressure, "vehicle/tire_pressure")


def test_one_ambient_pressure_parameter_for_the_bridge_and_the_dynamics_node():
    bridge = {p.name: p for p in NODE_PARAMS["tpms_bridge"]}["ambient_pressure"]
    dynamics = {p.name: p for p in NODE_PARAMS["dynamics"]}["ambient_pressure"]
    assert bridge is dynamics is AMBIENT_PRESSURE and AMBIENT_PRESSURE.default == AMBIENT


def test_pressures_arrive_absolute_in_pa_in_the_tire_frame(probe, bridge):
    node, bus, received = bridge
    send(bus, *tire(2, 180_000))  # 1.8 bar gauge, seed 000 rear tires
    send(bus, *tire(1, 160_000))
    assert probe.spin_until(lambda: len(received) == 2)
    by_frame = {m.header.frame_id: m.fluid_pressure for m in received}
    assert by_frame == pytest.approx({"rear_left": 180_000 + AMBIENT,
                                      "front_right": 160_000 + AMBIENT})
    assert all(m.variance == 0.0 and m.header.stamp.sec > 0 for m in received)


def test_ambient_pressure_is_added(probe, can_bus):
    bus, channel = can_bus
    probe.start(TpmsBridge, can_interface="virtual", can_channel=channel,
                ambient_pressure=95_000.0)  # a farm at 550 m
    received = probe.listen(FluidPressure, "vehicle/tire_pressure")
    send(bus, *tire(0, 150_000))
    assert probe.spin_until(lambda: received)
    assert received[0].fluid_pressure == pytest.approx(245_000.0)


def test_bad_frames_are_reported_and_not_published(probe, bridge):
    node, bus, received = bridge
    frame_id, data = tire(0, 150_000)
    send(bus, frame_id, data[:-1] + bytes([data[-1] ^ 0x01]))
    probe.wait_check(node, "decode", WARN, "checksum")
    send(bus, *tire(3, 150_000, SensorFault=1))
    probe.wait_check(node, "sensor", WARN, "sensor fault")
    send(bus, *tire(7, 150_000))  # no name for index 7
    probe.wait_check(node, "tire_pressure", WARN, "tire_index=7 has no name")
    send(bus, *tire(0, 700_000))  # 7 bar: above max_tire_pressure
    probe.wait_check(node, "tire_pressure", WARN, "pressure_pa = 700000")
    probe.spin_for(0.1)
    assert received == []
    send(bus, *tire(0, 150_000, LowBattery=1))  # published, with a warning
    probe.wait_check(node, "tires", WARN, "front_left: low_battery")
    assert probe.spin_until(lambda: received)
    assert received[0].fluid_pressure == pytest.approx(150_000 + AMBIENT)
    probe.wait_value(node, "tire_pressure", "rejected", "2")


def test_silent_tires_are_named_and_the_stream_goes_stale(probe, bridge):
    node, bus, _ = bridge
    probe.feed_until(lambda: send(bus, *tire(2, 180_000)),
                     lambda: probe.has_check(node, "tire_pressure", OK, "receiving"))
    probe.wait_check(node, "tires", WARN, "front_left, front_right, rear_right")
    probe.statuses.clear()
    probe.feed_until(lambda: [send(bus, *tire(i, 180_000)) for i in range(4)],
                     lambda: probe.has_check(node, "tires", OK, "every named tire reports"))
    probe.wait_check(node, "tire_pressure", STALE, "old", timeout_s=3.0)


def test_the_bridge_transmits_nothing(probe, can_bus):
    _, channel = can_bus

    def run(sender):
        node = probe.build(TpmsBridge, can_interface="virtual", can_channel=channel)
        received = probe.listen(FluidPressure, "vehicle/tire_pressure")
        assert node.trigger_configure() == SUCCESS and node.trigger_activate() == SUCCESS
        probe.feed_until(lambda: send(sender, *tire(1, 170_000)), lambda: received)
        assert node.trigger_shutdown() == SUCCESS

    assert_no_transmit(channel, run)
