"""map_node: where in the field the subsoil was put at risk, pass after pass.

It places every sample's contact patches on the field (GNSS fix and heading of travel, the
vehicle description's gear positions) and keeps, per cell of ``map_cell`` and per depth from
``risk_min_depth`` every ``map_depth_step``: the largest sigma_z / Pc, the cell's Pc raised by
every loading that exceeded it (the soil memory, ``soilcomp_ros.physics.soil_memory``), the
passes and the last pass (``soilcomp_ros.pipeline.mapper.FieldMapper``, the same stage as the
offline analysis runs). The stress comes from soilcomp/stress_profiles (each gear's sigma_z per
depth across its width) and the patch sizes from soilcomp/contact_patches; soilcomp/risk is not
read: the map judges each cell against its own Pc, which the comparator's verdict (the soil's
Pc) does not know after the first pass. Samples during a GNSS outage are not mapped, and
/diagnostics says so; the verdicts go on.

The map (``nav_msgs/OccupancyGrid`` of the worst level per cell: -1 not driven on, 0 no risk,
50 risk, 100 high risk) is published on soilcomp/risk_map at ``map_rate`` (transient local:
a late RViz or Foxglove gets the last one), in ``map_frame_id``, x east and y north along the
grid of the map's CRS from the map's origin. Services (std_srvs/Trigger): ``~/statistics``
answers the cells' statistics as JSON (area per level, area passed more than once, compaction
per depth, samples mapped); ``~/write_outputs`` writes the GeoJSON and GeoTIFF into
``output_dir`` (and the map into ``field_map``) and answers their paths. At shutdown the
same files are written when those parameters are set; a ``field_map`` file that exists is
continued (one of another field or CRS is refused at start, naming both).
"""
from __future__ import annotations

import array
import json
import math

from geometry_msgs.msg import QuaternionStamped
from nav_msgs.msg import OccupancyGrid
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
from sensor_msgs.msg import NavSatFix
from std_srvs.srv import Trigger

from soilcomp_ros.mapping import outputs
from soilcomp_ros.msg import ContactPatches, StressProfiles
from soilcomp_ros.nodes import convert
from soilcomp_ros.nodes.common import DIAGNOSTICS, Topic, node_main
from soilcomp_ros.nodes.model_node import ModelNode
from soilcomp_ros.pipeline.health import STALE, Status
from soilcomp_ros.pipeline.mapper import open_mapper
from soilcomp_ros.pipeline.params import NODE_PARAMS, map_settings

MAP_QOS = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE,
                     durability=DurabilityPolicy.TRANSIENT_LOCAL)
"""soilcomp/risk_map: the last map for every reader, also one that comes later."""


