"""What a bag must be before anything reads it: its files, its metadata, its MCAP records.

:func:`check_files` runs before rosbags opens a bag, :func:`check_contents` after it; both
raise :class:`~soilcomp_ros.bag.common.BagReadError` (exit code 3) with one line naming the
file and the problem. They refuse

- a path that is not a regular file or a directory, a file that is empty, not MCAP, or cut
  short (its summary and footer missing: ``soilcomp record --reindex`` salvages a recording
  that was cut short);
- a directory without metadata.yaml; a metadata.yaml that is not YAML or not rosbag2
  metadata, or that lists a file twice (by name, under two names, or as two copies of one
  content), a path that leaves the directory, or a file that does not exist;
- an MCAP file whose records cannot be read: a record longer than the file, a chunk whose
  compression or checksum fails, a summary whose checksum fails (every record is read, and
  every CRC the file carries is checked; the hint is ``--reindex``, which salvages the
  complete records of a file a recorder was killed in the middle of writing);
- metadata that disagrees with the files: messages per topic, the time span, a topic's type;
- a message definition that differs from the installed definition of the same type.

A .mcap file in the directory that metadata.yaml does not list (say, the file a recorder of
one-second files was writing when it was killed) is not read; a warning names it. A message
whose bytes do not decode is the readers' business: they skip it and count it. In a file
without chunk CRCs (rosbags writes none) a flipped bit inside a message that still decodes
cannot be told from a real value: a warning says so.
"""
from __future__ import annotations

import hashlib
import stat
import struct
import zlib
from collections import Counter
from pathlib import Path, PurePath

from mcap.records import Channel, Chunk, Message, Schema
from mcap.stream_reader import StreamReader, breakup_chunk
from ruamel.yaml import YAML  # the parser rosbags reads metadata.yaml with

from soilcomp_ros.bag.common import LOG, BagReadError

METADATA = "metadata.yaml"
ROOT_KEY = "rosbag2_bagfile_information"
MCAP_MAGIC = b"\x89MCAP0\r\n"
FOOTER_BYTES = 1 + 8 + 8 + 8 + 4
"""Footer record: opcode, length, summary_start, summary_offset_start, summary_crc."""
_NS = 1_000_000_000
SALVAGE_HINT = (" (a recorder killed while it wrote? `soilcomp record --reindex` salvages the "
                "complete records)")


class StorageContents:
    """What the MCAP files of a bag hold: messages and types per topic, first and last log time."""

    def __init__(self) -> None:
        self.counts: Counter = Counter()
        self.types: dict[str, set[str]] = {}
        self.start_ns: int | None = None
        self.end_ns: int | None = None
        self.without_crcs: list[str] = []
        self.unlisted: list[str] = []

    def add(self, topic: str, msgtype: str, log_time_ns: int) -> None:
        """Count one message of ``topic`` (type ``msgtype``) logged at ``log_time_ns``."""
        self.counts[topic] += 1
        self.types.setdefault(topic, set()).add(msgtype)
        self._span(log_time_ns, log_time_ns)

    def merge(self, other: StorageContents) -> None:
        """Add what another file of the bag holds."""
        self.counts.update(other.counts)
        for topic, types in other.types.items():
            self.types.setdefault(topic, set()).update(types)
        if other.start_ns is not None:
            self._span(other.start_ns, other.end_ns)
        self.without_crcs += other.without_crcs

    def _span(self, start_ns: int, end_ns: int) -> None:
        self.start_ns = start_ns if self.start_ns is None else min(self.start_ns, start_ns)
        self.end_ns = end_ns if self.end_ns is None else max(self.end_ns, end_ns)


def one_line(text: str) -> str:
    """Return ``text`` (an error from a library, a YAML parser) on one line."""
    return " ".join(str(text).split())


