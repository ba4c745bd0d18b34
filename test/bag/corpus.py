"""A corpus of broken bags, made from a bundled bag: what every bag reader must refuse or survive.

:func:`make_corpus` writes into a folder, from ``bags/seed000_6kmh``: its MCAP file cut at many
offsets; a short copy of its first seconds (zstd chunks with CRCs, two split files, its
scenario) and that copy broken in every way a disk, a transfer, a killed recorder or a hand
can break a bag. Each :class:`Case` says what a reader must do with it:

- ``refuse``: exit 3 and one line naming the file and the problem;
- ``skip``: read the rest, leaving out ``skipped`` messages whose bytes do not decode, counted;
- ``warn``: read, with a warning naming the bag: of the file its metadata does not list, or
  of its files without chunk CRCs (where corruption that still decodes cannot be detected).
"""
from __future__ import annotations

import dataclasses
import os
import shutil
import struct
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from mcap.reader import make_reader
from mcap.writer import CompressionType, Writer
from rosbags.highlevel import AnyReader
from rosbags.typesys import Stores, get_types_from_msg, get_typestore

from soilcomp_ros.bag.common import build_typestore
from soilcomp_ros.bag.recorder import FileInfo, TopicInfo, write_metadata

ROOT = Path(__file__).resolve().parents[2]
SOURCE = ROOT / "bags" / "seed000_6kmh"
WINDOW_S = 2.5
"""Bag time (s) of the short copy: enough IMU samples for the chain, little work."""
CHUNK_BYTES = 16 * 1024
META = "metadata.yaml"
NS = 1_000_000_000
STORE = build_typestore()
IMU = "/vehicle/imu"


@dataclass
class Case:
    """One broken bag: its class, what was done, where it is and what a reader must do."""

    kind: str
    name: str
    path: Path
    expect: str
    skipped: int = 0
    same: bool = False
    """The result must be the sound bag's (what a killed recorder closed stays readable)."""

    @property
    def names(self) -> str:
        """What the refusal must name: the bag's path."""
        return str(self.path)


def source_messages(window_s: float = WINDOW_S):
    """Return (schemas, channels, messages) of the source bag's first ``window_s`` seconds."""
    schemas, channels, messages = {}, {}, []
    path = next(SOURCE.glob("*.mcap"))
    with open(path, "rb") as stream:
        reader = make_reader(stream)
        start = reader.get_summary().statistics.message_start_time
        end = start + round(window_s * NS)
        for schema, channel, message in reader.iter_messages(ending_before=end):
            schemas[schema.id], channels[channel.id] = schema, channel
            messages.append(message)
    return schemas, channels, messages


def write_bag(folder: Path, messages=None, *, files: int = 2, schema_text=None) -> Path:
    """Write the short copy as a rosbag2 of ``files`` split MCAP files; return its folder.

    ``messages`` replace the source's (mcap Message records); ``schema_text`` replaces
    definitions by type name.
    """
    schemas, channels, source = source_messages()
    messages = source if messages is None else messages
    with AnyReader([SOURCE]) as reader:
        qos = {c.topic: list(c.ext.offered_qos_profiles) for c in reader.connections}
        digests = {c.topic: c.digest for c in reader.connections}
    folder.mkdir(parents=True)
    texts = {s.name: (schema_text or {}).get(s.name, s.data) for s in schemas.values()}
    topics = {c.topic: TopicInfo(c.topic, schemas[c.schema_id].name,
                                 texts[schemas[c.schema_id].name].decode(),
                                 rihs01(schemas[c.schema_id].name, texts)
                                 if schemas[c.schema_id].name in (schema_text or {})
                                 else digests[c.topic], qos[c.topic])
              for c in channels.values()}
    infos, per_file = [], np.array_split(np.arange(len(messages)), files)
    for index, part in enumerate(per_file):
        info = FileInfo(f"{folder.name}_{index}.mcap")
        with open(folder / info.path, "wb") as stream:
            writer = Writer(stream, chunk_size=CHUNK_BYTES, compression=CompressionType.ZSTD)
            writer.start(profile="ros2", library="soilcomp_ros test corpus")
            ids = {}
            for i in part:
                message = messages[i]
                channel = channels[message.channel_id]
                if channel.id not in ids:
                    schema = schemas[channel.schema_id]
                    sid = writer.register_schema(schema.name, schema.encoding,
                                                 texts[schema.name])
                    ids[channel.id] = writer.register_channel(channel.topic, "cdr", sid,
                                                              channel.metadata)
                writer.add_message(ids[channel.id], message.log_time, message.data,
                                   message.publish_time)
                info.add(channel.topic, message.log_time)
            writer.finish()
        infos.append(info)
    write_metadata(folder, topics.values(), infos)
    shutil.copy(SOURCE / "scenario.yaml", folder / "scenario.yaml")
    return folder


