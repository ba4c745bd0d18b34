"""``soilcomp replay``: a bag through the live graph, recorded, summarised and plotted.

First the bag is run through the nodes' own chain offline (``soilcomp_ros.bag.offline``): that
says how many messages of each output the graph must produce. Then the estimation nodes
start (each its own process, following /clock), a recorder of their outputs and /diagnostics,
and the bag is played into them over DDS. The replay ends when the recorder holds every
output expected (or when none came for ``--timeout`` s: the rest is reported lost), after one
more second of /clock so that the nodes' last /diagnostics are recorded. A node or the
recorder that dies ends the replay within a second, naming it; the nodes and the recorder
die with the replay. The recording is then analysed: a summary per running gear on stdout,
the plots and an HTML page in the output directory, and the counts held against the
offline run's.
"""
from __future__ import annotations

import json
import shutil
import signal
import subprocess
import sys
import threading
import time
from dataclasses import dataclass, field
from pathlib import Path

from soilcomp_ros.bag.common import EXIT_INTERRUPTED, EXIT_OK, LOG, BagError, shown_path
from soilcomp_ros.bag.run import OUTPUT_TOPICS
from soilcomp_ros.graph import (
    TOOLS_ENCLAVE,
    bags_dir,
    check_namespace,
    check_parameter_files,
    executable_path,
    foxglove_view,
    load_graph,
    overrides_file,
    security_args,
    start_nodes,
    start_process,
    stop_nodes,
)

DEFAULT_BAG = "seed000_6kmh"
DIAGNOSTICS = "/diagnostics"
UNCOUNTED_OUTPUTS = ("soilcomp/advice", "soilcomp/risk_map")
"""Outputs recorded for the user but not counted for the end of a replay: the advisor's rate
follows its inputs' changes, the map's the node's clock, so no offline count says how many
a replay must hold."""
#: Graph outputs, recorded during a replay (the gauge scans are read from the bag itself).
RECORDED_TOPICS = (*OUTPUT_TOPICS, *UNCOUNTED_OUTPUTS, DIAGNOSTICS)
FIELD_MAP_FILE = "field_map.npz"
"""The map node's field map of the replay, in the output directory (written at its shutdown)."""
FOXGLOVE_LAYOUT = "foxglove_layout.json"
"""The Foxglove layout of the replay's graph (its namespace and vehicle), in the output
directory (with ``--foxglove``)."""
PARAMETERS_FILE = "parameters.yaml"
"""What the replay sets beyond config/params/monitor.yaml (the scenario's parameters,
``lossless``), in the output directory: the nodes read it after monitor.yaml."""
EXIT_GRAPH_FAILED = 7
EXIT_LOST = 8
EXIT_INCOMPLETE = 9
#: How far (verdicts, one per sample due) the player may run ahead of the graph's last
#: output in a fast replay: the graph's readers keep all, so the lead only costs memory.
FAST_LEAD = 100
#: /clock rate of a fast replay, Hz of bag time: the outputs carry the stamps of their inputs,
#: so the clock only drives timers (/diagnostics once a second) and the recorder's log time;
#: every /clock message costs each process a callback.
FAST_CLOCK_HZ = 2.0
#: /clock past the bag's end (s of bag time) at which the nodes publish their last diagnostics.
FINAL_DIAGNOSTICS_S = 1.1
STARTUP_TIMEOUT_S = 60.0


class GraphFailed(RuntimeError):
    """A node or the recorder died, or the graph did not come up (names which, and how)."""


@dataclass
class ReplayResult:
    """What a replay did: counts played, expected and recorded, where it went, wall times.

    ``play_wall_s`` is the player's time from its first message to its last, ``graph_wall_s``
    the time from the first message played to the graph's last output (s): neither holds the
    start of the nodes nor the player's wait for their subscriptions (``wall_s`` holds all).
    """

    played: dict = field(default_factory=dict)
    expected: dict = field(default_factory=dict)
    recorded: dict = field(default_factory=dict)
    recording: Path | None = None
    wall_s: float = 0.0
    play_wall_s: float = 0.0
    graph_wall_s: float = 0.0
    bag_duration_s: float = 0.0
    cpu_s: dict = field(default_factory=dict)
    field_map: Path | None = None

    @property
    def speed_factor(self) -> float:
        """Bag time over the wall time from the first message played to the last output."""
        return self.bag_duration_s / self.graph_wall_s if self.graph_wall_s else 0.0

    @property
    def lost(self) -> dict:
        """Per output topic, messages expected but not recorded (negative: too many)."""
        lost = {t: n - self.recorded.get(t, 0) for t, n in self.expected.items()}
        return {t: n for t, n in lost.items() if n}


