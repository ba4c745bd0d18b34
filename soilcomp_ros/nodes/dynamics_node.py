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

from builtin_interfaces.msg import Time
from geometry_msgs.msg import TwistStamped, WrenchStamped
from rclpy.clock import Clock, ClockType
from sensor_msgs.msg import FluidPressure, Imu
from std_msgs.msg import Header

from soilcomp_ros.msg import ContactPatches, VehicleLoads
from soilcomp_ros.nodes import convert, graph_wire, wire
from soilcomp_ros.nodes.common import (
    ERROR,
    LOSSLESS,
    OK,
    STALE,
    WARN,
    ModelNode,
    Param,
    node_main,
)
from soilcomp_ros.pipeline.params import INPUT_PARAMS, MODEL_PARAMS, input_limits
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


class DynamicsNode(ModelNode):
    """Loads and contact patches of every running gear from the vehicle's sensors."""

    def __init__(self):
        super().__init__("dynamics", PARAMS)
        p, sensor_qos, graph_qos = self.params, self.sensor_qos, self.graph_qos
        self.rate = RateLimiter(p["publish_rate"])
        self.vehicle = self.model.vehicle
        self.frame_id = p["frame_id"]
        self.inputs = ReadingsAssembler(self.vehicle, input_limits(p))
        self.loads_pub = self.create_publisher(VehicleLoads, "/soilcomp/loads", graph_qos)
        self.patches_pub = self.create_publisher(ContactPatches, "/soilcomp/contact_patches",
                                                 graph_qos)
        for msg_type, topic, callback in ((Imu, "/vehicle/imu", self.on_imu),
                                          (TwistStamped, "/vehicle/ground_speed", self.on_speed),
                                          (WrenchStamped, "/vehicle/hitch_force", self.on_hitch),
                                          (FluidPressure, "/vehicle/tire_pressure",
                                           self.on_tire_pressure)):
            self.create_subscription(msg_type, topic, callback, sensor_qos, raw=True)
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

    def _fields(self, name: str, data: bytes, layout) -> tuple | None:
        try:
            return wire.stamped(data, layout)
        except ValueError as err:
            self.diagnostics.set(name, ERROR, f"{name}: sample dropped: {err}")
            return None

    def on_speed(self, data: bytes) -> None:
        """Take a ground-speed sample (serialized TwistStamped: twist.linear.x, m/s)."""
        fields = self._fields("ground_speed", data, wire.TWIST_LINEAR_X)
        if fields is not None:
            sec, nanosec, _, speed = fields
            self._report(self.inputs.speed(sec + nanosec * 1e-9, speed))

    def on_hitch(self, data: bytes) -> None:
        """Take a hitch-force sample (serialized WrenchStamped: the implement's force, N)."""
        fields = self._fields("hitch_force", data, wire.WRENCH_FORCE)
        if fields is not None:
            sec, nanosec, _, fx, _, fz = fields
            self._report(self.inputs.hitch(sec + nanosec * 1e-9, fx, fz))

    def on_tire_pressure(self, data: bytes) -> None:
        """Take a serialized FluidPressure: absolute pressure (Pa) of the tire in frame_id."""
        fields = self._fields("tire_pressure", data, wire.FLUID_PRESSURE)
        if fields is None:
            return
        sec, nanosec, tire, pressure = fields
        rejected = self.inputs.tire_pressure(sec + nanosec * 1e-9, tire, pressure)
        if rejected is not None and tire not in self.inputs.tire_guards:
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

    def on_imu(self, data: bytes) -> None:
        """Estimate and publish loads and patches for this IMU sample (serialized Imu)."""
        self.last_imu_wall_s = time.monotonic()
        fields = self._fields("imu", data, wire.IMU_ACCELERATION)
        if fields is None:
            return
        sec, nanosec, _, ax, ay, az = fields
        stamp_s = sec + nanosec * 1e-9
        result = self.inputs.imu(stamp_s, ax, ay, az, self.rate)
        if result is None:                  # between two publications
            return
        if isinstance(result, Rejected):
            self._report(result)
            return
        readings, degraded = result
        try:
            loads, patches = self.model.loads_and_patches(readings)
        except ValueError as err:
            self.diagnostics.set("estimate", ERROR, f"no estimate for this sample: {err}")
            return
        # the patches first: the stress node waits for them, nothing waits for the loads
        self.patches_pub.publish(graph_wire.patches_cdr(
            (sec, nanosec, self.frame_id), self.vehicle, loads, patches, readings.inflation_pa,
            degraded))
        header = Header(stamp=Time(sec=sec, nanosec=nanosec), frame_id=self.frame_id)
        self.loads_pub.publish(convert.loads_msg(header, self.vehicle, loads, degraded))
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
