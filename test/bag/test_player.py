"""Player options, checked on what a subscriber in this process receives over DDS."""
import time

import pytest
from rclpy.serialization import deserialize_message
from rosbags.rosbag2 import StoragePlugin
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import Imu

import soilcomp_ros.msg as soilcomp_msg
from soilcomp_ros.bag import player as player_module
from soilcomp_ros.bag.player import Player, PlayOptions

from .bags import NS, START_NS, write_bag

TYPES = {"/imu": Imu, "/gauge": soilcomp_msg.EarthPressureScan}
STREAMS = {"/imu": ("sensor_msgs/msg/Imu", 100.0),
           "/gauge": ("soilcomp_ros/msg/EarthPressureScan", 10.0)}


@pytest.fixture(scope="module")
def bag(tmp_path_factory):
    path = tmp_path_factory.mktemp("player") / "one_second"
    write_bag(path, duration_s=1.0, streams=STREAMS)
    return path


def play(node, collector, bag, types=TYPES, **options):
    """Play ``bag`` to a collector of ``types``; return the result once all has arrived."""
    sink = collector(types)
    wait = options.pop("wait_topics", None) or sorted(set(options.get("topics") or TYPES))
    with Player(node, bag, PlayOptions(wait_for_subscribers=1, wait_topics=wait,
                                       **options)) as player:
        result = player.play()
    end = time.monotonic() + 5
    while time.monotonic() < end and any(
            len(sink.received[t]) < n for t, n in result.counts.items() if t in types):
        time.sleep(0.02)
    return result, sink


def test_timed_playback_at_twice_the_speed_takes_half_the_time(node, collector, bag):
    result, sink = play(node, collector, bag, {**TYPES, "/clock": Clock}, rate=2.0,
                        wait_topics=["/imu", "/gauge", "/clock"], clock_hz=0)
    arrivals = [t for t, _ in sink.received["/imu"]]
    assert len(arrivals) == 100
    # bag span 0.99 s at rate 2: 0.495 s; DDS latency and a loaded machine add a little
    assert 0.45 < arrivals[-1] - arrivals[0] < 0.75
    assert 0.45 < result.wall_s < 0.8
    clocks = [deserialize_message(data, Clock).clock for _, data in sink.received["/clock"]]
    assert clocks[0].sec * NS + clocks[0].nanosec == START_NS
    assert clocks[-1].sec * NS + clocks[-1].nanosec == START_NS + 990_000_000


def test_start_offset_skips_the_beginning(node, collector, bag):
    result, sink = play(node, collector, bag, fast=True, start_offset_s=0.5)
    assert result.counts == sink.counts() == {"/imu": 50, "/gauge": 5}
    first = deserialize_message(sink.received["/gauge"][0][1], soilcomp_msg.EarthPressureScan)
    assert first.stress[0] == 5000.0


def test_topic_selection_plays_only_those_topics(node, collector, bag):
    result, sink = play(node, collector, bag, fast=True, topics=["/gauge"])
    assert result.counts == {"/gauge": 10}
    assert sink.counts() == {"/imu": 0, "/gauge": 10}


def test_loop_count_repeats_the_bag(node, collector, bag):
    result, sink = play(node, collector, bag, fast=True, loops=3)
    assert result.counts == sink.counts() == {"/imu": 300, "/gauge": 30}
    stresses = [deserialize_message(d, soilcomp_msg.EarthPressureScan).stress[0]
                for _, d in sink.received["/gauge"]]
    assert stresses == [1000.0 * i for i in range(10)] * 3


def test_sqlite3_bags_play_too(node, collector, tmp_path):
    bag = tmp_path / "sqlite"
    write_bag(bag, duration_s=1.0, streams=STREAMS, storage=StoragePlugin.SQLITE3)
    assert list(bag.glob("*.db3"))
    result, sink = play(node, collector, bag, fast=True)
    assert result.counts == sink.counts() == {"/imu": 100, "/gauge": 10}


def test_command_prints_counts_and_shows_progress(tmp_path, capsys):
    bag = tmp_path / "cli"
    write_bag(bag, duration_s=1.0, streams=STREAMS)
    assert player_module.main([str(bag), "--fast", "--progress", "--loop", "2"]) == 0
    out, err = capsys.readouterr()
    assert "/gauge\t20" in out and "/imu\t200" in out and "total\t220" in out
    assert "220/220" in err, "tqdm progress bar on stderr"


def test_bad_options_are_refused():
    with pytest.raises(ValueError, match="rate"):
        PlayOptions(rate=0)
    with pytest.raises(ValueError, match="start_offset_s"):
        PlayOptions(start_offset_s=-1)


def test_help_lists_the_options(capsys):
    with pytest.raises(SystemExit) as stop:
        player_module.main(["--help"])
    assert stop.value.code == 0
    text = capsys.readouterr().out
    for option in ("--rate", "--start-offset", "--topics", "--loop", "--fast",
                   "--wait-for-subscribers", "--no-clock", "--max-gap", "exit codes"):
        assert option in text
