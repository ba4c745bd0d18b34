"""comparator_node: predicted stress against soil strength and against the buried gauges.

Every StressProfiles message is classified against the soil's precompression-stress profile
(Terranimo's 0.5 / 1.1 x Pc, or Horn and Fleige) and published as CompactionRisk. Every
earth-pressure reading is compared with the stress the physics core predicts at that gauge:
the running gear's latest contact patch, placed by integrating the ground speed from the start
of the run, summed by Frohlich (seed 000 eq. 14) at the gauge's depth and lateral offset. The
running correlation r and bias per gauge (seed 000 Tables 2-4) go to /diagnostics.
"""
import math
import sys

from geometry_msgs.msg import TwistStamped
from rclpy.node import Node

from soilcomp_ros.graph import resolve_config
from soilcomp_ros.msg import CompactionRisk, ContactPatches, EarthPressure, StressProfiles
from soilcomp_ros.nodes import convert
from soilcomp_ros.nodes.common import (
    ERROR,
    GRAPH_QOS_DEPTH,
    OK,
    SENSOR_QOS,
    WARN,
    Diagnostics,
    Param,
    declare,
    node_main,
    stamp_seconds,
)
from soilcomp_ros.nodes.model_params import MODEL_PARAMS, build_model
from soilcomp_ros.physics.agreement import RunningAgreement
from soilcomp_ros.physics.gauge import load_gauge_layout
from soilcomp_ros.physics.model import Profiles
from soilcomp_ros.physics.stress import patch_profile

PARAMS = (*MODEL_PARAMS,
          Param("gauge_layout", "fields/seed000_gauges.yaml",
                "field set-up of the buried gauges (relative to config/); empty: no gauges"),
          Param("agreement_window", 2.0,
                "compare gauges only while the running gear is this close along the track", "m",
                (0.1, 100.0)))

TOPICS = ("in  /soilcomp/stress_profiles soilcomp_ros/StressProfiles",
          "in  /soilcomp/contact_patches soilcomp_ros/ContactPatches",
          "in  /vehicle/ground_speed geometry_msgs/TwistStamped",
          "in  /soil/earth_pressure soilcomp_ros/EarthPressure",
          "out /soilcomp/risk soilcomp_ros/CompactionRisk",
          "out /diagnostics diagnostic_msgs/DiagnosticArray (risk, gauge r and bias)")


class Odometer:
    """Distance travelled along the track from ground-speed samples (m)."""

    def __init__(self):
        self.distance_m = 0.0
        self.stamp_s = None
        self.speed_mps = 0.0

    def add(self, stamp_s: float, speed_mps: float) -> None:
        """Integrate up to ``stamp_s`` (s) with the trapezoid rule; ignore steps back in time."""
        if self.stamp_s is not None:
            if stamp_s < self.stamp_s:
                return
            self.distance_m += 0.5 * (speed_mps + self.speed_mps) * (stamp_s - self.stamp_s)
        self.stamp_s, self.speed_mps = stamp_s, speed_mps

    def at(self, stamp_s: float) -> float:
        """Return the distance at ``stamp_s`` (s), extrapolated at the last speed (m)."""
        if self.stamp_s is None:
            return math.nan
        return self.distance_m + self.speed_mps * (stamp_s - self.stamp_s)


