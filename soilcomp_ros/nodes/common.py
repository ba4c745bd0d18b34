"""What every soilcomp_ros node shares: parameter specs, diagnostics, QoS, time and main()."""
import argparse
import faulthandler
import math
import signal
import sys

import rclpy
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from rclpy.exceptions import ParameterException
from rclpy.executors import ExternalShutdownException
from rclpy.node import Node
from rclpy.qos import HistoryPolicy, QoSProfile, ReliabilityPolicy, qos_profile_sensor_data
from rclpy.signals import SignalHandlerOptions
from rclpy.utilities import remove_ros_args

from soilcomp_ros.graph import interrupt_on_signals, use_dds_profile
from soilcomp_ros.nodes.executor import freeze_startup_heap, make_executor, spin_once
from soilcomp_ros.pipeline.params import Param, build_model

#: QoS of subscriptions to sensor topics: sensor-data QoS (REP 2003: best effort accepts
#: reliable publishers) with a deeper queue than its 5, because a collector's scan arrives
#: as a burst of one message per gauge (nine at once in seed 000's set-up).
SENSOR_QOS = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=100,
                        reliability=ReliabilityPolicy.BEST_EFFORT,
                        durability=qos_profile_sensor_data.durability)
#: Depth of the reliable publishers and subscriptions between the package's own nodes.
GRAPH_QOS_DEPTH = 50
#: Replay without loss: reliable, keep-all; a slow node holds the graph back, drops nothing.
LOSSLESS_QOS = QoSProfile(history=HistoryPolicy.KEEP_ALL, reliability=ReliabilityPolicy.RELIABLE)

#: Diagnostic levels as ints (the message constants are bytes in Python; publish() encodes).
OK, WARN, ERROR, STALE = (int.from_bytes(level, "little") for level in (
    DiagnosticStatus.OK, DiagnosticStatus.WARN, DiagnosticStatus.ERROR, DiagnosticStatus.STALE))


#: Order of the levels when the worst of a period is kept (STALE's value is above ERROR's).
_RANK = {OK: 0, WARN: 1, STALE: 2, ERROR: 3}

LOSSLESS = Param("lossless", False,
                 "reliable keep-all QoS on every topic (bag replay as fast as possible): a slow "
                 "node then delays the graph instead of losing messages")


def qos_profiles(lossless: bool) -> tuple:
    """Return the (sensor subscription, graph topic) QoS for live use or lossless replay."""
    return (LOSSLESS_QOS, LOSSLESS_QOS) if lossless else (SENSOR_QOS, GRAPH_QOS_DEPTH)


def declare(node, params) -> dict:
    """Declare ``params`` (sequence of Param) on ``node``; return their values by name."""
    values = {}
    for param in params:
        values[param.name] = node.declare_parameter(
            param.name, param.default, param.descriptor()).value
    return values


class ModelNode(Node):
    """A node of the estimation chain: its declared parameters, QoS, physics model, diagnostics.

    Parameters
    ----------
    name : str
        Node name.
    params : sequence of Param
        The node's parameters; MODEL_PARAMS and LOSSLESS among them.

    Attributes
    ----------
    params : dict
        The parameter values by name.
    sensor_qos, graph_qos
        QoS of the sensor subscriptions and of the graph's own topics (:func:`qos_profiles`).
    model : CompactionModel
        The physics core the parameters describe.
    diagnostics : Diagnostics
        The node's /diagnostics, hardware id the vehicle's name.
    """

    def __init__(self, name: str, params) -> None:
        super().__init__(name)
        self.params = declare(self, params)
        self.sensor_qos, self.graph_qos = qos_profiles(self.params["lossless"])
        self.model = build_model(self.params)
        self.diagnostics = Diagnostics(self, self.model.vehicle.name)


def stamp_seconds(stamp) -> float:
    """Return a builtin_interfaces/Time as seconds (float)."""
    return stamp.sec + stamp.nanosec * 1e-9


