"""Benchmark of contact and stress evaluation per sample (run: python bench/bench_stress.py).

Prints the time per sample of (a) one wheel's full grid and (b) a four-wheel tractor's
superposed profile, Keller contact on 1 cm cells, depths 0-1 m every 2.5 cm, 7 lateral offsets,
against a plain per-cell Python loop over the same grid, measured side by side in this run;
then (c) ``CompactionModel.profiles`` of the seed000 tractor and the t170 crawler with
config/params/monitor.yaml's model (Keller, 2 cm tire cells, depths every 5 cm) over a
sequence of samples, for the code as it is and for the variant without each of its special
cases (each switched off where the code decides on it), and dense products with none; and
(d) how often a growing patch rebuilds the kernels, with and without the growth margin.
Pinned to one core with single-threaded BLAS; times are the best of 9 runs (the machine is
shared, so the best run is the uncontended cost), in (c) the CPU time of the bench's thread,
best of 25 interleaved rounds.
Targets: one wheel <= 0.5 ms, the tractor <= 2 ms (issue 3); ``profiles`` <= 1 ms per sample
for the tractor and the crawler (issue 12). Context: the R package soilphysics
(stressTraffic) takes about 0.2 s for one wheel's profile under the tire centre only.
"""

from __future__ import annotations

# isort: off
import one_core  # noqa: F401  (before numpy: one core, single-threaded BLAS)
# isort: on
import contextlib
import math
import os
import sys
import time
from pathlib import Path
from unittest import mock

import numpy as np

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


def sample_readings(count: int = 20) -> list[Readings]:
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


def interleaved_best(runs: dict, rounds: int = 25) -> dict:
    """Best CPU time of one call of each run, s, the runs taking turns round by round.

    ``runs`` maps a label to (context factory, function). The machine is shared: the CPU
    time of this thread leaves out the time others hold the core, and taking turns makes a
    slow spell (another process thrashing the shared cache) hit every run alike.
    """
    best = dict.fromkeys(runs, math.inf)
    for _ in range(rounds):
        for label, (context, function) in runs.items():
            with context():
                start = time.thread_time()
                function()
                best[label] = min(best[label], time.thread_time() - start)
    return best


class DenseKernel(stress.InfluenceKernel):
    """The model's kernels with no special case: every plane, every cell, one product.

    Same points and lattice as :class:`InfluenceKernel` (seed 000 eq. 21); no even and odd
    parts, no plane pairs; stored cell by cell like it (``loads @ K``), or point by point
    (``K @ loads``) with ``points_first``.
    """

    points_first = False

    def __init__(self, lattice, depths_m, lateral_m, concentration_factor, x_planes_m=(0.0,),
                 gear_x_m=0.0, gear_y_m=0.0, dtype=np.float32):
        self.lattice = lattice
        self.concentration_factor = concentration_factor
        self.depths_m, self.lateral_m = np.asarray(depths_m), np.asarray(lateral_m)
        self.x_planes_m = np.asarray(x_planes_m, dtype=float)
        self.shape = (self.x_planes_m.size, self.depths_m.size, self.lateral_m.size)
        px, pz, py = (a.reshape(-1, 1) for a in np.meshgrid(
            self.x_planes_m - gear_x_m, self.depths_m, self.lateral_m - gear_y_m,
            indexing="ij"))
        cx = np.repeat(lattice.x_m, lattice.shape[1])[None, :]
        cy = np.tile(lattice.y_m, lattice.shape[0])[None, :]
        kernel = np.concatenate(stress._unit_influence(
            cx - px, cy - py, pz + 0.0 * cx, concentration_factor, lattice.cell_m))
        self._kernel = np.ascontiguousarray(kernel if self.points_first else kernel.T, dtype)

    def stacked(self, patch):
        """Stress of a patch, Pa, (2, planes, depths, lateral): one product, all cells."""
        sub, own = patch.lattice, self.lattice
        ix = np.rint(sub.x_m / own.cell_m).astype(int) + own.half_nx
        iy = np.rint(sub.y_m / own.cell_m).astype(int) + own.half_ny
        index = (ix[:, None] * own.shape[1] + iy[None, :]).ravel()
        loads = np.bincount(index, patch.cell_load_n.ravel(), own.shape[0] * own.shape[1])
        loads = loads.astype(self._kernel.dtype)
        both = self._kernel @ loads if self.points_first else loads @ self._kernel
        return both.astype(float).reshape(2, *self.shape)


class PointsFirstKernel(DenseKernel):
    """:class:`DenseKernel` stored point by point: ``K @ loads``."""

    points_first = True


