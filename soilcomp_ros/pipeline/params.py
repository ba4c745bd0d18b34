"""Node parameters without ROS: one table for declaration, defaults, ``--help`` and YAML.

Every node's parameters are :class:`Param` entries here. The nodes declare them from this
table (with descriptors: description, unit, range, read-only), ``--help`` lists them from it,
``config/params/*.yaml`` are written from it (:func:`yaml_text`; a test holds the packaged
files equal to it), and the offline analysis reads the same names, so that ``ros2 run`` with
no parameter file, ``ros2 launch`` and the offline analysis configure one machine alike.
Names carry no units: the unit is in the description (SI, REP 103).
"""
from __future__ import annotations

import math
import textwrap
from dataclasses import dataclass

from soilcomp_ros.graph import resolve_config
from soilcomp_ros.physics.config import load_soil, load_vehicle
from soilcomp_ros.physics.model import CONTACT_MODELS, CompactionModel, depth_grid
from soilcomp_ros.physics.risk import RISK_CLASSES
from soilcomp_ros.pipeline.readings import InputLimits


@dataclass(frozen=True)
class Param:
    """A node parameter: name, default, description, unit, range, and whether set at run time.

    ``choices`` limits a string to those values; ``range`` a number to [low, high].
    ``dynamic`` parameters may be set while the node runs (``ros2 param set``); the node
    validates them in its on-set callback.
    """

    name: str
    default: object
    description: str
    unit: str = ""
    range: tuple | None = None
    choices: tuple = ()
    dynamic: bool = False

    def descriptor(self):
        """Return the rcl_interfaces ParameterDescriptor (description with unit, range)."""
        from rcl_interfaces.msg import FloatingPointRange, IntegerRange, ParameterDescriptor

        descriptor = ParameterDescriptor(description=self.text(), read_only=not self.dynamic)
        if self.choices:
            descriptor.additional_constraints = f"one of: {', '.join(self.choices)}"
        if self.range is not None:
            low, high = self.range
            if isinstance(self.default, float):
                descriptor.floating_point_range = [
                    FloatingPointRange(from_value=float(low), to_value=float(high), step=0.0)]
            elif isinstance(self.default, int) and not isinstance(self.default, bool):
                descriptor.integer_range = [
                    IntegerRange(from_value=int(low), to_value=int(high), step=0)]
        return descriptor

    def text(self) -> str:
        """Return the description with the unit, e.g. ``"... [m]"``."""
        return f"{self.description} [{self.unit}]" if self.unit else self.description

    def check(self, value) -> str | None:
        """Return why ``value`` is not valid for this parameter, or None."""
        if type(value) is not type(self.default) and not (
                isinstance(self.default, float) and type(value) is int):
            return (f"parameter {self.name}: {value!r} is a {type(value).__name__}, expected "
                    f"a {type(self.default).__name__}")
        if self.choices and value not in self.choices:
            return f"parameter {self.name}: {value!r} is not one of {', '.join(self.choices)}"
        if self.range is not None:
            low, high = self.range
            if not (math.isfinite(value) and low <= value <= high):
                return f"parameter {self.name}: {value!r} is outside [{low}, {high}]"
        return None

    def help_line(self) -> str:
        """Return one line for ``--help``."""
        unit = f" [{self.unit}]" if self.unit else ""
        bounds = f" range {self.range[0]}..{self.range[1]}" if self.range else ""
        choices = f" one of {', '.join(self.choices)}" if self.choices else ""
        settable = " (settable at run time)" if self.dynamic else ""
        return (f"  {self.name} (default {self.default!r}){unit}{bounds}{choices}{settable}: "
                f"{self.description}")


# --- the estimation chain: one machine on one soil, the same in all three nodes --------------
MODEL_PARAMS = (
    Param("vehicle_config", "vehicles/seed000_tractor.yaml",
          "vehicle description YAML (absolute, or relative to the package's config/)"),
    Param("soil_config", "soils/seed000_black_soil.yaml",
          "soil description YAML (absolute, or relative to the package's config/)"),
    Param("contact_model", "keller", "tire contact model", choices=CONTACT_MODELS),
    Param("concentration_factor", 0.0,
          "Frohlich concentration factor v; 0 takes the soil description's", "", (0.0, 10.0)),
    Param("cone_index", 0.0, "soil cone index for the 'paper' contact model; 0 if unused", "Pa",
          (0.0, 1e8)),
    Param("contact_cell", 0.02,
          "side of the cells that discretise a tire's contact patch (0.01 gives the same "
          "stress below 5 cm at three times the work)", "m", (0.005, 0.05)),
    Param("depth_step", 0.05,
          "spacing of the depths of the stress profiles, from 0 to 1 m (the stress node's "
          "work is proportional to the number of depths)", "m", (0.005, 0.25)),
    Param("lossless", False,
          "reliable keep-all QoS on every topic (bag replay as fast as possible): a slow "
          "node then delays the graph instead of losing messages"),
    Param("frame_id", "base_footprint",
          "frame of the published loads, patches, profiles and verdicts: the vehicle's "
          "ground frame (REP 105), origin on the ground below the centre of gravity"),
)

