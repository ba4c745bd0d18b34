"""vbox_bridge: GNSS/IMU box of the RACELOGIC VBOX kind -> IMU, ground speed, fix and heading.

A managed node (see ``bridge``: configure opens the input, activate publishes). Input, chosen
by ``source``: the box's CAN output (python-can, decoded with the shipped ``vbox.dbc``,
:mod:`soilcomp_ros.protocols.vbox_can`) or NMEA 0183 over ``serial_port`` (GGA and RMC fixes,
RMC/VTG speed and course, $PACC acceleration, :mod:`soilcomp_ros.protocols.nmea`).

Frames (REP 103/105): ``frame_id`` (default ``imu_link``) is the box's IMU, whose mounting on
the body the vehicle description gives; ``gnss_frame_id`` (default ``gnss_link``) is the GNSS
antenna.

Output (reliable, system default QoS; stamps = node clock at reception, see ``bridge``):

* ``vehicle/imu`` sensor_msgs/Imu in ``frame_id`` (REP 145): linear acceleration is the
  specific force, gravity included (+9.81 m/s2 on z at rest), m/s2; angular velocity in rad/s
  (REP 103 senses); orientation is not measured (orientation_covariance[0] = -1). A field the
  source did not send in a cycle (e.g. NMEA gives no rates) has covariance[0] = -1 and zeros;
  covariance 0 otherwise (unknown). No Imu is published when neither field is complete.
* ``vehicle/ground_speed`` geometry_msgs/TwistStamped in ``gnss_frame_id``: twist.linear.x =
  speed over ground (m/s, taken as the vehicle's forward speed), linear.z = vertical velocity
  (m/s, up) when the box sends it, else 0; the other components are 0 (not measured). A
  receiver that sends both RMC and VTG gives two speeds per epoch.
* ``vehicle/wheel_slip`` soilcomp_ros/WheelSlip in ``gnss_frame_id``: the slip ratio, with the
  ground speed of the same cycle when the box sends it (CAN frame 0x3A0; NMEA has none).
* ``vehicle/fix`` sensor_msgs/NavSatFix in ``gnss_frame_id``: WGS 84 latitude and longitude
  (deg), altitude above the ellipsoid (m; NaN when the source gives none). status: from the
  fix quality (GPS: STATUS_FIX, DGPS and SBAS: STATUS_SBAS_FIX, RTK: STATUS_GBAS_FIX; the VBOX
  reports no quality: STATUS_FIX), service GPS. Covariance from HDOP with the receiver's user
  equivalent range error ``uere`` (m, 1 sigma): east and north variance (HDOP uere)^2, up
  (2 HDOP uere)^2 (VDOP taken as twice HDOP), COVARIANCE_TYPE_APPROXIMATED; without HDOP (the
  VBOX, RMC) zeros and COVARIANCE_TYPE_UNKNOWN. Of the fixes of one epoch (GGA and RMC) the one
  with HDOP is published: a fix without HDOP only when none with HDOP came for ``fix_timeout``.
* ``vehicle/heading`` geometry_msgs/QuaternionStamped in ``gnss_frame_id``: the heading of
  travel (course over ground) as a yaw about z in ENU (0 = east, pi/2 = north,
  counter-clockwise +; REP 103), as nmea_navsat_driver publishes it; with every ground speed
  once a course is known, held from the last motion faster than ``heading_min_speed`` while
  the vehicle stands (:class:`~soilcomp_ros.protocols.gnss.HeadingHold`).

Refused, and reported on the stream's check (``imu``, ``ground_speed``, ``fix``): values
that are not finite or beyond ``max_acceleration`` (+ g, for gravity in any mounting),
``max_angular_rate`` and ``max_speed``; fixes without a satellite solution or with fewer than 4
satellites (NO_FIX), with HDOP over ``max_hdop`` (POOR_FIX), or farther from the last accepted
fix than ``max_speed`` can drive (JUMP, :mod:`soilcomp_ros.protocols.gnss`). The jump check
starts afresh after an outage of ``fix_timeout``, and when two fixes in a row agree with each
other but not with the last accepted one (the receiver did move, or that one was the bad fix).
"""

import math
from functools import partial

from geometry_msgs.msg import QuaternionStamped, TwistStamped
from sensor_msgs.msg import Imu, NavSatFix, NavSatStatus

