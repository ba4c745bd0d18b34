"""NMEA 0183 GGA/RMC/VTG/$PACC decoding, and a pty as the serial line."""

import math
import os
import queue
from datetime import UTC, datetime
from functools import reduce

import pytest

from soilcomp_ros.protocols.nmea import NmeaDecoder, NmeaSerialReader
from soilcomp_ros.protocols.records import (
    ErrorKind,
    FixQuality,
    GnssFix,
    GnssMotion,
    ImuSample,
    ProtocolError,
)

from .conftest import one

G = 9.80665
KN = 1852 / 3600


def sentence(body):
    """Frame ``body`` as $body*hh with the NMEA XOR checksum."""
    return f"${body}*{reduce(lambda a, c: a ^ ord(c), body, 0):02X}"


RMC = sentence("GPRMC,061831.50,A,2236.9152,N,11403.2422,W,10.00,045.0,130214,,,A")
VTG = sentence("GPVTG,309.62,T,,M,0.13,N,0.24,K,A")
# the GGA example of the NMEA 0183 standard's commentary (gpsd's "NMEA revealed")
GGA = sentence("GPGGA,123519,4807.038,N,01131.000,E,1,08,0.9,545.4,M,46.9,M,,")
PACC = "$PACC,0.04,-0.08,1.14,1.15*31"  # the documented CTM-200 example, checksum included


def test_published_pacc_example_checksum_is_right():
    assert sentence("PACC,0.04,-0.08,1.14,1.15") == PACC


def test_rmc_golden_gives_a_fix_and_a_motion():
    fix, s = NmeaDecoder().decode(RMC, 7.0)
    assert isinstance(s, GnssMotion)
    assert s.speed_mps == pytest.approx(10 * KN)
    assert s.course_rad == pytest.approx(math.radians(45))
    assert (s.stamp_s, s.source) == (7.0, "nmea")
    assert isinstance(fix, GnssFix) and (fix.stamp_s, fix.source) == (7.0, "nmea")
    assert fix.time_of_day_s == pytest.approx(6 * 3600 + 18 * 60 + 31.5)
    assert fix.utc_s == pytest.approx(datetime(2014, 2, 13, 6, 18, 31, 500000, UTC).timestamp())
    assert fix.latitude_deg == pytest.approx(22 + 36.9152 / 60)
    assert fix.longitude_deg == pytest.approx(-(114 + 3.2422 / 60))
    assert fix.quality is FixQuality.GPS  # mode A
    assert (fix.altitude_m, fix.satellites, fix.hdop) == (None, None, None)


def test_rmc_before_nmea_2_3_has_no_mode_and_a_20th_century_date():
    fix, _ = NmeaDecoder().decode(
        sentence("GPRMC,225446,A,4916.45,N,12311.12,W,000.5,054.7,191194,020.3,E"), 0.0)
    assert fix.quality is None
    assert fix.utc_s == datetime(1994, 11, 19, 22, 54, 46, tzinfo=UTC).timestamp()
    assert (fix.latitude_deg, fix.longitude_deg) == pytest.approx(
        (49 + 16.45 / 60, -(123 + 11.12 / 60)))


def test_gga_golden():
    fix = one(NmeaDecoder().decode(GGA, 3.0))
    assert isinstance(fix, GnssFix)
    assert fix.latitude_deg == pytest.approx(48 + 7.038 / 60)
    assert fix.longitude_deg == pytest.approx(11 + 31 / 60)
    assert fix.altitude_m == pytest.approx(545.4 + 46.9)  # above the ellipsoid
    assert (fix.quality, fix.satellites, fix.hdop) == (FixQuality.GPS, 8, pytest.approx(0.9))
    assert fix.time_of_day_s == 12 * 3600 + 35 * 60 + 19
    assert fix.utc_s is None and fix.stamp_s == 3.0


def test_gga_rtk_fix_without_geoid_separation_has_no_altitude():
    fix = one(NmeaDecoder().decode(
        sentence("GNGGA,001043.00,4404.14036,N,12118.85961,W,4,12,0.98,1113.0,M,,M,01,0000"),
        0.0))
    assert fix.quality is FixQuality.RTK_FIXED and fix.quality.nav_sat_status == 2
    assert fix.altitude_m is None and fix.satellites == 12


