"""comparator_node: predicted stress against soil strength and against the buried gauges.

Every StressProfiles message is classified against the soil's precompression-stress profile
(Terranimo's 0.5 / 1.1 x Pc, or Horn and Fleige, at ``risk_min_depth`` and below) and
published as CompactionRisk: one verdict per sample, NOT_ASSESSED with the reason when the
sample could not be assessed (``soilcomp_ros.pipeline.chain.RiskJudge``). Every gauge scan
is compared with the stress the physics core predicts at each gauge: the running gears'
contact patches, placed by integrating the ground speed from the start of the run, summed by
Frohlich (seed 000 eq. 14) at the gauge's depth and lateral offset
(``GaugeComparator``). Each gauge has a /diagnostics status: STALE when it has sent nothing
for ``gauge_timeout``, with the running correlation r and bias (seed 000 Tables 2-4).
Where the soil's Pc is a pedotransfer function of matric suction, a fresh soil/moisture reading
gives the Pc judged against (``soilcomp_ros.pipeline.moisture.MoistureStrength``).
"""
from functools import partial

from geometry_msgs.msg import TwistStamped

from soilcomp_ros.graph import resolve_config
from soilcomp_ros.msg import (
    CompactionRisk,
    ContactPatches,
    EarthPressureScan,
    SoilMoisture,
    StressProfiles,
)
from soilcomp_ros.nodes import convert
from soilcomp_ros.nodes.common import DIAGNOSTICS, Topic, node_main
from soilcomp_ros.nodes.model_node import ModelNode
from soilcomp_ros.physics.gauge import load_gauge_layout
from soilcomp_ros.pipeline.chain import GaugeComparator, RiskJudge, stamp_seconds
from soilcomp_ros.pipeline.health import OK, STALE, WARN, OutputHealth, Status
from soilcomp_ros.pipeline.moisture import MoistureStrength
from soilcomp_ros.pipeline.params import NODE_PARAMS, moisture_limits


