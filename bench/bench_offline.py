"""Offline analysis of the default bag on one core: seconds and x real time, new and old path.

Pins itself to one CPU (and BLAS to one thread), then analyses the default bundled bag
(seed000_6kmh) offline, timed from the first message read to the summary (wall and CPU
seconds, median of the runs), by

- the new path: the run's worst sample advised on once, at the end;
- the old path: advising on every sample that beats the run's worst so far;

checks that both give the same run, and prints the shares of reading and decoding the bag
(rosbags) and of the physics core (loads, patches and profiles of the run's samples, timed
alone: the floor of the chain without faster physics).
Then the whole command (``soilcomp analyze BAG --no-report``) in a fresh interpreter, beside
the import of matplotlib.pyplot that the summary paid for before plotting was imported lazily.

    python bench/bench_offline.py [BAG] [--runs 5]

Target: 100 x real time or more (new path, median CPU time on the one CPU: the wall time is
that too on an idle machine, and longer by whatever else runs on that CPU).
"""
# isort: off
import one_core  # noqa: F401  (before numpy: one core, single-threaded BLAS)
# isort: on
import argparse
import subprocess
import sys
import time
from collections import Counter
from contextlib import closing

import numpy as np

import soilcomp_ros.bag.offline as offline_module
from soilcomp_ros.bag.common import build_typestore, open_bag
from soilcomp_ros.bag.reading import connections, messages
from soilcomp_ros.bag.replay import DEFAULT_BAG, resolve_bag
from soilcomp_ros.bag.report import format_summary
from soilcomp_ros.bag.run import GNSS_TOPICS, INPUT_TOPICS, MOISTURE_TOPICS
from soilcomp_ros.bag.summary import summarize
from soilcomp_ros.physics.model import CompactionModel
from soilcomp_ros.pipeline.advisor import AdviceStage

TARGET_FACTOR = 100.0
ADVISE_LATER = AdviceStage.advise_later
PATHS = {"new": False, "old (every worst advised)": True}
"""Path name: advise_every_worst."""
STORE = build_typestore()


def _clock():
    return time.perf_counter(), time.process_time()


def _advise_now(stage, estimate):
    """AdviceStage.advise_later that advises at once (the chain's old way with the worst)."""
    sample = ADVISE_LATER(stage, estimate)()
    return lambda: sample


def analyse(bag, advise_every_worst: bool):
    """Return (run, summary, wall s, CPU s) from the first message read to the summary."""
    started = []

    def timed_messages(*args, **kwargs):
        started.append(_clock())
        yield from messages(*args, **kwargs)

    offline_module.messages = timed_messages
    if advise_every_worst:
        AdviceStage.advise_later = _advise_now
    try:
        run = offline_module.offline(bag, progress=False)
        summary = summarize(run)
    finally:
        offline_module.messages = messages
        AdviceStage.advise_later = ADVISE_LATER
    wall, cpu = _clock()
    return run, summary, wall - started[0][0], cpu - started[0][1]


def physics_alone(bag) -> float:
    """Return the CPU s of the physics core for the run's samples, each called alone."""
    readings, real = [], CompactionModel.loads_and_patches

    def keep(model, r):
        readings.append((model, r))
        return real(model, r)

    CompactionModel.loads_and_patches = keep
    try:
        offline_module.offline(bag, progress=False)
    finally:
        CompactionModel.loads_and_patches = real
    start = time.process_time()
    for model, r in readings:
        model.profiles(model.loads_and_patches(r)[1])
    return time.process_time() - start


def reading_alone(bag) -> float:
    """Return the CPU s of reading and decoding the bag's chain inputs, without the chain."""
    with closing(open_bag(bag)) as reader:
        found = connections(reader, bag, {**INPUT_TOPICS, **GNSS_TOPICS, **MOISTURE_TOPICS})
        start = time.process_time()
        for _ in messages(reader, found, bag, STORE, Counter(), False, skipped=Counter()):
            pass
        return time.process_time() - start


def command_wall_s(argv) -> float:
    """Return the wall time of a fresh interpreter running ``argv`` (python -c/-m ...)."""
    start = time.perf_counter()
    subprocess.run([sys.executable, *argv], check=True, stdout=subprocess.DEVNULL)
    return time.perf_counter() - start


def main(argv=None) -> int:
    """Run the benchmark; return 0 (the figures are the result, PASS/FAIL is printed)."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("bag", nargs="?", default=DEFAULT_BAG, help="bag (default: %(default)s)")
    parser.add_argument("--runs", type=int, default=5, help="runs of each path (default 5)")
    args = parser.parse_args(argv)
    bag = resolve_bag(args.bag)
    analyse(bag, False)                       # warm-up: imports, kernels, typestore
    times = {name: [] for name in PATHS}
    results = {}
    for _ in range(args.runs):                # interleaved, so that load on the machine is shared
        for name, path in PATHS.items():
            run, summary, wall, cpu = analyse(bag, path)
            times[name].append((wall, cpu))
            results[name] = (run, summary)
    duration = run.end_s - run.start_s
    print(f"bag {bag.name}: {duration:.1f} s, {sum(run.counts.values())} messages and outputs, "
          f"{run.risk_t_s.size} samples assessed; one CPU, median of {args.runs} runs, from the "
          "first message read to the summary:")
    print(f"  {'path':28s} {'wall s':>8s} {'CPU s':>8s} {'x real time (wall)':>19s} "
          f"{'(CPU)':>6s}")
    for name, samples in times.items():
        wall, cpu = np.median(samples, axis=0)
        print(f"  {name:28s} {wall:8.3f} {cpu:8.3f} {duration / wall:19.1f} "
              f"{duration / cpu:6.1f}")
    (new_run, new_summary), *others = results.values()
    same = all(format_summary(new_summary) == format_summary(summary)
               and new_run.advice == run.advice and all(
                   np.array_equal(getattr(new_run, a), getattr(run, a), equal_nan=True)
                   for a in ("load_n", "contact_stress_pa", "peak_stress_pa", "risk_level",
                             "risk_ratio"))
               for run, summary in others)
    print(f"  same run, advice and summary from every path: {'yes' if same else 'NO'}")
    read = np.median([reading_alone(bag) for _ in range(args.runs)])
    print(f"  reading and decoding alone (rosbags, no chain): {read:.3f} CPU s")
    physics = physics_alone(bag)
    print(f"  physics core alone (loads, patches, profiles of the {run.risk_t_s.size} samples): "
          f"{physics:.3f} CPU s = {duration / physics:.1f} x real time")
    wall, cpu = np.median(times["new"], axis=0)
    factor = duration / cpu
    print(f"\noffline factor per core: {factor:.1f} x real time on the CPU time of the new path "
          f"({duration / wall:.1f} x on its wall time, which other processes on this CPU "
          f"lengthen; target >= {TARGET_FACTOR:g} x): "
          f"{'PASS' if factor >= TARGET_FACTOR else 'FAIL'}")
    command = ["-m", "soilcomp_ros.bag.analysis", str(bag), "--no-report", "--no-progress"]
    whole = np.median([command_wall_s(command) for _ in range(3)])
    pyplot = np.median([command_wall_s(["-c", "import matplotlib.pyplot"]) for _ in range(3)])
    print(f"whole command `soilcomp analyze {bag.name} --no-report` in a fresh interpreter: "
          f"{whole:.2f} s wall (imports, bag check, set-up included: {duration / whole:.1f} x); "
          f"importing matplotlib.pyplot, which it paid before: {pyplot:.2f} s")
    return 0


if __name__ == "__main__":
    sys.exit(main())