@pytest.mark.parametrize(
    ("body", "kind", "words"),
    [
        ("GPGGA,123519,4807.038,N,01131.000,E,0,00,99.99,,,,,,", ErrorKind.NO_FIX, "quality=0"),
        ("GPGGA,123519,4807.038,N,01131.000,E,X,08,0.9,545.4,M,46.9,M,,", ErrorKind.MALFORMED,
         "quality='X'"),
        ("GPGGA,123519,4807.038,N,01131.000,E,10,08,0.9,545.4,M,46.9,M,,",
         ErrorKind.OUT_OF_RANGE, "quality=10"),
        ("GPGGA,123519,4807.038,N,01131.000,E,,08,0.9,545.4,M,46.9,M,,", ErrorKind.MALFORMED,
         "without fix quality"),
        ("GPGGA,123519,,,,,1,08,0.9,545.4,M,46.9,M,,", ErrorKind.MALFORMED, "without position"),
        ("GPGGA,123519,9107.038,N,01131.000,E,1,08,0.9,545.4,M,46.9,M,,", ErrorKind.OUT_OF_RANGE,
         "latitude"),
        ("GPGGA,123519,4807.038,N,18031.000,W,1,08,0.9,545.4,M,46.9,M,,", ErrorKind.OUT_OF_RANGE,
         "longitude"),
        ("GPGGA,123519,4807.038,N,01131.000,E,1,08,0.9,54540.0,M,46.9,M,,",
         ErrorKind.OUT_OF_RANGE, "altitude_m"),
        ("GPGGA,123519,4807.038,N,01131.000,E,1,08,0.9,545.4,F,46.9,M,,", ErrorKind.MALFORMED,
         "unit='F'"),
        ("GPGGA,123519,4807.038,N,01131.000,E,1,8.5,0.9,545.4,M,46.9,M,,", ErrorKind.MALFORMED,
         "satellites"),
        ("GPGGA,123519,4807.038,N,01131.000,E,1,100,0.9,545.4,M,46.9,M,,", ErrorKind.OUT_OF_RANGE,
         "satellites"),
        ("GPGGA,123519,4807.038,N,01131.000,E,1,08,-0.9,545.4,M,46.9,M,,", ErrorKind.OUT_OF_RANGE,
         "hdop"),
        ("GPGGA,1235,4807.038,N,01131.000,E,1,08,0.9,545.4,M,46.9,M,,", ErrorKind.MALFORMED,
         "GGA time"),
        ("GPRMC,061831.50,A,2236.9152,N,11403.2422,W,10.00,045.0,130214,,,N", ErrorKind.NO_FIX,
         "mode='N'"),
        ("GPRMC,061831.50,A,2236.9152,N,11403.2422,W,10.00,045.0,130214,,,Q", ErrorKind.MALFORMED,
         "mode='Q'"),
        ("GPRMC,061831.50,X,2236.9152,N,11403.2422,W,10.00,045.0,130214,,,A", ErrorKind.MALFORMED,
         "status='X'"),
        ("GPRMC,061831.50,A,,,,,10.00,045.0,130214,,,A", ErrorKind.MALFORMED, "without position"),
        ("GPRMC,061831.50,A,2236.9152,N,11403.2422,W,10.00,045.0,300214,,,A",
         ErrorKind.MALFORMED, "date='300214'"),  # 30 February
        ("GPRMC,061831.50,A,2236.9152,N,11403.2422,W,10.00,045.0,1302,,,A", ErrorKind.MALFORMED,
         "date"),
        ("GPVTG,309.62,T,,M,0.13,N,0.24,K,Z", ErrorKind.MALFORMED, "mode='Z'"),
    ],
)
def test_bad_position_sentences_are_error_records(body, kind, words):
    err = one(NmeaDecoder().decode(sentence(body), 2.0))
    assert isinstance(err, ProtocolError) and err.kind is kind, err
    assert words in err.detail


def test_vtg_uses_kmh_and_course():
    s = one(NmeaDecoder().decode(VTG.encode() + b"\r\n", 0.0))
    assert s.speed_mps == pytest.approx(0.24 / 3.6)
    assert s.course_rad == pytest.approx(math.radians(309.62))
    s = one(NmeaDecoder().decode(sentence("GPVTG,,T,,M,2.0,N,,K,A"), 0.0))
    assert s.speed_mps == pytest.approx(2 * KN) and s.course_rad is None


def test_pacc_acceleration_in_mps2():
    s = one(NmeaDecoder().decode(PACC, 0.0))
    assert isinstance(s, ImuSample)
    assert (s.accel_x_mps2, s.accel_y_mps2, s.accel_z_mps2) == pytest.approx(
        (0.04 * G, -0.08 * G, 1.14 * G))


