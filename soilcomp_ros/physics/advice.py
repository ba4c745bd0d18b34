"""What would bring the soil out of compaction risk: inflation, wheel load, or drier soil.

From the verdict's own physics (:class:`~soilcomp_ros.physics.model.CompactionModel`: the
tire or track contact, Frohlich stress, sigma_z / Pc in the risk classes at the assessed
depths) at one operating point (load, load shifts and inflation of every running gear, the
speed, the soil strength), :meth:`Advisor.advise` gives

per running gear, against its own profile (the per-gear verdict):

* the inflation pressure within the tire's admissible range at its load and speed
  (``TireLoadTable.inflation_range``: its table's lowest pressure for the load up to its
  highest) that gives the lowest worst sigma_z / Pc, and the level it reaches, searched over
  the range in steps of ``inflation_step_pa`` (with its ends and the current pressure);
* the largest wheel load at which the gear stays at NO RISK and at RISK at its current
  inflation (a bracketed secant search in log load, to ``tolerance`` of the class bound);

for the vehicle, against the vehicle profile (all gears superposed, the overall verdict):

* the level with every tire at its advised pressure;
* the largest change of the vertical load at one site (the hitch: implement, drawbar load;
  or the centre of gravity: ballast, tank fill) at which the vehicle is at NO RISK, every
  tire at its advised pressure and, where the new load needs more, at its table's lowest
  pressure for it (negative: take that much off). The change is spread over the gears by the
  rigid-body split of the vehicle (seed 000 eq. 5): a vertical point force at the hitch, or
  a load spread like the vehicle's own weight; the shift of each gear's load resultant
  follows the new total load (lateral: seed 000 sec. 4.3.3; along a track: seed 001 Fig. 1);
* the Pc the machine as it runs would need for NO RISK and, where Pc comes from a
  pedotransfer function of matric suction (Schjonning & Lamande 2018, Severiano et al. 2013),
  the suction (the drier soil) at which it would be at NO RISK.

Inflation cannot help the subsoil: there the stress follows the wheel load, not the inflation
pressure (Arvidsson and Keller 2007, Soil & Tillage Research 96: inflation had very little
influence from 30 cm down, wheel load a very large one). Tracks and tires without a table get
load advice only. SI units throughout.
"""
from __future__ import annotations

import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from enum import IntEnum

import numpy as np

from soilcomp_ros.physics.contact import ContactPatch
from soilcomp_ros.physics.loads import LoadDistribution, Readings
from soilcomp_ros.physics.risk import RISK_CLASSES, TERRANIMO, RiskClasses, RiskLevel
from soilcomp_ros.physics.soil import WILTING_POINT_SUCTION_PA, StrengthProfile
from soilcomp_ros.physics.tires import InflationRange
from soilcomp_ros.physics.vehicle import Track, Wheel

SUBSOIL_DEPTH_M = 0.3
"""Depth from which inflation has very little influence on stress (Arvidsson & Keller 2007)."""
INFLATION_STEP_PA = 10e3
"""Default step of the inflation pressures searched (0.1 bar, as a tire's pressure is set)."""
TOLERANCE = 0.02
"""Default relative distance below a class bound at which a load limit is accepted."""
PRESSURE_TOLERANCE_PA = 5e3
"""Default accuracy of a measured inflation pressure (Pa): closer to the table is within it."""
STRENGTH_MARGIN = 1e-3
"""Relative margin that puts a required Pc or suction strictly inside the NO RISK band."""
LOAD_SITES = ("hitch", "centre_of_gravity")
MAX_STEPS = 12
"""Most model evaluations a load search takes."""


class AdviceReason(IntEnum):
    """What the advice for one running gear is (GearAdvice.msg has the same constants)."""

    NO_ACTION = 0
    """At NO RISK as it runs, its tire within its table."""
    LOWER_INFLATION = 1
    """A lower pressure within the table reduces the risk level (or brings the tire into it)."""
    INFLATION_CANNOT_HELP = 2
    """No pressure within the table lowers the level: load or timing."""
    RAISE_INFLATION = 3
    """Below its table's lowest pressure for its load and speed: raise it (at a cost)."""
    TIRE_OVERLOADED = 4
    """More load than its table carries at any pressure at this speed: load advice only."""
    NO_TIRE_DATA = 5
    """No load/inflation table for the tire: load advice only."""
    TRACK = 6
    """A track: load advice only."""
    LIFTED = 7
    """Off the ground: nothing to advise."""