from soilcomp_ros.msg import WheelSlip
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
from soilcomp_ros.protocols.gnss import HeadingHold, check_hdop, check_jump, check_solution
from soilcomp_ros.protocols.nmea import NmeaDecoder, NmeaSerialReader
from soilcomp_ros.protocols.records import STANDARD_GRAVITY_MPS2, GnssFix, GnssMotion, ImuSample
from soilcomp_ros.protocols.vbox_can import VboxCanDecoder

TOPICS = (
    Topic("out", "vehicle/imu", Imu, "REP 145, gravity included, rad/s; frame_id"),
    Topic("out", "vehicle/ground_speed", TwistStamped, "twist.linear.x, m/s"),
    Topic("out", "vehicle/wheel_slip", WheelSlip, "slip_ratio 1 - v_ground / v_wheel"),
    Topic("out", "vehicle/fix", NavSatFix, "WGS 84 position with status and covariance"),
    Topic("out", "vehicle/heading", QuaternionStamped, "heading of travel, yaw in ENU"),
    DIAGNOSTICS,
)
_ACCEL = ("accel_x_mps2", "accel_y_mps2", "accel_z_mps2")
_RATES = ("roll_rate_radps", "pitch_rate_radps", "yaw_rate_radps")  # about x, y, z


def _present(record, names) -> dict:
    return {n: getattr(record, n) for n in names if getattr(record, n) is not None}


def enu_yaw(course_rad: float) -> float:
    """Return the ENU yaw (rad, east 0, counter-clockwise +, in (-pi, pi]) of a course.

    ``course_rad`` is clockwise from true north (navigation convention).
    """
    return math.pi - (math.pi / 2.0 + course_rad) % (2.0 * math.pi)


