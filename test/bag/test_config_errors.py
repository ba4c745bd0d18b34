"""Broken configs for the commands: exit 2 and one line naming the file, before anything starts.

Parameter files (malformed, list-shaped, missing, an unknown name, a value out of range) for
``soilcomp monitor``, ``replay`` and ``analyze``; a recorder's ``--split``; a bag's scenario
(a YAML syntax error is a corrupt bag: exit 3; a parameter it sets out of range: exit 2, in
the replay as offline). None of these start a node.
"""
import shutil
import subprocess
from pathlib import Path

import numpy as np
import pytest
import yaml

from soilcomp_ros.bag import analysis, recorder
from soilcomp_ros.bag.common import EXIT_BAG_UNREADABLE, EXIT_USAGE
from soilcomp_ros.graph import executable_path

ROOT = Path(__file__).resolve().parents[2]
BAG = ROOT / "bags" / "seed000_6kmh"
TRACTOR = ROOT / "config" / "vehicles" / "seed000_tractor.yaml"

PARAMS_FILES = {
    "malformed": ("dynamics:\n  ros__parameters: {publish_rate: 5.0\n", "params.yaml"),
    "list": ("- dynamics\n- stress\n", "expected node sections"),
    "missing": (None, "No such file"),
    "no ros__parameters": ("dynamics:\n  publish_rate: 5.0\n", "has no ros__parameters"),
    "unknown name": ("/**/dynamics:\n  ros__parameters:\n    nosuch: 1\n", "'nosuch'"),
    "unknown shared": ("/**:\n  ros__parameters:\n    contact_cel: 0.02\n", "'contact_cel'"),
    "out of range": ("/**:\n  ros__parameters:\n    depth_step: -1.0\n", "depth_step"),
    "wrong type": ("stress:\n  ros__parameters:\n    contact_model: 3\n", "contact_model"),
}


def params_file(tmp_path, kind):
    text, _ = PARAMS_FILES[kind]
    path = tmp_path / "params.yaml"
    if text is not None:
        path.write_text(text)
    return path


def soilcomp(*args, cwd=None):
    result = subprocess.run([str(executable_path("soilcomp")), *map(str, args)],
                            capture_output=True, text=True, timeout=300, cwd=cwd)
    return result.returncode, result.stderr.strip().splitlines()


def errors(caplog):
    return [r.getMessage() for r in caplog.records if r.levelname == "ERROR"]


@pytest.mark.parametrize("kind", PARAMS_FILES)
def test_a_bad_parameter_file_makes_analyze_exit_2_in_one_line(tmp_path, kind, caplog):
    path = params_file(tmp_path, kind)
    assert analysis.main([str(BAG), "--offline", "--params", str(path), "--no-report",
                          "--no-progress"]) == EXIT_USAGE
    assert len(errors(caplog)) == 1, errors(caplog)
    assert f"parameter file {path}" in errors(caplog)[0]
    assert PARAMS_FILES[kind][1] in errors(caplog)[0]


@pytest.mark.parametrize("kind", ["malformed", "list", "missing", "unknown name",
                                  "out of range"])
def test_a_bad_parameter_file_makes_monitor_and_replay_exit_2_before_any_node(tmp_path, kind):
    path = params_file(tmp_path, kind)
    for command in (("monitor", "--params-file", path),
                    ("replay", BAG, "--fast", "-o", tmp_path / "out", "--params-file", path)):
        code, err = soilcomp(*command)
        assert (code, len(err)) == (EXIT_USAGE, 1), (command, err)
        assert err[0].startswith(f"soilcomp {command[0]}: parameter file {path}")
        assert PARAMS_FILES[kind][1] in err[0]
    assert not (tmp_path / "out").exists()


def test_a_params_file_sets_the_offline_chain_as_the_nodes_read_it(tmp_path):
    from soilcomp_ros.bag.offline import monitor_params

    path = tmp_path / "params.yaml"
    path.write_text("tractor1:\n  comparator:\n    ros__parameters:\n      risk_min_depth: 0.4\n"
                    "/**/dynamics:\n  ros__parameters:\n    publish_rate: 5.0\n")
    params = monitor_params(path)
    assert (params["risk_min_depth"], params["publish_rate"]) == (0.4, 5.0)
    path.write_text("dynamics:\n  ros__parameters:\n    risk_classes: horn_fleige\n")
    with pytest.raises(ValueError, match="node dynamics has no parameter 'risk_classes'"):
        monitor_params(path)     # rcl would not give it to the comparator


