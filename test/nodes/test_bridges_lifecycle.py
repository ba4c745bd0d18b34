"""Bringing the bridges up: lifecycle services, `soilcomp monitor --bridges`, the launch file."""

import ast
import os
import signal
import subprocess
import sys
import threading
import time
import types
import uuid
from pathlib import Path

import pytest
from lifecycle_msgs.msg import Transition
from rclpy.executors import SingleThreadedExecutor
from rclpy.parameter import Parameter

from soilcomp_ros.graph import DISCOVERY_VARIABLE, load_graph, start_process
from soilcomp_ros.nodes.gauge_bridge import GaugeBridge
from soilcomp_ros.nodes.hitch_bridge import HitchBridge
from soilcomp_ros.nodes.lifecycle import bring_up

ROOT = Path(__file__).resolve().parents[2]


def harness_success():
    from rclpy.lifecycle import TransitionCallbackReturn

    return TransitionCallbackReturn.SUCCESS


@pytest.fixture
def spinning(ros):
    """Run nodes in an executor thread: ``spinning(node)`` adds one; all destroyed after."""
    executor = SingleThreadedExecutor()
    nodes = []
    thread = threading.Thread(target=executor.spin, daemon=True)
    thread.start()

    def add(node):
        nodes.append(node)
        executor.add_node(node)
        return node

    yield add
    executor.shutdown()
    thread.join(5)
    for node in nodes:
        node.destroy_node()


def test_bring_up_configures_and_activates_through_the_services(spinning):
    namespace = f"/up_{uuid.uuid4().hex[:8]}"
    ns = ["--ros-args", "-r", f"__ns:={namespace}"]
    hitch = spinning(HitchBridge(cli_args=ns, parameter_overrides=[
        Parameter("can_interface", value="virtual"),
        Parameter("can_channel", value=f"up-{uuid.uuid4().hex}")]))
    gauge = spinning(GaugeBridge(cli_args=ns))  # no host: refuses to configure
    failed = bring_up(["hitch_bridge", "gauge_bridge"], namespace, timeout_s=20.0)
    assert "hitch_bridge" not in failed
    assert hitch.state == "active"
    assert failed["gauge_bridge"] == "configure failed (the node's log says why)"
    assert gauge.state == "unconfigured"
    assert bring_up(["no_such_bridge"], namespace, timeout_s=2.0) == {"no_such_bridge": (
        f"no {namespace}/no_such_bridge/get_state service within 2 s (did the node start?)")}
    assert bring_up(["hitch_bridge"], namespace, timeout_s=20.0) == {}  # active: left as it is
    assert hitch.trigger_deactivate() == harness_success()
    assert bring_up(["hitch_bridge"], namespace, timeout_s=20.0) == {}  # inactive: activated
    assert hitch.state == "active"


def test_soilcomp_monitor_reports_the_bridges_that_do_not_come_up(ros, tmp_path):
    """The packaged defaults name no device this machine has: every bridge is reported."""
    soilcomp = ROOT / "install" / "soilcomp_ros" / "lib" / "soilcomp_ros" / "soilcomp"
    namespace = f"/monitor_{uuid.uuid4().hex[:8]}"
    log = tmp_path / "monitor.txt"
    with log.open("w") as out:
        process = start_process([str(soilcomp), "monitor", "--bridges", "--namespace",
                                 namespace], stdout=out, stderr=subprocess.STDOUT,
                                env={**os.environ, "PYTHONUNBUFFERED": "1"})
        try:
            deadline = time.monotonic() + 120
            while log.read_text().count("is not up") < 4 and process.poll() is None:
                assert time.monotonic() < deadline, log.read_text()
                time.sleep(0.5)
        finally:
            process.send_signal(signal.SIGINT)
            process.wait(60)
    text = log.read_text()
    for name in ("vbox_bridge", "tpms_bridge", "hitch_bridge"):
        assert f"soilcomp monitor: bridge {name} is not up: configure failed" in text, text
        assert f"[{namespace[1:]}.{name}]: cannot open can:socketcan:can0:" in text
    assert "bridge gauge_bridge is not up: configure failed" in text
    assert f"[{namespace[1:]}.gauge_bridge]: configure refused: parameter host is empty" in text


class Recorder:
    """Stands for a launch / launch_ros class (neither has wheels): notes its arguments."""

    def __init__(self, *args, **kwargs):
        self.args, self.kwargs = args, kwargs


