"""Run analysis: what happened to the soil in a run, from a recorded bag or offline (no ROS).

Two sources give the same :class:`Run` (time series, SI units):

- :func:`from_recorded`: the graph's outputs recorded in a bag (/soilcomp/loads,
  /soilcomp/contact_patches, /soilcomp/stress_profiles, /soilcomp/risk,
  /soilcomp/gauge_prediction), with the gauge readings (/soil/earth_pressure) from the same
  bag or a second one;
- :func:`offline`: a bag of sensor inputs driven through the objects the nodes use
  (``soilcomp_ros.pipeline`` and ``CompactionModel``) in log-time order, as dynamics_node ->
  stress_node -> comparator_node do, with the parameters of config/params/monitor.yaml.

:func:`summarize` reduces a Run to a :class:`RunSummary`: peak vertical stress at each depth
per running gear, time at each risk level, agreement of predicted with measured stress per
gauge (r and bias, seed 000 Tables 2-4). ``python -m soilcomp_ros.bag.analysis --help``.
"""
from __future__ import annotations

import argparse
import logging
import math
import sys
from collections import Counter
from contextlib import closing
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import yaml

from soilcomp_ros.bag.common import (
    EXIT_BAG_UNREADABLE,
    EXIT_ERROR,
    EXIT_INTERRUPTED,
    EXIT_NOTHING_TO_PLAY,
    EXIT_OK,
    EXIT_UNKNOWN_TYPES,
    EXIT_USAGE,
    BagError,
    BagReadError,
    ClockJumpDetector,
    NothingToPlayError,
    UnknownTypesError,
    build_typestore,
    open_bag,
)
from soilcomp_ros.graph import config_dir, resolve_config
from soilcomp_ros.physics.agreement import RunningAgreement
from soilcomp_ros.physics.gauge import load_gauge_layout
from soilcomp_ros.physics.model import CompactionModel
from soilcomp_ros.pipeline.gauges import GaugePredictor
from soilcomp_ros.pipeline.params import build_model, input_limits
from soilcomp_ros.pipeline.readings import RateLimiter, ReadingsAssembler, Rejected

LOG = logging.getLogger("soilcomp_ros.bag.analysis")

INPUT_TOPICS = {
    "/vehicle/imu": "sensor_msgs/msg/Imu",
    "/vehicle/ground_speed": "geometry_msgs/msg/TwistStamped",
    "/vehicle/hitch_force": "geometry_msgs/msg/WrenchStamped",
    "/vehicle/tire_pressure": "sensor_msgs/msg/FluidPressure",
    "/soil/earth_pressure": "soilcomp_ros/msg/EarthPressure",
}
OUTPUT_TOPICS = {
    "/soilcomp/loads": "soilcomp_ros/msg/VehicleLoads",
    "/soilcomp/contact_patches": "soilcomp_ros/msg/ContactPatches",
    "/soilcomp/stress_profiles": "soilcomp_ros/msg/StressProfiles",
    "/soilcomp/risk": "soilcomp_ros/msg/CompactionRisk",
    "/soilcomp/gauge_prediction": "soilcomp_ros/msg/EarthPressure",
}
MONITOR_PARAMS = "params/monitor.yaml"
"""Node parameters of the estimation chain, relative to config/ (sections /**, dynamics,
comparator), read by :func:`monitor_params`."""
PROGRESS_MIN_MESSAGES = 5000
"""Bags with fewer messages than this get no progress bar."""
CLOCK_GAP_NS = 1_000_000_000
"""Recording gaps longer than this (ns) are reported as clock jumps."""
STAMP_MATCH_S = 1e-6
"""A predicted and a measured gauge reading with stamps this close (s) are one pair."""
LEVELS = (0, 1, 2)
"""Risk levels NO_RISK, RISK, HIGH_RISK (CompactionRisk.msg)."""


class MissingTopicError(NothingToPlayError):
    """A bag lacks the topics an analysis needs (names the bag and the topics)."""


class TopicTypeError(UnknownTypesError):
    """A topic has another message type than the analysis expects (names bag, topic, types)."""


class ScenarioError(ValueError):
    """A scenario.yaml or parameter file is unusable (names the file and the key)."""


# --- the run ---------------------------------------------------------------------------------

@dataclass
class GaugeSeries:
    """Measured and predicted stress at one buried gauge over a run.

    Attributes
    ----------
    gauge_id : str
        Gauge identifier.
    depth_m, lateral_m : float
        Depth (m, + down) and lateral offset from the gear centreline (m, + left).
    measured_t_s, measured_pa : ndarray
        Stamps (s) and stresses (Pa) of the readings.
    predicted_t_s, predicted_pa : ndarray
        Stamps (s) and predicted stresses (Pa) while the gear passes (seed 000 eq. 14).
    """

    gauge_id: str
    depth_m: float
    lateral_m: float
    measured_t_s: np.ndarray
    measured_pa: np.ndarray
    predicted_t_s: np.ndarray
    predicted_pa: np.ndarray


