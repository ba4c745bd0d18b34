"""Vibrating-wire collector of the VTN-416 kind over Modbus RTU or TCP (pymodbus 3.16 client).

Seed 000 (section on the field test, Figure 13) reads its earth-pressure gauges through a
VTN-416 collector (up to 32 vibrating-wire and 32 temperature channels, RS485, "industrial
MODBUS") every 40 ms. The vendor register map is not public, so this module defines and
documents its own; configure the collector (or a gateway) to present it, or adapt the map.

Register map, version 1 -- input registers (function 0x04), 0-based addresses, 16-bit words:

=========================  ===============================================================
address                    content
=========================  ===============================================================
0                          map version, = 1
1                          number of channels the collector scans, 1-32
2                          scan counter, +1 per completed scan (wraps at 65536)
3-15                       reserved, 0
16 + 4 (c - 1) + 0, + 1    channel c frequency, u32 in 0.01 Hz, high word first
16 + 4 (c - 1) + 2         channel c temperature, s16 in 0.1 degC; 0x8000 = no thermistor
16 + 4 (c - 1) + 3         channel c status bits 0-4 (:class:`ChannelStatus`); others 0
=========================  ===============================================================

Channels are numbered from 1. A scan is read in blocks of at most 125 registers (Modbus
limit), a single request for up to 27 channels. Output per channel: channel, frequency_hz,
temperature_c, status; frequency_hz is NaN when the status flags a wire, signal or range fault,
temperature_c is NaN without a thermistor reading. A temperature outside the thermistor range
:data:`TEMPERATURE_RANGE_C` is a thermistor fault (a register 0x8001 would read -3276.7 degC and
spoil the temperature correction of the stress). Conversion of frequency to stress (seed 000
eq. 22) is done in :mod:`soilcomp_ros.physics.gauge`, not here.

:class:`Vtn416Reader` follows the scan counter of its collector (:mod:`.counters`): a scan read
again is skipped, a counter that goes back or jumps ahead by more than ``max_counter_step`` is
reported as a ``SEQUENCE`` record instead of the scan, until the next scan confirms the new
count (a restarted collector loses one scan).
"""

from __future__ import annotations

import math
import time
from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from enum import IntFlag
from typing import Any

from pymodbus.client.base import ModbusBaseSyncClient

from .counters import CounterStep, RollingCounter
from .reader import Sink, ThreadedReader, guarded
from .records import ErrorKind, ProtocolError

SOURCE = "vtn416_modbus"
MAP_VERSION = 1
HEADER_REGISTERS = 16
REGISTERS_PER_CHANNEL = 4
MAX_CHANNELS = 32
MAX_REGISTERS_PER_READ = 125
TEMPERATURE_NOT_AVAILABLE = 0x8000
FREQUENCY_LSB_HZ = 0.01
TEMPERATURE_LSB_C = 0.1
TEMPERATURE_RANGE_C = (-50.0, 150.0)  # thermistors of vibrating-wire gauges, degC
COUNTER_MODULUS = 0x10000


class ChannelStatus(IntFlag):
    """Status bits of one channel.

    The decoder also sets bit 3 for a missing or out-of-range temperature and bit 4 for a
    frequency outside the gauges' band.
    """

    OK = 0
    OPEN_WIRE = 1
    SHORT_WIRE = 2
    NO_SIGNAL = 4
    THERMISTOR_FAULT = 8
    FREQUENCY_OUT_OF_RANGE = 16


DEFINED_STATUS_BITS = 0x1F
FREQUENCY_FAULTS = (
    ChannelStatus.OPEN_WIRE
    | ChannelStatus.SHORT_WIRE
    | ChannelStatus.NO_SIGNAL
    | ChannelStatus.FREQUENCY_OUT_OF_RANGE
)


@dataclass(frozen=True)
class GaugeChannelReading:
    """One vibrating-wire channel.

    Attributes
    ----------
    channel : int
        Channel number, from 1.
    frequency_hz : float
        Resonant frequency of the wire, Hz; NaN when ``status`` has a frequency fault.
    temperature_c : float
        Gauge temperature, degC, inside :data:`TEMPERATURE_RANGE_C`; NaN when ``status`` has
        ``THERMISTOR_FAULT``.
    status : ChannelStatus
        Fault flags; ``ChannelStatus.OK`` when healthy.
    """

    channel: int
    frequency_hz: float
    temperature_c: float
    status: ChannelStatus

    @property
    def ok(self) -> bool:
        """True when the frequency is usable."""
        return not self.status & FREQUENCY_FAULTS


@dataclass(frozen=True)
class GaugeScan:
    """All channels of one collector scan: stamp_s (s, POSIX), source, device_id, counter."""

    stamp_s: float
    source: str
    device_id: int
    scan_counter: int
    channels: tuple[GaugeChannelReading, ...]


