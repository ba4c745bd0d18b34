"""Parameters at a node's start: unknown names warned (log and /diagnostics), bad files refused.

A node takes the parameters it has and checks their ranges when it starts (exit 2 and one
line otherwise, test_*_node.py); a name no soilcomp_ros node has is ignored, with a WARN on
the node's log and on /diagnostics (check ``parameters``), because a shared ``/**`` section
sets names for several nodes at once. A parameter file rcl cannot read ends the node with 2
and one line.
"""
import pytest

from soilcomp_ros.nodes.common import OK, WARN
from test.nodes.graph_harness import Harness, NodeProcesses, run_node


def test_a_misspelt_parameter_is_warned_on_the_log_and_on_diagnostics(ros, tmp_path):
    params = tmp_path / "typo.yaml"
    params.write_text("/**/dynamics:\n  ros__parameters:\n    imu_timout: 0.4\n"
                      "/**:\n  ros__parameters:\n    risk_min_depth: 0.4\n")  # comparator's
    nodes = NodeProcesses(["dynamics", "stress"], tmp_path, params_files=[params],
                          args=["nosuch:=1"])
    harness = Harness()
    try:
        status = harness.wait_check("dynamics: parameters", WARN, timeout_s=60)
        assert status.values["unknown"] == "imu_timout, nosuch"
        assert "ignored" in status.message
        # the stress node gets nosuch too; risk_min_depth, a comparator's, is no typo
        assert harness.wait_check("stress: parameters", WARN, timeout_s=30).values[
            "unknown"] == "nosuch"
    finally:
        codes = nodes.stop()
        harness.close()
    assert codes == [0, 0], nodes.output()
    log = nodes.output()
    assert "parameters: unknown parameter(s) imu_timout, nosuch: ignored" in log


def test_known_parameters_give_an_ok_parameters_check(ros, tmp_path):
    nodes = NodeProcesses(["stress"], tmp_path)
    harness = Harness()
    try:
        assert harness.wait_check("stress: parameters", OK, timeout_s=60).message == \
            "every parameter set is known"
    finally:
        nodes.stop()
        harness.close()


@pytest.mark.parametrize("text, message", [
    ("dynamics:\n  ros__parameters: {publish_rate: 5.0\n", "params.yaml"),
    ("- dynamics\n- stress\n", "params.yaml"),
    (None, "params.yaml"),
])
def test_a_parameter_file_rcl_cannot_read_ends_the_node_with_2_in_one_line(tmp_path, text,
                                                                           message):
    path = tmp_path / "params.yaml"
    if text is not None:
        path.write_text(text)
    done = run_node("dynamics", [path])
    lines = done.stderr.strip().splitlines()
    assert done.returncode == 2 and len(lines) == 1, done.stderr
    assert lines[0].startswith("dynamics_node: cannot start:") and message in lines[0]
