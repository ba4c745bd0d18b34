"""Background reader thread shared by the CAN, serial NMEA and Modbus transports.

A reader owns one transport, runs :meth:`ThreadedReader.read_once` in a daemon thread and
hands every record (a sample or a :class:`~soilcomp_ros.protocols.records.ProtocolError`) to a
sink: a callable, or a :class:`queue.Queue` filled with ``put_nowait`` (when the queue is full
the oldest record is dropped and :attr:`ThreadedReader.dropped` counts it). ``start()`` returns
at once; a transport exception becomes a ``TRANSPORT`` error record, the reader is told
(:meth:`ThreadedReader.failed`, where it may close a transport it can open again) and the loop
retries after ``retry_s``; an exception in a callback sink is logged and counted, never fatal.
Readers call their decoders through :func:`guarded`, so that a decoder that raises on one input
(a bug: decoders return error records) costs that input alone, not the transport and the
other inputs of the same read.
"""

from __future__ import annotations

import logging
import queue
import threading
import time
from abc import ABC, abstractmethod
from collections.abc import Callable, Iterable
from typing import Any, Self

from .records import ErrorKind, ProtocolError

Sink = Callable[[Any], None] | queue.Queue

_LOG = logging.getLogger(__name__)


def guarded(
    decode: Callable[[], tuple[Any, ...]], *, stamp_s: float, source: str, raw: Any
) -> tuple[Any, ...]:
    """Return the records ``decode()`` returns, or a ``MALFORMED`` record of ``raw``.

    The record (stamped ``stamp_s``, s) names the exception ``decode`` raised; nothing is
    logged (no traceback).
    """
    try:
        return decode()
    except Exception as exc:  # a decoder bug must not pass for a failed transport
        return (ProtocolError(stamp_s, source, ErrorKind.MALFORMED,
                              f"decoder raised {type(exc).__name__}: {exc}", raw),)


class ThreadedReader(ABC):
    """Run a transport's blocking read in a thread and deliver records to a sink.

    Parameters
    ----------
    sink : callable or queue.Queue
        Receives every record in arrival order.
    source : str
        Name used in transport error records.
    retry_s : float, optional
        Pause after a transport exception, s.
    """

    def __init__(self, sink: Sink, *, source: str, retry_s: float = 0.2) -> None:
        if not (callable(sink) or isinstance(sink, queue.Queue)):
            raise ValueError(f"sink must be a callable or queue.Queue, got {sink!r}")
        if not retry_s > 0:
            raise ValueError(f"retry_s must be > 0, got {retry_s!r}")
        self.source = source
        self.dropped = 0
        self.callback_errors = 0
        self._sink = sink
        self._retry_s = retry_s
        self._stop = threading.Event()
        self._thread: threading.Thread | None = None

    @abstractmethod
    def read_once(self) -> Iterable[Any]:
        """Block for at most a short poll interval and return the records read (maybe none)."""

    @abstractmethod
    def close(self) -> None:
        """Release the transport; called by :meth:`stop` after the thread ends."""

    @abstractmethod
    def failed(self) -> None:
        """Drop what a failed :meth:`read_once` left; called in the thread after it raised.

        A reader that opens its transport in ``read_once`` when it is closed closes it here:
        an unplugged adapter is then opened again once it is back.
        """

    @property
    def running(self) -> bool:
        """True while the reader thread is alive."""
        return self._thread is not None and self._thread.is_alive()

    def start(self) -> Self:
        """Start the reader thread and return immediately."""
        if self.running:
            return self
        self._stop.clear()
        self._thread = threading.Thread(target=self._run, name=f"{self.source}-reader", daemon=True)
        self._thread.start()
        return self

    def stop(self, timeout_s: float = 2.0) -> None:
        """Ask the thread to finish, wait up to ``timeout_s`` s, then close the transport."""
        self._stop.set()
        if self._thread is not None:
            self._thread.join(timeout_s)
        self.close()

    def __enter__(self) -> Self:
        return self.start()

    def __exit__(self, *exc_info: object) -> None:
        self.stop()

    def _run(self) -> None:
        while not self._stop.is_set():
            try:
                records = list(self.read_once())
            except Exception as exc:  # a dead transport must not kill the loop
                detail = f"{type(exc).__name__}: {exc}"
                records = [ProtocolError(time.time(), self.source, ErrorKind.TRANSPORT, detail)]
                try:
                    self.failed()
                except Exception:
                    _LOG.exception("%s reader: cleaning up after %s failed", self.source, detail)
                self._stop.wait(self._retry_s)
            for record in records:
                self._deliver(record)

    def _deliver(self, record: Any) -> None:
        if isinstance(self._sink, queue.Queue):
            while True:
                try:
                    self._sink.put_nowait(record)
                    return
                except queue.Full:
                    try:
                        self._sink.get_nowait()
                        self.dropped += 1
                    except queue.Empty:
                        pass
        try:
            self._sink(record)
        except Exception:
            self.callback_errors += 1
            _LOG.exception("%s reader: sink raised on %r", self.source, record)