@pytest.mark.parametrize(
    ("line", "kind"),
    [
        (RMC[:-2] + "00", ErrorKind.CHECKSUM),
        (RMC.split("*")[0], ErrorKind.CHECKSUM),  # checksum missing
        ("garbage", ErrorKind.MALFORMED),
        (b"$GPRMC,\xff\xfe*00", ErrorKind.MALFORMED),
        (sentence("GPRMC,061831.50,V,,,,,,,130214,,,N"), ErrorKind.NO_FIX),
        (sentence("GPVTG,,T,,M,,N,,K,N"), ErrorKind.NO_FIX),
        (sentence("GPRMC,061831.50,A,2236.9152,N,11403.2422,E,nan,,130214,,,A"),
         ErrorKind.MALFORMED),  # NMEA numbers are decimal digits
        (sentence("GPRMC,061831.50,A,2236.9152,N,11403.2422,E,1_0,,130214,,,A"),
         ErrorKind.MALFORMED),
        (sentence("GPRMC,061831.50,A,2236.9152,N,11403.2422,E,fast,,130214,,,A"),
         ErrorKind.MALFORMED),
        (sentence("GPRMC,061831.50,A,2236.9152,N,11403.2422,E,500.0,,130214,,,A"),
         ErrorKind.OUT_OF_RANGE),
        (sentence("GPVTG,400.0,T,,M,,N,5.0,K,A"), ErrorKind.OUT_OF_RANGE),
        (sentence("PACC,0.04,-0.08"), ErrorKind.MALFORMED),  # truncated
        (sentence("PACC,0.04,-0.08,99.0,99.0"), ErrorKind.OUT_OF_RANGE),
    ],
)
def test_bad_sentences_are_error_records(line, kind):
    err = one(NmeaDecoder().decode(line, 1.5))
    assert isinstance(err, ProtocolError)
    assert err.kind is kind and err.stamp_s == 1.5


RMC_FIELDS = "GPRMC,{time},A,{lat},{ns},{lon},{ew},10.00,045.0,130214,,,A"
RMC_OK = {"time": "061831.50", "lat": "2236.9152", "ns": "N", "lon": "11403.2422", "ew": "W"}


@pytest.mark.parametrize(
    ("field", "value", "kind"),
    [
        ("time", "0618x1.50", ErrorKind.MALFORMED),  # pynmea2 gives a str, not a time
        ("time", "256031.50", ErrorKind.MALFORMED),  # hour 25
        ("time", "066131", ErrorKind.MALFORMED),  # minute 61
        ("lat", "9536.9152", ErrorKind.OUT_OF_RANGE),  # 95.6 deg
        ("lat", "9000.0001", ErrorKind.OUT_OF_RANGE),
        ("lon", "18103.2422", ErrorKind.OUT_OF_RANGE),  # 181.05 deg
        ("lat", "2276.9152", ErrorKind.MALFORMED),  # 76 minutes
        ("lat", "22.5", ErrorKind.MALFORMED),  # no minutes
        ("lat", "2236.9152x", ErrorKind.MALFORMED),
        ("ns", "X", ErrorKind.MALFORMED),  # pynmea2 reads latitude 0
        ("ns", "", ErrorKind.MALFORMED),
        ("ew", "N", ErrorKind.MALFORMED),
    ],
)
def test_bad_rmc_time_and_position_are_error_records(field, value, kind):
    err = one(NmeaDecoder().decode(sentence(RMC_FIELDS.format(**{**RMC_OK, field: value})), 2.0))
    assert isinstance(err, ProtocolError), err
    assert err.kind is kind and err.stamp_s == 2.0


def test_rmc_position_at_the_limits():
    fix, _ = NmeaDecoder().decode(
        sentence(RMC_FIELDS.format(time="235960.99", lat="9000.000", ns="S", lon="18000.0",
                                   ew="E")), 0.0)
    assert (fix.latitude_deg, fix.longitude_deg) == (-90.0, 180.0)
    assert fix.time_of_day_s == pytest.approx(86400.99)  # a leap second


@pytest.mark.parametrize(
    ("line", "words"),
    [
        (GGA[1:], "not '$'"),  # pynmea2 takes a sentence without its '$'
        (GGA.replace("N", "\u039d"), "printable ASCII"),  # a Greek capital nu
        (GGA.replace(",E,", ",E\x00,"), "printable ASCII"),
        ("$" + "A" * 300, "longer than 256"),
        (bytearray(b"$\xb0GGA"), "non-ASCII"),
        (None, "neither text nor bytes"),
    ],
)
def test_sentences_outside_nmea_framing_are_malformed(line, words):
    err = one(NmeaDecoder().decode(line, 0.0))
    assert err.kind is ErrorKind.MALFORMED and words in err.detail


def test_unused_sentences_and_blank_lines_are_ignored():
    d = NmeaDecoder()
    assert d.decode(sentence("GPGSV,3,1,11,03,03,111,00,04,15,270,00,06,01,010,00,13,06,292,00"),
                    0) == ()
    assert d.decode("\r\n", 0) == ()


def test_bad_limit_is_value_error():
    with pytest.raises(ValueError, match="max_speed_mps"):
        NmeaDecoder(max_speed_mps=-1)


