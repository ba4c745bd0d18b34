"""As-fast-as-possible replay of the default bag through the whole live graph (a script).

Starts the dynamics, stress and comparator nodes as their own processes and the recorder,
plays the default bundled bag (seed000_6kmh) with the player's lossless fast mode, and prints
the replay factor (bag time over the wall time from the first message played to the graph's
last output), the messages played and recorded per topic against what the same chain produces
offline from the bag (so a lost message shows), and the CPU each process used.

    python bench/bench_replay.py [BAG] [--runs 3]

Target: 20 x real time or more with zero lost messages.
"""
import argparse
import sys
import tempfile
from pathlib import Path

import numpy as np

from soilcomp_ros.bag.replay import DEFAULT_BAG, replay_bag, resolve_bag

TARGET_FACTOR = 20.0


def main(argv=None) -> int:
    """Run the benchmark; return 0 (the figures are the result, PASS/FAIL is printed)."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("bag", nargs="?", default=DEFAULT_BAG, help="bag (default: %(default)s)")
    parser.add_argument("--runs", type=int, default=3, help="replays to run (default 3)")
    args = parser.parse_args(argv)
    bag = resolve_bag(args.bag)
    factors, losses = [], []
    for run in range(args.runs):
        with tempfile.TemporaryDirectory() as out:
            result, _, _ = replay_bag(bag, Path(out), fast=True, progress=False)
        if run == 0:
            print(f"bag {bag.name}: graph outputs expected from the offline chain: "
                  f"{result.expected}")
        lost = result.lost
        factors.append(result.speed_factor)
        losses.append(lost)
        cpu = ", ".join(f"{name} {seconds:.2f}" for name, seconds in result.cpu_s.items())
        print(f"run {run + 1}: {sum(result.played.values())} messages of "
              f"{result.bag_duration_s:.1f} s played in {result.play_wall_s:.2f} s, graph done "
              f"after {result.graph_wall_s:.2f} s: {result.speed_factor:.1f} x real time; "
              f"recorded {sum(result.recorded.values())} outputs; lost {lost or 'none'}; "
              f"CPU s: {cpu}")
    median = float(np.median(factors))
    print(f"\nreplay factor: median {median:.1f} x, best {max(factors):.1f} x, worst "
          f"{min(factors):.1f} x (target >= {TARGET_FACTOR:g} x, median): "
          f"{'PASS' if median >= TARGET_FACTOR else 'FAIL'}")
    print(f"lost messages: {'none in any run: PASS' if not any(losses) else losses}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