def cpu_seconds(pid: int) -> float:
    """Return the CPU time (user + system, s) a process has used; NaN where /proc lacks it."""
    try:
        fields = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()
    except OSError:
        return float("nan")
    import os

    return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")


def bundled_bags() -> list[str]:
    """Return the names of the bundled bags."""
    folder = bags_dir()
    return sorted(p.name for p in folder.iterdir() if (p / "metadata.yaml").exists()) \
        if folder.is_dir() else []


def resolve_bag(name_or_path: str | None) -> Path:
    """Return the bag directory for a path, or for the name of a bundled bag (default one)."""
    name_or_path = name_or_path or DEFAULT_BAG
    path = Path(name_or_path)
    if path.exists():
        return path
    bundled = bags_dir() / name_or_path
    if bundled.exists() and path.name == name_or_path:
        return bundled
    raise ValueError(f"no bag {name_or_path!r}: not a path, and the bundled bags are "
                     f"{', '.join(bundled_bags()) or 'missing'}")


class Recording:
    """The recorder process and what it reports: counts per topic, time of the last message.

    It logs each output at its header stamp (``--log-time header``): the stamp of the inputs it
    was made from, so that the recording runs in the bag's time at any replay speed.
    """

    def __init__(self, output: Path, topics, log) -> None:
        command = [str(executable_path("soilcomp")), "record", str(output), "--use-sim-time",
                   "--log-time", "header", "--progress", "--topics", *topics]
        self.process = start_process(command, stdout=subprocess.PIPE, stderr=log, text=True)
        self.counts: dict[str, int] = {}
        self.last_arrival_s = 0.0
        self.final: dict[str, int] = {}
        line = self.process.stdout.readline()
        if not line.startswith("recording to"):
            self.process.kill()
            raise GraphFailed(f"the recorder did not start: {line.strip() or 'no output'}")
        self._reader = threading.Thread(target=self._read, daemon=True)
        self._reader.start()

    def _read(self) -> None:
        for line in self.process.stdout:
            kind, _, rest = line.partition(" ")
            if kind == "progress":
                arrival, _, counts = rest.partition(" ")
                self.counts = json.loads(counts)
                self.last_arrival_s = float(arrival)
            else:
                topic, _, count = line.strip().partition("\t")
                if topic.startswith("/") and count.isdigit():
                    self.final[topic] = int(count)

    def stop(self, timeout_s: float = 60.0) -> dict:
        """Stop recording (SIGINT: the bag is closed whole); return the counts per topic."""
        if self.process.poll() is None:
            self.process.send_signal(signal.SIGINT)
        try:
            self.process.wait(timeout=timeout_s)
        except subprocess.TimeoutExpired:
            self.process.kill()
            self.process.wait()
        self._reader.join(timeout=5.0)
        return dict(self.final or self.counts)


class Graph:
    """The processes of a replay: the nodes and the recorder, watched.

    :meth:`check` raises GraphFailed, naming the process, as soon as one has exited.
    """

    def __init__(self, specs, params_files, namespace: str, recording: Path, log) -> None:
        self.names = [s.name or s.executable for s in specs]
        self.nodes = start_nodes(specs, use_sim_time=True, stdout=log, namespace=namespace,
                                 params_files=params_files)
        self.recording = None
        self.recording = Recording(recording, [qualified(t, namespace) if t != DIAGNOSTICS
                                               else t for t in RECORDED_TOPICS], log)

    @property
    def processes(self) -> dict:
        """Every process by name: the nodes, then "recorder"."""
        processes = dict(zip(self.names, self.nodes, strict=True))
        if self.recording is not None:
            processes["recorder"] = self.recording.process
        return processes

    def check(self) -> None:
        """Raise GraphFailed if a node or the recorder has exited."""
        for name, process in self.processes.items():
            if process.poll() is not None:
                raise GraphFailed(f"{'the ' if name == 'recorder' else 'node '}{name} exited "
                                  f"with code {process.returncode} (see the graph log)")

    def stop(self) -> dict:
        """Stop the nodes, then the recorder; return the recorder's counts."""
        stop_nodes(self.nodes)
        return self.recording.stop() if self.recording is not None else {}


