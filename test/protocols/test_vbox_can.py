"""VBOX-style CAN decoding: golden frames from the RACELOGIC channel examples, and a virtual bus."""

import math
import queue
import struct
import time

import can
import pytest

from soilcomp_ros.protocols.can_reader import CanReader
from soilcomp_ros.protocols.dbc import encode_frame, load_dbc
from soilcomp_ros.protocols.records import (
    ALTITUDE_RANGE_M,
    ErrorKind,
    GnssFix,
    GnssMotion,
    ImuSample,
    ProtocolError,
)
from soilcomp_ros.protocols.vbox_can import VboxCanDecoder

from .conftest import one

G = 9.80665
KN = 1852 / 3600

# Hand-built payloads (not from cantools): the RACELOGIC channel table examples are
# time 5383690 (= 53836.90 s), latitude 311924579 (= 51 deg 59.24579 min N),
# longitude 11882246 (= 1 deg 58.82246 min W).
GOLDEN_301 = bytes.fromhex("09 52260A 12979763")
GOLDEN_302 = bytes.fromhex("00B54F06 04D2 2328")  # 12.34 kn, 90.00 deg
GOLDEN_303 = bytes.fromhex("003039 FFE7 00 08 00")  # 123.45 m, -0.25 m/s
GOLDEN_304 = bytes.fromhex("00000000 000C FFFB")  # +0.12 g, -0.05 g


def gnss_cycle(decoder, stamp=100.0):
    out = [decoder.decode(i, d, stamp) for i, d in
           ((0x301, GOLDEN_301), (0x302, GOLDEN_302), (0x303, GOLDEN_303), (0x304, GOLDEN_304))]
    return out


def test_golden_gnss_cycle_merges_into_a_fix_and_a_motion():
    out = gnss_cycle(VboxCanDecoder())
    assert out[:3] == [(), (), ()]
    fix, s = out[3]
    assert isinstance(fix, GnssFix) and fix.source == "vbox_can" and fix.stamp_s == 100.0
    assert fix.satellites == 9
    assert fix.time_of_day_s == pytest.approx(53836.90)
    assert fix.latitude_deg == pytest.approx(51 + 59.24579 / 60, abs=1e-9)
    assert fix.longitude_deg == pytest.approx(-(1 + 58.82246 / 60), abs=1e-9)
    assert fix.altitude_m == pytest.approx(123.45)
    assert (fix.quality, fix.hdop, fix.utc_s) == (None, None, None)  # not sent by a VBOX
    assert isinstance(s, GnssMotion)
    assert s.speed_mps == pytest.approx(12.34 * KN)
    assert s.course_rad == pytest.approx(math.pi / 2)
    assert s.vertical_velocity_mps == pytest.approx(-0.25)
    assert s.accel_x_mps2 == pytest.approx(0.12 * G)
    assert s.accel_y_mps2 == pytest.approx(-0.05 * G)
    assert s.slip is None
    assert s.stamp_s == 100.0


def test_fields_of_missing_frames_are_none_not_stale():
    d = VboxCanDecoder()
    gnss_cycle(d)
    assert d.decode(0x302, GOLDEN_302, 1.0) == ()
    s = one(d.decode(0x304, GOLDEN_304, 1.1))  # no 0x301 latitude: no fix
    assert isinstance(s, GnssMotion)
    assert s.speed_mps == pytest.approx(12.34 * KN)
    assert s.vertical_velocity_mps is None
    d.decode(0x301, GOLDEN_301, 1.2)
    d.decode(0x302, GOLDEN_302, 1.2)
    fix, _ = d.decode(0x304, GOLDEN_304, 1.3)
    assert fix.altitude_m is None and fix.satellites == 9  # no 0x303 in this cycle


def test_slip_frame_and_cycle_end_on_0x302():
    d = VboxCanDecoder(gnss_cycle_end=0x302)
    values = {"WheelSpeed": 10.0, "SlipRatio": 0.125}
    _, slip = encode_frame(load_dbc("vbox"), "SOILCOMP_SLIP", values)
    assert d.decode(0x3A0, slip, 0.0) == ()
    s = one(d.decode(0x302, GOLDEN_302, 0.01))
    assert s.slip == pytest.approx(0.125)
    assert s.speed_mps == pytest.approx(12.34 * KN)


def test_golden_imu_floats_to_rep103():
    d = VboxCanDecoder()
    f = lambda *v: b"".join(struct.pack(">f", x) for x in v)  # noqa: E731
    assert d.decode(0x600, f(10.0, 0.5), 0.0) == ()
    assert d.decode(0x601, f(-0.25, 31.5), 0.0) == ()
    assert d.decode(0x602, f(-2.0, 3.0), 0.0) == ()
    s = one(d.decode(0x603, f(1.0) + bytes(4), 0.02))
    assert isinstance(s, ImuSample)
    assert s.yaw_rate_radps == pytest.approx(-math.radians(10.0))  # VBOX clockwise +
    assert s.pitch_rate_radps == pytest.approx(math.radians(2.0))  # VBOX nose-down -
    assert s.roll_rate_radps == pytest.approx(math.radians(3.0))
    accel = (s.accel_x_mps2, s.accel_y_mps2, s.accel_z_mps2)
    assert accel == pytest.approx((0.5 * G, -0.25 * G, G))
    assert s.temperature_c == pytest.approx(31.5)