def chunks(path: Path) -> list[tuple[int, int]]:
    """Return (offset, length) of the compressed data of every chunk of an MCAP file."""
    with open(path, "rb") as stream:
        indexes = make_reader(stream).get_summary().chunk_indexes
    data, spans = path.read_bytes(), []
    for index in indexes:
        at = index.chunk_start_offset + 9 + 8 + 8 + 8 + 4
        (name_length,) = struct.unpack_from("<I", data, at)
        at += 4 + name_length
        (size,) = struct.unpack_from("<Q", data, at)
        spans.append((at + 8, size))
    return spans


def without_chunk_crcs(path: Path) -> None:
    """Zero every chunk's CRC (a writer without CRCs): zstd itself must catch a corruption."""
    data = bytearray(path.read_bytes())
    with open(path, "rb") as stream:
        indexes = make_reader(stream).get_summary().chunk_indexes
    for index in indexes:
        at = index.chunk_start_offset + 9 + 24
        data[at:at + 4] = bytes(4)
    path.write_bytes(bytes(data))


def rihs01(msgtype: str, texts: dict) -> str:
    """Return the hash of ``msgtype`` as ``texts`` define it (a bag consistent in itself)."""
    store = get_typestore(Stores.EMPTY)
    store.register(get_types_from_msg(texts[msgtype].decode(), msgtype))
    return store.hash_rihs01(msgtype)


def copy_bag(base: Path, folder: Path, name: str) -> Path:
    """Copy the bag ``base`` to ``folder``/``name`` (file names kept); return it."""
    target = folder / name
    shutil.copytree(base, target)
    return target


def set_metadata(bag: Path, change) -> None:
    """Apply ``change(info)`` to metadata.yaml's rosbag2_bagfile_information."""
    import yaml

    data = yaml.safe_load((bag / META).read_text())
    change(data["rosbag2_bagfile_information"])
    (bag / META).write_text(yaml.safe_dump(data))


