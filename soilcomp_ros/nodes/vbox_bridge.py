"""vbox_bridge: GNSS/IMU box of the RACELOGIC VBOX kind -> ground speed and IMU topics.

Input, chosen by ``source``: the box's CAN output (python-can, decoded with the shipped
``vbox.dbc``, :mod:`soilcomp_ros.protocols.vbox_can`) or NMEA 0183 over a serial port
(RMC/VTG speed, $PACC acceleration, :mod:`soilcomp_ros.protocols.nmea`).

Output (reliable, system default QoS; stamps = node clock at reception, see ``bridge``):

* ``/vehicle/ground_speed`` geometry_msgs/TwistStamped in ``frame_id``: twist.linear.x = speed
  over ground (m/s, taken as forward speed), linear.z = vertical velocity (m/s, up) when the
  box sends it, else 0; the other components are 0 (not measured).
* ``/vehicle/wheel_slip`` soilcomp_ros/WheelSlip in ``frame_id``: the slip ratio, published
  with the ground speed of the same cycle when the box sends it (CAN frame 0x3A0; NMEA has
  none).
* ``/vehicle/imu`` sensor_msgs/Imu in ``imu_frame_id`` (REP 145): linear acceleration is the
  specific force, gravity included (+9.81 m/s2 on z at rest), m/s2; angular velocity in rad/s
  (REP 103 senses); orientation is not measured (orientation_covariance[0] = -1). A field the
  source did not send in a cycle (e.g. NMEA gives no rates) has covariance[0] = -1 and zeros;
  covariance 0 otherwise (unknown). No Imu is published when neither field is complete.
"""

from functools import partial

from geometry_msgs.msg import TwistStamped
from sensor_msgs.msg import Imu

from soilcomp_ros.msg import WheelSlip
from soilcomp_ros.nodes.bridge import (
    BRIDGE_PARAMS,
    CAN_PARAMS,
    SensorBridge,
    can_hardware_id,
    open_can_bus,
    symmetric_limits,
)
from soilcomp_ros.nodes.common import DIAGNOSTICS, GRAPH_QOS_DEPTH, Topic, node_main
from soilcomp_ros.pipeline.guards import Limits
from soilcomp_ros.pipeline.params import Param
from soilcomp_ros.protocols.can_reader import CanReader
from soilcomp_ros.protocols.nmea import NmeaDecoder, NmeaSerialReader
from soilcomp_ros.protocols.records import GnssMotion, ImuSample
from soilcomp_ros.protocols.vbox_can import VboxCanDecoder

SOURCES = ("can", "nmea")
PARAMS = CAN_PARAMS + (
    Param("source", "can", "input: 'can' (VBOX CAN output) or 'nmea' (NMEA 0183 serial)"),
    Param("serial_port", "/dev/ttyUSB0", "serial device (or pyserial URL) for source 'nmea'"),
    Param("serial_baud", 115200, "serial bit rate for source 'nmea'", "bit/s", (1200, 4000000)),
    Param("frame_id", "base_link", "frame of /vehicle/ground_speed"),
    Param("imu_frame_id", "imu_link", "frame of /vehicle/imu (the box's mounting frame)"),
    Param("max_speed_mps", 30.0, "largest plausible ground speed", "m/s", (0.1, 100.0)),
    Param("max_accel_mps2", 50.0, "largest plausible acceleration magnitude per axis", "m/s2",
          (1.0, 200.0)),
    Param("max_rate_radps", 10.0, "largest plausible angular rate per axis", "rad/s",
          (0.1, 50.0)),
)
TOPICS = (
    Topic("out", "vehicle/ground_speed", TwistStamped, "twist.linear.x, m/s"),
    Topic("out", "vehicle/wheel_slip", WheelSlip, "slip_ratio 1 - v_ground / v_wheel"),
    Topic("out", "vehicle/imu", Imu, "REP 145, gravity included, rad/s"),
    DIAGNOSTICS,
)
_ACCEL = ("accel_x_mps2", "accel_y_mps2", "accel_z_mps2")
_RATES = ("roll_rate_radps", "pitch_rate_radps", "yaw_rate_radps")  # about x, y, z


