"""``soilcomp replay``: a bag through the live graph, recorded, summarised and plotted.

Starts the estimation nodes (each its own process, following /clock), a recorder of their
outputs and of the gauge readings, and plays the bag into them over DDS. When the graph has
drained, the recording is analysed: a summary per running gear on stdout, and the plots and an
HTML page in the output directory. The message counts into and out of the graph are checked
against the same chain run offline on the bag (``soilcomp_ros.bag.analysis``), so a lost
message shows as a difference.
"""
from __future__ import annotations

import os
import subprocess
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path

import yaml

from soilcomp_ros.bag.common import EXIT_OK, LOG, BagError
from soilcomp_ros.graph import bags_dir, load_graph, start_nodes, stop_nodes, use_dds_profile

DEFAULT_BAG = "seed000_6kmh"
#: Graph outputs, recorded during a replay (the gauge readings are read from the bag itself).
RECORDED_TOPICS = ("/soilcomp/loads", "/soilcomp/contact_patches", "/soilcomp/stress_profiles",
                   "/soilcomp/risk", "/soilcomp/gauge_prediction", "/diagnostics")
#: Played topics the graph's nodes subscribe to (the player waits for their subscribers).
PLAYED_INPUTS = ("/vehicle/imu", "/vehicle/ground_speed", "/soil/earth_pressure")
SCENARIO_KEYS = ("vehicle_config", "soil_config", "gauge_layout")
EXIT_GRAPH_FAILED = 7
#: Messages between acknowledgement waits in fast mode: the graph's readers keep all, so a
#: larger batch only costs memory, and fewer waits let the player keep ahead of the graph.
FAST_BATCH = 500
#: /clock rate of a fast replay, Hz of bag time: the outputs carry the stamps of their inputs,
#: so the clock only drives timers (/diagnostics once a second) and the recorder's log time;
#: each /clock message costs every node a callback, at 100 Hz a sixth of their work.
FAST_CLOCK_HZ = 10.0


@dataclass
class ReplayResult:
    """What a replay did: counts played and recorded, where the recording went, wall time.

    ``play_wall_s`` is the player's time from its first message to its last, ``graph_wall_s``
    the time from the first message played to the graph's last output (s): neither holds the
    start of the nodes nor the player's wait for their subscriptions (``wall_s`` holds all).
    """

    played: dict = field(default_factory=dict)
    recorded: dict = field(default_factory=dict)
    recording: Path | None = None
    wall_s: float = 0.0
    play_wall_s: float = 0.0
    graph_wall_s: float = 0.0
    bag_duration_s: float = 0.0
    cpu_s: dict = field(default_factory=dict)

    @property
    def speed_factor(self) -> float:
        """Bag time over the wall time from the first message played to the last output.

        20 means twenty times real time.
        """
        return self.bag_duration_s / self.graph_wall_s if self.graph_wall_s else 0.0


def cpu_seconds(pid: int) -> float:
    """Return the CPU time (user + system, s) a process has used; NaN where /proc lacks it."""
    try:
        fields = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()
    except OSError:
        return float("nan")
    return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")


def resolve_bag(name_or_path: str | None) -> Path:
    """Return the bag directory for a path, or for the name of a bundled bag (default one)."""
    name_or_path = name_or_path or DEFAULT_BAG
    path = Path(name_or_path)
    if path.exists():
        return path
    bundled = bags_dir() / name_or_path
    if bundled.exists():
        return bundled
    names = sorted(p.name for p in bags_dir().iterdir() if (p / "metadata.yaml").exists()) \
        if bags_dir().exists() else []
    raise ValueError(f"no bag {name_or_path!r}: not a path, and the bundled bags are "
                     f"{', '.join(names) or 'missing'}")


def scenario_overrides(bag: Path) -> dict:
    """Return the node parameters a bag's scenario.yaml sets (vehicle, soil, gauge layout)."""
    path = bag / "scenario.yaml"
    if not path.exists():
        return {}
    scenario = yaml.safe_load(path.read_text()) or {}
    return {key: scenario[key] for key in SCENARIO_KEYS if key in scenario}


def _wait_for(condition, timeout_s: float, what: str) -> None:
    deadline = time.monotonic() + timeout_s
    while not condition():
        if time.monotonic() > deadline:
            raise TimeoutError(f"timed out after {timeout_s:g} s waiting for {what}")
        time.sleep(0.05)


def _has_gauges(overrides: dict) -> bool:
    """Whether the comparator compares gauges: the scenario's gauge_layout, else monitor.yaml's."""
    from soilcomp_ros.bag.analysis import monitor_params

    layout = overrides["gauge_layout"] if "gauge_layout" in overrides \
        else monitor_params().get("gauge_layout")
    return bool(layout)


def _check_alive(processes, names) -> None:
    for process, name in zip(processes, names, strict=True):
        if process.poll() is not None:
            raise RuntimeError(f"node {name} exited with code {process.returncode} "
                               "(see the graph log)")


