"""A Run from a bag of sensor inputs, computed without ROS by the nodes' own chain.

The inputs are read in log-time order and handed to ``soilcomp_ros.pipeline.chain.OfflineChain``
(the stages the dynamics, stress and comparator nodes run), with the parameters a replay
would give the nodes: config/params/monitor.yaml (the parameter table's defaults), then the
``parameters`` of the bag's scenario.yaml and its vehicle, soil and gauge layout, then explicit
overrides.
"""
from __future__ import annotations

import math
from contextlib import closing
from pathlib import Path

import yaml

from soilcomp_ros.bag.common import BagReadError, build_typestore, open_bag
from soilcomp_ros.bag.reading import MissingTopicError, connections, messages
from soilcomp_ros.bag.recorded import warn_gauges
from soilcomp_ros.bag.run import GNSS_TOPICS, INPUT_TOPICS, MOISTURE_TOPICS, Run, RunBuilder
from soilcomp_ros.graph import CHAIN_NODES, command_line_config, config_dir, resolve_config
from soilcomp_ros.physics.gauge import load_gauge_layout
from soilcomp_ros.pipeline.advisor import AdviceStage
from soilcomp_ros.pipeline.chain import OfflineChain, stamp_seconds
from soilcomp_ros.pipeline.mapper import open_mapper
from soilcomp_ros.pipeline.moisture import MoistureStrength
from soilcomp_ros.pipeline.params import (
    NODE_PARAMS,
    build_model,
    input_limits,
    map_settings,
    moisture_limits,
    params_file_values,
)

MONITOR_PARAMS = "params/monitor.yaml"
"""Node parameters of the estimation chain, relative to config/."""
SCENARIO_KEYS = ("vehicle_config", "soil_config", "gauge_layout")


class ScenarioError(ValueError):
    """A scenario.yaml or parameter file is unusable (names the file and the key)."""


def monitor_params(path=None) -> dict:
    """Return the estimation chain's parameters from a ROS 2 parameter file.

    Parameters
    ----------
    path : path, optional
        Parameter file; default config/params/monitor.yaml.

    Returns
    -------
    dict
        The table's defaults of the three nodes, overlaid with what the file sets for
        ``dynamics``, ``stress`` and ``comparator``, section by section as the nodes read it
        (:func:`~soilcomp_ros.pipeline.params.params_file_values`).

    Raises
    ------
    ScenarioError
        The file is missing, not YAML, not a mapping of node sections, or sets a parameter
        the nodes do not have, or a value that is not valid.
    """
    path = Path(path) if path else config_dir() / MONITOR_PARAMS
    params = {p.name: p.default for node in CHAIN_NODES for p in NODE_PARAMS[node]}
    try:
        per_node = params_file_values(path, CHAIN_NODES)   # what the nodes read of it
    except ValueError as err:
        raise ScenarioError(str(err)) from err
    for node in CHAIN_NODES:
        params.update({k: v for k, v in per_node[node].items() if k in params})
    return params


def checked_params(values: dict, where: str) -> dict:
    """Return ``values`` checked against the chain's parameter table.

    Raises
    ------
    ScenarioError
        A name no node of the chain has, or a value that is not valid for it.
    """
    known = {p.name: p for node in CHAIN_NODES for p in NODE_PARAMS[node]}
    known["use_sim_time"] = None
    for name, value in values.items():
        if name not in known:
            raise ScenarioError(f"{where}: no node of the chain has a parameter {name!r}")
        problem = known[name].check(value) if known[name] else None
        if problem:
            raise ScenarioError(f"{where}: {problem}")
    return {k: v for k, v in values.items() if k != "use_sim_time"}


def load_scenario(path) -> dict:
    """Return a bag's scenario.yaml (name, description, configs, parameters, expected_risk).

    Raises
    ------
    BagReadError
        The file is not YAML (exit code 3, as any corrupt part of a bag).
    ScenarioError
        Missing file, not a mapping, a config path that is not a string, or parameters
        the chain does not have or cannot take.
    """
    path = Path(path)
    try:
        scenario = yaml.safe_load(path.read_text())
    except OSError as err:
        raise ScenarioError(f"scenario {path}: {err}") from err
    except (UnicodeDecodeError, yaml.YAMLError) as err:    # a bag's own file, corrupt
        raise BagReadError(f"scenario {path} is not YAML: {' '.join(str(err).split())}") from err
    if not isinstance(scenario, dict):
        raise ScenarioError(f"scenario {path}: expected a mapping, got {type(scenario).__name__}")
    if not isinstance(scenario.get("parameters") or {}, dict):
        raise ScenarioError(f"scenario {path}: parameters must be a mapping of node parameters")
    for key in SCENARIO_KEYS:
        if key in scenario and not isinstance(scenario[key] or "", str):
            raise ScenarioError(f"scenario {path}: {key} must be a path, got {scenario[key]!r}")
    checked_params(scenario.get("parameters") or {}, f"scenario {path}")
    return scenario


