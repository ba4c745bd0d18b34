# soilcomp_ros on ROS 2 Jazzy, built the apt way: rosdep installs what package.xml declares,
# pip what rosdep lacks (requirements/not-in-rosdep.txt), colcon builds the package.
#   docker build -t soilcomp_ros .
#   docker run --rm --net=host soilcomp_ros                      # the estimation chain
#   docker run --rm --net=host soilcomp_ros bridges:=true        # with the sensor bridges
# Launch arguments given to `docker run` go to monitor.launch.py (README, "Deployment").
FROM ros:jazzy-ros-base

ENV PIP_BREAK_SYSTEM_PACKAGES=1 \
    PIP_DISABLE_PIP_VERSION_CHECK=1
WORKDIR /ws

# Dependencies first, from the package manifest alone, so that a code change rebuilds only
# the last layers.
COPY package.xml src/soilcomp_ros/package.xml
COPY requirements/not-in-rosdep.txt src/soilcomp_ros/requirements/not-in-rosdep.txt
RUN apt-get update \
    && apt-get install -y --no-install-recommends python3-pip \
    && rosdep update --rosdistro jazzy \
    && rosdep install --from-paths src --ignore-src --rosdistro jazzy -y \
    && pip install --no-cache-dir -r src/soilcomp_ros/requirements/not-in-rosdep.txt \
    && rm -rf /var/lib/apt/lists/*

COPY . src/soilcomp_ros
RUN . /opt/ros/jazzy/setup.sh \
    && colcon build --packages-select soilcomp_ros \
    && rm -rf build log

# ros2 launch stops the nodes on SIGINT (docker stop sends it, see STOPSIGNAL)
STOPSIGNAL SIGINT
ENTRYPOINT ["/bin/bash", "-c", ". /ws/install/setup.bash && exec ros2 launch soilcomp_ros monitor.launch.py \"$@\"", "--"]