def launch_modules():
    """Modules named like launch's and launch_ros's whose classes are Recorders."""
    modules = {}
    for name, members in {
        "launch": ["LaunchDescription"],
        "launch.actions": ["DeclareLaunchArgument", "EmitEvent", "LogInfo", "OpaqueFunction",
                           "RegisterEventHandler", "SetEnvironmentVariable"],
        "launch.events": [], "launch.substitutions": ["LaunchConfiguration"],
        "launch_ros": [], "launch_ros.actions": ["LifecycleNode", "Node"],
        "launch_ros.event_handlers": ["OnStateTransition"],
        "launch_ros.events": [], "launch_ros.events.lifecycle": ["ChangeState"],
    }.items():
        module = types.ModuleType(name)
        for member in members:
            setattr(module, member, type(member, (Recorder,), {}))
        modules[name] = module
    modules["launch.events"].matches_action = lambda action: ("matches", action)
    return modules


class Context:
    def __init__(self, **arguments):
        self.arguments = arguments


def test_launch_file_starts_the_bridges_as_lifecycle_nodes_configured_then_activated(
        monkeypatch):
    try:
        import launch_ros  # noqa: F401
        pytest.skip("launch_ros is installed: the stand-ins would hide the real API")
    except ImportError:
        pass
    for name, module in launch_modules().items():
        monkeypatch.setitem(sys.modules, name, module)
    source = (ROOT / "launch" / "monitor.launch.py").read_text()
    ast.parse(source)
    space = {}
    exec(compile(source, "monitor.launch.py", "exec"), space)  # noqa: S102 - our own file
    description = space["generate_launch_description"]()
    arguments = {a.args[0]: a.kwargs["default_value"] for a in description.args[0]
                 if type(a).__name__ == "DeclareLaunchArgument"}
    assert arguments == {"bridges": "false", "use_sim_time": "false", "namespace": "",
                         "one_process": "false", "foxglove": "false", "discovery": ""}
    monkeypatch.setattr(sys.modules["launch.substitutions"].LaunchConfiguration, "perform",
                        lambda self, context: context.arguments[self.args[0]], raising=False)
    monkeypatch.delenv(DISCOVERY_VARIABLE, raising=False)
    actions = space["_nodes"](Context(bridges="true", use_sim_time="false", namespace="/t1",
                                      one_process="false", foxglove="false", discovery=""))
    # DDS discovery on this host unless discovery:=subnet, as soilcomp monitor has it
    assert actions[0].args == (DISCOVERY_VARIABLE, "LOCALHOST")
    opened = space["_nodes"](Context(bridges="false", use_sim_time="false", namespace="",
                                     one_process="false", foxglove="true", discovery="subnet"))
    assert opened[0].args == (DISCOVERY_VARIABLE, "SUBNET")
    assert type(opened[0]).__name__ == "SetEnvironmentVariable"
    assert [a.kwargs["executable"] for a in opened[1:]] == [
        s.executable for s in load_graph(["monitor", "foxglove"])]
    nodes = [a for a in actions if type(a).__name__ in ("Node", "LifecycleNode")]
    lifecycle = {a.kwargs["name"]: a for a in nodes if type(a).__name__ == "LifecycleNode"}
    assert set(lifecycle) == {s.name for s in load_graph(["bridges"])}
    assert {a.kwargs["name"] for a in nodes if type(a).__name__ == "Node"} == {
        s.name for s in load_graph(["monitor"])}
    assert all(a.kwargs["namespace"] == "/t1" for a in nodes)
    for name, node in lifecycle.items():
        configure = [a.kwargs["event"] for a in actions if type(a).__name__ == "EmitEvent"
                     and a.kwargs["event"].kwargs["lifecycle_node_matcher"] == ("matches", node)]
        assert [e.kwargs["transition_id"] for e in configure] == [
            Transition.TRANSITION_CONFIGURE]
        handlers = [a.args[0] for a in actions if type(a).__name__ == "RegisterEventHandler"
                    and a.args[0].kwargs["target_lifecycle_node"] is node]
        on_inactive = next(h for h in handlers if h.kwargs["goal_state"] == "inactive")
        assert on_inactive.kwargs["start_state"] == "configuring"
        (activate,) = on_inactive.kwargs["entities"]
        assert activate.kwargs["event"].kwargs["transition_id"] == Transition.TRANSITION_ACTIVATE
        assert any(h.kwargs["goal_state"] == "unconfigured" for h in handlers), name
    without = space["_nodes"](Context(bridges="false", use_sim_time="true", namespace="",
                                      one_process="true", foxglove="false",
                                      discovery="localhost"))
    assert not any(type(a).__name__ == "LifecycleNode" for a in without)
