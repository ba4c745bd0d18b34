"""The package's messages through rosbags' CDR, with a typestore built from msg/ itself."""
from pathlib import Path

import pytest
from rclpy.serialization import deserialize_message, serialize_message
from rosbags.highlevel import AnyReader
from rosbags.interfaces import ConnectionExtRosbag2
from rosbags.rosbag2 import StoragePlugin, Writer
from rosbags.typesys import Stores, get_types_from_msg, get_typestore

import soilcomp_ros.msg as soilcomp_msg

from .samples import MESSAGE_NAMES, fill, to_rosbags

MSG_DIR = Path(__file__).resolve().parents[2] / "msg"


@pytest.fixture(scope="module")
def typestore():
    store = get_typestore(Stores.ROS2_JAZZY)
    types = {}
    for path in sorted(MSG_DIR.glob("*.msg")):
        types.update(get_types_from_msg(path.read_text(), f"soilcomp_ros/msg/{path.stem}"))
    store.register(types)
    return store


@pytest.mark.parametrize("name", MESSAGE_NAMES)
def test_rclpy_decodes_rosbags_cdr(typestore, name):
    msg_class = getattr(soilcomp_msg, name)
    sent = fill(msg_class)
    data = typestore.serialize_cdr(to_rosbags(sent, typestore), f"soilcomp_ros/msg/{name}")
    assert deserialize_message(bytes(data), msg_class) == sent


@pytest.mark.parametrize("name", MESSAGE_NAMES)
def test_rosbags_decodes_rclpy_cdr(typestore, name):
    msg_class = getattr(soilcomp_msg, name)
    sent = fill(msg_class)
    decoded = typestore.deserialize_cdr(serialize_message(sent), f"soilcomp_ros/msg/{name}")
    data = typestore.serialize_cdr(decoded, f"soilcomp_ros/msg/{name}")
    assert deserialize_message(bytes(data), msg_class) == sent


def test_mcap_bag_of_every_message_reads_back(typestore, tmp_path):
    bag = tmp_path / "all_messages"
    sent = {name: fill(getattr(soilcomp_msg, name)) for name in MESSAGE_NAMES}
    with Writer(bag, version=9, storage_plugin=StoragePlugin.MCAP) as writer:
        for i, (name, msg) in enumerate(sent.items()):
            typename = f"soilcomp_ros/msg/{name}"
            conn = writer.add_connection(f"/test/{name.lower()}", typename, typestore=typestore)
            writer.write(conn, 1_000 + i, typestore.serialize_cdr(to_rosbags(msg, typestore),
                                                                 typename))
    with AnyReader([bag]) as reader:  # types come from the definitions stored in the bag
        got = {}
        for conn, _, raw in reader.messages():
            assert isinstance(conn.ext, ConnectionExtRosbag2)
            name = conn.msgtype.rsplit("/", 1)[1]
            got[name] = deserialize_message(bytes(raw), getattr(soilcomp_msg, name))
    assert got == sent