def qualified(topic: str, namespace: str) -> str:
    """Return the absolute name of a relative topic under ``namespace``."""
    return f"{namespace.rstrip('/')}/{topic}"


def graph_topology(params: dict) -> tuple[dict, dict]:
    """Return (subscribers, publishers) each topic has once the graph is up, relative names.

    From the nodes' declared topics (TOPICS) and the parameters they run with (a topic with a
    condition only while that parameter is set); the recorder subscribes to every output.
    """
    from soilcomp_ros.nodes.estimation_graph import NODES

    subscribers, publishers = {}, {}
    for node in NODES:
        for topic in node.TOPICS:
            if topic.name == DIAGNOSTICS or (topic.condition and not params[topic.condition]):
                continue
            counts = publishers if topic.direction == "out" else subscribers
            counts[topic.name] = counts.get(topic.name, 0) + 1
    for topic in OUTPUT_TOPICS:
        subscribers[topic] = subscribers.get(topic, 0) + 1
    return subscribers, publishers


def graph_ready(node, namespace: str, subscribers: dict, publishers: dict,
                graph_nodes: int) -> bool:
    """Whether the graph as ``node`` sees it has every subscriber and publisher it needs.

    Inputs the player publishes are not counted here (the player waits for their matches).
    """
    for topic, n in subscribers.items():
        if topic in publishers and node.count_subscribers(qualified(topic, namespace)) < n:
            return False
    return all(node.count_publishers(qualified(t, namespace)) >= n
               for t, n in publishers.items()) and \
        node.count_publishers(DIAGNOSTICS) >= graph_nodes


def replay(bag: Path, out_dir: Path, expected: dict, overrides: dict, *, rate: float = 1.0,
           fast: bool = False, start_offset_s: float = 0.0, progress: bool | None = None,
           namespace: str = "/", timeout_s: float = 30.0, one_process: bool = False,
           params_file=None, foxglove: bool = False) -> ReplayResult:
    """Play ``bag`` through the live graph and record its outputs into ``out_dir``/recording.

    Parameters
    ----------
    bag : Path
        The bag of sensor inputs.
    out_dir : Path
        Where the recording, the graph log and the nodes' parameters.yaml go (created).
    expected : dict
        Messages per output topic (relative name) the graph must produce (the offline run's).
    overrides : dict
        Node parameters beyond config/params/monitor.yaml and ``params_file`` (the
        scenario's), written to ``out_dir``/parameters.yaml, which the nodes read last.
    rate, fast, start_offset_s, progress
        Playback options (:class:`~soilcomp_ros.bag.player.PlayOptions`).
    namespace : str
        Namespace of the graph.
    timeout_s : float
        The replay ends when no expected output arrived for this long (s, wall time).
    one_process : bool
        Run the estimation nodes in one process (config/graph.yaml monitor_one_process).
    params_file : path, optional
        Parameter file the nodes read after config/params/monitor.yaml.
    foxglove : bool
        Also start the Foxglove node (config/graph.yaml foxglove), watched as the others.

    Raises
    ------
    BagError
        The bag cannot be played (corrupt, empty, unknown types).
    ValueError
        A parameter file the nodes would refuse.
    GraphFailed, TimeoutError
        A node or the recorder failed, or the graph did not come up.
    """
    import rclpy
    from rclpy.node import Node

    from soilcomp_ros.bag.player import Player, PlayOptions
    from soilcomp_ros.nodes.estimation_graph import NODES

    recording = out_dir / "recording"
    specs = load_graph(["monitor_one_process" if one_process else "monitor"])
    params_files = [params_file] if params_file else []
    view = load_graph(["foxglove"]) if foxglove else []
    check_parameter_files(specs + view, params_files)
    overrides = {**overrides, "lossless": fast, "field_map": str(out_dir / FIELD_MAP_FILE)}
    out_dir.mkdir(parents=True, exist_ok=True)
    params_files.append(overrides_file(out_dir / PARAMETERS_FILE, specs, overrides))
    result = ReplayResult(recording=recording, expected=dict(expected),
                          field_map=out_dir / FIELD_MAP_FILE)
    started = time.monotonic()
    from soilcomp_ros.bag.offline import monitor_params

    subscribers, publishers = graph_topology({**monitor_params(params_file), **overrides})
    own_context = not rclpy.ok()       # a caller (a test) may have initialised rclpy
    if own_context:
        rclpy.init(args=security_args(TOOLS_ENCLAVE))
    node = Node("soilcomp_replay")
    options = PlayOptions(
        rate=rate, fast=fast, start_offset_s=start_offset_s, progress=progress,
        batch=0, clock_hz=FAST_CLOCK_HZ if fast else PlayOptions.clock_hz,
        namespace="" if namespace == "/" else namespace,
        wait_for={qualified(t, namespace): n for t, n in subscribers.items()
                  if t not in publishers})
    graph = None
    try:
        with Player(node, bag, options) as player, \
                open(out_dir / "graph.log", "w") as log:
            _fresh_recording(recording, out_dir)
            graph = Graph(specs + view, params_files, namespace, recording, log)
            deadline = time.monotonic() + STARTUP_TIMEOUT_S
            while not graph_ready(node, namespace, subscribers, publishers, len(NODES)):
                graph.check()
                if time.monotonic() > deadline:
                    raise GraphFailed(f"the graph did not come up within {STARTUP_TIMEOUT_S:g} s")
                time.sleep(0.05)
            before = {n: cpu_seconds(p.pid) for n, p in graph.processes.items()}
            before["player"] = time.process_time()
            pace = _Pace(graph, player, qualified("soilcomp/risk", namespace),
                         qualified("vehicle/imu", namespace), expected.get("soilcomp/risk", 0),
                         timeout_s)
            played = player.play(watch=pace)
            result.played, result.play_wall_s = dict(played.counts), played.wall_s
            result.bag_duration_s = player.duration_s
            _await_outputs(graph, namespace, expected, timeout_s)
            last = graph.recording.last_arrival_s
            result.graph_wall_s = max(last - played.started_s, result.play_wall_s)
            _final_diagnostics(player, graph, len(NODES))
            result.cpu_s = {n: cpu_seconds(p.pid) - before[n]
                            for n, p in graph.processes.items()}
            result.cpu_s["player"] = time.process_time() - before["player"]
            recorded = graph.stop()
            graph = None
    finally:
        if graph is not None:
            graph.stop()
        node.destroy_node()
        if own_context:
            rclpy.try_shutdown()
    prefix = "/" if namespace == "/" else namespace.rstrip("/") + "/"
    result.recorded = {t.removeprefix(prefix) if t != DIAGNOSTICS else t: n
                       for t, n in recorded.items()}
    result.wall_s = time.monotonic() - started
    return result


