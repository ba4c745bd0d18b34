"""The facade the nodes call: readings -> loads, contact patches, stress profiles and risk.

:class:`CompactionModel` precomputes everything that does not change per sample: the load
split of the vehicle, one fine Frohlich influence kernel per gear (its own planes, its lateral
grid with the inner/mid/outer lines, seed 000 sec. 4.3.2; gears with the same tire or track and
the same grid, such as the left and right wheels of an axle, share one) and one coarse kernel
per gear for the rest of the vehicle profile (all gears superposed on one soil volume).
:meth:`CompactionModel.profiles` is then two to four matrix-vector products per gear.

Planes are vertical sections across the travel direction: one through each wheel axle and,
for a track, ``TRACK_PLANES`` along its length (seed 001: the peaks sit under the end
rollers). A gear's profile is the envelope (maximum) over its own planes. The vehicle profile
sums, in every plane, the fine stress of each gear over its own planes and span and its coarse
(``vehicle_cell_m`` blocks) stress everywhere else, whose distance keeps the coarse error small
(test_model checks it against fine summation).
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np

from soilcomp_ros.physics import tracks
from soilcomp_ros.physics.contact import (
    KELLER_PRESSURE_RATIO_RANGE,
    CellLattice,
    ContactPatch,
    keller_contact,
    lifted_patch,
    paper_contact,
    track_contact,
)
from soilcomp_ros.physics.loads import GearLoads, LoadDistribution, Readings
from soilcomp_ros.physics.risk import TERRANIMO, Classifier, RiskAssessment, RiskClasses
from soilcomp_ros.physics.sinkage import BekkerParameters
from soilcomp_ros.physics.soil import Soil
from soilcomp_ros.physics.stress import InfluenceKernel, StressProfile
from soilcomp_ros.physics.tires import recommended_inflation_pa
from soilcomp_ros.physics.vehicle import Track, Vehicle, Wheel

CONTACT_MODELS = ("keller", "paper")
LINES = ("inner", "mid", "outer")
LINE_FRACTION = 1.0 / 3.0
"""Inner and outer lines at -+ b/3 from the centreline: the middles of the outer thirds."""

MAX_DEPTH_M = 1.0
"""Deepest depth of the stress profiles, m."""


def depth_grid(step_m: float, max_depth_m: float = MAX_DEPTH_M) -> np.ndarray:
    """Return the depths 0, step_m, 2 step_m, ... up to ``max_depth_m`` (m)."""
    if not (math.isfinite(step_m) and 0.0 < step_m <= max_depth_m):
        raise ValueError(f"depth step must be in (0, {max_depth_m}] m, got {step_m!r}")
    return np.arange(0.0, max_depth_m + 1e-9 * max_depth_m, step_m)


DEFAULT_DEPTHS_M = depth_grid(0.025)
"""Default depth grid: 0 to 1 m every 2.5 cm."""
WHEEL_CELL_M = 0.01
TRACK_CELL_M = 0.04
VEHICLE_CELL_M = 0.1
LATERAL_MARGIN_M = 0.25
TRACK_PLANES = (-0.45, -0.25, 0.0, 0.25, 0.45)
"""Plane positions along a track, fractions of its length from its centre."""
LATERAL_STEP_M = 0.1
"""Lateral grid step; gears at the same y share their grid points."""
TRACK_SAMPLE_M = 0.01
GROWTH = 1.2
"""Margin a gear's kernels grow by when a patch outgrows them."""


@dataclass(frozen=True, eq=False)
class Risk:
    """Compaction risk of one sample (risk.classify on the vertical stress).

    Attributes
    ----------
    overall : RiskAssessment
        Against the vehicle profile (all gears superposed, worst axle plane).
    per_gear : dict of str to RiskAssessment
        Against each gear's own profile.
    """

    overall: RiskAssessment
    per_gear: dict[str, RiskAssessment]


