"""Throughput of a season on Dask: bag-hours per wall-hour on 1 and on 2 workers, side by side.

Every bundled bag (or those named) is analysed offline as ``soilcomp analyze BAG... --workers
N`` does (one task per bag, largest first), on a local cluster of N single-threaded worker
processes on 127.0.0.1. Each cluster is started and its workers have imported the analysis
before the clock starts (the start-up is printed apart); then the whole season is timed, with
the outcomes checked equal to the first variant's. Printed: the bags' hours, the wall time,
bag-hours per wall-hour (the factor over real time; on 1 worker: per core), and the scaling
ratio of 2 workers over 1 (target 1.7 on a 2-core machine). The load average is printed too:
other processes on the machine's cores take from both variants.

Run: ``python bench/bench_season.py [BAG ...] [--repeat K]`` (about a minute for all bags).
"""
from __future__ import annotations

import argparse
import os
import time

from soilcomp_ros.bag import season
from soilcomp_ros.bag.analysis import bag_path
from soilcomp_ros.bag.replay import bundled_bags

TARGET_SCALING = 1.7


def warm(client) -> None:
    """Import the analysis on every worker (what the first task would otherwise pay)."""
    client.run(__import__, "soilcomp_ros.bag.offline")
    client.run(__import__, "soilcomp_ros.bag.season")


def measure(workers: int, bags: list) -> tuple[float, float, list]:
    """Return (start-up s, season wall s, outcomes) of the bags on ``workers`` workers."""
    start = time.perf_counter()
    with season.open_client(workers) as client:
        warm(client)
        ready = time.perf_counter()
        outcomes = season.run_tasks(client, season.analyse_bag, bags, season.BagOptions(),
                                    progress=False, on_lost=None,
                                    priorities=season.largest_first(bags))
        done = time.perf_counter()
    return ready - start, done - ready, outcomes


def main(argv=None) -> int:
    """Print the throughput of 1 and 2 workers and their ratio."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("bags", nargs="*", help="bags (default: every bundled bag)")
    parser.add_argument("--repeat", type=int, default=1, metavar="K",
                        help="analyse every bag K times (a longer season)")
    args = parser.parse_args(argv)
    bags = [str(bag_path(b)) for b in (args.bags or bundled_bags())] * args.repeat
    rows, reference = [], None
    for workers in (1, 2):
        startup, wall, outcomes = measure(workers, bags)
        failed = [o.bag for o in outcomes if o.summary is None]
        if failed:
            raise SystemExit(f"bench_season: not analysed: {', '.join(failed)}")
        table = season.season_table(season.season_rows(outcomes))
        if reference is None:
            reference = table
        elif table != reference:
            raise SystemExit("bench_season: the 2-worker table differs from the 1-worker one")
        hours = sum(o.summary.duration_s for o in outcomes) / 3600.0
        rows.append((workers, startup, wall, hours, hours * 3600.0 / wall))
    print(f"{len(bags)} bags, {rows[0][3] * 60:.1f} min of bag time; load average "
          f"{os.getloadavg()[0]:.1f} on {os.cpu_count()} cores")
    print(f"{'workers':>7}  {'start-up (s)':>12}  {'wall (s)':>8}  {'bag-h per wall-h':>16}")
    for workers, startup, wall, _, rate in rows:
        print(f"{workers:>7}  {startup:>12.1f}  {wall:>8.2f}  {rate:>16.1f}")
    ratio = rows[1][4] / rows[0][4]
    print(f"per core: {rows[0][4]:.1f}x real time; 2 workers / 1 worker: {ratio:.2f}x "
          f"(target {TARGET_SCALING}x) {'ok' if ratio >= TARGET_SCALING else 'BELOW TARGET'}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
