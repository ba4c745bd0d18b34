# Source this file (bash) to use soilcomp_ros from this checkout: `source scripts/env.sh`.
# Activates .venv, the colcon install tree and keeps DDS discovery on this host.
_soilcomp_root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
# shellcheck disable=SC1091
source "$_soilcomp_root/.venv/bin/activate"
if [ "${ROS_DISTRO:-}" != jazzy ]; then
  export AMENT_PREFIX_PATH="$_soilcomp_root/.venv${AMENT_PREFIX_PATH:+:$AMENT_PREFIX_PATH}"
fi
# shellcheck disable=SC1091
source "$_soilcomp_root/install/local_setup.bash"
# The package's executables (soilcomp, the nodes) by name, as `ros2 run soilcomp_ros X` would run.
export PATH="$_soilcomp_root/install/soilcomp_ros/lib/soilcomp_ros:$PATH"
export ROS_AUTOMATIC_DISCOVERY_RANGE="${ROS_AUTOMATIC_DISCOVERY_RANGE:-LOCALHOST}"
unset _soilcomp_root