@dataclass(frozen=True)
class OperatingPoint:
    """What the machine does at one instant, as the advice starts from it.

    Parameters
    ----------
    load_n, lateral_shift_m, longitudinal_shift_m : sequence of float
        Per gear (vehicle order): vertical load (N) and shift of its resultant across
        (+ left) and along (+ forward) the gear (m), as in ``GearLoads``.
    inflation_pa : Mapping[str, float]
        Inflation pressure per tire name, Pa; tires missing here run at their nominal.
    speed_mps : float or None
        Ground speed (m/s); None when unknown (tire tables are then read at their highest
        speed, the most demanding).
    patches : sequence of ContactPatch, optional
        The contact patches of this point when known (from the dynamics stage): the current
        state is then judged on them, as the verdict was.
    site_load_n : float or None
        The vertical load the advisor's load site carries now (N, down), when known (the
        hitch's from its force sensor): no more can come off it.
    """

    load_n: Sequence[float]
    lateral_shift_m: Sequence[float]
    longitudinal_shift_m: Sequence[float]
    inflation_pa: Mapping[str, float] = field(default_factory=dict)
    speed_mps: float | None = None
    patches: Sequence[ContactPatch] | None = None
    site_load_n: float | None = None


@dataclass(frozen=True)
class GearAdvice:
    """The advice for one running gear (SI units).

    Attributes
    ----------
    name : str
        Gear name.
    is_track : bool
        A track (else a tire).
    load_n : float
        Its load as it runs, N.
    inflation_pa : float
        Its inflation as it runs, Pa (NaN for a track).
    level, worst_ratio, limiting_depth_m
        Its verdict as it runs: level, worst sigma_z / Pc and the depth of it (m).
    allowed : InflationRange or None
        Its table's admissible inflation at its load and speed; None without a table.
    advised_inflation_pa : float
        The pressure within ``allowed`` with the lowest worst ratio, Pa; NaN when there is
        no inflation advice (track, no table, overloaded, lifted).
    advised_level, advised_ratio
        The level and worst ratio at that pressure (its current ones when NaN).
    max_load_n : dict of RiskLevel to float
        The largest load at which it stays at NO_RISK and at RISK at its current inflation,
        N (NaN when no load is: a gear at risk under any load).
    reason : AdviceReason
        What the advice is.
    note : str
        Why, where the reason needs it (the tire's overload, a missing table...).
    plan_load_n, plan_inflation_pa : float
        Its load and inflation under the vehicle's load change to ``Advice.plan_level``
        (``Advice.load_change_n`` of that level), N and Pa (NaN for a track's inflation);
        with no change when there is none.
    """

    name: str
    is_track: bool
    load_n: float
    inflation_pa: float
    level: RiskLevel
    worst_ratio: float
    limiting_depth_m: float
    allowed: InflationRange | None
    advised_inflation_pa: float
    advised_level: RiskLevel
    advised_ratio: float
    max_load_n: dict[RiskLevel, float]
    reason: AdviceReason
    note: str = ""
    plan_load_n: float = math.nan
    plan_inflation_pa: float = math.nan

    @property
    def has_inflation_advice(self) -> bool:
        """True when the gear has an advised inflation pressure."""
        return not math.isnan(self.advised_inflation_pa)


@dataclass(frozen=True)
class Advice:
    """The advice for the vehicle at one operating point (SI units).

    Attributes
    ----------
    level, worst_ratio, limiting_depth_m
        The overall verdict as it runs (vehicle profile): level, worst sigma_z / Pc and its
        depth (m).
    gears : tuple of GearAdvice
        Per gear, vehicle order.
    speed_mps : float
        The speed the tire tables were read at (m/s).
    speed_note : str
        Why that speed, when it is not the measured one.
    advised_level, advised_ratio
        The overall verdict with every tire at its advised pressure.
    load_site : str
        Where the load change acts: "hitch" or "centre_of_gravity".
    site_load_n : float or None
        The vertical load the site carries now (N), when known.
    load_change_n : dict of RiskLevel to float
        The largest change of the vertical load at ``load_site`` at which the vehicle is at
        NO_RISK and at RISK with the gears' plan inflation (N; negative: take off); NaN where
        none is.
    load_change_note : str
        Why there is none for NO_RISK.
    plan_level : RiskLevel or None
        The best level a load change at the site reaches (NO_RISK, else RISK), the one of the
        gears' plan loads and inflation; None when none does.
    pc_pa, required_pc_pa : float
        Pc at ``limiting_depth_m`` and the least Pc at which every assessed depth would be at
        NO RISK as the machine runs, at that depth (Pa).
    pc_source : str
        Where Pc comes from ("configured", or the pedotransfer function).
    suction_pa, required_suction_pa : float
        Where Pc is a pedotransfer function of matric suction: the suction of the current
        Pc and the suction at which the machine as it runs would be at NO RISK (Pa);
        NaN otherwise, or when drying cannot get there.
    moisture_note : str
        Why there is no required suction.
    classes : RiskClasses
        The risk classes.
    """

    level: RiskLevel
    worst_ratio: float
    limiting_depth_m: float
    gears: tuple[GearAdvice, ...]
    speed_mps: float
    speed_note: str
    advised_level: RiskLevel
    advised_ratio: float
    load_site: str
    site_load_n: float | None
    load_change_n: dict[RiskLevel, float]
    load_change_note: str
    plan_level: RiskLevel | None
    pc_pa: float
    required_pc_pa: float
    pc_source: str
    suction_pa: float
    required_suction_pa: float
    moisture_note: str
    classes: RiskClasses = TERRANIMO

    def gear(self, name: str) -> GearAdvice:
        """Return the advice of the gear called ``name``."""
        for gear in self.gears:
            if gear.name == name:
                return gear
        raise ValueError(f"no gear {name!r} in the advice ({[g.name for g in self.gears]})")


