"""The graph description, its launch file and the `soilcomp monitor` command agree."""
import ast
import re
from pathlib import Path

import pytest
import yaml

from soilcomp_ros.graph import GROUPS, load_graph, node_command, overrides_file

ROOT = Path(__file__).resolve().parents[2]


def executables():
    lines = (ROOT / "scripts" / "executables.txt").read_text().splitlines()
    return {line.split()[0] for line in lines if re.match(r"^[a-z]", line)}


def test_every_node_of_every_group_is_an_installed_executable_with_existing_params():
    specs = load_graph(GROUPS, ROOT / "config" / "graph.yaml")
    assert {s.name for s in specs} >= {"dynamics", "stress", "comparator"}
    for spec in specs:
        assert spec.executable in executables(), spec
        assert all(Path(p).is_file() for p in spec.parameters), spec
        command = node_command(spec, use_sim_time=True, namespace="/tractor1")
        assert command[-2:] == ["-p", "use_sim_time:=true"]     # the process's nodes
        assert "__ns:=/tractor1" in command
        # a process of several nodes keeps their names (a __node remap renames them all)
        assert (f"__node:={spec.name}" in command) == bool(spec.name)


def test_node_overrides_are_only_those_the_node_declares(tmp_path):
    specs = load_graph(["monitor_one_process"])
    path = overrides_file(tmp_path / "o.yaml", specs, {"risk_min_depth": 0.4,
                                                       "contact_cell": 0.01})
    sections = yaml.safe_load(path.read_text())
    assert sections["/**/stress"] == {"ros__parameters": {"contact_cell": 0.01}}
    assert sections["/**/comparator"] == {"ros__parameters": {"risk_min_depth": 0.4,
                                                              "contact_cell": 0.01}}
    assert node_command(specs[0], params_files=[path])[-4:-2] == ["--params-file", str(path)]


def test_overrides_outrank_the_node_sections_of_the_packaged_file(tmp_path):
    """A ``-p`` is a ``/**`` section, below monitor.yaml's ``/**/comparator``: a file is not."""
    import rclpy
    from rclpy.context import Context
    from rclpy.node import Node

    spec = next(s for s in load_graph(["monitor"]) if s.name == "comparator")
    path = overrides_file(tmp_path / "o.yaml", [spec], {"risk_classes": "horn_fleige"})
    context = Context()
    rclpy.init(args=node_command(spec, params_files=[path]), context=context)
    try:
        node = Node("comparator", context=context)
        assert node.declare_parameter("risk_classes", "").value == "horn_fleige"
        node.destroy_node()
    finally:
        rclpy.try_shutdown(context=context)


def test_parameter_files_are_ros_parameter_yaml():
    for spec in load_graph(GROUPS, ROOT / "config" / "graph.yaml"):
        for path in spec.parameters:
            data = yaml.safe_load(Path(path).read_text())
            for key, section in data.items():
                assert set(section) == {"ros__parameters"}, (path, key)


def test_launch_file_builds_its_nodes_from_the_graph_description():
    source = (ROOT / "launch" / "monitor.launch.py").read_text()
    tree = ast.parse(source)          # launch/launch_ros have no wheels: parse, do not run
    imports = {n.module for n in ast.walk(tree) if isinstance(n, ast.ImportFrom)}
    assert imports == {"launch", "launch.actions", "launch.events", "launch.substitutions",
                       "launch_ros.actions", "launch_ros.event_handlers",
                       "launch_ros.events.lifecycle", "lifecycle_msgs.msg", "soilcomp_ros.graph"}
    functions = {n.name for n in tree.body if isinstance(n, ast.FunctionDef)}
    assert "generate_launch_description" in functions
    assert "load_graph" in source
    # DDS discovery as `soilcomp monitor` has it: this host unless discovery:=subnet
    assert 'DeclareLaunchArgument("discovery"' in source
    assert "SetEnvironmentVariable(DISCOVERY_VARIABLE, set_discovery(discovery or None))" in source
    compile(source, "monitor.launch.py", "exec")


@pytest.mark.parametrize("bad, message", [
    ("monitor: [{name: a, executable: b}]\n", "needs exactly name, executable, parameters"),
    ("monitor: [{name: a, executable: b, parameters: [nope.yaml]}]\n", "does not exist"),
    ("other: []\n", "no node group 'monitor'"),
])
def test_malformed_graph_description_names_the_problem(tmp_path, bad, message):
    path = tmp_path / "graph.yaml"
    path.write_text(bad)
    with pytest.raises(ValueError, match=message):
        load_graph(("monitor",), path)
