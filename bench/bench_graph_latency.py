"""End-to-end latency, CPU and memory of the live graph over real DDS (run as a script).

The estimation nodes (config/graph.yaml's monitor group: dynamics, stress, comparator, map,
advisor) run as their own processes (as ``soilcomp monitor`` starts them,
config/params/monitor.yaml); this process feeds IMU at 100 Hz, nine gauges at
25 Hz, tire pressure, hitch force and ground speed at 10 Hz, and times each IMU message to the
CompactionRisk it causes (matched by header stamp; the dynamics node publishes at 10 Hz of
sample time, so one IMU sample in ten causes one). Beside it, in the same run, three bare
rclpy relay processes republish an Imu message along a chain of the same number of DDS hops
(here -> relay -> relay -> relay -> here), at the same 10 Hz.

    python bench/bench_graph_latency.py [--duration 25] [--profile DIR] [--node-env N=V]

CPU is the processes' utime + stime from /proc/<pid>/stat over the measured window, as % of
one core; memory is each node's peak RSS (VmHWM in /proc/<pid>/status). Targets: latency p50
<= 2.5 x and p99 <= 3 x the relay chain's (both on rclpy's stock SingleThreadedExecutor),
CPU of the graph <= 25 % of one core at these live rates, RSS <= 150 MB per node.
``--one-process`` runs the nodes in one process (estimation_graph); ``--compare-without
advisor`` measures the graph again without the advisor and prints both latencies side by side
(the advice must not delay the verdict).
"""
import argparse
import math
import os
import subprocess
import sys
import threading
import time
from pathlib import Path

RELAY_TOPICS = [f"/bench/relay{i}" for i in range(4)]
TARGETS = {"p50_ratio": 2.5, "p99_ratio": 3.0, "cpu_pct": 25.0, "rss_mb": 150.0}
SPEED_MPS = 1.67            # 6 km/h: the rear-left tire passes the gauges (30 m) in the run
CLK_TCK = os.sysconf("SC_CLK_TCK")
LOAD_BEFORE = "?"


def relay_main(source: str, target: str) -> int:
    """Republish every Imu from ``source`` on ``target`` and nothing else (one DDS hop)."""
    import rclpy
    from rclpy.executors import ExternalShutdownException
    from rclpy.node import Node
    from rclpy.qos import qos_profile_sensor_data
    from sensor_msgs.msg import Imu

    rclpy.init()
    node = Node(f"bench_relay_{target.rsplit('relay', 1)[-1]}")
    # the same QoS as the graph: sensor QoS from the feeder, reliable depth 50 between nodes
    qos_in = qos_profile_sensor_data if source == RELAY_TOPICS[0] else 50
    publisher = node.create_publisher(Imu, target, 50)
    node.create_subscription(Imu, source, publisher.publish, qos_in)
    try:
        rclpy.spin(node)
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    finally:
        node.destroy_node()
        rclpy.try_shutdown()
    return 0


def cpu_ticks(pid: int) -> int:
    """Return utime + stime of a process, clock ticks."""
    fields = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()
    return int(fields[11]) + int(fields[12])


def peak_rss_mb(pid: int) -> float:
    """Return the peak resident set size (VmHWM) of a process, MB."""
    for line in Path(f"/proc/{pid}/status").read_text().splitlines():
        if line.startswith("VmHWM:"):
            return int(line.split()[1]) / 1024.0
    return math.nan


def percentile(values, q: float) -> float:
    """Return the q-th percentile (0-100) of ``values`` (linear interpolation)."""
    import numpy as np

    return float(np.percentile(values, q)) if len(values) else math.nan


