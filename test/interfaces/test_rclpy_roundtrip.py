"""Every custom message goes out and back through a second process over real DDS."""
import subprocess
import sys
import time
from pathlib import Path

import pytest
import rclpy
from rclpy.node import Node

import soilcomp_ros.msg as soilcomp_msg
from soilcomp_ros.graph import start_process

from .samples import MESSAGE_NAMES, fill

ECHO_NODE = Path(__file__).with_name("echo_node.py")


@pytest.fixture(scope="module")
def node(ros):
    node = Node("roundtrip_test")
    yield node
    node.destroy_node()


def test_package_defines_the_interfaces_of_the_design():
    assert MESSAGE_NAMES == [
        "Advice", "CompactionRisk", "ContactPatch", "ContactPatches", "EarthPressureScan",
        "GearAdvice", "RiskAssessment", "RunningGearLoad", "SoilMoisture", "StressProfile",
        "StressProfiles", "VehicleLoads", "WheelSlip",
    ]


@pytest.mark.parametrize("name", MESSAGE_NAMES)
def test_message_round_trips_between_two_processes(node, name):
    msg_class = getattr(soilcomp_msg, name)
    sent = fill(msg_class)
    received = []
    sub = node.create_subscription(msg_class, "/echo/out", received.append, 10)
    pub = node.create_publisher(msg_class, "/echo/in", 10)
    echo = start_process([sys.executable, str(ECHO_NODE), name], stdout=subprocess.PIPE,
                         text=True)
    try:
        assert echo.stdout.readline().strip() == "ready"
        deadline = time.monotonic() + 20.0
        while not received and time.monotonic() < deadline:
            if pub.get_subscription_count() and sub.get_publisher_count():
                pub.publish(sent)
            rclpy.spin_once(node, timeout_sec=0.2)
    finally:
        node.destroy_subscription(sub)
        node.destroy_publisher(pub)
        echo.terminate()
        try:
            echo.wait(timeout=10)
        except subprocess.TimeoutExpired:      # a DDS shutdown stuck on a loaded machine
            echo.kill()
            echo.wait()
    assert received, f"{name} did not come back from the echo process within 20 s"
    assert received[0] == sent
    assert received[0] != msg_class(), "the sample must differ from a default message"