DYNAMICS_PARAMS = (
    Param("publish_rate", 10.0,
          "largest rate of loads and patches, in sample time (0: every IMU sample); "
          "each output is computed from the IMU sample that is due", "Hz", (0.0, 1000.0)),
    Param("imu_timeout", 0.5, "IMU older than this is stale", "s", (0.01, 60.0), dynamic=True),
    Param("speed_timeout", 1.0, "ground speed older than this is stale (taken as 0)", "s",
          (0.01, 60.0), dynamic=True),
    Param("hitch_timeout", 1.0, "hitch force older than this is stale (taken as 0)", "s",
          (0.01, 60.0), dynamic=True),
    Param("tire_pressure_timeout", 5.0,
          "tire pressure older than this is stale (nominal inflation used)", "s",
          (0.1, 600.0), dynamic=True),
    Param("backwards_tolerance", 0.0,
          "a sample stamped earlier than the last of its input by more than this is rejected",
          "s", (0.0, 10.0)),
    Param("imu_rate", 100.0, "expected IMU rate (0: not checked)", "Hz", (0.0, 10000.0)),
    Param("speed_rate", 10.0, "expected ground-speed rate (0: not checked)", "Hz",
          (0.0, 10000.0)),
    Param("hitch_rate", 10.0, "expected hitch-force rate (0: not checked)", "Hz",
          (0.0, 10000.0)),
    Param("tire_pressure_rate", 1.0, "expected tire-pressure rate per tire (0: not checked)",
          "Hz", (0.0, 1000.0)),
    Param("rate_tolerance", 0.2,
          "relative deviation of an input's rate from its expected rate that is still OK", "",
          (0.0, 0.99)),
    Param("max_acceleration", 20.0, "largest plausible |acceleration| per axis", "m/s^2",
          (1.0, 200.0)),
    Param("max_speed", 20.0, "largest plausible ground speed", "m/s", (0.1, 100.0)),
    Param("max_hitch_force", 300e3, "largest plausible |hitch force| per axis", "N",
          (1e3, 1e7)),
    Param("ambient_pressure", 101325.0,
          "atmospheric pressure: inflation (gauge) pressure = FluidPressure (absolute) minus "
          "this; the TPMS bridge adds the same value", "Pa", (50e3, 110e3)),
    Param("min_tire_pressure", 20e3, "smallest plausible inflation pressure", "Pa",
          (0.0, 1e6)),
    Param("max_tire_pressure", 1e6, "largest plausible inflation pressure", "Pa", (1e4, 1e7)),
)

COMPARATOR_PARAMS = (
    Param("risk_classes", "terranimo", "risk classes of stress / precompression stress",
          choices=tuple(RISK_CLASSES), dynamic=True),
    Param("risk_min_depth", 0.3,
          "judge compaction risk at this depth and below: the subsoil under the plough layer, "
          "which tillage loosens every season (0: the whole profile)", "m", (0.0, 1.0),
          dynamic=True),
    Param("gauge_layout", "fields/seed000_gauges.yaml",
          "field set-up of the buried gauges (relative to config/); empty: no gauges"),
    Param("agreement_window", 2.0,
          "compare gauges only while a running gear is this close along the track", "m",
          (0.1, 100.0)),
    Param("gauge_rate", 25.0, "expected scan rate of the gauge collector (0: not checked)",
          "Hz", (0.0, 1000.0)),
    Param("gauge_timeout", 2.0, "a gauge with no reading for this long is STALE", "s",
          (0.05, 600.0), dynamic=True),
)

NODE_PARAMS = {
    "dynamics": MODEL_PARAMS + DYNAMICS_PARAMS,
    "stress": MODEL_PARAMS,
    "comparator": MODEL_PARAMS + COMPARATOR_PARAMS,
}
"""Every node's parameters by node name."""

SHARED_SECTION = "/**"
"""The YAML section every node of a file reads (the model: one machine on one soil)."""


def node_section(node: str) -> str:
    """Return the YAML section of ``node`` in every namespace (``/**/dynamics``)."""
    return f"{SHARED_SECTION}/{node}"