@pytest.mark.parametrize("argv, message", [
    (["--split", "-1"], "--split must be a time > 0 s, got -1"),
    (["--split", "nan"], "--split must be a time > 0 s, got nan"),
    (["--duration", "0"], "--duration must be a time > 0 s, got 0"),
])
def test_recorder_refuses_a_split_or_duration_that_is_not_a_time(tmp_path, argv, message,
                                                                 capsys):
    with pytest.raises(SystemExit) as stop:
        recorder.main([str(tmp_path / "out"), "--topics", "/x", *argv])
    assert stop.value.code == EXIT_USAGE
    assert message in capsys.readouterr().err and not (tmp_path / "out").exists()


def bag_with_scenario(tmp_path, text=None, change=None):
    bag = tmp_path / "bag"
    shutil.copytree(BAG, bag)
    if text is not None:
        (bag / "scenario.yaml").write_text(text)
    if change is not None:
        scenario = yaml.safe_load((bag / "scenario.yaml").read_text())
        change(scenario)
        (bag / "scenario.yaml").write_text(yaml.safe_dump(scenario))
    return bag


def test_a_scenario_that_is_not_yaml_is_a_corrupt_bag(tmp_path, caplog):
    bag = bag_with_scenario(tmp_path, "name: seed000\nparameters: {depth_step: [0.05\n")
    assert analysis.main([str(bag), "--offline", "--no-report", "--no-progress"]) == \
        EXIT_BAG_UNREADABLE
    assert len(errors(caplog)) == 1 and f"scenario {bag / 'scenario.yaml'} is not YAML" in \
        errors(caplog)[0]
    code, err = soilcomp("replay", bag, "--fast", "-o", tmp_path / "out")
    assert (code, len(err)) == (EXIT_BAG_UNREADABLE, 1), err
    assert f"scenario {bag / 'scenario.yaml'} is not YAML" in err[0]


def test_a_scenario_parameter_out_of_range_is_refused_by_replay_and_offline_alike(tmp_path,
                                                                                 caplog):
    bag = bag_with_scenario(tmp_path, change=lambda s: s["parameters"].update(depth_step=-1))
    message = f"scenario {bag / 'scenario.yaml'}: parameter depth_step: -1 is outside"
    assert analysis.main([str(bag), "--offline", "--no-report", "--no-progress"]) == EXIT_USAGE
    assert len(errors(caplog)) == 1 and message in errors(caplog)[0]
    code, err = soilcomp("replay", bag, "--fast", "-o", tmp_path / "out")
    assert (code, len(err)) == (EXIT_USAGE, 1) and message in err[0], err


def test_analysis_with_a_vehicle_of_1e30_kg_exits_2_naming_file_and_key(tmp_path, caplog):
    vehicle = tmp_path / "heavy.yaml"
    vehicle.write_text(TRACTOR.read_text().replace('mass: "7770 kg"', 'mass: "1e30 kg"'))
    assert analysis.main([str(BAG), "--offline", "--vehicle", str(vehicle), "--no-report",
                          "--no-progress"]) == EXIT_USAGE
    assert errors(caplog) == [f"{vehicle}: mass: must be < 300000 (SI), got 1e+30"]


def test_risk_classes_a_scenario_sets_give_the_same_verdicts_live_and_offline(ros, tmp_path):
    from soilcomp_ros.bag.recorded import from_recorded
    from soilcomp_ros.bag.replay import replay_bag
    from soilcomp_ros.bag.summary import summarize

    from .corpus import write_bag

    bag = write_bag(tmp_path / "short")
    scenario = yaml.safe_load((bag / "scenario.yaml").read_text())
    scenario["parameters"].update(risk_classes="horn_fleige", risk_min_depth=0.1)
    (bag / "scenario.yaml").write_text(yaml.safe_dump(scenario))
    result, reference, _ = replay_bag(bag, tmp_path / "out", fast=True, progress=False)
    live = from_recorded([result.recording, bag])
    assert result.lost == {}
    assert live.risk_classes == reference.risk_classes == "horn_fleige"
    assert live.risk_level.tolist() == reference.risk_level.tolist()
    live_summary, offline_summary = summarize(live), summarize(reference)
    assert live_summary.worst_level == offline_summary.worst_level
    for name, seconds in live_summary.time_at_level_s.items():
        np.testing.assert_allclose(seconds, offline_summary.time_at_level_s[name])
