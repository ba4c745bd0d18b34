"""gauge_bridge: VTN-416-kind vibrating-wire collector over Modbus -> soil/earth_pressure.

Input: the register map of :mod:`soilcomp_ros.protocols.vtn416`, polled every ``period_s``
over Modbus TCP (``host``, ``port``) or RTU (``serial_port``, ``serial_baud``) with the
pymodbus 3.16 client. The gauges, their collector channels, depths, lateral offsets and
calibration constants come from the field set-up file ``layout_file``
(:func:`soilcomp_ros.physics.gauge.load_gauge_layout`, e.g. config/fields/seed000_gauges.yaml).

Output (reliable, system default QoS; stamp = node clock at reception of the scan, see
``bridge``): ``soil/earth_pressure`` soilcomp_ros/EarthPressureScan, one message per new
scan with every healthy configured gauge (gauge_ids: the layout's ids; header.frame_id: the
layout's name): stress (Pa, compression +) from seed 000 eq. 22 with the gauge's constants,
depth and lateral offset (m) from the layout, the raw frequency (Hz) and temperature (degC,
NaN without a thermistor reading or when the collector flags a thermistor fault).

A channel whose status flags a wire, signal or range fault publishes nothing for that scan
(sensor WARN naming the gauge and flags); a stress outside [min_stress_pa, max_stress_pa]
publishes nothing (values WARN). Without a temperature reading the stress is not
temperature-corrected (T = T0), published with temperature NaN, and reported (sensor WARN)
when the gauge's Kt is not zero.
"""

import logging
import math

from pymodbus.client import ModbusSerialClient, ModbusTcpClient

from soilcomp_ros.graph import resolve_config
from soilcomp_ros.msg import EarthPressureScan
from soilcomp_ros.nodes.bridge import BRIDGE_PARAMS, SensorBridge
from soilcomp_ros.nodes.common import DIAGNOSTICS, GRAPH_QOS_DEPTH, WARN, Topic, node_main
from soilcomp_ros.nodes.convert import doubles
from soilcomp_ros.physics.gauge import gauge_stress, load_gauge_layout
from soilcomp_ros.pipeline.guards import Limits
from soilcomp_ros.pipeline.params import Param
from soilcomp_ros.protocols.vtn416 import ChannelStatus, Vtn416Reader, Vtn416RegisterMap

TRANSPORTS = ("tcp", "rtu")
PARAMS = (
    Param("layout_file", "fields/seed000_gauges.yaml", "field set-up YAML (gauges, channels, "
          "positions, eq. 22 constants); relative paths are under the package's config/"),
    Param("transport", "tcp", "Modbus transport: 'tcp' or 'rtu' (RS485 serial)"),
    Param("host", "192.168.1.100", "collector (or gateway) address for transport 'tcp'"),
    Param("port", 502, "Modbus TCP port", "", (1, 65535)),
    Param("serial_port", "/dev/ttyUSB0", "serial device for transport 'rtu'"),
    Param("serial_baud", 115200, "RTU bit rate", "bit/s", (1200, 4000000)),
    Param("device_id", 1, "Modbus device (slave) id of the collector", "", (1, 247)),
    Param("period_s", 0.04, "poll period (seed 000 sampled every 40 ms)", "s", (0.005, 60.0)),
    Param("modbus_timeout_s", 0.5, "Modbus response timeout", "s", (0.01, 10.0)),
    Param("min_frequency_hz", 300.0, "lowest valid wire frequency", "Hz", (0.0, 10000.0)),
    Param("max_frequency_hz", 7000.0, "highest valid wire frequency", "Hz", (1.0, 20000.0)),
    Param("min_stress_pa", -100000.0, "lowest plausible gauge stress (drift below zero)", "Pa",
          (-1.0e7, 0.0)),
    Param("max_stress_pa", 2000000.0, "highest plausible gauge stress", "Pa", (1.0e3, 1.0e8)),
)
TOPICS = (
    Topic("out", "soil/earth_pressure", EarthPressureScan, "every configured gauge of one "
          "collector scan, Pa"),
    DIAGNOSTICS,
)


