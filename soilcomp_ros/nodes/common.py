"""What every soilcomp_ros node shares: topics, QoS, parameters, /diagnostics and main()."""
from __future__ import annotations

import argparse
import math
import sys
from collections.abc import Callable
from dataclasses import dataclass

import rclpy
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from rcl_interfaces.msg import SetParametersResult
from rclpy.exceptions import ParameterException
from rclpy.executors import SingleThreadedExecutor
from rclpy.qos import (
    DurabilityPolicy,
    HistoryPolicy,
    QoSProfile,
    ReliabilityPolicy,
    qos_profile_sensor_data,
)
from rclpy.signals import SignalHandlerOptions
from rclpy.task import Future
from rclpy.utilities import remove_ros_args

from soilcomp_ros.graph import call_on_stop_signal
from soilcomp_ros.pipeline.health import ERROR, OK, STALE, WARN, Status

__all__ = ["OK", "WARN", "ERROR", "STALE", "Status", "Topic", "Diagnostics", "declare",
           "node_main", "qos_profiles", "DynamicParams"]

#: QoS of subscriptions to sensor topics: sensor-data QoS (REP 2003: best effort accepts
#: reliable publishers) with a deeper queue than its 5.
SENSOR_QOS = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=100,
                        reliability=ReliabilityPolicy.BEST_EFFORT,
                        durability=qos_profile_sensor_data.durability)
#: Depth of the reliable publishers and subscriptions between the package's own nodes.
GRAPH_QOS_DEPTH = 50
#: Replay without loss: reliable, keep-all; a slow node holds the graph back, drops nothing.
LOSSLESS_QOS = QoSProfile(history=HistoryPolicy.KEEP_ALL, reliability=ReliabilityPolicy.RELIABLE)
#: Replay without loss between the graph's own nodes: also transient-local, so that a reader
#: that a writer has not matched yet when the first samples go (discovery is per pair of
#: processes) still gets them; the writer keeps the last LOSSLESS_HISTORY for it, more than a
#: replay lets the graph fall behind (bag.replay.FAST_LEAD).
LOSSLESS_HISTORY = 200
LOSSLESS_GRAPH_PUB_QOS = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=LOSSLESS_HISTORY,
                                    reliability=ReliabilityPolicy.RELIABLE,
                                    durability=DurabilityPolicy.TRANSIENT_LOCAL)
LOSSLESS_GRAPH_SUB_QOS = QoSProfile(history=HistoryPolicy.KEEP_ALL,
                                    reliability=ReliabilityPolicy.RELIABLE,
                                    durability=DurabilityPolicy.TRANSIENT_LOCAL)
DIAGNOSTICS_TOPIC = "/diagnostics"
DIAGNOSTICS_PERIOD_S = 1.0


def qos_profiles(lossless: bool) -> tuple:
    """Return the QoS of (sensor subscriptions, graph publishers, graph subscriptions).

    Live: sensor-data QoS for sensors, reliable depth GRAPH_QOS_DEPTH between the nodes.
    Lossless (a replay): every topic reliable and keep-all; the graph's own topics also
    transient-local (see LOSSLESS_GRAPH_PUB_QOS).
    """
    if lossless:
        return LOSSLESS_QOS, LOSSLESS_GRAPH_PUB_QOS, LOSSLESS_GRAPH_SUB_QOS
    return SENSOR_QOS, GRAPH_QOS_DEPTH, GRAPH_QOS_DEPTH


@dataclass(frozen=True)
class Topic:
    """A topic a node subscribes to (``"in"``) or publishes (``"out"``), for ``--help``.

    ``name`` is relative (it follows the node's namespace) except ``/diagnostics``;
    ``condition`` names the parameter that must be set (non-empty) for the node to use it.
    """

    direction: str
    name: str
    type: type
    meaning: str
    condition: str = ""

    def help_line(self) -> str:
        """Return one line for ``--help``."""
        module = self.type.__module__.split(".")[0]
        condition = f" (with {self.condition} set)" if self.condition else ""
        return (f"  {self.direction:3s} {self.name} {module}/{self.type.__name__}: "
                f"{self.meaning}{condition}")


