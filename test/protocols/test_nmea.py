"""NMEA 0183 RMC/VTG/$PACC decoding, and a pty as the serial line."""

import math
import os
import queue
from functools import reduce

import pytest

from soilcomp_ros.protocols.nmea import NmeaDecoder, NmeaSerialReader
from soilcomp_ros.protocols.records import ErrorKind, GnssMotion, ImuSample, ProtocolError

G = 9.80665
KN = 1852 / 3600


def sentence(body):
    """Frame ``body`` as $body*hh with the NMEA XOR checksum."""
    return f"${body}*{reduce(lambda a, c: a ^ ord(c), body, 0):02X}"


RMC = sentence("GPRMC,061831.50,A,2236.9152,N,11403.2422,W,10.00,045.0,130214,,,A")
VTG = sentence("GPVTG,309.62,T,,M,0.13,N,0.24,K,A")
PACC = "$PACC,0.04,-0.08,1.14,1.15*31"  # the documented CTM-200 example, checksum included


def test_published_pacc_example_checksum_is_right():
    assert sentence("PACC,0.04,-0.08,1.14,1.15") == PACC


def test_rmc_golden():
    s = NmeaDecoder().decode(RMC, 7.0)
    assert isinstance(s, GnssMotion)
    assert s.speed_mps == pytest.approx(10 * KN)
    assert s.course_rad == pytest.approx(math.radians(45))
    assert s.time_of_day_s == pytest.approx(6 * 3600 + 18 * 60 + 31.5)
    assert s.latitude_deg == pytest.approx(22 + 36.9152 / 60)
    assert s.longitude_deg == pytest.approx(-(114 + 3.2422 / 60))
    assert (s.stamp_s, s.source) == (7.0, "nmea")


def test_vtg_uses_kmh_and_course():
    s = NmeaDecoder().decode(VTG.encode() + b"\r\n", 0.0)
    assert s.speed_mps == pytest.approx(0.24 / 3.6)
    assert s.course_rad == pytest.approx(math.radians(309.62))
    s = NmeaDecoder().decode(sentence("GPVTG,,T,,M,2.0,N,,K,A"), 0.0)
    assert s.speed_mps == pytest.approx(2 * KN) and s.course_rad is None


def test_pacc_acceleration_in_mps2():
    s = NmeaDecoder().decode(PACC, 0.0)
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
    err = NmeaDecoder().decode(line, 1.5)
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
    err = NmeaDecoder().decode(sentence(RMC_FIELDS.format(**{**RMC_OK, field: value})), 2.0)
    assert isinstance(err, ProtocolError), err
    assert err.kind is kind and err.stamp_s == 2.0


def test_rmc_position_at_the_limits():
    s = NmeaDecoder().decode(
        sentence(RMC_FIELDS.format(time="235960.99", lat="9000.000", ns="S", lon="18000.0",
                                   ew="E")), 0.0)
    assert (s.latitude_deg, s.longitude_deg) == (-90.0, 180.0)
    assert s.time_of_day_s == pytest.approx(86400.99)  # a leap second


def test_unused_sentences_and_blank_lines_are_ignored():
    d = NmeaDecoder()
    assert d.decode(sentence("GPGGA,061831.000,2236.9152,N,11403.2422,E,1,07,1.1,144.0,M,,M,,"),
                    0) is None
    assert d.decode("\r\n", 0) is None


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
        got = [out.get(timeout=2) for _ in range(4)]
    rmc, vtg, bad, acc = got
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
        got = [out.get(timeout=2) for _ in chunk]
        with pytest.raises(queue.Empty):
            out.get(timeout=0.2)
    kinds = [type(r).__name__ for r in got]
    assert kinds == ["GnssMotion", "GnssMotion", "ProtocolError", "ImuSample", "GnssMotion",
                     "GnssMotion"]
    assert got[2].kind is ErrorKind.MALFORMED and "0618x1.50" in got[2].detail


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
        rmc, err, vtg = (out.get(timeout=2) for _ in range(3))
        assert reader.running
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
        os.write(master, f"{RMC}\r\n".encode())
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
