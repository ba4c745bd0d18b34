"""The Foxglove layout of the live view, built with foxglove-sdk.

Four parts: the risk state (overall and per running gear, over time, and the verdict now),
sigma_z and Pc against depth (soilcomp/stress_depth) beside sigma_z / Pc over time, the
diagnostics, and the risk map. config/foxglove/soilcomp.json is the layout of a graph in the
root namespace with the gears shown by index (a test holds it equal to :func:`layout_json`);
for a graph under a namespace, with the gears by name::

    python -m soilcomp_ros.nodes.foxglove_layout --namespace /tractor1 \
        --vehicle-config vehicles/t170_crawler.yaml -o tractor1.json
"""
from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

RISK = "soilcomp/risk"
DEPTH = "soilcomp/stress_depth"
MAP = "soilcomp/risk_map"
GEARS = 4
"""Running gears shown by index without a vehicle (soilcomp/risk lists them in its order)."""
LEVELS = (("0", "no risk", "#2e7d32"), ("1", "risk", "#f9a825"), ("2", "high risk", "#c62828"),
          ("3", "not assessed", "#757575"))
"""RiskAssessment levels: value, label, colour."""


def _levels(fl):
    return fl.StateTransitionsDiscreteCustomStates(states=[
        fl.StateTransitionsDiscreteCustomState(value=v, label=label, color=color)
        for v, label, color in LEVELS])


def layout(namespace: str = "/", gears=None):
    """Return the layout (foxglove.layouts.Layout) of a graph.

    Parameters
    ----------
    namespace : str
        The graph's namespace ("/" the root).
    gears : sequence of str, optional
        The vehicle's running gears, in its order (labels); None: GEARS, labelled by index.
    """
    import foxglove.layouts as fl

    ns = "/" + namespace.strip("/") + "/" if namespace.strip("/") else "/"
    risk_topic, depth_topic, map_topic = (ns + t for t in (RISK, DEPTH, MAP))
    labels = [f"gear {i}" for i in range(GEARS)] if gears is None else list(gears)
    paths = [("overall", f"{risk_topic}.overall.level")] + [
        (label, f"{risk_topic}.gears[{i}].level") for i, label in enumerate(labels)]
    risk_state = fl.StateTransitionsPanel(title="Risk level", config=fl.StateTransitionsConfig(
        paths=[fl.StateTransitionsSeries(value=path, label=label, custom_states=_levels(fl))
               for label, path in paths]))
    verdict = fl.RawMessagesPanel(title="Verdict now", config=fl.RawMessagesConfig(
        topic_path=f"{risk_topic}.overall.reason"))
    depth = fl.PlotPanel(title="sigma_z and Pc against depth", config=fl.PlotConfig(
        x_axis_val="currentCustom", x_axis_label="stress [Pa]", y_axis_label="z [m]",
        paths=[fl.PlotSeries(value=f"{depth_topic}.z[:]",
                             x_value_path=f"{depth_topic}.precompression_stress[:]", label="Pc",
                             color="#000000", line_style="dashed")] + [
            fl.PlotSeries(value=f"{depth_topic}.z[:]",
                          x_value_path=f"{depth_topic}.{profile}.sigma_z[:]",
                          label=f"sigma_z {label}") for profile, label in
            [("vehicle", "vehicle"), *((f"gears[{i}]", g) for i, g in enumerate(labels))]]))
    ratio = fl.PlotPanel(title="sigma_z / Pc at the worst depth", config=fl.PlotConfig(
        x_axis_val="timestamp", y_axis_label="sigma_z / Pc",
        paths=[fl.PlotSeries(value=f"{risk_topic}.overall.worst_ratio", label="overall")] + [
            fl.PlotSeries(value=f"{risk_topic}.gears[{i}].worst_ratio", label=label)
            for i, label in enumerate(labels)]))
    diagnostics = fl.DiagnosticsSummaryPanel(title="Diagnostics",
                                             config=fl.DiagnosticsSummaryConfig(
                                                 topic_to_render="/diagnostics"))
    risk_map = fl.ThreeDeePanel(title="Risk map", config=fl.ThreeDeeConfig(
        follow_tf="map", topics={map_topic: fl.BaseRendererRosOccupancyGridTopicSettings(
            visible=True, color_mode="custom", min_color="#2e7d32", max_color="#c62828",
            unknown_color="#00000000")}))

    def split(direction, *panels):
        return fl.SplitContainer(direction=direction,
                                 items=[fl.SplitItem(content=p) for p in panels])

    return fl.Layout(content=split(
        "column",
        split("row", risk_state, verdict),
        split("row", depth, ratio),
        split("row", diagnostics, risk_map)))


def layout_json(namespace: str = "/", gears=None) -> str:
    """Return the layout's JSON text (:func:`layout`); by default config/foxglove/soilcomp.json."""
    return json.dumps(json.loads(layout(namespace, gears).to_json()), indent=2) + "\n"


def vehicle_gears(vehicle_config: str) -> tuple[str, ...]:
    """Return the running gears of a vehicle description (relative to config/ or the cwd).

    Raises
    ------
    ValueError
        (ConfigError) naming the file and key that is wrong.
    """
    from soilcomp_ros.graph import command_line_config
    from soilcomp_ros.physics.config import load_vehicle

    return tuple(load_vehicle(command_line_config(vehicle_config)).gear_names)


def main(argv=None) -> int:
    """Print (or write) the layout of a graph; return the exit code."""
    parser = argparse.ArgumentParser(
        prog="python -m soilcomp_ros.nodes.foxglove_layout",
        description="Write the Foxglove layout of the live view (risk state, sigma_z and Pc "
                    "against depth, diagnostics, risk map) for a graph's namespace and vehicle.")
    parser.add_argument("--namespace", default="/",
                        help="namespace of the graph, e.g. /tractor1 (default: the root)")
    parser.add_argument("--vehicle-config", metavar="FILE",
                        help="vehicle description (relative to config/ or the working "
                             "directory): its gears by name; default: 4 gears by index")
    parser.add_argument("-o", "--output", metavar="FILE",
                        help="write the layout here (default: standard output)")
    args = parser.parse_args(argv)
    try:
        gears = vehicle_gears(args.vehicle_config) if args.vehicle_config else None
    except (OSError, ValueError) as err:
        print(f"{parser.prog}: {err}", file=sys.stderr)
        return 2
    text = layout_json(args.namespace, gears)
    if args.output:
        Path(args.output).write_text(text)
    else:
        sys.stdout.write(text)
    return 0


if __name__ == "__main__":
    sys.exit(main())
