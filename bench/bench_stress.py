"""Benchmark of contact and stress evaluation per sample (run: python bench/bench_stress.py).

Prints the time per sample of (a) one wheel's full grid and (b) a four-wheel tractor's
superposed profile, Keller contact on 1 cm cells, depths 0-1 m every 2.5 cm, 7 lateral offsets,
against a plain per-cell Python loop over the same grid, measured side by side in this run;
then (c) ``CompactionModel.profiles`` of the seed000 tractor and the t170 crawler with
config/params/monitor.yaml's model (Keller, 2 cm tire cells, depths every 5 cm) over a
sequence of samples, for the code as it is and for the variant without each of its special
cases (each switched off where the code decides on it), and a plain dense product with none.
Pinned to one core with single-threaded BLAS; times are the best of 9 runs (the machine is
shared, so the best run is the uncontended cost). Targets: one wheel <= 0.5 ms, the tractor
<= 2 ms (issue 3); ``profiles`` <= 1 ms per sample for the tractor and the crawler (issue 12).
Context: the R package soilphysics (stressTraffic) takes about 0.2 s for one wheel's profile
under the tire centre only.
"""

from __future__ import annotations

import os

for _variable in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ[_variable] = "1"
if hasattr(os, "sched_setaffinity"):
    os.sched_setaffinity(0, {min(os.sched_getaffinity(0))})

import contextlib  # noqa: E402
import math  # noqa: E402
import sys  # noqa: E402
import time  # noqa: E402
from pathlib import Path  # noqa: E402
from unittest import mock  # noqa: E402

import numpy as np  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from soilcomp_ros.physics import model as model_module  # noqa: E402
from soilcomp_ros.physics import stress  # noqa: E402
from soilcomp_ros.physics.config import load_soil, load_vehicle  # noqa: E402
from soilcomp_ros.physics.contact import CellLattice, keller_contact  # noqa: E402
from soilcomp_ros.physics.loads import Readings  # noqa: E402
from soilcomp_ros.physics.model import CompactionModel, depth_grid  # noqa: E402
from soilcomp_ros.physics.stress import InfluenceKernel, superpose  # noqa: E402
from soilcomp_ros.physics.tires import parse_tire_size  # noqa: E402

G = 9.81
DEPTHS = np.arange(0.0, 1.0 + 1e-9, 0.025)
CELL_M = 0.01
V = 2.0  # seed 000 Table 1
REAR, FRONT = parse_tire_size("480/80R46"), parse_tire_size("420/90R30")
# Bench-only vehicle layout (seed 000 gives masses and tires, not track width or wheelbase):
# 7770 kg + 1000 kg, 60 % on the rear axle, track 1.9 m, wheelbase 2.9 m, 1.8 bar rear
# (seed 000 section 4.1), 1.6 bar front; p_rec = inflation (ln(p / p_rec) = 0).
REAR_LOAD_N = 0.6 * 8770 * G / 2
FRONT_LOAD_N = 0.4 * 8770 * G / 2
GEARS = (  # name, tire, x, y, load, inflation
    ("front_left", FRONT, 2.9, 0.95, FRONT_LOAD_N, 160e3),
    ("front_right", FRONT, 2.9, -0.95, FRONT_LOAD_N, 160e3),
    ("rear_left", REAR, 0.0, 0.95, REAR_LOAD_N, 180e3),
    ("rear_right", REAR, 0.0, -0.95, REAR_LOAD_N, 180e3),
)
WHEEL_LATERAL = np.array([-0.24, -0.16, -0.08, 0.0, 0.08, 0.16, 0.24])  # inner/mid/outer +
# Vehicle profile under the rear axle: inner, mid and outer lines of both rear tires + centre.
VEHICLE_LATERAL = np.array([-1.11, -0.95, -0.79, 0.0, 0.79, 0.95, 1.11])


def best_time(function, number: int, repeat: int = 9) -> float:
    """Best over ``repeat`` runs of the mean time of ``number`` calls, s (uncontended)."""
    runs = []
    for _ in range(repeat):
        start = time.perf_counter()
        for _ in range(number):
            function()
        runs.append((time.perf_counter() - start) / number)
    return min(runs)


