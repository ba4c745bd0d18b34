"""Vehicle and soil descriptions from YAML files whose quantities carry units.

Vehicle YAML: positions are given in any convenient reference frame (e.g. x forward from the
rear axle, y left from the centreline) together with the centre of gravity in that frame; the
loader moves them to the body frame of docs/design.md (origin below the centre of gravity).
Every error names the file and the dotted key path, e.g. ``tractor.yaml: gears[0].inflation``.

A vehicle file may name a tire-table file (``tire_tables``, relative to the vehicle file): the
load-carrying capacity of tires by inflation pressure and speed (:func:`load_tire_tables`); a
wheel whose tire (size and service description, as written) is in it gets its table.
"""

from __future__ import annotations

import math
import os
from collections.abc import Callable
from typing import Any

import yaml

from soilcomp_ros.physics.units import parse_quantity
from soilcomp_ros.physics.vehicle import Hitch, Implement, Mount, Track, Vehicle, Wheel

_MISSING = object()

# Physical ranges (SI, exclusive bounds) of what a description may say: beyond them a value is
# a typo or a unit slip ("1e30 kg", "180 bar"), not a machine or a soil.
MAX_MASS_KG = 300e3
"""Heavier than any field machine (the largest combines and beet harvesters are near 60 t)."""
MAX_IMPLEMENT_MASS_KG = 100e3
MAX_REACH_M = 20.0
"""Largest |x| of a point of the machine from the reference (m): the vehicle's length."""
MAX_HALF_WIDTH_M = 10.0
"""Largest |y| of a running gear or a gauge line from the centreline (m)."""
MAX_HEIGHT_M = 10.0
MAX_INFLATION_PA = 1.2e6
"""Tire inflation beyond 12 bar: no agricultural or construction tire."""
MAX_TRACK_LENGTH_M = 20.0
MAX_TRACK_WIDTH_M = 5.0
MAX_ANGLE_RAD = 6.3
"""A full turn, for the IMU mounting angles."""
MAX_DEPTH_M = 5.0
"""Deepest soil depth a description may give (precompression, gauges)."""
MAX_PC_PA = 10e6
"""Precompression stress beyond 10 MPa: rock, not a field soil."""
MAX_ALONG_TRACK_M = 10e3


class ConfigError(ValueError):
    """A description file is invalid; the message names the file and the key path."""

    def __init__(self, path: str | os.PathLike, key: str, problem: str) -> None:
        self.path = os.fspath(path)
        self.key = key
        super().__init__(f"{self.path}: {key or '<top level>'}: {problem}")