@dataclass(frozen=True, eq=False)
class Profiles:
    """Stress profiles of one set of patches (:meth:`CompactionModel.profiles`).

    Attributes
    ----------
    per_gear : list of StressProfile
        Per gear, in its own plane, lateral offsets relative to its centreline.
    planes : list of StressProfile
        All gears superposed in each plane, lateral offsets in the body frame.
    vehicle : StressProfile
        Element-wise maximum of ``planes``.
    """

    per_gear: list[StressProfile]
    planes: list[StressProfile]
    vehicle: StressProfile


@dataclass(frozen=True, eq=False)
class Evaluation:
    """Result of :meth:`CompactionModel.evaluate`.

    Attributes
    ----------
    loads : GearLoads
        Loads per gear, N.
    patches : list of ContactPatch
        One per gear, gear order.
    profiles : list of StressProfile
        Per gear, envelope over its own planes, lateral offsets relative to its centreline.
    plane_profiles : list of StressProfile
        All gears superposed in each plane (through every axle, along every track), lateral
        offsets in the body frame (y left of the vehicle centreline).
    vehicle_profile : StressProfile
        Element-wise maximum of ``plane_profiles``: the largest stress a soil point sees as
        the vehicle passes.
    line_columns : dict of str to dict of str to int
        Column of ``profiles[i]`` under the inner/mid/outer line of each gear.
    risk : Risk or None
        None when the soil has no precompression-stress profile.
    """

    loads: GearLoads
    patches: list[ContactPatch]
    profiles: list[StressProfile]
    plane_profiles: list[StressProfile]
    vehicle_profile: StressProfile
    line_columns: dict[str, dict[str, int]]
    risk: Risk | None

    def line_stress(self, gear: str, line: str, depth_m: float) -> float:
        """Return the vertical stress, Pa, under a gear's line at a depth (m), linear in depth.

        Parameters
        ----------
        gear : str
            Gear name.
        line : {"inner", "mid", "outer"}
            Line across the gear; "outer" is the side away from the vehicle centreline.
        depth_m : float
            Depth within the model's depth grid, m.
        """
        names = self.loads.names
        if gear not in names:
            raise ValueError(f"gear {gear!r} not in {names}")
        if line not in LINES:
            raise ValueError(f"line must be one of {LINES}, got {line!r}")
        profile = self.profiles[names.index(gear)]
        depths = profile.depths_m
        if not depths[0] <= depth_m <= depths[-1]:
            raise ValueError(f"depth_m {depth_m!r} outside [{depths[0]}, {depths[-1]}] m")
        column = profile.vertical_pa[:, self.line_columns[gear][line]]
        return float(np.interp(depth_m, depths, column))


def _lateral_grid(width_m: float, outward: float) -> tuple[np.ndarray, dict[str, int]]:
    """Lateral offsets across a gear and the columns of its inner/mid/outer lines."""
    half = width_m / 2.0 + LATERAL_MARGIN_M
    lines = {"inner": -outward * LINE_FRACTION * width_m, "mid": 0.0,
             "outer": outward * LINE_FRACTION * width_m}
    steps = math.floor(half / LATERAL_STEP_M + 1e-9)
    grid = np.unique(np.round(np.concatenate(
        [np.arange(-steps, steps + 1) * LATERAL_STEP_M, list(lines.values())]), 9))
    return grid, {name: int(np.argmin(np.abs(grid - y))) for name, y in lines.items()}


def _patch_size(gear: Wheel | Track) -> tuple[float, float]:
    """Largest patch (length, width) the precomputed fine lattice of a gear covers, m."""
    if isinstance(gear, Track):
        return gear.length_m, gear.width_m
    # Keller's longest patch: at the lowest p / p_rec it takes (a paper patch may be longer)
    keller_length = 0.47 + 0.11 * gear.tire.diameter_m**2 \
        - 0.16 * math.log(KELLER_PRESSURE_RATIO_RANGE[0])
    return keller_length, gear.tire.width_m


