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
from pathlib import Path

from soilcomp_ros.graph import CHAIN_NODES, resolve_config
from soilcomp_ros.physics.config import load_soil, load_vehicle
from soilcomp_ros.physics.model import CONTACT_MODELS, CompactionModel, depth_grid
from soilcomp_ros.physics.risk import RISK_CLASSES
from soilcomp_ros.pipeline.moisture import MoistureLimits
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

# --- quantities that the sensor bridges and the estimation nodes share: one Param each -----
# The bridge that publishes a stream and the node that reads it judge it with the same
# parameter (name, default, unit, range), so that a default changes in one place.
IMU_TIMEOUT = Param("imu_timeout", 0.5, "IMU older than this is stale", "s", (0.01, 60.0),
                    dynamic=True)
SPEED_TIMEOUT = Param("speed_timeout", 1.0, "ground speed older than this is stale (taken as 0)",
                      "s", (0.01, 60.0), dynamic=True)
HITCH_TIMEOUT = Param("hitch_timeout", 1.0, "hitch force older than this is stale (taken as 0)",
                      "s", (0.01, 60.0), dynamic=True)
TIRE_PRESSURE_TIMEOUT = Param(
    "tire_pressure_timeout", 5.0, "tire pressure older than this is stale (nominal inflation used)",
    "s", (0.1, 600.0), dynamic=True)
IMU_RATE = Param("imu_rate", 100.0, "expected IMU rate (0: not checked)", "Hz", (0.0, 10000.0))
SPEED_RATE = Param("speed_rate", 10.0, "expected ground-speed rate (0: not checked)", "Hz",
                   (0.0, 10000.0))
HITCH_RATE = Param("hitch_rate", 10.0, "expected hitch-force rate (0: not checked)", "Hz",
                   (0.0, 10000.0))
TIRE_PRESSURE_RATE = Param("tire_pressure_rate", 1.0,
                           "expected tire-pressure rate per tire (0: not checked)", "Hz",
                           (0.0, 1000.0))
RATE_TOLERANCE = Param("rate_tolerance", 0.2,
                       "relative deviation of an input's rate from its expected rate that is "
                       "still OK", "", (0.0, 0.99))
MAX_ACCELERATION = Param("max_acceleration", 20.0, "largest plausible |acceleration| per axis",
                         "m/s^2", (1.0, 200.0))
MAX_SPEED = Param("max_speed", 20.0, "largest plausible ground speed", "m/s", (0.1, 100.0))
MAX_HITCH_FORCE = Param("max_hitch_force", 300e3, "largest plausible |hitch force| per axis", "N",
                        (1e3, 1e7))
AMBIENT_PRESSURE = Param(
    "ambient_pressure", 101325.0,
    "atmospheric pressure: inflation (gauge) pressure = FluidPressure (absolute) minus "
    "this; the TPMS bridge adds the same value", "Pa", (50e3, 110e3))
"""The one ambient-pressure convention: vehicle/tire_pressure carries ABSOLUTE pressure
(sensor_msgs/FluidPressure); the TPMS bridge publishes gauge + ambient_pressure and the dynamics
node takes absolute - ambient_pressure, both with this parameter, so a changed value must be
given to both nodes (as one file section or one ``-p``)."""
MIN_TIRE_PRESSURE = Param("min_tire_pressure", 20e3, "smallest plausible inflation pressure",
                          "Pa", (0.0, 1e6))
MAX_TIRE_PRESSURE = Param("max_tire_pressure", 1e6, "largest plausible inflation pressure", "Pa",
                          (1e4, 1e7))
FIX_TIMEOUT = Param("fix_timeout", 1.0, "no accepted GNSS fix for this long is STALE", "s",
                    (0.01, 60.0), dynamic=True)
GAUGE_LAYOUT = Param("gauge_layout", "fields/seed000_gauges.yaml",
                     "field set-up of the buried gauges (relative to config/); empty: no gauges")
GAUGE_RATE = Param("gauge_rate", 25.0, "expected scan rate of the gauge collector (0: not "
                   "checked)", "Hz", (0.0, 1000.0))
GAUGE_TIMEOUT = Param("gauge_timeout", 2.0, "a gauge with no reading for this long is STALE", "s",
                      (0.05, 600.0), dynamic=True)

