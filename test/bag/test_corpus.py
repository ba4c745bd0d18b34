"""The broken-bag corpus (corpus.py) through the offline analysis; a few cases through the CLIs.

Every case of the corpus goes through ``soilcomp analyze --offline`` (in this process): it is
refused with exit 3 and one line naming the bag, or read with the bad messages skipped and
counted, or read with a warning naming what was left out; never a traceback, never a result
that differs from the sound bag's without a word. ``soilcomp play`` and ``soilcomp replay``
(they start ROS) take a handful of representative cases.
"""
import logging
import subprocess
from collections import Counter

import pytest

from soilcomp_ros.bag import analysis
from soilcomp_ros.bag.common import EXIT_BAG_UNREADABLE, EXIT_OK
from soilcomp_ros.graph import executable_path

from .corpus import IMU, make_corpus

OUTCOME = {"refuse": "refused", "skip": "skipped", "warn": "warned"}
"""What each case's expectation calls the outcome."""


@pytest.fixture(scope="module")
def corpus(tmp_path_factory):
    return make_corpus(tmp_path_factory.mktemp("corpus"))


def analyse(bag, capsys, caplog):
    """Run ``soilcomp analyze BAG --offline``; return exit code, log lines, stdout."""
    capsys.readouterr()
    caplog.clear()
    args = analysis.build_parser().parse_args([str(bag), "--offline", "--no-report",
                                               "--no-progress"])
    code = analysis.run_command(args)
    lines = [(r.levelno, r.getMessage()) for r in caplog.records if r.levelno >= logging.WARNING]
    return code, lines, capsys.readouterr().out


def outcome(case, code, lines, out, reference) -> str:
    """Classify what the analysis did with a case."""
    same = out.replace(str(case.path), "BAG") == reference
    if code == EXIT_BAG_UNREADABLE:
        one = len(lines) == 1 and lines[0][0] == logging.ERROR and "\n" not in lines[0][1]
        return "refused" if one and case.names in lines[0][1] else "refusal not one line"
    if code != EXIT_OK:
        return f"exit {code}"
    if case.expect == "skip" and f"skipped {case.skipped} message(s) of vehicle/imu" in out:
        return "skipped"
    if any(case.names in text for _, text in lines):
        return "warned" if same or not case.same else "warned, result changed"
    return "same" if same else "silent wrong"


def test_every_broken_bag_is_refused_in_one_line_or_read_with_what_was_left_out_counted(
        corpus, capsys, caplog):
    base, cases = corpus
    caplog.set_level(logging.WARNING)
    code, lines, reference = analyse(base, capsys, caplog)
    assert code == EXIT_OK and not lines and "rear_left" in reference
    reference = reference.replace(str(base), "BAG")
    results, tally = [], Counter()
    for case in cases:
        try:
            code, lines, out = analyse(case.path, capsys, caplog)
            got = outcome(case, code, lines, out, reference)
        except Exception as err:  # a traceback: counted, reported below
            got = f"traceback {type(err).__name__}: {err}"
        results.append((case, got))
        tally[(case.kind, got.split(":")[0])] += 1
    print("\nbag corpus through soilcomp analyze --offline:")
    for (kind, got), n in sorted(tally.items()):
        print(f"  {kind:12s} {got:28s} {n}")
    print(f"  {len(cases)} cases: tracebacks {sum(g.startswith('traceback') for _, g in results)}"
          f", silent wrong {sum(g == 'silent wrong' for _, g in results)}")
    wrong = [f"{c.kind}: {c.name}: expected {c.expect}, got {got}" for c, got in results
             if got != OUTCOME[c.expect]]
    assert not wrong, "\n".join(wrong)
    assert len(cases) >= 90 and {c.kind for c in cases} == {
        "truncation", "bit flip", "zstd", "magic/zero", "no metadata", "files", "metadata",
        "definitions"}


def soilcomp(*args, cwd=None):
    """Run the installed ``soilcomp`` command; return (exit code, stdout, stderr lines)."""
    result = subprocess.run([str(executable_path("soilcomp")), *map(str, args)],
                            capture_output=True, text=True, timeout=300, cwd=cwd)
    return result.returncode, result.stdout, result.stderr.strip().splitlines()


REPRESENTATIVE = ("frame magic, chunk CRCs zero", "a file listed twice, counts doubled",
                  "start time")
"""Refusals beside the first of each kind."""


@pytest.mark.slow
def test_play_and_replay_refuse_representative_cases_in_one_line(corpus, tmp_path):
    _, cases = corpus
    first = {c.kind: c for c in reversed(cases) if c.expect == "refuse"}
    chosen = [*first.values(), *(c for c in cases if c.name in REPRESENTATIVE)]
    assert len(chosen) == len(first) + len(REPRESENTATIVE) == 11
    for case in chosen:
        for command in (("play", case.path, "--fast", "--no-progress"),
                        ("replay", case.path, "--fast", "-o", tmp_path / "out")):
            code, out, err = soilcomp(*command)
            assert (code, len(err)) == (EXIT_BAG_UNREADABLE, 1), (command, out, err)
            assert str(case.path) in err[0] and "Traceback" not in err[0]
    assert not (tmp_path / "out").exists(), "a refused replay writes nothing"


@pytest.mark.slow
def test_play_skips_and_counts_messages_that_do_not_decode(corpus):
    base, cases = corpus
    case = next(c for c in cases if c.name == "4 IMU messages of a twist")
    code, out, err = soilcomp("play", case.path, "--fast", "--no-progress")
    assert code == EXIT_OK, err
    played = dict(line.split("\t")[:2] for line in out.splitlines())
    _, sound, _ = soilcomp("play", base, "--fast", "--no-progress")
    assert int(played[IMU]) == int(dict(line.split("\t")[:2]
                                        for line in sound.splitlines())[IMU]) - 4
    assert any(f"skipped 4 message(s) of {IMU} that do not decode" in line for line in err)


def test_replay_plays_what_the_offline_run_reads_when_messages_do_not_decode(ros, corpus,
                                                                               tmp_path):
    from soilcomp_ros.bag.replay import replay_bag

    _, cases = corpus
    case = next(c for c in cases if c.name == "4 IMU messages cut short")
    result, reference, _ = replay_bag(case.path, tmp_path, fast=True, progress=False)
    assert reference.counts["vehicle/imu"] == result.played[IMU]
    assert "skipped 4 message(s) of vehicle/imu (not decodable as sensor_msgs/msg/Imu)" in \
        reference.warnings
    assert result.lost == {} and result.expected["soilcomp/risk"]