class _GearGrid:
    """Where a gear's stress goes: its own planes and span in the vehicle grid, its lines."""

    def __init__(self, gear: Wheel | Track, cell_m: float, plane_x_m: np.ndarray,
                 vehicle_y_m: np.ndarray) -> None:
        self.gear, self.cell_m = gear, cell_m
        nominal, lines = _lateral_grid(gear.width_m, 1.0 if gear.y_m >= 0 else -1.0)
        # every vehicle-grid point within the gear's span gets the fine kernel
        local = np.round(vehicle_y_m - gear.y_m, 9)
        inside = (local >= nominal[0]) & (local <= nominal[-1])
        self.lateral_m = local[inside]
        self.lines = {name: int(np.searchsorted(self.lateral_m, nominal[i]))
                      for name, i in lines.items()}
        half_length = gear.length_m / 2.0 if isinstance(gear, Track) else 0.0
        planes = np.flatnonzero(np.abs(plane_x_m - gear.x_m) <= half_length + 1e-9)
        self.own_x_m = plane_x_m[planes] - gear.x_m
        columns = np.flatnonzero(inside)      # an interval of the sorted grids, as the planes
        own_planes, own_columns = (slice(planes[0], planes[-1] + 1),
                                   slice(columns[0], columns[-1] + 1))
        self.own_index = (slice(None), own_planes, slice(None), own_columns)
        """Index of the gear's own planes and span in the (2, plane, depth, y) vehicle arrays."""
        # the coarse kernel: every plane, and beyond the span only when every plane is the
        # gear's own (the tracks of a crawler: half the work); otherwise the fine stress
        # takes the place of the coarse over the own planes and span
        self.beyond_only = planes.size == plane_x_m.size
        self.coarse_columns = np.flatnonzero(~inside) if self.beyond_only else slice(None)
        self.lattice = CellLattice.covering(*_patch_size(gear), cell_m)
        self.fine_key = (self.lattice, self.lateral_m.tobytes(), self.own_x_m.tobytes())
        """Gears with equal keys have equal fine kernels (the two wheels of an axle)."""

    def check(self, patch: ContactPatch) -> None:
        """Raise ValueError unless the patch has the model's cells for this gear."""
        if not math.isclose(patch.lattice.cell_m, self.cell_m, rel_tol=1e-9):
            raise ValueError(f"contact patch of {self.gear.name!r} has cells of "
                             f"{patch.lattice.cell_m!r} m, the model's are {self.cell_m!r} m "
                             "(another contact_cell?)")


@dataclass(frozen=True, eq=False)
class _Kernels:
    """The fine kernel that gears ``members`` share, and each one's coarse kernel."""

    members: tuple[int, ...]
    fine: InfluenceKernel
    coarse: tuple[InfluenceKernel, ...]


def _patch_signature(gear: Wheel | Track) -> tuple:
    """Return what a gear's patch depends on besides its load, shifts and inflation."""
    if isinstance(gear, Track):
        return ("track", gear.length_m, gear.width_m, gear.support)
    return ("wheel", gear.tire, gear.inflation_pa, gear.recommended_inflation_pa)


def _blocks(lattice: CellLattice, block_m: float) -> CellLattice:
    """Return the lattice of ``block_m`` blocks that the cells of ``lattice`` fall in."""
    return CellLattice(block_m, int(np.rint(lattice.x_m[-1] / block_m)),
                       int(np.rint(lattice.y_m[-1] / block_m)))


