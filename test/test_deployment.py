"""The deployment files agree with the package: Dockerfile, systemd unit, declared dependencies.

The image itself is built on a machine with a container registry (README, "Deployment"); here
its steps are checked against package.xml and the modules the package imports.
"""
import ast
import configparser
import re
import shlex
import sys
from pathlib import Path

from catkin_pkg.package import parse_package

ROOT = Path(__file__).resolve().parents[1]
PIP_FILE = "requirements/not-in-rosdep.txt"
#: Python module -> what provides it: a rosdep key of package.xml or a pip name of PIP_FILE.
PYTHON_MODULES = {
    "numpy": "python3-numpy", "scipy": "python3-scipy", "yaml": "python3-yaml",
    "matplotlib": "python3-matplotlib", "can": "python3-can", "serial": "python3-serial",
    "pyproj": "python3-pyproj", "rasterio": "python3-rasterio", "tqdm": "python3-tqdm",
    "ruamel": "python3-ruamel.yaml", "pymodbus": "pymodbus", "rosbags": "rosbags",
    "mcap": "mcap", "cantools": "cantools", "pynmea2": "pynmea2",
}


def _imported_modules() -> set:
    """Return the top-level modules the package and its launch file import (no stdlib)."""
    modules = set()
    for path in [*(ROOT / "soilcomp_ros").rglob("*.py"), *(ROOT / "launch").glob("*.py")]:
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.Import):
                modules.update(alias.name.split(".")[0] for alias in node.names)
            elif isinstance(node, ast.ImportFrom) and node.level == 0:
                modules.add(node.module.split(".")[0])
    return modules - set(sys.stdlib_module_names) - {"soilcomp_ros"}


def _runtime_keys() -> set:
    package = parse_package(ROOT / "package.xml")
    return {d.name for d in package.build_depends + package.exec_depends}


def _pip_names() -> set:
    lines = (ROOT / PIP_FILE).read_text().splitlines()
    return {re.split(r"[=<>!~ ]", line)[0] for line in lines if line and not line.startswith("#")}


def test_every_imported_module_is_declared_and_every_declaration_is_used():
    keys, pip = _runtime_keys(), _pip_names()
    modules = _imported_modules()
    undeclared = sorted(m for m in modules
                        if m not in keys and PYTHON_MODULES.get(m) not in keys | pip)
    assert not undeclared, f"imported, but neither in package.xml nor in {PIP_FILE}: {undeclared}"
    provided = {PYTHON_MODULES.get(m, m) for m in modules}
    unused_pip = sorted(pip - provided)
    assert not unused_pip, f"{PIP_FILE} lists what the package never imports: {unused_pip}"
    unused_keys = sorted(k for k in keys if k.startswith("python3-") and k not in provided)
    assert not unused_keys, f"package.xml declares Python packages never imported: {unused_keys}"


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
