"""foxglove_node: the graph live in Foxglove, over foxglove-sdk's WebSocket server.

Every topic of the graph (the sensor inputs, the outputs, soilcomp/advice, soilcomp/risk_map
and /diagnostics) is served as it travels over DDS: the serialized message (CDR) with its ROS 2
definition as the schema (ros2msg), the way rosbag2 writes MCAP, so that Foxglove shows every
field and draws the risk map (nav_msgs/OccupancyGrid) in its 3D panel. One channel is added,
soilcomp/stress_depth (JSON): per verdict, the peak vertical stress sigma_z across the width
of every running gear (``gears``, in the vehicle's order) and of the whole vehicle
(``vehicle``) at each depth, with the Pc the verdict used and sigma_z / Pc, for a plot of
stress against depth. ``z`` there is the height above the soil surface (m, REP 103: negative
below it), so that depth runs down the plot.

Served on ``server_address`` (127.0.0.1 by default: this computer only) and ``server_port``
(config/foxglove/soilcomp.json is a layout: risk state, sigma_z and Pc against depth,
diagnostics, map). The view never holds the graph back: the sensor inputs are taken best
effort, the graph's own topics reliable from publishers that keep only their last messages
(the risk map's transient local, so that its last map arrives). Messages are logged with the
node's clock (the bag's under use_sim_time).
"""
from __future__ import annotations

import numpy as np
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
from rclpy.serialization import deserialize_message

from soilcomp_ros.bag.common import (
    build_typestore,
    header_stamp_ns,
    message_class,
    message_definition,
)
from soilcomp_ros.bag.run import GNSS_TOPICS, INPUT_TOPICS, MOISTURE_TOPICS, OUTPUT_TOPICS
from soilcomp_ros.msg import CompactionRisk, StressProfiles
from soilcomp_ros.nodes.common import (
    DIAGNOSTICS,
    DIAGNOSTICS_TOPIC,
    Diagnostics,
    Topic,
    declare,
    node_main,
)
from soilcomp_ros.nodes.convert import profile_grid
from soilcomp_ros.physics.soil import StrengthProfile
from soilcomp_ros.pipeline.health import OK, Status
from soilcomp_ros.pipeline.params import NODE_PARAMS

SENSOR_TOPICS = {**INPUT_TOPICS, **GNSS_TOPICS, **MOISTURE_TOPICS}
"""The sensor inputs of the graph and their types."""
SERVED_TOPICS = {**SENSOR_TOPICS, **OUTPUT_TOPICS,
                 "soilcomp/advice": "soilcomp_ros/msg/Advice",
                 "soilcomp/risk_map": "nav_msgs/msg/OccupancyGrid",
                 DIAGNOSTICS_TOPIC: "diagnostic_msgs/msg/DiagnosticArray"}
"""The topics served as they are (relative names but /diagnostics) and their types."""
STRESS_DEPTH = "soilcomp/stress_depth"
"""The Foxglove channel of stress against depth (relative to the node's namespace)."""
SENSOR_VIEW_QOS = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=10,
                             reliability=ReliabilityPolicy.BEST_EFFORT)
"""The sensor inputs: best effort matches the bridges' sensor-data QoS, and never holds back
a replay's player (reliable keep-all)."""
GRAPH_VIEW_QOS = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=10,
                            reliability=ReliabilityPolicy.RELIABLE)
"""The graph's own topics and /diagnostics: reliable (a large stress profile is not lost in
pieces), against publishers that keep the last messages, which a slow reader cannot block."""
MAP_VIEW_QOS = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=1,
                          reliability=ReliabilityPolicy.RELIABLE,
                          durability=DurabilityPolicy.TRANSIENT_LOCAL)
"""soilcomp/risk_map: the map node's last map also for a view started later."""
VEHICLE = "vehicle"
"""Name of the profile of every running gear superposed (StressProfiles.msg)."""
PENDING_SAMPLES = 20
"""Samples whose profiles or verdict wait for the other (the comparator's lag, in samples)."""

_NUMBERS = {"type": "array", "items": {"type": ["number", "null"]}}
_PROFILE = {"type": "object", "properties": {
    "name": {"type": "string", "description": "running gear, or 'vehicle'"},
    "sigma_z": {**_NUMBERS, "description": "peak vertical stress across the width, Pa"},
    "ratio": {**_NUMBERS, "description": "sigma_z / Pc"}}}
STRESS_DEPTH_SCHEMA = {
    "title": "soilcomp_ros stress against depth",
    "type": "object",
    "properties": {
        "stamp": {"type": "object", "properties": {"sec": {"type": "integer"},
                                                   "nsec": {"type": "integer"}}},
        "z": {**_NUMBERS, "description": "height above the soil surface, m (< 0 below)"},
        "precompression_stress": {**_NUMBERS, "description": "Pc of the verdict, Pa"},
        "gears": {"type": "array", "items": _PROFILE},
        "vehicle": {**_PROFILE, "description": "every running gear superposed"},
    },
}
"""JSON schema of soilcomp/stress_depth (null where a value is not finite)."""