def test_pty_serial_line_end_to_end(pty_pair):
    master, path = pty_pair
    out = queue.Queue()
    with NmeaSerialReader(path, out, baudrate=38400):
        stream = f"{RMC}\r\n{VTG[:10]}".encode()  # second sentence split across writes
        os.write(master, stream)
        os.write(master, f"{VTG[10:]}\r\n{RMC[:-2]}00\r\n{PACC}\r\n".encode())
        got = [out.get(timeout=2) for _ in range(5)]
    fix, rmc, vtg, bad, acc = got
    assert isinstance(fix, GnssFix) and fix.latitude_deg == pytest.approx(22 + 36.9152 / 60)
    assert isinstance(rmc, GnssMotion) and rmc.speed_mps == pytest.approx(10 * KN)
    assert isinstance(vtg, GnssMotion) and vtg.speed_mps == pytest.approx(0.24 / 3.6)
    assert isinstance(bad, ProtocolError) and bad.kind is ErrorKind.CHECKSUM
    assert isinstance(acc, ImuSample) and acc.accel_z_mps2 == pytest.approx(1.14 * G)
    assert out.empty()


def test_a_bad_sentence_costs_no_good_sentence_of_its_chunk(pty_pair):
    master, path = pty_pair
    bad_time = sentence(RMC_FIELDS.format(**{**RMC_OK, "time": "0618x1.50"}))
    chunk = [RMC, VTG, bad_time, PACC, RMC, VTG]
    out = queue.Queue()
    with NmeaSerialReader(path, out):
        os.write(master, "".join(f"{line}\r\n" for line in chunk).encode())  # one read
        got = [out.get(timeout=2) for _ in range(8)]
        with pytest.raises(queue.Empty):
            out.get(timeout=0.2)
    kinds = [type(r).__name__ for r in got]
    assert kinds == ["GnssFix", "GnssMotion", "GnssMotion", "ProtocolError", "ImuSample",
                     "GnssFix", "GnssMotion", "GnssMotion"]
    assert got[3].kind is ErrorKind.MALFORMED and "0618x1.50" in got[3].detail


class _RaisingDecoder(NmeaDecoder):
    """A decoder with a bug on one sentence type: the reader must not take it for the port."""

    def decode(self, line, stamp_s):
        if b"PACC" in line:
            raise AttributeError("'str' object has no attribute 'hour'")
        return super().decode(line, stamp_s)


def test_a_decoder_exception_is_reported_for_its_line_alone(pty_pair):
    master, path = pty_pair
    out = queue.Queue()
    with NmeaSerialReader(path, out, decoder=_RaisingDecoder()) as reader:
        os.write(master, f"{RMC}\r\n{PACC}\r\n{VTG}\r\n".encode())
        fix, rmc, err, vtg = (out.get(timeout=2) for _ in range(4))
        assert reader.running
    assert isinstance(fix, GnssFix)
    assert isinstance(rmc, GnssMotion) and isinstance(vtg, GnssMotion)
    assert err.kind is ErrorKind.MALFORMED and "AttributeError" in err.detail
    assert b"PACC" in err.raw


def test_pty_runaway_line_is_reported_and_dropped(pty_pair):
    master, path = pty_pair
    out = queue.Queue()
    with NmeaSerialReader(path, out):
        os.write(master, b"x" * 300)
        os.write(master, f"\n{PACC}\r\n".encode())
        got = [out.get(timeout=2)]
        while not isinstance(got[-1], ImuSample):
            got.append(out.get(timeout=2))
    assert got[0].kind is ErrorKind.MALFORMED and "longer than 256" in got[0].detail
    assert all(isinstance(r, ProtocolError) for r in got[:-1])


def test_unplugged_port_is_opened_again_when_it_comes_back(tmp_path):
    link = tmp_path / "gnss"  # like a /dev/serial/by-id link that udev re-points
    master, slave = os.openpty()
    link.symlink_to(os.ttyname(slave))
    out = queue.Queue()
    with NmeaSerialReader(str(link), out, poll_s=0.02):
        os.write(master, f"{VTG}\r\n".encode())
        assert isinstance(out.get(timeout=2), GnssMotion)
        os.close(master)  # unplugged
        os.close(slave)
        assert out.get(timeout=2).kind is ErrorKind.TRANSPORT
        master, slave = os.openpty()  # plugged back in, maybe as another /dev/pts/N
        link.unlink()
        link.symlink_to(os.ttyname(slave))
        got = []
        while not any(isinstance(r, ImuSample) for r in got):
            os.write(master, f"{PACC}\r\n".encode())
            try:
                got.append(out.get(timeout=0.1))
            except queue.Empty:
                pass
            assert len(got) < 100, got
    os.close(master)
    os.close(slave)
    assert all(isinstance(r, ImuSample) or r.kind is ErrorKind.TRANSPORT for r in got)
