"""``soilcomp analyze``: the summary and report of a run, from a recording or offline (no ROS).

A bag with graph outputs (soilcomp/...) is read as recorded (``soilcomp_ros.bag.recorded``);
a bag of sensor inputs only, or any bag with ``--offline``, is driven through the nodes' own
chain without ROS (``soilcomp_ros.bag.offline``). Several bags, or ``--workers`` or
``--scheduler``, are a season: one task per bag on Dask distributed (``soilcomp_ros.bag.season``),
one table and one Parquet file.
``python -m soilcomp_ros.bag.analysis --help``.
"""
from __future__ import annotations

import argparse
import logging
import os
import sys
from contextlib import closing
from pathlib import Path

from soilcomp_ros.bag.common import (
    EXIT_BAG_UNREADABLE,
    EXIT_ERROR,
    EXIT_INTERRUPTED,
    EXIT_NOTHING_TO_PLAY,
    EXIT_OK,
    EXIT_UNKNOWN_TYPES,
    EXIT_USAGE,
    BagError,
    is_url,
    open_bag,
)
from soilcomp_ros.bag.offline import MONITOR_PARAMS, ScenarioError, find_scenario, load_scenario
from soilcomp_ros.bag.run import Run, relative_topic
from soilcomp_ros.bag.summary import RunSummary, summarize

LOG = logging.getLogger("soilcomp_ros.bag.analysis")

EXIT_CODES = {EXIT_OK: "summary printed and report written",
              EXIT_ERROR: "the analysis or the report failed",
              EXIT_USAGE: "bad command line, scenario, parameter or config file",
              EXIT_BAG_UNREADABLE: "a bag is missing, truncated or corrupt",
              EXIT_NOTHING_TO_PLAY: "a bag is empty or lacks the topics the analysis needs",
              EXIT_UNKNOWN_TYPES: "a topic has an unexpected message type",
              EXIT_INTERRUPTED: "interrupted"}


def build_parser(prog: str = "soilcomp analyze") -> argparse.ArgumentParser:
    """Return the argument parser of the analysis command."""
    parser = argparse.ArgumentParser(
        prog=prog, epilog=epilog(), formatter_class=argparse.RawDescriptionHelpFormatter,
        description=DESCRIPTION)
    add_arguments(parser)
    return parser


DESCRIPTION = (
    "Summarise a run (peak stress per depth and running gear, time at each risk level, "
    "intervals without a verdict, agreement with each gauge) and write plots and an HTML page. "
    "A bag with graph outputs (soilcomp/...) is read as recorded; a bag of sensor inputs only, "
    "or any bag with --offline, is driven through the estimation chain without ROS. Several "
    "bags (or --workers, --scheduler) are a season: one Dask task per bag, then one table per "
    "bag and per field (season.txt, season.csv), every sample in samples.parquet and one "
    "merged map per field in maps/ (GeoJSON, GeoTIFF, the .npz map file).")


def epilog() -> str:
    """Return the help's epilog: the bundled bags (BAG may name one) and the exit codes."""
    from soilcomp_ros.bag.replay import bundled_bags

    return (f"bundled bags: {', '.join(bundled_bags()) or 'none installed'}\n\n"
            "exit codes (a season: that of the first bag that failed, after the table):\n"
            + "\n".join(f"  {code:3d}  {text}" for code, text in EXIT_CODES.items()))


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Add the analysis command's arguments to ``parser``."""
    parser.add_argument("bags", nargs="+", metavar="BAG", type=bag_path,
                        help="bag directory or file, the name of a bundled bag, or a URL "
                             "(s3://bucket/bag with s3fs installed, file://, any fsspec "
                             "protocol: a season, each bag fetched by its task); several: a "
                             "season (one task each)")
    parser.add_argument("--workers", type=_workers, metavar="N",
                        help="season on a local Dask cluster of N worker processes on "
                             "127.0.0.1 (default: one per core, at most one per bag; 0: one "
                             "bag after the other in this process)")
    parser.add_argument("--scheduler", metavar="ADDRESS",
                        help="season on the Dask scheduler at ADDRESS (e.g. "
                             "tcp://127.0.0.1:8786) instead of a local cluster")
    parser.add_argument("--one-run", action="store_true",
                        help="the BAGs are one recorded run (outputs and gauge readings in "
                             "two bags), not a season")
    parser.add_argument("--offline", action="store_true",
                        help="compute the outputs from the sensor inputs of BAG (no ROS)")
    parser.add_argument("--scenario", help="scenario.yaml (default: the one inside BAG)")
    parser.add_argument("--vehicle", help="vehicle YAML (relative to config/ or cwd)")
    parser.add_argument("--soil", help="soil YAML (relative to config/ or cwd)")
    parser.add_argument("--gauges", help="gauge layout YAML; '' for none")
    parser.add_argument("--params", "--params-file", dest="params",
                        help=f"node parameter file (default config/{MONITOR_PARAMS})")
    parser.add_argument("--namespace", default="/",
                        help="namespace the graph ran in (default /)")
    parser.add_argument("--out", type=Path,
                        help="report directory (default ./analysis_<bag name>); of a season: "
                             "its table and samples (default ./season)")
    parser.add_argument("--no-report", action="store_true", help="print the summary only")
    parser.add_argument("--no-progress", action="store_true", help="no progress bar")


