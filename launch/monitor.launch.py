"""ros2 launch soilcomp_ros monitor.launch.py [bridges:=true] [use_sim_time:=true].

Starts the nodes described in config/graph.yaml (the same description `soilcomp monitor` reads).
"""
from launch import LaunchDescription
from launch.actions import DeclareLaunchArgument, OpaqueFunction
from launch.substitutions import LaunchConfiguration
from launch_ros.actions import Node

from soilcomp_ros.graph import PACKAGE, load_graph


def _nodes(context):
    groups = ["monitor"]
    if LaunchConfiguration("bridges").perform(context).lower() == "true":
        groups.append("bridges")
    use_sim_time = LaunchConfiguration("use_sim_time").perform(context).lower() == "true"
    return [Node(package=PACKAGE, executable=spec.executable, name=spec.name,
                 parameters=[*spec.parameters, {"use_sim_time": use_sim_time}], output="screen")
            for spec in load_graph(groups)]


def generate_launch_description():
    """Return the launch description of the soilcomp_ros graph."""
    return LaunchDescription([
        DeclareLaunchArgument("bridges", default_value="false",
                              description="also start the sensor bridges (live hardware)"),
        DeclareLaunchArgument("use_sim_time", default_value="false",
                              description="follow /clock (bag replay)"),
        OpaqueFunction(function=_nodes),
    ])
