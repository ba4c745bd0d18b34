"""Recorder in another process: no loss at speed, namespaces, SIGKILL; files whole at each flush."""
import inspect
import shutil
import time
from contextlib import closing
from types import SimpleNamespace

import numpy as np
import pytest
from mcap.reader import make_reader
from rclpy.qos import QoSProfile, ReliabilityPolicy
from rclpy.serialization import deserialize_message
from rosbags.highlevel import AnyReader
from rosbags.rosbag2 import Reader
from rosbags.rosbag2.metadata import dump_qos_v9

import soilcomp_ros.msg as soilcomp_msg
from soilcomp_ros.bag.common import (
    RELIABLE_QOS,
    BagError,
    BagReadError,
    message_definition,
    open_bag,
)
from soilcomp_ros.bag.mcap_file import McapFile
from soilcomp_ros.bag.player import Player, PlayOptions
from soilcomp_ros.bag.recorder import (
    ROOT_KEY,
    BagWriter,
    FileInfo,
    TopicInfo,
    _MessageWriter,
    _yaml,
    channel_metadata,
    reindex,
    salvage_mcap,
    write_metadata,
)

from .bags import START_NS, STORE, write_bag
from .conftest import stop_recorder
from .recordings import check_recording, publish_gauges

NS = 1_000_000_000
GAUGE = "soilcomp_ros/msg/EarthPressureScan"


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
    recording = check_recording(out)     # zstd chunks, read by rosbags and by mcap
    assert recording.compressions == {"zstd"} and len(recording.metadata["files"]) == 1
    # not paced by the stamps (5 s of them): how fast it is, bench/bench_replay.py measures
    assert result.wall_s < 5.0


def gauge_stresses(bag):
    with AnyReader([bag]) as reader:
        return [deserialize_message(bytes(raw), soilcomp_msg.EarthPressureScan).stress[0]
                for _, _, raw in reader.messages()]


def test_killed_recorder_in_a_fast_run_loses_at_most_a_second(node, recorder, tmp_path):
    # stamps 8 times faster than the wall clock, as a fast replay's outputs: the recorder
    # flushes by their log time (the stamps) as well as by wall time
    out = tmp_path / "killed"
    proc = recorder(out, "--topics", "/kill/gauge", "--log-time", "header")
    sent = publish_gauges(node, "/kill/gauge", seconds=2.5, rate_hz=100.0, speed=8.0)
    proc.kill()
    killed_at = time.monotonic()
    proc.wait(timeout=10)
    with closing(open_bag(out)) as reader:   # as it is: every file, metadata.yaml, CRC checked
        stresses = [reader.deserialize(raw, c.msgtype).stress[0]
                    for c, _, raw in reader.messages()]
    kept = len(stresses)
    assert kept > 0 and stresses == [float(i) for i in range(kept)]
    recording = check_recording(out)     # rosbags and mcap read it as it is too
    assert [stamp for _, stamp in sent[:kept]] == [t for _, t, _ in recording.messages]
    lost_s = (sent[-1][1] - sent[kept - 1][1]) / NS
    lost_wall_s = killed_at - sent[kept][0] if kept < len(sent) else 0.0
    print(f"SIGKILL lost {len(sent) - kept} of {len(sent)} messages: {lost_s:.2f} s of their "
          f"stamps, published in the last {lost_wall_s:.2f} s")
    assert lost_s <= 1.0 and lost_wall_s <= 1.0
    files = {path: path.read_bytes() for path in out.glob("*.mcap")}
    assert reindex(out) == {"/kill/gauge": kept}
    assert {path: path.read_bytes() for path in out.glob("*.mcap")} == files  # none salvaged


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
    check_recording(out)


def gauge_topic(name="/g"):
    return TopicInfo(name, GAUGE, *message_definition(STORE, GAUGE), [RELIABLE_QOS])