class MapNode(ModelNode):
    """The field's compaction map from position, heading, contact patches and stress."""

    NAME = "map"
    PARAMS = NODE_PARAMS[NAME]
    TOPICS = (Topic("in", "vehicle/fix", NavSatFix, "GNSS antenna position, WGS 84"),
              Topic("in", "vehicle/heading", QuaternionStamped, "heading of travel, ENU yaw"),
              Topic("in", "soilcomp/contact_patches", ContactPatches, "from dynamics_node"),
              Topic("in", "soilcomp/stress_profiles", StressProfiles, "from stress_node"),
              Topic("out", "soilcomp/risk_map", OccupancyGrid,
                    "worst level per cell (-1, 0, 50, 100), at map_rate"),
              DIAGNOSTICS)
    SERVICES = ("~/statistics", "~/write_outputs")
    """The node's own services (std_srvs/Trigger): the map's statistics, write its outputs."""

    def __init__(self):
        super().__init__(self.NAME)
        p = self.params
        self.settings = map_settings(p)
        self.mapper = open_mapper(self.model, self.settings, p["field_map"])
        self.map_pub = self.create_publisher(OccupancyGrid, "soilcomp/risk_map", MAP_QOS)
        self.create_subscription(NavSatFix, "vehicle/fix", self.mapper_call("fix"),
                                 self.sensor_qos)
        self.create_subscription(QuaternionStamped, "vehicle/heading",
                                 self.mapper_call("heading"), self.sensor_qos)
        self.create_subscription(ContactPatches, "soilcomp/contact_patches", self.on_patches,
                                 self.graph_sub_qos)
        self.create_subscription(StressProfiles, "soilcomp/stress_profiles", self.on_profiles,
                                 self.graph_sub_qos)
        statistics, write = self.SERVICES
        self.create_service(Trigger, statistics, self.on_statistics)
        self.create_service(Trigger, write, self.on_write)
        self.create_timer(1.0 / p["map_rate"], self.publish_map)
        self.diagnostics.add("fix", self._fix_status)
        self.diagnostics.add("heading", lambda: self.mapper.heading_health.status(
            self.sample_time(), self.params["fix_timeout"]))
        self.diagnostics.add("map", self._map_status)

    def mapper_call(self, name: str):
        """Return a callback that hands a message to the mapper's ``name`` input."""
        return lambda msg: getattr(self.mapper, name)(msg)

    def on_patches(self, msg: ContactPatches) -> None:
        """Hand a sample's patches to the map."""
        self.mapper.patches(convert.estimate_from_msg(msg, self.model.vehicle))

    def on_profiles(self, msg: StressProfiles) -> None:
        """Hand a sample's stress profiles to the map (mapped once its position is known)."""
        self.mapper.stress(convert.stress_from_msg(msg))

    def _fix_status(self) -> Status:
        status = self.mapper.fix_health.status(self.sample_time(), self.params["fix_timeout"])
        if status.level == STALE:
            return Status(STALE, f"{status.message}: GNSS outage, samples are not mapped; "
                          "verdicts go on without position", status.values)
        return status

    def _map_status(self) -> Status:
        self.mapper.give_up_before(self.sample_time() - self.settings.max_gap_s)
        return self.mapper.status()

    def publish_map(self) -> None:
        """Publish the OccupancyGrid of the worst level per cell (nothing before a cell)."""
        field_map = self.mapper.map
        grid = None if field_map is None else outputs.occupancy(field_map,
                                                               self.params["risk_classes"])
        if grid is None:
            return
        msg = OccupancyGrid()
        msg.header.stamp = self.get_clock().now().to_msg()
        msg.header.frame_id = self.params["map_frame_id"]
        msg.info.map_load_time = msg.header.stamp
        msg.info.resolution = grid.resolution
        msg.info.width, msg.info.height = grid.width, grid.height
        msg.info.origin.position.x, msg.info.origin.position.y = grid.origin_m
        msg.info.origin.orientation.w = 1.0
        msg.data = array.array("b", grid.data.tobytes())
        self.map_pub.publish(msg)

    def statistics(self) -> dict:
        """Return the map's statistics and the mapping's counts (JSON-ready)."""
        field_map = self.mapper.map
        values = {"mapped": self.mapper.mapped, "not_mapped": dict(self.mapper.unmapped)}
        if field_map is not None:
            values.update(field=field_map.field, crs=field_map.crs, cell_m=field_map.cell_m,
                          **outputs.statistics(field_map, self.params["risk_classes"])
                          .as_dict())
        return values

    def on_statistics(self, request, response):
        """Answer the statistics as JSON."""
        response.success = self.mapper.map is not None
        response.message = json.dumps(self.statistics(), allow_nan=True)
        return response

    def on_write(self, request, response):
        """Write the outputs now; answer the paths written."""
        try:
            written = self.write_outputs()
        except (OSError, ValueError) as err:
            response.success, response.message = False, str(err)
            return response
        response.success = bool(written)
        response.message = ", ".join(map(str, written)) or \
            "nothing to write: no fix yet, or neither output_dir nor field_map set"
        return response

    def write_outputs(self) -> list:
        """Write the GeoJSON and GeoTIFF into output_dir and the map into field_map (if set)."""
        field_map, p = self.mapper.map, self.params
        if field_map is None:
            return []
        written = outputs.write_outputs(field_map, p["risk_classes"], p["output_dir"]) \
            if p["output_dir"] else []
        if p["field_map"]:
            field_map.last_run = self.mapper.run_counts()
            written.append(field_map.save(p["field_map"]))
        return written

    def reset(self) -> None:
        """Map what is waiting, then take the next samples as a new run on the same map."""
        self.mapper.flush()
        self.mapper = open_mapper(self.model, self.settings) if self.mapper.map is None else \
            type(self.mapper)(self.model, self.settings, self.mapper.map)

    def reconfigure(self, values: dict) -> None:
        """Take new risk classes (the levels follow); refuse a new risk_min_depth."""
        if not math.isclose(values["risk_min_depth"], self.settings.min_depth_m):
            raise ValueError("risk_min_depth sets the map's depths: it cannot change while "
                             "the map runs")

    def destroy_node(self):
        """Map what is waiting and write the outputs set by the parameters, then stop."""
        self.mapper.flush()
        try:
            for path in self.write_outputs():
                self.get_logger().info(f"wrote {path}")
        except (OSError, ValueError) as err:
            self.get_logger().error(f"field map not written: {err}")
        return super().destroy_node()


def main(argv=None) -> int:
    """Run the map node (``--help`` lists topics and parameters)."""
    return node_main(MapNode, argv)


if __name__ == "__main__":
    raise SystemExit(main())
