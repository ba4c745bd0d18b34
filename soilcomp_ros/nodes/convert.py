"""Pipeline results to and from the package's generated messages (one place for every field).

Array fields are handed over as ``array.array('d')`` built from the numpy bytes (rclpy's fast
path for float64[]) and read back as numpy views of the message's buffer.
"""
from __future__ import annotations

import array
import math

import numpy as np
from std_msgs.msg import Header

from soilcomp_ros.msg import (
    CompactionRisk,
    ContactPatch,
    ContactPatches,
    EarthPressureScan,
    RiskAssessment,
    RunningGearLoad,
    StressProfile,
    StressProfiles,
    VehicleLoads,
)
from soilcomp_ros.physics.contact import CellLattice
from soilcomp_ros.physics.contact import ContactPatch as Patch
from soilcomp_ros.physics.stress import StressProfile as Profile
from soilcomp_ros.physics.vehicle import Track
from soilcomp_ros.pipeline.chain import Estimate, StressEstimate, Verdict, stamp_seconds

PATCH_SIGNED_FIELDS = ("lateral_shift", "longitudinal_shift")
"""ContactPatch fields that may be negative (all others are magnitudes, >= 0)."""
PATCH_FIELDS = ("area", "length", "width", "mean_stress", "peak_stress", "load",
                "lateral_shift", "longitudinal_shift", "cell_size")
"""ContactPatch fields that must be finite."""


def doubles(values) -> array.array:
    """Return ``values`` as the array.array('d') a float64[] message field takes."""
    return array.array("d", np.ascontiguousarray(values, dtype=np.float64).tobytes())


def as_array(field) -> np.ndarray:
    """Return a float64[] message field (rclpy array.array or rosbags ndarray) as numpy."""
    return np.frombuffer(field, dtype=np.float64) if isinstance(field, array.array) \
        else np.asarray(field, dtype=np.float64)


def header(stamp_s: float, frame_id: str, template=None) -> Header:
    """Return a Header at ``stamp_s`` (s), or with ``template``'s stamp (a Header) when given."""
    msg = Header(frame_id=frame_id)
    if template is not None:
        msg.stamp = template.stamp
    else:
        sec = math.floor(stamp_s)
        msg.stamp.sec, msg.stamp.nanosec = sec, min(round((stamp_s - sec) * 1e9), 999_999_999)
    return msg


# --- dynamics -> stress, comparator ----------------------------------------------------------

def loads_msg(head: Header, vehicle, estimate: Estimate) -> VehicleLoads:
    """Return the VehicleLoads of an assessed Estimate (N, m)."""
    loads = estimate.loads
    msg = VehicleLoads(header=head, degraded=bool(estimate.degraded_reason),
                       degraded_reason=estimate.degraded_reason)
    for i, gear in enumerate(vehicle.gears):
        msg.gears.append(RunningGearLoad(
            name=gear.name,
            kind=RunningGearLoad.TRACK if isinstance(gear, Track) else RunningGearLoad.WHEEL,
            static_load=float(loads.static_n[i]), drawbar_transfer=float(loads.drawbar_n[i]),
            longitudinal_transfer=float(loads.longitudinal_n[i]),
            lateral_transfer=float(loads.lateral_n[i]),
            vertical_transfer=float(loads.vertical_n[i]),
            total_load=float(loads.total_n[i]), lateral_shift=float(loads.lateral_shift_m[i])))
    return msg


def patches_msg(head: Header, vehicle, estimate: Estimate) -> ContactPatches:
    """Return the ContactPatches of an Estimate (empty, with the reason, when not assessed)."""
    msg = ContactPatches(header=head, degraded=bool(estimate.degraded_reason),
                         degraded_reason=estimate.degraded_reason,
                         not_assessed_reason=estimate.not_assessed_reason)
    if estimate.patches is None:
        return msg
    loads = estimate.loads
    for i, (gear, patch) in enumerate(zip(vehicle.gears, estimate.patches, strict=True)):
        msg.patches.append(ContactPatch(
            gear_name=gear.name, model=patch.model, area=patch.area_m2, length=patch.length_m,
            width=patch.width_m, mean_stress=patch.mean_stress_pa,
            peak_stress=patch.peak_stress_pa, sinkage=patch.sinkage_m,
            load=float(loads.total_n[i]), lateral_shift=float(loads.lateral_shift_m[i]),
            inflation_pressure=math.nan if isinstance(gear, Track)
            else float(estimate.inflation_pa[gear.name]),
            extrapolated=patch.extrapolated,
            longitudinal_shift=float(loads.longitudinal_shift_m[i]),
            cell_size=patch.lattice.cell_m, half_cells_x=patch.lattice.half_nx,
            half_cells_y=patch.lattice.half_ny, cell_load=doubles(patch.cell_load_n.ravel())))
    return msg