def defaults(node: str) -> dict:
    """Return the default value of every parameter of ``node`` by name."""
    return {p.name: p.default for p in NODE_PARAMS[node]}


def params_of(node: str) -> dict[str, Param]:
    """Return ``node``'s parameters by name."""
    return {p.name: p for p in NODE_PARAMS[node]}


def _yaml_value(value) -> str:
    import yaml

    return yaml.safe_dump(value, default_flow_style=True, width=1000).strip() \
        .removesuffix("\n...").removesuffix("...").strip()


def yaml_text(nodes, header: str, shared: tuple = ()) -> str:
    """Return a ROS 2 parameter file of ``nodes``' defaults, each line with its description.

    ``shared`` parameters go once into the ``/**`` section (every node reads it); each node's
    other parameters into the node's own section, ``/**/<node>``, which the node reads in any
    namespace it is started in.
    """
    lines = [f"# {line}".rstrip() for line in header.splitlines()]
    sections = [(SHARED_SECTION, list(shared))] if shared else []
    names = {p.name for p in shared}
    sections += [(node_section(node), [p for p in NODE_PARAMS[node] if p.name not in names])
                 for node in nodes]
    for section, params in sections:
        if not params:
            continue
        key = f"'{section}'" if section.startswith("/") else section
        lines += [f"{key}:", "  ros__parameters:"]
        for p in params:
            choices = f" (one of: {', '.join(p.choices)})" if p.choices else ""
            lines += textwrap.wrap(p.text() + choices, 92, initial_indent="    # ",
                                   subsequent_indent="    #   ")
            lines.append(f"    {p.name}: {_yaml_value(p.default)}")
    return "\n".join(lines) + "\n"


MONITOR_HEADER = """\
Parameters of the estimation chain (dynamics, stress, comparator): their defaults, written from
the table in soilcomp_ros/pipeline/params.py (`python -m soilcomp_ros.pipeline.params`), so a node
started without this file runs the same. `/**` sets the model once for all three nodes, so that
they describe one machine on one soil. Copy the file to change values."""


def monitor_yaml() -> str:
    """Return the text of config/params/monitor.yaml."""
    return yaml_text(("dynamics", "stress", "comparator"), MONITOR_HEADER, MODEL_PARAMS)


def build_model(values: dict) -> CompactionModel:
    """Return the CompactionModel the MODEL_PARAMS ``values`` describe.

    Raises
    ------
    ValueError
        (ConfigError included) naming the file and key, or the parameter, that is wrong.
    """
    for param in MODEL_PARAMS:
        problem = param.check(values[param.name]) if param.name in values else None
        if problem:
            raise ValueError(problem)
    vehicle = load_vehicle(resolve_config(values["vehicle_config"]))
    soil = load_soil(resolve_config(values["soil_config"]))
    risk = {"risk_classes": values["risk_classes"],
            "risk_min_depth_m": values["risk_min_depth"]} if "risk_classes" in values else {}
    return CompactionModel(vehicle, soil, contact_model=values["contact_model"],
                           concentration_factor=values["concentration_factor"] or None,
                           cone_index_pa=values["cone_index"] or None,
                           wheel_cell_m=values["contact_cell"],
                           depths_m=depth_grid(values["depth_step"]), **risk)


def input_limits(values: dict) -> InputLimits:
    """Return the InputLimits the DYNAMICS_PARAMS ``values`` describe (s, m/s2, m/s, N, Pa)."""
    return InputLimits(
        imu_timeout_s=values["imu_timeout"], speed_timeout_s=values["speed_timeout"],
        hitch_timeout_s=values["hitch_timeout"],
        tire_pressure_timeout_s=values["tire_pressure_timeout"],
        max_acceleration_mps2=values["max_acceleration"], max_speed_mps=values["max_speed"],
        max_hitch_force_n=values["max_hitch_force"], ambient_pressure_pa=values["ambient_pressure"],
        min_tire_pressure_pa=values["min_tire_pressure"],
        max_tire_pressure_pa=values["max_tire_pressure"],
        backwards_s=values["backwards_tolerance"], imu_rate_hz=values["imu_rate"],
        speed_rate_hz=values["speed_rate"], hitch_rate_hz=values["hitch_rate"],
        tire_pressure_rate_hz=values["tire_pressure_rate"],
        rate_tolerance=values["rate_tolerance"])


def main() -> None:
    """Print config/params/monitor.yaml as the table gives it."""
    print(monitor_yaml(), end="")


if __name__ == "__main__":
    main()