def bag_path(value: str) -> Path | str:
    """Return the bag at ``value``: a URL as it is, a path, or else the bundled bag of that name."""
    from soilcomp_ros.graph import bags_dir

    if is_url(value):           # fetched by the season's task (season.fetched)
        return value
    path = Path(value)
    bundled = bags_dir() / value
    return bundled if not path.exists() and path.name == value and bundled.exists() else path


def _workers(value: str) -> int:
    workers = int(value)
    if workers < 0:
        raise argparse.ArgumentTypeError(f"must be 0 or more, got {workers}")
    return workers


def is_season(args) -> bool:
    """Whether the command line asks for a season: several bags, --workers, --scheduler, a URL."""
    urls = any(is_url(bag) for bag in args.bags)
    if args.one_run and (args.workers is not None or args.scheduler or urls):
        raise ValueError("--one-run analyses one run here: it takes no --workers, --scheduler "
                         "or URL")
    return not args.one_run and (len(args.bags) > 1 or args.workers is not None
                                 or bool(args.scheduler) or urls)


def _has_outputs(bags, namespace: str) -> bool:
    for path in bags:
        with closing(open_bag(path)) as reader:
            if any(relative_topic(c.topic, namespace) in ("soilcomp/stress_profiles",
                                                          "soilcomp/risk") and c.msgcount
                   for c in reader.connections):
                return True
    return False


def analyse(args) -> tuple[Run, RunSummary]:
    """Run the analysis the parsed command line asks for; return the Run and its summary."""
    from soilcomp_ros.bag.offline import offline
    from soilcomp_ros.bag.recorded import from_recorded

    progress = False if args.no_progress else None
    scenario = args.scenario or find_scenario(args.bags[0])
    offline_mode = args.offline or not _has_outputs(args.bags, args.namespace)
    if offline_mode:
        if len(args.bags) > 1:
            raise ScenarioError("offline analysis takes one input bag, got "
                                f"{len(args.bags)}")
        run = offline(args.bags[0], scenario, args.vehicle, args.soil, args.gauges,
                      args.params, progress, args.namespace)
        if not args.offline:
            run.warnings.insert(0, "no graph outputs in the bag: analysed offline")
    else:
        run = from_recorded(args.bags, progress, args.namespace)
        if scenario:
            info = load_scenario(scenario)
            run.info.update({k: info[k] for k in ("name", "description", "expected_risk")
                             if k in info})
    return run, summarize(run)


def run_command(args) -> int:
    """Print the summary of a run and write its report; return an exit code (see --help).

    A season (:func:`is_season`) goes to :func:`soilcomp_ros.bag.season.run_command`.
    """
    try:
        if is_season(args):
            from soilcomp_ros.bag import season

            if args.workers is None:
                args.workers = min(len(args.bags), os.cpu_count() or 1)
            return season.run_command(args)
        run, summary = analyse(args)
        from soilcomp_ros.bag.report import format_summary

        print(format_summary(summary))
        if not args.no_report:
            from soilcomp_ros.bag.report import write_report

            out = args.out or Path(f"analysis_{Path(args.bags[0]).resolve().stem}")
            for path in write_report(run, summary, out):
                print(f"wrote {path}")
    except BagError as err:
        LOG.error("%s", err)
        return err.exit_code
    except ValueError as err:  # ScenarioError, ConfigError: bad input files
        LOG.error("%s", err)
        return EXIT_USAGE
    except OSError as err:
        LOG.error("cannot write the report: %s", err)
        return EXIT_ERROR
    except KeyboardInterrupt:
        return EXIT_INTERRUPTED
    return EXIT_OK


def main(argv=None) -> int:
    """Run the analysis command with ``argv`` (default: the command line)."""
    logging.basicConfig(level=logging.WARNING, format="%(levelname)s %(name)s: %(message)s")
    return run_command(build_parser("soilcomp-analyze").parse_args(argv))


if __name__ == "__main__":
    sys.exit(main())
