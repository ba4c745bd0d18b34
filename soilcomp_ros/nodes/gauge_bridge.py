"""gauge_bridge: VTN-416-kind vibrating-wire collector over Modbus -> soil/earth_pressure.

A managed node (see ``bridge``: configure connects to the collector, activate publishes).
Input: the register map of :mod:`soilcomp_ros.protocols.vtn416`, polled every ``period`` over
Modbus TCP (``host``, ``port``) or RTU (``serial_port``, ``serial_baud``) with the pymodbus
3.16 client; only input registers are read (function 4), nothing is ever written. ``host`` has
no default: a bridge without one refuses to configure. The gauges, their collector channels,
depths, lateral offsets and calibration constants come from the field set-up file
``gauge_layout`` (:func:`soilcomp_ros.physics.gauge.load_gauge_layout`, e.g.
config/fields/seed000_gauges.yaml), the same parameter the comparator reads.

Frame: ``frame_id``, default empty: the field set-up's name (the frame the gauges' positions
refer to, ``name`` in the layout file).

Output (reliable, system default QoS; stamp = node clock at reception of the scan, see
``bridge``): ``soil/earth_pressure`` soilcomp_ros/EarthPressureScan, one message per new
scan with every healthy configured gauge (gauge_ids: the layout's ids): stress (Pa,
compression +) from seed 000 eq. 22 with the gauge's constants, depth and lateral offset (m)
from the layout, the raw frequency (Hz) and temperature (degC, NaN without a thermistor
reading or when the collector flags a thermistor fault).

A channel whose status flags a wire, signal or range fault, or whose stress is outside
[``min_stress``, ``max_stress``], is left out of that scan; without a temperature reading the
stress is not temperature-corrected (T = T0), published with temperature NaN. Check
``gauges`` names the gauges of the last scan that were left out or not corrected (when their
Kt is not zero); check ``sequence`` reports a collector scan counter that went back or jumped
(the scan is refused); a scan without a healthy gauge is refused on ``earth_pressure``.
"""

import logging
import math

from pymodbus.client import ModbusSerialClient, ModbusTcpClient

from soilcomp_ros.graph import resolve_config
from soilcomp_ros.msg import EarthPressureScan
from soilcomp_ros.nodes.bridge import INPUT_CHECKS, SensorBridge, Stream, required
from soilcomp_ros.nodes.common import DIAGNOSTICS, GRAPH_QOS_DEPTH, OK, WARN, Topic, node_main
from soilcomp_ros.nodes.convert import doubles
from soilcomp_ros.physics.gauge import gauge_stress, load_gauge_layout
from soilcomp_ros.pipeline.guards import Limits
from soilcomp_ros.pipeline.health import Status
from soilcomp_ros.pipeline.params import NODE_PARAMS
from soilcomp_ros.protocols.vtn416 import ChannelStatus, Vtn416Reader, Vtn416RegisterMap

TOPICS = (
    Topic("out", "soil/earth_pressure", EarthPressureScan, "every healthy configured gauge of "
          "one collector scan, Pa"),
    DIAGNOSTICS,
)