def test_few_satellites_is_no_fix_and_resets_cycle():
    d = VboxCanDecoder()
    d.decode(0x302, GOLDEN_302, 0.0)
    err = one(d.decode(0x301, bytes([2]) + bytes(7), 0.1))
    assert isinstance(err, ProtocolError) and err.kind is ErrorKind.NO_FIX
    assert "satellites=2" in err.detail
    assert one(d.decode(0x304, GOLDEN_304, 0.2)).speed_mps is None


@pytest.mark.parametrize(
    ("frame_id", "data", "kind"),
    [
        (0x302, GOLDEN_302[:6], ErrorKind.TRUNCATED),
        (0x305, bytes(8), ErrorKind.UNKNOWN_ID),
        (0x600, struct.pack(">ff", math.nan, 0.0), ErrorKind.NOT_A_NUMBER),
        (0x603, struct.pack(">ff", 40.0, 0.0), ErrorKind.OUT_OF_RANGE),
        (0x302, bytes.fromhex("00000000 0000 FFFF"), ErrorKind.OUT_OF_RANGE),  # 655.35 deg
        (0x303, bytes.fromhex("0F4241 0000 00 00 00"), ErrorKind.OUT_OF_RANGE),  # 10000.01 m
        (0x301, bytes.fromhex("09 52260A 80000000"), ErrorKind.OUT_OF_RANGE),  # -357 deg N
    ],
)
def test_bad_frames_are_error_records(frame_id, data, kind):
    err = one(VboxCanDecoder().decode(frame_id, data, 5.0))
    assert isinstance(err, ProtocolError)
    assert err.kind is kind and err.stamp_s == 5.0 and err.source == "vbox_can"


def test_29_bit_frames_are_not_vbox_frames():
    d = VboxCanDecoder()
    err = one(d.decode(0x301, GOLDEN_301, 0.0, extended_id=True))
    assert err.kind is ErrorKind.UNKNOWN_ID and "0x00000301 (29-bit)" in err.detail
    assert d.decode(0x301, GOLDEN_301, 0.0) == ()


def test_altitude_range_is_the_documented_one():
    signal = load_dbc("vbox").get_message_by_name("VBOX_GNSS_3").get_signal_by_name(
        "AltitudeWgs84")
    assert (signal.minimum, signal.maximum) == ALTITUDE_RANGE_M


def test_cycle_end_must_belong_to_its_group():
    with pytest.raises(ValueError, match="gnss_cycle_end"):
        VboxCanDecoder(gnss_cycle_end=0x603)


def test_dbc_encoding_matches_golden_bytes():
    db = load_dbc("vbox")
    _, data = encode_frame(db, "VBOX_GNSS_1", {"Satellites": 9, "TimeSinceMidnight": 53836.90,
                                                "LatitudeMinutes": 3119.24579})
    assert data == GOLDEN_301


def test_virtual_bus_end_to_end(can_pair):
    tx, rx = can_pair
    db = load_dbc("vbox")
    out = queue.Queue()
    with CanReader(rx, [VboxCanDecoder()], out):
        frames = [
            ("VBOX_GNSS_1", {"Satellites": 11, "TimeSinceMidnight": 3600.5,
                             "LatitudeMinutes": 3000}),
            ("VBOX_GNSS_2", {"LongitudeMinutesWest": -600, "SpeedKnots": 5.0, "HeadingDeg": 180}),
            ("VBOX_GNSS_3", {"AltitudeWgs84": 80, "VerticalVelocity": 0.1, "MemorySpaceUsed": 0,
                             "LoggerStatus": 0, "HemisphereStatus": 0}),
            ("VBOX_GNSS_4", {"BrakeTriggerDistance": 0, "LongitudinalAccelG": -0.2,
                             "LateralAccelG": 0.3}),
        ]
        tx.send(can.Message(arbitration_id=0x123, data=bytes(8), is_extended_id=False))  # filtered
        for name, values in frames:
            frame_id, data = encode_frame(db, name, values)
            tx.send(can.Message(arbitration_id=frame_id, data=data, is_extended_id=False))
        fix, s = out.get(timeout=2), out.get(timeout=2)
    assert isinstance(fix, GnssFix) and fix.latitude_deg == pytest.approx(50.0)
    assert fix.longitude_deg == pytest.approx(10.0) and fix.altitude_m == pytest.approx(80)
    assert fix.time_of_day_s == pytest.approx(3600.5) and fix.satellites == 11
    assert isinstance(s, GnssMotion)
    assert s.speed_mps == pytest.approx(5 * KN)
    assert s.course_rad == pytest.approx(math.pi)
    assert s.accel_x_mps2 == pytest.approx(-0.2 * G)
    assert abs(s.stamp_s - time.time()) < 5
    assert out.empty()