DYNAMICS_PARAMS = (
    Param("publish_rate", 10.0,
          "largest rate of loads and patches, in sample time (0: every IMU sample); "
          "each output is computed from the IMU sample that is due", "Hz", (0.0, 1000.0)),
    IMU_TIMEOUT,
    SPEED_TIMEOUT,
    HITCH_TIMEOUT,
    TIRE_PRESSURE_TIMEOUT,
    Param("backwards_tolerance", 0.0,
          "a sample stamped earlier than the last of its input by more than this is rejected",
          "s", (0.0, 10.0)),
    IMU_RATE,
    SPEED_RATE,
    HITCH_RATE,
    TIRE_PRESSURE_RATE,
    RATE_TOLERANCE,
    MAX_ACCELERATION,
    MAX_SPEED,
    MAX_HITCH_FORCE,
    AMBIENT_PRESSURE,
    MIN_TIRE_PRESSURE,
    MAX_TIRE_PRESSURE,
)

# --- how risk is judged, and the soil strength it is judged against: the same in the
# comparator (the verdict), the map and the advisor (what would bring the soil out of risk) ----
RISK_PARAMS = (
    Param("risk_classes", "terranimo", "risk classes of stress / precompression stress",
          choices=tuple(RISK_CLASSES), dynamic=True),
    Param("risk_min_depth", 0.3,
          "judge compaction risk at this depth and below: the subsoil under the plough layer, "
          "which tillage loosens every season (0: the whole profile)", "m", (0.0, 1.0),
          dynamic=True),
)
MOISTURE_PARAMS = (
    Param("moisture_timeout", 900.0,
          "a soil-moisture reading older than this is stale: Pc is the soil description's "
          "again", "s", (1.0, 86400.0), dynamic=True),
    Param("min_suction", 1e3,
          "smallest plausible matric suction of a soil-moisture reading; a wetter one is "
          "rejected", "Pa", (0.0, 1e6)),
    Param("max_suction", 1.5e6,
          "largest plausible matric suction (1.5 MPa: the wilting point, pF 4.2); a drier one "
          "is rejected", "Pa", (1e3, 1e8)),
)

COMPARATOR_PARAMS = RISK_PARAMS + (
    GAUGE_LAYOUT,
    Param("agreement_window", 2.0,
          "compare gauges only while a running gear is this close along the track", "m",
          (0.1, 100.0)),
    GAUGE_RATE,
    GAUGE_TIMEOUT,
) + MOISTURE_PARAMS

ADVISOR_PARAMS = RISK_PARAMS + MOISTURE_PARAMS + (
    Param("advice_period", 1.0,
          "publish the advice at least this often while contact patches arrive, in sample time; "
          "at once when its inputs change", "s", (0.05, 3600.0)),
    Param("advice_min_gap", 0.25,
          "an advice on changed inputs comes no sooner than this after the last advice, in "
          "sample time (on a bumpy track the loads change every sample; one advice costs "
          "about ten verdicts)", "s", (0.0, 3600.0)),
    Param("load_tolerance", 0.05,
          "a gear load that changed by more than this fraction of itself (or of the mean gear "
          "load, if that is more) since the last advice is a change of the inputs", "",
          (0.001, 1.0)),
    Param("inflation_tolerance", 5e3,
          "accuracy of a measured inflation pressure: one this close to its tire table's "
          "range is within it; an inflation, or a table's lowest pressure for its load and "
          "speed, that changed by more than this since the last advice is a change of the "
          "inputs", "Pa", (100.0, 1e5)),
    Param("inflation_step", 10e3, "step of the inflation pressures advised (0.1 bar)", "Pa",
          (1e3, 1e5)),
    Param("load_site", "hitch",
          "where the vehicle's load change acts: the hitch (implement, drawbar load; the "
          "hitch force sensor gives what it carries), or centre_of_gravity (ballast, tank "
          "fill: spread like the vehicle's weight)", choices=("hitch", "centre_of_gravity")),
    SPEED_TIMEOUT,
    HITCH_TIMEOUT,
    MAX_SPEED,
    MAX_HITCH_FORCE,
)