@dataclass
class Run:
    """Time series of one run (stamps in s, SI units), from a recorded bag or offline.

    Attributes
    ----------
    source : str
        "recorded" or "offline".
    bags : tuple of str
        The bag(s) read.
    gear_names : tuple of str
        Running gears in vehicle order.
    start_s, end_s : float
        First and last stamp of the messages read (s).
    load_t_s, load_n : ndarray
        Stamps (s) and total vertical load per gear (N), shape (n, n_gear).
    contact_t_s, contact_stress_pa : ndarray
        Stamps (s) and mean contact stress per gear (Pa), shape (n, n_gear).
    stress_t_s : ndarray
        Stamps of the stress profiles (s).
    profile_names : tuple of str
        The gears, then "vehicle".
    depths_m : ndarray
        Depth grid of the profiles (m).
    peak_stress_pa : ndarray
        Largest vertical stress across the lateral grid per sample, profile and depth (Pa),
        shape (n, n_profile, n_depth).
    risk_t_s : ndarray
        Stamps of the CompactionRisk verdicts (s).
    risk_names : tuple of str
        "overall", then the gears.
    risk_level, risk_ratio : ndarray
        Level (0/1/2) and worst stress / Pc ratio per verdict and name, shape (n, n_name).
    risk_classes : str
        Name of the risk classes ("terranimo", "horn_fleige"); "" when no verdicts.
    strength_depths_m, pc_pa : ndarray
        Precompression stress profile used (m, Pa); empty when the soil has none.
    gauges : dict of str to GaugeSeries
        Per gauge, in order of first reading.
    degraded : int
        Outputs marked degraded (stale inputs replaced by nominal values).
    warnings : list of str
        What the summary should tell about the input (missing topics, rejected samples...).
    counts : dict of str to int
        Messages read per topic.
    info : dict
        Scenario (name, description, expected_risk) and vehicle name, when known.
    """

    source: str
    bags: tuple
    gear_names: tuple
    start_s: float
    end_s: float
    load_t_s: np.ndarray
    load_n: np.ndarray
    contact_t_s: np.ndarray
    contact_stress_pa: np.ndarray
    stress_t_s: np.ndarray
    profile_names: tuple
    depths_m: np.ndarray
    peak_stress_pa: np.ndarray
    risk_t_s: np.ndarray
    risk_names: tuple
    risk_level: np.ndarray
    risk_ratio: np.ndarray
    risk_classes: str
    strength_depths_m: np.ndarray
    pc_pa: np.ndarray
    gauges: dict
    degraded: int = 0
    warnings: list = field(default_factory=list)
    counts: dict = field(default_factory=dict)
    info: dict = field(default_factory=dict)


class _RunBuilder:
    """Collects samples from either source and turns them into a Run."""

    def __init__(self, source: str, bags):
        self.source, self.bags = source, tuple(str(b) for b in bags)
        self.gear_names: tuple = ()
        self.profile_names: tuple = ()
        self.risk_names: tuple = ()
        self.depths_m = np.zeros(0)
        self.loads, self.contacts, self.stress, self.risk = [], [], [], []
        self.risk_classes = ""
        self.strength = (np.zeros(0), np.zeros(0))
        self.measured: dict[str, list] = {}
        self.predicted: dict[str, list] = {}
        self.sites: dict[str, tuple[float, float]] = {}
        self.degraded: Counter = Counter()
        self.warnings: list[str] = []
        self.counts: Counter = Counter()
        self.skipped: Counter = Counter()
        self.stamps = [math.inf, -math.inf]
        self.info: dict = {}

    def stamp(self, t_s: float) -> None:
        self.stamps = [min(self.stamps[0], t_s), max(self.stamps[1], t_s)]

    def add_loads(self, t_s, names, total_n, degraded_reason: str) -> None:
        if not self._same("gear_names", tuple(names), "/soilcomp/loads"):
            return
        self.loads.append((t_s, np.asarray(total_n, dtype=float)))
        if degraded_reason:
            self.degraded[degraded_reason] += 1

    def add_contacts(self, t_s, names, mean_stress_pa) -> None:
        if self._same("gear_names", tuple(names), "/soilcomp/contact_patches"):
            self.contacts.append((t_s, np.asarray(mean_stress_pa, dtype=float)))

    def add_profiles(self, t_s, names, depths_m, vertical_pa) -> None:
        """Take one set of profiles: vertical_pa per profile, (n_depth, n_lateral) (Pa)."""
        if not self._same("profile_names", tuple(names), "/soilcomp/stress_profiles"):
            return
        if not self.stress:
            self.depths_m = np.asarray(depths_m, dtype=float)
        if any(np.shape(v)[0] != self.depths_m.size for v in vertical_pa) \
                or not np.array_equal(depths_m, self.depths_m):
            self.skipped["/soilcomp/stress_profiles (depth grid changed)"] += 1
            return
        self.stress.append((t_s, np.array([np.max(v, axis=1) for v in vertical_pa],
                                          dtype=float)))

    def add_risk(self, t_s, names, levels, ratios, classes, strength) -> None:
        if not self._same("risk_names", tuple(names), "/soilcomp/risk"):
            return
        self.risk.append((t_s, np.asarray(levels, dtype=np.int8),
                          np.asarray(ratios, dtype=float)))
        self.risk_classes = classes
        self.strength = tuple(np.asarray(s, dtype=float) for s in strength)

    def add_gauge(self, kind: str, gauge_id, t_s, depth_m, lateral_m, stress_pa) -> None:
        """Take a measured or predicted ("measured"/"predicted") reading (s, m, Pa)."""
        self.sites.setdefault(gauge_id, (float(depth_m), float(lateral_m)))
        getattr(self, kind).setdefault(gauge_id, []).append((t_s, stress_pa))

    def _same(self, attr: str, names: tuple, topic: str) -> bool:
        """Keep the names of the first message; skip messages with other names."""
        if not getattr(self, attr):
            setattr(self, attr, names)
        if getattr(self, attr) == names:
            return True
        self.skipped[f"{topic} (names {names} differ from {getattr(self, attr)})"] += 1
        return False

    def build(self) -> Run:
        n_gear, n_prof, n_risk = len(self.gear_names), len(self.profile_names), \
            len(self.risk_names)
        load_t, load = _stack(self.loads, (n_gear,))
        contact_t, contact = _stack(self.contacts, (n_gear,))
        stress_t, stress = _stack(self.stress, (n_prof, self.depths_m.size))
        risk_t = np.array([r[0] for r in self.risk], dtype=float)
        levels = np.array([r[1] for r in self.risk], dtype=np.int8).reshape(-1, n_risk)
        ratios = np.array([r[2] for r in self.risk], dtype=float).reshape(-1, n_risk)
        gauges = {}
        for gauge_id, (depth, lateral) in self.sites.items():
            mt, mv = _columns(self.measured.get(gauge_id, []))
            pt, pv = _columns(self.predicted.get(gauge_id, []))
            gauges[gauge_id] = GaugeSeries(gauge_id, depth, lateral, mt, mv, pt, pv)
        warnings = list(self.warnings)
        warnings += [f"skipped {n} message(s) of {what}" for what, n in self.skipped.items()]
        degraded = sum(self.degraded.values())
        if degraded:
            reason, _ = self.degraded.most_common(1)[0]
            warnings.append(f"{degraded} of {len(self.loads)} load estimates degraded, e.g. "
                            f"{reason[:160]}{'...' if len(reason) > 160 else ''}")
        start, end = self.stamps if self.stamps[0] <= self.stamps[1] else (math.nan, math.nan)
        return Run(self.source, self.bags, self.gear_names, start, end, load_t, load,
                   contact_t, contact, stress_t, self.profile_names, self.depths_m, stress,
                   risk_t, self.risk_names, levels, ratios, self.risk_classes,
                   *self.strength, gauges, degraded, warnings, dict(self.counts),
                   dict(self.info))