class _Section:
    """Reads one YAML mapping, records the keys used and reports errors by key path."""

    def __init__(self, path: str | os.PathLike, data: object, prefix: str) -> None:
        self.path, self.prefix = path, prefix
        if not isinstance(data, dict):
            raise ConfigError(path, prefix, f"expected a mapping, got {type(data).__name__}")
        self.data, self.used = data, set()

    def key(self, name: str) -> str:
        """Dotted path of ``name`` inside this section."""
        return f"{self.prefix}.{name}" if self.prefix else name

    def error(self, name: str, problem: str) -> ConfigError:
        """Return a ConfigError for key ``name`` of this section."""
        return ConfigError(self.path, self.key(name), problem)

    def raw(self, name: str, default: object = _MISSING) -> Any:
        """Return the raw value of ``name``; ConfigError if missing and no default."""
        self.used.add(name)
        if name in self.data:
            return self.data[name]
        if default is _MISSING:
            raise self.error(name, "missing required field")
        return default

    def convert(self, name: str, convert: Callable[[Any], Any], default: object = _MISSING):
        """``convert(raw value)``, with ValueError turned into ConfigError for ``name``."""
        value = self.raw(name, default)
        if value is default and default is not _MISSING:
            return value
        try:
            return convert(value)
        except ValueError as exc:
            raise self.error(name, str(exc)) from None

    def quantity(self, name: str, dimension: str, *, low: float | None = None,
                 high: float | None = None, default: object = _MISSING) -> float:
        """Return a quantity with a unit in SI; ``low``/``high`` are exclusive bounds."""
        value = self.convert(name, lambda v: parse_quantity(v, dimension), default)
        if isinstance(value, float):
            self.check_range(name, value, low, high)
        return value

    def number(self, name: str, *, low: float | None = None, high: float | None = None,
               default: object = _MISSING) -> float:
        """Return a dimensionless number; ``low``/``high`` are inclusive bounds."""
        value = self.raw(name, default)
        if isinstance(value, bool) or not isinstance(value, (int, float)) \
                or not math.isfinite(value):
            raise self.error(name, f"expected a finite number, got {value!r}")
        if (low is not None and value < low) or (high is not None and value > high):
            raise self.error(name, f"{value!r} outside [{low}, {high}]")
        return float(value)

    def check_range(self, name: str, value: float, low: float | None,
                    high: float | None) -> None:
        """ConfigError for ``name`` unless low < value < high (None: no bound)."""
        if low is not None and not value > low:
            raise self.error(name, f"must be > {low:g} (SI), got {value:g}")
        if high is not None and not value < high:
            raise self.error(name, f"must be < {high:g} (SI), got {value:g}")

    def text(self, name: str, choices: tuple[str, ...] | None = None,
             default: object = _MISSING) -> str:
        """Return a string, optionally one of ``choices``."""
        value = self.raw(name, default)
        if not isinstance(value, str) or (choices and value not in choices):
            raise self.error(name, f"expected one of {choices}" if choices
                             else f"expected a string, got {value!r}")
        return value

    def flag(self, name: str, default: bool) -> bool:
        """Return a boolean."""
        value = self.raw(name, default)
        if not isinstance(value, bool):
            raise self.error(name, f"expected true or false, got {value!r}")
        return value

    def section(self, name: str, optional: bool = False) -> _Section | None:
        """Return the sub-mapping ``name``; None if optional and absent."""
        value = self.raw(name, None if optional else _MISSING)
        return None if value is None else _Section(self.path, value, self.key(name))

    def sequence(self, name: str) -> list[Any]:
        """Return a non-empty list."""
        value = self.raw(name)
        if not isinstance(value, list) or not value:
            raise self.error(name, "expected a non-empty list")
        return value

    def done(self) -> None:
        """ConfigError for the first key that no reader asked for."""
        unknown = sorted(set(self.data) - self.used, key=str)
        if unknown:
            raise self.error(str(unknown[0]), f"unknown key (known here: {sorted(self.used)})")


def _read_yaml(path: str | os.PathLike) -> _Section:
    try:
        with open(path, encoding="utf-8") as stream:
            data = yaml.safe_load(stream)
    except OSError as exc:
        raise ConfigError(path, "", f"cannot read: {exc.strerror}") from None
    except yaml.YAMLError as exc:
        raise ConfigError(path, "", f"invalid YAML: {exc}") from None
    return _Section(path, data, "")


_YAML_KEYS = {
    "x_m": "x", "y_m": "y", "height_m": "height", "mass_kg": "mass", "length_m": "length",
    "width_m": "width", "roller_x_m": "rollers", "frame_height_m": "frame_height",
    "inflation_pa": "inflation", "recommended_inflation_pa": "recommended_inflation",
    "carried_fraction": "carried_fraction", "support": "support", "cog_height_m": "cog",
    "pc_pa": "pc", "depths_m": "depths", "capacity_n": "load", "speed_mps": "speed",
    "air_entry_pa": "air_entry",
}
"""Dataclass field name -> YAML key, to name the key when a dataclass rejects a value."""


def _build(section: _Section, factory: Callable[..., Any], *args: Any) -> Any:
    """``factory(*args)`` with its ValueError reported at the offending YAML key."""
    try:
        return factory(*args)
    except ValueError as exc:
        message = str(exc)
        field = message.split(" ")[0].split(".")[-1]
        raise section.error(_YAML_KEYS.get(field, field), message) from None


def tire_key(designation: str) -> str:
    """Return the key a tire table is found by: the designation upper-cased, blanks single."""
    return " ".join(designation.upper().split())


def _wheel(gear: _Section, name: str, x: float, y: float, tables: dict) -> Wheel:
    from soilcomp_ros.physics.tires import parse_tire_size

    tire = gear.convert("tire", parse_tire_size)
    inflation = gear.quantity("inflation", "pressure", low=0.0, high=MAX_INFLATION_PA)
    recommended = gear.quantity("recommended_inflation", "pressure", low=0.0,
                                high=MAX_INFLATION_PA, default=inflation)
    return _build(gear, Wheel, name, x, y, tire, inflation, recommended,
                  gear.flag("pendulum_axle", default=False),
                  tables.get(tire_key(tire.designation)), gear.text("frame", default=""))


