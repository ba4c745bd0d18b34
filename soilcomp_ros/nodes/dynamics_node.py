"""dynamics_node: sensor topics in, loads and contact patches of every running gear out.

On every IMU sample it combines the latest ground speed, hitch force and tire pressures into
one instant of readings, and publishes the loads (seed 000 eq. 5-8, 16-17) and contact patches
(Keller 2005 or seed 000 eq. 10-13, 19-20) computed by ``soilcomp_ros.physics.model``.
The input handling is ``soilcomp_ros.pipeline.readings``: a stale input falls back to its
nominal value and marks the outputs degraded; an unusable sample (NaN, out of range, out of
order) is dropped. Both are reported on /diagnostics, and so is a silent IMU.
"""
import sys
import time

from geometry_msgs.msg import TwistStamped, WrenchStamped
from rclpy.clock import Clock, ClockType
from rclpy.node import Node
from sensor_msgs.msg import FluidPressure, Imu

from soilcomp_ros.msg import ContactPatches, VehicleLoads
from soilcomp_ros.nodes import convert
from soilcomp_ros.nodes.common import (
    ERROR,
    LOSSLESS,
    OK,
    STALE,
    WARN,
    Diagnostics,
    Param,
    declare,
    node_main,
    qos_profiles,
    stamp_seconds,
)
from soilcomp_ros.pipeline.params import INPUT_PARAMS, MODEL_PARAMS, build_model, input_limits
from soilcomp_ros.pipeline.readings import RateLimiter, ReadingsAssembler, Rejected

PARAMS = (*MODEL_PARAMS, *INPUT_PARAMS, LOSSLESS,
          Param("frame_id", "base_link", "frame_id of the published loads and patches"))

TOPICS = ("in  /vehicle/imu sensor_msgs/Imu (accelerations incl. gravity, REP 145): triggers",
          "in  /vehicle/ground_speed geometry_msgs/TwistStamped",
          "in  /vehicle/hitch_force geometry_msgs/WrenchStamped (implement on tractor)",
          "in  /vehicle/tire_pressure sensor_msgs/FluidPressure (absolute; frame_id = gear)",
          "out /soilcomp/loads soilcomp_ros/VehicleLoads",
          "out /soilcomp/contact_patches soilcomp_ros/ContactPatches",
          "out /diagnostics diagnostic_msgs/DiagnosticArray")


class DynamicsNode(Node):
    """Loads and contact patches of every running gear from the vehicle's sensors."""

    def __init__(self):
        super().__init__("dynamics")
        p = declare(self, PARAMS)
        sensor_qos, graph_qos = qos_profiles(p["lossless"])
        self.rate = RateLimiter(p["publish_rate"])
        self.model = build_model(p)
        self.vehicle = self.model.vehicle
        self.frame_id = p["frame_id"]
        self.inputs = ReadingsAssembler(self.vehicle, input_limits(p))
        self.diagnostics = Diagnostics(self, self.vehicle.name)
        self.loads_pub = self.create_publisher(VehicleLoads, "/soilcomp/loads", graph_qos)
        self.patches_pub = self.create_publisher(ContactPatches, "/soilcomp/contact_patches",
                                                 graph_qos)
        self.create_subscription(Imu, "/vehicle/imu", self.on_imu, sensor_qos)
        self.create_subscription(TwistStamped, "/vehicle/ground_speed", self.on_speed, sensor_qos)
        self.create_subscription(WrenchStamped, "/vehicle/hitch_force", self.on_hitch, sensor_qos)
        self.create_subscription(FluidPressure, "/vehicle/tire_pressure", self.on_tire_pressure,
                                 sensor_qos)
        # a silent IMU is a matter of wall time: under a fast replay /clock runs ahead of
        # the queued samples, and a paused replay is silent indeed
        self.imu_timeout_s = p["imu_timeout"]
        self.last_imu_wall_s = time.monotonic()
        self.create_timer(max(self.imu_timeout_s, 0.1), self.check_imu,
                          clock=Clock(clock_type=ClockType.STEADY_TIME))
        self.published = 0

    def _report(self, rejected: Rejected | None) -> None:
        if rejected is not None:
            guard = self.inputs.guards.get(rejected.input)
            self.diagnostics.set(rejected.input, ERROR, f"sample dropped: {rejected.reason}",
                                 rejected=guard.rejected if guard else "")

    def on_speed(self, msg: TwistStamped) -> None:
        """Take a ground-speed sample (twist.linear.x, m/s)."""
        self._report(self.inputs.speed(stamp_seconds(msg.header.stamp), msg.twist.linear.x))

    def on_hitch(self, msg: WrenchStamped) -> None:
        """Take a hitch-force sample (the implement's force on the tractor, N)."""
        force = msg.wrench.force
        self._report(self.inputs.hitch(stamp_seconds(msg.header.stamp), force.x, force.z))

    def on_tire_pressure(self, msg: FluidPressure) -> None:
        """Take the absolute pressure of the tire named by header.frame_id (Pa)."""
        rejected = self.inputs.tire_pressure(stamp_seconds(msg.header.stamp),
                                             msg.header.frame_id, msg.fluid_pressure)
        if rejected is not None and msg.header.frame_id not in self.inputs.tire_guards:
            # another vehicle's sensor or a TPMS mapping to fix: our tires are not affected
            self.diagnostics.set("tire_pressure", WARN, f"sample ignored: {rejected.reason}")
            return
        self._report(rejected)

    def check_imu(self) -> None:
        """Report a silent IMU (no outputs are published without it)."""
        silent_s = time.monotonic() - self.last_imu_wall_s
        if silent_s > self.imu_timeout_s:
            self.diagnostics.set("imu", STALE, f"imu: no message for {silent_s:.1f} s "
                                 f"(timeout {self.imu_timeout_s:g} s): no loads published")

    def on_imu(self, msg: Imu) -> None:
        """Estimate and publish loads and patches for this IMU sample."""
        self.last_imu_wall_s = time.monotonic()
        a = msg.linear_acceleration
        result = self.inputs.imu(stamp_seconds(msg.header.stamp), a.x, a.y, a.z, self.rate)
        if result is None:                  # between two publications
            return
        if isinstance(result, Rejected):
            self._report(result)
            return
        readings, degraded = result
        try:
            loads = self.model.loads(readings)
            patches = self.model.patches(loads.total_n, loads.lateral_shift_m,
                                         loads.longitudinal_shift_m, readings.inflation_pa)
        except ValueError as err:
            self.diagnostics.set("estimate", ERROR, f"no estimate for this sample: {err}")
            return
        msg.header.frame_id = self.frame_id
        # the patches first: the stress node waits for them, nothing waits for the loads
        self.patches_pub.publish(convert.patches_msg(msg.header, self.vehicle, loads, patches,
                                                     readings.inflation_pa, degraded))
        self.loads_pub.publish(convert.loads_msg(msg.header, self.vehicle, loads, degraded))
        self.published += 1
        self.diagnostics.set("estimate", WARN if degraded else OK,
                             degraded or "loads and patches from fresh inputs",
                             published=self.published,
                             total_load_n=float(loads.total_n.sum()))
        imu = self.inputs.guards["imu"]
        self.diagnostics.set("imu", OK, "receiving", rejected=imu.rejected,
                             clock_jumps=imu.clock_jumps)


def main(argv=None) -> int:
    """Run the dynamics node (``--help`` lists topics and parameters)."""
    return node_main(DynamicsNode, __doc__.splitlines()[0], PARAMS, TOPICS, argv)


if __name__ == "__main__":
    sys.exit(main())
