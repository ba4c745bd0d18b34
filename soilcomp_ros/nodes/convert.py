"""Physics-core results to and from the package's messages (one place for every field)."""
import math

import numpy as np

from soilcomp_ros.msg import (
    ContactPatch,
    RunningGearLoad,
    StressProfile,
    VehicleLoads,
)
from soilcomp_ros.physics.contact import CellLattice
from soilcomp_ros.physics.contact import ContactPatch as Patch
from soilcomp_ros.physics.vehicle import Track

PATCH_SIGNED_FIELDS = ("lateral_shift", "longitudinal_shift")
"""ContactPatch fields that may be negative (all others are magnitudes, >= 0)."""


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


def patches_from_msg(patches, vehicle) -> list:
    """Return the physics ContactPatch of every gear, gear order.

    Parameters
    ----------
    patches : sequence of ContactPatch messages or graph_wire.PatchFields
        The ``patches`` of a ContactPatches message.
    vehicle : Vehicle
        Whose running gears the patches must be, in order.

    Raises
    ------
    ValueError
        When the message's running gears are not the vehicle's, or a patch is not usable:
        a non-finite or negative load, a resultant outside the patch, or cell loads that are
        non-finite, negative, of the wrong count, or do not sum to the patch load.
    """
    names = tuple(p.gear_name for p in patches)
    if names != vehicle.gear_names:
        raise ValueError(f"contact patches for {names}, vehicle has {vehicle.gear_names}")
    return [patch_from_msg(p) for p in patches]


PATCH_FIELDS = ("area", "length", "width", "mean_stress", "peak_stress", "load",
                "lateral_shift", "longitudinal_shift", "cell_size")
"""ContactPatch fields that must be finite."""


def patch_from_msg(msg: ContactPatch) -> Patch:
    """Return the physics ContactPatch of one ContactPatch message (see patches_from_msg)."""
    values = [getattr(msg, name) for name in PATCH_FIELDS]
    lattice = CellLattice(msg.cell_size, msg.half_cells_x, msg.half_cells_y)
    cells = np.asarray(msg.cell_load, dtype=np.float64)
    nx, ny = lattice.shape
    # one pass for the usual good message; the checks below name what is wrong
    if not (all(map(math.isfinite, values)) and min(values[:6]) >= 0.0
            and msg.cell_size > 0.0 and abs(msg.lateral_shift) <= msg.width / 2.0
            and cells.size == nx * ny and (nx - 2) * msg.cell_size <= msg.length + 1e-9
            and (ny - 2) * msg.cell_size <= msg.width + 1e-9 and cells.min() >= 0.0):
        _check_patch(msg, values, lattice, cells)
    total = float(cells.sum())
    if not math.isclose(total, msg.load, rel_tol=1e-6, abs_tol=1e-6):
        raise ValueError(f"contact patch of {msg.gear_name!r}: cell loads sum to {total:.6g} "
                         f"N, the patch load is {msg.load:.6g} N")
    return Patch(msg.area, msg.length, msg.width, msg.mean_stress, msg.peak_stress, msg.sinkage,
                 msg.model, lattice, cells.reshape(lattice.shape))


def _check_patch(msg: ContactPatch, values, lattice, cells) -> None:
    """Raise ValueError naming the first unusable field or cell of a ContactPatch message."""
    where = f"contact patch of {msg.gear_name!r}:"
    for name, value in zip(PATCH_FIELDS, values, strict=True):
        signed = name in PATCH_SIGNED_FIELDS
        if not (math.isfinite(value) and (signed or value >= 0.0)):
            raise ValueError(f"{where} {name} {value!r} (finite{'' if signed else ', >= 0'} "
                             "expected)")
    if abs(msg.lateral_shift) > msg.width / 2.0:
        raise ValueError(f"{where} lateral_shift {msg.lateral_shift!r} m puts the load outside "
                         f"the patch (width {msg.width!r} m)")
    nx, ny = lattice.shape
    if msg.cell_size == 0.0 or cells.size != nx * ny:
        raise ValueError(f"{where} {cells.size} cell loads for {nx} x {ny} cells of "
                         f"{msg.cell_size!r} m")
    if (nx - 2) * msg.cell_size > msg.length + 1e-9 or \
            (ny - 2) * msg.cell_size > msg.width + 1e-9:
        raise ValueError(f"{where} {nx} x {ny} cells of {msg.cell_size!r} m reach beyond the "
                         f"patch ({msg.length!r} x {msg.width!r} m)")
    i = int(np.flatnonzero(~(cells >= 0.0))[0])           # NaN or negative
    raise ValueError(f"{where} cell load {float(cells[i])!r} N at cell {i} (finite, >= 0 "
                     "expected)")


def profile_grid(msg: StressProfile) -> tuple:
    """Return (depths_m, lateral_m, vertical_pa (n_depth, n_lateral)) of a StressProfile."""
    depths = np.asarray(msg.depths)
    lateral = np.asarray(msg.lateral_offsets)
    vertical = np.asarray(msg.vertical_stress).reshape(depths.size, lateral.size)
    return depths, lateral, vertical


def profile_from_msg(msg: StressProfile):
    """Return the physics StressProfile of a StressProfile message."""
    from soilcomp_ros.physics.stress import StressProfile as Profile

    depths, lateral, vertical = profile_grid(msg)
    mean = np.asarray(msg.mean_normal_stress).reshape(vertical.shape)
    return Profile(msg.name, depths, lateral, vertical, mean, msg.concentration_factor)