def check_files(path: Path) -> StorageContents | None:
    """Check a bag's files before it is opened; return what its MCAP files hold.

    Parameters
    ----------
    path : Path
        A rosbag2 directory, or one .mcap/.db3 file (it exists).

    Returns
    -------
    StorageContents or None
        Messages and types per topic and the time span of the storage files; None when they
        are not all MCAP (a sqlite3 bag is read as it is).

    Raises
    ------
    BagReadError
        See the module docstring.
    """
    unlisted = []
    if path.is_dir():
        files, unlisted = _listed_files(path)
    elif stat.S_ISREG(path.stat().st_mode):
        files = [path]
    else:
        raise BagReadError(f"bag {path} is neither a file nor a directory")
    contents = StorageContents()
    contents.unlisted = unlisted
    for file in files:
        if file.suffix == ".mcap":
            contents.merge(check_mcap(file, path))
    return contents if files and all(f.suffix == ".mcap" for f in files) else None


def _listed_files(bag: Path) -> tuple[list[Path], list[str]]:
    """Return the files metadata.yaml lists (each once, inside ``bag``) and the unlisted .mcap."""
    meta = bag / METADATA
    if not meta.is_file():
        raise BagReadError(f"bag {bag} has no {METADATA} (a rosbag2 directory needs one; "
                           f"`soilcomp record --reindex {bag}` rebuilds it from the .mcap files)")
    try:
        data = YAML(typ="safe").load(meta.read_text("utf8"))
    except Exception as err:  # ruamel raises many kinds on malformed text
        raise BagReadError(f"bag {bag}: {METADATA} is not YAML: {one_line(err)}") from err
    info = data.get(ROOT_KEY) if isinstance(data, dict) else None
    if not isinstance(info, dict):
        raise BagReadError(f"bag {bag}: {METADATA} is not rosbag2 metadata (no {ROOT_KEY} "
                           "mapping)")
    _check_numbers(bag, info)
    names = info.get("relative_file_paths")
    if not isinstance(names, list) or not all(isinstance(n, str) for n in names):
        raise BagReadError(f"bag {bag}: {METADATA}: relative_file_paths must be a list of file "
                           "names")
    files, seen = [], {}
    for name in names:
        if PurePath(name).name != name or name in ("", ".", ".."):
            raise BagReadError(f"bag {bag}: {METADATA} lists {name!r}, which is not a file name "
                               "inside the bag")
        file = bag / name
        if not file.exists():
            raise BagReadError(f"bag {bag}: {METADATA} lists {name}, which does not exist")
        status = file.stat()
        if not stat.S_ISREG(status.st_mode):
            raise BagReadError(f"bag {bag}: {METADATA} lists {name}, which is not a file")
        identity = (status.st_dev, status.st_ino)
        if name in seen.values() or identity in seen:
            first = seen.get(identity, name)
            raise BagReadError(f"bag {bag}: {METADATA} lists {first} twice"
                               + (f" (also as {name})" if first != name else ""))
        seen[identity] = name
        files.append(file)
    _refuse_copies(bag, files)
    return files, sorted(p.name for p in bag.glob("*.mcap") if p.name not in names)


_WARNED: set[str] = set()
"""The warnings given: a bag is opened several times by one command (offline run, player)."""


def warn_once(text: str) -> None:
    """Log ``text`` as a warning, once per process."""
    if text not in _WARNED:
        _WARNED.add(text)
        LOG.warning("%s", text)


def _check_numbers(bag: Path, info: dict) -> None:
    """Refuse counts and times that are not whole numbers >= 0, topics without name or type."""
    def count(value) -> bool:
        return isinstance(value, int) and not isinstance(value, bool) and value >= 0

    topics = info.get("topics_with_message_count")
    numbers = {"message_count": info.get("message_count"),
               "duration.nanoseconds": (info.get("duration") or {}).get("nanoseconds"),
               "starting_time.nanoseconds_since_epoch":
                   (info.get("starting_time") or {}).get("nanoseconds_since_epoch")}
    if not isinstance(topics, list):
        raise BagReadError(f"bag {bag}: {METADATA}: topics_with_message_count must be a list")
    for i, topic in enumerate(topics):
        meta = topic.get("topic_metadata") if isinstance(topic, dict) else None
        if not isinstance(meta, dict) or not all(isinstance(meta.get(k), str)
                                                 for k in ("name", "type")):
            raise BagReadError(f"bag {bag}: {METADATA}: topics_with_message_count[{i}] needs "
                               "a topic_metadata with a name and a type")
        numbers[f"message_count of {meta['name']}"] = topic.get("message_count")
    for key, value in numbers.items():
        if not count(value):
            raise BagReadError(f"bag {bag}: {METADATA}: {key} must be a whole number >= 0, "
                               f"got {value!r}")