def python_loop(patch, depths, lateral, v, plane_x=0.0):
    """Plain per-cell Python loop: vertical and mean normal stress (seed 000 eq. 21)."""
    cells = [(float(x), float(y), float(load)) for x, y, load in
             zip(patch.cell_x_m.ravel(), patch.cell_y_m.ravel(), patch.cell_load_n.ravel(),
                 strict=True) if load > 0.0]
    area = patch.lattice.cell_m**2
    vertical = np.zeros((len(depths), len(lateral)))
    mean = np.zeros_like(vertical)
    for i, z in enumerate(depths):
        for j, y_point in enumerate(lateral):
            sz = sp = 0.0
            for x, y, load in cells:
                dx, dy = x - plane_x, y - y_point
                if z == 0.0:
                    weight = (max(0.0, 1 - abs(dx) / patch.lattice.cell_m)
                              * max(0.0, 1 - abs(dy) / patch.lattice.cell_m) / area)
                    sz += weight * load
                    sp += weight * load
                    continue
                r2 = dx * dx + dy * dy + z * z
                cos2 = z * z / r2
                radial = v * load / (2 * math.pi * r2) * cos2 ** (v / 2 - 1)
                sz += radial * cos2
                sp += radial / 3
            vertical[i, j], mean[i, j] = sz, sp
    return vertical, mean


def one_wheel() -> None:
    """Time one wheel's full grid (contact + stress) against the Python loop."""
    print(f"one wheel: {REAR.designation}, {REAR_LOAD_N / 1e3:.1f} kN, 1.8 bar, Keller contact "
          f"on {CELL_M * 100:.0f} cm cells, {DEPTHS.size} depths x {WHEEL_LATERAL.size} lateral,"
          f" v = {V}")
    patch = keller_contact(REAR_LOAD_N, REAR, 180e3, 180e3, cells=CELL_M)
    lattice = CellLattice.covering(patch.length_m * 1.2, REAR.width_m, CELL_M)
    start = time.perf_counter()
    kernel = InfluenceKernel(lattice, DEPTHS, WHEEL_LATERAL, V)
    build = time.perf_counter() - start
    kernel64 = InfluenceKernel(lattice, DEPTHS, WHEEL_LATERAL, V, dtype=np.float64)
    print(f"  lattice {lattice.shape[0]} x {lattice.shape[1]} cells "
          f"({np.count_nonzero(patch.cell_load_n)} loaded), kernel build {build * 1e3:.1f} ms "
          "(once)")

    def contact():
        return keller_contact(REAR_LOAD_N, REAR, 180e3, 180e3, cells=lattice)

    def sample():
        return kernel.profile(contact(), "rear_left")

    placed = contact()
    t_contact = best_time(contact, 300)
    t_stress = best_time(lambda: kernel.profile(placed, "rear_left"), 1000)
    t_stress64 = best_time(lambda: kernel64.profile(placed, "rear_left"), 1000)
    t_sample = best_time(sample, 300)
    start = time.perf_counter()
    loop_vertical, loop_mean = python_loop(placed, DEPTHS, WHEEL_LATERAL, V)
    t_loop = time.perf_counter() - start
    fast = kernel.profile(placed, "rear_left")
    error = max(np.abs(fast.vertical_pa - loop_vertical).max(),
                np.abs(fast.mean_normal_pa - loop_mean).max())
    print(f"  Keller contact       {t_contact * 1e3:7.3f} ms")
    print(f"  stress (K @ loads)   {t_stress * 1e3:7.3f} ms   (float32 kernel; float64: "
          f"{t_stress64 * 1e3:.3f} ms)")
    print(f"  contact + stress     {t_sample * 1e3:7.3f} ms   (target <= 0.5 ms)")
    print(f"  Python per-cell loop {t_loop * 1e3:7.1f} ms   ratio loop / kernel stress "
          f"{t_loop / t_stress:,.0f}x, / contact + stress {t_loop / t_sample:,.0f}x; "
          f"max difference {error:.2e} Pa")
    print("  stress at 10/20/30 cm under the tire centre: "
          + ", ".join(f"{fast.vertical_pa[np.argmin(abs(DEPTHS - z)), 3] / 1e3:.1f}"
                      for z in (0.1, 0.2, 0.3)) + " kPa")


