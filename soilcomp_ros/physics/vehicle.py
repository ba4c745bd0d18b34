"""Vehicle description: running gears, hitch and implement (seed 000 section 2.1, Fig. 1-2).

Positions are in the vehicle body frame of docs/design.md: x forward, y left, z up, origin on
the ground below the tractor's centre of gravity. All quantities are SI (kg, m, Pa).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from soilcomp_ros.physics.tires import TireLoadTable, TireSize

TRACK_SUPPORTS = ("flat", "elliptic")


def _require(condition: bool, name: str, value: object, what: str) -> None:
    """Raise ValueError naming ``name`` and ``value`` unless ``condition`` holds."""
    if not condition:
        raise ValueError(f"{name} must be {what}, got {value!r}")


def _finite(name: str, value: float) -> None:
    _require(isinstance(value, (int, float)) and math.isfinite(value), name, value, "finite")


def _positive(name: str, value: float) -> None:
    _finite(name, value)
    _require(value > 0, name, value, "> 0")


@dataclass(frozen=True)
class Wheel:
    """A tyred wheel.

    Parameters
    ----------
    name : str
        Unique gear name (e.g. ``"rear_left"``).
    x_m, y_m : float
        Contact-patch centre in the body frame, m.
    tire : TireSize
        Parsed tire size designation (width, diameter), see ``tires.parse_tire_size``.
    inflation_pa : float
        Nominal inflation pressure, Pa (readings may override it per sample).
    recommended_inflation_pa : float
        Recommended inflation pressure for the nominal load, Pa (Keller 2005 p_rec).
    pendulum_axle : bool
        True if the wheel sits on a pivoting (pendulum) axle that carries no roll moment,
        as the front axle of most tractors.
    load_table : TireLoadTable or None
        The tire's load-carrying capacity by inflation and speed; None when not known.
    frame : str
        Frame of the wheel (the frame_id its tire-pressure sensor is stamped with); "" for
        the gear's name.
    """

    name: str
    x_m: float
    y_m: float
    tire: TireSize
    inflation_pa: float
    recommended_inflation_pa: float
    pendulum_axle: bool = False
    load_table: TireLoadTable | None = None
    frame: str = ""

    def __post_init__(self) -> None:
        _require(bool(self.name), "name", self.name, "a non-empty string")
        _finite(f"{self.name}.x_m", self.x_m)
        _finite(f"{self.name}.y_m", self.y_m)
        _positive(f"{self.name}.inflation_pa", self.inflation_pa)
        _positive(f"{self.name}.recommended_inflation_pa", self.recommended_inflation_pa)

    @property
    def width_m(self) -> float:
        """Section width of the tire, m."""
        return self.tire.width_m

    @property
    def frame_id(self) -> str:
        """Frame of the wheel: ``frame``, or the gear's name."""
        return self.frame or self.name

    @property
    def lateral_lever_m(self) -> float:
        """Height above ground of the axle that carries the lateral force (unloaded radius), m."""
        return self.tire.diameter_m / 2.0


@dataclass(frozen=True)
class Track:
    """A crawler track (seed 001 Fig. 1, seed 002 Fig. 2).

    Parameters
    ----------
    name : str
        Unique gear name.
    x_m, y_m : float
        Centre of the ground-contact length in the body frame, m.
    length_m, width_m : float
        Ground-contact length L and shoe width b, m.
    roller_x_m : tuple of float
        Roller (and drive/idler wheel) positions relative to the track centre, forward
        positive, m; all within +-length_m/2.
    support : {"flat", "elliptic"}
        Geometry of the support part (seed 001 eq. 2 vs eq. 3).
    frame_height_m : float
        Height above ground of the track-frame attachment, the lever arm of the lateral force, m.
    frame : str
        Frame of the track; "" for the gear's name.
    """

    name: str
    x_m: float
    y_m: float
    length_m: float
    width_m: float
    roller_x_m: tuple[float, ...]
    support: str = "flat"
    frame_height_m: float = 0.5
    frame: str = ""

    @property
    def frame_id(self) -> str:
        """Frame of the track: ``frame``, or the gear's name."""
        return self.frame or self.name

    def __post_init__(self) -> None:
        _require(bool(self.name), "name", self.name, "a non-empty string")
        _finite(f"{self.name}.x_m", self.x_m)
        _finite(f"{self.name}.y_m", self.y_m)
        _positive(f"{self.name}.length_m", self.length_m)
        _positive(f"{self.name}.width_m", self.width_m)
        _positive(f"{self.name}.frame_height_m", self.frame_height_m)
        _require(self.support in TRACK_SUPPORTS, f"{self.name}.support", self.support,
                 f"one of {TRACK_SUPPORTS}")
        _require(len(self.roller_x_m) >= 2, f"{self.name}.roller_x_m", self.roller_x_m,
                 "at least two rollers")
        half = self.length_m / 2.0
        for x in self.roller_x_m:
            _finite(f"{self.name}.roller_x_m", x)
            _require(abs(x) <= half + 1e-9, f"{self.name}.roller_x_m", x,
                     f"within +-{half:g} m of the track centre")

    @property
    def lateral_lever_m(self) -> float:
        """Lever arm of the lateral force above the ground, m."""
        return self.frame_height_m


@dataclass(frozen=True)
class Hitch:
    """Point where the drawbar (hook, lower links) force acts on the tractor.

    Parameters
    ----------
    x_m : float
        Longitudinal position in the body frame (behind the CoG: negative), m.
    height_m : float
        Height above ground of that point, h_hk in seed 001 eq. 1-4, m. Any point on the
        force's line of action will do; for a deep tool (seed 002) it may lie below ground
        (negative).
    """

    x_m: float
    height_m: float

    def __post_init__(self) -> None:
        _finite("hitch.x_m", self.x_m)
        _finite("hitch.height_m", self.height_m)


