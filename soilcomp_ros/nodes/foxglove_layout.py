"""The Foxglove layout of the live view, config/foxglove/soilcomp.json, built with foxglove-sdk.

Four parts: the risk state (overall and per running gear, over time, and the verdict now),
sigma_z and Pc against depth (soilcomp/stress_depth) beside sigma_z / Pc over time, the
diagnostics, and the risk map. Print it with ``python -m soilcomp_ros.nodes.foxglove_layout``
(a test holds the packaged file equal to it). Topics are those of a graph in the root
namespace.
"""
from __future__ import annotations

import json

RISK = "/soilcomp/risk"
DEPTH = "/soilcomp/stress_depth"
MAP = "/soilcomp/risk_map"
GEARS = 4
"""Running gears shown by index (soilcomp/risk lists them in the vehicle's order)."""
LEVELS = (("0", "no risk", "#2e7d32"), ("1", "risk", "#f9a825"), ("2", "high risk", "#c62828"),
          ("3", "not assessed", "#757575"))
"""RiskAssessment levels: value, label, colour."""


def _levels(fl):
    return fl.StateTransitionsDiscreteCustomStates(states=[
        fl.StateTransitionsDiscreteCustomState(value=v, label=label, color=color)
        for v, label, color in LEVELS])


def layout():
    """Return the layout (foxglove.layouts.Layout)."""
    import foxglove.layouts as fl

    paths = [("overall", f"{RISK}.overall.level")] + [
        (f"gear {i}", f"{RISK}.gears[{i}].level") for i in range(GEARS)]
    risk_state = fl.StateTransitionsPanel(title="Risk level", config=fl.StateTransitionsConfig(
        paths=[fl.StateTransitionsSeries(value=path, label=label, custom_states=_levels(fl))
               for label, path in paths]))
    verdict = fl.RawMessagesPanel(title="Verdict now", config=fl.RawMessagesConfig(
        topic_path=f"{RISK}.overall.reason"))
    depth = fl.PlotPanel(title="sigma_z and Pc against depth", config=fl.PlotConfig(
        x_axis_val="currentCustom", x_axis_label="stress [Pa]", y_axis_label="z [m]",
        paths=[fl.PlotSeries(value=f"{DEPTH}.z[:]",
                             x_value_path=f"{DEPTH}.precompression_stress[:]", label="Pc",
                             color="#000000", line_style="dashed")] + [
            fl.PlotSeries(value=f"{DEPTH}.z[:]", x_value_path=f"{DEPTH}.{profile}.sigma_z[:]",
                          label=f"sigma_z {label}") for profile, label in
            [("vehicle", "vehicle"), *((f"gears[{i}]", f"gear {i}") for i in range(GEARS))]]))
    ratio = fl.PlotPanel(title="sigma_z / Pc at the worst depth", config=fl.PlotConfig(
        x_axis_val="timestamp", y_axis_label="sigma_z / Pc",
        paths=[fl.PlotSeries(value=f"{RISK}.overall.worst_ratio", label="overall")] + [
            fl.PlotSeries(value=f"{RISK}.gears[{i}].worst_ratio", label=f"gear {i}")
            for i in range(GEARS)]))
    diagnostics = fl.DiagnosticsSummaryPanel(title="Diagnostics",
                                             config=fl.DiagnosticsSummaryConfig(
                                                 topic_to_render="/diagnostics"))
    risk_map = fl.ThreeDeePanel(title="Risk map", config=fl.ThreeDeeConfig(
        follow_tf="map", topics={MAP: fl.BaseRendererRosOccupancyGridTopicSettings(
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


def layout_json() -> str:
    """Return the text of config/foxglove/soilcomp.json."""
    return json.dumps(json.loads(layout().to_json()), indent=2) + "\n"


def main() -> None:
    """Print config/foxglove/soilcomp.json."""
    print(layout_json(), end="")


if __name__ == "__main__":
    main()