def _refuse_copies(bag: Path, files: list[Path]) -> None:
    """Refuse two listed files of the same size and content (a copy plays every message twice)."""
    by_size: dict[int, list[Path]] = {}
    for file in files:
        by_size.setdefault(file.stat().st_size, []).append(file)
    for same_size in by_size.values():
        digests = {}
        for file in same_size if len(same_size) > 1 else ():
            digest = hashlib.sha256(file.read_bytes()).digest()
            if digest in digests:
                raise BagReadError(f"bag {bag}: {METADATA} lists {digests[digest].name} twice "
                                   f"(as a copy, {file.name})")
            digests[digest] = file


def check_mcap(file: Path, bag: Path | None = None) -> StorageContents:
    """Read every record of an MCAP file, checking its CRCs; return what it holds.

    Raises
    ------
    BagReadError
        The file is empty, not MCAP, cut short, or a record or checksum is broken.
    """
    where = f"bag {bag}: {file.name}" if bag is not None and bag != file else f"bag {file}"
    size = file.stat().st_size
    with open(file, "rb") as stream:
        head = stream.read(len(MCAP_MAGIC))
        if not head:
            raise BagReadError(f"{where} is empty (0 bytes)")
        if head != MCAP_MAGIC:
            raise BagReadError(f"{where} is not an MCAP file (no MCAP magic at its start)")
        _check_footer(stream, size, where)
        stream.seek(0)
        schemas, channels = {}, {}
        contents = StorageContents()
        try:
            for record in StreamReader(stream, validate_crcs=True, emit_chunks=True,
                                       record_size_limit=size).records:
                if isinstance(record, Chunk):
                    if not record.uncompressed_crc and file.name not in contents.without_crcs:
                        contents.without_crcs.append(file.name)
                    records = breakup_chunk(record, validate_crc=True)
                else:
                    records = [record]
                for item in records:
                    if isinstance(item, Message):
                        topic, msgtype = channels[item.channel_id]
                        contents.add(topic, msgtype, item.log_time)
                    elif isinstance(item, Channel):
                        channels[item.id] = (item.topic, schemas.get(item.schema_id, ""))
                    elif isinstance(item, Schema):
                        schemas[item.id] = item.name
        except Exception as err:  # the mcap reader raises many kinds
            kind = "a message of an undeclared channel" if isinstance(err, KeyError) \
                else f"{type(err).__name__}: {one_line(err)}"
            raise BagReadError(f"{where} is corrupt near byte {stream.tell()}: "
                               f"{kind}{SALVAGE_HINT}") from err
    return contents


