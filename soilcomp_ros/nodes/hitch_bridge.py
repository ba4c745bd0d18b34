"""hitch_bridge: lower-link load pins over CAN -> vehicle/hitch_force in the hitch frame.

A managed node (see ``bridge``: configure opens the bus, activate publishes). Input: the
project load-pin frames 0x4E0 (left) and 0x4E1 (right) of ``soilcomp_sensors.dbc``
(:mod:`soilcomp_ros.protocols.load_pins`), paired into draft force (+ when the implement pulls
rearward) and vertical force (+ when the implement pushes the hitch down); a pin reading
beyond ``rated_force`` is refused by the decoder (values check).

Frame: ``frame_id`` (default ``hitch``), origin at the lower-link hitch point of the vehicle
description (config/vehicles: hitch x, height), axes parallel to base_link (REP 103: x forward,
y left, z up); the vehicle description places it.

Output (reliable, system default QoS; stamp = node clock at reception, see ``bridge``):
``vehicle/hitch_force`` geometry_msgs/WrenchStamped in ``frame_id``: the force the implement
exerts ON THE TRACTOR at the hitch point,

* force.x = -draft (negative while the implement pulls rearward), N;
* force.z = -vertical (negative while the implement pushes the hitch down), N;
* force.y = 0 and torque = 0: the pins measure no side force, and the force acts at the
  frame's origin.

Refused and reported on check ``hitch_force``: a pair of which a pin flags overload (its value
is clipped), a draft or vertical force beyond ``max_hitch_force``.
"""

from functools import partial

from geometry_msgs.msg import WrenchStamped

from soilcomp_ros.nodes.bridge import (
    SensorBridge,
    Stream,
    can_hardware_id,
    open_can_bus,
    required,
)
from soilcomp_ros.nodes.common import DIAGNOSTICS, GRAPH_QOS_DEPTH, Topic, node_main
from soilcomp_ros.pipeline.guards import Limits
from soilcomp_ros.pipeline.params import NODE_PARAMS
from soilcomp_ros.protocols.can_reader import CanReader
from soilcomp_ros.protocols.load_pins import LoadPinDecoder

TOPICS = (
    Topic("out", "vehicle/hitch_force", WrenchStamped, "force of the implement on the tractor "
          "at the hitch point, N: force.x = -draft, force.z = -downward force"),
    DIAGNOSTICS,
)


class HitchBridge(SensorBridge):
    """Publish the hitch force from a left/right pair of load pins."""

    PARAMS = NODE_PARAMS["hitch_bridge"]
    TOPICS = TOPICS

    def __init__(self, **kwargs) -> None:
        super().__init__("hitch_bridge", **kwargs)
        self._pub = self.create_lifecycle_publisher(WrenchStamped, "vehicle/hitch_force",
                                                    GRAPH_QOS_DEPTH)

    def streams(self) -> tuple:
        """hitch_force."""
        return (Stream("hitch_force", self.config["hitch_rate"], "hitch_timeout"),)

    def limits(self) -> dict:
        """Plausible draft and vertical force."""
        force = self.config["max_hitch_force"]
        return {"draft_force_n": Limits(-force, force), "vertical_force_n": Limits(-force, force)}

    def hardware_id(self) -> str:
        """Name the bus, e.g. ``can:socketcan:can0``."""
        return can_hardware_id(self.config)

    def configure(self) -> None:
        """Refuse an empty CAN channel."""
        required(self.config, "can_channel", "the CAN channel of the load pins")

    def open_reader(self, sink):
        """Open the CAN bus with the load-pin decoder."""
        decoder = LoadPinDecoder(max_skew_s=self.config["max_skew"],
                                 rated_force_n=self.config["rated_force"])
        return CanReader(partial(open_can_bus, self.config), [decoder], sink)

    def publish_sample(self, record, stamp) -> None:
        """Publish one HitchForceSample as the force on the tractor."""
        if record.overload:
            self.refuse("hitch_force", "load pin overload: force clipped (left Fx="
                        f"{record.left.force_x_n:g} N, right Fx={record.right.force_x_n:g} N)")
            return
        if self.refused("hitch_force", {"draft_force_n": record.draft_force_n,
                                        "vertical_force_n": record.vertical_force_n}):
            return
        msg = WrenchStamped()
        msg.header.stamp, msg.header.frame_id = stamp, self.config["frame_id"]
        msg.wrench.force.x = -record.draft_force_n
        msg.wrench.force.z = -record.vertical_force_n
        self.publish("hitch_force", self._pub, msg)


def main(argv=None) -> int:
    """Run the node (``--help`` lists topics and parameters)."""
    return node_main(HitchBridge, argv)


if __name__ == "__main__":
    raise SystemExit(main())
