"""Fixtures shared by the whole suite, and its tiers.

Tests that need ROS (rclpy, DDS, node processes) are marked ``slow``: ``scripts/test.sh -m
"not slow"`` runs the ROS-free tier (physics, protocols, pipeline, offline analysis) alone.
"""
import os
from pathlib import Path

import pytest

# a child process (node, recorder, replay) that crashes in C prints its Python stack
os.environ.setdefault("PYTHONFAULTHANDLER", "1")
HERE = Path(__file__).resolve().parent
SLOW_PLACES = ("nodes", "bag/test_replay.py", "test_package.py")
"""Folders and modules whose tests start node processes or a graph, with or without ``ros``."""


def pytest_collection_modifyitems(config, items):
    """Mark every test that needs ROS, or lives in a SLOW_PLACES, ``slow``.

    Under pytest-xdist (``-n N --dist loadgroup``, as scripts/test.sh runs) the ``slow`` tests
    are one group, run one after the other by one worker, as they would be alone: graphs of
    node processes do not share the machine with each other, while the other workers take
    the ROS-free tests.
    """
    slow = [HERE / place for place in SLOW_PLACES]
    grouped = config.pluginmanager.hasplugin("xdist")
    for item in items:
        path = Path(str(item.path))
        if "ros" in item.fixturenames or any(path == p or p in path.parents for p in slow):
            item.add_marker(pytest.mark.slow)
            if grouped:
                item.add_marker(pytest.mark.xdist_group("ros"))


def _domain_of_this_worker() -> None:
    """Give each pytest-xdist worker a DDS domain of its own (ROS_DOMAIN_ID + its index).

    A ROS-free test may still start a process that speaks DDS (the player refusing a bag):
    in a domain of its own it cannot reach the graph another worker runs.
    """
    worker = os.environ.get("PYTEST_XDIST_WORKER", "")      # "gw0", "gw1"... under -n
    if worker.startswith("gw") and worker[2:].isdigit():
        base = int(os.environ.get("ROS_DOMAIN_ID", "0") or 0)
        index = int(worker[2:])
        os.environ["ROS_DOMAIN_ID"] = str(base + index if base + index <= 101 else base - index)


_domain_of_this_worker()


@pytest.fixture(scope="session")
def ros():
    """Initialise rclpy once for the test process (tests of several folders share it)."""
    import rclpy

    from soilcomp_ros.bag.player import FAST_ACKS

    # the suite plays bags with acknowledged batches in this process, as `soilcomp play
    # --fast` does in its own: with the same Fast DDS profile (see the file)
    os.environ.setdefault("FASTRTPS_DEFAULT_PROFILES_FILE", str(FAST_ACKS))
    rclpy.init()
    yield
    rclpy.try_shutdown()