class _Pace:
    """The watch of a replay's playback: checks the processes and holds the player back.

    The player may lead the graph's verdicts by ``FAST_LEAD``: with ``expected`` verdicts
    for the bag's IMU samples, it waits while the recorder holds fewer verdicts than the IMU
    samples played so far call for, less the lead.
    """

    def __init__(self, graph: Graph, player, risk_topic: str, imu_topic: str,
                 expected: int, timeout_s: float) -> None:
        self.graph, self.player, self.risk_topic = graph, player, risk_topic
        self.timeout_s = timeout_s
        imu = player.topics_in_bag().get(imu_topic.removeprefix(
            player.options.namespace.rstrip("/")), 0)
        self.per_imu = expected / imu if imu else 0.0
        self.imu = imu_topic.removeprefix(player.options.namespace.rstrip("/"))

    def __call__(self) -> None:
        self.graph.check()
        waited = 0.0
        while self.per_imu and self.graph.recording.counts.get(self.risk_topic, 0) < \
                self.per_imu * self.player.result.counts.get(self.imu, 0) - FAST_LEAD:
            if waited > self.timeout_s:
                raise GraphFailed(f"the graph gave no verdict for {self.timeout_s:g} s while "
                                  "the bag played")
            time.sleep(0.01)
            waited += 0.01
            self.graph.check()


def _fresh_recording(recording: Path, out_dir: Path) -> None:
    """Remove a previous recording and field map in ``out_dir`` (and nothing outside it)."""
    (out_dir / FIELD_MAP_FILE).unlink(missing_ok=True)     # the map node would continue it
    if recording.exists():
        if recording.resolve().parent != out_dir.resolve() or recording.is_symlink():
            raise ValueError(f"{recording} is not a recording inside {out_dir}: not removed")
        shutil.rmtree(recording)


def _await_outputs(graph: Graph, namespace: str, expected: dict, timeout_s: float) -> None:
    """Wait until the recorder holds every expected output, or none came for ``timeout_s``."""
    wanted = {qualified(t, namespace): n for t, n in expected.items()}
    progress, idle_since = None, time.monotonic()
    while True:
        graph.check()
        counts = graph.recording.counts
        if all(counts.get(t, 0) >= n for t, n in wanted.items()):
            return
        now_counts = tuple(counts.get(t, 0) for t in wanted)
        if now_counts != progress:
            progress, idle_since = now_counts, time.monotonic()
        elif time.monotonic() - idle_since > timeout_s:
            LOG.warning("no graph output for %.0f s: ending the replay with outputs missing",
                        timeout_s)
            return
        time.sleep(0.02)