DIAGNOSTICS = Topic("out", DIAGNOSTICS_TOPIC, DiagnosticArray,
                    "the node's checks (OK/WARN/ERROR/STALE with reasons)")


def declare(node, params) -> dict:
    """Declare ``params`` (Param entries of the table) on ``node``; return values by name.

    Raises
    ------
    ValueError
        A value (from a parameter file or ``-p``) is not valid for its parameter.
    """
    values = {}
    for param in params:
        value = node.declare_parameter(param.name, param.default, param.descriptor()).value
        problem = param.check(value)
        if problem:
            raise ValueError(problem)
        values[param.name] = value
    return values


class DynamicParams:
    """Validates run-time parameter changes against the table, then hands them to ``apply``.

    ``apply(values)`` gets every dynamic parameter's new value by name and raises ValueError
    to refuse them (for checks beyond the table's, e.g. a depth outside the profiles).
    """

    def __init__(self, node, params, values: dict, apply: Callable[[dict], None]) -> None:
        self._params = {p.name: p for p in params}
        self._values = values
        self._apply = apply
        node.add_on_set_parameters_callback(self._on_set)

    def _on_set(self, parameters) -> SetParametersResult:
        changed = {}
        for parameter in parameters:
            spec = self._params.get(parameter.name)
            if spec is None:
                continue                             # use_sim_time and the like
            problem = spec.check(parameter.value)
            if problem:
                return SetParametersResult(successful=False, reason=problem)
            changed[parameter.name] = parameter.value
        if not changed:
            return SetParametersResult(successful=True)
        values = {**self._values, **changed}
        try:
            self._apply(values)
        except ValueError as err:
            return SetParametersResult(successful=False, reason=str(err))
        self._values.update(changed)
        return SetParametersResult(successful=True)


def unknown_parameters(node) -> list[str]:
    """Return the parameters set for ``node`` (a parameter file, ``-p``) that it does not have.

    Names another soilcomp_ros node has are left out: a shared file section (``/**``) sets
    them for every node that reads it.
    """
    from soilcomp_ros.pipeline.params import NODE_PARAMS

    ours = {p.name for params in NODE_PARAMS.values() for p in params}
    overrides = node._parameter_overrides   # rclpy keeps the file's and -p values here
    return sorted(name for name in overrides if not node.has_parameter(name)
                  and name not in ours and not name.startswith("qos_overrides."))


class Diagnostics:
    """Publishes a node's checks on /diagnostics once a second (node clock), as diagnostic_updater.

    Each check is a callable returning a :class:`Status`, evaluated at every publication.
    A check that gets worse is logged once (WARN or ERROR) with its message. Created once the
    node has declared its parameters, it has a check ``parameters``: WARN (and a log line)
    naming the parameters set for the node that no soilcomp_ros node has (a misspelt name in
    a parameter file or ``-p``), which are ignored.

    Parameters
    ----------
    node : rclpy.node.Node
        The node reporting.
    hardware_id : str
        Hardware or data source the checks are about.
    """

    def __init__(self, node, hardware_id: str = "soilcomp_ros") -> None:
        self._node = node
        self.hardware_id = hardware_id
        self._checks: dict[str, Callable[[], Status]] = {}
        self._levels: dict[str, int] = {}
        self._publisher = node.create_publisher(DiagnosticArray, DIAGNOSTICS_TOPIC, 10)
        node.create_timer(DIAGNOSTICS_PERIOD_S, self.publish)
        unknown = unknown_parameters(node)
        if unknown:
            message = (f"unknown parameter(s) {', '.join(unknown)}: ignored (no soilcomp_ros "
                       "node has them; misspelt?)")
            self.set("parameters", WARN, message, unknown=", ".join(unknown))
            self._levels["parameters"] = WARN        # logged now, not at the first publication
            node.get_logger().warning(f"parameters: {message}")
        else:
            self.set("parameters", OK, "every parameter set is known")

    def add(self, check: str, status: Callable[[], Status]) -> None:
        """Add ``check``, whose status ``status()`` gives at each publication."""
        self._checks[check] = status

    def set(self, check: str, level: int, message: str, **values) -> None:
        """Set ``check`` to a fixed status until it is set again."""
        status = Status(level, message, values)
        self._checks[check] = lambda: status

    def publish(self) -> None:
        """Publish every check as one DiagnosticStatus."""
        array = DiagnosticArray()
        array.header.stamp = self._node.get_clock().now().to_msg()
        prefix = self._node.get_fully_qualified_name().lstrip("/")
        for check, evaluate in self._checks.items():
            status = evaluate()
            array.status.append(DiagnosticStatus(
                level=bytes([status.level]), name=f"{prefix}: {check}", message=status.message,
                hardware_id=self.hardware_id,
                values=[KeyValue(key=k, value=_format(v)) for k, v in status.values.items()]))
            self._log(check, status)
        self._publisher.publish(array)

    def _log(self, check: str, status: Status) -> None:
        before = self._levels.get(check, OK)
        self._levels[check] = status.level
        if status.level <= before or status.level == STALE:
            return
        # one call site per severity: rclpy refuses two severities from one line
        if status.level == WARN:
            self._node.get_logger().warning(f"{check}: {status.message}")
        else:
            self._node.get_logger().error(f"{check}: {status.message}")