def _limits(config: dict) -> dict:
    return {"stress_pa": Limits(config["min_stress_pa"], config["max_stress_pa"])}


class GaugeBridge(SensorBridge):
    """Publish the stress of every configured gauge for each collector scan."""

    PARAMS = BRIDGE_PARAMS + PARAMS
    TOPICS = TOPICS

    def __init__(self, **kwargs) -> None:
        super().__init__("gauge_bridge", PARAMS, _limits, **kwargs)
        self._pub = self.create_publisher(EarthPressureScan, "soil/earth_pressure",
                                          GRAPH_QOS_DEPTH)

    def hardware_id(self) -> str:
        """Name the link, e.g. ``modbus-tcp:192.168.1.100:502#1``."""
        c = self.config
        where = f"{c['host']}:{c['port']}" if c["transport"] == "tcp" else c["serial_port"]
        return f"modbus-{c['transport']}:{where}#{c['device_id']}"

    def setup(self) -> None:
        """Check ``transport`` and load the field set-up (ConfigError names file and key)."""
        if self.config["transport"] not in TRANSPORTS:
            raise ValueError(f"parameter transport must be one of {TRANSPORTS}, "
                             f"got {self.config['transport']!r}")
        self.layout = load_gauge_layout(resolve_config(self.config["layout_file"]))
        # pymodbus logs every failed reconnect; /diagnostics reports them (transport check)
        logging.getLogger("pymodbus").setLevel(logging.CRITICAL)

    def open_reader(self, sink):
        """Open the Modbus client and the polling reader."""
        c = self.config
        if c["transport"] == "tcp":
            client = ModbusTcpClient(c["host"], port=c["port"], timeout=c["modbus_timeout_s"],
                                     retries=0)
        else:
            client = ModbusSerialClient(c["serial_port"], baudrate=c["serial_baud"],
                                        timeout=c["modbus_timeout_s"], retries=0)
        register_map = Vtn416RegisterMap(
            max(site.channel for site in self.layout.sites),
            min_frequency_hz=c["min_frequency_hz"], max_frequency_hz=c["max_frequency_hz"])
        return Vtn416Reader(client, sink, register_map=register_map,
                            device_id=c["device_id"], period_s=c["period_s"])

    def publish_sample(self, record, stamp) -> None:
        """Publish one EarthPressureScan of the healthy configured channels of a GaugeScan."""
        gauges = []
        for site in self.layout.sites:
            reading = record.channels[site.channel - 1]
            cal = site.calibration
            if not reading.ok:
                self.problem("sensor", WARN, f"{cal.gauge_id} (channel {site.channel}): "
                             f"{reading.status.name}, not published")
                continue
            has_temperature = not reading.status & ChannelStatus.THERMISTOR_FAULT
            temperature = reading.temperature_c if has_temperature else None
            stress = float(gauge_stress(cal, reading.frequency_hz, temperature))
            if not self.accept({"stress_pa": stress}):
                continue
            if temperature is None and cal.kt_pa_per_degc != 0.0:
                self.problem("sensor", WARN, f"{cal.gauge_id} (channel {site.channel}): no "
                             "temperature, stress not temperature-corrected")
            gauges.append((cal, stress, reading.frequency_hz,
                           math.nan if temperature is None else temperature))
        if not gauges:
            return
        cals, stress, frequency, temperature = zip(*gauges, strict=True)
        msg = EarthPressureScan(gauge_ids=[c.gauge_id for c in cals],
                                depths=doubles([c.depth_m for c in cals]),
                                lateral_offsets=doubles([c.lateral_m for c in cals]),
                                stress=doubles(stress), frequency=doubles(frequency),
                                temperature=doubles(temperature))
        msg.header.stamp, msg.header.frame_id = stamp, self.layout.name
        self._pub.publish(msg)


def main(argv=None) -> int:
    """Run the node (``--help`` lists topics and parameters)."""
    return node_main(GaugeBridge, argv)


if __name__ == "__main__":
    raise SystemExit(main())