def _final_diagnostics(player, graph: Graph, nodes: int, timeout_s: float = 5.0) -> None:
    """Move /clock past the bag's end so that every node publishes its diagnostics once more."""
    before = graph.recording.counts.get(DIAGNOSTICS, 0)
    player.publish_clock(player.end_ns + round(FINAL_DIAGNOSTICS_S * 1e9))
    deadline = time.monotonic() + timeout_s
    while graph.recording.counts.get(DIAGNOSTICS, 0) < before + nodes:
        graph.check()
        if time.monotonic() > deadline:
            LOG.warning("the nodes' last /diagnostics did not arrive within %.0f s", timeout_s)
            return
        time.sleep(0.02)


def replay_bag(bag: Path, out_dir: Path, *, rate: float = 1.0, fast: bool = False,
               start_offset_s: float = 0.0, progress: bool | None = None,
               namespace: str = "/", timeout_s: float = 30.0,
               one_process: bool = False, params_file=None, foxglove: bool = False) -> tuple:
    """Replay ``bag`` with its scenario's parameters, against its offline run.

    The parameters are those of the offline run: config/params/monitor.yaml (or
    ``params_file`` after it), then the scenario's ``parameters`` and configs, which the nodes
    read from the file :func:`replay` writes.

    Returns
    -------
    (ReplayResult, Run, dict)
        The replay (its ``expected`` counts are the offline run's), the offline Run of the
        same bag and start offset, and the scenario (empty without a scenario.yaml).
    """
    from soilcomp_ros.bag.offline import find_scenario, load_scenario, offline, scenario_params

    scenario_file = find_scenario(bag)
    scenario = load_scenario(scenario_file) if scenario_file else {}
    reference = offline(bag, scenario_file, params_file=params_file, progress=False,
                        start_offset_s=start_offset_s)
    print(f"soilcomp replay: {shown_path(bag)} through the live graph "
          f"({'as fast as possible' if fast else f'rate {rate:g}'}): starting the graph",
          file=sys.stderr)
    out_dir.mkdir(parents=True, exist_ok=True)
    if foxglove:                         # the layout of this namespace and vehicle
        from soilcomp_ros.nodes.foxglove_layout import layout_json

        layout = out_dir / FOXGLOVE_LAYOUT
        layout.write_text(layout_json(namespace, reference.gear_names))
        print(f"soilcomp replay: {foxglove_view([params_file] if params_file else [], layout)}",
              file=sys.stderr)
    result = replay(bag, out_dir, reference.output_counts(), scenario_params(scenario),
                    rate=rate, fast=fast, start_offset_s=start_offset_s, progress=progress,
                    namespace=namespace, timeout_s=timeout_s, one_process=one_process,
                    params_file=params_file, foxglove=foxglove)
    return result, reference, scenario


def run(args) -> int:
    """Run ``soilcomp replay`` with parsed ``args``; return the exit code."""
    from soilcomp_ros.bag.report import format_summary, write_report
    from soilcomp_ros.bag.summary import summarize

    try:
        namespace = check_namespace(args.namespace)
        bag = resolve_bag(args.bag)
        out_dir = output_dir(Path(args.out), bag)
        result, reference, scenario = replay_bag(
            bag, out_dir, rate=args.rate, fast=args.fast, start_offset_s=args.start_offset,
            progress=args.progress, namespace=namespace, timeout_s=args.timeout,
            one_process=args.one_process, params_file=args.params_file,
            foxglove=args.foxglove)
    except BagError as err:
        LOG.error("%s", err)
        return err.exit_code
    except (GraphFailed, TimeoutError) as err:
        print(f"soilcomp replay: {err} (log: {out_dir / 'graph.log'})", file=sys.stderr)
        return EXIT_GRAPH_FAILED
    except KeyboardInterrupt:
        print("soilcomp replay: interrupted", file=sys.stderr)
        return EXIT_INTERRUPTED
    run_data = replayed_run(result, bag, reference, namespace)
    run_data.info.update({k: scenario[k] for k in ("name", "description", "expected_risk")
                          if k in scenario})
    summary = summarize(run_data)
    print(format_summary(summary))
    print(f"\nplayed {sum(result.played.values())} messages of {result.bag_duration_s:.1f} s "
          f"in {result.graph_wall_s:.1f} s ({result.speed_factor:.1f} x real time); recorded "
          f"{sum(n for t, n in result.recorded.items() if t != DIAGNOSTICS)} graph outputs "
          f"({result.recording})")
    print("soilcomp replay: writing the report", file=sys.stderr)
    for path in write_report(run_data, summary, out_dir):
        print(f"wrote {path}")
    if result.lost:
        print(f"soilcomp replay: the graph lost messages (expected minus recorded, per topic): "
              f"{result.lost}", file=sys.stderr)
        return EXIT_LOST
    if summary.duration_s > 0 and summary.unassessed_s > args.max_unassessed * \
            summary.duration_s:
        print(f"soilcomp replay: {summary.unassessed_s:.1f} s of {summary.duration_s:.1f} s "
              f"without a verdict (more than {100 * args.max_unassessed:g} %)", file=sys.stderr)
        return EXIT_INCOMPLETE
    return EXIT_OK