def _stack(samples, shape) -> tuple[np.ndarray, np.ndarray]:
    t = np.array([s[0] for s in samples], dtype=float)
    values = np.array([s[1] for s in samples], dtype=float).reshape((len(samples), *shape))
    return t, values


def _columns(pairs) -> tuple[np.ndarray, np.ndarray]:
    """Return stamps and values sorted by stamp, duplicates (two bags with one topic) once."""
    array = np.unique(np.array(pairs, dtype=float).reshape(-1, 2), axis=0)
    return array[:, 0], array[:, 1]


# --- reading bags -----------------------------------------------------------------------------

def _stamp_s(msg) -> float:
    return msg.header.stamp.sec + msg.header.stamp.nanosec * 1e-9


def _connections(reader, path, expected: dict, required=()) -> list:
    """Return the connections on the expected topics, types checked, required ones present."""
    if not reader.connections or not reader.message_count:
        raise NothingToPlayError(f"bag {path} is empty (no messages)")
    found = []
    for conn in reader.connections:
        want = expected.get(conn.topic)
        if want is None:
            continue
        if conn.msgtype != want:
            raise TopicTypeError(f"bag {path}: topic {conn.topic} has type {conn.msgtype}, "
                                 f"expected {want}")
        found.append(conn)
    topics = {c.topic for c in found if c.msgcount}
    missing = [t for t in required if t not in topics]
    if missing:
        present = sorted({c.topic for c in reader.connections})
        raise MissingTopicError(f"bag {path} has no messages on {', '.join(missing)} "
                                f"(its topics: {', '.join(present) or 'none'})")
    return found


def _progress(total: int, enabled: bool | None):
    """Return a tqdm bar on stderr (a no-op when disabled, short or without tqdm)."""
    try:
        from tqdm import tqdm
    except ImportError:
        enabled = False
    if enabled is False or total < PROGRESS_MIN_MESSAGES:
        return _NoBar()
    return tqdm(total=total, file=sys.stderr, unit="msg", desc="analysis", leave=False,
                disable=None if enabled is None else not enabled, mininterval=0.5)


class _NoBar:
    def update(self, n=1):
        """Do nothing."""

    def close(self):
        """Do nothing."""


def _messages(reader, connections, path, store, builder, progress):
    """Yield (topic, message) in log-time order; a corrupt record raises BagReadError."""
    jumps = ClockJumpDetector(str(path), CLOCK_GAP_NS)
    bar = _progress(sum(c.msgcount for c in connections), progress)
    topic = None
    try:
        for conn, log_ns, raw in reader.messages(connections=connections):
            topic = conn.topic
            jumps.recording_gap(topic, log_ns)
            msg = store.deserialize_cdr(raw, conn.msgtype)
            builder.counts[topic] += 1
            builder.stamp(_stamp_s(msg))
            bar.update()
            yield topic, msg
    except BagError:
        raise
    except Exception as err:  # rosbags raises many kinds on corrupt records
        after = f", after one of {topic}" if topic else ""
        raise BagReadError(f"bag {path} is corrupt: cannot read message "
                           f"{sum(builder.counts.values()) + 1}{after}: {err}") from err
    finally:
        bar.close()
    if jumps.gaps:
        builder.warnings.append(f"{path}: the recording clock jumps forward {jumps.gaps} "
                                f"time(s) by more than {CLOCK_GAP_NS / 1e9:g} s")


# --- recorded --------------------------------------------------------------------------------

