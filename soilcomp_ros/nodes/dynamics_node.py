"""dynamics_node: sensor topics in, loads and contact patches of every running gear out.

On every IMU sample due (``publish_rate`` in sample time) it combines the latest ground speed,
hitch force and tire pressures into one instant of readings and publishes the loads (seed 000
eq. 5-8, 16-17) and contact patches (Keller 2005 or seed 000 eq. 10-13, 19-20) of every
running gear: ``soilcomp_ros.pipeline.chain.LoadEstimator``. A stale input falls back to its
nominal value and marks the outputs degraded; a due sample that cannot be assessed (its IMU
sample rejected, the model failing) still publishes ContactPatches, empty, with the reason, so
that the comparator gives a NOT_ASSESSED verdict for it. Every input has a /diagnostics
status (rejections with the last reason, rate against the expected one, staleness).
"""
from geometry_msgs.msg import TwistStamped, WrenchStamped
from sensor_msgs.msg import FluidPressure, Imu

from soilcomp_ros.msg import ContactPatches, VehicleLoads
from soilcomp_ros.nodes import convert
from soilcomp_ros.nodes.common import DIAGNOSTICS, Topic, node_main
from soilcomp_ros.nodes.model_node import ModelNode
from soilcomp_ros.pipeline.chain import LoadEstimator
from soilcomp_ros.pipeline.health import OutputHealth
from soilcomp_ros.pipeline.params import NODE_PARAMS, input_limits


class DynamicsNode(ModelNode):
    """Loads and contact patches of every running gear from the vehicle's sensors."""

    NAME = "dynamics"
    PARAMS = NODE_PARAMS[NAME]
    TOPICS = (Topic("in", "vehicle/imu", Imu, "specific force incl. gravity (REP 145): "
                    "triggers the estimate"),
              Topic("in", "vehicle/ground_speed", TwistStamped, "twist.linear.x, m/s"),
              Topic("in", "vehicle/hitch_force", WrenchStamped, "the implement's force on the "
                    "tractor, N"),
              Topic("in", "vehicle/tire_pressure", FluidPressure, "absolute pressure, Pa; "
                    "frame_id names the tire"),
              Topic("out", "soilcomp/loads", VehicleLoads, "load per running gear, N"),
              Topic("out", "soilcomp/contact_patches", ContactPatches,
                    "contact patch and cell loads per running gear"),
              DIAGNOSTICS)

    def __init__(self):
        super().__init__(self.NAME)
        p = self.params
        self.estimator = LoadEstimator(self.model, input_limits(p), p["publish_rate"])
        self.loads_pub = self.create_publisher(VehicleLoads, "soilcomp/loads", self.graph_qos)
        self.patches_pub = self.create_publisher(ContactPatches, "soilcomp/contact_patches",
                                                 self.graph_qos)
        # the IMU last: of the samples waiting at once, the executor takes the others first,
        # so that the readings of an IMU sample hold every input stamped before it
        for msg_type, topic, take in ((TwistStamped, "vehicle/ground_speed",
                                       self.estimator.speed),
                                      (WrenchStamped, "vehicle/hitch_force",
                                       self.estimator.hitch),
                                      (FluidPressure, "vehicle/tire_pressure",
                                       self.estimator.tire_pressure),
                                      (Imu, "vehicle/imu", self.on_imu)):
            self.create_subscription(msg_type, topic, take, self.sensor_qos)
        for name, health in self.estimator.health.items():
            self.diagnostics.add(name, self._input_status(health, name))
        self.diagnostics.add("tire_pressure",
                             lambda: self.estimator.misnamed_tires.status(None, None))
        self.outputs = OutputHealth("estimates")
        self.diagnostics.add("estimate", self.outputs.status)

    def _input_status(self, health, name):
        timeout = {"imu": "imu_timeout", "ground_speed": "speed_timeout",
                   "hitch_force": "hitch_timeout"}.get(name, "tire_pressure_timeout")
        return lambda: health.status(self.sample_time(), self.params[timeout])

    def on_imu(self, msg: Imu) -> None:
        """Estimate and publish loads and patches for this IMU sample, when it is due."""
        estimate = self.estimator.imu(msg)
        if estimate is None:                  # between two publications
            return
        head = convert.header(0.0, self.frame_id, msg.header)
        # the patches first: the stress node waits for them, nothing waits for the loads
        self.patches_pub.publish(convert.patches_msg(head, self.model.vehicle, estimate))
        self.outputs.add(estimate.degraded_reason, estimate.not_assessed_reason)
        if not estimate.not_assessed_reason:
            self.loads_pub.publish(convert.loads_msg(head, self.model.vehicle, estimate))

    def reset(self) -> None:
        """Forget every sample (the clock was reset)."""
        self.estimator.reset()

    def reconfigure(self, values: dict) -> None:
        """Take new input timeouts."""
        self.estimator.inputs.set_timeouts(input_limits(values))


def main(argv=None) -> int:
    """Run the dynamics node (``--help`` lists topics and parameters)."""
    return node_main(DynamicsNode, argv)


if __name__ == "__main__":
    raise SystemExit(main())