def _start_recorder(output: Path, log) -> subprocess.Popen:
    command = [sys.executable, "-m", "soilcomp_ros.bag.recorder", str(output), "--use-sim-time",
               "--topics", *RECORDED_TOPICS]
    recorder = subprocess.Popen(command, stdout=subprocess.PIPE, stderr=log, text=True)
    line = recorder.stdout.readline()
    if not line.startswith("recording to"):
        recorder.kill()
        raise RuntimeError(f"the recorder did not start: {line.strip() or 'no output'}")
    return recorder


def _stop_recorder(recorder: subprocess.Popen) -> dict:
    recorder.send_signal(subprocess.signal.SIGINT)
    out, _ = recorder.communicate(timeout=60)
    counts = {}
    for line in out.splitlines():
        topic, _, count = line.partition("\t")
        if topic.startswith("/") and count.isdigit():
            counts[topic] = int(count)
    return counts


def replay(bag: Path, out_dir: Path, rate: float = 1.0, fast: bool = False,
           start_offset_s: float = 0.0, progress: bool | None = None) -> ReplayResult:
    """Play ``bag`` through the live graph and record its outputs into ``out_dir``/recording.

    Raises
    ------
    BagError
        The bag cannot be played (corrupt, empty, unknown types).
    RuntimeError, TimeoutError
        A node or the recorder failed, or the graph did not come up.
    """
    import rclpy
    from rclpy.node import Node

    from soilcomp_ros.bag.player import Player, PlayOptions
    from soilcomp_ros.nodes.executor import freeze_startup_heap

    out_dir.mkdir(parents=True, exist_ok=True)
    recording = out_dir / "recording"
    if recording.exists():
        import shutil

        shutil.rmtree(recording)
    specs = load_graph(["monitor"])
    overrides = {**scenario_overrides(bag), "lossless": fast}
    result = ReplayResult(recording=recording)
    started = time.monotonic()
    with open(out_dir / "graph.log", "w") as log:
        nodes = start_nodes(specs, use_sim_time=True, overrides=overrides, stdout=log)
        recorder = None
        own_context = not rclpy.ok()       # a caller (a test) may have initialised rclpy
        if own_context:
            use_dds_profile()
            rclpy.init()
        node = Node("soilcomp_replay")
        try:
            recorder = _start_recorder(recording, log)
            names = [s.name for s in specs]
            outputs = _OutputTimes(node)
            subscribers = graph_subscribers(_has_gauges(overrides))

            def ready():
                _check_alive(nodes, names)
                return graph_ready(node, subscribers, len(names)) and outputs.matched()

            options = PlayOptions(rate=rate, fast=fast, start_offset_s=start_offset_s,
                                  wait_for_subscribers=1,
                                  wait_topics=[t for t in PLAYED_INPUTS if subscribers[t]],
                                  progress=progress, batch=FAST_BATCH,
                                  clock_hz=FAST_CLOCK_HZ if fast else PlayOptions.clock_hz)
            # the player's publishers exist from here on, so the graph is complete
            with Player(node, bag, options) as player:
                _wait_for(ready, 60.0, "the graph's nodes and the recorder to subscribe")
                processes = {**dict(zip(names, nodes, strict=True)), "recorder": recorder}
                before = {n: cpu_seconds(p.pid) for n, p in processes.items()}
                freeze_startup_heap()
                before["player"] = time.process_time()
                played = player.play()
                result.played, result.play_wall_s = dict(played.counts), played.wall_s
                result.bag_duration_s = player.duration_s
            _check_alive(nodes, names)
            last_output = _drain(node, nodes, names, outputs)
            result.graph_wall_s = max(last_output - played.started_s, result.play_wall_s)
            result.cpu_s = {n: cpu_seconds(p.pid) - before[n] for n, p in processes.items()}
            result.cpu_s["player"] = time.process_time() - before["player"]
            result.recorded = _stop_recorder(recorder)
            recorder = None
        finally:
            if recorder is not None:
                recorder.kill()
            stop_nodes(nodes)
            node.destroy_node()
            if own_context:
                rclpy.try_shutdown()
    result.wall_s = time.monotonic() - started
    return result


def graph_subscribers(gauges: bool) -> dict[str, int]:
    """Return the subscribers each topic has among the graph's nodes once they are all up.

    dynamics takes the IMU and the speed, stress the patches, the comparator the profiles and,
    with gauges (a gauge layout), the speed, the gauge readings and the patches as well.
    """
    with_gauges = int(gauges)
    return {"/vehicle/imu": 1, "/vehicle/ground_speed": 1 + with_gauges,
            "/soil/earth_pressure": with_gauges, "/soilcomp/contact_patches": 1 + with_gauges,
            "/soilcomp/stress_profiles": 1}


