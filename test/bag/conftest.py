"""Fixtures of the bag tests: an in-process ROS node, a recorder in another process."""
import signal
import subprocess
import threading
from pathlib import Path

import pytest
from rclpy.executors import SingleThreadedExecutor
from rclpy.node import Node
from rclpy.qos import HistoryPolicy, QoSProfile, ReliabilityPolicy

from soilcomp_ros.graph import executable_path, start_process

ROOT = Path(__file__).resolve().parents[2]


@pytest.fixture(scope="session")
def node(ros):
    node = Node("bag_test")
    yield node
    node.destroy_node()


class Collector:
    """Subscribes (in a spinning thread) to topics and keeps what arrives, with arrival times."""

    def __init__(self, topics_types):
        import time

        self._time = time.monotonic
        self.node = Node("bag_test_collector")
        self.received = {topic: [] for topic in topics_types}
        qos = QoSProfile(history=HistoryPolicy.KEEP_ALL, reliability=ReliabilityPolicy.RELIABLE)
        for topic, cls in topics_types.items():
            self.node.create_subscription(cls, topic, self._callback(topic), qos, raw=True)
        self.executor = SingleThreadedExecutor()
        self.executor.add_node(self.node)
        self.thread = threading.Thread(target=self.executor.spin, daemon=True)
        self.thread.start()

    def _callback(self, topic):
        return lambda data: self.received[topic].append((self._time(), data))

    def counts(self):
        return {topic: len(items) for topic, items in self.received.items()}

    def close(self):
        self.executor.shutdown()
        self.thread.join(timeout=5)
        self.node.destroy_node()


@pytest.fixture
def collector(node):
    made = []

    def make(topics_types):
        made.append(Collector(topics_types))
        return made[-1]

    yield make
    for item in made:
        item.close()


def start_recorder(output, *args):
    """Start the recorder command in a child process; return it once it records."""
    proc = start_process(
        [str(executable_path("soilcomp")), "record", str(output), *args],
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    line = proc.stdout.readline()
    assert line.startswith("recording to"), line + proc.stderr.read()
    return proc


def stop_recorder(proc, sig=signal.SIGINT):
    """Stop the recorder with ``sig``; return its exit code, counts per topic and stderr."""
    proc.send_signal(sig)
    out, err = proc.communicate(timeout=20)
    counts = {}
    for line in out.splitlines():
        topic, count = line.split("\t")[:2]
        counts[topic] = int(count)
    counts.pop("total", None)
    return proc.returncode, counts, err


@pytest.fixture
def recorder():
    procs = []

    def start(output, *args):
        procs.append(start_recorder(output, *args))
        return procs[-1]

    yield start
    for proc in procs:
        if proc.poll() is None:
            proc.kill()
            proc.wait(timeout=10)