def find_scenario(bag) -> Path | None:
    """Return the scenario.yaml next to or inside a bag, None when there is none."""
    bag = Path(bag)
    for candidate in (bag / "scenario.yaml", bag.parent / "scenario.yaml"):
        if candidate.is_file():
            return candidate
    return None


def scenario_params(scenario: dict) -> dict:
    """Return the node parameters a scenario sets: its ``parameters`` and config paths."""
    params = dict(scenario.get("parameters") or {})
    params.update({key: scenario[key] or "" for key in SCENARIO_KEYS if key in scenario})
    return params


def offline_params(scenario=None, vehicle_config=None, soil_config=None, gauge_layout=None,
                   params_file=None) -> tuple[dict, dict]:
    """Return (node parameters, scenario) for an offline run.

    monitor.yaml (or ``params_file``) gives the defaults; a scenario.yaml's ``parameters``
    and its vehicle_config, soil_config and gauge_layout override them; explicit paths
    override both (relative to config/, or existing relative to the working directory).
    """
    params = monitor_params(params_file)
    info = load_scenario(scenario) if scenario else {}
    params.update(scenario_params(info))
    for key, value in (("vehicle_config", vehicle_config), ("soil_config", soil_config),
                       ("gauge_layout", gauge_layout)):
        if value is not None:
            params[key] = str(command_line_config(value)) if value else ""
    return params, info


def chain_of(params: dict) -> OfflineChain:
    """Return the OfflineChain that the nodes with ``params`` run.

    Raises
    ------
    ValueError
        (ConfigError, ScenarioError) naming the file and key or the parameter.
    """
    model = build_model(params)
    layout = load_gauge_layout(resolve_config(params["gauge_layout"])) \
        if params["gauge_layout"] else None
    judged = model.strength is not None
    mapper = open_mapper(model, map_settings(params), params["field_map"]) if judged else None
    moisture = MoistureStrength(model.soil, moisture_limits(params)) if judged else None
    advisor = AdviceStage.from_params(model, params) if judged else None
    return OfflineChain(model, input_limits(params), params["publish_rate"],
                        params["risk_classes"], params["risk_min_depth"], layout,
                        params["agreement_window"], params["gauge_rate"], mapper, moisture,
                        advisor)


class _Outputs:
    """Hands the chain's outputs to a RunBuilder, as the recording would hold them."""

    def __init__(self, chain: OfflineChain, builder: RunBuilder) -> None:
        self.chain, self.builder = chain, builder
        model = chain.loads.model
        self.gears = model.vehicle.gear_names
        self.strength = model.strength
        builder.gear_names = self.gears
        builder.profile_names = (*self.gears, "vehicle")
        builder.risk_names = ("overall", *self.gears)
        builder.info.update(vehicle=model.vehicle.name, soil=model.soil.name)
        self.depths = model.depths_m

    def __call__(self, outputs) -> None:
        b = self.builder
        estimate, stress, verdict = outputs.estimate, outputs.stress, outputs.verdict
        if estimate is not None:
            if estimate.patches is None:
                b.add_contacts(estimate.stamp_s, (), ())
            else:
                b.add_loads(estimate.stamp_s, self.gears, estimate.loads.total_n,
                            estimate.degraded_reason)
                b.add_contacts(estimate.stamp_s, self.gears,
                               [p.mean_stress_pa for p in estimate.patches],
                               [p.model for p in estimate.patches])
        if stress is not None:
            names = [p.name for p in stress.profiles]
            b.add_profiles(stress.stamp_s, names, self.depths,
                           [p.vertical_pa for p in stress.profiles])
        if verdict is not None:
            self._verdict(verdict)
        for scan in outputs.predictions:
            b.counts["soilcomp/gauge_prediction"] += 1
            for c in scan.comparisons:
                b.add_gauge("predicted", c.gauge_id, c.stamp_s, c.depth_m, c.lateral_m,
                            c.predicted_pa)

    def _verdict(self, verdict) -> None:
        strength = (self.strength.depths_m, self.strength.pc_pa)
        classes = self.chain.judge.classes.name
        if verdict.overall is None:
            n = len(self.gears) + 1
            self.builder.add_risk(verdict.stamp_s, self.builder.risk_names, [3] * n,
                                  [math.nan] * n, classes, strength,
                                  verdict.not_assessed_reason)
            return
        assessments = [verdict.overall, *verdict.per_gear.values()]
        self.builder.add_risk(verdict.stamp_s, self.builder.risk_names,
                              [int(a.level) for a in assessments],
                              [a.worst_ratio for a in assessments], classes, strength,
                              depths_m=[a.worst_depth_m for a in assessments])