def _limits(config: dict) -> dict:
    return {
        "speed_mps": Limits(0.0, config["max_speed_mps"]),
        "vertical_velocity_mps": Limits(-config["max_speed_mps"], config["max_speed_mps"]),
        **symmetric_limits(config["max_accel_mps2"], *_ACCEL),
        **symmetric_limits(config["max_rate_radps"], *_RATES),
    }


def _present(record, names) -> dict:
    return {n: getattr(record, n) for n in names if getattr(record, n) is not None}


class VboxBridge(SensorBridge):
    """Publish ground speed, wheel slip and IMU readings of a VBOX-kind box (CAN or NMEA)."""

    PARAMS = BRIDGE_PARAMS + PARAMS
    TOPICS = TOPICS

    def __init__(self, **kwargs) -> None:
        super().__init__("vbox_bridge", PARAMS, _limits, **kwargs)
        self._speed_pub = self.create_publisher(
            TwistStamped, "vehicle/ground_speed", GRAPH_QOS_DEPTH)
        self._slip_pub = self.create_publisher(WheelSlip, "vehicle/wheel_slip", GRAPH_QOS_DEPTH)
        self._imu_pub = self.create_publisher(Imu, "vehicle/imu", GRAPH_QOS_DEPTH)

    def hardware_id(self) -> str:
        """Name the transport, e.g. ``can:socketcan:can0`` or ``nmea:/dev/ttyUSB0``."""
        if self.config["source"] == "nmea":
            return f"nmea:{self.config['serial_port']}"
        return can_hardware_id(self.config)

    def setup(self) -> None:
        """Check ``source``."""
        if self.config["source"] not in SOURCES:
            raise ValueError(f"parameter source must be one of {SOURCES}, "
                             f"got {self.config['source']!r}")

    def open_reader(self, sink):
        """Open the CAN bus or serial port selected by ``source``."""
        if self.config["source"] == "nmea":
            decoder = NmeaDecoder(max_speed_mps=self.config["max_speed_mps"])
            return NmeaSerialReader(self.config["serial_port"], sink,
                                    baudrate=self.config["serial_baud"], decoder=decoder)
        return CanReader(partial(open_can_bus, self.config), [VboxCanDecoder()], sink)

    def publish_sample(self, record, stamp) -> None:
        """Publish a GnssMotion as TwistStamped (and WheelSlip), an ImuSample as Imu."""
        if isinstance(record, GnssMotion):
            self._publish_speed(record, stamp)
        elif isinstance(record, ImuSample):
            self._publish_imu(record, stamp)

    def _publish_speed(self, record: GnssMotion, stamp) -> None:
        values = _present(record, ("speed_mps", "vertical_velocity_mps", "slip"))
        if "speed_mps" not in values or not self.accept(values):
            return
        msg = TwistStamped()
        msg.header.stamp, msg.header.frame_id = stamp, self.config["frame_id"]
        msg.twist.linear.x = values["speed_mps"]
        msg.twist.linear.z = values.get("vertical_velocity_mps", 0.0)
        self._speed_pub.publish(msg)
        if "slip" in values:
            slip = WheelSlip(slip_ratio=values["slip"])
            slip.header = msg.header
            self._slip_pub.publish(slip)

    def _publish_imu(self, record: ImuSample, stamp) -> None:
        accel, rates = _present(record, _ACCEL), _present(record, _RATES)
        complete_accel, complete_rates = len(accel) == 3, len(rates) == 3
        if not (complete_accel or complete_rates) or not self.accept({**accel, **rates}):
            return
        msg = Imu()
        msg.header.stamp, msg.header.frame_id = stamp, self.config["imu_frame_id"]
        msg.orientation_covariance[0] = -1.0
        if complete_accel:
            a = msg.linear_acceleration
            a.x, a.y, a.z = (accel[n] for n in _ACCEL)
        else:
            msg.linear_acceleration_covariance[0] = -1.0
        if complete_rates:
            w = msg.angular_velocity
            w.x, w.y, w.z = (rates[n] for n in _RATES)
        else:
            msg.angular_velocity_covariance[0] = -1.0
        self._imu_pub.publish(msg)


def main(argv=None) -> int:
    """Run the node (``--help`` lists topics and parameters)."""
    return node_main(VboxBridge, argv)


if __name__ == "__main__":
    raise SystemExit(main())
