"""Checks of decoded fixes (solution, HDOP, jumps) and the heading held at standstill."""

import math

import pytest

from soilcomp_ros.protocols.gnss import (
    EARTH_RADIUS_M,
    HeadingHold,
    check_hdop,
    check_jump,
    check_solution,
    distance_m,
)
from soilcomp_ros.protocols.records import ErrorKind, FixQuality, GnssFix, GnssMotion

MINUTE_M = EARTH_RADIUS_M * math.pi / (180 * 60)  # one minute of arc on the mean sphere


def fix(stamp_s=0.0, lat=52.0, lon=8.0, **fields):
    return GnssFix(stamp_s=stamp_s, source="nmea", latitude_deg=lat, longitude_deg=lon, **fields)


def test_distance_of_a_minute_of_latitude_and_of_longitude_at_60_deg():
    assert distance_m(0.0, 0.0, 1 / 60, 0.0) == pytest.approx(MINUTE_M, rel=1e-9)
    assert distance_m(60.0, 8.0, 60.0, 8 + 1 / 60) == pytest.approx(MINUTE_M / 2, rel=1e-4)
    assert distance_m(52.0, 8.0, 52.0, 8.0) == 0.0
    assert distance_m(0.0, 0.0, 0.0, 180.0) == pytest.approx(math.pi * EARTH_RADIUS_M)
    assert distance_m(0.0, 179.9999, 0.0, -179.9999) == pytest.approx(0.0002 * MINUTE_M * 60)


@pytest.mark.parametrize("quality", [FixQuality.ESTIMATED, FixQuality.MANUAL,
                                     FixQuality.SIMULATION, FixQuality.NONE])
def test_a_fix_that_is_no_satellite_solution_is_refused(quality):
    err = check_solution(fix(3.0, quality=quality, satellites=9))
    assert err.kind is ErrorKind.NO_FIX and quality.name in err.detail
    assert (err.stamp_s, err.source) == (3.0, "nmea")


def test_too_few_satellites_are_no_solution_and_unknowns_pass():
    err = check_solution(fix(quality=FixQuality.GPS, satellites=3))
    assert err.kind is ErrorKind.NO_FIX and "satellites=3 < min_satellites=4" in err.detail
    assert check_solution(fix(satellites=3), min_satellites=3) is None
    assert check_solution(fix(quality=FixQuality.RTK_FIXED, satellites=4)) is None
    assert check_solution(fix()) is None  # a VBOX sends neither quality nor HDOP


def test_hdop_over_the_limit_is_a_poor_fix():
    err = check_hdop(fix(hdop=2.5), max_hdop=2.0)
    assert err.kind is ErrorKind.POOR_FIX and "hdop=2.5 > max_hdop=2" in err.detail
    assert check_hdop(fix(hdop=2.0), max_hdop=2.0) is None
    assert check_hdop(fix(), max_hdop=2.0) is None


def test_a_fix_faster_than_the_vehicle_can_drive_is_a_jump():
    last = fix(10.0)
    one_minute_north = fix(11.0, lat=52.0 + 1 / 60)  # 1853 m in 1 s
    err = check_jump(one_minute_north, last, max_speed_mps=15.0)
    assert err.kind is ErrorKind.JUMP and err.stamp_s == 11.0
    assert f"{MINUTE_M:.1f} m" in err.detail and "after 1.00 s" in err.detail
    assert "max_speed_mps=15" in err.detail
    assert check_jump(fix(11.0 + 123.0, lat=52.0 + 1 / 60), last, max_speed_mps=15.0) is None
    assert check_jump(one_minute_north, None, max_speed_mps=15.0) is None


def test_jump_allows_speed_times_time_plus_the_tolerance():
    last = fix(0.0)
    metres = 15.0 * 0.1 + 5.0  # 10 Hz fixes at 15 m/s, 5 m scatter
    near = fix(0.1, lat=52.0 + 0.999 * metres / MINUTE_M / 60)
    far = fix(0.1, lat=52.0 + 1.001 * metres / MINUTE_M / 60)
    assert check_jump(near, last, max_speed_mps=15.0) is None
    assert check_jump(far, last, max_speed_mps=15.0).kind is ErrorKind.JUMP
    assert check_jump(far, last, max_speed_mps=15.0, tolerance_m=6.0) is None
    same_epoch = fix(0.0, lat=52.0 + 0.5 / MINUTE_M / 60)  # GGA and RMC of one read
    assert check_jump(same_epoch, last, max_speed_mps=15.0) is None


def motion(speed, course_deg):
    course = None if course_deg is None else math.radians(course_deg)
    return GnssMotion(stamp_s=0.0, source="nmea", speed_mps=speed, course_rad=course)


def test_heading_is_held_at_standstill():
    hold = HeadingHold(min_speed_mps=0.5)
    assert hold.update(motion(0.1, 90.0)) is None  # no motion yet
    assert hold.update(motion(2.0, 90.0)) == pytest.approx(math.pi / 2)
    assert hold.update(motion(0.2, 271.0)) == pytest.approx(math.pi / 2)  # stopped: noise
    assert hold.update(motion(None, 180.0)) == pytest.approx(math.pi / 2)
    assert hold.update(motion(3.0, None)) == pytest.approx(math.pi / 2)
    assert hold.update(motion(0.5, 180.0)) == pytest.approx(math.pi)
    with pytest.raises(ValueError, match="min_speed_mps"):
        HeadingHold(min_speed_mps=0.0)


def test_fix_quality_maps_to_navsatstatus():
    statuses = {q: q.nav_sat_status for q in FixQuality}
    assert statuses[FixQuality.NONE] == -1
    assert statuses[FixQuality.GPS] == statuses[FixQuality.PPS] == 0
    assert statuses[FixQuality.DGPS] == statuses[FixQuality.WAAS] == 1
    assert statuses[FixQuality.RTK_FIXED] == statuses[FixQuality.RTK_FLOAT] == 2
