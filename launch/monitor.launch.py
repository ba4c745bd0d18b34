"""ros2 launch soilcomp_ros monitor.launch.py: the soilcomp_ros graph.

Arguments: bridges:=true, use_sim_time:=true, namespace:=NS, one_process:=true,
foxglove:=true, discovery:=subnet. Starts the nodes described in config/graph.yaml (the same
description `soilcomp monitor` reads), with DDS discovery on this host only unless
discovery:=subnet or ROS_AUTOMATIC_DISCOVERY_RANGE says otherwise, each in its SROS2 enclave when
ROS_SECURITY_ENABLE=true (docs/security.md). The
bridges are managed (lifecycle) nodes: each is asked to configure once it runs, and to
activate once it reached inactive from configuring; one that fails to configure is logged.
"""
from launch import LaunchDescription
from launch.actions import (
    DeclareLaunchArgument,
    EmitEvent,
    LogInfo,
    OpaqueFunction,
    RegisterEventHandler,
    SetEnvironmentVariable,
)
from launch.events import matches_action
from launch.substitutions import LaunchConfiguration
from launch_ros.actions import LifecycleNode, Node
from launch_ros.event_handlers import OnStateTransition
from launch_ros.events.lifecycle import ChangeState
from lifecycle_msgs.msg import Transition

from soilcomp_ros.graph import (
    DISCOVERY,
    DISCOVERY_VARIABLE,
    PACKAGE,
    enclave_of,
    load_graph,
    security_args,
    set_discovery,
)


def _change_state(node, transition):
    return EmitEvent(event=ChangeState(lifecycle_node_matcher=matches_action(node),
                                       transition_id=transition))


def _bridge(spec, namespace, parameters):
    """Return a bridge as a LifecycleNode, configured at start and activated once inactive."""
    node = LifecycleNode(package=PACKAGE, executable=spec.executable, name=spec.name,
                         namespace=namespace, parameters=parameters, output="screen",
                         ros_arguments=security_args(enclave_of(spec))[1:])
    activate = RegisterEventHandler(OnStateTransition(
        target_lifecycle_node=node, start_state="configuring", goal_state="inactive",
        entities=[_change_state(node, Transition.TRANSITION_ACTIVATE)]))
    report = RegisterEventHandler(OnStateTransition(
        target_lifecycle_node=node, start_state="configuring", goal_state="unconfigured",
        entities=[LogInfo(msg=f"bridge {spec.name} did not configure (see its log)")]))
    return [activate, report, node, _change_state(node, Transition.TRANSITION_CONFIGURE)]


def _nodes(context):
    discovery = LaunchConfiguration("discovery").perform(context)
    if discovery and discovery not in DISCOVERY:
        raise ValueError(f"discovery:={discovery}: one of {', '.join(DISCOVERY)}")
    actions = [SetEnvironmentVariable(DISCOVERY_VARIABLE, set_discovery(discovery or None))]
    use_sim_time = LaunchConfiguration("use_sim_time").perform(context).lower() == "true"
    namespace = LaunchConfiguration("namespace").perform(context)
    one_process = LaunchConfiguration("one_process").perform(context).lower() == "true"
    groups = ["monitor_one_process" if one_process else "monitor"]
    groups += ["foxglove"] if LaunchConfiguration("foxglove").perform(context) == "true" else []
    for spec in load_graph(groups):
        actions.append(Node(package=PACKAGE, executable=spec.executable, name=spec.name or None,
                            namespace=namespace,
                            parameters=[*spec.parameters, {"use_sim_time": use_sim_time}],
                            ros_arguments=security_args(enclave_of(spec))[1:],
                            output="screen"))
    if LaunchConfiguration("bridges").perform(context).lower() == "true":
        for spec in load_graph(["bridges"]):
            actions += _bridge(spec, namespace, [*spec.parameters, {"use_sim_time": use_sim_time}])
    return actions


def generate_launch_description():
    """Return the launch description of the soilcomp_ros graph."""
    return LaunchDescription([
        DeclareLaunchArgument("bridges", default_value="false",
                              description="also start the sensor bridges (live hardware) and "
                                          "bring them up: configure, then activate"),
        DeclareLaunchArgument("use_sim_time", default_value="false",
                              description="follow /clock (bag replay)"),
        DeclareLaunchArgument("one_process", default_value="false",
                              description="run dynamics, stress and comparator in one process "
                                          "on one executor (small tractor computers)"),
        DeclareLaunchArgument("namespace", default_value="",
                              description="namespace of the nodes and their relative topics, "
                                          "e.g. /tractor1"),
        DeclareLaunchArgument("foxglove", default_value="false",
                              description="also serve the graph's topics to Foxglove (a "
                                          "WebSocket on 127.0.0.1:8765, config/params/"
                                          "foxglove.yaml; layout config/foxglove/)"),
        DeclareLaunchArgument("discovery", default_value="",
                              description="DDS discovery: localhost (the default unless "
                                          f"{DISCOVERY_VARIABLE} is set) or subnet"),
        OpaqueFunction(function=_nodes),
    ])