def test_bag_writer_flushes_by_log_time_and_splits_files_by_it(tmp_path):
    bag = tmp_path / "split"
    writer = BagWriter(bag, split_s=1.0, flush_s=0.5)
    writer.add_topic(gauge_topic("/fast"))
    writer.add_topic(gauge_topic("/slow"))
    data, written = gauge_data(), []
    for i in range(30):                                  # 3 s at 10 Hz, one /slow each second
        for topic in ("/fast", "/slow") if i % 10 == 5 else ("/fast",):
            writer.write(topic, START_NS + i * NS // 10, data)
            written.append((topic, START_NS + i * NS // 10))
            with Reader(bag) as reader:                  # on disk: complete, metadata current
                readable = [(c.topic, t) for c, t, _ in reader.messages()]
                assert reader.message_count == len(readable)
            assert readable == sorted(written[:len(readable)], key=lambda m: m[1])
            for name in ("/fast", "/slow"):              # unflushed: < 0.5 s of a topic's time
                times = [t for n, t in written if n == name]
                waiting = [t for n, t in written[len(readable):] if n == name]
                assert not waiting or times[-1] - waiting[0] < NS // 2
    assert writer.counts == {"/fast": 30, "/slow": 3}
    writer.close()
    recording = check_recording(bag)
    assert recording.compressions == {"zstd"}
    assert [(f["path"], f["message_count"]) for f in recording.metadata["files"]] == [
        ("split_0.mcap", 11), ("split_1.mcap", 11), ("split_2.mcap", 11)]   # 1 s of log time
    (bag / "metadata.yaml").unlink()
    assert reindex(bag) == {"/fast": 30, "/slow": 3}
    assert check_recording(bag).metadata["files"] == recording.metadata["files"]
    with pytest.raises(BagError, match="exists"):
        BagWriter(bag)


def test_an_mcap_file_is_whole_after_each_flush_and_between(tmp_path):
    # the file on disk, taken at any moment but within a flush's one write, is a complete
    # MCAP file of the flushed messages: what a recorder killed then leaves
    path, copy = tmp_path / "f.mcap", tmp_path / "copy.mcap"
    mcap = McapFile(path, metadata={"rosbag2": {"ROS_DISTRO": "jazzy"}})
    info = gauge_topic()
    channel = mcap.add_channel("/g", "cdr", mcap.add_schema(GAUGE, "ros2msg",
                                                            info.msgdef.encode()),
                               channel_metadata(info))
    flushed, states = 0, []
    for i in range(12):
        mcap.add_message(channel, START_NS + (11 - i) * NS, gauge_data(), 0)   # out of order
        if i % 4 == 3:
            states.append(path.read_bytes())
            mcap.flush()
            flushed = i + 1
        shutil.copy(path, copy)
        with AnyReader([copy]) as reader:
            assert reader.message_count == flushed == sum(1 for _ in reader.messages())
        with open(copy, "rb") as stream:
            assert sum(1 for _ in make_reader(stream).iter_messages()) == flushed
    mcap.close()
    # killed within the last flush's write: the start of that write over the summary before
    whole, before = path.read_bytes(), states[-1]
    with open(path, "rb") as stream:
        chunk_at = max(c.chunk_start_offset for c in make_reader(stream).get_summary()
                       .chunk_indexes)
    for cut in (chunk_at + 10, len(whole) - 10):
        copy.write_bytes(whole[:cut] + before[cut:])
        with pytest.raises(BagReadError, match="--reindex"):
            open_bag(copy)
        assert salvage_mcap(copy) == (8 if cut < len(whole) - 100 else 12)
        with AnyReader([copy]) as reader:
            assert reader.message_count == (8 if cut < len(whole) - 100 else 12)


def _fill_the_disk(bag, results) -> None:
    """Write a bag while a file-size limit (RLIMIT_FSIZE) plays a full disk; report to results.

    Run in a process of its own: the limit is the process's.
    """
    try:
        results.put(_fill_the_disk_report(bag))
    except Exception as err:  # noqa: BLE001  (the parent asserts on it)
        results.put({"crash": repr(err)})


def _fill_the_disk_report(bag) -> dict:
    import resource
    import signal

    signal.signal(signal.SIGXFSZ, signal.SIG_IGN)      # the write fails instead (EFBIG)
    _, hard = resource.getrlimit(resource.RLIMIT_FSIZE)
    writer = BagWriter(bag, flush_s=None)
    writer.add_topic(gauge_topic())

    def write(first, n):
        for i in range(first, first + n):
            writer.write("/g", START_NS + i * NS // 10, gauge_data(START_NS + i * NS // 10))

    def on_disk():
        with closing(open_bag(bag)) as reader:          # CRCs, metadata.yaml and all
            return sum(1 for _ in reader.messages())

    write(0, 20)
    report = {"first": writer.flush()}
    resource.setrlimit(resource.RLIMIT_FSIZE, ((bag / "full_0.mcap").stat().st_size + 200,
                                               hard))
    write(20, 20)
    report.update(full=writer.flush(), again=writer.flush(), error=str(writer.write_error),
                  on_disk_when_full=on_disk())
    resource.setrlimit(resource.RLIMIT_FSIZE, (hard, hard))          # room again
    report.update(freed=writer.flush(), on_disk_when_freed=on_disk())
    resource.setrlimit(resource.RLIMIT_FSIZE, ((bag / "full_0.mcap").stat().st_size + 200,
                                               hard))
    write(40, 5)
    try:
        writer.close()
    except BagError as err:
        report["close"] = str(err)
    report["on_disk_at_close"] = on_disk()
    return report


def test_a_full_disk_keeps_the_bag_whole_and_the_messages_until_there_is_room(tmp_path):
    import multiprocessing

    context = multiprocessing.get_context("fork")
    results = context.Queue()
    child = context.Process(target=_fill_the_disk, args=(tmp_path / "full", results))
    child.start()
    report = results.get(timeout=60)
    child.join(timeout=10)
    assert "crash" not in report, report
    assert report["first"] and not report["full"] and not report["again"]
    assert "File too large" in report["error"]
    assert report["on_disk_when_full"] == 20      # whole, as after the last flush that worked
    assert report["freed"] and report["on_disk_when_freed"] == 40   # none lost meanwhile
    assert "its last 5 message(s) are not in the bag" in report["close"]
    assert report["on_disk_at_close"] == 40
    assert check_recording(tmp_path / "full").metadata["message_count"] == 40


def test_reindex_salvages_a_broken_file_in_chunks_and_leaves_a_whole_one_alone(tmp_path):
    from soilcomp_ros.bag.mcap_file import CHUNK_BYTES

    bag = tmp_path / "cut"
    writer = BagWriter(bag, flush_s=None)
    writer.add_topic(gauge_topic())
    big = gauge_data(n=4000)                        # about 130 kB a message
    count = 3 * CHUNK_BYTES // len(big) + 1
    for i in range(count):
        writer.write("/g", START_NS + i * NS // 10, big)
    writer.close()
    path = bag / "cut_0.mcap"
    path.write_bytes(path.read_bytes()[:-30])        # the footer cut off
    assert reindex(bag) == {"/g": count}
    with open(path, "rb") as stream:
        chunks = make_reader(stream).get_summary().chunk_indexes
    assert len(chunks) >= 3 and max(c.uncompressed_size for c in chunks) < 2 * CHUNK_BYTES
    # a whole bag that the installed definitions refuse is not rewritten
    other = tmp_path / "other"
    writer = BagWriter(other)
    info = gauge_topic()
    own, rule, dependencies = info.msgdef.partition("\n" + "=" * 80)
    writer.add_topic(TopicInfo("/g", GAUGE, f"{own}\nfloat64 extra{rule}{dependencies}",
                               info.rihs01, [RELIABLE_QOS]))
    writer.write("/g", START_NS, gauge_data())
    writer.close()
    before = (other / "other_0.mcap").read_bytes()
    with pytest.raises(BagReadError, match="differs"):
        reindex(other)
    assert (other / "other_0.mcap").read_bytes() == before


def gauge_data(stamp_ns=0, n=1):
    return bytes(STORE.serialize_cdr(STORE.types[GAUGE](
        header=STORE.types["std_msgs/msg/Header"](
            stamp=STORE.types["builtin_interfaces/msg/Time"](sec=stamp_ns // NS,
                                                             nanosec=stamp_ns % NS),
            frame_id=""),
        gauge_ids=["g"] * n, depths=np.full(n, 0.2), lateral_offsets=np.zeros(n),
        stress=np.ones(n), frequency=np.zeros(n), temperature=np.zeros(n)), GAUGE))


def test_message_writer_takes_the_message_and_its_info(tmp_path):
    writer = BagWriter(tmp_path / "callback")
    writer.add_topic(gauge_topic())
    clock = SimpleNamespace(now=lambda: SimpleNamespace(nanoseconds=START_NS))
    callback = _MessageWriter("/g", clock, writer)
    with pytest.raises(TypeError):  # so rclpy hands it the message info too
        inspect.signature(callback).bind(object())
    inspect.signature(callback).bind(object(), object())
    callback(gauge_data(START_NS - 9), {"source_timestamp": START_NS - 5})
    writer.close()
    assert publish_and_log_times(tmp_path / "callback") == [(START_NS - 5, START_NS)]


def test_messages_logged_by_a_clock_that_does_not_run_wait_for_its_first_time(tmp_path):
    writer = BagWriter(tmp_path / "early")
    writer.add_topic(gauge_topic())
    now = [0]
    clock = SimpleNamespace(now=lambda: SimpleNamespace(nanoseconds=now[0]))
    receive = _MessageWriter("/g", clock, writer)
    header = _MessageWriter("/g", clock, writer, stamped=True)
    receive(gauge_data(START_NS - 3), {"source_timestamp": 5})   # sim time not running yet
    header(gauge_data(START_NS - 2), {"source_timestamp": 6})    # its stamp: no wait
    header(gauge_data(0), {"source_timestamp": 7})               # stamp 0: the clock's time
    assert writer.counts == {"/g": 1}
    assert receive.write_waiting() == 1 and header.write_waiting() == 1
    now[0] = START_NS
    receive(gauge_data(), {"source_timestamp": 8})
    assert header.write_waiting() == 0                    # at the end: with the clock's time
    writer.close()
    assert publish_and_log_times(tmp_path / "early") == [
        (6, START_NS - 2), (5, START_NS), (8, START_NS), (7, START_NS)]
    assert check_recording(tmp_path / "early").metadata["starting_time"] == {
        "nanoseconds_since_epoch": START_NS - 2}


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
