"""Typestore, QoS and header helpers shared by the player and recorder."""
import pytest
from rosbags.interfaces import QosDurability, QosHistory, QosReliability
from rosbags.typesys import Stores, get_typestore

from soilcomp_ros.bag.common import (
    RELIABLE_QOS,
    build_typestore,
    define_type,
    header_stamp_ns,
    message_class,
    playback_qos,
    starts_with_header,
)

from .bags import START_NS, STORE, sample


def test_types_are_defined_from_the_installed_msg_files():
    store = get_typestore(Stores.EMPTY)
    assert define_type(store, "sensor_msgs/msg/Imu")
    assert {"std_msgs/msg/Header", "geometry_msgs/msg/Vector3"} <= set(store.fielddefs)
    assert not define_type(store, "nonexistent_msgs/msg/Thing")
    assert not define_type(store, "not a type")


def test_soilcomp_definitions_carry_the_hash_rosidl_computes():
    store = build_typestore()
    # hash from install/soilcomp_ros/share/soilcomp_ros/msg/EarthPressureScan.json (rosidl)
    assert store.hash_rihs01("soilcomp_ros/msg/EarthPressureScan") == (
        "RIHS01_3d0649a5853871174d3574b7d036bba3a55876e80ddc42be8a147919b8a35772")


def test_message_classes_are_imported_by_type_name():
    assert message_class("sensor_msgs/msg/Imu").__name__ == "Imu"
    for bad in ("nonexistent_msgs/msg/Thing", "sensor_msgs/msg/NoSuch", "Imu"):
        with pytest.raises(ValueError, match=bad):
            message_class(bad)


def test_playback_qos_follows_the_recording_unless_lossless():
    best_effort = RELIABLE_QOS._replace(reliability=QosReliability.BEST_EFFORT,
                                        durability=QosDurability.TRANSIENT_LOCAL, depth=5)
    timed = playback_qos([best_effort], lossless=False)
    assert timed.reliability == QosReliability.BEST_EFFORT
    assert timed.durability == QosDurability.TRANSIENT_LOCAL
    assert timed.history == QosHistory.KEEP_LAST and timed.depth == 1000
    fast = playback_qos([best_effort], lossless=True)
    assert (fast.reliability, fast.history) == (QosReliability.RELIABLE, QosHistory.KEEP_ALL)
    assert playback_qos([], lossless=False).reliability == QosReliability.RELIABLE


def test_header_stamp_is_read_from_the_cdr_bytes():
    stamp = START_NS + 123_456_789
    raw = STORE.serialize_cdr(sample("sensor_msgs/msg/Imu", stamp, 1), "sensor_msgs/msg/Imu")
    assert header_stamp_ns(raw) == stamp
    assert starts_with_header(STORE, "sensor_msgs/msg/Imu")
    assert not starts_with_header(STORE, "geometry_msgs/msg/Twist")