def level_ceiling(classes: RiskClasses, level: RiskLevel) -> float:
    """Return the ratio sigma_z / Pc below which a verdict is at ``level`` or better (inf)."""
    for bound, above in zip(classes.bounds, classes.levels[1:], strict=True):
        if above > level:
            return bound
    return math.inf


@dataclass(frozen=True)
class _Worst:
    """The worst cell of a stress profile against Pc: its sigma_z / Pc and depth (m)."""

    ratio: float
    depth_m: float


class _Search:
    """The largest x at which phi(x) < 0, for phi rising with x through 0 (a class bound).

    From the points known it steps toward the crossing (a first guess, then secants through
    the latest two points), brackets it and closes in by interpolation aimed just below the
    bound, until a feasible point lies within ``log(1 - tolerance)`` of it or the bracket is
    narrower than ``x_tolerance``. Every point returned was evaluated: its promise holds.

    Parameters
    ----------
    phi : callable
        log(ratio(x) / bound); -inf where the ratio is 0.
    low, high : float
        The domain of x searched.
    tolerance : float
        Relative distance below the bound (in the ratio) that is close enough.
    x_tolerance : float
        Bracket width that is close enough.
    """

    def __init__(self, phi: Callable[[float], float], low: float, high: float,
                 tolerance: float, x_tolerance: float) -> None:
        self.phi, self.low, self.high = phi, low, high
        self.accept = math.log1p(-tolerance)
        self.aim = 0.5 * self.accept
        self.x_tolerance = x_tolerance
        self.points: list[tuple[float, float]] = []

    def largest(self, guess: float) -> tuple[float, float] | None:
        """Return (x, phi) of the feasible point found; None when none is in the domain."""
        feasible = max((p for p in self.points if p[1] < 0.0), default=None)
        infeasible = min((p for p in self.points if p[1] >= 0.0), default=None)
        x = guess
        for _ in range(MAX_STEPS):
            if feasible and (feasible[1] >= self.accept or feasible[0] >= self.high):
                return feasible
            if feasible and infeasible:
                (x0, p0), (x1, p1) = feasible, infeasible
                if x1 - x0 <= self.x_tolerance:
                    return feasible
                x = x0 + (self.aim - p0) * (x1 - x0) / (p1 - p0) \
                    if math.isfinite(p0) and math.isfinite(p1) else 0.5 * (x0 + x1)
                x = min(max(x, x0 + 0.05 * (x1 - x0)), x1 - 0.05 * (x1 - x0))
            elif feasible:                                  # all below: go up
                x = min(x, self.high) if math.isfinite(x) and x > feasible[0] else self.high
            else:                                           # all above: go down
                if infeasible[0] <= self.low:
                    return None
                x = max(x, self.low) if math.isfinite(x) and x < infeasible[0] else self.low
            value = self.phi(x)
            self.points.append((x, value))
            if value < 0.0:
                feasible = max(feasible or (x, value), (x, value))
            else:
                infeasible = min(infeasible or (x, value), (x, value))
            x = secant(self.points, self.aim)
        return feasible


def secant(points: Sequence[tuple[float, float]], target: float) -> float:
    """Return the x at which y reaches ``target`` on the line through the latest two points."""
    finite = [p for p in points if math.isfinite(p[1])][-2:]
    if len(finite) < 2 or finite[0][1] == finite[1][1]:
        return math.nan
    (xa, ya), (xb, yb) = finite
    return xb + (target - yb) * (xb - xa) / (yb - ya)


