"""tpms_bridge over python-can's virtual bus, received over DDS."""

import pytest
from sensor_msgs.msg import FluidPressure

from soilcomp_ros.nodes.common import OK, WARN
from soilcomp_ros.nodes.tpms_bridge import STANDARD_ATMOSPHERE_PA, TpmsBridge

from . import bridge_harness as harness
from .bridge_harness import send, sensors_frame

probe, can_bus = harness.probe, harness.can_bus  # fixtures
NAMES = ["front_left", "front_right", "rear_left", "rear_right"]
TIRE = {"Temperature": 25, "SensorFault": 0, "LowBattery": 0, "RapidLeak": 0, "Counter": 1}


def tire(index, pressure_pa, **flags):
    return sensors_frame("TPMS_TIRE", **{**TIRE, "TireIndex": index, "Pressure": pressure_pa,
                                         **flags})


@pytest.fixture
def bridge(probe, can_bus):
    bus, channel = can_bus
    node = probe.start(TpmsBridge, can_interface="virtual", can_channel=channel,
                       tire_names=NAMES, timeout_s=0.4)
    return node, bus, probe.listen(FluidPressure, "/vehicle/tire_pressure")


def test_pressures_arrive_absolute_in_pa_under_the_gear_name(probe, bridge):
    node, bus, received = bridge
    send(bus, *tire(2, 180_000))  # 1.8 bar gauge, seed 000 rear tires
    send(bus, *tire(1, 160_000))
    assert probe.spin_until(lambda: len(received) == 2)
    by_gear = {m.header.frame_id: m.fluid_pressure for m in received}
    assert by_gear == pytest.approx({"rear_left": 180_000 + STANDARD_ATMOSPHERE_PA,
                                     "front_right": 160_000 + STANDARD_ATMOSPHERE_PA})
    assert all(m.variance == 0.0 and m.header.stamp.sec > 0 for m in received)


def test_bad_frames_are_reported_and_not_published(probe, bridge):
    node, bus, received = bridge
    frame_id, data = tire(0, 150_000)
    send(bus, frame_id, data[:-1] + bytes([data[-1] ^ 0x01]))
    probe.wait_check(node, "decode", WARN, "checksum")
    send(bus, *tire(3, 150_000, SensorFault=1))
    probe.wait_check(node, "sensor", WARN, "sensor fault")
    send(bus, *tire(7, 150_000))  # no name for index 7
    probe.wait_check(node, "sensor", WARN, "tire_index=7")
    send(bus, *tire(0, 700_000))  # 7 bar: above max_pressure_pa
    probe.wait_check(node, "values", WARN, "pressure_pa = 700000")
    probe.spin_for(0.1)
    assert received == []
    send(bus, *tire(0, 150_000, LowBattery=1))  # published, with a warning
    probe.wait_check(node, "sensor", WARN, "front_left (tire_index=0): low_battery")
    assert probe.spin_until(lambda: received)
    assert received[0].fluid_pressure == pytest.approx(150_000 + STANDARD_ATMOSPHERE_PA)


def test_silent_bus_goes_warn_and_silent_tires_are_named(probe, bridge):
    node, bus, _ = bridge
    probe.feed_until(lambda: send(bus, *tire(2, 180_000)),
                     lambda: probe.has_check(node, "device", OK, "receiving"))
    tires = probe.checks(node, "tires")[-1]
    assert tires[0] == WARN and tires[1].endswith("front_left, front_right, rear_right")
    probe.statuses.clear()
    probe.feed_until(lambda: [send(bus, *tire(i, 180_000)) for i in range(4)],
                     lambda: probe.has_check(node, "tires", OK, "every named tire reports"))
    probe.wait_check(node, "device", WARN, "last valid sample is", timeout_s=3.0)
