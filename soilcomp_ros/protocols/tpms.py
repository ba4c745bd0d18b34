"""Tire inflation pressure over CAN: the project TPMS frame of ``dbc/soilcomp_sensors.dbc``.

Wire format (ours, documented in the DBC; Motorola byte order, id 0x4F0, one frame per tire
and update):

====  ===========================================================================
byte  content
====  ===========================================================================
1     tire index, 0-15 (the node maps it to a running-gear name from config/)
2-3   gauge inflation pressure, u16, 100 Pa per bit; 0xFFFF = not available
4     tire air temperature, u8, 1 degC per bit, offset -50 degC; 0xFF = not available
5     status: bit 0 sensor fault, bit 1 low battery, bit 2 rapid leak
6     rolling counter, 0-255
7     reserved
8     XOR of bytes 1-7
====  ===========================================================================

A sensor-fault flag or a not-available pressure yields a :class:`ProtocolError`; a missing
temperature only leaves ``temperature_c`` None. Pressures are SI Pa (gauge).
"""

from __future__ import annotations

from dataclasses import dataclass

from .dbc import decode_frame, load_dbc, unknown_frame
from .records import ErrorKind, ProtocolError

SOURCE = "tpms_can"
TPMS_FRAME_ID = 0x4F0


@dataclass(frozen=True)
class TirePressureSample:
    """Inflation pressure of one tire.

    Attributes
    ----------
    stamp_s : float
        Reception time, s (POSIX).
    source : str
        ``"tpms_can"``.
    tire_index : int
        Tire position index from the frame, 0-15.
    pressure_pa : float
        Gauge inflation pressure, Pa.
    temperature_c : float or None
        Tire air temperature, degC, None when not available.
    low_battery, rapid_leak : bool
        Warning flags from the sensor.
    counter : int
        Rolling counter of the sensor, 0-255.
    """

    stamp_s: float
    source: str
    tire_index: int
    pressure_pa: float
    temperature_c: float | None
    low_battery: bool
    rapid_leak: bool
    counter: int


class TpmsDecoder:
    """Decode TPMS frames into :class:`TirePressureSample` records."""

    frame_ids = frozenset({TPMS_FRAME_ID})

    def __init__(self) -> None:
        self._db = load_dbc("soilcomp_sensors")

    def decode(
        self, frame_id: int, data: bytes, stamp_s: float, *, extended_id: bool = False
    ) -> tuple[TirePressureSample | ProtocolError]:
        """Decode one frame.

        Parameters
        ----------
        frame_id : int
            Arbitration id (0x4F0).
        data : bytes
            8-byte payload.
        stamp_s : float
            Reception time, s (POSIX).
        extended_id : bool, optional
            The frame came with a 29-bit identifier (not a TPMS frame).

        Returns
        -------
        tuple of one TirePressureSample or ProtocolError
            The sample, or why the frame was rejected.
        """
        return (self._record(frame_id, bytes(data), stamp_s, extended_id),)

    def _record(
        self, frame_id: int, data: bytes, stamp_s: float, extended_id: bool
    ) -> TirePressureSample | ProtocolError:
        if frame_id != TPMS_FRAME_ID:
            return unknown_frame(frame_id, data, stamp_s, SOURCE, extended_id)
        s = decode_frame(self._db, frame_id, data, stamp_s, SOURCE, extended_id=extended_id,
                         not_available=("Pressure", "Temperature"))
        if isinstance(s, ProtocolError):
            return s
        tire = int(s["TireIndex"])
        if s["SensorFault"]:
            return ProtocolError(stamp_s, SOURCE, ErrorKind.SENSOR_FAULT,
                                 f"tire_index={tire}: sensor fault flag", data)
        if s["Pressure"] is None:
            return ProtocolError(stamp_s, SOURCE, ErrorKind.NOT_AVAILABLE,
                                 f"tire_index={tire}: pressure not available", data)
        return TirePressureSample(
            stamp_s=stamp_s,
            source=SOURCE,
            tire_index=tire,
            pressure_pa=s["Pressure"],
            temperature_c=s["Temperature"],
            low_battery=bool(s["LowBattery"]),
            rapid_leak=bool(s["RapidLeak"]),
            counter=int(s["Counter"]),
        )
