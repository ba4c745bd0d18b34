"""pip install of the ROS-free parts of soilcomp_ros.

The physics core, protocol parsers, the ROS-free pipeline and the offline bag analysis, with the
package's config/ and msg/ files (installed as soilcomp_ros/share/). The ROS 2 package itself is
built by colcon from package.xml and CMakeLists.txt (colcon ignores this file).
"""
import shutil
from pathlib import Path

from setuptools import find_packages, setup
from setuptools.command.build_py import build_py

ROOT = Path(__file__).resolve().parent
SHARED = ("config", "msg")


class BuildWithShare(build_py):
    """Copy config/ and msg/ into the built package as soilcomp_ros/share/."""

    def run(self):
        """Build the packages, then add the shared files."""
        super().run()
        for name in SHARED:
            target = Path(self.build_lib) / "soilcomp_ros" / "share" / name
            shutil.rmtree(target, ignore_errors=True)
            shutil.copytree(ROOT / name, target)


setup(
    name="soilcomp_ros",
    version="0.1.0",
    description="Soil-compaction physics of soilcomp_ros without ROS: loads, contact, stress, risk",
    license="Apache-2.0",
    python_requires=">=3.11",
    packages=find_packages(include=["soilcomp_ros", "soilcomp_ros.physics*",
                                    "soilcomp_ros.protocols*", "soilcomp_ros.pipeline*",
                                    "soilcomp_ros.mapping*", "soilcomp_ros.bag*"]),
    package_data={"soilcomp_ros.bag": ["fast_acks.xml"], "soilcomp_ros.protocols": ["dbc/*.dbc"]},
    install_requires=["numpy>=1.24", "scipy>=1.10", "PyYAML>=6", "rosbags>=0.11",
                      "matplotlib>=3.7", "tqdm>=4", "mcap>=1.1", "ruamel.yaml>=0.17",
                      "pyproj>=3.6", "rasterio>=1.3", "dask>=2024.1", "distributed>=2024.1",
                      "pyarrow>=14", "zstandard>=0.21", "fsspec>=2023.1"],
    extras_require={"sensors": ["python-can>=4.3", "cantools>=39", "pymodbus==3.16.1",
                                "pyserial>=3.5", "pynmea2>=1.19"]},
    entry_points={"console_scripts": ["soilcomp-analyze = soilcomp_ros.bag.analysis:main"]},
    cmdclass={"build_py": BuildWithShare},
)
