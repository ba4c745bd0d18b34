"""The bridges' parameter files load through --params-file; --help; executables listed."""

import importlib
import uuid
from pathlib import Path

import pytest
import yaml

from soilcomp_ros.nodes.bridge import BRIDGE_PARAMS

ROOT = Path(__file__).resolve().parents[2]
LAYOUT = ROOT / "config" / "fields" / "seed000_gauges.yaml"
BRIDGES = {  # executable = module name: (node class, overrides keeping hardware out)
    "vbox_bridge": ("VboxBridge", {"can_interface": "virtual"}),
    "tpms_bridge": ("TpmsBridge", {"can_interface": "virtual"}),
    "hitch_bridge": ("HitchBridge", {"can_interface": "virtual"}),
    "gauge_bridge": ("GaugeBridge", {"layout_file": str(LAYOUT), "host": "127.0.0.1"}),
}


def module(name):
    return importlib.import_module(f"soilcomp_ros.nodes.{name}")


@pytest.mark.parametrize("name", sorted(BRIDGES))
def test_params_file_is_complete_and_loads(ros, name):
    class_name, overrides = BRIDGES[name]
    if "can_interface" in overrides:
        overrides = {**overrides, "can_channel": f"params-{uuid.uuid4().hex}"}
    path = ROOT / "config" / "params" / f"{name}.yaml"
    values = yaml.safe_load(path.read_text())[name]["ros__parameters"]
    declared = [p.name for p in BRIDGE_PARAMS + module(name).PARAMS]
    assert sorted(values) == sorted(declared), "the YAML file lists every parameter"
    args = ["--ros-args", "--params-file", str(path)]
    for key, value in overrides.items():
        args += ["-p", f"{key}:={value}"]
    node = getattr(module(name), class_name)(cli_args=args)
    try:
        for key, value in values.items():
            expected = overrides.get(key, value)
            assert node.get_parameter(key).value == expected, key
        descriptor = node.describe_parameter("timeout_s")
        assert descriptor.read_only and "[s]" in descriptor.description
        assert descriptor.floating_point_range[0].from_value == 0.05
    finally:
        node.destroy_node()


@pytest.mark.parametrize("name", sorted(BRIDGES))
def test_help_lists_topics_and_parameters(name, capsys):
    with pytest.raises(SystemExit) as done:
        module(name).main([name, "--help"])
    assert done.value.code == 0
    out = capsys.readouterr().out
    for param in BRIDGE_PARAMS + module(name).PARAMS:
        assert f"  {param.name} (default " in out
    for topic in module(name).TOPICS:
        assert topic in out


def test_executables_are_listed():
    lines = (ROOT / "scripts" / "executables.txt").read_text().splitlines()
    for name in BRIDGES:
        assert f"{name} soilcomp_ros.nodes.{name}" in lines
