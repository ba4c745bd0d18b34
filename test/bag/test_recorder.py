"""Recorder in another process: zero loss at speed, namespaces, SIGKILL, repair."""
import inspect
import time
from types import SimpleNamespace

import numpy as np
import pytest
from mcap.reader import make_reader
from rclpy.qos import HistoryPolicy, QoSProfile, ReliabilityPolicy
from rclpy.serialization import deserialize_message
from rosbags.highlevel import AnyReader
from rosbags.rosbag2.metadata import dump_qos_v9

import soilcomp_ros.msg as soilcomp_msg
from soilcomp_ros.bag.common import RELIABLE_QOS, BagError, message_definition
from soilcomp_ros.bag.player import Player, PlayOptions
from soilcomp_ros.bag.recorder import (
    ROOT_KEY,
    BagWriter,
    FileInfo,
    TopicInfo,
    _MessageWriter,
    _yaml,
    reindex,
    write_metadata,
)

from .bags import START_NS, STORE, write_bag
from .conftest import stop_recorder

NS = 1_000_000_000


def read_counts(bag):
    with AnyReader([bag]) as reader:
        counts = {}
        for conn, _, _ in reader.messages():
            counts[conn.topic] = counts.get(conn.topic, 0) + 1
    return counts


def publish_and_log_times(bag):
    """Return (publish time, log time) (ns) of each message of the bag's MCAP files."""
    times = []
    for path in sorted(bag.glob("*.mcap")):
        with open(path, "rb") as stream:
            times += [(m.publish_time, m.log_time)
                      for _, _, m in make_reader(stream).iter_messages(log_time_order=False)]
    return times


def test_thousands_of_messages_as_fast_as_possible_lose_none(node, recorder, tmp_path):
    source = tmp_path / "many"
    streams = {"/imu": ("sensor_msgs/msg/Imu", 800.0),
               "/gauge": ("soilcomp_ros/msg/EarthPressureScan", 100.0)}
    written = write_bag(source, duration_s=5.0, streams=streams)
    out = tmp_path / "recorded"
    proc = recorder(out, "--topics", *streams)
    with Player(node, source, PlayOptions(fast=True, wait_for_subscribers=1)) as player:
        result = player.play()
    code, counts, err = stop_recorder(proc)
    print(f"as fast as possible: {result.total} messages in {result.wall_s:.3f} s, "
          f"{result.total / result.wall_s:.0f} msg/s, "
          f"{5.0 / result.wall_s:.0f} times real time")
    assert code == 0, err
    assert written == result.counts == counts == read_counts(out) == {"/imu": 4000,
                                                                     "/gauge": 500}
    # not paced by the stamps (5 s of them): how fast it is, bench/bench_replay.py measures
    assert result.wall_s < 5.0


def publish_gauges(node, topic, seconds, rate_hz):
    """Publish EarthPressureScan (stress = index) at ``rate_hz``; return the publish times (s)."""
    pub = node.create_publisher(soilcomp_msg.EarthPressureScan, topic, QoSProfile(
        depth=1000, reliability=ReliabilityPolicy.RELIABLE, history=HistoryPolicy.KEEP_LAST))
    end = time.monotonic() + 20
    while pub.get_subscription_count() < 1 and time.monotonic() < end:
        time.sleep(0.02)
    time.sleep(0.5)
    times = []
    start = time.monotonic()
    for i in range(round(seconds * rate_hz)):
        delay = start + i / rate_hz - time.monotonic()
        if delay > 0:
            time.sleep(delay)
        pub.publish(soilcomp_msg.EarthPressureScan(gauge_ids=["g"], stress=[float(i)]))
        times.append(time.monotonic())
    node.destroy_publisher(pub)
    return times


def gauge_stresses(bag):
    with AnyReader([bag]) as reader:
        return [deserialize_message(bytes(raw), soilcomp_msg.EarthPressureScan).stress[0]
                for _, _, raw in reader.messages()]


