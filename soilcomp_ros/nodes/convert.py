"""Physics-core results to and from the package's messages (one place for every field)."""
import array
import math

import numpy as np

from soilcomp_ros.msg import (
    CompactionRisk,
    ContactPatch,
    ContactPatches,
    RiskAssessment,
    RunningGearLoad,
    StressProfile,
    StressProfiles,
    VehicleLoads,
)
from soilcomp_ros.physics.vehicle import Track


def loads_msg(header, vehicle, loads, degraded_reason: str) -> VehicleLoads:
    """Return a VehicleLoads message from physics ``GearLoads`` (N, m)."""
    msg = VehicleLoads(header=header, degraded=bool(degraded_reason),
                       degraded_reason=degraded_reason)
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


def patches_msg(header, vehicle, loads, patches, inflation_pa, degraded_reason: str
                ) -> ContactPatches:
    """Return a ContactPatches message from physics patches and the loads behind them."""
    msg = ContactPatches(header=header, degraded=bool(degraded_reason),
                         degraded_reason=degraded_reason)
    for i, (gear, patch) in enumerate(zip(vehicle.gears, patches, strict=True)):
        pressure = math.nan if isinstance(gear, Track) else inflation_pa[gear.name]
        msg.patches.append(ContactPatch(
            gear_name=gear.name, model=patch.model, area=patch.area_m2, length=patch.length_m,
            width=patch.width_m, mean_stress=patch.mean_stress_pa,
            peak_stress=patch.peak_stress_pa, sinkage=patch.sinkage_m,
            load=float(loads.total_n[i]), lateral_shift=float(loads.lateral_shift_m[i]),
            longitudinal_shift=float(loads.longitudinal_shift_m[i]),
            inflation_pressure=float(pressure)))
    return msg


def patch_inputs(msg: ContactPatches, vehicle):
    """Return (total_n, lateral_shift_m, longitudinal_shift_m, inflation_pa) from a message.

    Raises
    ------
    ValueError
        When the message's running gears are not the vehicle's.
    """
    names = tuple(p.gear_name for p in msg.patches)
    if names != vehicle.gear_names:
        raise ValueError(f"contact patches for {names}, vehicle has {vehicle.gear_names}")
    total = np.array([p.load for p in msg.patches])
    lateral = np.array([p.lateral_shift for p in msg.patches])
    longitudinal = np.array([p.longitudinal_shift for p in msg.patches])
    inflation = {p.gear_name: p.inflation_pressure for p in msg.patches
                 if math.isfinite(p.inflation_pressure)}
    return total, lateral, longitudinal, inflation


def doubles(values) -> array.array:
    """Return ``values`` as the array.array('d') a float64[] field keeps (no per-item check)."""
    out = array.array("d")
    out.frombytes(np.ascontiguousarray(values, dtype=np.float64).tobytes())
    return out


def profile_msg(profile) -> StressProfile:
    """Return a StressProfile message from a physics StressProfile (Pa, m)."""
    return StressProfile(
        name=profile.name, depths=doubles(profile.depths_m),
        lateral_offsets=doubles(profile.lateral_m),
        vertical_stress=doubles(profile.vertical_pa.ravel()),
        mean_normal_stress=doubles(profile.mean_normal_pa.ravel()),
        concentration_factor=float(profile.concentration_factor))


def profiles_msg(header, profiles, vehicle_profile, degraded_reason: str) -> StressProfiles:
    """Return a StressProfiles message: every gear's profile, then the vehicle's."""
    return StressProfiles(header=header,
                          profiles=[profile_msg(p) for p in [*profiles, vehicle_profile]],
                          degraded=bool(degraded_reason), degraded_reason=degraded_reason)


def profile_grid(msg: StressProfile) -> tuple:
    """Return (depths_m, lateral_m, vertical_pa (n_depth, n_lateral)) of a StressProfile."""
    depths = np.asarray(msg.depths)
    lateral = np.asarray(msg.lateral_offsets)
    vertical = np.asarray(msg.vertical_stress).reshape(depths.size, lateral.size)
    return depths, lateral, vertical


def assessment_msg(name: str, assessment) -> RiskAssessment:
    """Return a RiskAssessment message from a physics RiskAssessment."""
    return RiskAssessment(name=name, level=int(assessment.level),
                          worst_depth=float(assessment.worst_depth_m),
                          worst_ratio=float(assessment.worst_ratio),
                          worst_stress=float(assessment.worst_stress_pa),
                          reason=assessment.reason)


def risk_msg(header, overall, per_gear, strength, classes_name: str, degraded_reason: str
             ) -> CompactionRisk:
    """Return a CompactionRisk message from physics assessments and the strength profile."""
    return CompactionRisk(
        header=header, overall=assessment_msg("overall", overall),
        gears=[assessment_msg(name, a) for name, a in per_gear.items()],
        strength_depths=doubles(strength.depths_m),
        precompression_stress=doubles(strength.pc_pa),
        risk_classes=classes_name, degraded=bool(degraded_reason),
        degraded_reason=degraded_reason)


def profile_from_msg(msg: StressProfile):
    """Return the physics StressProfile of a StressProfile message."""
    from soilcomp_ros.physics.stress import StressProfile as Profile

    depths, lateral, vertical = profile_grid(msg)
    mean = np.asarray(msg.mean_normal_stress).reshape(vertical.shape)
    return Profile(msg.name, depths, lateral, vertical, mean, msg.concentration_factor)