# --- the field map (map node; risk_classes and risk_min_depth as the comparator's) ----------
MAP_PARAMS = RISK_PARAMS + (
    Param("field_name", "field", "name of the field: a field-map file of another field is "
          "refused"),
    Param("field_map", "", "field-map file (.npz): continued when it exists, written at "
          "shutdown; empty: the map starts afresh and is not kept"),
    Param("output_dir", "", "folder the GeoJSON and GeoTIFF of the map are written to at "
          "shutdown (and on ~/write_outputs); empty: none at shutdown"),
    Param("crs", "", "projected CRS of the map (e.g. EPSG:32633); empty: the field map's, or "
          "the UTM zone of the first fix"),
    Param("map_cell", 0.5, "side of the map's square cells", "m", (0.05, 10.0)),
    Param("map_depth_step", 0.1, "spacing of the map's depths from risk_min_depth to the "
          "deepest profile depth (memory grows with their number)", "m", (0.01, 1.0)),
    Param("pass_gap", 10.0, "loadings of a cell further apart than this are separate passes "
          "(the rear wheels in the front wheels' track are the same pass)", "s",
          (0.1, 86400.0)),
    Param("max_fix_gap", 1.0, "longest gap between two fixes (or headings) a sample is "
          "placed between; a longer one is an outage, left unmapped", "s", (0.01, 60.0)),
    Param("max_field_distance", 1000.0, "a fix farther than this from the map's worked cells "
          "(from its origin before any) is refused", "m", (1.0, 1e7)),
    Param("antenna_x", 0.0, "GNSS antenna position forward in the body frame (frame_id)", "m",
          (-50.0, 50.0)),
    Param("antenna_y", 0.0, "GNSS antenna position left in the body frame (frame_id)", "m",
          (-50.0, 50.0)),
    Param("map_rate", 0.5, "rate of soilcomp/risk_map, in node time", "Hz", (0.01, 10.0)),
    Param("map_frame_id", "map", "frame of soilcomp/risk_map: x east, y north (grid of the "
          "map's CRS), origin at the map's origin (a tile corner near the first fix)"),
    FIX_TIMEOUT,
)

# --- the sensor bridges (managed nodes: soilcomp_ros/nodes/*_bridge.py) ---------------------
# A bridge judges each stream it publishes with the same rate and timeout parameters as the
# node that reads it (above). No default names a network address: a bridge whose device
# address is empty refuses to configure.
QUEUE_SIZE = Param("queue_size", 1000, "records buffered between the reader thread and the "
                   "executor; the oldest is dropped when full", "", (1, 100000))
CAN_PARAMS = (
    Param("can_interface", "socketcan",
          "python-can interface (socketcan, pcan, kvaser, virtual, ...)"),
    Param("can_channel", "can0", "python-can channel of the bus (a local CAN device)"),
    Param("can_bitrate", 0, "bus bit rate for interfaces that set it; 0 keeps the interface's "
          "configuration", "bit/s", (0, 1000000)),
)
SERIAL_PORT = Param("serial_port", "/dev/ttyUSB0", "serial device (or pyserial URL) of the "
                    "sensor; for VBOX source 'nmea' and gauge transport 'rtu'")
SERIAL_BAUD = Param("serial_baud", 115200, "serial bit rate", "bit/s", (1200, 4000000))

VBOX_BRIDGE_PARAMS = CAN_PARAMS + (
    Param("source", "can", "input: the box's CAN output or NMEA 0183 over serial_port",
          choices=("can", "nmea")),
    SERIAL_PORT,
    SERIAL_BAUD,
    Param("frame_id", "imu_link",
          "frame of vehicle/imu: the box's IMU, whose mounting the vehicle description gives"),
    Param("gnss_frame_id", "gnss_link",
          "frame of vehicle/fix, vehicle/heading and vehicle/ground_speed: the GNSS antenna"),
    IMU_RATE,
    IMU_TIMEOUT,
    SPEED_RATE,
    SPEED_TIMEOUT,
    Param("fix_rate", 10.0, "expected GNSS fix rate (0: not checked)", "Hz", (0.0, 1000.0)),
    FIX_TIMEOUT,
    RATE_TOLERANCE,
    MAX_SPEED,
    MAX_ACCELERATION,
    Param("max_angular_rate", 10.0, "largest plausible |angular rate| per axis", "rad/s",
          (0.1, 50.0)),
    Param("max_hdop", 5.0, "a fix with a larger horizontal dilution of precision is refused",
          "", (0.5, 99.99)),
    Param("uere", 4.0,
          "user equivalent range error (1 sigma) of the receiver: horizontal sigma = HDOP x "
          "uere, vertical 2 x HDOP x uere (4 m: standalone GPS; about 0.02 m: RTK fixed)",
          "m", (0.001, 100.0)),
    Param("heading_min_speed", 0.5, "slowest speed whose course over ground is taken as the "
          "heading; below it the last heading is held", "m/s", (0.05, 10.0)),
    QUEUE_SIZE,
)

