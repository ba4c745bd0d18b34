"""The graph's messages on the way to the risk as CDR bytes, written and read without rclpy.

Each sample crosses the graph as two large messages (ContactPatches and StressProfiles, about
30 kB each: every cell load and every stress) and ends as a CompactionRisk. Built as rclpy
messages, serialized, taken and turned back into Python objects, they cost the dynamics,
stress and comparator nodes more than the physics between them, on the path from an IMU
sample to its CompactionRisk. So their publishers write the CDR themselves (XCDR1, little
endian, as rmw_fastrtps does) and the graph's own subscribers are raw and read it with numpy
views. The byte layout follows the .msg files; tests compare it with rclpy's serializer.
"""
import struct
from dataclasses import dataclass

import numpy as np

from soilcomp_ros.nodes.wire import read_header, read_string
from soilcomp_ros.physics.vehicle import Track

ENCAPSULATION_LE = b"\x00\x01\x00\x00"
"""CDR_LE encapsulation header."""
PATCH_SCALARS = ("area", "length", "width", "mean_stress", "peak_stress", "sinkage", "load",
                 "lateral_shift", "inflation_pressure", "longitudinal_shift", "cell_size")
"""The float64 fields of soilcomp_ros/ContactPatch, in message order."""


class _Writer:
    """CDR body under construction: alignment is relative to the end of the encapsulation."""

    def __init__(self) -> None:
        self.parts = [ENCAPSULATION_LE]
        self.size = 0

    def put(self, data: bytes, alignment: int) -> None:
        """Append ``data`` after the padding that aligns it to ``alignment``."""
        pad = -self.size % alignment
        if pad:
            self.parts.append(bytes(pad))
        self.parts.append(data)
        self.size += pad + len(data)

    def header(self, sec: int, nanosec: int, frame_id: str) -> None:
        self.put(struct.pack("<iI", sec, nanosec), 4)
        self.string(frame_id)

    def string(self, text: str) -> None:
        data = text.encode() + b"\0"
        self.put(struct.pack("<I", len(data)) + data, 4)

    def count(self, n: int) -> None:
        self.put(struct.pack("<I", n), 4)

    def doubles(self, *values: float) -> None:
        self.put(struct.pack(f"<{len(values)}d", *values), 8)

    def array(self, values) -> None:
        """Put a float64[] field: its length, then its items (aligned only if any)."""
        values = np.ascontiguousarray(values, dtype="<f8")
        self.count(values.size)
        if values.size:
            self.put(values.tobytes(), 8)

    def trailer(self, degraded_reason: str) -> bytes:
        """Put the ``degraded`` and ``degraded_reason`` that end both messages; return all."""
        self.put(b"\x01" if degraded_reason else b"\x00", 1)
        self.string(degraded_reason)
        return b"".join(self.parts)


def patches_cdr(stamp: tuple[int, int, str], vehicle, loads, patches, inflation_pa,
                degraded_reason: str) -> bytes:
    """Return a serialized ContactPatches from physics patches and the loads behind them.

    ``stamp`` is the header's (sec, nanosec, frame_id); ``inflation_pa`` maps each tire's
    name to its inflation pressure (Pa; a track's field is NaN).
    """
    out = _Writer()
    out.header(*stamp)
    out.count(len(patches))
    for i, (gear, patch) in enumerate(zip(vehicle.gears, patches, strict=True)):
        out.string(gear.name)
        out.string(patch.model)
        out.doubles(patch.area_m2, patch.length_m, patch.width_m, patch.mean_stress_pa,
                    patch.peak_stress_pa, patch.sinkage_m, loads.total_n[i],
                    loads.lateral_shift_m[i],
                    np.nan if isinstance(gear, Track) else inflation_pa[gear.name],
                    loads.longitudinal_shift_m[i], patch.lattice.cell_m)
        out.put(struct.pack("<II", patch.lattice.half_nx, patch.lattice.half_ny), 4)
        out.array(patch.cell_load_n.ravel())
    return out.trailer(degraded_reason)


def profiles_cdr(stamp: tuple[int, int, str], profiles, degraded_reason: str) -> bytes:
    """Return a serialized StressProfiles of physics profiles (every gear's, the vehicle's)."""
    out = _Writer()
    out.header(*stamp)
    out.count(len(profiles))
    for profile in profiles:
        out.string(profile.name)
        for values in (profile.depths_m, profile.lateral_m, profile.vertical_pa,
                       profile.mean_normal_pa):
            out.array(values.ravel())
        out.doubles(profile.concentration_factor)
    return out.trailer(degraded_reason)


def risk_cdr(stamp: tuple[int, int, str], overall, per_gear, strength, classes_name: str,
             degraded_reason: str) -> bytes:
    """Return a serialized CompactionRisk of physics RiskAssessments and the strength profile.

    ``per_gear`` maps each gear's name to its assessment; ``strength`` is the soil's
    precompression-stress profile (depths_m, pc_pa).
    """
    out = _Writer()
    out.header(*stamp)
    _assessment(out, "overall", overall)
    out.count(len(per_gear))
    for name, assessment in per_gear.items():
        _assessment(out, name, assessment)
    out.array(strength.depths_m)
    out.array(strength.pc_pa)
    out.string(classes_name)
    return out.trailer(degraded_reason)