def test_killed_recorder_loses_at_most_the_last_second(node, recorder, tmp_path):
    out = tmp_path / "killed"
    proc = recorder(out, "--topics", "/kill/gauge")
    times = publish_gauges(node, "/kill/gauge", seconds=3.5, rate_hz=50.0)
    proc.kill()
    killed_at = time.monotonic()
    proc.wait(timeout=10)
    stresses = gauge_stresses(out)  # no repair needed: metadata.yaml lists the closed files
    kept = len(stresses)
    assert stresses == [float(i) for i in range(kept)]
    lost_s = killed_at - times[kept] if kept < len(times) else 0.0
    print(f"SIGKILL lost {len(times) - kept} of {len(times)} messages, the last {lost_s:.2f} s")
    assert lost_s <= 1.3, "at most the last second (plus scheduling slack) may be lost"
    assert kept > 0
    counts = reindex(out)  # salvages the file being written, rebuilds metadata.yaml
    assert counts["/kill/gauge"] >= kept
    assert gauge_stresses(out)[:kept] == stresses


def test_namespace_selects_the_topics_under_it(node, recorder, tmp_path):
    out = tmp_path / "namespace"
    proc = recorder(out, "--namespace", "/soil")
    qos = QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE)
    inside = node.create_publisher(soilcomp_msg.EarthPressureScan, "/soil/gauge", qos)
    outside = node.create_publisher(soilcomp_msg.EarthPressureScan, "/other/gauge", qos)
    end = time.monotonic() + 20
    while inside.get_subscription_count() < 1 and time.monotonic() < end:
        time.sleep(0.02)
    time.sleep(0.5)
    for i in range(5):
        inside.publish(soilcomp_msg.EarthPressureScan(stress=[float(i)]))
        outside.publish(soilcomp_msg.EarthPressureScan(stress=[float(i)]))
    inside.wait_for_all_acked()
    code, counts, err = stop_recorder(proc)
    node.destroy_publisher(inside)
    node.destroy_publisher(outside)
    assert code == 0, err
    assert counts == {"/soil/gauge": 5} == read_counts(out)
    # publish time: the publisher's source timestamp, before the arrival (log) time
    assert all(0 < publish < log for publish, log in publish_and_log_times(out))


def test_bag_writer_splits_files_and_keeps_metadata_current(tmp_path):
    msgtype = "soilcomp_ros/msg/EarthPressureScan"
    msgdef, rihs01 = message_definition(STORE, msgtype)
    writer = BagWriter(tmp_path / "split")
    writer.add_topic(TopicInfo("/g", msgtype, msgdef, rihs01, []))
    data = bytes(STORE.serialize_cdr(STORE.types[msgtype](
        header=STORE.types["std_msgs/msg/Header"](
            stamp=STORE.types["builtin_interfaces/msg/Time"](sec=0, nanosec=0), frame_id=""),
        gauge_ids=["g"], depths=np.array([0.2]), lateral_offsets=np.zeros(1),
        stress=np.ones(1), frequency=np.zeros(1), temperature=np.zeros(1)), msgtype))
    for second in range(3):
        for i in range(4):
            writer.write("/g", START_NS + second * NS + i, data)
        writer.roll()
        assert read_counts(tmp_path / "split") == {"/g": 4 * (second + 1)}
    writer.write("/g", START_NS + 9 * NS, data)  # in the open file: not yet in metadata.yaml
    assert read_counts(tmp_path / "split") == {"/g": 12}
    assert writer.counts == {"/g": 13}
    writer.close()
    assert sorted(p.name for p in (tmp_path / "split").glob("*.mcap")) == [
        "split_0.mcap", "split_1.mcap", "split_2.mcap", "split_3.mcap"]
    (tmp_path / "split" / "metadata.yaml").unlink()
    assert reindex(tmp_path / "split") == {"/g": 13}
    assert read_counts(tmp_path / "split") == {"/g": 13}
    with pytest.raises(BagError, match="exists"):
        BagWriter(tmp_path / "split")


def gauge_data():
    msgtype = "soilcomp_ros/msg/EarthPressureScan"
    return bytes(STORE.serialize_cdr(STORE.types[msgtype](
        header=STORE.types["std_msgs/msg/Header"](
            stamp=STORE.types["builtin_interfaces/msg/Time"](sec=0, nanosec=0), frame_id=""),
        gauge_ids=["g"], depths=np.array([0.2]), lateral_offsets=np.zeros(1),
        stress=np.ones(1), frequency=np.zeros(1), temperature=np.zeros(1)), msgtype))