def from_recorded(bags, progress: bool | None = None) -> Run:
    """Read a Run from bag(s) of recorded graph outputs (and gauge readings).

    Parameters
    ----------
    bags : path or list of paths
        Bag directories or files; the graph outputs and /soil/earth_pressure may be in
        different bags.
    progress : bool, optional
        Progress bar on stderr; None: only on a terminal and long bags.

    Returns
    -------
    Run
        ``source`` "recorded".

    Raises
    ------
    BagReadError
        A bag is missing, truncated or corrupt.
    NothingToPlayError
        A bag is empty; MissingTopicError when no bag has /soilcomp/stress_profiles or
        /soilcomp/risk messages.
    UnknownTypesError
        TopicTypeError when a topic has an unexpected type.
    """
    bags = [bags] if isinstance(bags, str | Path) else list(bags)
    builder = _RunBuilder("recorded", bags)
    store = build_typestore()
    expected = {**OUTPUT_TOPICS, "/soil/earth_pressure": INPUT_TOPICS["/soil/earth_pressure"]}
    handlers = {"/soilcomp/loads": _recorded_loads, "/soilcomp/contact_patches":
                _recorded_contacts, "/soilcomp/stress_profiles": _recorded_profiles,
                "/soilcomp/risk": _recorded_risk,
                "/soilcomp/gauge_prediction": _recorded_gauge("predicted"),
                "/soil/earth_pressure": _recorded_gauge("measured")}
    for path in bags:
        with closing(open_bag(path)) as reader:
            connections = _connections(reader, path, expected)
            for topic, msg in _messages(reader, connections, path, store, builder, progress):
                handlers[topic](builder, msg)
    for topic in ("/soilcomp/stress_profiles", "/soilcomp/risk"):
        if not builder.counts[topic]:
            if not any(builder.counts[t] for t in OUTPUT_TOPICS):
                raise MissingTopicError(f"bag(s) {', '.join(map(str, bags))} hold no graph "
                                        f"outputs ({', '.join(OUTPUT_TOPICS)}); analyse the "
                                        "sensor inputs with --offline")
            builder.warnings.append(f"no messages on {topic}")
    _warn_gauges(builder)
    return builder.build()


def _recorded_loads(builder: _RunBuilder, msg) -> None:
    builder.add_loads(_stamp_s(msg), [g.name for g in msg.gears],
                      [g.total_load for g in msg.gears],
                      msg.degraded_reason or ("degraded" if msg.degraded else ""))


def _recorded_contacts(builder: _RunBuilder, msg) -> None:
    builder.add_contacts(_stamp_s(msg), [p.gear_name for p in msg.patches],
                         [p.mean_stress for p in msg.patches])


def _recorded_profiles(builder: _RunBuilder, msg) -> None:
    if not msg.profiles:
        builder.skipped["/soilcomp/stress_profiles (no profiles)"] += 1
        return
    depths = np.asarray(msg.profiles[0].depths)
    grids = [np.asarray(p.vertical_stress).reshape(len(p.depths), len(p.lateral_offsets))
             for p in msg.profiles]
    builder.add_profiles(_stamp_s(msg), [p.name for p in msg.profiles], depths, grids)


def _recorded_risk(builder: _RunBuilder, msg) -> None:
    verdicts = [msg.overall, *msg.gears]
    builder.add_risk(_stamp_s(msg), ["overall", *(g.name for g in msg.gears)],
                     [v.level for v in verdicts], [v.worst_ratio for v in verdicts],
                     msg.risk_classes, (msg.strength_depths, msg.precompression_stress))


def _recorded_gauge(kind: str):
    def handle(builder: _RunBuilder, msg) -> None:
        builder.add_gauge(kind, msg.gauge_id, _stamp_s(msg), msg.depth, msg.lateral_offset,
                          msg.stress)
    return handle


def _warn_gauges(builder: _RunBuilder) -> None:
    if not builder.measured:
        builder.warnings.append("no gauge readings (/soil/earth_pressure): no agreement")
    elif not builder.predicted:
        builder.warnings.append("no gauge predictions: no agreement")


# --- offline ---------------------------------------------------------------------------------

def monitor_params(path=None) -> dict:
    """Return the parameters of the estimation chain from a monitor.yaml.

    Parameters
    ----------
    path : path, optional
        Parameter file in the ROS 2 format; default config/params/monitor.yaml.

    Returns
    -------
    dict
        The ``/**`` section overlaid with the ``dynamics`` and ``comparator`` sections
        (the stress node has no parameters of its own).

    Raises
    ------
    ScenarioError
        The file is missing or has no ``/**`` ros__parameters.
    """
    path = Path(path) if path else config_dir() / MONITOR_PARAMS
    try:
        data = yaml.safe_load(path.read_text()) or {}
    except (OSError, yaml.YAMLError) as err:
        raise ScenarioError(f"parameter file {path}: {err}") from err
    params = {}
    for section in ("/**", "dynamics", "comparator"):
        values = (data.get(section) or {}).get("ros__parameters")
        if values is None and section == "/**":
            raise ScenarioError(f"parameter file {path}: no '/**: ros__parameters' section")
        params.update(values or {})
    return params