TPMS_BRIDGE_PARAMS = CAN_PARAMS + (
    Param("tire_names", ["front_left", "front_right", "rear_left", "rear_right"],
          "frame of each TPMS tire index 0, 1, 2, ...: the running-gear name of the vehicle "
          "description; '' leaves an index unused"),
    AMBIENT_PRESSURE,
    MIN_TIRE_PRESSURE,
    MAX_TIRE_PRESSURE,
    TIRE_PRESSURE_RATE,
    TIRE_PRESSURE_TIMEOUT,
    RATE_TOLERANCE,
    QUEUE_SIZE,
)

HITCH_BRIDGE_PARAMS = CAN_PARAMS + (
    Param("frame_id", "hitch", "frame of vehicle/hitch_force: the hitch point (origin at the "
          "lower-link hitch of the vehicle description, axes as base_link)"),
    Param("max_skew", 0.05, "largest age difference of the left and right pin readings that "
          "are combined", "s", (0.001, 1.0)),
    Param("rated_force", 200e3, "rated force of each load pin along x and z; a reading beyond "
          "it is refused", "N", (1e3, 1e7)),
    MAX_HITCH_FORCE,
    HITCH_RATE,
    HITCH_TIMEOUT,
    RATE_TOLERANCE,
    QUEUE_SIZE,
)

GAUGE_BRIDGE_PARAMS = (
    GAUGE_LAYOUT,
    Param("frame_id", "", "frame of soil/earth_pressure; empty: the field set-up's name"),
    Param("transport", "tcp", "Modbus transport: TCP, or RTU over RS485 (serial_port)",
          choices=("tcp", "rtu")),
    Param("host", "", "collector (or RS485 gateway) address for transport 'tcp'; must be set"),
    Param("port", 502, "Modbus TCP port", "", (1, 65535)),
    SERIAL_PORT,
    SERIAL_BAUD,
    Param("device_id", 1, "Modbus device (slave) id of the collector", "", (1, 247)),
    Param("period", 0.04, "poll period (seed 000 sampled every 40 ms)", "s", (0.005, 60.0)),
    Param("modbus_timeout", 0.5, "Modbus response timeout", "s", (0.01, 10.0)),
    Param("max_counter_step", 25, "largest advance of the collector's scan counter between two "
          "scans read that passes (25: 1 s of 40 ms scans)", "", (1, 32767)),
    Param("min_frequency", 300.0, "lowest valid wire frequency", "Hz", (0.0, 10000.0)),
    Param("max_frequency", 7000.0, "highest valid wire frequency", "Hz", (1.0, 20000.0)),
    Param("min_stress", -100e3, "lowest plausible gauge stress (drift below zero)", "Pa",
          (-1e7, 0.0)),
    Param("max_stress", 2e6, "highest plausible gauge stress", "Pa", (1e3, 1e8)),
    GAUGE_RATE,
    GAUGE_TIMEOUT,
    RATE_TOLERANCE,
    QUEUE_SIZE,
)

FOXGLOVE_PARAMS = (
    Param("server_address", "127.0.0.1",
          "address the Foxglove WebSocket server listens on (127.0.0.1: this computer only; "
          "0.0.0.0 lets every network in)"),
    Param("server_port", 8765, "port of the Foxglove WebSocket server (0: any free port, "
          "named in /diagnostics)", "", (0, 65535)),
)

BRIDGES = ("vbox_bridge", "tpms_bridge", "hitch_bridge", "gauge_bridge")
"""The bridges' node names (and executables, and config/params/<name>.yaml)."""

NODE_PARAMS = {
    "dynamics": MODEL_PARAMS + DYNAMICS_PARAMS,
    "stress": MODEL_PARAMS,
    "comparator": MODEL_PARAMS + COMPARATOR_PARAMS,
    "map": MODEL_PARAMS + MAP_PARAMS,
    "advisor": MODEL_PARAMS + ADVISOR_PARAMS,
    "vbox_bridge": VBOX_BRIDGE_PARAMS,
    "tpms_bridge": TPMS_BRIDGE_PARAMS,
    "hitch_bridge": HITCH_BRIDGE_PARAMS,
    "gauge_bridge": GAUGE_BRIDGE_PARAMS,
    "foxglove": FOXGLOVE_PARAMS,
}
"""Every node's parameters by node name."""

