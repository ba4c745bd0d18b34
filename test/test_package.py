"""Package metadata and layout: what colcon, ros2 run and pip rely on."""
import re
import subprocess
import sys
from pathlib import Path

import pytest
from catkin_pkg.package import parse_package

ROOT = Path(__file__).resolve().parents[1]


def test_package_xml_parses_with_catkin_pkg():
    package = parse_package(ROOT / "package.xml")
    assert package.name == "soilcomp_ros"
    assert package.package_format == 3
    assert package.get_build_type() == "ament_cmake"
    package.validate()
    assert "rosidl_interface_packages" in [g.name for g in package.member_of_groups]


def test_every_executable_has_a_main_and_help():
    lines = (ROOT / "scripts" / "executables.txt").read_text().splitlines()
    executables = [line.split() for line in lines if re.match(r"^[a-z]", line)]
    assert executables
    for name, module in executables:
        result = subprocess.run([sys.executable, "-P", "-m", module, "--help"], capture_output=True,
                                text=True, timeout=60)
        assert result.returncode == 0, f"{name}: {result.stderr}"
        assert "usage:" in result.stdout


def test_installed_launchers_land_in_lib_soilcomp_ros():
    lib = ROOT / "install" / "soilcomp_ros" / "lib" / "soilcomp_ros"
    for line in (ROOT / "scripts" / "executables.txt").read_text().splitlines():
        if re.match(r"^[a-z]", line):
            launcher = lib / line.split()[0]
            assert launcher.exists(), f"{launcher} missing: is the colcon build current?"
            result = subprocess.run([str(launcher), "--help"], capture_output=True, text=True,
                                    timeout=60)
            assert result.returncode == 0, result.stderr


# --- declared dependencies against the imports ---------------------------------------------

ROSDEP_KEYS = {"numpy": "python3-numpy", "scipy": "python3-scipy", "yaml": "python3-yaml",
               "matplotlib": "python3-matplotlib", "can": "python3-can",
               "serial": "python3-serial", "tqdm": "python3-tqdm", "ruamel": "python3-ruamel.yaml",
               "pyproj": "python3-pyproj", "rasterio": "python3-rasterio"}
"""Third-party modules imported by soilcomp_ros and their rosdep keys."""
PIP_FILE = ROOT / "requirements" / "not-in-rosdep.txt"
"""What rosdep lacks (or has too old), installed with pip beside ROS (README, Dockerfile)."""
ROS_PACKAGES = {"rclpy", "rcl_interfaces", "ament_index_python", "builtin_interfaces",
                "std_msgs", "sensor_msgs", "geometry_msgs", "diagnostic_msgs", "rosgraph_msgs",
                "lifecycle_msgs", "nav_msgs", "std_srvs", "launch", "launch_ros"}
INFRASTRUCTURE = {"rosidl_default_runtime"}
"""Declared dependencies no module imports by name (the generated messages need them)."""
PIP_PACKAGES = {"numpy": "numpy", "scipy": "scipy", "yaml": "PyYAML", "rosbags": "rosbags",
                "matplotlib": "matplotlib", "tqdm": "tqdm", "mcap": "mcap",
                "ruamel": "ruamel.yaml", "can": "python-can", "cantools": "cantools",
                "pymodbus": "pymodbus", "serial": "pyserial", "pynmea2": "pynmea2",
                "pyproj": "pyproj", "rasterio": "rasterio", "foxglove": "foxglove-sdk",
                "dask": "dask", "distributed": "distributed", "pyarrow": "pyarrow",
                "zstandard": "zstandard", "fsspec": "fsspec"}
"""Imported module -> pip distribution, for setup.py and PIP_FILE."""
PIP_PART = ("physics", "protocols", "pipeline", "bag")
"""The folders `pip install .` installs (setup.py's packages)."""


def third_party_imports(paths) -> dict:
    """Return {top-level module: files importing it} of the non-stdlib imports in ``paths``."""
    import ast

    found = {}
    for path in paths:
        for node in ast.walk(ast.parse(path.read_text())):
            names = [a.name for a in node.names] if isinstance(node, ast.Import) else \
                [node.module] if isinstance(node, ast.ImportFrom) and node.module and \
                node.level == 0 else []
            for name in names:
                top = name.split(".")[0]
                if top not in sys.stdlib_module_names and top != "soilcomp_ros":
                    found.setdefault(top, set()).add(path.name)
    return found


def pip_only_modules() -> set:
    """Return the modules of the distributions PIP_FILE lists (each must be known)."""
    lines = PIP_FILE.read_text().splitlines()
    listed = {re.split(r"[<>=!~ ]", line)[0] for line in lines if line and line[0] != "#"}
    modules = {m for m, distribution in PIP_PACKAGES.items() if distribution in listed}
    assert {PIP_PACKAGES[m] for m in modules} == listed, f"unknown in {PIP_FILE.name}"
    return modules


def test_package_xml_and_the_pip_list_declare_every_import():
    package = parse_package(ROOT / "package.xml")
    declared = {d.name for d in package.build_depends + package.exec_depends
                + package.buildtool_depends + package.build_export_depends}
    sources = [*(ROOT / "soilcomp_ros").rglob("*.py"), *(ROOT / "launch").glob("*.py")]
    imports = third_party_imports(sources)
    pip_only = pip_only_modules()
    unknown = set(imports) - ROSDEP_KEYS.keys() - pip_only - ROS_PACKAGES
    assert not unknown, f"imports with no rosdep key, not in {PIP_FILE.name}: {unknown}"
    assert pip_only <= set(imports), f"{PIP_FILE.name} lists what nothing imports"
    needed = {ROSDEP_KEYS.get(m, m) for m in imports if m not in pip_only}
    assert needed <= declared, f"not in package.xml: {needed - declared}"
    assert declared - needed - INFRASTRUCTURE <= {"ament_cmake", "ament_cmake_python",
                                                  "rosidl_default_generators"}, \
        f"declared, imported nowhere: {declared - needed - INFRASTRUCTURE}"


def test_setup_py_requires_every_import_of_the_pip_part():
    import ast

    tree = ast.parse((ROOT / "setup.py").read_text())
    call = next(n for n in ast.walk(tree) if isinstance(n, ast.Call)
                and getattr(n.func, "id", "") == "setup")
    keywords = {k.arg: ast.literal_eval(k.value) for k in call.keywords
                if k.arg in ("install_requires", "extras_require", "python_requires")}
    requirements = {re.split(r"[<>=!~\[]", r)[0] for r in keywords["install_requires"]}
    requirements |= {re.split(r"[<>=!~\[]", r)[0] for extra in
                     keywords["extras_require"].values() for r in extra}
    paths = [p for folder in PIP_PART for p in (ROOT / "soilcomp_ros" / folder).rglob("*.py")]
    imports = {m for m in third_party_imports(paths) if m not in ROS_PACKAGES}
    missing = {PIP_PACKAGES.get(m, m) for m in imports} - requirements
    assert not missing, f"imported by the pip part, not in setup.py: {missing}"
    assert keywords["python_requires"] == f">={sys.version_info.major}.11"   # typing.Self


def test_no_build_output_is_committed():
    tracked = subprocess.run(["git", "ls-files"], cwd=ROOT, capture_output=True, text=True)
    if tracked.returncode:
        pytest.skip("not a git checkout")
    assert not [f for f in tracked.stdout.splitlines()
                if f.split("/")[0].endswith(".egg-info") or f.split("/")[0] in (
                    "build", "install", "log")]
