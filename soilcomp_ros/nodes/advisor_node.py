"""advisor_node: what would bring the soil out of compaction risk, live, beside the verdict.

For the contact patches of every sample (the dynamics node's: loads, load shifts, inflation)
it advises (``soilcomp_ros.pipeline.advisor.AdviceStage``, ``soilcomp_ros.physics.advice``),
at least once per ``advice_period`` of sample time and at once when its inputs change: per
running gear the inflation pressure within its tire's table at its load and speed that gives
the lowest worst sigma_z / Pc and the level it reaches, the largest wheel loads at no risk and
at risk; for the vehicle the load change at the hitch (its load from the hitch force) or the
centre of gravity, and the soil strength, or the matric suction, at which the machine would be
at no risk, in numbers and in plain words (soilcomp/advice). A node of its own: it subscribes
to what the verdict is made of and delays none of it. Advice only: it writes to no vehicle bus.
"""
from geometry_msgs.msg import TwistStamped, WrenchStamped

from soilcomp_ros.msg import Advice, ContactPatches, SoilMoisture
from soilcomp_ros.nodes import advice_msg
from soilcomp_ros.nodes.common import DIAGNOSTICS, Topic, node_main
from soilcomp_ros.nodes.model_node import ModelNode
from soilcomp_ros.pipeline.advisor import AdviceStage
from soilcomp_ros.pipeline.health import OK, OutputHealth, Status
from soilcomp_ros.pipeline.params import NODE_PARAMS, advisor_limits


class AdvisorNode(ModelNode):
    """Advice on inflation, wheel load and soil moisture from the running machine."""

    NAME = "advisor"
    PARAMS = NODE_PARAMS[NAME]
    TOPICS = (Topic("in", "soilcomp/contact_patches", ContactPatches, "from dynamics_node"),
              Topic("in", "vehicle/ground_speed", TwistStamped, "m/s: the tire tables' speed"),
              Topic("in", "vehicle/hitch_force", WrenchStamped, "N: the load on the hitch"),
              Topic("in", "soil/moisture", SoilMoisture, "matric suction or water content "
                    "per depth: the Pc advised on"),
              Topic("out", "soilcomp/advice", Advice, "per gear and for the vehicle, at least "
                    "once per advice_period and when the inputs change"),
              DIAGNOSTICS)

    def __init__(self):
        super().__init__(self.NAME)
        self.stage = AdviceStage.from_params(self.model, self.params)
        self.publisher = self.create_publisher(Advice, "soilcomp/advice", self.graph_qos)
        for msg_type, topic, take in ((TwistStamped, "vehicle/ground_speed", self.stage.speed),
                                      (WrenchStamped, "vehicle/hitch_force", self.stage.hitch),
                                      (SoilMoisture, "soil/moisture", self.stage.soil_moisture)):
            self.create_subscription(msg_type, topic, take, self.sensor_qos)
        # the patches last: of the messages waiting at once, the executor takes the sensors'
        # first, so that a sample's speed and hitch force are there when it is advised on
        self.create_subscription(ContactPatches, "soilcomp/contact_patches", self.on_patches,
                                 self.graph_sub_qos)
        for name, timeout in (("ground_speed", "speed_timeout"), ("hitch_force", "hitch_timeout")):
            health = self.stage.health[name]
            self.diagnostics.add(name, lambda h=health, t=timeout:
                                 h.status(self.sample_time(), self.params[t]))
        self.diagnostics.add("soil_moisture",
                             lambda: self.stage.moisture.status(self.sample_time()))
        self.outputs = OutputHealth("advices")
        self.last_advice = ""
        self.diagnostics.add("advice", self._advice_status)

    def on_patches(self, msg: ContactPatches) -> None:
        """Advise on one sample's contact patches when the advice is due."""
        stamp, point, degraded, not_assessed = advice_msg.point_from_msg(msg,
                                                                         self.model.vehicle)
        sample = self.stage.sample(stamp, point, degraded, not_assessed)
        if sample is None:
            return
        self.publisher.publish(advice_msg.advice_msg(msg.header, sample,
                                                     self.stage.advisor.classes.name))
        self.outputs.add(sample.degraded_reason, sample.not_assessed_reason)
        if sample.advice is not None:
            self.last_advice = " ".join(sample.lines[:2])

    def _advice_status(self) -> Status:
        """Report the advices' counts; WARN for a period with advice degraded or not given."""
        status = self.outputs.status()
        if status.level == OK and self.last_advice:
            return Status(OK, f"last advice: {self.last_advice}", status.values)
        return status

    def reset(self) -> None:
        """Forget every sample (the clock was reset)."""
        self.stage.reset()

    def reconfigure(self, values: dict) -> None:
        """Take new risk classes, risk_min_depth and timeouts (ValueError refuses them)."""
        self.stage.configure(values["risk_classes"], values["risk_min_depth"])
        self.stage.inputs.set_timeouts(advisor_limits(values))
        self.stage.moisture.set_timeout(values["moisture_timeout"])


def main(argv=None) -> int:
    """Run the advisor node (``--help`` lists topics and parameters)."""
    return node_main(AdvisorNode, argv)


if __name__ == "__main__":
    raise SystemExit(main())