SHARED_SECTION = "/**"
"""The YAML section every node of a file reads (the model: one machine on one soil)."""


def node_section(node: str) -> str:
    """Return the YAML section of ``node`` in every namespace (``/**/dynamics``)."""
    return f"{SHARED_SECTION}/{node}"


ROS_PARAMS = ("use_sim_time",)
"""Parameters rclpy declares on every node that a parameter file may set."""


def params_file_values(path, nodes) -> dict[str, dict]:
    """Read a ROS 2 parameter file for ``nodes``: the values it sets for each, checked.

    A section applies to a node by the last part of its name: ``/**`` or ``/*`` to every node,
    ``dynamics``, ``/dynamics`` or ``/**/dynamics`` (any namespace) to the dynamics node; a
    mapping without ``ros__parameters`` is a namespace (``tractor1: {dynamics: {...}}``).
    Sections for other nodes are left alone. Later sections override earlier ones.

    Parameters
    ----------
    path : path
        The parameter file.
    nodes : iterable of str
        Node names of the table (:data:`NODE_PARAMS`).

    Returns
    -------
    dict
        Per node, parameter name -> value.

    Raises
    ------
    ValueError
        One line naming the file (and the section): it cannot be read, is not YAML, is not a
        mapping of node sections, has a section without a ``ros__parameters`` mapping, sets a
        parameter the node does not have (in a ``/**`` section: no soilcomp_ros node has), or
        a value the parameter cannot take.
    """
    import yaml

    where = f"parameter file {path}"
    try:
        data = yaml.safe_load(Path(path).read_text("utf8"))
    except (OSError, UnicodeDecodeError, yaml.YAMLError) as err:
        raise ValueError(f"{where}: {' '.join(str(err).split())}") from err
    if not isinstance(data, dict) or not data:
        raise ValueError(f"{where}: expected node sections (node: {{ros__parameters: {{name: "
                         f"value}}}}), got {type(data).__name__}")
    nodes = list(nodes)
    ours = {p.name for params in NODE_PARAMS.values() for p in params}
    values = {node: {} for node in nodes}
    for section, params in _sections(data, "", where):
        last = section.rsplit("/", 1)[-1]
        every = last in ("*", "**")
        for node in nodes if every else [n for n in nodes if n == last]:
            table = params_of(node)
            for name, value in params.items():
                if name in ROS_PARAMS or name.startswith("qos_overrides."):
                    values[node][name] = value
                elif name in table:
                    if problem := table[name].check(value):
                        raise ValueError(f"{where}: section {section!r}: {problem}")
                    values[node][name] = value
                elif not (every and name in ours):
                    raise ValueError(f"{where}: section {section!r}: "
                                     + (f"node {node} has no parameter {name!r}" if not every
                                        else f"no soilcomp_ros node has a parameter {name!r}"))
    return values


def _sections(data: dict, prefix: str, where: str):
    """Yield (section name, flat parameters) of a parameter file's mapping, namespaces walked."""
    for key, block in data.items():
        name = f"{prefix}/{key}" if prefix else str(key)
        if not isinstance(block, dict) or not block:
            raise ValueError(f"{where}: section {name!r} has no ros__parameters mapping")
        if "ros__parameters" in block:
            params = block["ros__parameters"]
            if not isinstance(params, dict):
                raise ValueError(f"{where}: section {name!r}: ros__parameters is not a mapping")
            yield name, _flat(params)
        inner = {k: v for k, v in block.items() if k != "ros__parameters"}
        if inner:
            yield from _sections(inner, name, where)


