"""Bad bags: truncated, corrupt, unknown types, empty, clock jumps; errors name file and topic."""
import logging
import os

import pytest
from rosbags.rosbag2 import StoragePlugin, Writer
from rosbags.typesys import get_types_from_msg

from soilcomp_ros.bag import player as player_module
from soilcomp_ros.bag.common import (
    EXIT_BAG_UNREADABLE,
    EXIT_NOTHING_TO_PLAY,
    EXIT_SUBSCRIBERS_MISSING,
    EXIT_UNKNOWN_TYPES,
    RELIABLE_QOS,
    BagReadError,
    NothingToPlayError,
    UnknownTypesError,
)
from soilcomp_ros.bag.player import FAST_ACKS, Player, PlayOptions

from .bags import NS, START_NS, STORE, sample, write_bag

GAUGE = {"/gauge": ("soilcomp_ros/msg/EarthPressureScan", 10.0)}


def run_player(*argv):
    # the player's main starts DDS in this process: with the profile the suite's `ros` fixture
    # gives it, which Fast DDS reads only once, at the first participant of a process
    os.environ.setdefault("FASTRTPS_DEFAULT_PROFILES_FILE", str(FAST_ACKS))
    return player_module.main([*map(str, argv), "--no-progress", "--wait-timeout", "2"])


def mcap_file(bag):
    return next(bag.glob("*.mcap"))


def test_truncated_bag_is_refused_naming_the_file(tmp_path, caplog):
    bag = tmp_path / "truncated"
    write_bag(bag, duration_s=1.0)
    path = mcap_file(bag)
    data = path.read_bytes()
    path.write_bytes(data[: len(data) * 2 // 3])
    with pytest.raises(BagReadError, match="truncated"):
        player_module.open_bag(bag).close()
    assert run_player(bag) == EXIT_BAG_UNREADABLE
    assert str(bag) in caplog.text and "no MCAP magic at its end" in caplog.text


def test_bag_corrupt_inside_a_chunk_is_refused_before_playing_naming_it(node, tmp_path, caplog):
    bag = tmp_path / "corrupt"
    write_bag(bag, duration_s=3.0, streams=GAUGE)
    path = mcap_file(bag)
    data = bytearray(path.read_bytes())
    # the bag's only chunk holds schema, channel, then 30 message records of equal size;
    # break the length field of the 21st record so that the reader cannot go on
    size = 22 + len(STORE.serialize_cdr(sample("soilcomp_ros/msg/EarthPressureScan", START_NS, 0),
                                        "soilcomp_ros/msg/EarthPressureScan"))
    records = [i for i in range(len(data) - 9) if data[i] == 0x05
               and int.from_bytes(data[i + 1:i + 9], "little") == size]
    assert len(records) == 30, "layout of the test bag changed"
    data[records[20] + 1:records[20] + 9] = (2**40).to_bytes(8, "little")
    path.write_bytes(bytes(data))
    with pytest.raises(BagReadError, match=f"{bag}: metadata.yaml counts 30 messages, its "
                                           r"file\(s\) hold 21"):
        Player(node, bag, PlayOptions(fast=True))   # every record is read before playing
    assert run_player(bag, "--fast") == EXIT_BAG_UNREADABLE


def unknown_type_bag(path, with_gauge: bool):
    typename = "nonexistent_msgs/msg/Thing"
    STORE.register(get_types_from_msg("float64 x", typename))
    with Writer(path, version=9, storage_plugin=StoragePlugin.MCAP) as writer:
        thing = writer.add_connection("/thing", typename, typestore=STORE,
                                      offered_qos_profiles=[RELIABLE_QOS])
        gauge = writer.add_connection("/gauge", "soilcomp_ros/msg/EarthPressureScan",
                                      typestore=STORE, offered_qos_profiles=[RELIABLE_QOS])
        for i in range(5):
            stamp = START_NS + i * NS // 10
            writer.write(thing, stamp, STORE.serialize_cdr(STORE.types[typename](x=i),
                                                           typename))
            if with_gauge:
                writer.write(gauge, stamp, STORE.serialize_cdr(
                    sample("soilcomp_ros/msg/EarthPressureScan", stamp, i),
                    "soilcomp_ros/msg/EarthPressureScan"))


def test_unknown_message_type_is_skipped_with_a_warning_naming_the_topic(node, tmp_path,
                                                                        caplog):
    bag = tmp_path / "unknown"
    unknown_type_bag(bag, with_gauge=True)
    with caplog.at_level(logging.WARNING), Player(node, bag, PlayOptions(fast=True)) as player:
        result = player.play()
    assert result.counts == {"/gauge": 5}
    assert "nonexistent_msgs/msg/Thing" in result.skipped_topics["/thing"]
    assert "/thing" in caplog.text and "nonexistent_msgs" in caplog.text


def test_bag_of_only_unknown_types_cannot_be_played(node, tmp_path):
    bag = tmp_path / "only_unknown"
    unknown_type_bag(bag, with_gauge=False)
    with pytest.raises(UnknownTypesError, match="only_unknown"):
        Player(node, bag)
    assert run_player(bag) == EXIT_UNKNOWN_TYPES


def test_empty_bag_cannot_be_played(node, tmp_path):
    bag = tmp_path / "empty"
    write_bag(bag, events=[], streams=GAUGE)
    with pytest.raises(NothingToPlayError, match="empty"):
        Player(node, bag)
    assert run_player(bag) == EXIT_NOTHING_TO_PLAY


def test_offset_past_the_end_or_absent_topic_leaves_nothing_to_play(node, tmp_path):
    bag = tmp_path / "short"
    write_bag(bag, duration_s=1.0, streams=GAUGE)
    with pytest.raises(NothingToPlayError, match="/nowhere"):
        Player(node, bag, PlayOptions(topics=["/nowhere"]))
    assert run_player(bag, "--topics", "/nowhere") == EXIT_NOTHING_TO_PLAY


def test_missing_subscribers_end_the_run_with_their_exit_code(tmp_path, caplog):
    bag = tmp_path / "nobody_listens"
    write_bag(bag, duration_s=1.0, streams=GAUGE)
    assert run_player(bag, "--wait-for-subscribers", "1", "--wait-timeout", "0.3") == \
        EXIT_SUBSCRIBERS_MISSING
    assert "lack subscribers" in caplog.text and "'/gauge': '0 of 1'" in caplog.text


def test_clock_jumps_are_reported_and_the_gap_is_not_waited_for(node, tmp_path, caplog):
    bag = tmp_path / "jumps"
    # 5 messages at 10 Hz, a 20 s gap, 5 more; header.stamp of message 7 lies 1 s back
    # (0.9 s before that of message 6)
    times = [START_NS + i * NS // 10 for i in range(5)]
    times += [START_NS + 20 * NS + i * NS // 10 for i in range(5)]
    events = [(t, "/gauge", i, t - NS if i == 7 else t) for i, t in enumerate(times)]
    write_bag(bag, events=events, streams=GAUGE)
    with caplog.at_level(logging.WARNING), \
            Player(node, bag, PlayOptions(rate=1.0, max_gap_s=2.0)) as player:
        result = player.play()
    assert result.counts == {"/gauge": 10}
    assert result.gaps == 1 and result.backwards_stamps == {"/gauge": 1}
    assert result.wall_s < 2.0, "the 20 s gap must be skipped"
    assert "jumps 19.600 s forward before /gauge" in caplog.text and str(bag) in caplog.text
    assert "header.stamp of /gauge goes backwards by 0.900 s" in caplog.text