def _track(gear: _Section, name: str, x: float, y: float) -> Track:
    length = gear.quantity("length", "length", low=0.0, high=MAX_TRACK_LENGTH_M)
    rollers = _quantity_list(gear, "rollers", "length", -MAX_REACH_M, MAX_REACH_M)
    return _build(gear, Track, name, x, y, length,
                  gear.quantity("width", "length", low=0.0, high=MAX_TRACK_WIDTH_M),
                  rollers, gear.text("support", ("flat", "elliptic"), default="flat"),
                  gear.quantity("frame_height", "length", low=0.0, high=MAX_HEIGHT_M,
                                default=0.5),
                  gear.text("frame", default=""))


def _gear(section: _Section, index: int, cog_x: float, tables: dict) -> Wheel | Track:
    gear = _Section(section.path, section.sequence("gears")[index], f"gears[{index}]")
    kind = gear.text("type", ("wheel", "track"))
    name = gear.text("name")
    x = gear.quantity("x", "length", low=-MAX_REACH_M, high=MAX_REACH_M) - cog_x
    y = gear.quantity("y", "length", low=-MAX_HALF_WIDTH_M, high=MAX_HALF_WIDTH_M)
    result = _wheel(gear, name, x, y, tables) if kind == "wheel" else _track(gear, name, x, y)
    gear.done()
    return result


def _tire_tables(top: _Section) -> dict:
    """Return the tables of the file ``tire_tables`` names (relative to the vehicle file)."""
    if "tire_tables" not in top.data:
        return {}
    name = top.text("tire_tables")
    path = os.path.join(os.path.dirname(os.fspath(top.path)), name)
    return load_tire_tables(path)


def load_tire_tables(path: str | os.PathLike) -> dict:
    """Read a tire-table file: load-carrying capacity by inflation pressure and speed.

    Parameters
    ----------
    path : str or PathLike
        YAML file with ``tires``, a list of entries with ``tire`` (size and service
        description, e.g. ``"480/80R46 158A8"``), ``source`` (where the table comes from),
        ``inflation`` (pressures of the rows), ``speed`` (speeds of the columns) and ``load``
        (one row per pressure, one load per speed, masses such as ``"4250 kg"``: the load
        per tire, carried as weight under standard gravity).

    Returns
    -------
    dict of str to TireLoadTable
        By :func:`tire_key` of the tire.

    Raises
    ------
    ConfigError
        Unknown key, missing field, wrong unit, a table whose loads do not rise with pressure
        or rise with speed, or a tire listed twice; names file and key path.
    """
    from soilcomp_ros.physics.loads import G_MPS2
    from soilcomp_ros.physics.tires import TireLoadTable, parse_tire_size

    top = _read_yaml(path)
    tables = {}
    for index, entry in enumerate(top.sequence("tires")):
        sec = _Section(path, entry, f"tires[{index}]")
        designation = sec.convert("tire", lambda v: parse_tire_size(v).designation)
        pressures = _quantity_list(sec, "inflation", "pressure")
        speeds = _quantity_list(sec, "speed", "speed")
        rows = sec.sequence("load")
        capacity = []
        for i, row in enumerate(rows):
            if not isinstance(row, list):
                raise sec.error(f"load[{i}]", f"expected a list of {len(speeds)} loads")
            try:
                capacity.append([parse_quantity(text, "mass") * G_MPS2 for text in row])
            except ValueError as exc:
                raise sec.error(f"load[{i}]", str(exc)) from None
        source = sec.text("source")
        sec.done()
        table = _build(sec, TireLoadTable, designation, pressures, speeds, capacity, source)
        key = tire_key(designation)
        if key in tables:
            raise sec.error("tire", f"{designation!r} is listed twice")
        tables[key] = table
    top.done()
    return tables


def _x(section: _Section, default: object = _MISSING) -> float:
    """Return the ``x`` of a point of the machine (m, within MAX_REACH_M of the reference)."""
    return section.quantity("x", "length", low=-MAX_REACH_M, high=MAX_REACH_M, default=default)