def graph_ready(node, subscribers: dict[str, int], graph_nodes: int) -> bool:
    """Whether the graph seen by ``node`` is connected as a replay needs before playing.

    The graph's nodes subscribe to the played and to each other's topics (``subscribers``,
    see :func:`graph_subscribers`); every recorded topic has its publisher (on /diagnostics,
    each of the ``graph_nodes``) and the recorder's subscription: a topic whose publisher
    shows late would be subscribed late by the recorder, and lost in a short fast replay.
    ``node``'s own endpoints do not count.
    """
    from soilcomp_ros.bag.recorder import NODE_NAME as RECORDER

    def others(infos) -> list[str]:
        return [info.node_name for info in infos if info.node_name != node.get_name()]

    if any(sum(name != RECORDER for name in others(node.get_subscriptions_info_by_topic(t))) < n
           for t, n in subscribers.items()):
        return False
    return all(len(others(node.get_publishers_info_by_topic(t)))
               >= (graph_nodes if t == "/diagnostics" else 1)
               and RECORDER in others(node.get_subscriptions_info_by_topic(t))
               for t in RECORDED_TOPICS)


class _OutputTimes:
    """A subscription to the graph's last output: when the latest CompactionRisk arrived.

    Made before playing, so that it has matched the comparator when the first risk comes. The
    replay's node is spun only while draining: the risks of the playback wait in its queue,
    and the time of each is its DDS reception time, not the time its callback ran.
    """

    def __init__(self, node) -> None:
        from soilcomp_ros.msg import CompactionRisk

        self.last_s = None
        """Monotonic time (s) at which the latest risk was received; None before the first."""
        self._wall_minus_monotonic_s = time.time() - time.monotonic()
        self.subscription = node.create_subscription(
            CompactionRisk, "/soilcomp/risk", self._arrived, 1000)

    def _arrived(self, _msg, info) -> None:
        received_s = info["received_timestamp"] * 1e-9 - self._wall_minus_monotonic_s
        self.last_s = received_s if self.last_s is None else max(self.last_s, received_s)

    def matched(self) -> bool:
        """Whether the comparator's publisher has matched the subscription."""
        return self.subscription.get_publisher_count() > 0


def _drain(node, nodes, names, outputs: _OutputTimes, quiet_s: float = 1.0,
           timeout_s: float = 120.0) -> float:
    """Wait until no risk has come for ``quiet_s``; return when the last one came.

    Times are ``time.monotonic()`` wall time; the drain's start when no risk came at all.
    """
    import rclpy

    start = time.monotonic()
    deadline = start + timeout_s

    def last() -> float:
        return start if outputs.last_s is None else outputs.last_s

    try:
        while time.monotonic() - max(start, last()) < quiet_s and time.monotonic() < deadline:
            _check_alive(nodes, names)
            rclpy.spin_once(node, timeout_sec=0.1)
    finally:
        node.destroy_subscription(outputs.subscription)
    return last()


def output_counts(run) -> dict:
    """Return the messages per graph output topic that a Run (recorded or offline) holds."""
    return {"/soilcomp/loads": len(run.load_t_s),
            "/soilcomp/contact_patches": len(run.contact_t_s),
            "/soilcomp/stress_profiles": len(run.stress_t_s),
            "/soilcomp/risk": len(run.risk_t_s),
            "/soilcomp/gauge_prediction": sum(len(g.predicted_t_s) for g in run.gauges.values())}


def lost_messages(result: ReplayResult, expected: dict) -> dict:
    """Return per topic how many messages a replay lost (negative: too many), zeros dropped.

    Every graph output the same chain produces offline from the bag (``expected``) must have
    been published live and recorded.
    """
    lost = {topic: count - result.recorded.get(topic, 0) for topic, count in expected.items()}
    return {topic: n for topic, n in lost.items() if n}


def run(args) -> int:
    """Run ``soilcomp replay`` with parsed ``args``; return the exit code."""
    from soilcomp_ros.bag import analysis, report

    try:
        bag = resolve_bag(args.bag)
        out_dir = Path(args.out) / bag.name
        print(f"soilcomp replay: {bag} through the live graph "
              f"({'as fast as possible' if args.fast else f'rate {args.rate:g}'})",
              file=sys.stderr)
        result = replay(bag, out_dir, args.rate, args.fast, args.start_offset,
                        progress=None if args.progress is None else args.progress)
    except BagError as err:
        LOG.error("%s", err)
        return err.exit_code
    except (RuntimeError, TimeoutError) as err:
        print(f"soilcomp replay: {err} (log: {Path(args.out) / 'graph.log'})", file=sys.stderr)
        return EXIT_GRAPH_FAILED
    run_data = analysis.from_recorded([result.recording, bag])
    summary = analysis.summarize(run_data)
    print(report.format_summary(summary))
    print(f"\nplayed {sum(result.played.values())} messages of {result.bag_duration_s:.1f} s "
          f"in {result.graph_wall_s:.1f} s ({result.speed_factor:.1f} x real time); recorded "
          f"{sum(result.recorded.values())} graph outputs ({result.recording})")
    for path in report.write_report(run_data, summary, out_dir):
        print(f"wrote {path}")
    return EXIT_OK