class Diagnostics:
    """Publishes the node's checks on /diagnostics, once a second and on every escalation.

    Each check reports the worst status it had since the last publication, so that a bad
    sample followed by good ones is still seen; a rise in level is published at once. An ERROR
    counts as worse than a STALE: a rejected sample names its reason, a silence does not.

    Parameters
    ----------
    node : rclpy.node.Node
        The node reporting.
    hardware_id : str
        Hardware or data source the checks are about.
    """

    def __init__(self, node, hardware_id: str = "soilcomp_ros"):
        self._node = node
        self._hardware_id = hardware_id
        self._current = {}
        self._latched = {}
        self._publisher = node.create_publisher(DiagnosticArray, "/diagnostics", 10)
        node.create_timer(1.0, self.publish)

    def set(self, check: str, level: int, message: str, **values) -> None:
        """Set the status of ``check`` (level OK/WARN/ERROR/STALE, message, key values).

        A value may be a callable of no arguments: it is called at each publication (a
        figure that changes with every sample, read only when it is published).
        """
        status = (level, message, values)
        self._current[check] = status
        latched = self._latched.get(check)
        rank = _RANK[level]
        if latched is None or rank >= _RANK[latched[0]]:
            self._latched[check] = status
        if latched is None or rank > _RANK[latched[0]]:
            self.publish()
            # one call site per severity: rclpy refuses two severities from one line
            if level == WARN:
                self._node.get_logger().warning(f"{check}: {message}")
            elif level > WARN:
                self._node.get_logger().error(f"{check}: {message}")

    def level(self) -> int:
        """Return the worst current level of all checks."""
        return max((level for level, _, _ in self._current.values()), default=OK)

    def publish(self) -> None:
        """Publish every check as one DiagnosticStatus, then start a new period."""
        array = DiagnosticArray()
        array.header.stamp = self._node.get_clock().now().to_msg()
        prefix = self._node.get_fully_qualified_name().lstrip("/")
        for check, (level, message, values) in self._latched.items():
            status = DiagnosticStatus(level=bytes([level]), name=f"{prefix}: {check}",
                                      message=message, hardware_id=self._hardware_id)
            status.values = [KeyValue(key=k, value=_format(v() if callable(v) else v))
                             for k, v in values.items()]
            array.status.append(status)
        self._publisher.publish(array)
        self._latched = dict(self._current)


def _format(value) -> str:
    if isinstance(value, float):
        return "nan" if math.isnan(value) else f"{value:.6g}"
    return str(value)


def node_main(node_factory, description: str, params=(), topics=(), argv=None) -> int:
    """Run a node: ``--help`` lists its topics and parameters; otherwise spin until shut down.

    Parameters
    ----------
    node_factory : callable
        Builds the node once rclpy is initialised.
    description : str
        What the node does, for ``--help``.
    params : sequence of Param
        The node's parameters, listed by ``--help``.
    topics : sequence of str
        Lines describing subscribed and published topics, for ``--help``.
    argv : list of str, optional
        Command line (default ``sys.argv``), ROS arguments after ``--ros-args``.
    """
    argv = sys.argv if argv is None else argv
    epilog = "topics:\n" + "\n".join(f"  {t}" for t in topics)
    epilog += "\n\nparameters (set with --ros-args -p name:=value or --params-file FILE):\n"
    epilog += "\n".join(p.help_line() for p in params)
    parser = argparse.ArgumentParser(description=description, epilog=epilog,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.parse_args(remove_ros_args(argv)[1:])
    # SIGINT and SIGTERM interrupt the start as KeyboardInterrupt (set explicitly: a process
    # started in the background inherits SIGINT ignored), then end the spin between callbacks.
    use_dds_profile()        # before init: a sample lost in transport is repaired in ms
    rclpy.init(args=argv, signal_handler_options=SignalHandlerOptions.NO)
    interrupt_on_signals()
    # `kill -USR1 <pid>` prints where every thread of a node that seems stuck is
    faulthandler.register(signal.SIGUSR1, all_threads=True)
    node = None
    try:
        node = node_factory()
        # the first log call of a process maps every loaded module to its file (rclpy finds
        # its caller with inspect): 0.2 s, spent here and not at the first WARN of the run
        node.get_logger().info("started")
        freeze_startup_heap()
        _spin_until_signalled(node)
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    except (ValueError, ParameterException, OSError) as err:   # config and parameters
        if node is not None:
            raise
        print(f"{parser.prog}: cannot start: {err}", file=sys.stderr)
        return 2
    finally:
        if node is not None:
            node.destroy_node()
        rclpy.try_shutdown()
    return 0


def _spin_until_signalled(node) -> None:
    """Spin ``node`` until SIGINT or SIGTERM.

    The signal only sets a flag: an exception raised by the handler in the middle of taking a
    message comes out of rclpy as a RuntimeError (pybind11 cannot convert the message) and
    would crash the node on a plain Ctrl-C. The spin returns at least every 0.2 s to look at
    the flag (under use_sim_time with /clock stopped no timer would end a wait); after an idle
    spin it takes what the executor left queued (:mod:`soilcomp_ros.nodes.executor`).
    """
    signalled = []

    def request_stop(signum, frame):
        signalled.append(signum)

    for signum in (signal.SIGINT, signal.SIGTERM):
        signal.signal(signum, request_stop)
    executor = make_executor(node)
    executor.add_node(node)
    late = 0
    try:
        while not signalled and rclpy.ok():
            taken = spin_once(executor, node)
            if taken:
                late += taken
                node.get_logger().warning(
                    f"{taken} messages were still queued after an idle spin and are handled "
                    f"late ({late} so far): the executor missed their arrival")
    finally:
        executor.shutdown()
