"""The deployment files agree with the package: Dockerfile, systemd unit, declared dependencies.

The image itself is built on a machine with a container registry (README, "Deployment"); here
its steps are checked against the dependency lists, which test_package.py checks against the
modules the package imports.
"""
import configparser
import re
import shlex
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
PIP_FILE = "requirements/not-in-rosdep.txt"


def _dockerfile_steps() -> list:
    """Return the Dockerfile as (instruction, argument) pairs, continuation lines joined."""
    text = re.sub(r"\\\n", " ", (ROOT / "Dockerfile").read_text())
    steps = []
    for line in text.splitlines():
        if line.strip() and not line.lstrip().startswith("#"):
            instruction, _, argument = line.strip().partition(" ")
            steps.append((instruction.upper(), " ".join(argument.split())))
    return steps


def test_the_dockerfile_builds_the_apt_way_from_the_declared_dependencies():
    steps = _dockerfile_steps()
    assert steps[0][0] == "FROM" and steps[0][1].startswith("ros:jazzy")
    copied = [arg.split()[0] for ins, arg in steps if ins == "COPY"]
    runs = [arg for ins, arg in steps if ins == "RUN"]
    # the dependency layer sees the manifest and the pip list, and installs from exactly them
    assert copied[:2] == ["package.xml", PIP_FILE], copied
    assert any("rosdep install --from-paths src" in run for run in runs)
    assert any(f"pip install --no-cache-dir -r src/soilcomp_ros/{PIP_FILE}" in run for run in runs)
    build = [run for run in runs if "colcon build" in run]
    assert build and "/opt/ros/jazzy/setup.sh" in build[0]
    assert steps.index(("COPY", ". src/soilcomp_ros")) > steps.index(("RUN", runs[0]))
    entrypoint = dict(steps)["ENTRYPOINT"]
    assert "ros2 launch soilcomp_ros monitor.launch.py" in entrypoint
    assert (ROOT / "launch" / "monitor.launch.py").exists()
    assert dict(steps)["STOPSIGNAL"] == "SIGINT"


def test_the_systemd_unit_launches_the_graph_and_stops_it_with_sigint():
    unit = configparser.ConfigParser(strict=False, interpolation=None)
    unit.read(ROOT / "deploy" / "soilcomp-monitor.service")
    service = unit["Service"]
    command = shlex.split(service["ExecStart"])
    assert command[:2] == ["/bin/bash", "-c"]
    assert "/opt/ros/jazzy/setup.bash" in command[2]
    assert "exec ros2 launch soilcomp_ros monitor.launch.py bridges:=true" in command[2]
    assert service["KillSignal"] == "SIGINT" and service["Restart"] == "on-failure"
    assert unit["Install"]["WantedBy"] == "multi-user.target"


def test_the_readme_installs_from_the_same_list_and_documents_both():
    readme = (ROOT / "README.md").read_text()
    assert re.search(rf"pip install -r \S*{PIP_FILE}", readme)
    assert "docker build" in readme and "deploy/soilcomp-monitor.service" in readme