class CompactionModel:
    """Loads, contact, stress and risk of one vehicle on one soil, per sample of readings.

    Parameters
    ----------
    vehicle : Vehicle
        The vehicle.
    soil : Soil
        The soil (Bekker constants for sinkage, concentration factor, precompression stress).
    depths_m : array_like
        Depth grid, m (>= 0).
    contact_model : {"keller", "paper"}
        Tire contact model (contact.keller_contact or contact.paper_contact); tracks always use
        seed 001 eq. 2 (flat) or eq. 3 (elliptic support).
    concentration_factor : float, optional
        Frohlich v; None takes the soil's.
    cone_index_pa : float, optional
        Soil cone index, Pa, required by the "paper" contact model (seed 000 eq. 10).
    risk_classes : RiskClasses or str
        Risk classes for risk.classify (default Terranimo 0.5 / 1.1 Pc).
    risk_min_depth_m : float
        Risk is assessed at depths >= this, m (e.g. the subsoil below the plough layer, which
        tillage loosens each season); 0 assesses the whole profile.
    wheel_cell_m : float
        Contact cell side of tires, m (tracks use TRACK_CELL_M). 0.02 m changes the stress
        below 5 cm depth by less than 0.1 % against 0.01 m and costs a third of the time.
    vehicle_cell_m : float
        Block size of the coarse vehicle-profile kernels, m.
    """

    def __init__(self, vehicle: Vehicle, soil: Soil, depths_m=DEFAULT_DEPTHS_M,
                 contact_model: str = "keller", concentration_factor: float | None = None,
                 cone_index_pa: float | None = None,
                 risk_classes: RiskClasses | str = TERRANIMO, wheel_cell_m: float = WHEEL_CELL_M,
                 vehicle_cell_m: float = VEHICLE_CELL_M, risk_min_depth_m: float = 0.0) -> None:
        if contact_model not in CONTACT_MODELS:
            raise ValueError(f"contact_model must be one of {CONTACT_MODELS}, "
                             f"got {contact_model!r}")
        if contact_model == "paper" and cone_index_pa is None:
            raise ValueError("contact_model 'paper' needs cone_index_pa (seed 000 eq. 10)")
        v = soil.concentration_factor if concentration_factor is None else concentration_factor
        if v is None:
            raise ValueError(f"soil {soil.name!r} has no concentration_factor; pass one")
        self.vehicle, self.soil, self.contact_model = vehicle, soil, contact_model
        self.cone_index_pa, self.risk_classes = cone_index_pa, risk_classes
        self.depths_m = np.asarray(depths_m, dtype=float)
        self._risk_rows = self.depths_m >= risk_min_depth_m
        if not self._risk_rows.any():
            raise ValueError(f"risk_min_depth_m {risk_min_depth_m!r} is below the deepest "
                             f"depth of the grid ({self.depths_m.max()} m)")
        self._bekker = BekkerParameters(soil.kc, soil.kphi, soil.n)
        self._split = LoadDistribution(vehicle)
        self._static_n = self._split(Readings()).total_n
        self.plane_x_m = np.unique(np.round(np.concatenate(
            [g.x_m + np.array(TRACK_PLANES) * g.length_m if isinstance(g, Track) else [g.x_m]
             for g in vehicle.gears]), 9))
        lateral = [_lateral_grid(g.width_m, 1.0 if g.y_m >= 0 else -1.0)[0] + g.y_m
                   for g in vehicle.gears]
        self.vehicle_y_m = np.unique(np.round(np.concatenate(lateral), 9))
        self._plane_names = [f"plane at x={x:+.3f} m" for x in self.plane_x_m]
        self._gears = [_GearGrid(g, TRACK_CELL_M if isinstance(g, Track) else wheel_cell_m,
                                 self.plane_x_m, self.vehicle_y_m) for g in vehicle.gears]
        self._v, self._vehicle_cell_m = v, vehicle_cell_m
        members: dict[tuple, list[int]] = {}
        for index, grid in enumerate(self._gears):
            members.setdefault(grid.fine_key, []).append(index)
        self._kernels = [self._build(tuple(m), self._gears[m[0]].lattice)
                         for m in members.values()]
        self._kernel_of = {i: k for k, kernels in enumerate(self._kernels)
                           for i in kernels.members}
        signatures = [(self._kernel_of[i], _patch_signature(g), round(float(n), 6))
                      for i, (g, n) in enumerate(zip(vehicle.gears, self._static_n,
                                                     strict=True))]
        self.gear_classes = tuple(signatures.index(sig) for sig in signatures)
        """Per gear, the first gear whose :meth:`gear_patch` and :meth:`gear_profile` give the
        same results for the same arguments (the two wheels of an axle, the two tracks)."""
        self.concentration_factor = self._kernels[0].fine.concentration_factor
        self.line_columns = {s.gear.name: s.lines for s in self._gears}
        self._track_x = {g.name: np.linspace(-g.length_m / 2, g.length_m / 2,
                                             int(round(g.length_m / TRACK_SAMPLE_M)) + 1)
                         for g in vehicle.gears if isinstance(g, Track)}
        try:
            self.strength = soil.strength_profile()
        except ValueError:
            self.strength = None
        self._classify = None if self.strength is None else Classifier(
            self.depths_m[self._risk_rows], self.strength, risk_classes)

    def loads(self, readings: Readings) -> GearLoads:
        """Return the loads per gear for one instant of readings (seed 000 eq. 5, 16)."""
        return self._split(readings)

    def loads_and_patches(self, readings: Readings) -> tuple[GearLoads, list[ContactPatch]]:
        """Return the loads (:meth:`loads`) and contact patches (:meth:`patches`) of readings."""
        loads = self._split(readings)
        return loads, self.patches(loads.total_n, loads.lateral_shift_m,
                                   loads.longitudinal_shift_m, readings.inflation_pa)

    def patches(self, total_n, lateral_shift_m, longitudinal_shift_m,
                inflation_pa: Mapping[str, float]) -> list[ContactPatch]:
        """Return the contact patch of every gear, gear order.

        Parameters
        ----------
        total_n, lateral_shift_m, longitudinal_shift_m : array_like
            Per gear: vertical load (N), shift of its resultant across (+ left) and along
            (+ forward, tracks) the gear (m), as in `GearLoads`.
        inflation_pa : Mapping[str, float]
            Inflation pressure per tire name, Pa; tires missing here use their nominal.

        Returns
        -------
        list of ContactPatch
            Keller (2005) or seed 000 eq. 20 patches for wheels, seed 001 eq. 2/3 for tracks
            with their load resultant at ``longitudinal_shift_m``;
            a gear at zero or negative load is lifted off (`contact.lifted_patch`).
        """
        return [self._patch(i, float(total_n[i]), float(lateral_shift_m[i]),
                            float(longitudinal_shift_m[i]), inflation_pa)
                for i in range(len(self._gears))]

    def gear_patch(self, index: int, load_n: float, lateral_shift_m: float = 0.0,
                   longitudinal_shift_m: float = 0.0,
                   inflation_pa: float | None = None) -> ContactPatch:
        """Return the contact patch of gear ``index`` alone, as :meth:`patches` makes it.

        ``inflation_pa`` (Pa) is a tire's inflation pressure, None its nominal; a track
        takes none.
        """
        gear = self.vehicle.gears[index]
        inflation = {} if inflation_pa is None else {gear.name: inflation_pa}
        return self._patch(index, float(load_n), float(lateral_shift_m),
                           float(longitudinal_shift_m), inflation)

    def _patch(self, index: int, load: float, shift: float, offset: float,
               inflation: Mapping[str, float]) -> ContactPatch:
        gear = self.vehicle.gears[index]
        cell_m = self._gears[index].cell_m
        if not load > 0.0:
            return lifted_patch(cell_m)
        if isinstance(gear, Track):
            return self._track_patch(gear, load, shift, offset, cell_m)
        pressure = inflation.get(gear.name, gear.inflation_pa)
        if self.contact_model == "paper":
            return paper_contact(load, gear.tire, pressure, self._bekker,
                                 cone_index_pa=self.cone_index_pa, lateral_shift_m=shift,
                                 cells=cell_m)
        p_rec = recommended_inflation_pa(load, float(self._static_n[index]),
                                         gear.recommended_inflation_pa)
        return keller_contact(load, gear.tire, pressure, p_rec, soil=self._bekker,
                              lateral_shift_m=shift, cells=cell_m)

    def _track_patch(self, track: Track, load: float, shift: float, offset: float,
                     cell_m: float) -> ContactPatch:
        """Seed 001 eq. 2 (flat) or eq. 3 (elliptic) patch with its resultant at ``offset``.

        The papers' laws at d = 0 give the shape along the track: the rigid punch
        ``1 / sqrt(a_c^2 - x^2)`` of eq. 2, whose edge peaks sit under the end rollers (over
        |x| <= a it carries 82 % of P, the rest lying beyond the rollers: scaled to P), or
        the uniform p_av of eq. 3. Their eccentric factors, eq. 2's ``1 + 2 x d / a_c^2`` over
        a contact longer than the track and eq. 3's ``1 + 2 x d / a^2`` as printed, put the
        resultant at about 0.79 d and 0.67 d of the patch; instead the linear factor is
        solved on the patch's cells so that the resultant is d exactly, with no tension
        beyond the kern (`tracks.eccentric_loads`: ``1 + 3 x d / a^2`` and the triangle over
        ``3 (a - |d|)`` beyond ``|d| = a / 3`` on the elliptic support).
        """
        x = self._track_x[track.name]
        law = tracks.flat_track_pressure if track.support == "flat" \
            else tracks.elliptic_track_pressure
        stress = law(x, load, track.width_m, track.length_m / 2.0, 0.0)
        integral = (x[1:] - x[:-1]) @ (stress[1:] + stress[:-1]) / 2.0   # trapezoidal rule
        stress *= load / (track.width_m * integral)
        return track_contact(x, stress, track.width_m, soil=self._bekker,
                             lateral_shift_m=shift, longitudinal_shift_m=offset, cells=cell_m)

    def profiles(self, patches: list[ContactPatch]) -> Profiles:
        """Return the stress profiles of patches: per gear, per plane, and the vehicle envelope.

        Parameters
        ----------
        patches : list of ContactPatch
            One per gear, gear order (from :meth:`patches`).

        Returns
        -------
        Profiles
            Vertical and mean normal stress, Pa (seed 000 eq. 14, 21).
        """
        if len(patches) != len(self._gears):
            raise ValueError(f"{len(patches)} patches for {len(self._gears)} gears")
        vehicle = np.zeros((2, self.plane_x_m.size, self.depths_m.size, self.vehicle_y_m.size))
        per_gear = [None] * len(self._gears)
        for k, kernels in enumerate(self._kernels):
            own_patches = [patches[i] for i in kernels.members]
            kernels = self._fitting(k, dict(zip(kernels.members, own_patches, strict=True)))
            for i, coarse, patch in zip(kernels.members, kernels.coarse, own_patches,
                                        strict=True):
                grid = self._gears[i]
                own = kernels.fine.stacked(patch)
                both = coarse.stacked(patch)
                if grid.beyond_only:
                    vehicle[grid.own_index] += own
                else:
                    both[grid.own_index] = own
                vehicle[..., grid.coarse_columns] += both
                per_gear[i] = self._own_profile(i, own)
        planes = [StressProfile(name, self.depths_m, self.vehicle_y_m, vehicle[0, i],
                                vehicle[1, i], self.concentration_factor, float(x))
                  for i, (name, x) in enumerate(zip(self._plane_names, self.plane_x_m,
                                                    strict=True))]
        vertical, mean = vehicle.max(axis=1)
        envelope = StressProfile("vehicle", self.depths_m, self.vehicle_y_m, vertical, mean,
                                 self.concentration_factor)
        return Profiles(per_gear, planes, envelope)

    def gear_profile(self, index: int, patch: ContactPatch) -> StressProfile:
        """Return the stress profile of gear ``index`` alone under ``patch`` (Pa).

        The envelope over the gear's own planes on its own lateral grid: what
        :meth:`profiles` gives as ``per_gear[index]`` for that patch, without the work of
        the other gears and of the vehicle profile.
        """
        k = self._kernel_of[index]
        kernels = self._fitting(k, {index: patch})
        return self._own_profile(index, kernels.fine.stacked(patch))

    def _own_profile(self, index: int, own: np.ndarray) -> StressProfile:
        """Return a gear's profile from its fine stress on its own planes, (2, plane, depth, y)."""
        grid = self._gears[index]
        vertical, mean = own.max(axis=1)
        return StressProfile(grid.gear.name, self.depths_m, grid.lateral_m, vertical, mean,
                             self.concentration_factor)

    def _build(self, members: tuple[int, ...], lattice: CellLattice) -> _Kernels:
        """Build the fine kernel of gears ``members`` on ``lattice``, and their coarse ones."""
        grid = self._gears[members[0]]
        fine = InfluenceKernel(lattice, self.depths_m, grid.lateral_m, self._v, grid.own_x_m)
        blocks = _blocks(lattice, self._vehicle_cell_m)
        coarse = tuple(InfluenceKernel(blocks, self.depths_m,
                                       self.vehicle_y_m[grid.coarse_columns] - grid.gear.y_m,
                                       self._v, self.plane_x_m - grid.gear.x_m)
                       for grid in (self._gears[i] for i in members))
        return _Kernels(members, fine, coarse)

    def _fitting(self, k: int, patches: dict[int, ContactPatch]) -> _Kernels:
        """Return kernels ``k``, rebuilt larger first if a patch (by member) outgrows them."""
        kernels = self._kernels[k]
        for i, patch in patches.items():
            self._gears[i].check(patch)
        own = kernels.fine.lattice
        if all(own.contains(p.lattice) for p in patches.values()):
            return kernels
        # extreme readings: grow with a margin so that a noisy sequence of ever so slightly
        # larger patches rebuilds the kernels once, not on every sample
        half_nx = max(own.half_nx, *(math.ceil(GROWTH * p.lattice.half_nx)
                                     for p in patches.values()))
        half_ny = max(own.half_ny, *(math.ceil(GROWTH * p.lattice.half_ny)
                                     for p in patches.values()))
        self._kernels[k] = self._build(kernels.members,
                                       CellLattice(own.cell_m, half_nx, half_ny))
        return self._kernels[k]

    def risk(self, profiles: Profiles) -> Risk | None:
        """Return the risk of each gear's profile and of the envelope; None without strength.

        A gear whose profile carries no stress at all is lifted off (a gear on the ground
        stresses every depth below it): NO_RISK, its reason ``"no stress: lifted off, no
        ground contact (<classes>)"``. The envelope is that of the gears on the ground.
        """
        return self._risk(profiles.per_gear, profiles.vehicle)

    def evaluate(self, readings: Readings) -> Evaluation:
        """Evaluate one sample of readings: loads, patches, profiles and risk in turn.

        Parameters
        ----------
        readings : Readings
            Speed, accelerations (m/s2), hitch forces (N), inflation pressures (Pa).

        Returns
        -------
        Evaluation
            Loads, patches, per-gear, per-axle and vehicle stress profiles (Pa), risk.
        """
        loads, patches = self.loads_and_patches(readings)
        profiles = self.profiles(patches)
        return Evaluation(loads, patches, profiles.per_gear, profiles.planes, profiles.vehicle,
                          self.line_columns, self.risk(profiles))

    def _risk(self, profiles: list[StressProfile], envelope: StressProfile) -> Risk | None:
        if self._classify is None:
            return None

        def assess(profile: StressProfile) -> RiskAssessment:
            assessment = self._classify(profile.vertical_pa[self._risk_rows])
            if assessment.worst_stress_pa == 0.0:       # the largest stress: none at all
                return dataclasses.replace(assessment, reason="no stress: lifted off, no "
                                           f"ground contact ({assessment.classes.name})")
            return assessment

        return Risk(assess(envelope), {p.name: assess(p) for p in profiles})