def test_message_writer_takes_the_message_and_its_info(tmp_path):
    msgtype = "soilcomp_ros/msg/EarthPressureScan"
    writer = BagWriter(tmp_path / "callback")
    writer.add_topic(TopicInfo("/g", msgtype, *message_definition(STORE, msgtype), []))
    clock = SimpleNamespace(now=lambda: SimpleNamespace(nanoseconds=START_NS))
    callback = _MessageWriter("/g", clock, writer)
    with pytest.raises(TypeError):  # so rclpy hands it the message info too
        inspect.signature(callback).bind(object())
    inspect.signature(callback).bind(object(), object())
    callback(gauge_data(), {"source_timestamp": START_NS - 5})
    writer.close()
    assert publish_and_log_times(tmp_path / "callback") == [(START_NS - 5, START_NS)]


def test_messages_before_the_clock_runs_wait_for_its_first_time(tmp_path):
    msgtype = "soilcomp_ros/msg/EarthPressureScan"
    writer = BagWriter(tmp_path / "early")
    writer.add_topic(TopicInfo("/g", msgtype, *message_definition(STORE, msgtype), []))
    now = [0]
    clock = SimpleNamespace(now=lambda: SimpleNamespace(nanoseconds=now[0]))
    callback = _MessageWriter("/g", clock, writer)
    callback(gauge_data(), {"source_timestamp": 5})      # sim time not running yet
    assert writer.counts == {"/g": 0}
    now[0] = START_NS
    callback(gauge_data(), {"source_timestamp": 7})
    writer.close()
    assert publish_and_log_times(tmp_path / "early") == [(5, START_NS), (7, START_NS)]


def whole_dump(topics, files):
    """metadata.yaml of ``topics`` and ``files`` as one YAML dump of the whole document."""
    start = min((f.start_ns for f in files if f.message_count), default=0)
    end = max((f.end_ns for f in files if f.message_count), default=0)
    totals = {t.name: sum(f.counts.get(t.name, 0) for f in files) for t in topics}
    return _yaml({ROOT_KEY: {
        "version": 9, "storage_identifier": "mcap",
        "relative_file_paths": [f.path for f in files],
        "duration": {"nanoseconds": max(0, end - start)},
        "starting_time": {"nanoseconds_since_epoch": start},
        "message_count": sum(totals.values()),
        "topics_with_message_count": [
            {"topic_metadata": {"name": t.name, "type": t.msgtype, "serialization_format": "cdr",
                                "offered_qos_profiles": dump_qos_v9(t.offered_qos),
                                "type_description_hash": t.rihs01},
             "message_count": totals[t.name]} for t in topics],
        "compression_format": "", "compression_mode": "",
        "files": [{"path": f.path, "starting_time": {"nanoseconds_since_epoch": f.start_ns},
                   "duration": {"nanoseconds": max(0, f.end_ns - f.start_ns)},
                   "message_count": f.message_count} for f in files if f.message_count],
        "custom_data": None, "ros_distro": "jazzy"}})


def test_metadata_is_written_as_one_dump_of_the_whole_document(tmp_path):
    msgtype = "soilcomp_ros/msg/EarthPressureScan"
    msgdef, rihs01 = message_definition(STORE, msgtype)
    names = ["/g", "/a: b", "/'quoted' #x", "/" + "long_name" * 12]  # the last one wraps
    topics = [TopicInfo(name, msgtype, msgdef, rihs01, [RELIABLE_QOS] * (i % 3))
              for i, name in enumerate(names)]
    files = [FileInfo(f"bag: {i} " + "x" * 40 * i + ".mcap") for i in range(4)]
    for i, info in enumerate(files[1:]):  # the first file holds no message
        for j, topic in enumerate(names[:i + 2]):
            info.add(topic, START_NS + i * NS + j)
    for n_topics, n_files in ((0, 0), (1, 1), (2, 3), (4, 4), (4, 4)):  # twice: from the cache
        write_metadata(tmp_path, topics[:n_topics], files[:n_files])
        text = (tmp_path / "metadata.yaml").read_text("utf8")
        assert text == whole_dump(topics[:n_topics], files[:n_files])