def replayed_run(result: ReplayResult, bag: Path, reference, namespace: str = "/"):
    """Return the Run of a replay: its recording with the bag's gauge scans, and its field map.

    The map node's field map (:func:`live_field_map`) is held against the offline run
    ``reference``'s; the samples it did not map and any difference are warnings. The advice
    on the run's worst moment is the offline run's: the live advisor advises once per
    ``advice_period`` and on a change (its messages are in the recording), not on the moment
    a whole run shows to be the worst.
    """
    from soilcomp_ros.bag.recorded import from_recorded

    run = from_recorded([result.recording, bag], namespace=namespace)
    run.field_map, warnings = live_field_map(result.field_map, reference.field_map)
    run.warnings.extend(warnings)
    run.advice, run.advice_t_s = reference.advice, reference.advice_t_s
    run.info = {**reference.info, **run.info}   # vehicle, soil, risk_min_depth: the nodes'
    return run


def live_field_map(path: Path, offline_map) -> tuple:
    """Return the map node's field map of a replay and how it differs from the offline one.

    Returns
    -------
    (FieldMap or None, list of str)
        The live map (None when the offline run mapped no cell), and the warnings: the samples
        the map node did not map, then one per difference: no file, other cells or passes,
        other stress / Pc or Pc.
    """
    import numpy as np

    from soilcomp_ros.mapping.field_map import FieldMap, FieldMapError
    from soilcomp_ros.pipeline.mapper import unmapped_warnings

    if offline_map is None or offline_map.bounds is None:
        return None, []
    try:
        live = FieldMap.load(path, offline_map.field, offline_map.crs,
                             cell_m=offline_map.cell_m, depths_m=offline_map.depths_m,
                             pc0_pa=offline_map.pc0_pa, pass_gap_s=offline_map.pass_gap_s)
    except FieldMapError as err:
        return None, [f"the map node's field map is missing or unusable: {err}"]
    warnings = unmapped_warnings(live.last_run)
    a, b = live.cells(), offline_map.cells()
    order_a, order_b = np.lexsort((a.column, a.row)), np.lexsort((b.column, b.row))
    same_cells = a.passes.size == b.passes.size and all(
        np.array_equal(getattr(a, n)[order_a], getattr(b, n)[order_b])
        for n in ("column", "row", "passes"))
    if not same_cells:
        return live, warnings + [f"the live field map has {a.passes.size} worked cells, "
                                 f"{int(a.passes.sum())} cell passes; the offline run's "
                                 f"{b.passes.size}, {int(b.passes.sum())}"]
    return live, warnings + [f"the live field map's {n} differs from the offline run's by up to "
                  f"{np.abs(getattr(a, n)[order_a] - getattr(b, n)[order_b]).max():.3g}"
                  for n in ("ratio", "pc_pa")
                  if not np.allclose(getattr(a, n)[order_a], getattr(b, n)[order_b],
                                     rtol=1e-6, atol=0.0)]


def output_dir(out: Path, bag: Path) -> Path:
    """Return ``out``/<bag name>, refusing a bag name that would leave ``out``."""
    name = bag.resolve().name
    target = (out / name).resolve()
    if not name or name in (".", "..") or target.parent != out.resolve():
        raise ValueError(f"bag {bag}: its name {name!r} gives no output folder inside {out}")
    return out / name
