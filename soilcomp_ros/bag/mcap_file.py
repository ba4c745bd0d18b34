"""An MCAP file that is whole after every flush, so that a killed writer leaves a readable file.

mcap's own Writer writes the summary (schemas, channels, statistics and the chunk index that
rosbags, mcap's indexed reader and rosbag2 read a file by) once, when the file is finished: a
file whose writer was killed has none, and stays unreadable until it is recovered. Here every
:meth:`McapFile.flush` writes the chunk in progress followed by the summary and footer of all
the file holds, in one write at the end of the data section; the next flush writes its chunk
over that summary. Between flushes the file on disk is a complete MCAP file (the ``ros2``
profile, chunked, message-indexed, with chunk and summary CRCs); a kill loses what arrived
since the last flush, or, within the microseconds of that one write, leaves a file that
``soilcomp record --reindex`` salvages.
"""
from __future__ import annotations

import contextlib
import errno
import os
import struct
import zlib
from pathlib import Path

import zstandard
from mcap.data_stream import RecordBuilder
from mcap.opcode import Opcode
from mcap.records import (
    Channel,
    Chunk,
    ChunkIndex,
    DataEnd,
    Footer,
    Header,
    Message,
    MessageIndex,
    Metadata,
    MetadataIndex,
    Schema,
    Statistics,
    SummaryOffset,
)

MAGIC = b"\x89MCAP0\r\n"
CHUNK_BYTES = 768 * 1024
"""Uncompressed size (bytes) at which to flush a chunk, as the MCAP C++ writer rosbag2 uses does."""
COMPRESSIONS = ("zstd", "none")