class Vtn416RegisterMap:
    """Encode and decode the documented register map for a given channel count.

    Parameters
    ----------
    channels : int
        Channels to read, 1-32.
    min_frequency_hz, max_frequency_hz : float, optional
        Valid frequency band of the gauges, Hz; readings outside get FREQUENCY_OUT_OF_RANGE.
    """

    def __init__(
        self, channels: int, *, min_frequency_hz: float = 300.0, max_frequency_hz: float = 7000.0
    ) -> None:
        if not (isinstance(channels, int) and 1 <= channels <= MAX_CHANNELS):
            raise ValueError(f"channels must be an int in 1..{MAX_CHANNELS}, got {channels!r}")
        if not 0 <= min_frequency_hz < max_frequency_hz:
            raise ValueError(
                f"need 0 <= min_frequency_hz < max_frequency_hz, got "
                f"{min_frequency_hz!r}, {max_frequency_hz!r}"
            )
        self.channels = channels
        self.min_frequency_hz = min_frequency_hz
        self.max_frequency_hz = max_frequency_hz
        self.register_count = HEADER_REGISTERS + REGISTERS_PER_CHANNEL * channels

    def read_blocks(self) -> list[tuple[int, int]]:
        """(address, count) requests covering the map, each at most 125 registers."""
        step = MAX_REGISTERS_PER_READ - MAX_REGISTERS_PER_READ % REGISTERS_PER_CHANNEL
        return [
            (start, min(step, self.register_count - start))
            for start in range(0, self.register_count, step)
        ]

    def encode(self, readings: Sequence[GaugeChannelReading], scan_counter: int = 0) -> list[int]:
        """Return the registers a collector would present for ``readings`` (simulators, tests).

        Parameters
        ----------
        readings : sequence of GaugeChannelReading
            One per channel, in channel order; NaN temperature encodes as 0x8000, NaN
            frequency as 0.
        scan_counter : int, optional
            Scan counter value, wrapped to 16 bits.

        Returns
        -------
        list of int
            ``register_count`` register values.
        """
        if len(readings) != self.channels:
            raise ValueError(f"readings must have {self.channels} entries, got {len(readings)}")
        registers = [MAP_VERSION, self.channels, scan_counter & 0xFFFF]
        registers += [0] * (HEADER_REGISTERS - len(registers))
        for reading in readings:
            frequency = 0.0 if math.isnan(reading.frequency_hz) else reading.frequency_hz
            raw_f = round(frequency / FREQUENCY_LSB_HZ)
            if not 0 <= raw_f <= 0xFFFFFFFF:
                raise ValueError(f"frequency_hz out of the u32 range: {reading.frequency_hz!r}")
            if math.isnan(reading.temperature_c):
                raw_t = TEMPERATURE_NOT_AVAILABLE
            else:
                raw_t = round(reading.temperature_c / TEMPERATURE_LSB_C)
                if not -0x7FFF <= raw_t <= 0x7FFF:
                    raise ValueError(f"temperature_c out of range: {reading.temperature_c!r}")
                raw_t &= 0xFFFF
            registers += [raw_f >> 16, raw_f & 0xFFFF, raw_t, int(reading.status)]
        return registers

    def decode(
        self, registers: Sequence[int], stamp_s: float, *, device_id: int = 1
    ) -> GaugeScan | ProtocolError:
        """Decode one scan.

        Parameters
        ----------
        registers : sequence of int
            ``register_count`` input registers read from address 0.
        stamp_s : float
            Reception time, s (POSIX).
        device_id : int, optional
            Modbus device id the registers came from.

        Returns
        -------
        GaugeScan or ProtocolError
            The channels, or why the block was rejected.
        """
        if len(registers) != self.register_count:
            return ProtocolError(stamp_s, SOURCE, ErrorKind.TRUNCATED,
                                 f"{len(registers)} of {self.register_count} registers")
        if any(not 0 <= r <= 0xFFFF for r in registers):
            return ProtocolError(stamp_s, SOURCE, ErrorKind.MALFORMED, "register outside 0..65535")
        version, device_channels, counter = registers[0], registers[1], registers[2]
        if version != MAP_VERSION:
            return ProtocolError(stamp_s, SOURCE, ErrorKind.MALFORMED,
                                 f"map version={version}, expected {MAP_VERSION}")
        if not self.channels <= device_channels <= MAX_CHANNELS:
            return ProtocolError(stamp_s, SOURCE, ErrorKind.MALFORMED,
                                 f"collector scans {device_channels} channels, "
                                 f"{self.channels} configured, at most {MAX_CHANNELS}")
        for c in range(1, self.channels + 1):
            status = registers[HEADER_REGISTERS + REGISTERS_PER_CHANNEL * (c - 1) + 3]
            if status & ~DEFINED_STATUS_BITS:
                return ProtocolError(stamp_s, SOURCE, ErrorKind.MALFORMED,
                                     f"channel {c} status 0x{status:04X} sets undefined bits")
        channels = tuple(
            self._channel(c, registers[HEADER_REGISTERS + REGISTERS_PER_CHANNEL * (c - 1):])
            for c in range(1, self.channels + 1)
        )
        return GaugeScan(stamp_s, SOURCE, device_id, counter, channels)

    def _channel(self, channel: int, block: Sequence[int]) -> GaugeChannelReading:
        frequency = ((block[0] << 16) | block[1]) * FREQUENCY_LSB_HZ
        status = ChannelStatus(block[3])
        signed = block[2] - 0x10000 if block[2] & 0x8000 else block[2]
        temperature = signed * TEMPERATURE_LSB_C
        low, high = TEMPERATURE_RANGE_C
        if block[2] == TEMPERATURE_NOT_AVAILABLE or not low <= temperature <= high:
            status |= ChannelStatus.THERMISTOR_FAULT
        if status & ChannelStatus.THERMISTOR_FAULT:
            temperature = math.nan
        if not status & FREQUENCY_FAULTS and not (
            self.min_frequency_hz <= frequency <= self.max_frequency_hz
        ):
            status |= ChannelStatus.FREQUENCY_OUT_OF_RANGE
        if status & FREQUENCY_FAULTS:
            frequency = math.nan
        return GaugeChannelReading(channel, frequency, temperature, status)


