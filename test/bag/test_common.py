"""Typestore, QoS and header helpers shared by the player and recorder."""
import sys

import pytest
from rosbags.interfaces import QosDurability, QosHistory, QosReliability
from rosbags.typesys import Stores, get_typestore

from soilcomp_ros.bag.common import (
    RELIABLE_QOS,
    build_typestore,
    header_stamp_ns,
    message_class,
    playback_qos,
    starts_with_header,
)

from .bags import START_NS, STORE, sample


def test_the_known_types_are_jazzy_s_and_soilcomp_ros_s():
    store = build_typestore()
    jazzy = set(get_typestore(Stores.ROS2_JAZZY).fielddefs)
    ours = {t for t in store.fielddefs if t.startswith("soilcomp_ros/")}
    assert set(store.fielddefs) == jazzy | ours
    assert "soilcomp_ros/msg/EarthPressureScan" in ours and "sensor_msgs/msg/Imu" in jazzy


def test_soilcomp_definitions_carry_the_hash_rosidl_computes():
    store = build_typestore()
    # hash from install/soilcomp_ros/share/soilcomp_ros/msg/EarthPressureScan.json (rosidl)
    assert store.hash_rihs01("soilcomp_ros/msg/EarthPressureScan") == (
        "RIHS01_3d0649a5853871174d3574b7d036bba3a55876e80ddc42be8a147919b8a35772")


def test_message_classes_are_imported_by_type_name():
    assert message_class("sensor_msgs/msg/Imu", STORE).__name__ == "Imu"
    assert message_class("soilcomp_ros/msg/CompactionRisk", STORE).__name__ == "CompactionRisk"
    for bad in ("nonexistent_msgs/msg/Thing", "sensor_msgs/msg/NoSuch", "Imu",
                "../msg/Imu", "sensor_msgs/srv/Imu", "os.path/msg/Imu"):
        with pytest.raises(ValueError, match="Imu|Thing|NoSuch"):
            message_class(bad, STORE)


def test_a_type_name_never_chooses_a_module_to_import(tmp_path, monkeypatch):
    """A bag declaring ``this/msg/Imu`` ran ``import this``; any package outside the store."""
    marker = tmp_path / "imported"
    package = tmp_path / "hostile_pkg"
    (package / "msg").mkdir(parents=True)
    (package / "__init__.py").write_text(f"open({str(marker)!r}, 'w').close()\n")
    (package / "msg" / "__init__.py").write_text("class Imu:\n    pass\n")
    monkeypatch.syspath_prepend(str(tmp_path))
    sys.modules.pop("this", None)
    for name in ("this/msg/Imu", "hostile_pkg/msg/Imu"):
        with pytest.raises(ValueError, match="not a known ROS 2 Jazzy or soilcomp_ros type"):
            message_class(name, STORE)
    assert "this" not in sys.modules and "hostile_pkg" not in sys.modules
    assert not marker.exists()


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
