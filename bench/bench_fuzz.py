"""Fuzz bench of the sensor decoders: crashes, hangs and garbage accepted per parser (a script).

Feeds every decoder of soilcomp_ros.protocols (NMEA, VBOX CAN, TPMS, load pins, VTN-416
register blocks) ``--inputs`` random inputs and as many inputs mutated from valid ones (the
generators of soilcomp_ros.protocols.fuzzing), each under a per-input time limit, and prints
per parser:

* crashes -- an exception raised by the decoder (it must return records or error records);
* hangs -- an input that took longer than ``--limit-ms``;
* garbage -- a sample outside its documented physical range, a sample completed by a frame
  that is not the decoder's (a 29-bit id), or, for the checksummed protocols (NMEA, TPMS, load
  pins), an input hit by one error (a character substituted, inserted or deleted; a bit flipped
  or a byte replaced) that is accepted with another meaning than the valid one.

    python bench/bench_fuzz.py [--inputs 10000] [--seed 0] [--limit-ms 100]

Target (issue 15): 0 crashes, 0 hangs, 0 garbage for every parser.
"""
import argparse
import dataclasses
import random
import signal
import sys
import time
from collections import Counter

from soilcomp_ros.protocols.fuzzing import TARGETS, FuzzTarget, changed_meaning, judge_burst
from soilcomp_ros.protocols.records import ProtocolError


class Hang(BaseException):
    """Raised by the interval timer in a decoder that overran its time limit."""


def _alarm(signum, frame):
    raise Hang


class Watched:
    """Feed one message at a time under a time limit; count crashes, hangs and time."""

    def __init__(self, target: FuzzTarget, limit_s: float) -> None:
        self.target = dataclasses.replace(target, feed=self._feed)
        self._feed_unwatched = target.feed
        self._limit_s = limit_s
        self.inputs = 0  # decoder calls (the judge decodes a mutated input again)
        self.decode_s = 0.0
        self.slowest_s = 0.0
        self.failures = Counter()
        self.examples = []

    def _feed(self, decoder, message, stamp_s):
        self.inputs += 1
        start = time.perf_counter()
        answer = ()
        try:
            signal.setitimer(signal.ITIMER_REAL, self._limit_s)
            try:
                answer = self._feed_unwatched(decoder, message, stamp_s)
            finally:  # the one-shot timer may still fire here: that is a hang too
                signal.setitimer(signal.ITIMER_REAL, 0)
        except Hang:
            self._fail("hangs", message, f"over {self._limit_s * 1e3:g} ms")
        except Exception as exc:
            self._fail("crashes", message, f"{type(exc).__name__}: {exc}")
        elapsed = time.perf_counter() - start
        self.decode_s += elapsed
        self.slowest_s = max(self.slowest_s, elapsed)
        return answer

    def _fail(self, what, message, detail):
        self.failures[what] += 1
        if len(self.examples) < 3:
            self.examples.append(f"{what}: {detail} <- {message!r:.120}")

    def garbage(self, problems, burst):
        """Count the problems the judge found in one burst."""
        self.failures["garbage"] += len(problems)
        for problem in problems[: 3 - len(self.examples)]:
            self.examples.append(f"garbage: {problem!s:.160} <- {burst!r:.120}")


def fuzz(target: FuzzTarget, count: int, rnd: random.Random, limit_s: float):
    """Return the Watched counts and the sample/refusal tally of one parser."""
    watched = Watched(target, limit_s)
    tally = Counter()
    decoder = target.new()  # one decoder for all inputs: its state carries over
    for kind in ("random", "mutated"):
        while tally[kind] < count:
            if kind == "random":
                burst = target.garbage(rnd)
            else:
                valid = target.valid(rnd)
                burst = target.mutate(rnd, valid)
            records, problems = judge_burst(watched.target, decoder, burst)
            if kind == "mutated" and target.checksummed:
                problems += [f"another meaning: {r}"
                             for r in changed_meaning(watched.target, valid, burst)]
            watched.garbage(problems, burst)
            tally[kind] += len(burst)
            for record in records:
                tally["refused" if isinstance(record, ProtocolError) else "samples"] += 1
    return watched, tally


def main(argv=None) -> int:
    """Run the bench; return 0 (the figures are the result, PASS/FAIL is printed)."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--inputs", type=int, default=10_000,
                        help="random inputs, and as many mutated ones, per parser "
                             "(default %(default)s)")
    parser.add_argument("--seed", type=int, default=0, help="random seed (default 0)")
    parser.add_argument("--limit-ms", type=float, default=100.0,
                        help="time limit per input, ms (default %(default)s)")
    args = parser.parse_args(argv)
    signal.signal(signal.SIGALRM, _alarm)
    rnd = random.Random(args.seed)
    header = (f"{'parser':<18}{'inputs':>8}{'random':>8}{'mutated':>8}{'samples':>9}"
              f"{'refused':>9}{'crashes':>9}{'hangs':>7}{'garbage':>9}{'us/input':>10}"
              f"{'slowest ms':>12}")
    print(f"fuzz bench: seed {args.seed}, per-input limit {args.limit_ms:g} ms\n{header}")
    failed, examples, start = 0, [], time.perf_counter()
    for target in TARGETS:
        watched, tally = fuzz(target, args.inputs, rnd, args.limit_ms / 1e3)
        per_input_us = watched.decode_s / watched.inputs * 1e6
        f = watched.failures
        print(f"{target.name:<18}{tally['random'] + tally['mutated']:>8}{tally['random']:>8}"
              f"{tally['mutated']:>8}{tally['samples']:>9}{tally['refused']:>9}"
              f"{f['crashes']:>9}{f['hangs']:>7}{f['garbage']:>9}{per_input_us:>10.0f}"
              f"{watched.slowest_s * 1e3:>12.2f}")
        failed += sum(f.values())
        examples += [f"  {target.name} {e}" for e in watched.examples]
    if examples:
        print("first failures:", *examples, sep="\n")
    print(f"{time.perf_counter() - start:.1f} s, {failed} failures (target 0 crashes, 0 hangs, "
          f"0 garbage): {'PASS' if not failed else 'FAIL'}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