class VboxBridge(SensorBridge):
    """Publish IMU, ground speed, wheel slip, fix and heading of a VBOX-kind box (CAN or NMEA)."""

    PARAMS = NODE_PARAMS["vbox_bridge"]
    TOPICS = TOPICS

    def __init__(self, **kwargs) -> None:
        super().__init__("vbox_bridge", **kwargs)
        publisher = partial(self.create_lifecycle_publisher, qos_profile=GRAPH_QOS_DEPTH)
        self._imu_pub = publisher(Imu, "vehicle/imu")
        self._speed_pub = publisher(TwistStamped, "vehicle/ground_speed")
        self._slip_pub = publisher(WheelSlip, "vehicle/wheel_slip")
        self._fix_pub = publisher(NavSatFix, "vehicle/fix")
        self._heading_pub = publisher(QuaternionStamped, "vehicle/heading")
        self._heading = HeadingHold(self.config["heading_min_speed"])
        self._last_fix: GnssFix | None = None
        self._jumped: GnssFix | None = None
        self._last_hdop_s = -math.inf

    def streams(self) -> tuple:
        """imu, ground_speed and heading, fix; wheel_slip need not come."""
        c = self.config
        return (Stream("imu", c["imu_rate"], "imu_timeout"),
                Stream("ground_speed", c["speed_rate"], "speed_timeout"),
                Stream("heading", c["speed_rate"], "speed_timeout"),
                Stream("fix", c["fix_rate"], "fix_timeout"),
                Stream("wheel_slip"))

    def limits(self) -> dict:
        """Speeds, accelerations (specific force: gravity in any direction) and rates."""
        c = self.config
        accel = c["max_acceleration"] + STANDARD_GRAVITY_MPS2
        return {"speed_mps": Limits(0.0, c["max_speed"]),
                "vertical_velocity_mps": Limits(-c["max_speed"], c["max_speed"]),
                **{n: Limits(-accel, accel) for n in _ACCEL},
                **{n: Limits(-c["max_angular_rate"], c["max_angular_rate"]) for n in _RATES}}

    def hardware_id(self) -> str:
        """Name the transport, e.g. ``can:socketcan:can0`` or ``nmea:/dev/ttyUSB0``."""
        if self.config["source"] == "nmea":
            return f"nmea:{self.config['serial_port']}"
        return can_hardware_id(self.config)

    def configure(self) -> None:
        """Refuse an empty device."""
        if self.config["source"] == "nmea":
            required(self.config, "serial_port", "the serial device of the box")
        else:
            required(self.config, "can_channel", "the CAN channel of the box")

    def open_reader(self, sink):
        """Open the CAN bus or serial port selected by ``source``."""
        if self.config["source"] == "nmea":
            return NmeaSerialReader(self.config["serial_port"], sink,
                                    baudrate=self.config["serial_baud"], decoder=NmeaDecoder())
        return CanReader(partial(open_can_bus, self.config), [VboxCanDecoder()], sink)

    def publish_sample(self, record, stamp) -> None:
        """Publish a GnssFix as NavSatFix, a GnssMotion as speed and heading, an ImuSample."""
        if isinstance(record, GnssFix):
            self._publish_fix(record, stamp)
        elif isinstance(record, GnssMotion):
            self._publish_motion(record, stamp)
        elif isinstance(record, ImuSample):
            self._publish_imu(record, stamp)

    def _publish_fix(self, fix: GnssFix, stamp) -> None:
        c = self.config
        if fix.hdop is None and fix.stamp_s - self._last_hdop_s <= c["fix_timeout"]:
            return                     # the RMC beside a GGA of the same epoch
        problem = check_solution(fix) or check_hdop(fix, c["max_hdop"]) or self._jump(fix)
        if problem is not None:
            self.refuse("fix", f"{problem.kind}: {problem.detail}")
            return
        self._last_fix = fix
        if fix.hdop is not None:
            self._last_hdop_s = fix.stamp_s
        msg = NavSatFix(latitude=fix.latitude_deg, longitude=fix.longitude_deg,
                        altitude=math.nan if fix.altitude_m is None else fix.altitude_m)
        msg.header.stamp, msg.header.frame_id = stamp, c["gnss_frame_id"]
        msg.status.status = (NavSatStatus.STATUS_FIX if fix.quality is None
                             else fix.quality.nav_sat_status)
        msg.status.service = NavSatStatus.SERVICE_GPS
        if fix.hdop is not None:
            horizontal = (fix.hdop * c["uere"]) ** 2
            msg.position_covariance[0] = msg.position_covariance[4] = horizontal
            msg.position_covariance[8] = 4.0 * horizontal
            msg.position_covariance_type = NavSatFix.COVARIANCE_TYPE_APPROXIMATED
        else:
            msg.position_covariance_type = NavSatFix.COVARIANCE_TYPE_UNKNOWN
        self.publish("fix", self._fix_pub, msg)

    def _jump(self, fix: GnssFix):
        """Return the JUMP record of a fix too far from the last accepted one, or None."""
        last, max_speed = self._last_fix, self.config["max_speed"]
        if last is not None and fix.stamp_s - last.stamp_s > self.config["fix_timeout"]:
            last = None                                  # after an outage: start afresh
        problem = check_jump(fix, last, max_speed_mps=max_speed)
        if problem is not None and self._jumped is not None and \
                check_jump(fix, self._jumped, max_speed_mps=max_speed) is None:
            problem = None                               # two fixes in a row agree
        self._jumped = None if problem is None else fix
        return problem

    def _publish_motion(self, record: GnssMotion, stamp) -> None:
        values = _present(record, ("speed_mps", "vertical_velocity_mps", "slip"))
        if "speed_mps" not in values or self.refused("ground_speed", values):
            return
        frame = self.config["gnss_frame_id"]
        msg = TwistStamped()
        msg.header.stamp, msg.header.frame_id = stamp, frame
        msg.twist.linear.x = values["speed_mps"]
        msg.twist.linear.z = values.get("vertical_velocity_mps", 0.0)
        self.publish("ground_speed", self._speed_pub, msg)
        if "slip" in values:
            slip = WheelSlip(slip_ratio=values["slip"])
            slip.header = msg.header
            self.publish("wheel_slip", self._slip_pub, slip)
        course = self._heading.update(record)
        if course is not None:
            heading = QuaternionStamped()
            heading.header = msg.header
            half_yaw = enu_yaw(course) / 2.0
            heading.quaternion.z, heading.quaternion.w = math.sin(half_yaw), math.cos(half_yaw)
            self.publish("heading", self._heading_pub, heading)

    def _publish_imu(self, record: ImuSample, stamp) -> None:
        accel, rates = _present(record, _ACCEL), _present(record, _RATES)
        complete_accel, complete_rates = len(accel) == 3, len(rates) == 3
        if not (complete_accel or complete_rates) or self.refused("imu", {**accel, **rates}):
            return
        msg = Imu()
        msg.header.stamp, msg.header.frame_id = stamp, self.config["frame_id"]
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
        self.publish("imu", self._imu_pub, msg)


def main(argv=None) -> int:
    """Run the node (``--help`` lists topics and parameters)."""
    return node_main(VboxBridge, argv)


if __name__ == "__main__":
    raise SystemExit(main())
