"""python-can transport: read frames from a bus and route them to frame decoders by id.

Any ``can.BusABC`` works (socketcan on the tractor, ``interface="virtual"`` in tests). The
decoders' ids are 11-bit (standard) identifiers; a 29-bit (extended) frame of the same number
is another frame, which the decoders refuse. With ``filter_ids`` (default) the bus is given
acceptance filters for the decoders' 11-bit ids, so other traffic on a shared bus never reaches
Python; without it, frames no decoder claims come back as ``UNKNOWN_ID`` error records. CAN
error frames become ``TRANSPORT`` records. A reader given a function that opens its bus opens it
again after the bus failed (a USB adapter unplugged).
"""

from __future__ import annotations

from collections.abc import Callable, Iterable, Sequence
from typing import Any, Protocol

import can

from .dbc import unknown_frame
from .reader import Sink, ThreadedReader, guarded
from .records import ErrorKind, ProtocolError


class FrameDecoder(Protocol):
    """What :class:`CanReader` needs from a decoder."""

    frame_ids: frozenset[int]  # 11-bit identifiers

    def decode(
        self, frame_id: int, data: bytes, stamp_s: float, *, extended_id: bool
    ) -> tuple[Any, ...]:
        """Return the records (samples, ProtocolErrors) one frame completes, maybe none."""


class CanReader(ThreadedReader):
    """Read a python-can bus in a thread and deliver decoded records to ``sink``.

    Parameters
    ----------
    bus : can.BusABC or callable
        An open bus, used as it is and never shut down by the reader; or a function returning
        a newly opened bus (``open_can_bus``). The reader calls it at once, shuts its bus down
        in :meth:`close`, and after a failed receive shuts the failed bus down and calls it
        again on its next read (each failure is a ``TRANSPORT`` record, then a pause).
    decoders : sequence of FrameDecoder
        Decoders with disjoint ``frame_ids``.
    sink : callable or queue.Queue
        Receives samples and error records.
    filter_ids : bool, optional
        Install acceptance filters for the decoders' ids on the bus.
    poll_s : float, optional
        Longest blocking receive, s (bounds the stop latency).
    """

    def __init__(
        self,
        bus: can.BusABC | Callable[[], can.BusABC],
        decoders: Sequence[FrameDecoder],
        sink: Sink,
        *,
        filter_ids: bool = True,
        poll_s: float = 0.05,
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
        self._poll_s = poll_s
        self._filters = [{"can_id": i, "can_mask": 0x7FF, "extended": False}
                         for i in sorted(self._routes)] if filter_ids else None
        self._open_bus = None if isinstance(bus, can.BusABC) else bus
        self._bus: can.BusABC | None = None
        if self._open_bus is None:
            self._use(bus)
        else:
            self._open()

    def _use(self, bus: can.BusABC) -> None:
        if self._filters is not None:
            bus.set_filters(self._filters)
        self._bus = bus

    def _open(self) -> None:
        bus = self._open_bus()
        try:
            self._use(bus)
        except Exception:
            bus.shutdown()
            raise

    def read_once(self) -> Iterable[Any]:
        """Receive at most one frame and return its decoded record, if any.

        A bus shut down after a failure (:meth:`failed`) is opened again first.
        """
        if self._bus is None:
            self._open()
        message = self._bus.recv(timeout=self._poll_s)
        if message is None or message.is_remote_frame:
            return []
        if message.is_error_frame:
            return [ProtocolError(message.timestamp, self.source, ErrorKind.TRANSPORT,
                                  "CAN error frame", bytes(message.data))]
        frame_id, data, extended = message.arbitration_id, bytes(message.data), \
            message.is_extended_id
        decoder = self._routes.get(frame_id)
        if decoder is None:
            return [unknown_frame(frame_id, data, message.timestamp, self.source, extended)]
        return guarded(
            lambda: decoder.decode(frame_id, data, message.timestamp, extended_id=extended),
            stamp_s=message.timestamp, source=self.source, raw=data)

    def failed(self) -> None:
        """Shut a bus the reader opened down: the next read opens a new one."""
        self.close()

    def close(self) -> None:
        """Shut the bus down if the reader opened it."""
        if self._open_bus is not None and self._bus is not None:
            bus, self._bus = self._bus, None
            bus.shutdown()