class Vtn416Reader(ThreadedReader):
    """Poll a collector every ``period_s`` in a thread and deliver :class:`GaugeScan` records.

    Parameters
    ----------
    client : pymodbus sync client
        ``ModbusTcpClient`` or ``ModbusSerialClient`` (RTU); connected on first use.
    sink : callable or queue.Queue
        Receives scans and error records.
    register_map : Vtn416RegisterMap
        Map with the configured channel count.
    device_id : int, optional
        Modbus device (slave) id, 1-247.
    period_s : float, optional
        Poll period, s (seed 000 sampled every 0.04 s).
    skip_repeated : bool, optional
        Deliver nothing when the scan counter has not moved since the previous poll.
    max_counter_step : int, optional
        Largest advance of the scan counter between two scans read (scans the collector made
        in between) that passes without a ``SEQUENCE`` report; 25 is 1 s of 40 ms scans.
    """

    def __init__(
        self,
        client: ModbusBaseSyncClient,
        sink: Sink,
        *,
        register_map: Vtn416RegisterMap,
        device_id: int = 1,
        period_s: float = 0.04,
        skip_repeated: bool = True,
        max_counter_step: int = 25,
    ) -> None:
        super().__init__(sink, source=SOURCE)
        if not 1 <= device_id <= 247:
            raise ValueError(f"device_id must be in 1..247, got {device_id!r}")
        if not period_s > 0:
            raise ValueError(f"period_s must be > 0, got {period_s!r}")
        self._client = client
        self._map = register_map
        self._device_id = device_id
        self._period_s = period_s
        self._skip_repeated = skip_repeated
        try:
            self._counter = RollingCounter(modulus=COUNTER_MODULUS, max_step=max_counter_step)
        except ValueError as exc:
            raise ValueError(f"max_counter_step: {exc}") from None
        self._next_poll = time.monotonic()

    def read_once(self) -> Iterable[Any]:
        """Wait for the next poll time, read one scan and return it (or an error record)."""
        self._stop.wait(max(0.0, self._next_poll - time.monotonic()))
        self._next_poll = max(self._next_poll + self._period_s, time.monotonic())
        if self._stop.is_set():
            return []
        if not self._client.connected and not self._client.connect():
            raise ConnectionError(f"cannot connect to {self._client}")
        registers: list[int] = []
        for address, count in self._map.read_blocks():
            response = self._client.read_input_registers(
                address, count=count, device_id=self._device_id
            )
            if response.isError():
                return [ProtocolError(
                    time.time(), SOURCE, ErrorKind.DEVICE,
                    f"device_id={self._device_id} address={address}: "
                    f"exception code {getattr(response, 'exception_code', '?')}",
                )]
            registers += response.registers
        stamp_s = time.time()
        (scan,) = guarded(
            lambda: (self._map.decode(registers, stamp_s, device_id=self._device_id),),
            stamp_s=stamp_s, source=SOURCE, raw=str(registers))
        if not isinstance(scan, GaugeScan):
            return [scan]
        last = self._counter.last
        step = self._counter.step(scan.scan_counter)
        if step is CounterStep.REPEATED:  # read again, or the refused scan read again
            read_again = scan.scan_counter == last
            return [scan] if read_again and not self._skip_repeated else []
        if step is CounterStep.NEXT:
            return [scan]
        how = "went back" if step is CounterStep.BACKWARD else "jumped"
        return [ProtocolError(stamp_s, SOURCE, ErrorKind.SEQUENCE,
                              f"device_id={self._device_id}: scan counter {how} from {last} to "
                              f"{scan.scan_counter}; scan refused until the next one confirms it")]

    def failed(self) -> None:
        """Forget the scan counter: a collector back from a failure may count anew."""
        self._counter.reset()

    def close(self) -> None:
        """Close the Modbus connection."""
        self._client.close()
