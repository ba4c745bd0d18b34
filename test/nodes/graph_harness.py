"""Harness of the node tests: soilcomp nodes as processes, a test node talking to them over DDS.

The nodes run as the installed executables with config/params/monitor.yaml (as ``soilcomp
monitor`` starts them, through soilcomp_ros.graph); the test process feeds their input topics and
collects their outputs and /diagnostics in a background executor. ``reference_*`` build the
physics core and the input pipeline from the same YAML files, to check the nodes against.
"""
import math
import signal
import subprocess
import threading
import time
import uuid
from dataclasses import dataclass, field
from pathlib import Path

import yaml
from builtin_interfaces.msg import Time
from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import TwistStamped, WrenchStamped
from rclpy.executors import SingleThreadedExecutor
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, QoSProfile
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import FluidPressure, Imu

from soilcomp_ros.graph import load_graph, node_command, start_process
from soilcomp_ros.msg import (
    Advice,
    CompactionRisk,
    ContactPatches,
    EarthPressureScan,
    SoilMoisture,
    StressProfiles,
    VehicleLoads,
)
from soilcomp_ros.nodes import convert
from soilcomp_ros.physics.loads import Readings
from soilcomp_ros.physics.vehicle import Track
from soilcomp_ros.pipeline.chain import Estimate
from soilcomp_ros.pipeline.params import NODE_PARAMS, build_model, input_limits
from soilcomp_ros.pipeline.readings import ReadingsAssembler

ROOT = Path(__file__).resolve().parents[2]
MONITOR_PARAMS = ROOT / "config" / "params" / "monitor.yaml"
NS = 1_000_000_000

INPUTS = {"/vehicle/imu": Imu, "/vehicle/ground_speed": TwistStamped,
          "/vehicle/hitch_force": WrenchStamped, "/vehicle/tire_pressure": FluidPressure,
          "/soil/earth_pressure": EarthPressureScan, "/soilcomp/contact_patches": ContactPatches,
          "/soilcomp/stress_profiles": StressProfiles, "/soil/moisture": SoilMoisture,
          "/clock": Clock}
OUTPUTS = {"/soilcomp/loads": VehicleLoads, "/soilcomp/contact_patches": ContactPatches,
           "/soilcomp/stress_profiles": StressProfiles, "/soilcomp/risk": CompactionRisk,
           "/soilcomp/gauge_prediction": EarthPressureScan, "/soilcomp/advice": Advice}


def monitor_params(node_name: str) -> dict:
    """Return the parameters monitor.yaml gives ``node_name`` ('/**' merged with its section)."""
    data = yaml.safe_load(MONITOR_PARAMS.read_text())
    values = {p.name: p.default for node in NODE_PARAMS for p in NODE_PARAMS[node]}
    values.update(data["/**"]["ros__parameters"])
    values.update(data.get(node_name, {}).get("ros__parameters", {}))
    return values


def reference_model():
    """Return the CompactionModel the nodes build from monitor.yaml."""
    return build_model(monitor_params("stress"))


def reference_assembler(model) -> ReadingsAssembler:
    """Return a ReadingsAssembler with the dynamics node's limits from monitor.yaml."""
    return ReadingsAssembler(model.vehicle, input_limits(monitor_params("dynamics")))