def tractor() -> None:
    """Time the four-wheel tractor's superposed profile under the rear axle."""
    print(f"four-wheel tractor: 2 x {FRONT.designation} ({FRONT_LOAD_N / 1e3:.1f} kN), 2 x "
          f"{REAR.designation} ({REAR_LOAD_N / 1e3:.1f} kN), profile under the rear axle, "
          f"{DEPTHS.size} depths x {VEHICLE_LATERAL.size} lateral")
    kernels = []
    for name, tire, x, y, load, inflation in GEARS:
        nominal = keller_contact(load, tire, inflation, inflation, cells=CELL_M)
        lattice = CellLattice.covering(nominal.length_m * 1.2, tire.width_m, CELL_M)
        kernels.append((name, tire, load, inflation, x, y, InfluenceKernel(
            lattice, DEPTHS, VEHICLE_LATERAL, V, gear_x_m=x, gear_y_m=y)))

    def sample():
        return superpose("tractor", [
            kernel.profile(keller_contact(load, tire, inflation, inflation,
                                          cells=kernel.lattice), name)
            for name, tire, load, inflation, _, _, kernel in kernels])

    t_sample = best_time(sample, 200)
    patches = [keller_contact(load, tire, inflation, inflation, cells=kernel.lattice)
               for _, tire, load, inflation, _, _, kernel in kernels]
    t_stress = best_time(lambda: [k[-1].stresses(p) for k, p in
                                  zip(kernels, patches, strict=True)], 500)
    start = time.perf_counter()
    loop_total = sum(python_loop(patch, DEPTHS, VEHICLE_LATERAL - y, V, plane_x=0.0 - x)[0]
                     for (_, _, _, _, x, y, _), patch in zip(kernels, patches, strict=True))
    t_loop = time.perf_counter() - start
    profile = sample()
    error = np.abs(profile.vertical_pa - loop_total).max()
    print(f"  stress only (4 x K @ loads) {t_stress * 1e3:7.3f} ms")
    print(f"  contact + stress, 4 gears   {t_sample * 1e3:7.3f} ms   (target <= 2 ms)")
    print(f"  Python per-cell loop        {t_loop * 1e3:7.1f} ms   ratio loop / kernel stress "
          f"{t_loop / t_stress:,.0f}x, / contact + stress {t_loop / t_sample:,.0f}x; "
          f"max difference {error:.2e} Pa")
    at_50 = profile.vertical_pa[np.argmin(abs(DEPTHS - 0.5))].max()
    print(f"  max vertical stress at 50 cm under the rear axle {at_50 / 1e3:.1f} kPa")


# config/params/monitor.yaml's model
MONITOR = {"depths_m": depth_grid(0.05), "wheel_cell_m": 0.02, "risk_min_depth_m": 0.3}
PROFILES_BUDGET_S = 1e-3
SOIL = load_soil(ROOT / "config" / "soils" / "seed000_black_soil.yaml")
VEHICLES = ("seed000_tractor", "t170_crawler")


def sample_readings(count: int = 40) -> list[Readings]:
    """Return a field run's samples: draught, pitch and roll vary."""
    phase = np.linspace(0.0, 2.0 * np.pi, count, endpoint=False)
    return [Readings(drawbar_force_n=40e3 + 20e3 * math.sin(a),
                     accel_x_mps2=0.3 * math.sin(3 * a), accel_y_mps2=0.4 * math.cos(2 * a))
            for a in phase]


def profiles_run(vehicle_name: str):
    """Build the monitor's model; return a run of ``profiles`` over the samples, and values."""
    model = CompactionModel(load_vehicle(ROOT / "config" / "vehicles" /
                                         f"{vehicle_name}.yaml"), SOIL, **MONITOR)
    samples = [model.loads_and_patches(r)[1] for r in sample_readings()]
    for patches in samples:                 # warm: what a run keeps from sample to sample
        model.profiles(patches)
    return (lambda: [model.profiles(p) for p in samples],
            [model.profiles(p).vehicle.vertical_pa for p in samples[:3]])


def interleaved_best(runs: dict, rounds: int = 9) -> dict:
    """Best time of one call of each run, s, the runs taking turns round by round.

    ``runs`` maps a label to (context factory, function): a shared machine's slow spell then
    hits every run alike instead of the one it happens to fall on.
    """
    best = dict.fromkeys(runs, math.inf)
    for _ in range(rounds):
        for label, (context, function) in runs.items():
            with context():
                start = time.perf_counter()
                function()
                best[label] = min(best[label], time.perf_counter() - start)
    return best


def dense_profiles_run(vehicle_name: str):
    """Return a run of the same profiles as one plain float32 product per gear.

    No special case: each gear's kernel covers the largest lattice its patches take, in full,
    and every point of the vehicle (all planes, depths and lateral offsets, both stresses),
    fine cells throughout (seed 000 eq. 21); its product with the cell loads is the gear's
    share of every profile.
    """
    model = CompactionModel(load_vehicle(ROOT / "config" / "vehicles" /
                                         f"{vehicle_name}.yaml"), SOIL, **MONITOR)
    samples = [model.loads_and_patches(r)[1] for r in sample_readings()]
    dense = []
    for index, gear in enumerate(model.vehicle.gears):
        lattices = [patches[index].lattice for patches in samples]
        lattice = CellLattice(lattices[0].cell_m, max(la.half_nx for la in lattices),
                              max(la.half_ny for la in lattices))
        px, pz, py = (a.reshape(-1, 1) for a in np.meshgrid(
            model.plane_x_m - gear.x_m, model.depths_m, model.vehicle_y_m - gear.y_m,
            indexing="ij"))
        cx = np.repeat(lattice.x_m, lattice.shape[1])[None, :]
        cy = np.tile(lattice.y_m, lattice.shape[0])[None, :]
        both = stress._unit_influence(cx - px, cy - py, pz + 0.0 * cx,
                                      model.concentration_factor, lattice.cell_m)
        dense.append((lattice, np.concatenate(both).astype(np.float32)))

    def one(patches):
        total = 0.0
        for (lattice, matrix), patch in zip(dense, patches, strict=True):
            loads = np.zeros(lattice.shape)
            dx = lattice.half_nx - patch.lattice.half_nx
            dy = lattice.half_ny - patch.lattice.half_ny
            loads[dx:dx + patch.lattice.shape[0], dy:dy + patch.lattice.shape[1]] = \
                patch.cell_load_n
            total = total + matrix @ loads.ravel().astype(np.float32)
        return total

    return lambda: [one(p) for p in samples]