@dataclass(frozen=True)
class Implement:
    """Mounted implement whose weight and inertia the tractor carries (seed 000 eq. 5, m_w).

    Parameters
    ----------
    mass_kg : float
        Implement mass, kg.
    x_m, height_m : float
        Implement centre of gravity in the body frame, m.
    carried_fraction : float
        Share of the implement's weight and inertia carried by the tractor (1: fully mounted,
        below 1 when a depth wheel supports the rest), dimensionless in [0, 1].
    """

    mass_kg: float
    x_m: float
    height_m: float
    carried_fraction: float = 1.0

    def __post_init__(self) -> None:
        _positive("implement.mass_kg", self.mass_kg)
        _finite("implement.x_m", self.x_m)
        _finite("implement.height_m", self.height_m)
        _require(self.height_m >= 0, "implement.height_m", self.height_m, ">= 0")
        _finite("implement.carried_fraction", self.carried_fraction)
        _require(0 <= self.carried_fraction <= 1, "implement.carried_fraction",
                 self.carried_fraction, "in [0, 1]")

    @property
    def carried_mass_kg(self) -> float:
        """Mass the tractor carries, kg."""
        return self.mass_kg * self.carried_fraction


@dataclass(frozen=True)
class Mount:
    """Where a sensor box sits on the vehicle: its frame, position and orientation.

    Parameters
    ----------
    frame : str
        Frame the box stamps its messages with (e.g. ``"imu_link"``).
    position_m : tuple of float
        Origin of the box's frame in the body frame (x forward, y left, z up from the ground
        below the centre of gravity), m.
    rpy_rad : tuple of float
        Roll, pitch and yaw of the box's axes relative to the body's (REP 103: about x, y,
        z, applied in that order, fixed axes), rad.
    """

    frame: str
    position_m: tuple[float, float, float] = (0.0, 0.0, 0.0)
    rpy_rad: tuple[float, float, float] = (0.0, 0.0, 0.0)

    def __post_init__(self) -> None:
        _require(bool(self.frame), "frame", self.frame, "a non-empty string")
        for name, values in (("position_m", self.position_m), ("rpy_rad", self.rpy_rad)):
            _require(len(values) == 3, f"{self.frame}.{name}", values, "three numbers")
            for value in values:
                _finite(f"{self.frame}.{name}", value)

    @property
    def rotation(self) -> tuple[tuple[float, ...], ...]:
        """Rotation matrix from the box's axes to the body's, R = Rz(yaw) Ry(pitch) Rx(roll)."""
        roll, pitch, yaw = self.rpy_rad
        cr, sr, cp, sp, cy, sy = (math.cos(roll), math.sin(roll), math.cos(pitch),
                                  math.sin(pitch), math.cos(yaw), math.sin(yaw))
        return ((cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr),
                (sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr),
                (-sp, cp * sr, cp * cr))


def _half_length(gear: Wheel | Track) -> float:
    """Half the ground-contact length of a track; 0 for a wheel's contact centre, m."""
    return gear.length_m / 2.0 if isinstance(gear, Track) else 0.0


@dataclass(frozen=True)
class Vehicle:
    """Tractor or crawler with its running gears.

    Parameters
    ----------
    name : str
        Vehicle name.
    mass_kg : float
        Operating mass of the tractor without implement, kg.
    cog_height_m : float
        Height of the tractor's centre of gravity above ground, m (its x and y are 0 by the
        frame definition).
    gears : tuple of Wheel or Track
        Running gears; their footprint must surround the centre of gravity.
    hitch : Hitch or None
        Drawbar attachment, None if the vehicle never pulls.
    implement : Implement or None
        Mounted implement, None if none.
    imu : Mount
        The IMU box (a GNSS/IMU box of the VBOX kind): its frame and mounting.
    hitch_frame : str
        Frame the hitch force is given in: origin at the hitch point, axes as the body's.
    """

    name: str
    mass_kg: float
    cog_height_m: float
    gears: tuple[Wheel | Track, ...]
    hitch: Hitch | None = None
    implement: Implement | None = None
    imu: Mount = Mount("imu_link")
    hitch_frame: str = "hitch"

    def __post_init__(self) -> None:
        _positive("mass_kg", self.mass_kg)
        _positive("cog_height_m", self.cog_height_m)
        _require(len(self.gears) >= 2, "gears", len(self.gears), "at least two running gears")
        names = [g.name for g in self.gears]
        _require(len(set(names)) == len(names), "gears", names, "uniquely named")
        rear = min(g.x_m - _half_length(g) for g in self.gears)
        front = max(g.x_m + _half_length(g) for g in self.gears)
        ys = [g.y_m for g in self.gears]
        _require(rear < 0 < front, "gears", f"x from {rear:g} to {front:g} m",
                 "placed around the centre of gravity (x=0 inside the wheelbase)")
        _require(min(ys) < 0 < max(ys), "gears", f"y from {min(ys):g} to {max(ys):g} m",
                 "placed around the centre of gravity (y=0 inside the track width)")

    @property
    def gear_names(self) -> tuple[str, ...]:
        """Gear names in gear order."""
        return tuple(g.name for g in self.gears)

    @property
    def total_mass_kg(self) -> float:
        """Tractor mass plus the carried share of the implement, kg."""
        carried = self.implement.carried_mass_kg if self.implement else 0.0
        return self.mass_kg + carried

    def gear(self, name: str) -> Wheel | Track:
        """Return the gear called ``name``; ValueError if there is none."""
        for g in self.gears:
            if g.name == name:
                return g
        raise ValueError(f"gear name {name!r} not in {self.gear_names}")