class Advisor:
    """Advice at one operating point, from one model's physics.

    Parameters
    ----------
    model : CompactionModel
        The vehicle on its soil (contact, stress).
    classes : RiskClasses or str
        Risk classes of sigma_z / Pc (as the comparator's).
    min_depth_m : float
        Depths assessed: this and deeper (m), as the comparator's ``risk_min_depth``.
    inflation_step_pa : float
        Step of the inflation pressures searched (Pa).
    load_site : {"hitch", "centre_of_gravity"}
        Where the vehicle's load change acts; "hitch" needs a vehicle with one.
    tolerance : float
        A load limit lies within this fraction below its class bound (in sigma_z / Pc).
    pressure_tolerance_pa : float
        A measured inflation this close to its table's range counts as within it (Pa): the
        accuracy of a tire pressure sensor.
    """

    def __init__(self, model, classes: RiskClasses | str = TERRANIMO, min_depth_m: float = 0.0,
                 inflation_step_pa: float = INFLATION_STEP_PA, load_site: str = "hitch",
                 tolerance: float = TOLERANCE,
                 pressure_tolerance_pa: float = PRESSURE_TOLERANCE_PA) -> None:
        if isinstance(classes, str):
            if classes not in RISK_CLASSES:
                raise ValueError(f"classes must be one of {sorted(RISK_CLASSES)}, "
                                 f"got {classes!r}")
            classes = RISK_CLASSES[classes]
        if model.strength is None:
            raise ValueError(f"soil {model.soil.name!r} has no precompression stress: no "
                             "advice")
        rows = model.depths_m >= min_depth_m
        if not (math.isfinite(min_depth_m) and rows.any()):
            raise ValueError(f"min_depth_m {min_depth_m!r} m is below the deepest profile "
                             f"depth ({model.depths_m.max():g} m)")
        if not (math.isfinite(inflation_step_pa) and inflation_step_pa > 0.0):
            raise ValueError(f"inflation_step_pa must be > 0, got {inflation_step_pa!r}")
        if not 0.0 < tolerance < 0.5:
            raise ValueError(f"tolerance must be in (0, 0.5), got {tolerance!r}")
        if load_site not in LOAD_SITES:
            raise ValueError(f"load_site must be one of {LOAD_SITES}, got {load_site!r}")
        vehicle = model.vehicle
        if load_site == "hitch" and vehicle.hitch is None:
            load_site = "centre_of_gravity"
        self.model, self.classes, self.load_site = model, classes, load_site
        if not (math.isfinite(pressure_tolerance_pa) and pressure_tolerance_pa >= 0.0):
            raise ValueError(f"pressure_tolerance_pa must be >= 0, got {pressure_tolerance_pa!r}")
        self.inflation_step_pa, self.tolerance = inflation_step_pa, tolerance
        self.pressure_tolerance_pa = pressure_tolerance_pa
        self.depths_m = model.depths_m[rows]
        self._rows = rows
        self.ceiling = {level: level_ceiling(classes, level)
                        for level in (RiskLevel.NO_RISK, RiskLevel.RISK)}
        self._shares, self._site_x_m = self._site(load_site)
        x = np.array([g.x_m for g in vehicle.gears])
        self._gear_x_m = x
        self._along_track = bool(np.ptp(x) <= 1e-9)   # the pitch moment moves the resultant
        self.gear_classes = model.gear_classes
        self._patches: dict[tuple, ContactPatch] = {}
        self._worsts: dict[tuple, _Worst] = {}

    def _site(self, site: str) -> tuple[np.ndarray, float]:
        """Return the share of each gear in a vertical load at the site (-), and its x (m).

        The rigid-body split of the vehicle (loads.LoadDistribution, seed 000 eq. 5): a unit
        push down on the hitch, or a unit load spread like the vehicle's weight (its
        vertical-acceleration column, over the mass).
        """
        split = LoadDistribution(self.model.vehicle)
        vehicle = self.model.vehicle
        if site == "hitch":
            return split(Readings(drawbar_vertical_n=1.0)).drawbar_n, vehicle.hitch.x_m
        implement = vehicle.implement
        moment = implement.carried_mass_kg * implement.x_m if implement else 0.0
        mass = vehicle.total_mass_kg
        return split(Readings(accel_z_mps2=1.0)).vertical_n / mass, moment / mass

    # --- the physics of one gear and of the vehicle ----------------------------------------

    def _worst(self, vertical_pa: np.ndarray, pc_pa: np.ndarray) -> _Worst:
        ratios = vertical_pa[self._rows] / pc_pa[:, None]
        row, column = np.unravel_index(int(ratios.argmax()), ratios.shape)
        return _Worst(float(ratios[row, column]), float(self.depths_m[row]))

    def _key(self, index: int, load_n: float, lateral_m: float, along_m: float,
             inflation_pa: float | None) -> tuple:
        """Return the key of a gear's patch: gears of one class (model.gear_classes) share it."""
        return (self.gear_classes[index], float(load_n), float(lateral_m), float(along_m),
                inflation_pa)

    def _patch(self, index: int, load_n: float, lateral_m: float, along_m: float,
               inflation_pa: float | None) -> ContactPatch:
        """Return the gear's patch (model.gear_patch), once per key and advice."""
        key = self._key(index, load_n, lateral_m, along_m, inflation_pa)
        if key not in self._patches:
            self._patches[key] = self.model.gear_patch(index, load_n, lateral_m, along_m,
                                                       inflation_pa)
        return self._patches[key]

    def _gear_worst(self, index: int, load_n: float, lateral_m: float, along_m: float,
                    inflation_pa: float | None, pc_pa: np.ndarray) -> _Worst:
        """Return the gear's own verdict at a load and inflation, once per key and advice."""
        if not load_n > 0.0:
            return _Worst(0.0, math.nan)
        key = self._key(index, load_n, lateral_m, along_m, inflation_pa)
        if key not in self._worsts:
            patch = self._patch(index, load_n, lateral_m, along_m, inflation_pa)
            self._worsts[key] = self._worst(self.model.gear_profile(index, patch).vertical_pa,
                                            pc_pa)
        return self._worsts[key]

    def _vehicle_worst(self, loads, lateral, along, inflation, pc_pa) -> _Worst:
        """Return the overall verdict (vehicle profile) of loads, shifts and inflation."""
        gears = self.model.vehicle.gears
        patches = [self._patch(i, loads[i], lateral[i], along[i], inflation.get(g.name))
                   for i, g in enumerate(gears)]
        return self._worst(self.model.profiles(patches).vehicle.vertical_pa, pc_pa)

    def _level(self, ratio: float) -> RiskLevel:
        return self.classes.level_of(ratio)

    # --- advice ----------------------------------------------------------------------------

    def advise(self, point: OperatingPoint, strength: StrengthProfile | None = None) -> Advice:
        """Return the advice at ``point`` against ``strength`` (default the soil's Pc).

        Raises
        ------
        ValueError
            On a point that does not fit the vehicle (gear count, negative loads...).
        """
        model = self.model
        gears = model.vehicle.gears
        n = len(gears)
        loads = np.asarray(point.load_n, dtype=float)
        lateral = np.asarray(point.lateral_shift_m, dtype=float)
        along = np.asarray(point.longitudinal_shift_m, dtype=float)
        if not (loads.shape == lateral.shape == along.shape == (n,)):
            raise ValueError(f"an operating point needs {n} loads and shifts, one per gear")
        if not (np.all(np.isfinite(loads)) and np.all(np.isfinite(lateral))
                and np.all(np.isfinite(along))):
            raise ValueError("operating point loads and shifts must be finite")
        strength = model.strength if strength is None else strength
        pc = strength.at(self.depths_m)
        self._patches, self._worsts = {}, {}
        inflation = {g.name: float(point.inflation_pa.get(g.name, g.inflation_pa))
                     for g in gears if isinstance(g, Wheel)}
        speed, speed_note = self._speed(point.speed_mps)
        patches = list(point.patches) if point.patches is not None else \
            [self._patch(i, loads[i], lateral[i], along[i], inflation.get(g.name))
             for i, g in enumerate(gears)]
        profiles = model.profiles(patches)
        overall = self._worst(profiles.vehicle.vertical_pa, pc)
        own = [self._worst(p.vertical_pa, pc) for p in profiles.per_gear]
        advice = [self._gear_advice(i, loads, lateral, along, inflation, speed, own[i], pc)
                  for i in range(n)]
        advised, changes, note, plan_level, planned = self._load_plan(
            advice, point, loads, lateral, along, speed, pc)
        moisture = self._moisture(profiles.vehicle.vertical_pa, strength, pc)
        return Advice(self._level(overall.ratio), overall.ratio, overall.depth_m,
                      tuple(planned), speed, speed_note, self._level(advised.ratio),
                      advised.ratio, self.load_site, point.site_load_n, changes, note,
                      plan_level, *moisture, classes=self.classes)

    def _speed(self, speed_mps: float | None) -> tuple[float, str]:
        """Return the speed tire tables are read at, and why when it is not the measured one."""
        tables = [g.load_table for g in self.model.vehicle.gears
                  if isinstance(g, Wheel) and g.load_table is not None]
        if speed_mps is not None and math.isfinite(speed_mps) and speed_mps >= 0.0:
            return float(speed_mps), ""
        fastest = max((t.speed_mps[-1] for t in tables), default=0.0)
        return fastest, (f"speed unknown: tire tables read at {fastest * 3.6:.0f} km/h" if tables
                         else "speed unknown")

    def _gear_advice(self, i: int, loads, lateral, along, inflation, speed: float,
                     now: _Worst, pc: np.ndarray) -> GearAdvice:
        gear = self.model.vehicle.gears[i]
        load = float(loads[i])
        pressure = inflation.get(gear.name, math.nan)
        level = self._level(now.ratio)
        common = dict(name=gear.name, is_track=isinstance(gear, Track), load_n=load,
                      inflation_pa=pressure, level=level, worst_ratio=now.ratio,
                      limiting_depth_m=now.depth_m)
        if not load > 0.0:
            return GearAdvice(**common, allowed=None, advised_inflation_pa=math.nan,
                              advised_level=level, advised_ratio=now.ratio,
                              max_load_n=dict.fromkeys(self.ceiling, math.nan),
                              reason=AdviceReason.LIFTED, note="off the ground")
        tire_pressure = None if isinstance(gear, Track) else pressure

        def ratio_at_load(f: float) -> float:
            return self._gear_worst(i, f, lateral[i], along[i], tire_pressure, pc).ratio

        max_load = self._load_limits(ratio_at_load, load, now.ratio, float(np.sum(loads)))
        no_inflation = dict(advised_inflation_pa=math.nan, advised_level=level,
                            advised_ratio=now.ratio, max_load_n=max_load)
        if isinstance(gear, Track):
            return GearAdvice(**common, allowed=None, **no_inflation,
                              reason=AdviceReason.TRACK, note="a track: load advice only")
        table = gear.load_table
        if table is None:
            return GearAdvice(**common, allowed=None, **no_inflation,
                              reason=AdviceReason.NO_TIRE_DATA,
                              note=f"no load/inflation table for tire "
                                   f"{gear.tire.designation!r}: load advice only")
        allowed = table.inflation_range(load, speed)
        if not allowed.admissible:
            return GearAdvice(**common, allowed=allowed, **no_inflation,
                              reason=AdviceReason.TIRE_OVERLOADED, note=allowed.reason)
        slack = self.pressure_tolerance_pa
        below, above = pressure < allowed.low_pa - slack, pressure > allowed.high_pa + slack
        within = not (below or above)
        if within and level == RiskLevel.NO_RISK:
            return GearAdvice(**common, allowed=allowed, advised_inflation_pa=pressure,
                              advised_level=level, advised_ratio=now.ratio,
                              max_load_n=max_load, reason=AdviceReason.NO_ACTION)
        best_pressure, best_ratio = self._best_inflation(
            lambda p: self._gear_worst(i, load, lateral[i], along[i], p, pc).ratio,
            allowed, pressure if within else None, now.ratio)
        best_level = self._level(best_ratio)
        note = f"above its table's {allowed.high_pa / 1e5:.1f} bar" if above else ""
        if below:
            reason = AdviceReason.RAISE_INFLATION
            note = (f"below its table's {allowed.low_pa / 1e5:.2f} bar for "
                    f"{load / 1e3:.1f} kN at {speed * 3.6:.0f} km/h")
        elif best_level < level or level == RiskLevel.NO_RISK:      # or into its table
            reason = AdviceReason.LOWER_INFLATION
        else:
            reason = AdviceReason.INFLATION_CANNOT_HELP
        return GearAdvice(**common, allowed=allowed, advised_inflation_pa=best_pressure,
                          advised_level=best_level, advised_ratio=best_ratio,
                          max_load_n=max_load, reason=reason, note=note)

    def _candidates(self, allowed: InflationRange, current: float | None) -> np.ndarray:
        """Return the pressures searched: the range's ends, the steps between, the current one."""
        step = self.inflation_step_pa
        low, high = float(math.ceil(allowed.low_pa)), allowed.high_pa    # whole Pa, carrying
        grid = np.arange(math.ceil(low / step - 1e-9) * step, high + 1e-6, step)
        values = [low, *grid, high] + ([current] if current is not None else [])
        return np.unique(np.clip(values, low, high))

    def _best_inflation(self, ratio_at: Callable[[float], float], allowed: InflationRange,
                        current: float | None, current_ratio: float) -> tuple[float, float]:
        """Return the pressure of the range with the lowest worst ratio, and that ratio.

        The pressures of :meth:`_candidates` are judged in ascending order until the ratio
        rises: the least of a ratio that falls, then rises with the pressure, or only rises.
        Under Keller (2005) it only rises: the peak stress 34.4 + 1.13 p + 0.72 F - 33.4
        ln(p / p_rec) kPa grows with p above 29.6 kPa, and the contact length 0.47 + 0.11 D^2 -
        0.16 ln(p / p_rec) m shortens, so the range's lowest pressure is the usual answer and
        the scan stops at the second. Ties go to the current pressure, then to the lower one.
        """
        best = None
        for pressure in self._candidates(allowed, current):
            ratio = current_ratio if pressure == current else ratio_at(float(pressure))
            if best is not None and ratio > best[2]:
                break
            key = (ratio, pressure != current, pressure)
            if best is None or key < best[0]:
                best = (key, float(pressure), ratio)
        return best[1], best[2]

    def _limits(self, log_ratio_at: Callable[[float], float], x0: float, log_ratio0: float,
                low: float, high: float, first_guess: Callable[[float], float],
                x_tolerance: float) -> dict[RiskLevel, float]:
        """Return the largest x at each level's ceiling (NaN where none in [low, high] is below).

        ``log_ratio_at(x)`` is log(worst ratio); ``first_guess(log ceiling)`` the first x
        tried. The levels share their points: the second starts from a secant through the
        two of the first nearest to its ceiling.
        """
        known = [(x0, log_ratio0)]
        limits = {}
        for level, ceiling in self.ceiling.items():
            bound = math.log(ceiling)
            search = _Search(lambda x, bound=bound: log_ratio_at(x) - bound, low, high,
                             self.tolerance, x_tolerance)
            search.points = [(x, value - bound) for x, value in known]
            nearest = sorted((p for p in known if math.isfinite(p[1])),
                             key=lambda p: abs(p[1] - bound))[:2]
            guess = secant(sorted(nearest), bound) if len(nearest) == 2 else math.nan
            found = search.largest(guess if math.isfinite(guess) else first_guess(bound))
            limits[level] = found[0] if found else math.nan
            known = [(x, value + bound) for x, value in search.points]
        return limits

    def _load_limits(self, ratio_at: Callable[[float], float], load: float, ratio: float,
                     total: float) -> dict[RiskLevel, float]:
        """Return the largest load (N) of a gear at each level's ceiling, searched in log load.

        The stress under a gear grows about in proportion to its load, so log ratio is
        close to linear in log load and the first guess is the proportional load.
        """
        def log_ratio_at(u: float) -> float:
            value = ratio_at(math.exp(u))
            return math.log(value) if value > 0.0 else -math.inf

        if not ratio > 0.0:
            return dict.fromkeys(self.ceiling, math.nan)
        u0, r0 = math.log(load), math.log(ratio)
        limits = self._limits(log_ratio_at, u0, r0, u0 - math.log(1e3),
                              math.log(4.0 * max(total, load)), lambda bound: u0 + bound - r0,
                              self.tolerance / 4.0)
        return {level: math.exp(u) for level, u in limits.items()}

    def _plan_inflation(self, i: int, base: float, load: float, speed: float) -> float:
        """Return a tire's pressure in the load plan: ``base``, raised to what its table needs."""
        table = self.model.vehicle.gears[i].load_table
        if table is None:
            return base
        allowed = table.inflation_range(max(load, 0.0), speed)
        if not allowed.admissible or allowed.contains(base):
            return base
        step = self.inflation_step_pa
        low = min(math.ceil(allowed.low_pa / step - 1e-9) * step, allowed.high_pa)
        return min(max(base, low), allowed.high_pa)

    def _load_plan(self, advice: list[GearAdvice], point: OperatingPoint, loads, lateral,
                   along, speed: float, pc: np.ndarray):
        """Return the overall verdict with the advised pressures, and the load change per level."""
        gears = self.model.vehicle.gears
        base = {a.name: (a.advised_inflation_pa if a.has_inflation_advice else a.inflation_pa)
                for a in advice if not a.is_track}
        shares = self._shares
        total = float(np.sum(loads))

        def plan(change: float):
            new = loads + shares * change
            new_lateral = lateral * total / (total + change)
            new_along = along
            if self._along_track:              # the resultant along the tracks (seed 001)
                x0 = self._gear_x_m
                new_along = ((along + x0) * total + change * self._site_x_m) \
                    / (total + change) - x0
            pressures = {g.name: self._plan_inflation(i, base[g.name], float(new[i]), speed)
                         for i, g in enumerate(gears) if g.name in base}
            return new, new_lateral, new_along, pressures

        def log_ratio_at(change: float) -> float:
            try:
                ratio = self._vehicle_worst(*plan(change), pc).ratio
            except ValueError:          # a state the model refuses: a resultant off its gear
                return math.inf
            return math.log(ratio) if ratio > 0.0 else -math.inf

        advised = self._vehicle_worst(*plan(0.0), pc)
        lifted = [a.name for a in advice if a.reason == AdviceReason.LIFTED]
        changes = dict.fromkeys(self.ceiling, math.nan)
        note = ""
        if lifted:
            note = f"{', '.join(lifted)} off the ground: the load split changes"
        elif advised.ratio > 0.0:
            changes, note = self._load_changes(log_ratio_at, advised.ratio, loads, lateral,
                                               total, point.site_load_n)
        # the plan: the change to the best level a load change reaches
        plan_level = next((level for level, change in changes.items()
                           if math.isfinite(change)), None)
        final = plan(changes[plan_level] if plan_level is not None else 0.0)
        planned = [_with_plan(a, float(final[0][i]), final[3].get(a.name, a.inflation_pa))
                   for i, a in enumerate(advice)]
        return advised, changes, note, plan_level, planned

    def _load_changes(self, log_ratio_at, ratio: float, loads, lateral, total: float,
                      site_load_n: float | None) -> tuple[dict[RiskLevel, float], str]:
        """Return the largest load change at the site (N) at each level's ceiling, and why not.

        The rigid-body split is linear while every gear keeps a load (no lift-off) and the
        total stays positive, and each load resultant stays within 90 % of its gear's width:
        that bounds the change; so does the load the site carries now, when known (no more can
        come off it). A state the model refuses counts as one not reached.
        """
        shares = self._shares
        lows = [-0.999 * total] + [-0.999 * loads[i] / s for i, s in enumerate(shares)
                                    if s > 1e-12]
        # the lateral shift grows as the total load falls: it stays within its gear's patch
        lows += [total * (abs(shift) / (0.45 * gear.width_m) - 1.0)
                 for shift, gear in zip(lateral, self.model.vehicle.gears, strict=True)]
        highs = [4.0 * total] + [0.999 * loads[i] / -s for i, s in enumerate(shares)
                                 if s < -1e-12]
        site = self.load_site.replace("_", " ")
        carried = site_load_n is not None and math.isfinite(site_load_n)
        if carried:
            lows.append(-max(site_load_n, 0.0))
        low, high = max(lows), min(highs)
        # first guess: the most loaded gear that carries the change, its load scaled as the
        # ratio has to be
        heaviest = int(np.argmax(np.where(shares > 0.0, loads, -np.inf)))

        def first_guess(bound: float) -> float:
            return loads[heaviest] * (math.exp(bound) / ratio - 1.0) / shares[heaviest]

        changes = self._limits(log_ratio_at, 0.0, math.log(ratio), low, high, first_guess,
                               self.tolerance / 4.0 * total)
        note = ""
        if math.isnan(changes[RiskLevel.NO_RISK]):
            note = (f"taking all {site_load_n / 1e3:.0f} kN off the {site} does not reach no "
                    "risk" if carried and low == -max(site_load_n, 0.0) else
                    f"no load change at the {site} reaches no risk before a gear lifts off")
        return changes, note

    def _moisture(self, vehicle_vertical: np.ndarray, strength: StrengthProfile,
                  pc: np.ndarray) -> tuple:
        """Return the Pc needed for NO RISK as the machine runs, and the suction that gives it."""
        stress = vehicle_vertical[self._rows].max(axis=1)
        ceiling = self.ceiling[RiskLevel.NO_RISK]
        needed = stress / ceiling * (1.0 + STRENGTH_MARGIN)
        row = int(np.argmax(needed / pc))
        soil = self.model.soil
        model = soil.pedotransfer_model
        source = strength.source
        if model is None or source != model:
            return (float(pc[row]), float(needed[row]), source, math.nan, math.nan,
                    "Pc is the soil description's table, not a function of matric suction")
        positive = needed > 0.0
        if not positive.any():
            return float(pc[row]), float(needed[row]), source, math.nan, 0.0, ""
        required = soil.suction_for_pc(needed[positive])
        now = float(soil.suction_for_pc(pc[row]))
        suction = float(required.max())
        if suction > WILTING_POINT_SUCTION_PA:
            return (float(pc[row]), float(needed[row]), source, now, math.nan,
                    f"needs {suction / 1e3:.0f} kPa of suction, beyond the wilting point "
                    f"({WILTING_POINT_SUCTION_PA / 1e3:.0f} kPa): drier soil will not do")
        return float(pc[row]), float(needed[row]), source, now, suction, ""


def _with_plan(advice: GearAdvice, load_n: float, inflation_pa: float) -> GearAdvice:
    return GearAdvice(**{**advice.__dict__, "plan_load_n": load_n,
                         "plan_inflation_pa": inflation_pa})
