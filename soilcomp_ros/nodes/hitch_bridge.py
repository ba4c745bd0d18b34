"""hitch_bridge: lower-link load pins over CAN -> /vehicle/hitch_force.

Input: the project load-pin frames 0x4E0 (left) and 0x4E1 (right) of ``soilcomp_sensors.dbc``
(:mod:`soilcomp_ros.protocols.load_pins`), paired into draft force (+ when the implement pulls
rearward) and vertical force (+ when the implement pushes the hitch down).

Output (reliable, system default QoS; stamp = node clock at reception, see ``bridge``):
``/vehicle/hitch_force`` geometry_msgs/WrenchStamped in ``frame_id`` (the base frame, REP 103
x forward, y left, z up): the force the implement exerts ON THE TRACTOR at the hitch point,

* force.x = -draft (negative while the implement pulls rearward), N;
* force.z = -vertical (negative while the implement pushes the hitch down), N;
* force.y = 0 and torque = 0: the pins measure no side force, and the wrench is given at the
  hitch point of the vehicle description (config/vehicles: hitch x, height), not moved to the
  frame origin; consumers apply it there.

A pin frame flagged overload is not published (its value is clipped) and reported (sensor).
"""

from functools import partial

from geometry_msgs.msg import WrenchStamped

from soilcomp_ros.nodes.bridge import (
    BRIDGE_PARAMS,
    CAN_PARAMS,
    SensorBridge,
    can_hardware_id,
    open_can_bus,
    symmetric_limits,
)
from soilcomp_ros.nodes.common import DIAGNOSTICS, GRAPH_QOS_DEPTH, WARN, Topic, node_main
from soilcomp_ros.pipeline.params import Param
from soilcomp_ros.protocols.can_reader import CanReader
from soilcomp_ros.protocols.load_pins import LoadPinDecoder

PARAMS = CAN_PARAMS + (
    Param("frame_id", "base_link", "frame of /vehicle/hitch_force (the vehicle base frame)"),
    Param("max_skew_s", 0.05, "largest age difference of the left and right pin readings "
          "that are combined", "s", (0.001, 1.0)),
    Param("max_force_n", 200000.0, "largest plausible draft or vertical hitch force", "N",
          (1000.0, 2.0e6)),
)
TOPICS = (
    Topic("out", "vehicle/hitch_force", WrenchStamped, "force of the implement on the tractor, "
          "N: force.x = -draft, force.z = -downward force"),
    DIAGNOSTICS,
)


def _limits(config: dict) -> dict:
    return symmetric_limits(config["max_force_n"], "draft_force_n", "vertical_force_n")


class HitchBridge(SensorBridge):
    """Publish the hitch force from a left/right pair of load pins."""

    PARAMS = BRIDGE_PARAMS + PARAMS
    TOPICS = TOPICS

    def __init__(self, **kwargs) -> None:
        super().__init__("hitch_bridge", PARAMS, _limits, **kwargs)
        self._pub = self.create_publisher(WrenchStamped, "vehicle/hitch_force",
                                          GRAPH_QOS_DEPTH)

    def hardware_id(self) -> str:
        """Name the bus, e.g. ``can:socketcan:can0``."""
        return can_hardware_id(self.config)

    def open_reader(self, sink):
        """Open the CAN bus with the load-pin decoder."""
        decoder = LoadPinDecoder(max_skew_s=self.config["max_skew_s"])
        return CanReader(partial(open_can_bus, self.config), [decoder], sink)

    def publish_sample(self, record, stamp) -> None:
        """Publish one HitchForceSample as the force on the tractor."""
        if record.overload:
            self.problem("sensor", WARN, "load pin overload: force clipped, not published "
                         f"(left Fx={record.left.force_x_n:g} N, right "
                         f"Fx={record.right.force_x_n:g} N)")
            return
        values = {"draft_force_n": record.draft_force_n,
                  "vertical_force_n": record.vertical_force_n}
        if not self.accept(values):
            return
        msg = WrenchStamped()
        msg.header.stamp, msg.header.frame_id = stamp, self.config["frame_id"]
        msg.wrench.force.x = -record.draft_force_n
        msg.wrench.force.z = -record.vertical_force_n
        self._pub.publish(msg)


def main(argv=None) -> int:
    """Run the node (``--help`` lists topics and parameters)."""
    return node_main(HitchBridge, argv)


if __name__ == "__main__":
    raise SystemExit(main())
