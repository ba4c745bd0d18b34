"""Benchmark of one advice evaluation (run: python bench/bench_advice.py).

Times ``Advisor.advise`` (on the sample's contact patches, as the advisor node gets them from
the dynamics node) at config/params/monitor.yaml's model (Keller, 2 cm tire cells, depths
every 5 cm, risk from 0.3 m, Terranimo) for the seed000 tractor in the overload scenario (high
risk on a side slope, the hitch's 36 kN known), the same tractor working on level ground (at
risk), and the t170 crawler with 80 kN on the hook (no risk), beside the verdict's own
evaluation (``CompactionModel.evaluate``) of the same sample; and the advice without the
sharing of patches between gears of one class (``gear_classes``, switched off where the
advisor reads it), to show what it gains. Each advice also counts the gear patches and
vehicle profiles it computed. Pinned to one core with single-threaded BLAS; times are the CPU
time of the bench's thread, the best of 15 interleaved rounds (the machine is shared: the
best round is the uncontended cost). Target: one advice for a 4-wheel tractor <= 20 ms
(issue 14).
"""

from __future__ import annotations

# isort: off
import one_core  # noqa: F401  (before numpy: one core, single-threaded BLAS)
# isort: on
import math
import sys
import time
from functools import partial
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from soilcomp_ros.physics.advice import Advisor, OperatingPoint  # noqa: E402
from soilcomp_ros.physics.config import load_soil, load_vehicle  # noqa: E402
from soilcomp_ros.physics.loads import G_MPS2, Readings  # noqa: E402
from soilcomp_ros.physics.model import CompactionModel, depth_grid  # noqa: E402

CONFIG = ROOT / "config"
ROUNDS = 15
KMH = 1 / 3.6
TARGET_MS = 20.0


def model_of(vehicle: str) -> CompactionModel:
    """Return monitor.yaml's model of a bundled vehicle on the seed000 soil."""
    return CompactionModel(load_vehicle(CONFIG / "vehicles" / f"{vehicle}.yaml"),
                           load_soil(CONFIG / "soils" / "seed000_black_soil.yaml"),
                           depths_m=depth_grid(0.05), wheel_cell_m=0.02)


def cases():
    """Return (name, model, readings, vertical hitch load known or None) of the samples."""
    tractor, crawler = model_of("seed000_tractor"), model_of("t170_crawler")
    overload = Readings(speed_mps=3 * KMH, accel_y_mps2=-G_MPS2 * math.sin(math.radians(10)),
                        drawbar_force_n=30e3, drawbar_vertical_n=36e3,
                        inflation_pa=dict.fromkeys(tractor.vehicle.gear_names, 0.8e5))
    working = Readings(speed_mps=3 * KMH, drawbar_force_n=25.8e3, drawbar_vertical_n=5.16e3)
    hook = Readings(speed_mps=5 * KMH, drawbar_force_n=80e3)
    return [("tractor, overload (slope)", tractor, overload, 36e3),
            ("tractor, working (level)", tractor, working, 5.16e3),
            ("crawler, 80 kN on the hook", crawler, hook, 0.0)]


class Counted:
    """Counts the model's gear patches and vehicle profiles while an advice runs."""

    def __init__(self, model: CompactionModel) -> None:
        self.model, self.patches, self.profiles = model, 0, 0
        self._patch, self._profiles = model.gear_patch, model.profiles

    def __enter__(self):
        def patch(*args, **kwargs):
            self.patches += 1
            return self._patch(*args, **kwargs)

        def profiles(*args, **kwargs):
            self.profiles += 1
            return self._profiles(*args, **kwargs)

        self.model.gear_patch, self.model.profiles = patch, profiles
        return self

    def __exit__(self, *exc) -> None:
        del self.model.gear_patch, self.model.profiles


def cpu_ms(function) -> float:
    """CPU time of the calling thread for one call, ms."""
    start = time.thread_time()
    function()
    return (time.thread_time() - start) * 1e3


def main() -> int:
    over_budget = False
    print(f"one advice evaluation, CPU ms, best of {ROUNDS} interleaved rounds "
          f"(target <= {TARGET_MS:g} ms for a 4-wheel tractor)")
    for name, model, readings, site_load in cases():
        loads, patches = model.loads_and_patches(readings)       # as the advisor node gets
        point = OperatingPoint(loads.total_n, loads.lateral_shift_m, loads.longitudinal_shift_m,
                               readings.inflation_pa, readings.speed_mps, patches, site_load)
        shared = Advisor(model, "terranimo", 0.3)
        alone = Advisor(model, "terranimo", 0.3)
        alone.gear_classes = tuple(range(len(model.vehicle.gears)))      # no sharing
        runs = {"advice": partial(shared.advise, point),
                "advice, no sharing": partial(alone.advise, point),
                "verdict (evaluate)": partial(model.evaluate, readings)}
        best = dict.fromkeys(runs, math.inf)
        for _ in range(ROUNDS):
            for key, run in runs.items():
                best[key] = min(best[key], cpu_ms(run))
        counts = {}
        for key, advisor in (("advice", shared), ("advice, no sharing", alone)):
            with Counted(model) as counted:
                advice = advisor.advise(point)
            counts[key] = f"{counted.patches} gear patches, {counted.profiles} vehicle profiles"
        print(f"\n{name}: {advice.level.name} (worst {advice.worst_ratio:.2f} x Pc)")
        for key, value in best.items():
            ratio = f"  {value / best['verdict (evaluate)']:5.1f} x the verdict"
            print(f"  {key:20s} {value:7.2f} ms{ratio}  {counts.get(key, '')}")
        print(f"  sharing gains {best['advice, no sharing'] / best['advice']:.2f}x")
        if len(model.vehicle.gears) == 4 and "tractor" in name:
            over_budget |= best["advice"] > TARGET_MS
    print(f"\n{'OVER' if over_budget else 'within'} the {TARGET_MS:g} ms budget")
    return 1 if over_budget else 0


if __name__ == "__main__":
    raise SystemExit(main())