def stress_depth(profiles: StressProfiles, risk: CompactionRisk) -> dict | None:
    """Return the soilcomp/stress_depth message of a verdict and its stress profiles.

    None when the sample has no profiles (not assessed) or the verdict no Pc profile.

    Raises
    ------
    ValueError
        A profile whose grid does not match its stresses.
    """
    if not profiles.profiles or not len(risk.strength_depths):
        return None
    depths = np.asarray(profiles.profiles[0].depths, dtype=float)
    pc = StrengthProfile(tuple(risk.strength_depths),
                         tuple(risk.precompression_stress)).at(depths)
    entries = []
    for profile in profiles.profiles:
        profile_depths, _, vertical = profile_grid(profile)
        sigma = np.interp(depths, profile_depths, vertical.max(axis=1))
        entries.append({"name": profile.name, "sigma_z": _json(sigma),
                        "ratio": _json(sigma / pc)})
    stamp = profiles.header.stamp
    return {"stamp": {"sec": stamp.sec, "nsec": stamp.nanosec}, "z": _json(0.0 - depths),
            "precompression_stress": _json(pc),
            "gears": [e for e in entries if e["name"] != VEHICLE],
            "vehicle": next((e for e in entries if e["name"] == VEHICLE), None)}


def view_qos(name: str) -> QoSProfile:
    """Return the QoS the view subscribes to topic ``name`` (a key of SERVED_TOPICS) with."""
    if name == "soilcomp/risk_map":
        return MAP_VIEW_QOS
    return SENSOR_VIEW_QOS if name in SENSOR_TOPICS else GRAPH_VIEW_QOS


def _json(values: np.ndarray) -> list:
    """Return numbers for JSON: None where not finite."""
    return [float(v) if np.isfinite(v) else None for v in values]


STORE = build_typestore()
"""The known message types (ROS 2 Jazzy's and soilcomp_ros's), for the schemas."""


class FoxgloveNode(Node):
    """Serves the graph's topics, and stress against depth, to Foxglove."""

    NAME = "foxglove"
    PARAMS = NODE_PARAMS[NAME]
    TOPICS = (*(Topic("in", name, message_class(kind, STORE), "served to Foxglove as it is")
                for name, kind in SERVED_TOPICS.items()),
              DIAGNOSTICS)

    def __init__(self, **kwargs) -> None:
        import foxglove

        super().__init__(self.NAME, **kwargs)
        self.params = declare(self, self.PARAMS)
        self.channels_context = foxglove.Context()
        address, port = self.params["server_address"], self.params["server_port"]
        try:
            self.server = foxglove.start_server(name="soilcomp_ros", host=address, port=port,
                                                context=self.channels_context)
        except RuntimeError as err:           # foxglove's error: the port is taken, ...
            raise OSError(f"no Foxglove WebSocket server on {address}:{port}: {err}") from err
        self.pending: dict[int, dict[str, bytes]] = {}
        try:
            self._serve(foxglove)
        except Exception:
            self.server.stop()                  # no server left listening without its node
            raise
        self.diagnostics = Diagnostics(self)
        self.diagnostics.add("server", self._server_status)
        self.get_logger().info(f"Foxglove WebSocket server on ws://"
                               f"{self.params['server_address']}:{self.server.port}")

    def _serve(self, foxglove) -> None:
        """Make the channels: soilcomp/stress_depth, and one per served topic, subscribed."""
        self.depth_channel = foxglove.Channel(
            self.resolve_topic_name(STRESS_DEPTH), schema=STRESS_DEPTH_SCHEMA,
            context=self.channels_context)
        for name, kind in SERVED_TOPICS.items():
            definition, _ = message_definition(STORE, kind)
            channel = foxglove.Channel(
                self.resolve_topic_name(name), message_encoding="cdr",
                context=self.channels_context,
                schema=foxglove.Schema(name=kind, encoding="ros2msg", data=definition.encode()))
            self.create_subscription(message_class(kind, STORE), name,
                                     self._forward(name, channel), view_qos(name), raw=True)

    def _forward(self, name: str, channel):
        """Return the raw subscription callback of ``name``: log to ``channel``, and more."""
        kind = {"soilcomp/stress_profiles": "profiles", "soilcomp/risk": "risk"}.get(name)

        def forward(data: bytes) -> None:
            channel.log(data, log_time=self._log_time())
            if kind is not None:
                self._pair(kind, data)
        return forward

    def _log_time(self) -> int | None:
        """Return the node clock (ns); None (the server's wall clock) before it runs."""
        return self.get_clock().now().nanoseconds or None

    def _pair(self, kind: str, data: bytes) -> None:
        """Keep a sample's profiles or verdict (``kind``) until the other of its stamp arrives.

        The two come on two topics, in either order: the second of a stamp logs its
        soilcomp/stress_depth, and drops the samples before it still waiting (their other
        half would have come first). Nothing is kept while nobody watches the channel.
        """
        if not self.depth_channel.has_sinks():
            self.pending.clear()
            return
        stamp = header_stamp_ns(data)
        pair = self.pending.setdefault(stamp, {})
        pair[kind] = data
        while len(self.pending) > PENDING_SAMPLES:
            del self.pending[min(self.pending)]
        if len(pair) < 2:
            return
        for done in [s for s in self.pending if s <= stamp]:
            del self.pending[done]
        try:
            message = stress_depth(deserialize_message(pair["profiles"], StressProfiles),
                                   deserialize_message(pair["risk"], CompactionRisk))
        except ValueError as err:
            self.get_logger().warning(f"{STRESS_DEPTH}: {err}", throttle_duration_sec=10.0)
            return
        if message is not None:
            self.depth_channel.log(message, log_time=self._log_time())

    def _server_status(self) -> Status:
        return Status(OK, f"serving on ws://{self.params['server_address']}:{self.server.port}",
                      {"address": self.params["server_address"], "port": self.server.port})

    def destroy_node(self):
        """Stop the server, then the node."""
        self.server.stop()
        return super().destroy_node()


def main(argv=None) -> int:
    """Run the Foxglove node (``--help`` lists topics and parameters)."""
    return node_main(FoxgloveNode, argv)


if __name__ == "__main__":
    raise SystemExit(main())