def estimate_from_msg(msg: ContactPatches, vehicle) -> Estimate:
    """Return the Estimate of a ContactPatches message, its patches checked.

    A message whose patches are unusable (not the vehicle's gears, a non-finite or negative
    load, a resultant outside the patch, cell loads that are non-finite, negative, of the wrong
    count, or do not sum to the patch load) gives an Estimate not assessed, with the reason.
    """
    stamp = stamp_seconds(msg.header)
    if msg.not_assessed_reason:
        return Estimate(stamp, degraded_reason=msg.degraded_reason,
                        not_assessed_reason=msg.not_assessed_reason)
    try:
        names = tuple(p.gear_name for p in msg.patches)
        if names != vehicle.gear_names:
            raise ValueError(f"contact patches for {names}, vehicle has {vehicle.gear_names}")
        patches = [patch_from_msg(p) for p in msg.patches]
    except ValueError as err:
        return Estimate(stamp, degraded_reason=msg.degraded_reason,
                        not_assessed_reason=f"contact patches unusable: {err}")
    inflation = {p.gear_name: p.inflation_pressure for p in msg.patches}
    return Estimate(stamp, None, patches, inflation, msg.degraded_reason)


def patch_from_msg(msg: ContactPatch) -> Patch:
    """Return the physics ContactPatch of one ContactPatch message (see estimate_from_msg)."""
    values = [getattr(msg, name) for name in PATCH_FIELDS]
    lattice = CellLattice(msg.cell_size, msg.half_cells_x, msg.half_cells_y)
    cells = as_array(msg.cell_load)
    nx, ny = lattice.shape
    where = f"contact patch of {msg.gear_name!r}:"
    for name, value in zip(PATCH_FIELDS, values, strict=True):
        signed = name in PATCH_SIGNED_FIELDS
        if not (math.isfinite(value) and (signed or value >= 0.0)):
            raise ValueError(f"{where} {name} {value!r} (finite{'' if signed else ', >= 0'} "
                             "expected)")
    if abs(msg.lateral_shift) > msg.width / 2.0:
        raise ValueError(f"{where} lateral_shift {msg.lateral_shift!r} m puts the load outside "
                         f"the patch (width {msg.width!r} m)")
    if msg.cell_size == 0.0 or cells.size != nx * ny:
        raise ValueError(f"{where} {cells.size} cell loads for {nx} x {ny} cells of "
                         f"{msg.cell_size!r} m")
    if (nx - 2) * msg.cell_size > msg.length + 1e-9 or \
            (ny - 2) * msg.cell_size > msg.width + 1e-9:
        raise ValueError(f"{where} {nx} x {ny} cells of {msg.cell_size!r} m reach beyond the "
                         f"patch ({msg.length!r} x {msg.width!r} m)")
    if not cells.min() >= 0.0:
        i = int(np.flatnonzero(~(cells >= 0.0))[0])           # NaN or negative
        raise ValueError(f"{where} cell load {float(cells[i])!r} N at cell {i} (finite, >= 0 "
                         "expected)")
    total = float(cells.sum())
    if not math.isclose(total, msg.load, rel_tol=1e-6, abs_tol=1e-6):
        raise ValueError(f"{where} cell loads sum to {total:.6g} N, the patch load is "
                         f"{msg.load:.6g} N")
    return Patch(msg.area, msg.length, msg.width, msg.mean_stress, msg.peak_stress, msg.sinkage,
                 msg.model, lattice, cells.reshape(lattice.shape), msg.extrapolated)


# --- stress -> comparator --------------------------------------------------------------------

def profiles_msg(head: Header, stress: StressEstimate) -> StressProfiles:
    """Return the StressProfiles of a StressEstimate (per gear, then "vehicle")."""
    msg = StressProfiles(header=head, degraded=bool(stress.degraded_reason),
                         degraded_reason=stress.degraded_reason,
                         not_assessed_reason=stress.not_assessed_reason)
    msg.profiles = [StressProfile(
        name=p.name, depths=doubles(p.depths_m), lateral_offsets=doubles(p.lateral_m),
        vertical_stress=doubles(p.vertical_pa.ravel()),
        mean_normal_stress=doubles(p.mean_normal_pa.ravel()),
        concentration_factor=p.concentration_factor) for p in stress.profiles]
    return msg