class Feeder:
    """The bench node: publishes the sensors and the relay chain, times what comes back."""

    def __init__(self, model, layout, hops=False):
        from geometry_msgs.msg import TwistStamped, WrenchStamped
        from rclpy.executors import SingleThreadedExecutor
        from rclpy.node import Node
        from sensor_msgs.msg import FluidPressure, Imu

        from soilcomp_ros.msg import CompactionRisk, EarthPressureScan

        self.Imu, self.TwistStamped, self.WrenchStamped = Imu, TwistStamped, WrenchStamped
        self.FluidPressure, self.EarthPressureScan = FluidPressure, EarthPressureScan
        self.node = Node("bench_feeder")
        pub = self.node.create_publisher
        self.imu_pub = pub(Imu, "/vehicle/imu", 50)
        self.speed_pub = pub(TwistStamped, "/vehicle/ground_speed", 50)
        self.hitch_pub = pub(WrenchStamped, "/vehicle/hitch_force", 50)
        self.tire_pub = pub(FluidPressure, "/vehicle/tire_pressure", 50)
        self.gauge_pub = pub(EarthPressureScan, "/soil/earth_pressure", 50)
        self.relay_pub = pub(Imu, RELAY_TOPICS[0], 50)
        self.tires = [g for g in model.vehicle.gears if hasattr(g, "tire")]
        self.gauges = [s.calibration for s in layout.sites]
        self.sent = {}                      # stamp key -> perf_counter at publication
        self.relay_sent = {}
        self.risk_latency, self.relay_latency = [], []
        self.risks = self.relays = 0
        self.measuring = False
        self.node.create_subscription(CompactionRisk, "/soilcomp/risk", self._on_risk, 50)
        self.node.create_subscription(Imu, RELAY_TOPICS[-1], self._on_relay, 50)
        self.arrivals = {"/soilcomp/contact_patches": {}, "/soilcomp/stress_profiles": {}}
        if hops:
            from soilcomp_ros.msg import ContactPatches, StressProfiles

            for topic, cls in (("/soilcomp/contact_patches", ContactPatches),
                               ("/soilcomp/stress_profiles", StressProfiles)):
                self.node.create_subscription(cls, topic, self._arrival(topic), 50)
        self.hop_ms = {"IMU -> ContactPatches": [], "ContactPatches -> StressProfiles": [],
                       "StressProfiles -> CompactionRisk": []}
        self.executor = SingleThreadedExecutor()
        self.executor.add_node(self.node)
        self.thread = threading.Thread(target=self.executor.spin, daemon=True)
        self.thread.start()

    def _arrival(self, topic):
        def callback(msg):
            self.arrivals[topic][(msg.header.stamp.sec, msg.header.stamp.nanosec)] = \
                time.perf_counter()
        return callback

    def _on_risk(self, msg):
        now = time.perf_counter()
        self.risks += 1
        stamp = (msg.header.stamp.sec, msg.header.stamp.nanosec)
        sent = self.sent.pop(stamp, None)
        if sent is not None and self.measuring:
            self.risk_latency.append(now - sent)
            patches = self.arrivals["/soilcomp/contact_patches"].pop(stamp, None)
            profiles = self.arrivals["/soilcomp/stress_profiles"].pop(stamp, None)
            if patches is not None and profiles is not None:
                for name, t0, t1 in (("IMU -> ContactPatches", sent, patches),
                                     ("ContactPatches -> StressProfiles", patches, profiles),
                                     ("StressProfiles -> CompactionRisk", profiles, now)):
                    self.hop_ms[name].append(1e3 * (t1 - t0))

    def _on_relay(self, msg):
        now = time.perf_counter()
        self.relays += 1
        sent = self.relay_sent.pop((msg.header.stamp.sec, msg.header.stamp.nanosec), None)
        if sent is not None and self.measuring:
            self.relay_latency.append(now - sent)

    def _header(self, msg, ns, frame):
        msg.header.stamp.sec, msg.header.stamp.nanosec = ns // 10**9, ns % 10**9
        msg.header.frame_id = frame
        return msg

    def tick(self, k: int, t_s: float) -> None:
        """Publish what is due at the k-th 10 ms tick (t_s s since the start)."""
        ns = self.node.get_clock().now().nanoseconds
        stamp = (ns // 10**9, ns % 10**9)
        if k % 10 == 5:
            speed = self._header(self.TwistStamped(), ns, "gnss_link")
            speed.twist.linear.x = SPEED_MPS
            self.speed_pub.publish(speed)
            hitch = self._header(self.WrenchStamped(), ns, "hitch")
            hitch.wrench.force.x = -(15e3 + 3e3 * math.sin(0.7 * t_s))
            self.hitch_pub.publish(hitch)
            for i, tire in enumerate(self.tires):
                self.tire_pub.publish(self._header(self.FluidPressure(
                    fluid_pressure=101325.0 + tire.inflation_pa * (1 + 0.02 * math.sin(t_s + i)),
                    variance=0.0), ns, tire.frame_id))
        if k % 4 == 1:
            n = len(self.gauges)
            self.gauge_pub.publish(self._header(self.EarthPressureScan(
                gauge_ids=[c.gauge_id for c in self.gauges],
                depths=[c.depth_m for c in self.gauges],
                lateral_offsets=[c.lateral_m for c in self.gauges],
                stress=[30e3 + 1e3 * i for i in range(n)], frequency=[math.nan] * n,
                temperature=[math.nan] * n), ns, "gauges"))
        imu = self._header(self.Imu(), ns, "imu_link")
        imu.linear_acceleration.x = 0.5 * math.sin(2.0 * t_s)
        imu.linear_acceleration.y = 0.8 * math.sin(1.3 * t_s)
        imu.linear_acceleration.z = 9.80665 + 0.4 * math.sin(5.0 * t_s)
        self.sent[stamp] = time.perf_counter()
        self.imu_pub.publish(imu)
        if k % 10 == 0:
            relay = self._header(self.Imu(), ns + 1, "relay")
            self.relay_sent[(stamp[0], stamp[1] + 1)] = time.perf_counter()
            self.relay_pub.publish(relay)
        for pending in (self.sent, self.relay_sent):    # samples that caused no output
            if len(pending) > 1000:
                for old in sorted(pending)[:-200]:
                    del pending[old]

    def close(self):
        """Stop the executor and destroy the node."""
        self.executor.shutdown()
        self.thread.join(timeout=5)
        self.node.destroy_node()


def feed(feeder, seconds: float, start_k: int = 0) -> int:
    """Publish on the 10 ms grid for ``seconds``; return the next tick index."""
    start = time.perf_counter()
    k = start_k
    while True:
        t = time.perf_counter() - start
        if t >= seconds:
            return k
        feeder.tick(k, (k - start_k) * 0.01)
        k += 1
        delay = start + (k - start_k) * 0.01 - time.perf_counter()
        if delay > 0:
            time.sleep(delay)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--duration", type=float, default=25.0, help="measured seconds")
    parser.add_argument("--profile", metavar="DIR",
                        help="run each node under cProfile, write DIR/<node>.prof")
    parser.add_argument("--node-env", action="append", default=[], metavar="NAME=VALUE",
                        help="environment of the node processes, e.g. OPENBLAS_NUM_THREADS=1")
    parser.add_argument("--hops", action="store_true",
                        help="also time each hop (this process subscribes to the patches and "
                             "profiles too, which costs the nodes a little)")
    parser.add_argument("--one-process", action="store_true",
                        help="the nodes in one process (estimation_graph)")
    parser.add_argument("--compare-without", nargs="+", metavar="NODE",
                        help="then run the graph again without these nodes (e.g. advisor) and "
                             "print the two side by side")
    parser.add_argument("--relay", nargs=2, metavar=("IN", "OUT"), help=argparse.SUPPRESS)
    args = parser.parse_args(argv)
    if args.relay:
        return relay_main(*args.relay)
    global LOAD_BEFORE
    LOAD_BEFORE = Path("/proc/loadavg").read_text().split()[0]   # other users of the cores

    import rclpy

    from soilcomp_ros.bag.offline import monitor_params
    from soilcomp_ros.graph import load_graph, node_command, resolve_config
    from soilcomp_ros.physics.gauge import load_gauge_layout
    from soilcomp_ros.pipeline.params import build_model

    monitor = load_graph(("monitor_one_process" if args.one_process else "monitor",))
    values = monitor_params()
    model = build_model(values)
    layout = load_gauge_layout(resolve_config(values["gauge_layout"]))
    variants = [("the whole graph", monitor)]
    if args.compare_without:
        left_out = set(args.compare_without)
        variants.append((f"without {', '.join(sorted(left_out))}",
                         [s for s in monitor if s.name not in left_out]))
    rclpy.init()
    results = []
    try:
        for title, specs in variants:
            results.append((title, measure(specs, args, model, layout, node_command)))
    finally:
        rclpy.try_shutdown()
    for title, (feeder, cpu, feeder_cpu, rss, risks, nodes) in results:
        print(f"\n=== {title}: {', '.join(nodes)}")
        report(args.duration, feeder, cpu, feeder_cpu, rss, risks, nodes)
    if len(results) == 2:
        whole, part = ([1e3 * x for x in r[1][0].risk_latency] for r in results)
        print("\nside by side, IMU -> CompactionRisk (ms): " + ", ".join(
            f"p{q} {percentile(whole, q):.2f} vs {percentile(part, q):.2f} "
            f"({percentile(whole, q) / percentile(part, q):.2f} x)" for q in (50, 99)))
    if args.profile:
        print(f"\nprofiles in {args.profile}/<node>.prof "
              "(python -m pstats, or snakeviz); the nodes ran under cProfile, slower")
    return 0


def measure(specs, args, model, layout, node_command):
    """Run ``specs`` and the relays under the feed; return what :func:`report` prints.

    (feeder, CPU % per process, the feeder's CPU %, peak RSS MB per process, risks received,
    node names).
    """
    from soilcomp_ros.graph import stop_nodes

    commands = []
    for spec in specs:
        name = spec.name or spec.executable
        command = node_command(spec)
        if args.profile:
            Path(args.profile).mkdir(parents=True, exist_ok=True)
            command = [sys.executable, "-P", "-m", "cProfile", "-o",
                       str(Path(args.profile) / f"{name}.prof"), *command]
        commands.append((name, command))
    relays = [(f"relay{i + 1}", [sys.executable, "-P", __file__, "--relay", RELAY_TOPICS[i],
                                 RELAY_TOPICS[i + 1]]) for i in range(3)]
    env = dict(os.environ, **dict(item.split("=", 1) for item in args.node_env))
    processes = {name: subprocess.Popen(command, stdout=subprocess.DEVNULL,
                                        stderr=subprocess.DEVNULL, env=env)
                 for name, command in commands + relays}
    feeder = Feeder(model, layout, args.hops)
    try:
        # warm-up: discovery, first outputs of the graph and of the relay chain
        deadline = time.monotonic() + 30.0
        k = 0
        while feeder.risks < 5 or feeder.relays < 5:
            k = feed(feeder, 0.5, k)
            if time.monotonic() > deadline:
                raise SystemExit(f"no answer after 30 s: {feeder.risks} risks, "
                                 f"{feeder.relays} relayed")
        feed(feeder, 1.0, k)
        pids = {name: p.pid for name, p in processes.items()}
        ticks = {name: cpu_ticks(pid) for name, pid in pids.items()}
        self_ticks = os.times()
        feeder.measuring = True
        wall = time.perf_counter()
        risks_before = feeder.risks
        k = feed(feeder, args.duration, k)
        feeder.measuring = False
        wall = time.perf_counter() - wall
        time.sleep(0.3)
        cpu = {name: 100.0 * (cpu_ticks(pid) - ticks[name]) / CLK_TCK / wall
               for name, pid in pids.items()}
        after = os.times()
        feeder_cpu = 100.0 * ((after.user - self_ticks.user) + (after.system - self_ticks.system)
                              ) / wall
        rss = {name: peak_rss_mb(pid) for name, pid in pids.items()}
        risks = feeder.risks - risks_before
    finally:
        feeder.close()
        stop_nodes(list(processes.values()))
    return feeder, cpu, feeder_cpu, rss, risks, [n for n, _ in commands]


def report(duration, feeder, cpu, feeder_cpu, rss, risks, nodes):
    """Print the figures and PASS/FAIL per target."""
    graph_ms = [1e3 * x for x in feeder.risk_latency]
    relay_ms = [1e3 * x for x in feeder.relay_latency]
    graph_cpu = sum(cpu[n] for n in nodes)
    print(f"graph latency benchmark: {duration:.0f} s measured, load average before "
          f"{LOAD_BEFORE}, IMU 100 Hz, gauges 9 x 25 Hz, "
          f"speed / hitch / 4 tires 10 Hz; {os.cpu_count()} cores")
    print(f"CompactionRisk received: {risks} (expected {duration * 10:.0f} at 10 Hz), "
          f"timed {len(graph_ms)}; relay chain timed {len(relay_ms)}\n")
    print(f"{'latency (ms)':<32}{'p50':>8}{'p90':>8}{'p99':>8}{'max':>8}")
    for name, values in (("IMU -> CompactionRisk", graph_ms),
                         ("bare rclpy relay chain (3 hops)", relay_ms)):
        print(f"{name:<32}" + "".join(f"{percentile(values, q):8.2f}" for q in (50, 90, 99))
              + f"{max(values, default=math.nan):8.2f}")
    for name, values in feeder.hop_ms.items():
        if values:
            print(f"  {name:<30}" + "".join(f"{percentile(values, q):8.2f}"
                                            for q in (50, 90, 99))
                  + f"{max(values):8.2f}")
    print(f"\n{'process':<14}{'CPU % of one core':>20}{'peak RSS (MB)':>16}")
    for name in cpu:
        print(f"{name:<14}{cpu[name]:20.1f}{rss[name]:16.1f}")
    print(f"{'feeder (this)':<14}{feeder_cpu:20.1f}")
    print(f"{'graph total':<14}{graph_cpu:20.1f}")
    p50 = percentile(graph_ms, 50) / percentile(relay_ms, 50)
    p99 = percentile(graph_ms, 99) / percentile(relay_ms, 99)
    print(f"graph / relay: p50 {p50:.2f} x, p99 {p99:.2f} x")
    checks = [("latency p50 <= 2.5 x the relay's", p50, TARGETS["p50_ratio"]),
              ("latency p99 <= 3 x the relay's", p99, TARGETS["p99_ratio"]),
              ("graph CPU <= 25 % of a core", graph_cpu, TARGETS["cpu_pct"]),
              *((f"{n} RSS <= 150 MB", rss[n], TARGETS["rss_mb"]) for n in nodes)]
    print()
    for text, value, target in checks:
        print(f"{'PASS' if value <= target else 'FAIL'}  {text:<34} {value:8.2f}")


if __name__ == "__main__":
    sys.exit(main())
