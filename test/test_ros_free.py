"""What `pip install .` gives users without ROS imports without rclpy and the ROS messages."""
import subprocess
import sys

ROS_FREE = ["soilcomp_ros.physics.model", "soilcomp_ros.physics.rut",
            "soilcomp_ros.physics.traction", "soilcomp_ros.protocols.vbox_can",
            "soilcomp_ros.protocols.vtn416", "soilcomp_ros.pipeline.params",
            "soilcomp_ros.pipeline.gauges", "soilcomp_ros.physics.advice",
            "soilcomp_ros.pipeline.advisor", "soilcomp_ros.pipeline.moisture",
            "soilcomp_ros.bag.analysis", "soilcomp_ros.bag.season",
            "soilcomp_ros.bag.report", "soilcomp_ros.bag.synthesize", "soilcomp_ros.graph"]

PROBE = """
import sys
for blocked in ("rclpy", "rcl_interfaces", "soilcomp_ros.msg", "ament_index_python"):
    sys.modules[blocked] = None          # importing it now raises ImportError
import importlib
for name in sys.argv[1:]:
    importlib.import_module(name)
from soilcomp_ros.graph import share_dir
assert (share_dir() / "config" / "params" / "monitor.yaml").is_file()
assert sorted((share_dir() / "msg").glob("*.msg"))
print("ok")
"""


def test_ros_free_parts_import_without_rclpy():
    result = subprocess.run([sys.executable, "-P", "-c", PROBE, *ROS_FREE], capture_output=True,
                            text=True, timeout=120)
    assert result.returncode == 0, result.stderr
    assert result.stdout.strip() == "ok"