def _height(section: _Section, default: object = _MISSING) -> float:
    """Return the ``height`` of a point above ground (m), down to -MAX_DEPTH_M (a buried tool)."""
    return section.quantity("height", "length", low=-MAX_DEPTH_M, high=MAX_HEIGHT_M,
                            default=default)


def load_vehicle(path: str | os.PathLike) -> Vehicle:
    """Read a vehicle description.

    Parameters
    ----------
    path : str or PathLike
        YAML file with ``name``, ``mass``, ``cog`` (x, height), ``gears`` (each with an
        optional ``frame``) and optional ``hitch`` (x, height, frame), ``implement`` (mass,
        x, height, carried_fraction), ``imu`` (frame, x, y, height, roll, pitch, yaw: where
        the IMU box sits and how it is turned; default: frame imu_link, at the body origin,
        aligned with the body axes) and ``tire_tables`` (a :func:`load_tire_tables` file,
        relative to this one).

    Returns
    -------
    Vehicle
        Vehicle in the body frame, SI units.

    Raises
    ------
    ConfigError
        Unknown key, missing field, wrong unit, impossible value or one outside its physical
        range (mass up to MAX_MASS_KG, positions within MAX_REACH_M, ...); names file and key
        path.
    """
    top = _read_yaml(path)
    name = top.text("name")
    mass = top.quantity("mass", "mass", low=0.0, high=MAX_MASS_KG)
    cog = top.section("cog")
    cog_x = _x(cog)
    cog_height = cog.quantity("height", "length", low=0.0, high=MAX_HEIGHT_M)
    cog.done()
    hitch = implement = None
    hitch_frame = "hitch"
    if (sec := top.section("hitch", optional=True)) is not None:
        hitch = _build(sec, Hitch, _x(sec) - cog_x, _height(sec))
        hitch_frame = sec.text("frame", default="hitch")
        sec.done()
    imu = Mount("imu_link")
    if (sec := top.section("imu", optional=True)) is not None:
        position = (_x(sec, default=cog_x) - cog_x,
                    sec.quantity("y", "length", low=-MAX_HALF_WIDTH_M, high=MAX_HALF_WIDTH_M,
                                 default=0.0),
                    _height(sec, default=0.0))
        angles = tuple(sec.quantity(a, "angle", low=-MAX_ANGLE_RAD, high=MAX_ANGLE_RAD,
                                    default=0.0) for a in ("roll", "pitch", "yaw"))
        imu = _build(sec, Mount, sec.text("frame", default="imu_link"), position, angles)
        sec.done()
    if (sec := top.section("implement", optional=True)) is not None:
        implement = _build(sec, Implement,
                           sec.quantity("mass", "mass", low=0.0, high=MAX_IMPLEMENT_MASS_KG),
                           _x(sec) - cog_x, _height(sec),
                           sec.number("carried_fraction", low=0.0, high=1.0, default=1.0))
        sec.done()
    tables = _tire_tables(top)
    gears = tuple(_gear(top, i, cog_x, tables) for i in range(len(top.sequence("gears"))))
    top.done()
    return _build(top, Vehicle, name, mass, cog_height, gears, hitch, implement, imu,
                  hitch_frame)


_SOIL_FIELDS = (
    # (Soil field, YAML key, dimension or None for a plain number, physical range in SI:
    # exclusive for quantities, inclusive for numbers; the Soil checks its own limits too)
    ("kc", "kc", "stiffness_c", (-1e7, 1e7)),
    ("kphi", "kphi", "stiffness_phi", (0.0, 1e9)),
    ("n", "n", None, (0.05, 3.0)),
    ("cohesion_pa", "cohesion", "pressure", (None, 1e6)),
    ("friction_angle_rad", "friction_angle", "angle", (None, None)),
    ("shear_modulus_k_m", "shear_modulus_k", "length", (0.0, 1.0)),
    ("concentration_factor", "concentration_factor", None, (1.0, 20.0)),
    ("bulk_density_kg_m3", "bulk_density", "density", (100.0, None)),
    ("clay_fraction", "clay_fraction", None, (None, None)),
    ("matric_suction_pa", "matric_suction", "pressure", (0.0, 1e9)),
    ("shear_limit_m", "shear_limit", "length", (0.0, 1.0)),
    ("compression_index", "compression_index", None, (0.0, 2.0)),
)
_REQUIRED_SOIL_FIELDS = ("kc", "kphi", "n", "cohesion_pa", "friction_angle_rad")