def _check_footer(stream, size: int, where: str) -> None:
    """Check the footer and the summary's CRC (the index rosbags reads the chunks by)."""
    if size < 2 * len(MCAP_MAGIC) + FOOTER_BYTES:
        raise BagReadError(f"{where} is truncated ({size} bytes: no summary and footer; "
                           "`soilcomp record --reindex` salvages a recording cut short)")
    stream.seek(size - len(MCAP_MAGIC) - FOOTER_BYTES)
    footer = stream.read(FOOTER_BYTES + len(MCAP_MAGIC))
    if footer[-len(MCAP_MAGIC):] != MCAP_MAGIC:
        raise BagReadError(f"{where} is truncated (no MCAP magic at its end: summary and "
                           "footer missing; `soilcomp record --reindex` salvages a recording "
                           "cut short)")
    opcode, length, summary_start, _, crc = struct.unpack_from("<BQQQI", footer)
    footer_start = size - len(MCAP_MAGIC) - FOOTER_BYTES
    if opcode != 0x02 or length != FOOTER_BYTES - 9 or summary_start > footer_start:
        raise BagReadError(f"{where} has a broken footer")
    if crc:
        start = summary_start or footer_start
        stream.seek(start)
        if zlib.crc32(stream.read(footer_start + FOOTER_BYTES - 4 - start)) != crc:
            raise BagReadError(f"{where}: its summary (the index of its chunks) fails its "
                               f"checksum{SALVAGE_HINT}")


def check_contents(reader, path: Path, contents: StorageContents | None, known) -> None:
    """Hold what rosbags read from the metadata against the files, and the definitions.

    Parameters
    ----------
    reader : AnyReader
        The open bag.
    path : Path
        The bag, for messages.
    contents : StorageContents or None
        What its storage files hold (:func:`check_files`); None leaves the counts unchecked.
    known : Typestore
        The installed types.

    Raises
    ------
    BagReadError
        Counts, time span or types disagree, or a definition differs from the installed one.
    """
    if contents is not None:
        try:
            _compare(reader, path, contents)
        except BagReadError as err:
            if contents.unlisted:
                raise BagReadError(f"{err} ({METADATA} does not list "
                                   f"{', '.join(contents.unlisted)})") from err
            raise
        if contents.unlisted:
            warn_once(f"bag {path}: {METADATA} does not list {', '.join(contents.unlisted)}: "
                      f"not read (`soilcomp record --reindex {path}` adds what a recorder cut "
                      "short left)")
        if contents.without_crcs:
            warn_once(f"bag {path}: {', '.join(contents.without_crcs)} carries no chunk CRCs: "
                      "a corrupt message that still decodes cannot be told from a real one")
    _check_definitions(reader, path, known)


def _compare(reader, path: Path, contents: StorageContents) -> None:
    source = METADATA if path.is_dir() else "its summary"
    declared = Counter()
    for conn in reader.connections:
        declared[conn.topic] += conn.msgcount
        stored = contents.types.get(conn.topic, set())
        if stored and stored != {conn.msgtype}:
            raise BagReadError(f"bag {path}: {source} gives {conn.topic} the type "
                               f"{conn.msgtype}, its file(s) {', '.join(sorted(stored))}")
    held = +contents.counts
    if reader.message_count != sum(held.values()):
        raise BagReadError(f"bag {path}: {source} counts {reader.message_count!r} messages, its "
                           f"file(s) hold {sum(held.values())}")
    if +declared != held:
        topic = sorted(t for t in set(declared) | set(held) if declared[t] != held[t])[0]
        raise BagReadError(f"bag {path}: {source} counts {declared[topic]} message(s) on "
                           f"{topic}, its file(s) hold {held[topic]}")
    if held and (reader.start_time, reader.end_time - 1) != (contents.start_ns,
                                                              contents.end_ns):
        raise BagReadError(
            f"bag {path}: {source} gives the time span {reader.start_time / _NS:.9f}.."
            f"{(reader.end_time - 1) / _NS:.9f} s, its messages span "
            f"{contents.start_ns / _NS:.9f}..{contents.end_ns / _NS:.9f} s")


def _check_definitions(reader, path: Path, known) -> None:
    for conn in reader.connections:
        if conn.msgtype not in known.fielddefs or conn.msgtype not in reader.typestore.fielddefs:
            continue
        try:
            same = reader.typestore.hash_rihs01(conn.msgtype) == known.hash_rihs01(conn.msgtype)
        except Exception:  # a definition that names types it does not define
            same = False
        if not same:
            raise BagReadError(f"bag {path}: topic {conn.topic}: the bag's definition of "
                               f"{conn.msgtype} differs from the installed one")