def load_scenario(path) -> dict:
    """Return a bag's scenario.yaml (name, description, configs, expected_risk...).

    Raises
    ------
    ScenarioError
        Unreadable file, not a mapping, or a config path that is not a string.
    """
    path = Path(path)
    try:
        scenario = yaml.safe_load(path.read_text())
    except (OSError, yaml.YAMLError) as err:
        raise ScenarioError(f"scenario {path}: {err}") from err
    if not isinstance(scenario, dict):
        raise ScenarioError(f"scenario {path}: expected a mapping, got {type(scenario).__name__}")
    if not isinstance(scenario.get("parameters") or {}, dict):
        raise ScenarioError(f"scenario {path}: parameters must be a mapping of node parameters")
    for key in ("vehicle_config", "soil_config", "gauge_layout"):
        if key in scenario and not isinstance(scenario[key] or "", str):
            raise ScenarioError(f"scenario {path}: {key} must be a path, got {scenario[key]!r}")
    return scenario


def find_scenario(bag) -> Path | None:
    """Return the scenario.yaml next to or inside a bag, None when there is none."""
    bag = Path(bag)
    for candidate in (bag / "scenario.yaml", bag.parent / "scenario.yaml"):
        if candidate.is_file():
            return candidate
    return None


def _config_path(value: str) -> Path:
    """Resolve a command-line config path: existing relative to cwd, else under config/."""
    return Path(value).resolve() if Path(value).exists() else resolve_config(value)


class OfflineChain:
    """dynamics_node -> stress_node -> comparator_node without ROS, fed one message at a time.

    Parameters
    ----------
    params : dict
        Node parameters (:func:`monitor_params`, scenario overrides applied).
    builder : _RunBuilder
        Receives the outputs.
    """

    def __init__(self, params: dict, builder: _RunBuilder):
        try:
            self.model = build_model(params)
            limits, rate = input_limits(params), params["publish_rate"]
            window = params["agreement_window"]
        except KeyError as err:
            raise ScenarioError(f"node parameters lack {err}") from err
        self.vehicle = self.model.vehicle
        self.inputs = ReadingsAssembler(self.vehicle, limits)
        self.rate = RateLimiter(rate)
        self.builder = builder
        self.rejected: Counter = Counter()
        self.errors: Counter = Counter()
        builder.gear_names = self.vehicle.gear_names
        builder.profile_names = (*self.vehicle.gear_names, "vehicle")
        builder.risk_names = ("overall", *self.vehicle.gear_names)
        builder.info["vehicle"] = self.vehicle.name
        if self.model.strength is None:
            builder.warnings.append(f"soil {self.model.soil.name!r} has no precompression-"
                                    "stress profile: no risk verdicts")
        layout = params.get("gauge_layout") or ""
        self.predictor = None
        if layout:
            self.predictor = GaugePredictor(self.model, load_gauge_layout(
                resolve_config(layout)), window)
        self.handlers = {"/vehicle/imu": self.on_imu, "/vehicle/ground_speed": self.on_speed,
                         "/vehicle/hitch_force": self.on_hitch,
                         "/vehicle/tire_pressure": self.on_tire_pressure,
                         "/soil/earth_pressure": self.on_gauge}

    def handle(self, topic: str, msg) -> None:
        """Route one input message (a rosbags message of the topic's type)."""
        self.handlers[topic](msg)

    def _reject(self, rejected: Rejected | None) -> None:
        if rejected is not None:
            self.rejected[rejected.input] += 1

    def on_speed(self, msg) -> None:
        """Ground speed to the readings (dynamics) and to the odometer (comparator)."""
        stamp, speed = _stamp_s(msg), msg.twist.linear.x
        self._reject(self.inputs.speed(stamp, speed))
        if self.predictor is not None and math.isfinite(speed):
            self._compare(self.predictor.speed, stamp, abs(speed))

    def on_hitch(self, msg) -> None:
        """Hitch force (implement on tractor, N)."""
        force = msg.wrench.force
        self._reject(self.inputs.hitch(_stamp_s(msg), force.x, force.z))

    def on_tire_pressure(self, msg) -> None:
        """Absolute tire pressure (Pa) of the tire named by frame_id."""
        self._reject(self.inputs.tire_pressure(_stamp_s(msg), msg.header.frame_id,
                                               msg.fluid_pressure))

    def on_imu(self, msg) -> None:
        """Compute loads, patches (dynamics), profiles (stress), risk (comparator) of a sample."""
        stamp, a = _stamp_s(msg), msg.linear_acceleration
        result = self.inputs.imu(stamp, a.x, a.y, a.z, self.rate)
        if result is None:
            return
        if isinstance(result, Rejected):
            self._reject(result)
            return
        readings, degraded = result
        try:
            loads, patches = self.model.loads_and_patches(readings)
            profiles = self.model.profiles(patches)
        except ValueError as err:
            self.errors[str(err)] += 1
            return
        b = self.builder
        b.add_loads(stamp, self.vehicle.gear_names, loads.total_n, degraded)
        b.add_contacts(stamp, self.vehicle.gear_names, [p.mean_stress_pa for p in patches])
        profile_list = [*profiles.per_gear, profiles.vehicle]
        b.add_profiles(stamp, b.profile_names, self.model.depths_m,
                       [p.vertical_pa for p in profile_list])
        risk = self.model.risk(profiles)
        if risk is not None:
            verdicts = [risk.overall, *risk.per_gear.values()]
            strength = self.model.strength
            b.add_risk(stamp, b.risk_names, [int(v.level) for v in verdicts],
                       [v.worst_ratio for v in verdicts], _classes_name(self.model),
                       (strength.depths_m, strength.pc_pa))
        if self.predictor is not None:
            self._compare(self.predictor.set_patches, patches, stamp)

    def on_gauge(self, msg) -> None:
        """Keep a gauge reading as measured; predict at the gauge as the comparator does."""
        stamp = _stamp_s(msg)
        if math.isfinite(msg.stress):
            self.builder.add_gauge("measured", msg.gauge_id, stamp, msg.depth,
                                   msg.lateral_offset, msg.stress)
        else:
            self.rejected[f"gauge {msg.gauge_id} (non-finite stress)"] += 1
            return
        if self.predictor is None:
            return
        if msg.gauge_id not in self.predictor.sites:
            self.rejected[f"gauge {msg.gauge_id} (not in the layout)"] += 1
            return
        self._compare(self.predictor.reading, msg.gauge_id, stamp, msg.depth,
                      msg.lateral_offset, msg.stress)

    def _compare(self, take, *sample) -> None:
        """Hand a sample to the gauge predictor; keep the predictions it completes."""
        try:
            comparisons = take(*sample)
        except ValueError as err:
            self.errors[f"no prediction at the gauges: {err}"] += 1
            return
        for c in comparisons:
            if not math.isnan(c.predicted_pa):
                self.builder.add_gauge("predicted", c.gauge_id, c.stamp_s, c.depth_m,
                                       c.lateral_m, c.predicted_pa)

    def finish(self) -> None:
        """Hand the counts of rejected samples and model errors to the builder as warnings."""
        w = self.builder.warnings
        w += [f"{n} sample(s) of {name} rejected" for name, n in self.rejected.items()]
        w += [f"{n} sample(s) without estimate: {err}" for err, n in self.errors.items()]
        if self.predictor is None:
            w.append("no gauge layout: gauge readings are not predicted")