class ComparatorNode(Node):
    """Compaction risk from predicted stress, and agreement of predictions with the gauges."""

    def __init__(self):
        super().__init__("comparator")
        p = declare(self, PARAMS)
        self.model = build_model(p)
        if self.model.strength is None:
            raise ValueError(f"parameter soil_config: soil {self.model.soil.name!r} has no "
                             "precompression-stress profile to compare with")
        self.classes = p["risk_classes"]
        self.window_m = p["agreement_window"]
        self.diagnostics = Diagnostics(self, self.model.vehicle.name)
        self.publisher = self.create_publisher(CompactionRisk, "/soilcomp/risk", GRAPH_QOS_DEPTH)
        self.create_subscription(StressProfiles, "/soilcomp/stress_profiles", self.on_profiles,
                                 GRAPH_QOS_DEPTH)
        self.published = 0
        self.layout = load_gauge_layout(resolve_config(p["gauge_layout"])) \
            if p["gauge_layout"] else None
        if self.layout is None:
            return
        names = self.model.vehicle.gear_names
        if self.layout.gear not in names:
            raise ValueError(f"gauge layout {p['gauge_layout']}: gear {self.layout.gear!r} is "
                             f"not a running gear of {self.model.vehicle.name!r} {names}")
        self.gear_index = names.index(self.layout.gear)
        self.gear_x_m = self.model.vehicle.gears[self.gear_index].x_m
        self.sites = {s.calibration.gauge_id: s for s in self.layout.sites}
        self.agreement = {gauge_id: RunningAgreement() for gauge_id in self.sites}
        self.odometer = Odometer()
        self.patch = None
        self.create_subscription(ContactPatches, "/soilcomp/contact_patches", self.on_patches,
                                 GRAPH_QOS_DEPTH)
        self.create_subscription(TwistStamped, "/vehicle/ground_speed", self.on_speed, SENSOR_QOS)
        self.create_subscription(EarthPressure, "/soil/earth_pressure", self.on_gauge, SENSOR_QOS)

    def on_profiles(self, msg: StressProfiles) -> None:
        """Classify the profiles against soil strength and publish CompactionRisk."""
        try:
            profiles = [convert.profile_from_msg(p) for p in msg.profiles]
            risk = self.model.risk(Profiles(profiles[:-1], [], profiles[-1]))
        except ValueError as err:
            self.diagnostics.set("risk", ERROR, f"no verdict for this sample: {err}")
            return
        self.publisher.publish(convert.risk_msg(msg.header, risk.overall, risk.per_gear,
                                                self.model.strength, self.classes,
                                                msg.degraded_reason))
        self.published += 1
        level = WARN if msg.degraded or risk.overall.level else OK
        self.diagnostics.set("risk", level, risk.overall.reason
                             + (f" (degraded: {msg.degraded_reason})" if msg.degraded else ""),
                             published=self.published, risk_level=int(risk.overall.level))

    def on_patches(self, msg: ContactPatches) -> None:
        """Keep the latest contact patch of the running gear that passes over the gauges."""
        try:
            inputs = convert.patch_inputs(msg, self.model.vehicle)
            self.patch = self.model.patches(*inputs)[self.gear_index]
        except ValueError as err:
            self.diagnostics.set("gauges", ERROR, f"contact patch unusable: {err}")

    def on_speed(self, msg: TwistStamped) -> None:
        """Integrate the ground speed into the distance travelled."""
        speed = msg.twist.linear.x
        if math.isfinite(speed):
            self.odometer.add(stamp_seconds(msg.header.stamp), abs(speed))

    def predicted_stress(self, msg: EarthPressure) -> float:
        """Return the predicted vertical stress at the gauge of ``msg`` (Pa), NaN if unknown."""
        site = self.sites[msg.gauge_id]
        travelled = self.odometer.at(stamp_seconds(msg.header.stamp))
        dx = site.along_track_m - (travelled + self.gear_x_m)
        if self.patch is None or not abs(dx) <= self.window_m:
            return math.nan
        profile = patch_profile(self.patch, [msg.depth], [msg.lateral_offset],
                                self.model.concentration_factor, msg.gauge_id, plane_x_m=dx)
        return float(profile.vertical_pa[0, 0])

    def on_gauge(self, msg: EarthPressure) -> None:
        """Compare one gauge reading with the prediction at the gauge."""
        if msg.gauge_id not in self.sites:
            self.diagnostics.set("gauges", WARN, f"gauge {msg.gauge_id!r} is not in the layout "
                                 f"{self.layout.name!r}")
            return
        if not math.isfinite(msg.stress):
            self.diagnostics.set("gauges", WARN, f"gauge {msg.gauge_id}: stress {msg.stress}")
            return
        predicted = self.predicted_stress(msg)
        if math.isnan(predicted):
            return
        agreement = self.agreement[msg.gauge_id]
        agreement.add(predicted, msg.stress)
        values = {}
        for gauge_id, a in self.agreement.items():
            values[f"{gauge_id}.r"] = a.r
            values[f"{gauge_id}.bias_pa"] = a.bias
            values[f"{gauge_id}.n"] = a.n
        self.diagnostics.set("gauges", OK, f"{len(self.sites)} gauges compared", **values)


def main(argv=None) -> int:
    """Run the comparator node (``--help`` lists topics and parameters)."""
    return node_main(ComparatorNode, __doc__.splitlines()[0], PARAMS, TOPICS, argv)


if __name__ == "__main__":
    sys.exit(main())
