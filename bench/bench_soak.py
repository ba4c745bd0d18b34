"""Soak: every bundled bag replayed as fast as possible, many times, losses and failures counted.

Each replay is a whole ``soilcomp replay --fast`` (offline reference, nodes in their own
processes, recorder, player), in a fresh output folder; a replay that loses a message, fails
or raises counts against the target. Prints one line per replay as it goes, then a table per
bag and the totals.

    python bench/bench_soak.py [--rounds 12] [--bags NAME ...]

Target: 0 messages lost and 0 failed replays over at least 100 replays (12 rounds of the ten
bundled bags).
"""
import argparse
import sys
import tempfile
import time
import traceback
from pathlib import Path

from soilcomp_ros.bag.replay import bundled_bags, replay_bag, resolve_bag

TARGET_REPLAYS = 100


def main(argv=None) -> int:
    """Run the soak; return 0 (the figures are the result, PASS/FAIL is printed)."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--rounds", type=int, default=12, help="replays of each bag")
    parser.add_argument("--bags", nargs="+", default=None, help="bags (default: all bundled)")
    args = parser.parse_args(argv)
    names = args.bags or bundled_bags()
    import rclpy

    rclpy.init()
    stats = {name: {"replays": 0, "lost": 0, "failed": 0, "factor": []} for name in names}
    started = time.monotonic()
    try:
        for round_ in range(args.rounds):
            for name in names:
                s = stats[name]
                s["replays"] += 1
                with tempfile.TemporaryDirectory() as out:
                    try:
                        result, _, _ = replay_bag(resolve_bag(name), Path(out), fast=True,
                                                  progress=False)
                    except Exception as err:   # noqa: BLE001 - a failed replay is a figure
                        s["failed"] += 1
                        print(f"round {round_ + 1} {name}: FAILED {type(err).__name__}: {err}")
                        traceback.print_exc(limit=2)
                        continue
                lost = sum(abs(n) for n in result.lost.values())
                s["lost"] += lost
                s["factor"].append(result.speed_factor)
                print(f"round {round_ + 1} {name}: {result.speed_factor:.1f} x, lost "
                      f"{result.lost or 'none'}", flush=True)
    finally:
        rclpy.try_shutdown()
    total = {k: sum(s[k] for s in stats.values()) for k in ("replays", "lost", "failed")}
    print(f"\nsoak: {total['replays']} replays in {(time.monotonic() - started) / 60:.1f} min")
    print(f"{'bag':<20}{'replays':>9}{'lost':>7}{'failed':>8}{'median x':>10}")
    for name, s in stats.items():
        factors = sorted(s["factor"])
        median = factors[len(factors) // 2] if factors else float("nan")
        print(f"{name:<20}{s['replays']:9d}{s['lost']:7d}{s['failed']:8d}{median:10.1f}")
    ok = total["lost"] == 0 and total["failed"] == 0 and total["replays"] >= TARGET_REPLAYS
    print(f"\nmessages lost {total['lost']}, replays failed {total['failed']} over "
          f"{total['replays']} replays (target 0 and 0 over >= {TARGET_REPLAYS}): "
          f"{'PASS' if ok else 'FAIL'}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