def _assessment(out: _Writer, name: str, assessment) -> None:
    out.string(name)
    out.put(bytes([int(assessment.level)]), 1)
    out.doubles(assessment.worst_depth_m, assessment.worst_ratio, assessment.worst_stress_pa)
    out.string(assessment.reason)


@dataclass
class Stamped:
    """A serialized ContactPatches or StressProfiles, read: its header, items and trailer.

    ``items`` are ``PatchFields`` or ``ProfileFields``, with the message fields' names, so
    that :mod:`soilcomp_ros.nodes.convert` reads them as it reads messages.
    """

    sec: int
    nanosec: int
    frame_id: str
    items: list
    degraded: bool
    degraded_reason: str

    @property
    def stamp(self) -> tuple[int, int, str]:
        """(sec, nanosec, frame_id) of the header, as the writers take it."""
        return self.sec, self.nanosec, self.frame_id

    @property
    def stamp_s(self) -> float:
        """The header stamp, s."""
        return self.sec + self.nanosec * 1e-9


@dataclass
class PatchFields:
    """The fields of one soilcomp_ros/ContactPatch (``cell_load`` a read-only float64 view)."""

    gear_name: str
    model: str
    area: float
    length: float
    width: float
    mean_stress: float
    peak_stress: float
    sinkage: float
    load: float
    lateral_shift: float
    inflation_pressure: float
    longitudinal_shift: float
    cell_size: float
    half_cells_x: int
    half_cells_y: int
    cell_load: np.ndarray


@dataclass
class ProfileFields:
    """The fields of one soilcomp_ros/StressProfile (arrays are read-only float64 views)."""

    name: str
    depths: np.ndarray
    lateral_offsets: np.ndarray
    vertical_stress: np.ndarray
    mean_normal_stress: np.ndarray
    concentration_factor: float


class _Reader:
    """Reads a CDR body from ``offset`` on (offsets relative to the end of the encapsulation)."""

    def __init__(self, data: bytes) -> None:
        self.data = data
        self.order, sec, nanosec, frame_id, self.offset = read_header(data)
        self.stamp = (sec, nanosec, frame_id)

    def take(self, fmt: str, alignment: int) -> tuple:
        """Unpack ``fmt`` at the next offset aligned to ``alignment``."""
        start = (self.offset + alignment - 1) & -alignment
        values = struct.unpack_from(self.order + fmt, self.data, 4 + start)
        self.offset = start + struct.calcsize(fmt)
        return values

    def string(self) -> str:
        text, self.offset = read_string(self.data, self.order, self.offset)
        return text

    def count(self) -> int:
        return self.take("I", 4)[0]

    def array(self) -> np.ndarray:
        n = self.count()
        if not n:
            return np.empty(0)
        start = (self.offset + 7) & ~7
        values = np.frombuffer(self.data, self.order + "f8", n, 4 + start)
        self.offset = start + 8 * n
        return values

    def stamped(self, items: list) -> Stamped:
        (degraded,) = self.take("?", 1)
        return Stamped(*self.stamp, items, bool(degraded), self.string())


def read_patches(data: bytes) -> Stamped:
    """Return the header, ``PatchFields`` and trailer of a serialized ContactPatches.

    Raises
    ------
    ValueError
        On data that is not a whole plain-CDR ContactPatches.
    """
    return _read(data, "ContactPatches", _patch_fields)


def read_profiles(data: bytes) -> Stamped:
    """Return the header, ``ProfileFields`` and trailer of a serialized StressProfiles.

    Raises
    ------
    ValueError
        On data that is not a whole plain-CDR StressProfiles.
    """
    return _read(data, "StressProfiles", _profile_fields)


def _read(data: bytes, type_name: str, read_item) -> Stamped:
    """Read a header, a sequence of ``read_item(reader)`` items and the trailer."""
    try:
        cdr = _Reader(data)
        return cdr.stamped([read_item(cdr) for _ in range(cdr.count())])
    except (struct.error, ValueError) as err:
        raise ValueError(f"unreadable {type_name} ({len(data)} bytes): {err}") from None


def _patch_fields(cdr: _Reader) -> PatchFields:
    gear_name, model = cdr.string(), cdr.string()
    scalars = cdr.take(f"{len(PATCH_SCALARS)}d", 8)
    half_x, half_y = cdr.take("II", 4)
    return PatchFields(gear_name, model, *scalars, half_x, half_y, cdr.array())


def _profile_fields(cdr: _Reader) -> ProfileFields:
    name = cdr.string()
    arrays = [cdr.array() for _ in range(4)]
    return ProfileFields(name, *arrays, cdr.take("d", 8)[0])