def _classes_name(model: CompactionModel) -> str:
    classes = model.risk_classes
    return classes if isinstance(classes, str) else classes.name


def offline_params(scenario=None, vehicle_config=None, soil_config=None, gauge_layout=None,
                   params_file=None) -> tuple[dict, dict]:
    """Return (node parameters, scenario) for an offline run.

    monitor.yaml (or ``params_file``) gives the defaults; a scenario.yaml's ``parameters``
    and its vehicle_config, soil_config and gauge_layout override them; explicit paths
    override both (relative to config/, or existing relative to the working directory).
    """
    params = monitor_params(params_file)
    info = load_scenario(scenario) if scenario else {}
    params.update(info.get("parameters") or {})
    for key, value in (("vehicle_config", vehicle_config), ("soil_config", soil_config),
                       ("gauge_layout", gauge_layout)):
        if value is not None:
            params[key] = str(_config_path(value)) if value else ""
        elif key in info:
            params[key] = info[key] or ""
    return params, info


def offline(input_bag, scenario=None, vehicle_config=None, soil_config=None, gauge_layout=None,
            params_file=None, progress: bool | None = None) -> Run:
    """Drive a bag of sensor inputs through the estimation chain without ROS.

    Parameters
    ----------
    input_bag : path
        Bag with /vehicle/imu (required), /vehicle/ground_speed, /vehicle/hitch_force,
        /vehicle/tire_pressure and /soil/earth_pressure.
    scenario : path, optional
        scenario.yaml of the bag (vehicle_config, soil_config, gauge_layout, expected_risk);
        default: the one next to or inside the bag (:func:`find_scenario`), if any.
    vehicle_config, soil_config, gauge_layout : str, optional
        Override paths (relative to config/ or to the working directory); gauge_layout ""
        means no gauges.
    params_file : path, optional
        Node parameters; default config/params/monitor.yaml.
    progress : bool, optional
        Progress bar on stderr; None: only on a terminal and long bags.

    Returns
    -------
    Run
        ``source`` "offline".

    Raises
    ------
    BagReadError, NothingToPlayError, UnknownTypesError
        As :func:`from_recorded`; MissingTopicError without /vehicle/imu messages.
    ValueError
        ScenarioError or ConfigError naming the file and key that is wrong.
    """
    params, info = offline_params(scenario or find_scenario(input_bag), vehicle_config,
                                  soil_config, gauge_layout, params_file)
    builder = _RunBuilder("offline", [input_bag])
    builder.info.update({k: info[k] for k in ("name", "description", "expected_risk")
                         if k in info})
    chain = OfflineChain(params, builder)
    store = build_typestore()
    with closing(open_bag(input_bag)) as reader:
        connections = _connections(reader, input_bag, INPUT_TOPICS, required=("/vehicle/imu",))
        needed = [t for t in INPUT_TOPICS
                  if t != "/vehicle/tire_pressure" or chain.inputs.tire_guards]
        for topic in needed:
            if not any(c.topic == topic and c.msgcount for c in connections):
                builder.warnings.append(f"bag {input_bag} has no {topic}: "
                                        + ("no gauge comparison" if topic.startswith("/soil")
                                           else "nominal values used"))
        for topic, msg in _messages(reader, connections, input_bag, store, builder, progress):
            chain.handle(topic, msg)
    chain.finish()
    if not builder.loads:
        raise MissingTopicError(f"bag {input_bag}: no usable /vehicle/imu sample "
                                f"({'; '.join(builder.warnings)})")
    _warn_gauges(builder)
    return builder.build()


# --- summary ---------------------------------------------------------------------------------