def _flat(params: dict, prefix: str = "") -> dict:
    """Return nested parameter mappings as dotted names (``a: {b: 1}`` -> ``a.b``)."""
    flat = {}
    for key, value in params.items():
        name = f"{prefix}.{key}" if prefix else str(key)
        flat.update(_flat(value, name) if isinstance(value, dict) else {name: value})
    return flat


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
Parameters of the estimation chain (dynamics, stress, comparator, map) and the advisor: their
defaults, written from the table in soilcomp_ros/pipeline/params.py (`python -m
soilcomp_ros.pipeline.params`), so a node started without this file runs the same. `/**` sets
the model once for all nodes, so that they describe one machine on one soil, and how the
comparator, the map and the advisor judge risk and read soil moisture. Copy the file to change
values."""


def monitor_yaml() -> str:
    """Return the text of config/params/monitor.yaml."""
    return yaml_text(CHAIN_NODES, MONITOR_HEADER, MODEL_PARAMS + RISK_PARAMS + MOISTURE_PARAMS)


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


def moisture_limits(values: dict) -> MoistureLimits:
    """Return the MoistureLimits the MOISTURE_PARAMS ``values`` describe (Pa, s)."""
    return MoistureLimits(min_suction_pa=values["min_suction"],
                          max_suction_pa=values["max_suction"],
                          timeout_s=values["moisture_timeout"])


def advisor_limits(values: dict) -> InputLimits:
    """Return the InputLimits of the advisor's ground speed and hitch force (s, m/s, N)."""
    return InputLimits(speed_timeout_s=values["speed_timeout"],
                       hitch_timeout_s=values["hitch_timeout"],
                       max_speed_mps=values["max_speed"],
                       max_hitch_force_n=values["max_hitch_force"])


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


def map_settings(values: dict):
    """Return the MapSettings the MAP_PARAMS ``values`` describe (m, s)."""
    from soilcomp_ros.pipeline.mapper import MapSettings

    return MapSettings(
        field=values["field_name"], crs=values["crs"], cell_m=values["map_cell"],
        depth_step_m=values["map_depth_step"], min_depth_m=values["risk_min_depth"],
        classes=values["risk_classes"], pass_gap_s=values["pass_gap"],
        max_gap_s=values["max_fix_gap"], max_field_distance_m=values["max_field_distance"],
        antenna_x_m=values["antenna_x"], antenna_y_m=values["antenna_y"])


def bridge_yaml(bridge: str) -> str:
    """Return the text of config/params/<bridge>.yaml."""
    header = textwrap.fill(
        f"Parameters of {bridge} (`{bridge} --help` tells what it reads and publishes): their "
        "defaults, written from the table in soilcomp_ros/pipeline/params.py (`python -m "
        f"soilcomp_ros.pipeline.params {bridge}`). Copy the file to set the device and the "
        "frames of a machine.", 96, break_on_hyphens=False)
    return yaml_text((bridge,), header)


def foxglove_yaml() -> str:
    """Return the text of config/params/foxglove.yaml."""
    header = textwrap.fill(
        "Parameters of the Foxglove live view, foxglove_node (`foxglove_node --help` tells "
        "what it serves): their defaults, written from the table in "
        "soilcomp_ros/pipeline/params.py (`python -m soilcomp_ros.pipeline.params foxglove`). "
        "Copy the file to serve on another port, or (with care: the view has no "
        "authentication) to other computers.", 96, break_on_hyphens=False)
    return yaml_text(("foxglove",), header)


def foxglove_url(params_files) -> str:
    """Return the address the Foxglove node serves on with ``params_files`` (read in order).

    Port 0 (a free port, chosen by the node) reads "a free port: see the node's log".
    """
    values = defaults("foxglove")
    for path in params_files:
        values.update(params_file_values(path, ["foxglove"])["foxglove"])
    port = values["server_port"] or "<a free port: see the foxglove node's log>"
    return f"ws://{values['server_address']}:{port}"


def packaged_yaml() -> dict[str, str]:
    """Return the text of every config/params/*.yaml file by file name."""
    files = {"monitor.yaml": monitor_yaml(), "foxglove.yaml": foxglove_yaml()}
    files.update({f"{bridge}.yaml": bridge_yaml(bridge) for bridge in BRIDGES})
    return files


def main(argv=None) -> None:
    """Print config/params/monitor.yaml, or config/params/<name>.yaml, as the table gives it."""
    import sys

    args = sys.argv[1:] if argv is None else argv
    name = args[0] if args else "monitor"
    files = packaged_yaml()
    if f"{name}.yaml" not in files:
        raise SystemExit(f"params: no parameter file {name!r} (one of: "
                         f"{', '.join(f.removesuffix('.yaml') for f in files)})")
    print(files[f"{name}.yaml"], end="")


if __name__ == "__main__":
    main()