def offline(input_bag, scenario=None, vehicle_config=None, soil_config=None, gauge_layout=None,
            params_file=None, progress: bool | None = None, namespace: str = "/",
            start_offset_s: float = 0.0) -> Run:
    """Drive a bag of sensor inputs through the estimation chain without ROS.

    Parameters
    ----------
    input_bag : path
        Bag with vehicle/imu (required), vehicle/ground_speed, vehicle/hitch_force,
        vehicle/tire_pressure and soil/earth_pressure (under ``namespace``).
    scenario : path, optional
        scenario.yaml of the bag; default: the one next to or inside the bag, if any.
    vehicle_config, soil_config, gauge_layout : str, optional
        Override paths (relative to config/ or to the working directory); gauge_layout ""
        means no gauges.
    params_file : path, optional
        Node parameters; default config/params/monitor.yaml.
    progress : bool, optional
        Progress bar on stderr; None: only on a terminal and long bags.
    namespace : str
        Namespace the inputs were recorded under.
    start_offset_s : float
        Skip the first seconds of the bag (as a replay with that start offset does).

    Returns
    -------
    Run
        ``source`` "offline".

    Raises
    ------
    BagReadError, NothingToPlayError, UnknownTypesError
        As :func:`~soilcomp_ros.bag.recorded.from_recorded`; MissingTopicError without IMU
        messages.
    ValueError
        ScenarioError or ConfigError naming the file and key that is wrong.
    """
    params, info = offline_params(scenario or find_scenario(input_bag), vehicle_config,
                                  soil_config, gauge_layout, params_file)
    builder = RunBuilder("offline", [input_bag])
    builder.info.update({k: info[k] for k in ("name", "description", "expected_risk")
                         if k in info})
    chain = chain_of(params)
    if chain.judge is None:
        builder.warnings.append(f"soil {chain.loads.model.soil.name!r} has no "
                                "precompression-stress profile: no risk verdicts")
    record = _Outputs(chain, builder)
    if chain.judge is not None:
        builder.info["risk_min_depth_m"] = float(params["risk_min_depth"])
    routes = {"vehicle/imu": chain.imu, "vehicle/ground_speed": chain.speed,
              "vehicle/hitch_force": chain.hitch, "vehicle/tire_pressure": chain.tire_pressure,
              "soil/earth_pressure": chain.scan, "vehicle/fix": chain.fix,
              "vehicle/heading": chain.heading, "soil/moisture": chain.soil_moisture}
    store = build_typestore()
    with closing(open_bag(input_bag)) as reader:
        found = connections(reader, input_bag,
                            {**INPUT_TOPICS, **GNSS_TOPICS, **MOISTURE_TOPICS},
                            required=("vehicle/imu",),
                            namespace=namespace)
        builder.warnings += missing_input_warnings(input_bag, found, chain)
        start_ns = reader.start_time + round(start_offset_s * 1e9)
        for topic, msg in messages(reader, found, input_bag, store, builder.counts, progress,
                                   start_ns, skipped=builder.skipped):
            builder.stamp(stamp_seconds(msg.header))
            if topic == "soil/earth_pressure":
                for i, gauge_id in enumerate(msg.gauge_ids):
                    builder.add_gauge("measured", gauge_id, stamp_seconds(msg.header),
                                      msg.depths[i], msg.lateral_offsets[i], msg.stress[i])
            elif topic == "vehicle/ground_speed":
                builder.add_speed(stamp_seconds(msg.header), msg.twist.linear.x)
            record(routes[topic](msg))
    chain.finish()
    if chain.mapper is not None:
        builder.field_map = chain.mapper.map
    if chain.worst_advice is not None:
        builder.advice = chain.worst_advice.lines
        builder.advice_t_s = chain.worst_advice.stamp_s
    for name, health in _healths(chain).items():
        builder.add_rejections(name, health.rejected, health.last_rejection)
    if not builder.stress:
        raise MissingTopicError(f"bag {input_bag}: no IMU sample was due "
                                f"({'; '.join(builder.warnings) or 'no usable stamp'})")
    if chain.gauges is None:
        builder.warnings.append("no gauge layout: gauge readings are not predicted")
    warn_gauges(builder)
    run = builder.build()
    if chain.mapper is not None:         # last, as a replay adds the map node's (live_field_map)
        run.warnings += chain.mapper.warnings()
    return run


def _healths(chain: OfflineChain) -> dict:
    """Every input health of the chain by check name, as the nodes' /diagnostics name them."""
    healths = {**chain.loads.health, "tire_pressure": chain.loads.misnamed_tires}
    if chain.mapper is not None:
        healths.update(fix=chain.mapper.fix_health, heading=chain.mapper.heading_health)
    if chain.moisture is not None:
        healths["soil_moisture"] = chain.moisture.health
    if chain.gauges is not None:
        healths.update(chain.gauges.health)
        healths["earth_pressure"] = chain.gauges.unknown
    return healths


def missing_input_warnings(bag, found: dict, chain: OfflineChain) -> list[str]:
    """Return a warning for every input the chain uses that the bag lacks.

    Not for the GNSS topics: without them the run has no field map (and no summary lines of
    one), which is no fault of the verdicts; the map node's /diagnostics say it live.
    """
    warnings = []
    for topic in INPUT_TOPICS:
        if topic == "vehicle/tire_pressure" and not chain.loads.inputs.tires:
            continue
        if topic == "soil/earth_pressure" and chain.gauges is None:
            continue
        if not any(c.msgcount for c in found.get(topic, [])):
            warnings.append(f"bag {bag} has no {topic}: " + (
                "no gauge comparison" if topic.startswith("soil") else "nominal values used"))
    return warnings