def stamp(ns: int) -> Time:
    """Return a builtin_interfaces/Time of ``ns`` nanoseconds."""
    return Time(sec=ns // NS, nanosec=ns % NS)


def key(header_stamp) -> tuple:
    """Return a hashable (sec, nanosec) of a header stamp."""
    return header_stamp.sec, header_stamp.nanosec


def node_commands(names, use_sim_time=False, params_files=(), args=()) -> list:
    """Command lines of the named monitor nodes, extra parameter files and -p args appended."""
    specs = {s.name: s for s in load_graph(("monitor",))}
    commands = []
    for name in names:
        command = node_command(specs[name], use_sim_time)
        for file in params_files:
            command += ["--params-file", str(file)]
        for arg in args:
            command += ["-p", arg]
        commands.append(command)
    return commands


def run_node(name, params_files=(), args=(), timeout_s=20.0) -> subprocess.CompletedProcess:
    """Run one node to its end (a node that cannot start); return the finished process."""
    command = node_commands([name], params_files=params_files, args=args)[0]
    return subprocess.run(command, capture_output=True, text=True, timeout=timeout_s)


@dataclass
class Status:
    """One DiagnosticStatus as received: level as int (it arrives as bytes)."""

    name: str
    level: int
    message: str
    values: dict
    stamp_s: float = field(default=math.nan)


class Harness:
    """A test node with publishers on the inputs and subscriptions to the outputs.

    Callbacks run in a background executor thread; received messages accumulate in
    ``received[topic]`` and statuses in ``statuses``.
    """

    def __init__(self, sensor_depth: int = 100):
        self.node = Node(f"graph_test_{uuid.uuid4().hex[:8]}")
        # the graph's own topics as its nodes offer them in a replay: transient-local
        graph_qos = QoSProfile(depth=sensor_depth, durability=DurabilityPolicy.TRANSIENT_LOCAL)
        self.pubs = {topic: self.node.create_publisher(
            cls, topic, graph_qos if topic.startswith("/soilcomp") else sensor_depth)
            for topic, cls in INPUTS.items()}
        self.received = {topic: [] for topic in OUTPUTS}
        self.arrival = {topic: [] for topic in OUTPUTS}
        self.subs = {topic: self.node.create_subscription(cls, topic, self._keep(topic), 1000)
                     for topic, cls in OUTPUTS.items()}
        self.statuses = []
        self.node.create_subscription(DiagnosticArray, "/diagnostics", self._on_diagnostics, 1000)
        self.executor = SingleThreadedExecutor()
        self.executor.add_node(self.node)
        self.thread = threading.Thread(target=self.executor.spin, daemon=True)
        self.thread.start()

    def _keep(self, topic):
        def callback(msg):
            self.arrival[topic].append(time.monotonic())
            self.received[topic].append(msg)
        return callback

    def _on_diagnostics(self, msg):
        stamp_s = msg.header.stamp.sec + msg.header.stamp.nanosec * 1e-9
        for s in msg.status:
            self.statuses.append(Status(s.name, int.from_bytes(s.level, "little"), s.message,
                                        {v.key: v.value for v in s.values}, stamp_s))

    def now_ns(self) -> int:
        """Return the test node's clock (wall time) in ns."""
        return self.node.get_clock().now().nanoseconds

    def clear(self):
        """Forget everything received so far."""
        for topic in OUTPUTS:
            self.received[topic].clear()
            self.arrival[topic].clear()
        self.statuses.clear()

    def stamped(self, topic: str, ns: int) -> list:
        """Return the messages received on ``topic`` stamped ``ns`` (ns since the epoch)."""
        wanted = key(stamp(ns))
        return [m for m in self.received[topic] if key(m.header.stamp) == wanted]

    def wait_stamped(self, topic: str, ns: int, timeout_s=5.0):
        """Wait for the message on ``topic`` stamped ``ns``; return it."""
        self.wait_for(lambda: self.stamped(topic, ns), timeout_s, f"{topic} stamped {ns}")
        return self.stamped(topic, ns)[0]

    def wait_for(self, condition, timeout_s=10.0, what="condition") -> None:
        """Wait until ``condition()`` holds; fail after ``timeout_s`` with ``what`` (or what())."""
        deadline = time.monotonic() + timeout_s
        while not condition():
            assert time.monotonic() < deadline, (
                f"timed out waiting for {what() if callable(what) else what}")
            time.sleep(0.02)

    def wait_matched(self, inputs, outputs, timeout_s=20.0) -> None:
        """Wait until the nodes subscribe to ``inputs`` and publish ``outputs`` (DDS discovery)."""
        def matched():
            return (all(self.pubs[t].get_subscription_count() > 0 for t in inputs)
                    and all(self.subs[t].get_publisher_count() > 0 for t in outputs))
        self.wait_for(matched, timeout_s, f"discovery of {inputs} and {outputs}")
        time.sleep(0.5)    # the nodes' readers match our writers too (best effort loses nothing)

    def counts(self) -> dict:
        """Return how many messages arrived per output topic."""
        return {topic: len(msgs) for topic, msgs in self.received.items()}

    def checks(self, name: str, level=None, contains: str = "") -> list:
        """Statuses named ``name`` (e.g. 'dynamics: imu'), optionally of a level and text."""
        return [s for s in list(self.statuses) if s.name == name
                and (level is None or s.level == level) and contains in s.message]

    def wait_check(self, name, level, contains="", timeout_s=5.0) -> Status:
        """Wait for a status of ``name`` at ``level`` containing ``contains``; return it."""
        self.wait_for(lambda: self.checks(name, level, contains), timeout_s,
                      f"status {name!r} at level {level} containing {contains!r}; got "
                      f"{[(s.level, s.message) for s in self.checks(name)][-5:]}")
        return self.checks(name, level, contains)[-1]

    # --- publishing -------------------------------------------------------------------
    def imu(self, ns, ax, ay, az):
        """Publish an Imu sample (m/s2, gravity included) stamped ``ns``."""
        msg = Imu()
        msg.header.stamp, msg.header.frame_id = stamp(ns), "imu_link"
        msg.linear_acceleration.x, msg.linear_acceleration.y = float(ax), float(ay)
        msg.linear_acceleration.z = float(az)
        self.pubs["/vehicle/imu"].publish(msg)

    def speed(self, ns, mps):
        """Publish a ground speed (m/s) stamped ``ns``."""
        msg = TwistStamped()
        msg.header.stamp, msg.header.frame_id = stamp(ns), "base_link"
        msg.twist.linear.x = float(mps)
        self.pubs["/vehicle/ground_speed"].publish(msg)

    def hitch(self, ns, fx, fz):
        """Publish the implement's force on the tractor (N) stamped ``ns``."""
        msg = WrenchStamped()
        msg.header.stamp, msg.header.frame_id = stamp(ns), "hitch"
        msg.wrench.force.x, msg.wrench.force.z = float(fx), float(fz)
        self.pubs["/vehicle/hitch_force"].publish(msg)

    def tire(self, ns, gear, absolute_pa):
        """Publish the absolute pressure (Pa) of tire ``gear`` stamped ``ns``."""
        msg = FluidPressure(fluid_pressure=float(absolute_pa), variance=0.0)
        msg.header.stamp, msg.header.frame_id = stamp(ns), gear
        self.pubs["/vehicle/tire_pressure"].publish(msg)

    def gauges(self, ns, readings):
        """Publish a gauge scan of readings (gauge_id, depth m, lateral m, stress Pa) at ``ns``."""
        ids, depths, laterals, stress = zip(*readings, strict=True) if readings else ((),) * 4
        nan = [math.nan] * len(ids)
        msg = EarthPressureScan(gauge_ids=list(ids), depths=[float(d) for d in depths],
                                lateral_offsets=[float(y) for y in laterals],
                                stress=[float(s) for s in stress], frequency=nan,
                                temperature=nan)
        msg.header.stamp, msg.header.frame_id = stamp(ns), "gauges"
        self.pubs["/soil/earth_pressure"].publish(msg)

    def moisture(self, ns, depths, suction, water=None):
        """Publish a soil-moisture reading (m, Pa, m^3/m^3; NaN where not measured) at ``ns``."""
        water = [math.nan] * len(depths) if water is None else water
        msg = SoilMoisture(depths=[float(d) for d in depths],
                           matric_suction=[float(h) for h in suction],
                           water_content=[float(w) for w in water])
        msg.header.stamp, msg.header.frame_id = stamp(ns), "probe"
        self.pubs["/soil/moisture"].publish(msg)

    def clock(self, ns):
        """Publish /clock at ``ns``."""
        self.pubs["/clock"].publish(Clock(clock=stamp(ns)))

    def publish(self, topic, msg):
        """Publish a ready message on ``topic``."""
        self.pubs[topic].publish(msg)

    def close(self):
        """Stop the executor and destroy the node."""
        self.executor.shutdown()
        self.thread.join(timeout=5)
        self.node.destroy_node()


SPEED_MPS = 10.0   # m/s: the rear-left tire reaches the seed 000 gauges (30 m) within 4 s
MS = 1_000_000


def imu_value(t):
    """Accelerations (m/s2, gravity included) at t s: slow swings on all axes."""
    return (0.8 * math.sin(2 * math.pi * 0.7 * t), 1.2 * math.sin(2 * math.pi * 0.4 * t + 1.0),
            9.80665 + 0.6 * math.sin(2 * math.pi * 1.3 * t))


def schedule(model, duration_s, gauges=None, speed_mps=SPEED_MPS, imu_start_s=0.3):
    """Time-ordered events (offset ns, kind, values) of every sensor over ``duration_s``.

    IMU values change every sample (they travel in the message that triggers the output);
    hitch force and tire pressures step every 0.5 s and repeat at 10 Hz in between, 50 ms off
    the 10 Hz output grid; gauges (25 Hz) are 10 ms or more off it. The IMU starts at
    ``imu_start_s``, after the first slow samples.
    """
    events = []
    for k in range(round(imu_start_s * 100), round(duration_s * 100)):
        events.append((10 * MS * k, "imu", imu_value(0.01 * k)))
    tires = [g for g in model.vehicle.gears if not isinstance(g, Track)]
    for k in range(int(duration_s * 10)):
        step = k // 5
        events.append((50 * MS + 100 * MS * k, "speed", (speed_mps,)))
        events.append((50 * MS + 100 * MS * k + 1, "hitch",
                       (-(12e3 + 6e3 * (step % 3)), -2.5e3 * (step % 2))))
        for i, gear in enumerate(tires):
            events.append((50 * MS + 100 * MS * k + 2 + i, "tire", (
                gear.name, 101325.0 + gear.inflation_pa * (1 + 0.08 * ((step + i) % 3 - 1)))))
    for k in range(int(duration_s * 25) if gauges else 0):
        scan = [(s.calibration.gauge_id, s.calibration.depth_m, s.calibration.lateral_m,
                 40e3 + 1e3 * k + 7e3 * i) for i, s in enumerate(gauges)]
        events.append((10 * MS + 40 * MS * k, "gauges", (scan,)))
    return sorted(events, key=lambda e: e[0])


def run(harness, events, start_ns, clock=False, on_event=None) -> int:
    """Publish ``events`` in real time stamped from ``start_ns``; return the last stamp (ns).

    With ``clock``, /clock is published at each IMU stamp; ``on_event(ns, kind, values)`` is
    called after each publication (a reference fed the same samples).
    """
    def publish(event):
        offset, kind, values = event
        ns = start_ns + offset
        if clock and kind == "imu":
            harness.clock(ns)
        getattr(harness, kind)(ns, *values)
        if on_event is not None:
            on_event(ns, kind, values)
    play(events, publish)
    return start_ns + events[-1][0]


def play(events, publish, start_wall_s=None):
    """Call ``publish(event)`` for time-ordered events (offset_ns, ...) at their wall times."""
    start = time.monotonic() if start_wall_s is None else start_wall_s
    for event in events:
        delay = start + event[0] / NS - time.monotonic()
        if delay > 0:
            time.sleep(delay)
        publish(event)


class NodeProcesses:
    """Monitor nodes started as their own processes; output kept in a log file per node."""

    def __init__(self, names, log_dir: Path, use_sim_time=False, params_files=(), args=()):
        self.names = list(names)
        self.logs = [log_dir / f"{name}.log" for name in self.names]
        self.processes = []
        for command, log in zip(node_commands(self.names, use_sim_time, params_files, args),
                                self.logs, strict=True):
            with open(log, "w") as out:
                self.processes.append(start_process(command, stdout=out,
                                                    stderr=subprocess.STDOUT))

    def alive(self) -> bool:
        """Return whether every node is still running."""
        return all(p.poll() is None for p in self.processes)

    def output(self, stacks: bool = False) -> str:
        """Return what the nodes printed so far (first, with ``stacks``, their threads' stacks)."""
        if stacks:
            for process in self.processes:
                if process.poll() is None:
                    process.send_signal(signal.SIGUSR1)
            time.sleep(1.0)
        return "\n".join(f"--- {n}\n{log.read_text()}" for n, log in
                         zip(self.names, self.logs, strict=True))

    def stop(self) -> list:
        """Interrupt the nodes; return their exit codes."""
        from soilcomp_ros.graph import stop_nodes

        return stop_nodes(self.processes)


def instant_patches(model, ns, degraded="", accel_y=0.8):
    """Return (ContactPatches message stamped ``ns``, physics patches) of one working instant."""
    readings = Readings(speed_mps=1.7, accel_x_mps2=0.4, accel_y_mps2=accel_y,
                        drawbar_force_n=15e3,
                        inflation_pa={g.name: g.inflation_pa for g in model.vehicle.gears})
    loads, patches = model.loads_and_patches(readings)
    estimate = Estimate(ns / NS, loads, patches, readings.inflation_pa, degraded)
    msg = convert.patches_msg(convert.header(0.0, "base_footprint"), model.vehicle, estimate)
    msg.header.stamp = stamp(ns)
    return msg, patches
