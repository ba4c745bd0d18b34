"""Draft force at the hitch from two lower-link load pins over CAN (``dbc/soilcomp_sensors.dbc``).

Wire format (ours, documented in the DBC; Motorola byte order): left pin 0x4E0, right pin
0x4E1, same layout, forces on the tractor in the vehicle frame:

====  ===========================================================================
byte  content
====  ===========================================================================
1-3   horizontal force Fx, s24, 1 N per bit, + when the implement pulls rearward (draft)
4-6   vertical force Fz, s24, 1 N per bit, + when the implement pushes the hitch down
7     bit 0 overload, bit 1 sensor fault, bits 4-7 rolling counter
8     XOR of bytes 1-7
====  ===========================================================================

0x7FFFFF in a force field means not available. A force beyond the pin's rating
(``rated_force_n``, either sign) is refused for that pin, naming it: the pin's reading is
dropped, so no pair is formed with it (two readings beyond the rating of opposite sign would
otherwise sum to a plausible draft). Each pin frame is paired with the other pin's latest
frame when that one is at most ``max_skew_s`` older; the pair gives the draft force
Fx_left + Fx_right and the vertical hitch force Fz_left + Fz_right, N.
"""

from __future__ import annotations

from dataclasses import dataclass

from .dbc import decode_frame, load_dbc, unknown_frame
from .records import ErrorKind, ProtocolError, check_value

SOURCE = "load_pin_can"
LEFT_PIN_ID = 0x4E0
RIGHT_PIN_ID = 0x4E1
_SIDES = {LEFT_PIN_ID: "left", RIGHT_PIN_ID: "right"}


@dataclass(frozen=True)
class PinForce:
    """Latest reading of one load pin: stamp_s (s), force_x_n and force_z_n (N), overload."""

    stamp_s: float
    force_x_n: float
    force_z_n: float
    overload: bool


@dataclass(frozen=True)
class HitchForceSample:
    """Hitch force from a left/right load-pin pair.

    Attributes
    ----------
    stamp_s : float
        Reception time of the newer frame of the pair, s (POSIX).
    source : str
        ``"load_pin_can"``.
    left, right : PinForce
        The two pin readings.
    draft_force_n : float
        Total horizontal (draft) force, N, + rearward pull on the tractor.
    vertical_force_n : float
        Total vertical force, N, + downward on the hitch.
    overload : bool
        Either pin flagged overload (its value may be clipped).
    """

    stamp_s: float
    source: str
    left: PinForce
    right: PinForce
    draft_force_n: float
    vertical_force_n: float
    overload: bool


class LoadPinDecoder:
    """Pair left/right load-pin frames into :class:`HitchForceSample` records.

    Parameters
    ----------
    max_skew_s : float, optional
        Largest age difference of the two pin readings that may be combined, s.
    rated_force_n : float, optional
        Rated force of each pin along x and z, N; a reading beyond +-rated_force_n is refused.
    """

    frame_ids = frozenset(_SIDES)

    def __init__(self, *, max_skew_s: float = 0.05, rated_force_n: float = 200_000.0) -> None:
        if not max_skew_s > 0:
            raise ValueError(f"max_skew_s must be > 0, got {max_skew_s!r}")
        if not 0 < rated_force_n < float("inf"):
            raise ValueError(f"rated_force_n must be finite and > 0, got {rated_force_n!r}")
        self._db = load_dbc("soilcomp_sensors")
        self._max_skew_s = max_skew_s
        self._rated_force_n = rated_force_n
        self._latest: dict[str, PinForce] = {}

    def decode(
        self, frame_id: int, data: bytes, stamp_s: float, *, extended_id: bool = False
    ) -> tuple[HitchForceSample | ProtocolError, ...]:
        """Decode one pin frame and combine it with the other pin.

        Parameters
        ----------
        frame_id : int
            0x4E0 (left) or 0x4E1 (right).
        data : bytes
            8-byte payload.
        stamp_s : float
            Reception time, s (POSIX).
        extended_id : bool, optional
            The frame came with a 29-bit identifier (not a pin frame).

        Returns
        -------
        tuple of HitchForceSample or ProtocolError
            The pair, an error record (bad frame, sensor fault, force beyond the rating, other
            pin stale), or nothing while the other pin has not reported yet.
        """
        side = _SIDES.get(frame_id)
        if side is None:
            return (unknown_frame(frame_id, data, stamp_s, SOURCE, extended_id),)
        s = decode_frame(self._db, frame_id, data, stamp_s, SOURCE, extended_id=extended_id,
                         not_available=("ForceX", "ForceZ"))
        if isinstance(s, ProtocolError):
            return (s,)
        if s["SensorFault"]:
            self._latest.pop(side, None)
            return (ProtocolError(stamp_s, SOURCE, ErrorKind.SENSOR_FAULT,
                                  f"{side} pin: sensor fault flag", bytes(data)),)
        if s["ForceX"] is None or s["ForceZ"] is None:
            self._latest.pop(side, None)
            return (ProtocolError(stamp_s, SOURCE, ErrorKind.NOT_AVAILABLE,
                                  f"{side} pin: force not available", bytes(data)),)
        for axis in ("x", "z"):
            problem = check_value(f"{side} pin: force_{axis}_n", s[f"Force{axis.upper()}"],
                                  -self._rated_force_n, self._rated_force_n)
            if problem is not None:
                self._latest.pop(side, None)
                return (ProtocolError(stamp_s, SOURCE, *problem, bytes(data)),)
        self._latest[side] = PinForce(stamp_s, s["ForceX"], s["ForceZ"], bool(s["Overload"]))
        other = self._latest.get("right" if side == "left" else "left")
        if other is None:
            return ()
        if abs(stamp_s - other.stamp_s) > self._max_skew_s:
            return (ProtocolError(
                stamp_s, SOURCE, ErrorKind.STALE,
                f"other pin reading is {abs(stamp_s - other.stamp_s):.3f} s old "
                f"(> max_skew_s={self._max_skew_s})", bytes(data),
            ),)
        left, right = self._latest["left"], self._latest["right"]
        return (HitchForceSample(
            stamp_s=stamp_s, source=SOURCE, left=left, right=right,
            draft_force_n=left.force_x_n + right.force_x_n,
            vertical_force_n=left.force_z_n + right.force_z_n,
            overload=left.overload or right.overload,
        ),)