def profile_grid(msg: StressProfile) -> tuple:
    """Return (depths_m, lateral_m, vertical_pa (n_depth, n_lateral)) of a StressProfile.

    Raises
    ------
    ValueError
        When the grid's sizes do not match the stresses.
    """
    depths, lateral = as_array(msg.depths), as_array(msg.lateral_offsets)
    vertical = as_array(msg.vertical_stress)
    if vertical.size != depths.size * lateral.size or \
            as_array(msg.mean_normal_stress).size != vertical.size:
        raise ValueError(f"stress profile {msg.name!r}: {vertical.size} stresses for "
                         f"{depths.size} depths x {lateral.size} offsets")
    return depths, lateral, vertical.reshape(depths.size, lateral.size)


def stress_from_msg(msg: StressProfiles) -> StressEstimate:
    """Return the StressEstimate of a StressProfiles message, every stress checked.

    Unusable profiles (a grid that does not match, a non-finite or negative stress) give a
    StressEstimate not assessed, with the reason.
    """
    stamp = stamp_seconds(msg.header)
    if msg.not_assessed_reason:
        return StressEstimate(stamp, [], msg.degraded_reason, msg.not_assessed_reason)
    try:
        profiles = []
        for p in msg.profiles:
            depths, lateral, vertical = profile_grid(p)
            mean = as_array(p.mean_normal_stress).reshape(vertical.shape)
            profile = Profile(p.name, depths, lateral, vertical, mean, p.concentration_factor)
            _check_stress(profile)
            profiles.append(profile)
    except ValueError as err:
        return StressEstimate(stamp, [], msg.degraded_reason, f"stress profiles unusable: {err}")
    return StressEstimate(stamp, profiles, msg.degraded_reason)


def _check_stress(profile: Profile) -> None:
    """Raise ValueError naming the first cell with a non-finite or negative stress."""
    vertical, mean = profile.vertical_pa, profile.mean_normal_pa
    if vertical.size and vertical.min() >= 0.0 and math.isfinite(vertical.sum() + mean.sum()):
        return                                   # the usual profile: two passes over it
    bad = ~np.isfinite(vertical) | (vertical < 0) | ~np.isfinite(mean)
    if not bad.any():
        raise ValueError(f"stress profile {profile.name!r} is empty")
    row, column = np.argwhere(bad)[0]
    raise ValueError(f"stress profile {profile.name!r}: vertical / mean normal stress "
                     f"{vertical[row, column]} / {mean[row, column]} Pa at depth "
                     f"{profile.depths_m[row]:.3f} m, lateral {profile.lateral_m[column]:.3f} "
                     "m (finite, vertical >= 0 expected)")


# --- comparator -> the world -----------------------------------------------------------------

def _assessment_msg(name: str, assessment) -> RiskAssessment:
    return RiskAssessment(name=name, level=int(assessment.level),
                          worst_depth=assessment.worst_depth_m,
                          worst_ratio=assessment.worst_ratio,
                          worst_stress=assessment.worst_stress_pa, reason=assessment.reason)


def _not_assessed_msg(name: str, reason: str) -> RiskAssessment:
    return RiskAssessment(name=name, level=RiskAssessment.NOT_ASSESSED, worst_depth=math.nan,
                          worst_ratio=math.nan, worst_stress=math.nan,
                          reason=f"not assessed: {reason}")


def risk_msg(head: Header, verdict: Verdict, gear_names, strength, classes_name: str
             ) -> CompactionRisk:
    """Return the CompactionRisk of a Verdict (NOT_ASSESSED everywhere when it was not).

    ``strength`` is the soil's precompression-stress profile (depths_m, pc_pa).
    """
    msg = CompactionRisk(header=head, strength_depths=doubles(strength.depths_m),
                         precompression_stress=doubles(strength.pc_pa),
                         risk_classes=classes_name, degraded=bool(verdict.degraded_reason),
                         degraded_reason=verdict.degraded_reason)
    if verdict.overall is None:
        msg.overall = _not_assessed_msg("overall", verdict.not_assessed_reason)
        msg.gears = [_not_assessed_msg(g, verdict.not_assessed_reason) for g in gear_names]
    else:
        msg.overall = _assessment_msg("overall", verdict.overall)
        msg.gears = [_assessment_msg(g, a) for g, a in verdict.per_gear.items()]
    return msg


def predictions_msg(head: Header, scan) -> EarthPressureScan:
    """Return the EarthPressureScan of a PredictionScan (frequency, temperature NaN)."""
    cs = scan.comparisons
    nan = doubles(np.full(len(cs), math.nan))
    return EarthPressureScan(header=head, gauge_ids=[c.gauge_id for c in cs],
                             depths=doubles([c.depth_m for c in cs]),
                             lateral_offsets=doubles([c.lateral_m for c in cs]),
                             stress=doubles([c.predicted_pa for c in cs]), frequency=nan,
                             temperature=array.array("d", nan))
