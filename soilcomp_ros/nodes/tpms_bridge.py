"""tpms_bridge: tire inflation pressure over CAN -> vehicle/tire_pressure, one frame per tire.

A managed node (see ``bridge``: configure opens the bus, activate publishes). Input: the
project TPMS frame 0x4F0 (``soilcomp_sensors.dbc``, :mod:`soilcomp_ros.protocols.tpms`): tire
index, gauge pressure, temperature, flags.

Frames: each pressure is stamped with its tire's frame as the vehicle description names it,
for now the running gear's name (``rear_left``, ...): ``tire_names`` maps TPMS tire index 0,
1, 2, ... to it ('' leaves an index unused).

Output (reliable, system default QoS; stamp = node clock at reception, see ``bridge``):
``vehicle/tire_pressure`` sensor_msgs/FluidPressure, one message per frame, header.frame_id
the tire's frame. fluid_pressure is ABSOLUTE pressure as the message definition requires:
gauge inflation pressure + ``ambient_pressure`` (Pa), the parameter (one Param of the table,
:data:`soilcomp_ros.pipeline.params.AMBIENT_PRESSURE`) that the dynamics node subtracts again.
variance = 0 (unknown).

Refused and reported on check ``tire_pressure`` (whose expected rate is
``tire_pressure_rate`` per named tire): a tire index without a name, an inflation pressure
outside [``min_tire_pressure``, ``max_tire_pressure``]. Check ``tires``: WARN naming
each named tire without a valid reading for ``tire_pressure_timeout`` and each whose last
reading flags low battery or rapid leak (such a reading is published).
"""

import time
from functools import partial

from sensor_msgs.msg import FluidPressure

from soilcomp_ros.nodes.bridge import (
    SensorBridge,
    Stream,
    can_hardware_id,
    open_can_bus,
    required,
)
from soilcomp_ros.nodes.common import DIAGNOSTICS, GRAPH_QOS_DEPTH, OK, WARN, Topic, node_main
from soilcomp_ros.pipeline.guards import Limits
from soilcomp_ros.pipeline.health import Status
from soilcomp_ros.pipeline.params import NODE_PARAMS
from soilcomp_ros.protocols.can_reader import CanReader
from soilcomp_ros.protocols.tpms import TpmsDecoder

TOPICS = (
    Topic("out", "vehicle/tire_pressure", FluidPressure, "absolute pressure, Pa; frame_id is "
          "the tire's frame (tire_names)"),
    DIAGNOSTICS,
)
FLAGS = ("low_battery", "rapid_leak")


class TpmsBridge(SensorBridge):
    """Publish each TPMS tire pressure in the frame of its tire."""

    PARAMS = NODE_PARAMS["tpms_bridge"]
    TOPICS = TOPICS

    def __init__(self, **kwargs) -> None:
        super().__init__("tpms_bridge", **kwargs)
        self._pub = self.create_lifecycle_publisher(FluidPressure, "vehicle/tire_pressure",
                                                    GRAPH_QOS_DEPTH)
        self._tires = {name: (-float("inf"), ()) for name in self._names() if name}
        self.diagnostics.add("tires", self._tires_status)

    def _names(self) -> list:
        return list(self.config["tire_names"])

    def streams(self) -> tuple:
        """tire_pressure: every named tire at ``tire_pressure_rate``."""
        c = self.config
        named = sum(1 for name in c["tire_names"] if name)
        return (Stream("tire_pressure", c["tire_pressure_rate"] * named, "tire_pressure_timeout"),)

    def limits(self) -> dict:
        """Plausible inflation pressure."""
        return {"pressure_pa": Limits(self.config["min_tire_pressure"],
                                      self.config["max_tire_pressure"])}

    def hardware_id(self) -> str:
        """Name the bus, e.g. ``can:socketcan:can0``."""
        return can_hardware_id(self.config)

    def configure(self) -> None:
        """Refuse an empty CAN channel and a list without a name."""
        required(self.config, "can_channel", "the CAN channel of the TPMS receiver")
        if not self._tires:
            raise ValueError("parameter tire_names names no tire")

    def open_reader(self, sink):
        """Open the CAN bus with a TPMS decoder."""
        return CanReader(partial(open_can_bus, self.config), [TpmsDecoder()], sink)

    def publish_sample(self, record, stamp) -> None:
        """Publish one TirePressureSample as absolute pressure in its tire's frame."""
        names, index = self._names(), record.tire_index
        tire = names[index] if index < len(names) else ""
        if not tire:
            self.refuse("tire_pressure", f"tire_index={index} has no name in tire_names {names}")
            return
        if self.refused("tire_pressure", {"pressure_pa": record.pressure_pa}):
            return
        self._tires[tire] = (time.monotonic(), tuple(f for f in FLAGS if getattr(record, f)))
        msg = FluidPressure(fluid_pressure=record.pressure_pa + self.config["ambient_pressure"],
                            variance=0.0)
        msg.header.stamp, msg.header.frame_id = stamp, tire
        self.publish("tire_pressure", self._pub, msg)

    def _tires_status(self) -> Status:
        if not self.reading:
            return Status(OK, "not reading (unconfigured)", {"silent": 0, "flagged": 0})
        now, timeout = time.monotonic(), self.config["tire_pressure_timeout"]
        silent = [tire for tire, (seen, _) in self._tires.items() if now - seen > timeout]
        flagged = [f"{tire}: {', '.join(flags)}" for tire, (_, flags) in self._tires.items()
                   if flags]
        problems = ([f"no valid reading for {timeout:g} s: {', '.join(silent)}"] if silent
                    else []) + flagged
        if problems:
            return Status(WARN, "; ".join(problems), {"silent": len(silent),
                                                      "flagged": len(flagged)})
        return Status(OK, "every named tire reports", {"silent": 0, "flagged": 0})


def main(argv=None) -> int:
    """Run the node (``--help`` lists topics and parameters)."""
    return node_main(TpmsBridge, argv)


if __name__ == "__main__":
    raise SystemExit(main())
