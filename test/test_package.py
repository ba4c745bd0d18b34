"""Package metadata and layout: what colcon, ros2 run and pip rely on."""
import re
import subprocess
import sys
from pathlib import Path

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
        result = subprocess.run([sys.executable, "-m", module, "--help"], capture_output=True,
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