def _coarse_everywhere():
    """Give every gear a coarse kernel over every point (the crawler's tracks too)."""
    original = model_module._GearGrid.__init__

    def everywhere(self, *args):
        original(self, *args)
        self.beyond_only, self.coarse_columns = False, slice(None)
    return mock.patch.object(model_module._GearGrid, "__init__", everywhere)


def _no_twin_kernels():
    """Give every gear a fine kernel of its own (no kernel shared by the wheels of an axle)."""
    original = model_module._GearGrid.__init__

    def own_key(self, gear, *args):
        original(self, gear, *args)
        self.fine_key = (*self.fine_key, gear.name)
    return mock.patch.object(model_module._GearGrid, "__init__", own_key)


VARIANTS = {
    "as it is": contextlib.nullcontext,
    "no plane pairs (a row for every plane)": lambda: mock.patch.object(
        stress, "_plane_pairs", lambda x: (np.arange(x.size), np.arange(x.size),
                                           np.ones(x.size))),
    "no fold-index cache (lru_cache)": lambda: mock.patch.object(
        stress, "_folding", stress._folding.__wrapped__),
    "no fine kernel shared by twin gears": _no_twin_kernels,
    "coarse kernels over every point (tracks too)": _coarse_everywhere,
    "no even/odd split (dense, loads @ K)": lambda: mock.patch.object(
        model_module, "InfluenceKernel", DenseKernel),
    "dense, stored point by point (K @ loads)": lambda: mock.patch.object(
        model_module, "InfluenceKernel", PointsFirstKernel),
}


def growth() -> None:
    """Count the kernel rebuilds of a patch growing a cell per sample, with and without GROWTH."""
    model = CompactionModel(load_vehicle(ROOT / "config" / "vehicles" /
                                         "seed000_tractor.yaml"), SOIL, **MONITOR)
    patches = model.loads_and_patches(Readings())[1]
    first = model._kernels[0].fine.lattice
    longer = [CellLattice(first.cell_m, first.half_nx + k, first.half_ny)
              for k in range(first.half_nx // 2)]          # up to 1.5 times the lattice
    print(f"growing patches: the rear wheels' lattice {2 * first.half_nx + 1} cells long grown "
          f"to {2 * longer[-1].half_nx + 1}, one cell per sample")
    for margin in (model_module.GROWTH, 1.0):
        model = CompactionModel(load_vehicle(ROOT / "config" / "vehicles" /
                                             "seed000_tractor.yaml"), SOIL, **MONITOR)
        rebuilds, start = 0, time.perf_counter()
        with mock.patch.object(model_module, "GROWTH", margin):
            for lattice in longer:
                embedded = [_embedded(p, lattice) if i < 2 else p
                            for i, p in enumerate(patches)]
                kernels = model._kernels[0]
                model.profiles(embedded)
                rebuilds += model._kernels[0] is not kernels
        seconds = time.perf_counter() - start
        print(f"  GROWTH {margin:.1f}: {rebuilds:2d} rebuilds over {len(longer)} samples, "
              f"{seconds * 1e3 / len(longer):6.1f} ms per sample")


def _embedded(patch, lattice: CellLattice):
    """Return the patch on a larger lattice (zero loads around it)."""
    from soilcomp_ros.physics.contact import ContactPatch
    loads = np.zeros(lattice.shape)
    dx = lattice.half_nx - patch.lattice.half_nx
    dy = lattice.half_ny - patch.lattice.half_ny
    loads[dx:dx + patch.lattice.shape[0], dy:dy + patch.lattice.shape[1]] = patch.cell_load_n
    return ContactPatch(patch.area_m2, patch.length_m, patch.width_m, patch.mean_stress_pa,
                        patch.peak_stress_pa, patch.sinkage_m, patch.model, lattice, loads)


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
    best = {key: seconds / len(sample_readings())
            for key, seconds in interleaved_best(runs).items()}
    print(f"  {'variant':44s}" + "".join(f"{name:>18s}" for name in VEHICLES))
    for label in VARIANTS:
        row = []
        for name in VEHICLES:
            seconds, base = best[label, name], best["as it is", name]
            ratio = "" if label == "as it is" else f"{seconds / base:4.2f}x"
            row.append(f"{seconds * 1e3:8.3f} ms {ratio:5s}")
        print(f"  {label:44s}" + "".join(f"{r:>18s}" for r in row))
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
    growth()
    print("context: R soilphysics stressTraffic takes ~0.2 s for one wheel's profile under the "
          "tire centre only (issue 3)")