@dataclass(frozen=True)
class GaugeAgreement:
    """Agreement of predicted with measured stress at one gauge (seed 000 Tables 2-4).

    Attributes
    ----------
    gauge_id : str
        Gauge identifier.
    depth_m, lateral_m : float
        Gauge depth and lateral offset (m).
    n : int
        Pairs compared (readings while the gear passes).
    r : float
        Pearson correlation of the pairs (NaN with fewer than 2 or no variance).
    bias_pa, rmse_pa : float
        Mean and RMS of predicted minus measured (Pa), NaN without pairs.
    peak_measured_pa, peak_predicted_pa : float
        Largest measured (all readings) and predicted stress (Pa), NaN without any.
    """

    gauge_id: str
    depth_m: float
    lateral_m: float
    n: int
    r: float
    bias_pa: float
    rmse_pa: float
    peak_measured_pa: float
    peak_predicted_pa: float


@dataclass(frozen=True)
class RunSummary:
    """What happened to the soil in a run.

    Attributes
    ----------
    source : str
        "recorded" or "offline".
    bags : tuple of str
        Bags read.
    duration_s : float
        Last minus first stamp (s).
    depths_m : ndarray
        Depth grid (m).
    peak_stress_pa : dict of str to ndarray
        Per gear and "vehicle": largest vertical stress over time and lateral at each depth (Pa).
    pc_pa : ndarray
        Precompression stress at ``depths_m`` (Pa); empty without a strength profile.
    peak_load_n, peak_contact_stress_pa : dict of str to float
        Per gear: largest total load (N) and mean contact stress (Pa).
    time_at_level_s : dict of str to ndarray
        Per "overall" and gear: seconds at NO_RISK, RISK, HIGH_RISK.
    worst_level : dict of str to int
        Per "overall" and gear: highest level reached (-1 without verdicts).
    worst_ratio : dict of str to float
        Per "overall" and gear: largest stress / Pc ratio.
    risk_classes : str
        Risk classes of the verdicts.
    gauges : dict of str to GaugeAgreement
        Per gauge.
    warnings : tuple of str
        Problems with the input.
    info : dict
        Scenario and vehicle, when known.
    """

    source: str
    bags: tuple
    duration_s: float
    depths_m: np.ndarray
    peak_stress_pa: dict
    pc_pa: np.ndarray
    peak_load_n: dict
    peak_contact_stress_pa: dict
    time_at_level_s: dict
    worst_level: dict
    worst_ratio: dict
    risk_classes: str
    gauges: dict
    warnings: tuple
    info: dict

    def peak_at(self, name: str, depth_m: float) -> float:
        """Return the peak vertical stress of ``name`` at ``depth_m`` (m), linear in depth (Pa)."""
        return float(np.interp(depth_m, self.depths_m, self.peak_stress_pa[name]))

    def pc_at(self, depth_m: float) -> float:
        """Return the precompression stress at ``depth_m`` (m) (Pa); NaN without a profile."""
        return float(np.interp(depth_m, self.depths_m, self.pc_pa)) if self.pc_pa.size \
            else math.nan


def hold_durations(t_s) -> np.ndarray:
    """Return how long each verdict at stamps ``t_s`` (s, increasing) holds (s).

    A verdict holds until the next one, at most twice the median interval (a gap in the record
    is not time at a level); the last holds one median interval; a single verdict holds 0 s.
    """
    t = np.asarray(t_s, dtype=float)
    if t.size < 2:
        return np.zeros(t.size)
    steps = np.diff(t)
    median = float(np.median(steps))
    return np.append(np.clip(steps, 0.0, 2.0 * median), median)


def summarize(run: Run) -> RunSummary:
    """Reduce a Run to its summary (peaks per depth, time at each risk level, gauge agreement).

    Parameters
    ----------
    run : Run
        From :func:`from_recorded` or :func:`offline`.

    Returns
    -------
    RunSummary
        Stresses in Pa, depths in m, times in s.
    """
    peaks = {name: (run.peak_stress_pa[:, i].max(axis=0) if run.stress_t_s.size
                    else np.full(run.depths_m.size, math.nan))
             for i, name in enumerate(run.profile_names)}
    pc = np.interp(run.depths_m, run.strength_depths_m, run.pc_pa) if run.pc_pa.size \
        else np.zeros(0)
    order = np.argsort(run.risk_t_s, kind="stable")
    held = hold_durations(run.risk_t_s[order])
    levels = run.risk_level[order]
    time_at, worst_level, worst_ratio = {}, {}, {}
    for i, name in enumerate(run.risk_names):
        time_at[name] = np.array([held[levels[:, i] == lv].sum() for lv in LEVELS])
        worst_level[name] = int(levels[:, i].max()) if levels.size else -1
        worst_ratio[name] = float(run.risk_ratio[:, i].max()) if levels.size else math.nan

    def column_peak(values, i):
        return float(values[:, i].max()) if values.size else math.nan

    return RunSummary(
        run.source, run.bags, run.end_s - run.start_s, run.depths_m, peaks, pc,
        {g: column_peak(run.load_n, i) for i, g in enumerate(run.gear_names)},
        {g: column_peak(run.contact_stress_pa, i) for i, g in enumerate(run.gear_names)},
        time_at, worst_level, worst_ratio, run.risk_classes,
        {gid: gauge_agreement(series) for gid, series in run.gauges.items()},
        tuple(run.warnings), dict(run.info))