def _no_odd_skip():
    """Make every patch fail the exact x-symmetry test (the odd part's product then runs)."""
    original = CompactionModel.loads_and_patches

    def perturbed(self, readings):
        loads, patches = original(self, readings)
        for patch in patches:
            patch.cell_load_n[-1, patch.lattice.half_ny] += 1e-300
        return loads, patches
    return mock.patch.object(CompactionModel, "loads_and_patches", perturbed)


VARIANTS = {
    "as it is": contextlib.nullcontext,
    "no fold cache (fold again each call)": lambda: mock.patch.object(
        stress.InfluenceKernel, "_fold", lambda self, sub: self._new_fold(sub)),
    "no sharing of a cached copy (SHARE_MARGIN)": lambda: mock.patch.object(
        stress, "_holds", lambda columns, other: False),
    "no column copies (full kernel, no fold)": lambda: mock.patch.object(
        stress, "_columns_of", lambda ids, kernel, hosts: (
            np.arange(kernel.shape[1]), kernel, ids)),
    "no odd-part skip (x-symmetric patches)": _no_odd_skip,
    "no mirror take (y >= 0 rows only)": lambda: mock.patch.object(
        stress, "_mirror_of", lambda y: None),
    "no fine-kernel sharing between gears": lambda: mock.patch.object(
        model_module.weakref, "WeakValueDictionary", _NeverShares),
}


class _NeverShares(dict):
    """A kernel cache that keeps nothing: every gear builds its own fine kernel."""

    def __setitem__(self, key, value) -> None:
        pass


def model_profiles() -> None:
    """Time ``CompactionModel.profiles`` as it is and without each special case."""
    print(f"CompactionModel.profiles, monitor.yaml's model (Keller, 2 cm tire cells, 4 cm track "
          f"cells, depths every 5 cm), {len(sample_readings())} samples; budget "
          f"{PROFILES_BUDGET_S * 1e3:.1f} ms")
    runs, values = {}, {}
    for label, variant in VARIANTS.items():
        for name in VEHICLES:
            with variant():
                function, values[label, name] = profiles_run(name)
            runs[label, name] = (variant, function)
    for (label, name), computed in values.items():    # every variant computes the same
        error = max(float(np.abs(a - b).max() / np.abs(b).max()) for a, b in
                    zip(computed, values["as it is", name], strict=True))
        assert error < 1e-5, f"{label!r} changed the stress of {name} by {error:.1e}"
    for name in VEHICLES:
        runs["dense", name] = (contextlib.nullcontext, dense_profiles_run(name))
    best = {key: seconds / len(sample_readings())
            for key, seconds in interleaved_best(runs).items()}
    print(f"  {'variant':44s}" + "".join(f"{name:>18s}" for name in VEHICLES))
    for label in (*VARIANTS, "dense"):
        row = []
        for name in VEHICLES:
            seconds, base = best[label, name], best["as it is", name]
            ratio = "" if label == "as it is" else f"{seconds / base:4.2f}x"
            row.append(f"{seconds * 1e3:8.3f} ms {ratio:5s}")
        text = "plain dense product per gear, fine cells" if label == "dense" else label
        print(f"  {text:44s}" + "".join(f"{r:>18s}" for r in row))
    for name in VEHICLES:
        seconds = best["as it is", name]
        print(f"  {name}: {seconds * 1e3:.3f} ms per sample, "
              f"{'within' if seconds <= PROFILES_BUDGET_S else 'OVER'} the budget")


if __name__ == "__main__":
    print(f"numpy {np.__version__}, one core (affinity {sorted(os.sched_getaffinity(0))}), "
          "single-threaded BLAS")
    if "--profiles" not in sys.argv:
        one_wheel()
        tractor()
    model_profiles()
    print("context: R soilphysics stressTraffic takes ~0.2 s for one wheel's profile under the "
          "tire centre only (issue 3)")
