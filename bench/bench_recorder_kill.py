"""What a recorder killed with SIGKILL loses: messages, their span of stamps, of wall time.

A publisher stamps EarthPressureScan messages at ``--rate`` Hz of wall time, ``--speed`` times
faster in header stamps (as a fast replay's outputs run ahead of the wall clock), into
``soilcomp record`` (``--log-time header``, or ``receive`` for real time), kills the recorder
with SIGKILL after ``--seconds`` and reads what is left, as it is, with the project's reader
(every file, metadata.yaml and CRC checked), rosbags, and mcap with mcap-ros2-support.

    python bench/bench_recorder_kill.py [--runs 3] [--speed 8] [--rate 100] [--seconds 3]

It prints per run the messages lost, the span of header stamps lost (s) and how long before the
kill the first lost message was published (s, wall time).
"""
from __future__ import annotations

import argparse
import os
import sys
import tempfile
import time
from contextlib import closing
from pathlib import Path

import rclpy
from rclpy.node import Node

from soilcomp_ros.bag.common import open_bag
from soilcomp_ros.graph import executable_path, start_process

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))   # the tests' paced publisher
from test.bag.recordings import publish_gauges  # noqa: E402

NS = 1_000_000_000
TOPIC = "/bench_kill/gauge_{run}"
"""One topic per run: a killed recorder's subscription outlives it in DDS discovery for a while."""


def run_once(node, out: Path, topic: str, rate_hz: float, speed: float, seconds: float,
             log_time: str):
    """Record, kill, read back; return (published, readable, stamp loss s, wall loss s)."""
    import subprocess

    proc = start_process([str(executable_path("soilcomp")), "record", str(out), "--topics",
                          topic, "--log-time", log_time], stdout=subprocess.PIPE,
                         stderr=subprocess.DEVNULL, text=True)
    assert proc.stdout.readline().startswith("recording to")
    sent = publish_gauges(node, topic, seconds, rate_hz, speed)
    proc.kill()
    killed = time.monotonic()
    proc.wait()
    with closing(open_bag(out)) as reader:
        indices = [int(reader.deserialize(raw, conn.msgtype).stress[0])
                   for conn, _, raw in reader.messages()]
    assert indices == list(range(len(indices))), "the recorder kept the first messages, in order"
    kept = len(indices)
    lost = sent[kept:]
    stamp_loss = (sent[-1][1] - sent[kept - 1][1]) / NS if lost and kept else 0.0
    wall_loss = killed - lost[0][0] if lost else 0.0
    check_other_readers(out, kept)
    return len(sent), kept, stamp_loss, wall_loss


def check_other_readers(bag: Path, kept: int) -> None:
    """Check that rosbags and mcap (mcap-ros2-support decoding) read the killed bag as it is."""
    from mcap.reader import make_reader
    from mcap_ros2.decoder import DecoderFactory
    from rosbags.highlevel import AnyReader

    with AnyReader([bag]) as reader:
        assert sum(1 for _ in reader.messages()) == kept
    decoded = 0
    for path in sorted(bag.glob("*.mcap")):
        with open(path, "rb") as stream:
            reader = make_reader(stream, decoder_factories=[DecoderFactory()])
            decoded += sum(1 for _ in reader.iter_decoded_messages())
    assert decoded == kept, (decoded, kept)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--runs", type=int, default=3)
    parser.add_argument("--rate", type=float, default=100.0, help="messages per wall second")
    parser.add_argument("--speed", type=float, default=8.0,
                        help="header-stamp seconds per wall second")
    parser.add_argument("--seconds", type=float, default=3.0, help="wall time before the kill")
    parser.add_argument("--log-time", choices=("header", "receive"), default="header")
    args = parser.parse_args(argv)
    rclpy.init()
    node = Node("bench_recorder_kill")
    try:
        with tempfile.TemporaryDirectory() as tmp:
            print(f"{args.rate:g} msg/s, stamps {args.speed:g} x wall time, kill after "
                  f"{args.seconds:g} s, log time {args.log_time}")
            for run in range(args.runs):
                sent, kept, stamp_loss, wall_loss = run_once(
                    node, Path(tmp) / f"run{run}", TOPIC.format(run=run), args.rate,
                    args.speed, args.seconds, args.log_time)
                print(f"run {run}: {sent - kept} of {sent} messages lost: {stamp_loss:.2f} s of "
                      f"stamps, published in the last {wall_loss:.2f} s before the kill; "
                      f"{len(list((Path(tmp) / f'run{run}').glob('*.mcap')))} file(s)")
    finally:
        node.destroy_node()
        rclpy.try_shutdown()
    return 0


if __name__ == "__main__":
    os.environ.setdefault("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")
    sys.exit(main())
