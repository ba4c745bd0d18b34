"""``soilcomp analyze``: the summary and report of a run, from a recording or offline (no ROS).

A bag with graph outputs (soilcomp/...) is read as recorded (``soilcomp_ros.bag.recorded``);
a bag of sensor inputs only, or any bag with ``--offline``, is driven through the nodes' own
chain without ROS (``soilcomp_ros.bag.offline``). ``python -m soilcomp_ros.bag.analysis --help``.
"""
from __future__ import annotations

import argparse
import logging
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
    epilog = "exit codes:\n" + "\n".join(f"  {code:3d}  {text}" for code, text in
                                         EXIT_CODES.items())
    parser = argparse.ArgumentParser(
        prog=prog, epilog=epilog, formatter_class=argparse.RawDescriptionHelpFormatter,
        description="Summarise a run (peak stress per depth and running gear, time at each "
                    "risk level, intervals without a verdict, agreement with each gauge) and "
                    "write plots and an HTML page. A bag with graph outputs (soilcomp/...) is "
                    "read as recorded; a bag of sensor inputs only, or any bag with --offline, "
                    "is driven through the estimation chain without ROS.")
    add_arguments(parser)
    return parser


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Add the analysis command's arguments to ``parser``."""
    parser.add_argument("bags", nargs="+", metavar="BAG",
                        help="bag directory or file; recorded: outputs and gauge readings may "
                             "be in two bags")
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
                        help="report directory (default ./analysis_<bag name>)")
    parser.add_argument("--no-report", action="store_true", help="print the summary only")
    parser.add_argument("--no-progress", action="store_true", help="no progress bar")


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
    """Print the summary of a run and write its report; return an exit code (see --help)."""
    try:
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
    return run_command(build_parser("python -m soilcomp_ros.bag.analysis").parse_args(argv))


if __name__ == "__main__":
    sys.exit(main())
