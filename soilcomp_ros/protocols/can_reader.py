"""python-can transport: read frames from a bus and route them to frame decoders by id.

Any ``can.BusABC`` works (socketcan on the tractor, ``interface="virtual"`` in tests). With
``filter_ids`` (default) the bus is given acceptance filters for the decoders' ids, so other
traffic on a shared bus never reaches Python; without it, frames no decoder claims come back
as ``UNKNOWN_ID`` error records. CAN error frames become ``TRANSPORT`` records.
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from typing import Any, Protocol

import can

from .reader import Sink, ThreadedReader
from .records import ErrorKind, ProtocolError


class FrameDecoder(Protocol):
    """What :class:`CanReader` needs from a decoder."""

    frame_ids: frozenset[int]

    def decode(self, frame_id: int, data: bytes, stamp_s: float) -> Any:
        """Return a record, a ProtocolError or None for one frame."""


class CanReader(ThreadedReader):
    """Read a python-can bus in a thread and deliver decoded records to ``sink``.

    Parameters
    ----------
    bus : can.BusABC
        Open bus; the reader does not shut it down unless ``own_bus``.
    decoders : sequence of FrameDecoder
        Decoders with disjoint ``frame_ids``.
    sink : callable or queue.Queue
        Receives samples and error records.
    filter_ids : bool, optional
        Install acceptance filters for the decoders' ids on the bus.
    poll_s : float, optional
        Longest blocking receive, s (bounds the stop latency).
    own_bus : bool, optional
        Shut the bus down in :meth:`close`.
    """

    def __init__(
        self,
        bus: can.BusABC,
        decoders: Sequence[FrameDecoder],
        sink: Sink,
        *,
        filter_ids: bool = True,
        poll_s: float = 0.05,
        own_bus: bool = False,
    ) -> None:
        super().__init__(sink, source="can")
        if not decoders:
            raise ValueError("decoders must not be empty")
        if not poll_s > 0:
            raise ValueError(f"poll_s must be > 0, got {poll_s!r}")
        self._routes: dict[int, FrameDecoder] = {}
        for decoder in decoders:
            clash = self._routes.keys() & decoder.frame_ids
            if clash:
                raise ValueError(f"decoders claim the same frame ids: {sorted(clash)}")
            self._routes.update(dict.fromkeys(decoder.frame_ids, decoder))
        self._bus = bus
        self._poll_s = poll_s
        self._own_bus = own_bus
        if filter_ids:
            bus.set_filters([{"can_id": i, "can_mask": 0x1FFFFFFF} for i in sorted(self._routes)])

    def read_once(self) -> Iterable[Any]:
        """Receive at most one frame and return its decoded record, if any."""
        message = self._bus.recv(timeout=self._poll_s)
        if message is None or message.is_remote_frame:
            return []
        if message.is_error_frame:
            return [ProtocolError(message.timestamp, self.source, ErrorKind.TRANSPORT,
                                  "CAN error frame", bytes(message.data))]
        decoder = self._routes.get(message.arbitration_id)
        if decoder is None:
            return [ProtocolError(message.timestamp, self.source, ErrorKind.UNKNOWN_ID,
                                  f"frame_id=0x{message.arbitration_id:X}", bytes(message.data))]
        record = decoder.decode(message.arbitration_id, bytes(message.data), message.timestamp)
        return [] if record is None else [record]

    def close(self) -> None:
        """Shut the bus down when the reader owns it."""
        if self._own_bus:
            self._bus.shutdown()