class ComparatorNode(ModelNode):
    """Compaction risk from predicted stress, and agreement of predictions with the gauges."""

    NAME = "comparator"
    PARAMS = NODE_PARAMS[NAME]
    TOPICS = (Topic("in", "soilcomp/stress_profiles", StressProfiles, "from stress_node"),
              Topic("in", "soilcomp/contact_patches", ContactPatches, "from dynamics_node",
                    "gauge_layout"),
              Topic("in", "vehicle/ground_speed", TwistStamped, "m/s", "gauge_layout"),
              Topic("in", "soil/earth_pressure", EarthPressureScan, "gauge scans",
                    "gauge_layout"),
              Topic("in", "soil/moisture", SoilMoisture, "matric suction or water content per "
                    "depth: the Pc judged against, where the soil's is a function of suction"),
              Topic("out", "soilcomp/risk", CompactionRisk,
                    "verdict per gear and overall, one per sample"),
              Topic("out", "soilcomp/gauge_prediction", EarthPressureScan,
                    "predicted stress at the gauges being passed, one per scan"),
              DIAGNOSTICS)

    def __init__(self):
        super().__init__(self.NAME)
        p = self.params
        self.judge = RiskJudge(self.model, p["risk_classes"], p["risk_min_depth"])
        self.publisher = self.create_publisher(CompactionRisk, "soilcomp/risk", self.graph_qos)
        # there with or without gauges: the node's topics do not depend on its configuration
        self.prediction_pub = self.create_publisher(EarthPressureScan, "soilcomp/gauge_prediction",
                                                    self.graph_qos)
        self.create_subscription(StressProfiles, "soilcomp/stress_profiles", self.on_profiles,
                                 self.graph_sub_qos)
        self.outputs = OutputHealth("verdicts")
        self.last_verdict = ""
        self.diagnostics.add("risk", self._risk_status)
        self.moisture = MoistureStrength(self.model.soil, moisture_limits(p))
        self.create_subscription(SoilMoisture, "soil/moisture", self.moisture.reading,
                                 self.sensor_qos)
        self.diagnostics.add("soil_moisture", lambda: self.moisture.status(self.sample_time()))
        self.gauges = None
        if not p["gauge_layout"]:
            return
        layout = load_gauge_layout(resolve_config(p["gauge_layout"]))
        self.gauges = GaugeComparator(self.model, layout, p["agreement_window"],
                                      p["gauge_rate"])
        self.layout_frame = layout.name
        self.create_subscription(ContactPatches, "soilcomp/contact_patches", self.on_patches,
                                 self.graph_sub_qos)
        self.create_subscription(TwistStamped, "vehicle/ground_speed", self.on_speed,
                                 self.sensor_qos)
        self.create_subscription(EarthPressureScan, "soil/earth_pressure", self.on_scan,
                                 self.sensor_qos)
        self.gauge_status = {}
        for gauge_id in self.gauges.health:
            self.diagnostics.add(f"gauge {gauge_id}", partial(self._gauge_status, gauge_id))
        self.diagnostics.add("gauges", self._gauges_status)
        self.diagnostics.add("earth_pressure", lambda: self.gauges.unknown.status(None, None))

    def on_profiles(self, msg: StressProfiles) -> None:
        """Judge the profiles (against the Pc of the moisture now) and publish the risk."""
        self.judge.use_strength(self.moisture.strength(stamp_seconds(msg.header)))
        verdict = self.judge(convert.stress_from_msg(msg))
        self.publisher.publish(convert.risk_msg(msg.header, verdict,
                                                self.model.vehicle.gear_names,
                                                self.judge.strength, self.judge.classes.name))
        self.outputs.add(verdict.degraded_reason, verdict.not_assessed_reason)
        if verdict.overall is not None:
            self.last_verdict = verdict.overall.reason

    def on_patches(self, msg: ContactPatches) -> None:
        """Hand contact patches to the gauge prediction."""
        self._publish(self.gauges.patches(convert.estimate_from_msg(msg, self.model.vehicle)))

    def on_speed(self, msg: TwistStamped) -> None:
        """Integrate the ground speed for the gauge prediction."""
        self._publish(self.gauges.speed(msg))

    def on_scan(self, msg: EarthPressureScan) -> None:
        """Take a gauge scan; it is compared once speed and patches catch up."""
        self._publish(self.gauges.scan(msg))

    def _publish(self, scans) -> None:
        for scan in scans:
            head = convert.header(scan.stamp_s, self.layout_frame)
            if scan.stamp is not None:
                head.stamp = scan.stamp
            self.prediction_pub.publish(convert.predictions_msg(head, scan))

    def _risk_status(self) -> Status:
        """Report the verdicts' counts; WARN for a period with verdicts degraded or not assessed."""
        status = self.outputs.status()
        if status.level == OK and self.last_verdict:
            return Status(OK, f"last verdict: {self.last_verdict}", status.values)
        return status

    def _gauge_status(self, gauge_id: str) -> Status:
        """One gauge: STALE when silent for gauge_timeout (left out of the agreement)."""
        status = self.gauges.status(gauge_id, self.sample_time(), self.params["gauge_timeout"])
        self.gauge_status[gauge_id] = status
        return status

    def _gauges_status(self) -> Status:
        """All gauges: how many are compared, which are STALE (named)."""
        stale = [g for g, s in self.gauge_status.items() if s.level == STALE]
        values = {"compared": len(self.gauge_status) - len(stale), "stale": ", ".join(stale)}
        if stale:
            return Status(WARN, f"{values['compared']} gauges compared; STALE, left out of the "
                          f"agreement: {', '.join(stale)}", values)
        return Status(OK, f"{values['compared']} gauges compared", values)

    def reset(self) -> None:
        """Start the gauge comparison and the moisture readings afresh (the clock was reset)."""
        self.moisture.reset()
        if self.gauges is not None:
            self.gauges.reset()

    def reconfigure(self, values: dict) -> None:
        """Take new risk classes, risk_min_depth and moisture_timeout (ValueError refuses)."""
        self.judge.configure(values["risk_classes"], values["risk_min_depth"])
        self.moisture.set_timeout(values["moisture_timeout"])


def main(argv=None) -> int:
    """Run the comparator node (``--help`` lists topics and parameters)."""
    return node_main(ComparatorNode, argv)


if __name__ == "__main__":
    raise SystemExit(main())
