"""A bag played by the player in this process and recorded by the recorder in another (DDS)."""
from pathlib import Path

import yaml
from mcap.reader import make_reader
from mcap_ros2.decoder import DecoderFactory
from rosbags.highlevel import AnyReader

from soilcomp_ros.bag.player import Player, PlayOptions

from .bags import STREAMS, write_bag
from .conftest import stop_recorder


def raw_messages(bag: Path):
    with AnyReader([bag]) as reader:
        out = {}
        for conn, _, raw in reader.messages():
            out.setdefault(conn.topic, []).append(bytes(raw))
        types = {c.topic: c.msgtype for c in reader.connections}
    return out, types


def test_played_bag_is_recorded_whole_and_reads_back(node, recorder, tmp_path):
    source = tmp_path / "source"
    written = write_bag(source, duration_s=1.0)
    out = tmp_path / "recorded"
    proc = recorder(out, "--topics", *STREAMS)
    with Player(node, source, PlayOptions(fast=True, wait_for_subscribers=1)) as player:
        result = player.play()
    code, recorded_counts, err = stop_recorder(proc)
    assert code == 0, err
    assert result.counts == written == recorded_counts == {"/imu": 100, "/twist": 50,
                                                           "/gauge": 10}

    sent, _ = raw_messages(source)
    got, types = raw_messages(out)
    assert got == sent, "the recorded CDR bytes differ from the played ones"
    assert types == {topic: msgtype for topic, (msgtype, _) in STREAMS.items()}

    meta = yaml.safe_load((out / "metadata.yaml").read_text())["rosbag2_bagfile_information"]
    assert meta["version"] == 9 and meta["storage_identifier"] == "mcap"
    assert meta["message_count"] == 160
    for topic in meta["topics_with_message_count"]:
        qos = topic["topic_metadata"]["offered_qos_profiles"]
        assert qos and qos[0]["reliability"] == "reliable"
        assert topic["topic_metadata"]["type_description_hash"].startswith("RIHS01_")

    stresses = []
    for name in meta["relative_file_paths"]:
        with open(out / name, "rb") as stream:
            reader = make_reader(stream, decoder_factories=[DecoderFactory()])
            for schema, channel, _, msg in reader.iter_decoded_messages():
                assert schema.encoding == "ros2msg"
                if channel.topic == "/gauge":
                    stresses.append(msg.stress[0])
    assert stresses == [1000.0 * i for i in range(10)]