def _quantity_list(section: _Section, name: str, dimension: str, low: float | None = None,
                   high: float | None = None) -> tuple[float, ...]:
    """Return a non-empty list of quantities in SI; ``low``/``high`` are exclusive bounds."""
    values = []
    for i, text in enumerate(section.sequence(name)):
        try:
            values.append(parse_quantity(text, dimension))
        except ValueError as exc:
            raise section.error(f"{name}[{i}]", str(exc)) from None
        section.check_range(f"{name}[{i}]", values[-1], low, high)
    return tuple(values)


def _precompression(top: _Section, fields: dict[str, Any]):
    """Pc profile: a table (depths, pc) or a pedotransfer model over given depths."""
    from soilcomp_ros.physics.soil import PEDOTRANSFER_MODELS, StrengthProfile

    sec = top.section("precompression", optional=True)
    if sec is None:
        return None
    depths = _quantity_list(sec, "depths", "length", high=MAX_DEPTH_M)
    if "pedotransfer" in sec.data:
        model = sec.text("pedotransfer", PEDOTRANSFER_MODELS)
        sec.done()
        return _build(sec, StrengthProfile.from_pedotransfer, depths,
                      fields.get("clay_fraction"), fields.get("matric_suction_pa"),
                      fields.get("bulk_density_kg_m3"), model)
    pc = _quantity_list(sec, "pc", "pressure", 0.0, MAX_PC_PA)
    sec.done()
    return _build(sec, StrengthProfile, depths, pc)


def _water_retention(top: _Section):
    """Return the van Genuchten water retention curve of the soil file, None without one."""
    from soilcomp_ros.physics.soil import WaterRetention

    sec = top.section("water_retention", optional=True)
    if sec is None:
        return None
    retention = _build(sec, WaterRetention,
                       sec.number("residual_water_content", low=0.0, high=1.0),
                       sec.number("saturated_water_content", low=0.0, high=1.0),
                       sec.quantity("air_entry", "pressure", low=0.0), sec.number("n"))
    sec.done()
    return retention


def load_soil(path: str | os.PathLike):
    """Read a soil description into ``soil.Soil``.

    Parameters
    ----------
    path : str or PathLike
        YAML file with ``name``, ``kc``, ``kphi``, ``n``, ``cohesion``, ``friction_angle`` and
        optional ``shear_modulus_k``, ``concentration_factor``, ``bulk_density``,
        ``clay_fraction``, ``matric_suction``, ``shear_limit``, ``compression_index``,
        ``precompression`` (either ``depths`` + ``pc`` lists or ``depths`` + ``pedotransfer``
        model name) and ``water_retention`` (van Genuchten: ``residual_water_content``,
        ``saturated_water_content``, ``air_entry`` = 1 / alpha as a pressure, ``n``).

    Returns
    -------
    soil.Soil
        The soil, SI units.

    Raises
    ------
    ConfigError
        Unknown key, missing field, wrong unit or impossible value; names file and key path.
    """
    from soilcomp_ros.physics.soil import Soil

    top = _read_yaml(path)
    fields: dict[str, Any] = {"name": top.text("name")}
    for field, key, dimension, (low, high) in _SOIL_FIELDS:
        default = _MISSING if field in _REQUIRED_SOIL_FIELDS else None
        if dimension is None:
            value = top.number(key, low=low, high=high) \
                if key in top.data or default is _MISSING else None
        else:
            value = top.quantity(key, dimension, low=low, high=high, default=default)
        if value is not None:
            fields[field] = value
    fields["precompression"] = _precompression(top, fields)
    fields["water_retention"] = _water_retention(top)
    top.done()
    return _build(top, _soil_factory(Soil), fields)


def _soil_factory(soil_class: type) -> Callable[[dict[str, Any]], Any]:
    """Build a Soil from a field dict, naming YAML keys in its ValueError messages."""
    keys = {field: key for field, key, _, _ in _SOIL_FIELDS}

    def build(fields: dict[str, Any]):
        try:
            return soil_class(**fields)
        except ValueError as exc:
            message = str(exc)
            field = message.split(" ")[0]
            raise ValueError(f"{keys.get(field, field)} {message}") from None

    return build