class McapFile:
    """Writes one MCAP file (profile ``ros2``) that is complete after each :meth:`flush`.

    Parameters
    ----------
    path : Path or str
        File to create (must not exist).
    compression : str
        Chunk compression, "zstd" or "none".
    library : str
        Writer name for the header record.
    metadata : dict, optional
        Metadata records, name -> {key: value}, written after the header.

    Raises
    ------
    FileExistsError
        ``path`` exists.
    """

    def __init__(self, path, compression: str = "zstd", library: str = "soilcomp_ros",
                 metadata: dict | None = None):
        if compression not in COMPRESSIONS:
            raise ValueError(f"compression must be one of {COMPRESSIONS}, got {compression!r}")
        self.path = Path(path)
        self.compression = "" if compression == "none" else compression
        self._schemas: dict[int, Schema] = {}
        self._channels: dict[int, Channel] = {}
        self._chunk_indexes: list[ChunkIndex] = []
        self._metadata_indexes: list[MetadataIndex] = []
        self._counts: dict[int, int] = {}
        self._span = [2**64 - 1, 0]               # first and last log time (ns)
        self._chunk = RecordBuilder()
        self._chunk_index: dict[int, list[tuple[int, int]]] = {}
        self._chunk_span = [2**64 - 1, 0]
        head = RecordBuilder()
        head.write(MAGIC)
        Header("ros2", library).write(head)
        for name, data in (metadata or {}).items():
            start = head.count
            Metadata(name, dict(data)).write(head)
            self._metadata_indexes.append(MetadataIndex(offset=start, length=head.count - start,
                                                        name=name))
        self._data_end = 0
        """Where the data section ends: the next chunk, or the summary, starts here (bytes)."""
        self._tail = b""
        """What follows the data section on disk: DataEnd, summary, footer, magic (bytes)."""
        self._fd = os.open(self.path, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o644)
        try:
            self._write(head.end())
        except OSError:
            os.close(self._fd)
            self.path.unlink(missing_ok=True)
            raise

    def add_schema(self, name: str, encoding: str, data: bytes) -> int:
        """Register a schema (it goes into the next chunk); return its id."""
        schema = Schema(id=len(self._schemas) + 1, data=data, encoding=encoding, name=name)
        self._schemas[schema.id] = schema
        schema.write(self._chunk)
        return schema.id

    def add_channel(self, topic: str, message_encoding: str, schema_id: int,
                    metadata: dict[str, str]) -> int:
        """Register a channel (it goes into the next chunk); return its id."""
        channel = Channel(id=len(self._channels) + 1, topic=topic,
                          message_encoding=message_encoding, metadata=dict(metadata),
                          schema_id=schema_id)
        self._channels[channel.id] = channel
        self._counts[channel.id] = 0
        channel.write(self._chunk)
        return channel.id

    def add_message(self, channel_id: int, log_time_ns: int, data: bytes,
                    publish_time_ns: int, sequence: int = 0) -> None:
        """Add a message to the chunk in progress (times in ns)."""
        self._chunk_index.setdefault(channel_id, []).append((log_time_ns, self._chunk.count))
        Message(channel_id=channel_id, log_time=log_time_ns, data=data,
                publish_time=publish_time_ns, sequence=sequence).write(self._chunk)
        self._counts[channel_id] += 1
        for span in (self._span, self._chunk_span):
            span[0], span[1] = min(span[0], log_time_ns), max(span[1], log_time_ns)

    @property
    def pending(self) -> bool:
        """Whether messages wait in the chunk in progress."""
        return bool(self._chunk_index)

    @property
    def chunk_bytes(self) -> int:
        """Uncompressed size of the chunk in progress (bytes)."""
        return self._chunk.count

    def flush(self) -> None:
        """Write the chunk in progress (if it holds messages), then summary and footer."""
        if not self._chunk_index:
            return
        raw = self._chunk.end()
        data = zstandard.compress(raw) if self.compression else raw
        chunk = Chunk(compression=self.compression, data=data,
                      message_start_time=self._chunk_span[0],
                      message_end_time=self._chunk_span[1],
                      uncompressed_crc=zlib.crc32(raw), uncompressed_size=len(raw))
        out = RecordBuilder()
        chunk.write(out)
        length = out.count
        offsets = {}
        for channel_id, records in self._chunk_index.items():
            offsets[channel_id] = self._data_end + out.count
            MessageIndex(channel_id, records).write(out)
        self._chunk_indexes.append(ChunkIndex(
            message_start_time=chunk.message_start_time,
            message_end_time=chunk.message_end_time, chunk_start_offset=self._data_end,
            chunk_length=length, message_index_offsets=offsets,
            message_index_length=out.count - length, compression=self.compression,
            compressed_size=len(data), uncompressed_size=len(raw)))
        try:
            self._write(out.end())
        except OSError:                  # the chunk waits for the next flush
            self._chunk_indexes.pop()
            self._chunk.write(raw)
            raise
        self._chunk_index, self._chunk_span = {}, [2**64 - 1, 0]

    @property
    def pending_messages(self) -> int:
        """Messages in the chunk in progress."""
        return sum(len(records) for records in self._chunk_index.values())

    def close(self) -> None:
        """Flush and close the file (closed also when the flush raises OSError)."""
        try:
            self.flush()
        finally:
            os.close(self._fd)

    def _write(self, data: bytes) -> None:
        """Write ``data`` at the end of the data section, then the summary, in one write.

        Raises
        ------
        OSError
            The write failed or fell short (a full disk, a file-size limit). The file's
            last complete tail (summary, footer) is put back where it was, as far as the disk
            lets, so that the file reads as after the last write that succeeded.
        """
        start = self._data_end + len(data)
        tail = self._summary(start)
        try:
            _write_all(self._fd, data + tail, self._data_end)
        except OSError:
            with contextlib.suppress(OSError):      # it fits where it lay before
                _write_all(self._fd, self._tail, self._data_end)
                os.ftruncate(self._fd, self._data_end + len(self._tail))
            raise
        self._data_end, self._tail = start, tail

    def _summary(self, data_end: int) -> bytes:
        """Return DataEnd, summary, summary offsets, footer and magic for a data end (bytes)."""
        out = RecordBuilder()
        DataEnd(0).write(out)
        summary_start = data_end + out.count
        messages = sum(self._counts.values())
        statistics = Statistics(
            message_count=messages, schema_count=len(self._schemas),
            channel_count=len(self._channels), attachment_count=0,
            metadata_count=len(self._metadata_indexes), chunk_count=len(self._chunk_indexes),
            message_start_time=self._span[0] if messages else 0,
            message_end_time=self._span[1] if messages else 0,
            channel_message_counts=dict(self._counts))
        groups = []
        for opcode, records in ((Opcode.SCHEMA, self._schemas.values()),
                                (Opcode.CHANNEL, self._channels.values()),
                                (Opcode.STATISTICS, [statistics]),
                                (Opcode.CHUNK_INDEX, self._chunk_indexes),
                                (Opcode.METADATA_INDEX, self._metadata_indexes)):
            begin = out.count
            for record in records:
                record.write(out)
            if out.count > begin:
                groups.append(SummaryOffset(group_opcode=opcode, group_start=data_end + begin,
                                            group_length=out.count - begin))
        offsets_start = data_end + out.count
        for group in groups:
            group.write(out)
        summary = out.end()
        crc = zlib.crc32(struct.pack("<BQQQ", Opcode.FOOTER, 20, summary_start, offsets_start),
                         zlib.crc32(summary[summary_start - data_end:]))
        Footer(summary_start=summary_start, summary_offset_start=offsets_start,
               summary_crc=crc).write(out)
        return summary + out.end() + MAGIC


def _write_all(fd: int, data: bytes, offset: int) -> None:
    """Write all of ``data`` at ``offset`` of ``fd``; OSError when the disk takes no more."""
    view = memoryview(data)
    while view:
        written = os.pwrite(fd, view, offset)
        if written == 0:
            raise OSError(errno.ENOSPC, f"no byte of {len(view)} written at {offset}")
        view, offset = view[written:], offset + written
