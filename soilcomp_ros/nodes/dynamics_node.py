"""dynamics_node: sensor topics in, loads and contact patches of every running gear out.

On every IMU sample it combines the latest ground speed, hitch force and tire pressures into
one instant of readings, and publishes the loads (seed 000 eq. 5-8, 16-17) and contact patches
(Keller 2005 or seed 000 eq. 10-13, 19-20) computed by ``soilcomp_ros.physics.model``.
A stale input falls back to its nominal value and marks the outputs degraded; an unusable IMU
sample (NaN, out of range, out of order) is dropped. Both are reported on /diagnostics.
"""
import sys

from geometry_msgs.msg import TwistStamped, WrenchStamped
from rclpy.node import Node
from sensor_msgs.msg import FluidPressure, Imu

from soilcomp_ros.msg import ContactPatches, VehicleLoads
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
from soilcomp_ros.nodes.guards import InputGuard, Limits
from soilcomp_ros.nodes.model_params import MODEL_PARAMS, build_model
from soilcomp_ros.physics.loads import G_MPS2, Readings

PARAMS = (*MODEL_PARAMS,
          Param("frame_id", "base_link", "frame_id of the published loads and patches"),
          Param("imu_timeout", 0.5, "IMU older than this is stale", "s", (0.01, 60.0)),
          Param("speed_timeout", 1.0, "ground speed older than this is stale", "s", (0.01, 60.0)),
          Param("hitch_timeout", 1.0, "hitch force older than this is stale", "s", (0.01, 60.0)),
          Param("tire_pressure_timeout", 5.0, "tire pressure older than this is stale", "s",
                (0.1, 600.0)),
          Param("max_acceleration", 20.0, "largest plausible |acceleration| per axis", "m/s^2",
                (1.0, 200.0)),
          Param("max_speed", 15.0, "largest plausible ground speed", "m/s", (0.1, 100.0)),
          Param("max_hitch_force", 300e3, "largest plausible |hitch force| per axis", "N",
                (1e3, 1e7)),
          Param("ambient_pressure", 101325.0,
                "atmospheric pressure subtracted from FluidPressure (absolute) to get the "
                "inflation (gauge) pressure", "Pa", (50e3, 110e3)),
          Param("min_tire_pressure", 20e3, "smallest plausible inflation pressure", "Pa",
                (0.0, 1e6)),
          Param("max_tire_pressure", 1e6, "largest plausible inflation pressure", "Pa",
                (1e4, 1e7)))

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
        self.model = build_model(p)
        self.vehicle = self.model.vehicle
        self.frame_id = p["frame_id"]
        acc, force = Limits(-p["max_acceleration"], p["max_acceleration"]), \
            Limits(-p["max_hitch_force"], p["max_hitch_force"])
        self.input_guards = {
            "imu": InputGuard("imu", {"ax": acc, "ay": acc, "az": Limits(
                G_MPS2 - p["max_acceleration"], G_MPS2 + p["max_acceleration"])},
                p["imu_timeout"]),
            "speed": InputGuard("ground_speed", {"speed": Limits(-p["max_speed"], p["max_speed"])},
                                p["speed_timeout"]),
            "hitch": InputGuard("hitch_force", {"fx": force, "fz": force}, p["hitch_timeout"]),
        }
        pressure = Limits(p["min_tire_pressure"], p["max_tire_pressure"])
        self.tire_guards = {g.name: InputGuard(f"tire_pressure[{g.name}]", {"p": pressure},
                                               p["tire_pressure_timeout"])
                            for g in self.vehicle.gears if hasattr(g, "tire")}
        self.ambient_pa = p["ambient_pressure"]
        self.nominal_pa = {g.name: g.inflation_pa for g in self.vehicle.gears if hasattr(g, "tire")}
        self.speed_mps = 0.0
        self.hitch_n = (0.0, 0.0)
        self.inflation_pa = dict(self.nominal_pa)
        self.diagnostics = Diagnostics(self, self.vehicle.name)
        self.loads_pub = self.create_publisher(VehicleLoads, "/soilcomp/loads", GRAPH_QOS_DEPTH)
        self.patches_pub = self.create_publisher(ContactPatches, "/soilcomp/contact_patches",
                                                 GRAPH_QOS_DEPTH)
        self.create_subscription(Imu, "/vehicle/imu", self.on_imu, SENSOR_QOS)
        self.create_subscription(TwistStamped, "/vehicle/ground_speed", self.on_speed, SENSOR_QOS)
        self.create_subscription(WrenchStamped, "/vehicle/hitch_force", self.on_hitch, SENSOR_QOS)
        self.create_subscription(FluidPressure, "/vehicle/tire_pressure", self.on_tire_pressure,
                                 SENSOR_QOS)
        self.published = 0

    def _accept(self, check: str, guard: InputGuard, stamp, values: dict) -> bool:
        reason = guard.check(stamp_seconds(stamp), values)
        if reason is not None:
            self.diagnostics.set(check, ERROR, f"sample dropped: {reason}",
                                 rejected=guard.rejected)
            return False
        return True

    def on_speed(self, msg: TwistStamped) -> None:
        """Keep the latest valid forward ground speed (m/s)."""
        speed = msg.twist.linear.x
        if self._accept("ground_speed", self.input_guards["speed"], msg.header.stamp,
                        {"speed": speed}):
            self.speed_mps = abs(speed)

    def on_hitch(self, msg: WrenchStamped) -> None:
        """Keep the latest valid hitch force: (rearward pull, downward push) on the tractor (N)."""
        fx, fz = msg.wrench.force.x, msg.wrench.force.z
        if self._accept("hitch_force", self.input_guards["hitch"], msg.header.stamp,
                        {"fx": fx, "fz": fz}):
            self.hitch_n = (-fx, -fz)

    def on_tire_pressure(self, msg: FluidPressure) -> None:
        """Keep the latest valid inflation (gauge) pressure of the gear named by frame_id."""
        guard = self.tire_guards.get(msg.header.frame_id)
        if guard is None:
            self.diagnostics.set("tire_pressure", WARN,
                                 f"frame_id {msg.header.frame_id!r} names no tire of "
                                 f"{self.vehicle.name!r} ({', '.join(self.tire_guards)})")
            return
        inflation = msg.fluid_pressure - self.ambient_pa
        if self._accept("tire_pressure", guard, msg.header.stamp, {"p": inflation}):
            self.inflation_pa[msg.header.frame_id] = inflation

    def _fallbacks(self, now_s: float) -> list:
        """Replace stale inputs by their nominal values; return the reasons."""
        reasons = []
        if (r := self.input_guards["speed"].staleness(now_s)) is not None:
            self.speed_mps = 0.0
            reasons.append(r + ": speed taken as 0")
        if (r := self.input_guards["hitch"].staleness(now_s)) is not None:
            self.hitch_n = (0.0, 0.0)
            reasons.append(r + ": no hitch force")
        for name, guard in self.tire_guards.items():
            if (r := guard.staleness(now_s)) is not None:
                self.inflation_pa[name] = self.nominal_pa[name]
                reasons.append(r + ": nominal inflation")
        return reasons

    def on_imu(self, msg: Imu) -> None:
        """Estimate and publish loads and patches for this IMU sample."""
        a = msg.linear_acceleration
        if not self._accept("imu", self.input_guards["imu"], msg.header.stamp,
                            {"ax": a.x, "ay": a.y, "az": a.z}):
            return
        now_s = self.get_clock().now().nanoseconds * 1e-9
        reasons = self._fallbacks(now_s)
        degraded = "; ".join(reasons)
        try:
            readings = Readings(speed_mps=self.speed_mps, accel_x_mps2=a.x, accel_y_mps2=a.y,
                                accel_z_mps2=a.z - G_MPS2, drawbar_force_n=self.hitch_n[0],
                                drawbar_vertical_n=self.hitch_n[1],
                                inflation_pa=self.inflation_pa)
            loads = self.model.loads(readings)
            patches = self.model.patches(loads.total_n, loads.lateral_shift_m,
                                         loads.longitudinal_shift_m, self.inflation_pa)
        except ValueError as err:
            self.diagnostics.set("estimate", ERROR, f"no estimate for this sample: {err}")
            return
        msg.header.frame_id = self.frame_id
        self.loads_pub.publish(convert.loads_msg(msg.header, self.vehicle, loads, degraded))
        self.patches_pub.publish(convert.patches_msg(msg.header, self.vehicle, loads, patches,
                                                     self.inflation_pa, degraded))
        self.published += 1
        self.diagnostics.set("estimate", WARN if degraded else OK,
                             degraded or "loads and patches from fresh inputs",
                             published=self.published,
                             total_load_n=float(loads.total_n.sum()))
        imu = self.input_guards["imu"]
        self.diagnostics.set("imu", OK, "receiving", rejected=imu.rejected,
                             clock_jumps=imu.clock_jumps)


def main(argv=None) -> int:
    """Run the dynamics node (``--help`` lists topics and parameters)."""
    return node_main(DynamicsNode, __doc__.splitlines()[0], PARAMS, TOPICS, argv)


if __name__ == "__main__":
    sys.exit(main())
