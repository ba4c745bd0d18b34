"""Checks of decoded GNSS fixes before they are used, and the heading of travel at standstill.

The decoders already refuse what the receiver itself marks invalid (GGA fix quality 0, RMC
status V, mode N, a VBOX with fewer than 3 satellites: ``NO_FIX`` records). The functions here
judge a :class:`~soilcomp_ros.protocols.records.GnssFix` that decoded well, for a bridge that
decides what to publish: each returns None when the fix passes, or the
:class:`~soilcomp_ros.protocols.records.ProtocolError` to report instead of it.

========================  ===============  ==================================================
check                     error kind       refuses
========================  ===============  ==================================================
:func:`check_solution`    ``NO_FIX``       a fix that is no satellite solution (dead
                                           reckoning, manual, simulation) or has fewer
                                           satellites than a 3-D solution needs
:func:`check_hdop`        ``POOR_FIX``     HDOP over a limit
:func:`check_jump`        ``JUMP``         a fix farther from the last accepted one than the
                                           vehicle can drive in the time between them
========================  ===============  ==================================================
"""

from __future__ import annotations

import math

from .records import ErrorKind, FixQuality, GnssFix, GnssMotion, ProtocolError

#: Mean Earth radius (IUGG), m: distances between fixes a few km apart are good to 0.5 %.
EARTH_RADIUS_M = 6_371_008.8
#: Fix qualities that are not a position measured from satellites.
NOT_A_SOLUTION = frozenset({FixQuality.NONE, FixQuality.ESTIMATED, FixQuality.MANUAL,
                            FixQuality.SIMULATION})


def distance_m(lat1_deg: float, lon1_deg: float, lat2_deg: float, lon2_deg: float) -> float:
    """Great-circle (haversine) distance between two WGS 84 positions in degrees, m."""
    phi1, phi2 = math.radians(lat1_deg), math.radians(lat2_deg)
    dphi, dlam = phi2 - phi1, math.radians(lon2_deg - lon1_deg)
    h = math.sin(dphi / 2) ** 2 + math.cos(phi1) * math.cos(phi2) * math.sin(dlam / 2) ** 2
    return 2.0 * EARTH_RADIUS_M * math.asin(min(1.0, math.sqrt(h)))


def _refused(fix: GnssFix, kind: ErrorKind, detail: str) -> ProtocolError:
    return ProtocolError(fix.stamp_s, fix.source, kind, detail)


def check_solution(fix: GnssFix, *, min_satellites: int = 4) -> ProtocolError | None:
    """Refuse a fix that is no satellite solution.

    Parameters
    ----------
    fix : GnssFix
        The fix to judge; an unknown quality or satellite count is not held against it.
    min_satellites : int, optional
        Fewest satellites accepted (4 for a 3-D solution).

    Returns
    -------
    ProtocolError or None
        A ``NO_FIX`` record naming the quality or the satellite count, or None.
    """
    if fix.quality in NOT_A_SOLUTION:
        return _refused(fix, ErrorKind.NO_FIX,
                        f"fix quality {fix.quality.name} is no satellite solution")
    if fix.satellites is not None and fix.satellites < min_satellites:
        return _refused(fix, ErrorKind.NO_FIX,
                        f"satellites={fix.satellites} < min_satellites={min_satellites}")
    return None


def check_hdop(fix: GnssFix, max_hdop: float) -> ProtocolError | None:
    """Refuse a fix whose HDOP is over ``max_hdop``; a fix without HDOP passes.

    Returns
    -------
    ProtocolError or None
        A ``POOR_FIX`` record naming the HDOP and the limit, or None.
    """
    if fix.hdop is not None and fix.hdop > max_hdop:
        return _refused(fix, ErrorKind.POOR_FIX, f"hdop={fix.hdop:g} > max_hdop={max_hdop:g}")
    return None


def check_jump(
    fix: GnssFix, last: GnssFix | None, *, max_speed_mps: float, tolerance_m: float = 5.0
) -> ProtocolError | None:
    """Refuse a fix that moved farther from ``last`` than the vehicle can drive.

    The allowed distance is ``max_speed_mps * |dt| + tolerance_m``, with dt the time between
    the two fixes' receptions (``stamp_s``) and ``tolerance_m`` the scatter of fixes of a
    standing receiver. A caller that compares with the last *accepted* fix alone never recovers
    from a bad first fix: it should also start afresh after an outage or when several fixes in
    a row agree with each other but not with ``last``.

    Parameters
    ----------
    fix : GnssFix
        The new fix.
    last : GnssFix or None
        The last accepted fix; None accepts any fix.
    max_speed_mps : float
        Fastest the vehicle drives, m/s.
    tolerance_m : float, optional
        Position scatter allowed on top, m.

    Returns
    -------
    ProtocolError or None
        A ``JUMP`` record with the distance, the time and the speed it would take, or None.
    """
    if last is None:
        return None
    dt = abs(fix.stamp_s - last.stamp_s)
    distance = distance_m(last.latitude_deg, last.longitude_deg, fix.latitude_deg,
                          fix.longitude_deg)
    if distance <= max_speed_mps * dt + tolerance_m:
        return None
    return _refused(fix, ErrorKind.JUMP,
                    f"fix {distance:.1f} m from the last accepted one after {dt:.2f} s: faster "
                    f"than max_speed_mps={max_speed_mps:g} (tolerance_m={tolerance_m:g})")


class HeadingHold:
    """The course of travel, held at its last value while the vehicle stands still.

    A receiver's course over ground is noise at walking pace and below; the course of a
    :class:`GnssMotion` is taken only when its speed is at least ``min_speed_mps``.

    Parameters
    ----------
    min_speed_mps : float, optional
        Slowest speed whose course is trusted, m/s.
    """

    def __init__(self, min_speed_mps: float = 0.5) -> None:
        if not min_speed_mps > 0:
            raise ValueError(f"min_speed_mps must be > 0, got {min_speed_mps!r}")
        self.min_speed_mps = min_speed_mps
        self.course_rad: float | None = None

    def update(self, motion: GnssMotion) -> float | None:
        """Take the course of ``motion`` if it moves fast enough; return the course held.

        Returns
        -------
        float or None
            Course of travel, rad clockwise from true north; None before the first motion.
        """
        moving = motion.speed_mps is not None and motion.speed_mps >= self.min_speed_mps
        if moving and motion.course_rad is not None:
            self.course_rad = motion.course_rad
        return self.course_rad
