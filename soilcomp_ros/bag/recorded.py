"""A Run from bag(s) of recorded graph outputs (no ROS).

The graph's outputs (soilcomp/loads, contact_patches, stress_profiles, risk, gauge_prediction),
the gauge scans (soil/earth_pressure, from the same bag or the input bag) and the nodes' last
/diagnostics: the rejected samples per input they count are the same warnings the offline
analysis gives, and their "model" check names the vehicle and the soil.
"""
from __future__ import annotations

from contextlib import closing
from pathlib import Path

import numpy as np

from soilcomp_ros.bag.common import build_typestore, open_bag
from soilcomp_ros.bag.reading import MissingTopicError, connections, messages
from soilcomp_ros.bag.run import INPUT_TOPICS, NOT_ASSESSED, OUTPUT_TOPICS, Run, RunBuilder
from soilcomp_ros.graph import CHAIN_NODES
from soilcomp_ros.pipeline.chain import stamp_seconds

DIAGNOSTICS = "/diagnostics"
INPUT_CHECKS = ("dynamics", "comparator", "map")
"""Nodes whose /diagnostics count the samples each input rejected."""


def from_recorded(bags, progress: bool | None = None, namespace: str = "/") -> Run:
    """Read a Run from bag(s) of recorded graph outputs (and gauge scans).

    Parameters
    ----------
    bags : path or list of paths
        Bag directories or files; the graph outputs and soil/earth_pressure may be in
        different bags.
    progress : bool, optional
        Progress bar on stderr; None: only on a terminal and long bags.
    namespace : str
        Namespace the graph ran in.

    Returns
    -------
    Run
        ``source`` "recorded".

    Raises
    ------
    BagReadError
        A bag is missing, truncated or corrupt.
    NothingToPlayError
        A bag is empty; MissingTopicError when no bag has stress profiles or verdicts.
    UnknownTypesError
        TopicTypeError when a topic has an unexpected type.
    """
    bags = [bags] if isinstance(bags, str | Path) else list(bags)
    builder = RunBuilder("recorded", bags)
    store = build_typestore()
    expected = {**OUTPUT_TOPICS, **{t: INPUT_TOPICS[t] for t in ("soil/earth_pressure",
                                                                  "vehicle/ground_speed")}}
    handlers = {"soilcomp/loads": _loads, "soilcomp/contact_patches": _contacts,
                "soilcomp/stress_profiles": _profiles, "soilcomp/risk": _risk,
                "soilcomp/gauge_prediction": _gauges("predicted"),
                "soil/earth_pressure": _gauges("measured"),
                "vehicle/ground_speed": lambda b, msg: b.add_speed(stamp_seconds(msg.header),
                                                                    msg.twist.linear.x)}
    last_diagnostics = {}
    for path in bags:
        with closing(open_bag(path)) as reader:
            found = connections(reader, path, expected, namespace=namespace)
            for topic, msg in messages(reader, found, path, store, builder.counts, progress,
                                       skipped=builder.skipped):
                builder.stamp(stamp_seconds(msg.header))
                handlers[topic](builder, msg)
            checks, model = _last_checks(reader, store, builder.skipped)
            last_diagnostics.update(checks)
            builder.info.update(model)
    for topic in ("soilcomp/stress_profiles", "soilcomp/risk"):
        if not builder.counts[topic]:
            if not any(builder.counts[t] for t in OUTPUT_TOPICS):
                raise MissingTopicError(f"bag(s) {', '.join(map(str, bags))} hold no graph "
                                        f"outputs ({', '.join(OUTPUT_TOPICS)}); analyse the "
                                        "sensor inputs with --offline")
            builder.warnings.append(f"no messages on {topic}")
    for name, (rejected, reason) in last_diagnostics.items():
        builder.add_rejections(name, rejected, reason)
    warn_gauges(builder)
    return builder.build()


def _loads(builder: RunBuilder, msg) -> None:
    builder.add_loads(stamp_seconds(msg.header), [g.name for g in msg.gears],
                      [g.total_load for g in msg.gears],
                      msg.degraded_reason or ("degraded" if msg.degraded else ""))


def _contacts(builder: RunBuilder, msg) -> None:
    builder.add_contacts(stamp_seconds(msg.header), [p.gear_name for p in msg.patches],
                         [p.mean_stress for p in msg.patches], [p.model for p in msg.patches])


def _profiles(builder: RunBuilder, msg) -> None:
    stamp = stamp_seconds(msg.header)
    if not msg.profiles:
        builder.add_profiles(stamp, (), None, ())
        return
    depths = np.asarray(msg.profiles[0].depths)
    grids = [np.asarray(p.vertical_stress).reshape(len(p.depths), len(p.lateral_offsets))
             for p in msg.profiles]
    builder.add_profiles(stamp, [p.name for p in msg.profiles], depths, grids)


def _risk(builder: RunBuilder, msg) -> None:
    verdicts = [msg.overall, *msg.gears]
    reason = msg.overall.reason if msg.overall.level == NOT_ASSESSED else ""
    builder.add_risk(stamp_seconds(msg.header), ["overall", *(g.name for g in msg.gears)],
                     [v.level for v in verdicts], [v.worst_ratio for v in verdicts],
                     msg.risk_classes, (msg.strength_depths, msg.precompression_stress),
                     reason.removeprefix("not assessed: "), [v.worst_depth for v in verdicts])


def _gauges(kind: str):
    def handle(builder: RunBuilder, msg) -> None:
        stamp = stamp_seconds(msg.header)
        for i, gauge_id in enumerate(msg.gauge_ids):
            builder.add_gauge(kind, gauge_id, stamp, msg.depths[i], msg.lateral_offsets[i],
                              msg.stress[i])
    return handle


def _last_checks(reader, store, skipped) -> tuple[dict[str, tuple[int, str]], dict]:
    """Return what the nodes' last /diagnostics say: input rejections, vehicle and soil.

    The rejections are (rejected, last reason) per input (of the nodes of INPUT_CHECKS); the
    vehicle and soil (``{"vehicle": ..., "soil": ...}``) those of the chain nodes' "model"
    check. A message that does not decode is counted in ``skipped`` and left out.
    """
    conns = [c for c in reader.connections if c.topic == DIAGNOSTICS and c.msgcount]
    checks, model = {}, {}
    if not conns:                    # rosbags reads every connection when given none
        return checks, model
    for _, _, raw in reader.messages(connections=conns):
        try:
            array = store.deserialize_cdr(raw, "diagnostic_msgs/msg/DiagnosticArray")
        except Exception:  # rosbags raises several kinds on bytes it cannot decode
            skipped[f"{DIAGNOSTICS} (not decodable as diagnostic_msgs/msg/DiagnosticArray)"] += 1
            continue
        for status in array.status:
            node, _, check = status.name.rpartition(": ")
            node = node.rsplit("/", 1)[-1]
            values = {kv.key: kv.value for kv in status.values}
            if check == "model" and node in CHAIN_NODES:
                model.update({k: values[k] for k in ("vehicle", "soil") if k in values})
            elif node in INPUT_CHECKS and "rejected" in values and "last_rejection" in values:
                checks[check] = (int(values["rejected"]), values["last_rejection"])
    return checks, model


def warn_gauges(builder: RunBuilder) -> None:
    """Add the warnings of a run without gauge readings or predictions."""
    if not builder.measured:
        builder.warnings.append("no gauge readings (soil/earth_pressure): no agreement")
    elif not builder.predicted:
        builder.warnings.append("no gauge predictions: no agreement")