def gauge_agreement(series: GaugeSeries) -> GaugeAgreement:
    """Pair each prediction with the reading of the same stamp and return their agreement."""
    agreement = RunningAgreement()
    order = np.argsort(series.measured_t_s, kind="stable")
    measured_t, measured = series.measured_t_s[order], series.measured_pa[order]
    if measured_t.size:
        index = np.clip(np.searchsorted(measured_t, series.predicted_t_s), 1, measured_t.size)
        for t, predicted, lo in zip(series.predicted_t_s, series.predicted_pa, index,
                                    strict=True):
            near = lo - 1 if lo == measured_t.size or \
                abs(measured_t[lo - 1] - t) <= abs(measured_t[lo] - t) else lo
            if abs(measured_t[near] - t) <= STAMP_MATCH_S:
                agreement.add(float(predicted), float(measured[near]))
    return GaugeAgreement(
        series.gauge_id, series.depth_m, series.lateral_m, agreement.n, agreement.r,
        agreement.bias, agreement.rmse,
        float(series.measured_pa.max()) if series.measured_pa.size else math.nan,
        float(series.predicted_pa.max()) if series.predicted_pa.size else math.nan)


# --- command ---------------------------------------------------------------------------------

EXIT_CODES = {EXIT_OK: "summary printed and report written",
              EXIT_ERROR: "the analysis or the report failed",
              EXIT_USAGE: "bad command line, scenario, parameter or config file",
              EXIT_BAG_UNREADABLE: "a bag is missing, truncated or corrupt",
              EXIT_NOTHING_TO_PLAY: "a bag is empty or lacks the topics the analysis needs",
              EXIT_UNKNOWN_TYPES: "a topic has an unexpected message type",
              EXIT_INTERRUPTED: "interrupted"}


def _parser() -> argparse.ArgumentParser:
    epilog = "exit codes:\n" + "\n".join(f"  {code:3d}  {text}" for code, text in
                                         EXIT_CODES.items())
    parser = argparse.ArgumentParser(
        prog="python -m soilcomp_ros.bag.analysis", epilog=epilog,
        formatter_class=argparse.RawDescriptionHelpFormatter,
        description="Summarise a run (peak stress per depth and running gear, time at each "
                    "risk level, agreement with each gauge) and write plots and an HTML "
                    "page. A bag with graph outputs (/soilcomp/...) is read as recorded; a bag "
                    "of sensor inputs only, or any bag with --offline, is driven through the "
                    "estimation chain without ROS.")
    parser.add_argument("bags", nargs="+", metavar="BAG",
                        help="bag directory or file; recorded: outputs and gauge readings may "
                             "be in two bags")
    parser.add_argument("--offline", action="store_true",
                        help="compute the outputs from the sensor inputs of BAG (no ROS)")
    parser.add_argument("--scenario", help="scenario.yaml (default: the one inside BAG)")
    parser.add_argument("--vehicle", help="vehicle YAML (relative to config/ or cwd)")
    parser.add_argument("--soil", help="soil YAML (relative to config/ or cwd)")
    parser.add_argument("--gauges", help="gauge layout YAML; '' for none")
    parser.add_argument("--params", help="node parameter file (default "
                                         f"config/{MONITOR_PARAMS})")
    parser.add_argument("--out", type=Path,
                        help="report directory (default ./analysis_<bag name>)")
    parser.add_argument("--no-report", action="store_true", help="print the summary only")
    parser.add_argument("--no-progress", action="store_true", help="no progress bar")
    return parser


def _has_outputs(bags) -> bool:
    for path in bags:
        with closing(open_bag(path)) as reader:
            if any(c.topic in ("/soilcomp/stress_profiles", "/soilcomp/risk") and c.msgcount
                   for c in reader.connections):
                return True
    return False


def analyse(args) -> tuple[Run, RunSummary]:
    """Run the analysis the parsed command line asks for; return the Run and its summary."""
    progress = False if args.no_progress else None
    scenario = args.scenario or find_scenario(args.bags[0])
    offline_mode = args.offline or not _has_outputs(args.bags)
    if offline_mode:
        if len(args.bags) > 1:
            raise ScenarioError("offline analysis takes one input bag, got "
                                f"{len(args.bags)}")
        run = offline(args.bags[0], scenario, args.vehicle, args.soil, args.gauges,
                      args.params, progress)
        if not args.offline:
            run.warnings.insert(0, "no graph outputs in the bag: analysed offline")
    else:
        run = from_recorded(args.bags, progress)
        if scenario:
            info = load_scenario(scenario)
            run.info.update({k: info[k] for k in ("name", "description", "expected_risk")
                             if k in info})
    return run, summarize(run)


def main(argv=None) -> int:
    """Print the summary of a run and write its report; return an exit code (see --help)."""
    logging.basicConfig(level=logging.WARNING, format="%(levelname)s %(name)s: %(message)s")
    args = _parser().parse_args(argv)
    from soilcomp_ros.bag.report import format_summary, write_report

    try:
        run, summary = analyse(args)
        print(format_summary(summary))
        if not args.no_report:
            out = args.out or Path(f"analysis_{Path(args.bags[0]).resolve().stem}")
            for path in write_report(run, summary, out):
                print(f"wrote {path}")
    except BagError as err:
        LOG.error("%s", err)
        return err.exit_code
    except ValueError as err:  # ScenarioError, ConfigError: bad input files
        LOG.error("%s", err)
        return EXIT_USAGE
    except OSError as err:
        LOG.error("cannot write the report: %s", err)
        return EXIT_ERROR
    except KeyboardInterrupt:
        return EXIT_INTERRUPTED
    return EXIT_OK


if __name__ == "__main__":
    sys.exit(main())
