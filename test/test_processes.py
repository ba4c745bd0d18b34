"""Child processes: no module of the working directory, DDS discovery on this host by default."""
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from soilcomp_ros.graph import (
    DISCOVERY_VARIABLE,
    child_environment,
    executable_path,
    load_graph,
    set_discovery,
    start_process,
)

HOSTILE = ("ruamel", "yaml", "numpy", "soilcomp_ros")
"""Packages a working directory could shadow: each writes a marker when imported."""


def test_a_child_s_module_path_holds_no_working_directory():
    env = child_environment({"PYTHONPATH": ":/opt/ros/lib::relative/dir:/usr/lib/x:",
                             "HOME": "/root"})
    assert env["PYTHONPATH"] == "/opt/ros/lib:/usr/lib/x"
    assert env["PYTHONSAFEPATH"] == "1" and env["HOME"] == "/root"
    assert "PYTHONPATH" not in child_environment({"HOME": "/root"})


def test_discovery_stays_on_this_host_unless_opened(monkeypatch):
    monkeypatch.delenv(DISCOVERY_VARIABLE, raising=False)
    assert set_discovery(None) == "LOCALHOST"
    monkeypatch.setenv(DISCOVERY_VARIABLE, "SUBNET")     # the user's choice is kept
    assert set_discovery(None) == "SUBNET"
    assert set_discovery("localhost") == "LOCALHOST"
    assert set_discovery("subnet") == "SUBNET"
    child = start_process(["/usr/bin/env"], stdout=subprocess.PIPE, text=True)
    assert f"{DISCOVERY_VARIABLE}=SUBNET" in child.communicate(timeout=10)[0].splitlines()


def hostile_folder(path: Path) -> Path:
    """Return a working directory whose packages shadow real ones and leave a marker."""
    for name in HOSTILE:
        (path / name).mkdir(parents=True)
        (path / name / "__init__.py").write_text(
            f"open({str(path / (name + '.imported'))!r}, 'w').close()\n")
    return path


def careless_environment() -> dict:
    """Return this environment with empty PYTHONPATH entries (``PYTHONPATH=$PYTHONPATH:x``)."""
    env = dict(os.environ)
    env["PYTHONPATH"] = f":{env.get('PYTHONPATH', '')}:"
    env.pop(DISCOVERY_VARIABLE, None)
    return env


def children(pid: int) -> list[int]:
    """Return the pids of a process's children (Linux /proc)."""
    text = Path(f"/proc/{pid}/task/{pid}/children").read_text()
    return [int(p) for p in text.split()]


def environ(pid: int) -> dict:
    """Return a process's environment (Linux /proc)."""
    items = Path(f"/proc/{pid}/environ").read_bytes().split(b"\0")
    return dict(item.decode().split("=", 1) for item in items if b"=" in item)


STOP_WATCHER = """
import os, signal, threading, time
from soilcomp_ros.graph import call_on_stop_signal

def library_thread():                 # started before the watcher, as numpy's BLAS threads are
    started.wait()
    signal.pthread_kill(threading.get_ident(), signal.SIG{name})
    time.sleep(30)

started = threading.Event()
threading.Thread(target=library_thread, daemon=True).start()
call_on_stop_signal(lambda signum: os._exit(100 + signum))
started.set()
time.sleep(30)                        # the main thread deep in a call that never looks up
"""


@pytest.mark.parametrize("name", ["INT", "TERM"])
def test_a_stop_signal_taken_by_any_thread_reaches_the_watcher(name):
    child = subprocess.run([sys.executable, "-c", STOP_WATCHER.format(name=name)],
                           capture_output=True, text=True, timeout=20)
    assert child.returncode == 100 + getattr(signal, f"SIG{name}"), child.stderr


@pytest.mark.slow
def test_replay_imports_no_module_of_its_working_directory(tmp_path):
    from test.bag.corpus import write_bag

    bag = write_bag(tmp_path / "short")
    cwd = hostile_folder(tmp_path / "cwd")
    result = subprocess.run([str(executable_path("soilcomp")), "replay", str(bag), "--fast",
                             "-o", "out", "--no-progress"], cwd=cwd, env=careless_environment(),
                            capture_output=True, text=True, timeout=600)
    assert result.returncode == 0, result.stderr
    assert sorted(p.name for p in cwd.glob("*.imported")) == []
    assert (cwd / "out" / "short" / "report.html").is_file()


@pytest.mark.slow
def test_monitor_s_nodes_import_nothing_of_its_working_directory_and_stay_on_this_host(
        ros, tmp_path, monkeypatch):
    from rclpy.node import Node

    cwd = hostile_folder(tmp_path)
    monkeypatch.chdir(cwd)
    monitor = start_process([str(executable_path("soilcomp")), "monitor", "--namespace",
                             "/hostile_cwd"], env=careless_environment())
    observer = Node("hostile_cwd_observer")
    try:
        deadline = time.monotonic() + 120
        while observer.count_publishers("/hostile_cwd/soilcomp/risk") < 1:
            assert monitor.poll() is None and time.monotonic() < deadline
            time.sleep(0.2)
        nodes = children(monitor.pid)
        assert len(nodes) == len(load_graph(["monitor"]))
        for pid in nodes:
            env = environ(pid)
            assert env[DISCOVERY_VARIABLE] == "LOCALHOST"
            assert all(os.path.isabs(p) for p in env["PYTHONPATH"].split(os.pathsep))
    finally:
        observer.destroy_node()
        monitor.send_signal(signal.SIGINT)
        monitor.wait(timeout=30)
    assert sorted(p.name for p in cwd.glob("*.imported")) == []
