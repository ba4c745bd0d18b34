"""tpms_bridge: tire inflation pressure over CAN -> /vehicle/tire_pressure per running gear.

Input: the project TPMS frame 0x4F0 (``soilcomp_sensors.dbc``,
:mod:`soilcomp_ros.protocols.tpms`): tire index, gauge pressure, temperature, flags.

Output (reliable, system default QoS; stamp = node clock at reception, see ``bridge``):
``/vehicle/tire_pressure`` sensor_msgs/FluidPressure, one message per frame, with
header.frame_id = the running-gear name of the tire index (parameter ``tire_names``, names of
the vehicle description, e.g. ``rear_left``). fluid_pressure is ABSOLUTE pressure as the
message definition requires: gauge inflation pressure + ``ambient_pressure_pa`` (Pa);
subscribers wanting inflation (gauge) pressure subtract the same ambient pressure.
variance = 0 (unknown). A tire index without a name is reported (sensor) and not published;
low-battery and rapid-leak flags are reported as WARN (sensor) while the value is published.
Check ``tires``: WARN naming every named tire without a valid reading for ``timeout_s``.
"""

import time
from functools import partial

from sensor_msgs.msg import FluidPressure

from soilcomp_ros.nodes.bridge import (
    BRIDGE_PARAMS,
    CAN_PARAMS,
    SensorBridge,
    can_hardware_id,
    open_can_bus,
)
from soilcomp_ros.nodes.common import DIAGNOSTICS, GRAPH_QOS_DEPTH, OK, WARN, Topic, node_main
from soilcomp_ros.pipeline.guards import Limits
from soilcomp_ros.pipeline.params import Param
from soilcomp_ros.protocols.can_reader import CanReader
from soilcomp_ros.protocols.tpms import TpmsDecoder

STANDARD_ATMOSPHERE_PA = 101325.0
PARAMS = CAN_PARAMS + (
    Param("tire_names", ["front_left", "front_right", "rear_left", "rear_right"],
          "running-gear name of TPMS tire index 0, 1, 2, ...; '' leaves an index unused"),
    Param("ambient_pressure_pa", STANDARD_ATMOSPHERE_PA, "atmospheric pressure added to the "
          "gauge reading to give the absolute FluidPressure", "Pa", (50000.0, 110000.0)),
    Param("min_pressure_pa", 20000.0, "lowest plausible gauge inflation pressure", "Pa",
          (0.0, 1.0e6)),
    Param("max_pressure_pa", 600000.0, "highest plausible gauge inflation pressure", "Pa",
          (1.0e4, 2.0e6)),
)
TOPICS = (
    Topic("out", "vehicle/tire_pressure", FluidPressure, "absolute pressure, Pa; frame_id "
          "names the tire"),
    DIAGNOSTICS,
)


def _limits(config: dict) -> dict:
    return {"pressure_pa": Limits(config["min_pressure_pa"], config["max_pressure_pa"])}


class TpmsBridge(SensorBridge):
    """Publish each TPMS tire pressure under the name of its running gear."""

    PARAMS = BRIDGE_PARAMS + PARAMS
    TOPICS = TOPICS

    def __init__(self, **kwargs) -> None:
        super().__init__("tpms_bridge", PARAMS, _limits, **kwargs)
        self._names = list(self.config["tire_names"])
        self._last_valid = dict.fromkeys(filter(None, self._names), -float("inf"))
        self._pub = self.create_publisher(FluidPressure, "vehicle/tire_pressure",
                                          GRAPH_QOS_DEPTH)

    def hardware_id(self) -> str:
        """Name the bus, e.g. ``can:socketcan:can0``."""
        return can_hardware_id(self.config)

    def open_reader(self, sink):
        """Open the CAN bus with a TPMS decoder."""
        return CanReader(partial(open_can_bus, self.config), [TpmsDecoder()], sink)

    def publish_sample(self, record, stamp) -> None:
        """Publish one TirePressureSample."""
        index = record.tire_index
        gear = self._names[index] if index < len(self._names) else ""
        if not gear:
            self.problem("sensor", WARN, f"tire_index={index} has no name in tire_names "
                         f"{self._names}")
            return
        if not self.accept({"pressure_pa": record.pressure_pa}):
            return
        for flag in ("low_battery", "rapid_leak"):
            if getattr(record, flag):
                self.problem("sensor", WARN, f"{gear} (tire_index={index}): {flag}")
        self._last_valid[gear] = time.monotonic()
        msg = FluidPressure(fluid_pressure=record.pressure_pa + self.config["ambient_pressure_pa"],
                            variance=0.0)
        msg.header.stamp, msg.header.frame_id = stamp, gear
        self._pub.publish(msg)


    def review(self, now_s: float) -> None:
        """Report the named tires that sent no valid reading for ``timeout_s``."""
        silent = [gear for gear, seen in self._last_valid.items()
                  if now_s - seen > self.config["timeout_s"]]
        if silent:
            self.diagnostics.set("tires", WARN, f"no valid reading for "
                                 f"{self.config['timeout_s']:g} s: {', '.join(silent)}")
        else:
            self.diagnostics.set("tires", OK, "every named tire reports")


def main(argv=None) -> int:
    """Run the node (``--help`` lists topics and parameters)."""
    return node_main(TpmsBridge, argv)


if __name__ == "__main__":
    raise SystemExit(main())