def make_corpus(folder: Path) -> tuple[Path, list[Case]]:
    """Write the corpus into ``folder``; return the short sound copy and the broken cases."""
    rng = np.random.default_rng(15)
    base = write_bag(folder / "base")
    first = base / "base_0.mcap"
    cases: list[Case] = []

    def case(kind, name, path, expect="refuse", skipped=0, same=False):
        cases.append(Case(kind, name, path, expect, skipped, same))

    # truncation: the bundled file cut at many offsets, a split file of the copy too
    real = next(SOURCE.glob("*.mcap")).read_bytes()
    cuts = sorted({1, 7, 8, 9, 30, 64, *rng.integers(64, len(real) - 64, 12).tolist(),
                   len(real) - 37, len(real) - 9, len(real) - 1})
    for cut in cuts:
        path = folder / f"cut_{cut}.mcap"
        path.write_bytes(real[:cut])
        case("truncation", f"bundled file cut at byte {cut}", path)
    for cut in (len(first.read_bytes()) // 3, len(first.read_bytes()) - 20):
        bag = copy_bag(base, folder, f"cut_split_{cut}")
        (bag / "base_0.mcap").write_bytes(first.read_bytes()[:cut])
        case("truncation", f"split file cut at byte {cut}", bag)

    # bit flips inside the compressed data of chunks (CRCs checked)
    for i, (offset, length) in enumerate(chunks(first)):
        for bit in rng.integers(0, 8 * length, 3 if i < 3 else 1):
            bag = copy_bag(base, folder, f"flip_{offset}_{bit}")
            flip(bag / "base_0.mcap", offset * 8 + int(bit))
            case("bit flip", f"bit {bit} of chunk at {offset}", bag)
    for offset, length in chunks(next(SOURCE.glob("*.mcap"))):
        path = folder / f"flip_bundled_{offset}.mcap"
        path.write_bytes(real)
        flip(path, offset * 8 + int(rng.integers(0, 8 * length)))
        case("bit flip", f"bundled chunk at {offset}", path)

    # zstd corruption, also where no CRC would catch it
    for crcs in (True, False):
        for what in ("frame magic", "block header", "garbage", "zeros", "cut stream"):
            bag = copy_bag(base, folder, f"zstd_{what.replace(' ', '_')}_{crcs}")
            path = bag / "base_0.mcap"
            if not crcs:
                without_chunk_crcs(path)
            break_zstd(path, what, rng)
            # without CRCs, garbage zstd still decodes is read with the warning that says so
            case("zstd", f"{what}{'' if crcs else ', chunk CRCs zero'}", bag,
                 "warn" if what == "garbage" and not crcs else "refuse")

    # magic-only and zero-length files, bare and in a bag
    for name, data in (("zero", b""), ("magic", real[:8]), ("magic_twice", real[:8] * 2),
                       ("magic_header", real[:64]), ("not_mcap", b"PK\x03\x04" + real[4:])):
        path = folder / f"{name}.mcap"
        path.write_bytes(data)
        case("magic/zero", f"{name} file", path)
        bag = copy_bag(base, folder, f"{name}_in_bag")
        (bag / "base_1.mcap").write_bytes(data)
        case("magic/zero", f"{name} file in a bag", bag)

    # no metadata.yaml
    bag = copy_bag(base, folder, "no_metadata")
    (bag / META).unlink()
    case("no metadata", "folder without metadata.yaml", bag)
    empty = folder / "empty_folder"
    empty.mkdir()
    case("no metadata", "empty folder", empty)

    # duplicated or missing files in metadata.yaml
    bag = copy_bag(base, folder, "listed_twice")
    set_metadata(bag, lambda m: m["relative_file_paths"].append("base_0.mcap"))
    case("files", "a file listed twice", bag)
    bag = copy_bag(base, folder, "listed_twice_counted")
    set_metadata(bag, twice_counted_as("base_0.mcap"))
    case("files", "a file listed twice, counts doubled", bag)
    bag = copy_bag(base, folder, "listed_as_link")
    os.link(bag / "base_0.mcap", bag / "base_2.mcap")
    set_metadata(bag, lambda m: m["relative_file_paths"].append("base_2.mcap"))
    case("files", "a hard link listed beside its file", bag)
    bag = copy_bag(base, folder, "listed_as_copy")
    shutil.copy(bag / "base_0.mcap", bag / "base_2.mcap")
    set_metadata(bag, twice_counted_as("base_2.mcap"))
    case("files", "a copy listed beside its file, counts doubled", bag)
    bag = copy_bag(base, folder, "listed_missing")
    (bag / "base_1.mcap").unlink()
    case("files", "a listed file missing", bag)
    bag = copy_bag(base, folder, "listed_outside")
    set_metadata(bag, lambda m: m["relative_file_paths"].__setitem__(1, "../base/base_1.mcap"))
    case("files", "a listed path leaving the folder", bag)
    bag = copy_bag(base, folder, "listed_dir")
    (bag / "sub.mcap").mkdir()
    set_metadata(bag, lambda m: m["relative_file_paths"].append("sub.mcap"))
    case("files", "a listed directory", bag)
    bag = copy_bag(base, folder, "unlisted_file")
    set_metadata(bag, lambda m: m["relative_file_paths"].pop())
    case("files", "a file present, not listed, counts of both", bag)
    bag = copy_bag(base, folder, "recorder_killed")
    (bag / "base_2.mcap").write_bytes(first.read_bytes()[:5000])
    case("files", "the file a killed recorder was writing, not listed", bag, "warn", same=True)

    # garbage metadata
    garbage = {
        "binary": rng.bytes(300),
        "not yaml": b"rosbag2_bagfile_information: [unclosed\n  - {",
        "a list": b"- 1\n- 2\n",
        "empty": b"",
        "no root key": b"version: 9\n",
        "tabs": b"rosbag2_bagfile_information:\n\tversion: 9\n",
    }
    for name, text in garbage.items():
        bag = copy_bag(base, folder, f"meta_{name.replace(' ', '_')}")
        (bag / META).write_bytes(text)
        case("metadata", f"metadata.yaml {name}", bag)
    edits = {
        "topic count": lambda m: m["topics_with_message_count"][0].__setitem__(
            "message_count", m["topics_with_message_count"][0]["message_count"] + 1),
        "total count": lambda m: m.__setitem__("message_count", m["message_count"] - 5),
        "negative count": lambda m: m["topics_with_message_count"][1].__setitem__(
            "message_count", -1),
        "count a string": lambda m: m.__setitem__("message_count", "many"),
        "start time": lambda m: m["starting_time"].__setitem__(
            "nanoseconds_since_epoch", m["starting_time"]["nanoseconds_since_epoch"] - NS),
        "duration": lambda m: m["duration"].__setitem__("nanoseconds", 10**15),
        "a topic's type": lambda m: m["topics_with_message_count"][0]["topic_metadata"]
        .__setitem__("type", "geometry_msgs/msg/TwistStamped"),
        "a topic's hash": lambda m: m["topics_with_message_count"][0]["topic_metadata"]
        .__setitem__("type_description_hash", "RIHS01_" + "0" * 64),
        "a topic dropped": lambda m: m["topics_with_message_count"].pop(),
        "version 99": lambda m: m.__setitem__("version", 99),
        "storage": lambda m: m.__setitem__("storage_identifier", "floppy"),
        "paths a string": lambda m: m.__setitem__("relative_file_paths", "base_0.mcap"),
        "paths of numbers": lambda m: m.__setitem__("relative_file_paths", [0, 1]),
        "serialization": lambda m: m["topics_with_message_count"][0]["topic_metadata"]
        .__setitem__("serialization_format", "json"),
    }
    for name, change in edits.items():
        bag = copy_bag(base, folder, f"meta_{name.replace(' ', '_').replace(chr(39), '')}")
        set_metadata(bag, change)
        case("metadata", name, bag)

    # message definitions that do not match the data
    imu_schema = next(s for s in source_messages()[0].values() if s.name.endswith("/Imu"))
    shorter = imu_schema.data.replace(b"float64[9] orientation_covariance\n", b"")
    assert shorter != imu_schema.data
    case("definitions", "an Imu definition without a field",
         write_bag(folder / "def_changed", schema_text={imu_schema.name: shorter}))
    swapped = imu_schema.data.replace(b"Quaternion orientation", b"Vector3 orientation", 1)
    assert swapped != imu_schema.data
    case("definitions", "an Imu definition of another field type",
         write_bag(folder / "def_field_type", schema_text={imu_schema.name: swapped}))
    case("definitions", "an Imu definition of another type's text",
         write_bag(folder / "def_other", schema_text={imu_schema.name: b"float64 x\n"}))
    for kind, change in (("cut short", lambda d: d[:-24]), ("longer", lambda d: d + bytes(64)),
                         ("of a twist", twist_bytes),
                         ("bad encapsulation", lambda d: b"\x07\x07" + d[2:])):
        case("definitions", f"4 IMU messages {kind}",
             write_bag(folder / f"msg_{kind.replace(' ', '_')}", broken_imu(change, 4)),
             "skip", 4)
    return base, cases


def broken_imu(change, count: int) -> list:
    """Return the short copy's messages with ``count`` IMU messages' bytes changed."""
    _, channels, messages = source_messages()
    imu = [i for i, m in enumerate(messages) if channels[m.channel_id].topic == IMU]
    for i in imu[40:40 + count]:
        messages[i] = dataclasses.replace(messages[i], data=change(messages[i].data))
    return messages


def twist_bytes(data: bytes) -> bytes:
    """Return a TwistStamped's bytes with the header of the Imu ``data``."""
    msg = STORE.deserialize_cdr(data, "sensor_msgs/msg/Imu")
    types = STORE.types
    vec = types["geometry_msgs/msg/Vector3"](x=1.0, y=0.0, z=0.0)
    twist = types["geometry_msgs/msg/TwistStamped"](
        header=msg.header, twist=types["geometry_msgs/msg/Twist"](linear=vec, angular=vec))
    return bytes(STORE.serialize_cdr(twist, "geometry_msgs/msg/TwistStamped"))


def twice_counted_as(name: str):
    """Return a change listing ``name`` beside the first file, with every count doubled."""
    def change(info) -> None:
        info["relative_file_paths"].append(name)
        info["message_count"] *= 2
        for topic in info["topics_with_message_count"]:
            topic["message_count"] *= 2
    return change


def flip(path: Path, bit: int) -> None:
    """Flip bit ``bit`` (counted from the file's start) of ``path``."""
    data = bytearray(path.read_bytes())
    data[bit // 8] ^= 1 << (bit % 8)
    path.write_bytes(bytes(data))


def break_zstd(path: Path, what: str, rng) -> None:
    """Break the zstd stream of the file's second chunk."""
    data = bytearray(path.read_bytes())
    offset, length = chunks(path)[1]
    assert data[offset:offset + 4] == b"\x28\xb5\x2f\xfd", "a zstd frame"
    if what == "frame magic":
        data[offset] ^= 0xFF
    elif what == "block header":          # frame header: magic, descriptor, window, size
        data[offset + 4 + 1 + 1 + 4] ^= 0x06
    elif what == "garbage":
        data[offset + length // 2:offset + length // 2 + 32] = rng.bytes(32)
    elif what == "zeros":
        data[offset + length // 3:offset + length // 3 + 256] = bytes(256)
    elif what == "cut stream":              # the rest of the chunk is a copy of its start
        half = length // 2
        data[offset + half:offset + length] = data[offset:offset + length - half]
    path.write_bytes(bytes(data))
