"""The bridges' parameters: one table, the packaged files written from it, --help, defaults."""

import importlib
import ipaddress
import re
import uuid
from pathlib import Path

import pytest
import yaml
from rclpy.parameter import Parameter

from soilcomp_ros.pipeline.params import (
    BRIDGES,
    NODE_PARAMS,
    bridge_yaml,
    node_section,
    packaged_yaml,
)

ROOT = Path(__file__).resolve().parents[2]
LAYOUT = ROOT / "config" / "fields" / "seed000_gauges.yaml"
CLASSES = {"vbox_bridge": "VboxBridge", "tpms_bridge": "TpmsBridge",
           "hitch_bridge": "HitchBridge", "gauge_bridge": "GaugeBridge"}
UNIT_SUFFIXES = ("_s", "_ms", "_m", "_mps", "_mps2", "_radps", "_pa", "_kpa", "_n", "_hz",
                 "_deg", "_rad", "_c", "_degc")


def module(name):
    return importlib.import_module(f"soilcomp_ros.nodes.{name}")


def test_every_bridge_declares_its_table_entry():
    assert set(BRIDGES) == set(CLASSES)
    for name, class_name in CLASSES.items():
        assert getattr(module(name), class_name).PARAMS == NODE_PARAMS[name]


@pytest.mark.parametrize("file", sorted(packaged_yaml()))
def test_packaged_file_is_written_from_the_table(file):
    name = file.removesuffix(".yaml")
    assert (ROOT / "config" / "params" / file).read_text() == packaged_yaml()[file], (
        f"regenerate: python -m soilcomp_ros.pipeline.params {name} > config/params/{file}")


@pytest.mark.parametrize("name", BRIDGES)
def test_bridge_file_holds_every_default_of_the_table(name):
    values = yaml.safe_load(bridge_yaml(name))[node_section(name)]["ros__parameters"]
    assert values == {p.name: p.default for p in NODE_PARAMS[name]}


def test_every_packaged_parameter_file_is_known():
    files = {p.name for p in (ROOT / "config" / "params").glob("*.yaml")}
    assert files == set(packaged_yaml())


def test_names_carry_no_units():
    for node, params in NODE_PARAMS.items():
        for param in params:
            assert not param.name.endswith(UNIT_SUFFIXES), (node, param.name)


def test_a_quantity_has_one_definition_across_the_project():
    """A name two nodes declare is one Param (name, default, unit, range); frame_id excepted.

    frame_id is each node's own frame (the IMU's, the hitch's, the ground frame ...).
    """
    seen = {}
    for node, params in NODE_PARAMS.items():
        for param in params:
            if param.name != "frame_id":
                assert seen.setdefault(param.name, param) == param, (node, param.name)
    shared = {"max_speed", "ambient_pressure", "imu_rate", "tire_pressure_timeout",
              "max_hitch_force", "gauge_layout", "gauge_rate", "rate_tolerance"}
    dynamics_and_comparator = {p.name for n in ("dynamics", "comparator")
                               for p in NODE_PARAMS[n]}
    bridges = {p.name for n in BRIDGES for p in NODE_PARAMS[n]}
    assert shared <= dynamics_and_comparator & bridges


def test_no_default_names_a_network_address_but_loopback():
    for node in BRIDGES:
        for param in NODE_PARAMS[node]:
            values = param.default if isinstance(param.default, list) else [param.default]
            for value in values:
                if not isinstance(value, str):
                    continue
                for word in re.split(r"[\s:/@,]+", value):
                    try:
                        address = ipaddress.ip_address(word)
                    except ValueError:
                        continue
                    assert address.is_loopback, (node, param.name, value)
                assert "://" not in value or value.startswith(("loop://", "socket://127.")), \
                    (node, param.name, value)
    gauge = {p.name: p.default for p in NODE_PARAMS["gauge_bridge"]}
    assert gauge["host"] == ""


@pytest.mark.parametrize("name", BRIDGES)
def test_params_file_loads_and_descriptors_carry_units(ros, name):
    path = ROOT / "config" / "params" / f"{name}.yaml"
    overrides = {"gauge_layout": str(LAYOUT)} if name == "gauge_bridge" else {
        "can_interface": "virtual", "can_channel": f"params-{uuid.uuid4().hex}"}
    args = ["--ros-args", "--params-file", str(path)]
    for key, value in overrides.items():
        args += ["-p", f"{key}:={value}"]
    node = getattr(module(name), CLASSES[name])(cli_args=args)
    try:
        for param in NODE_PARAMS[name]:
            assert node.get_parameter(param.name).value == overrides.get(param.name,
                                                                         param.default)
            descriptor = node.describe_parameter(param.name)
            assert descriptor.read_only == (not param.dynamic)
            if param.unit:
                assert descriptor.description.endswith(f"[{param.unit}]")
        queue = node.describe_parameter("queue_size").integer_range[0]
        assert (queue.from_value, queue.to_value) == (1, 100000)
    finally:
        node.destroy_node()


def test_timeouts_are_settable_at_run_time_within_their_range(ros):
    from soilcomp_ros.nodes.hitch_bridge import HitchBridge

    node = HitchBridge(parameter_overrides=[Parameter("can_interface", value="virtual")])
    try:
        assert node.set_parameters([Parameter("hitch_timeout", value=2.5)])[0].successful
        assert node.config["hitch_timeout"] == 2.5
        result = node.set_parameters([Parameter("hitch_timeout", value=600.0)])[0]
        assert not result.successful and node.config["hitch_timeout"] == 2.5
        assert not node.set_parameters([Parameter("max_skew", value=0.2)])[0].successful
    finally:
        node.destroy_node()


@pytest.mark.parametrize("name", BRIDGES)
def test_help_lists_topics_and_parameters_from_the_table(name, capsys):
    with pytest.raises(SystemExit) as done:
        module(name).main([name, "--help"])
    assert done.value.code == 0
    out = capsys.readouterr().out
    for param in NODE_PARAMS[name]:
        assert param.help_line() in out
    for topic in module(name).TOPICS:
        assert topic.help_line() in out
    assert "managed node" in out or "lifecycle" in out


def test_executables_are_listed():
    lines = (ROOT / "scripts" / "executables.txt").read_text().splitlines()
    for name in BRIDGES:
        assert f"{name} soilcomp_ros.nodes.{name}" in lines