class GaugeBridge(SensorBridge):
    """Publish the stress of every configured gauge for each collector scan."""

    PARAMS = NODE_PARAMS["gauge_bridge"]
    TOPICS = TOPICS
    CHECKS = {**INPUT_CHECKS, "sequence": WARN}

    def __init__(self, **kwargs) -> None:
        super().__init__("gauge_bridge", **kwargs)
        self._pub = self.create_lifecycle_publisher(EarthPressureScan, "soil/earth_pressure",
                                                    GRAPH_QOS_DEPTH)
        self.layout = None
        self._gauge_problems: list[str] = []
        self._left_out = 0
        self.diagnostics.add("gauges", self._gauges_status)

    def streams(self) -> tuple:
        """earth_pressure: the collector's scans."""
        return (Stream("earth_pressure", self.config["gauge_rate"], "gauge_timeout"),)

    def limits(self) -> dict:
        """Plausible gauge stress."""
        return {"stress_pa": Limits(self.config["min_stress"], self.config["max_stress"])}

    def hardware_id(self) -> str:
        """Name the link, e.g. ``modbus-tcp:127.0.0.1:502#1``."""
        c = self.config
        where = f"{c['host']}:{c['port']}" if c["transport"] == "tcp" else c["serial_port"]
        return f"modbus-{c['transport']}:{where}#{c['device_id']}"

    def configure(self) -> None:
        """Refuse an empty address or layout; load the field set-up (names file and key)."""
        c = self.config
        if c["transport"] == "tcp":
            required(c, "host", "the address of the gauge collector (or its RS485 gateway)")
        else:
            required(c, "serial_port", "the RS485 serial device of the gauge collector")
        required(c, "gauge_layout", "the field set-up file of the gauges")
        self.layout = load_gauge_layout(resolve_config(c["gauge_layout"]))
        if c["min_frequency"] >= c["max_frequency"]:
            raise ValueError(f"min_frequency {c['min_frequency']:g} Hz must be below "
                             f"max_frequency {c['max_frequency']:g} Hz")
        # pymodbus logs every failed reconnect; /diagnostics reports them (transport check)
        logging.getLogger("pymodbus").setLevel(logging.CRITICAL)

    def open_reader(self, sink):
        """Connect to the collector and return the polling reader."""
        c = self.config
        if c["transport"] == "tcp":
            client = ModbusTcpClient(c["host"], port=c["port"], timeout=c["modbus_timeout"],
                                     retries=0)
        else:
            client = ModbusSerialClient(c["serial_port"], baudrate=c["serial_baud"],
                                        timeout=c["modbus_timeout"], retries=0)
        if not client.connect():
            client.close()
            raise ConnectionError("no connection to the collector")
        register_map = Vtn416RegisterMap(
            max(site.channel for site in self.layout.sites),
            min_frequency_hz=c["min_frequency"], max_frequency_hz=c["max_frequency"])
        return Vtn416Reader(client, sink, register_map=register_map, device_id=c["device_id"],
                            period_s=c["period"], max_counter_step=c["max_counter_step"])

    def publish_sample(self, record, stamp) -> None:
        """Publish one EarthPressureScan of the healthy configured channels of a GaugeScan."""
        gauges, problems = [], []
        for site in self.layout.sites:
            reading = record.channels[site.channel - 1]
            cal = site.calibration
            where = f"{cal.gauge_id} (channel {site.channel})"
            if not reading.ok:
                problems.append(f"{where}: {reading.status.name}, left out")
                continue
            has_temperature = not reading.status & ChannelStatus.THERMISTOR_FAULT
            temperature = reading.temperature_c if has_temperature else None
            stress = float(gauge_stress(cal, reading.frequency_hz, temperature))
            reason = self._guard.value_problem({"stress_pa": stress})
            if reason is not None:
                problems.append(f"{where}: {reason}, left out")
                continue
            if temperature is None and cal.kt_pa_per_degc != 0.0:
                problems.append(f"{where}: no temperature, stress not temperature-corrected")
            gauges.append((cal, stress, reading.frequency_hz,
                           math.nan if temperature is None else temperature))
        self._gauge_problems = problems
        self._left_out += sum(p.endswith("left out") for p in problems)
        if not gauges:
            self.refuse("earth_pressure", f"scan {record.scan_counter}: no healthy gauge")
            return
        cals, stress, frequency, temperature = zip(*gauges, strict=True)
        msg = EarthPressureScan(gauge_ids=[c.gauge_id for c in cals],
                                depths=doubles([c.depth_m for c in cals]),
                                lateral_offsets=doubles([c.lateral_m for c in cals]),
                                stress=doubles(stress), frequency=doubles(frequency),
                                temperature=doubles(temperature))
        msg.header.stamp, msg.header.frame_id = stamp, self.config["frame_id"] or self.layout.name
        self.publish("earth_pressure", self._pub, msg)

    def _gauges_status(self) -> Status:
        values = {"left_out": self._left_out}
        if self._gauge_problems:
            return Status(WARN, "; ".join(self._gauge_problems), values)
        return Status(OK, "every configured gauge reads", values)


def main(argv=None) -> int:
    """Run the node (``--help`` lists topics and parameters)."""
    return node_main(GaugeBridge, argv)


if __name__ == "__main__":
    raise SystemExit(main())