def _format(value) -> str:
    if isinstance(value, float):
        return "nan" if math.isnan(value) else f"{value:.6g}"
    return str(value)


def help_text(node_classes, description: str) -> argparse.ArgumentParser:
    """Return the ``--help`` parser of node classes (their TOPICS and PARAMS)."""
    epilog = ""
    for node_class in node_classes:
        title = f" of {node_class.NAME}" if len(node_classes) > 1 else ""
        epilog += f"topics{title}:\n" + "\n".join(t.help_line() for t in node_class.TOPICS)
        epilog += (f"\n\nparameters{title} (set with --ros-args -p name:=value or "
                   "--params-file FILE):\n")
        epilog += "\n".join(p.help_line() for p in node_class.PARAMS) + "\n\n"
    return argparse.ArgumentParser(description=description, epilog=epilog.rstrip(),
                                   formatter_class=argparse.RawDescriptionHelpFormatter)


def node_main(node_classes, argv=None, description: str | None = None) -> int:
    """Run node classes in one process on one executor: ``--help`` lists topics and parameters.

    ``node_classes`` is one class or a sequence of them; each has ``TOPICS`` (Topic) and
    ``PARAMS`` (Param), and its module docstring describes it (or ``description``). Ctrl-C
    and SIGTERM end the process with 0; a bad parameter or ROS argument with 2 and one line.

    rclpy's own signal handlers are not installed: they shut the context down from another
    thread while this one may be inside rclpy (taking a message, destroying a node), which
    crashes now and then. A signal completes a future the executor spins on instead, and the
    nodes are destroyed (the map node writes its outputs) before the context is shut down.
    """
    if isinstance(node_classes, type):
        node_classes = (node_classes,)
    argv = sys.argv if argv is None else argv
    parser = help_text(node_classes, description or sys.modules[
        node_classes[0].__module__].__doc__)
    try:
        parser.parse_args(remove_ros_args(argv)[1:])
        stop = Future()
        call_on_stop_signal(stop.set_result)
        rclpy.init(args=argv, signal_handler_options=SignalHandlerOptions.NO)
    except RuntimeError as err:          # rcl refuses the ROS arguments (a bad params file)
        print(f"{parser.prog}: cannot start: {str(err).split(', at ')[0]}", file=sys.stderr)
        return 2
    nodes = []
    executor = SingleThreadedExecutor()
    try:
        for node_class in node_classes:
            nodes.append(node_class())
            executor.add_node(nodes[-1])
            # the first log call of a process maps every loaded module to its file (rclpy
            # finds its caller with inspect): 0.2 s, spent here and not at the first WARN
            nodes[-1].get_logger().info("started")
        executor.spin_until_future_complete(stop)
    except (ValueError, ParameterException, OSError) as err:   # config and parameters
        if len(nodes) == len(node_classes):
            raise
        print(f"{parser.prog}: cannot start: {err}", file=sys.stderr)
        return 2
    finally:
        executor.shutdown()
        for node in nodes:
            node.destroy_node()
        rclpy.try_shutdown()
    return 0
