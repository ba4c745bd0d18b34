"""soilcomp_ros: live soil-compaction monitoring for tractors and crawlers.

``soilcomp_ros.physics`` and ``soilcomp_ros.protocols`` need no ROS; ``soilcomp_ros.nodes`` and
the generated ``soilcomp_ros.msg`` need a ROS 2 Jazzy environment.
"""
from pkgutil import extend_path

# The generated interfaces (soilcomp_ros.msg) live in the colcon install tree while the source
# tree may come first on sys.path (tests, development): merge both into one package.
__path__ = extend_path(__path__, __name__)

__version__ = "0.1.0"
