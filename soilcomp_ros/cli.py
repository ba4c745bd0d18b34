"""The ``soilcomp`` command: start the graph, replay, analyse, record and play bags."""
import argparse
import sys
import time

from soilcomp_ros import __version__

PASSED_ON = {"record": ("soilcomp_ros.bag.recorder", "record topics to an MCAP rosbag2 that "
                        "survives a kill"),
             "play": ("soilcomp_ros.bag.player", "play a rosbag2 on its topics with /clock")}
"""Subcommands that are whole commands of their own: their arguments go to their main()."""


def _monitor(args) -> int:
    """Start the graph of config/graph.yaml and wait until interrupted or a node exits.

    The bridges (``--bridges``) are managed nodes: once started they are configured and
    activated through their lifecycle services; one that does not come up is reported and the
    graph runs on without it.
    """
    from soilcomp_ros.graph import (
        check_namespace,
        check_parameter_files,
        foxglove_view,
        interrupt_on_signals,
        load_graph,
        start_nodes,
        stop_nodes,
    )

    interrupt_on_signals()
    namespace = check_namespace(args.namespace)
    groups = ["monitor_one_process" if args.one_process else "monitor"]
    groups += ["bridges"] if args.bridges else []
    groups += ["foxglove"] if args.foxglove else []
    specs = load_graph(groups)
    extra = [args.params_file] if args.params_file else []
    check_parameter_files(specs, extra)      # refused here, not by each node's rcl
    processes = start_nodes(specs, use_sim_time=args.use_sim_time, namespace=namespace,
                            params_files=extra)
    print(f"soilcomp monitor: started {', '.join(s.name or s.executable for s in specs)} "
          f"(Ctrl-C stops)", file=sys.stderr)
    if args.foxglove:
        layout = None if namespace == "/" else (  # the packaged one is the root namespace's
            f"from python -m soilcomp_ros.nodes.foxglove_layout --namespace {namespace} "
            "--vehicle-config FILE -o layout.json")
        print(f"soilcomp monitor: {foxglove_view(extra, layout)}", file=sys.stderr)
    try:
        if args.bridges:
            _bring_up_bridges(namespace)
        while all(p.poll() is None for p in processes):
            time.sleep(0.2)
    except KeyboardInterrupt:
        pass
    failed = [(s.name or s.executable, p.returncode) for s, p in zip(specs, processes, strict=True)
              if p.poll() not in (None, 0)]
    stop_nodes(processes)
    for name, code in failed:
        print(f"soilcomp monitor: node {name} exited with {code}", file=sys.stderr)
    return 1 if failed else 0


def _bring_up_bridges(namespace: str) -> None:
    """Configure and activate the bridges; report each that does not come up."""
    from soilcomp_ros.graph import load_graph
    from soilcomp_ros.nodes.lifecycle import bring_up

    names = [spec.name for spec in load_graph(["bridges"])]
    failed = bring_up(names, namespace)
    for name, reason in failed.items():
        print(f"soilcomp monitor: bridge {name} is not up: {reason}", file=sys.stderr)
    up = [name for name in names if name not in failed]
    if up:
        print(f"soilcomp monitor: active: {', '.join(up)}", file=sys.stderr)


def _replay(args) -> int:
    from soilcomp_ros.bag.replay import run

    if args.fast and args.rate != 1.0:
        raise ValueError("--fast plays as fast as possible: it takes no --rate")
    if not args.rate > 0:
        raise ValueError(f"--rate must be > 0, got {args.rate}")
    if not 0.0 <= args.max_unassessed <= 1.0:
        raise ValueError(f"--max-unassessed must be in [0, 1], got {args.max_unassessed}")
    return run(args)


def _analyze(args) -> int:
    from soilcomp_ros.bag.analysis import run_command

    return run_command(args)


def _params_file_argument(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--params-file", metavar="FILE",
                        help="ROS 2 parameter file read by every node after its own "
                             "(config/params/); checked before any node starts")


def _foxglove_argument(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--foxglove", action="store_true",
                        help="also serve the graph's topics to Foxglove (foxglove_node: a "
                             "WebSocket on 127.0.0.1:8765; config/params/foxglove.yaml or "
                             "--params-file set address and port; layout "
                             "config/foxglove/soilcomp.json, or python -m "
                             "soilcomp_ros.nodes.foxglove_layout for a namespace and vehicle)")


def _discovery_argument(parser: argparse.ArgumentParser) -> None:
    from soilcomp_ros.graph import DISCOVERY, DISCOVERY_VARIABLE

    parser.add_argument("--discovery", choices=tuple(DISCOVERY),
                        help="DDS discovery of the graph's processes: localhost (the default "
                             f"unless {DISCOVERY_VARIABLE} is set) keeps every other host out; "
                             "subnet lets the machines of the local network in (docs/security.md)")


def build_parser() -> argparse.ArgumentParser:
    """Return the argument parser of ``soilcomp``."""
    from soilcomp_ros.bag.analysis import DESCRIPTION as analysis_description
    from soilcomp_ros.bag.analysis import add_arguments as analysis_arguments
    from soilcomp_ros.bag.analysis import epilog as analysis_epilog
    from soilcomp_ros.bag.replay import (
        DEFAULT_BAG,
        EXIT_GRAPH_FAILED,
        EXIT_INCOMPLETE,
        EXIT_LOST,
        bundled_bags,
    )

    parser = argparse.ArgumentParser(
        prog="soilcomp",
        description="Live soil-compaction monitoring for tractors and crawlers (ROS 2).")
    parser.add_argument("--version", action="version", version=f"soilcomp_ros {__version__}")
    commands = parser.add_subparsers(dest="command", metavar="COMMAND")
    monitor = commands.add_parser(
        "monitor", help="start the node graph (what `ros2 launch soilcomp_ros "
                        "monitor.launch.py` starts)",
        description="Start the nodes of config/graph.yaml, each as its own process.")
    monitor.add_argument("--bridges", action="store_true",
                         help="also start the sensor bridges (live hardware) and bring them "
                              "up: configure, then activate (lifecycle services)")
    monitor.add_argument("--use-sim-time", action="store_true",
                         help="nodes follow /clock (for bag replay)")
    monitor.add_argument("--namespace", default="/",
                         help="namespace of the nodes and their topics, e.g. /tractor1")
    monitor.add_argument("--one-process", action="store_true",
                         help="run dynamics, stress and comparator in one process on one "
                              "executor (small tractor computers)")
    _foxglove_argument(monitor)
    _params_file_argument(monitor)
    _discovery_argument(monitor)
    monitor.set_defaults(run=_monitor)

    replay = commands.add_parser(
        "replay", help="replay a bag through the live graph, print the summary, write plots",
        formatter_class=argparse.RawDescriptionHelpFormatter,
        description="Run the bag offline (to know what the graph must produce), start the "
                    "graph, play the bag into it (with /clock), record its outputs, then print "
                    "a summary per running gear and write PNG plots and an HTML page.",
        epilog=f"bundled bags: {', '.join(bundled_bags()) or 'none installed'}\n\n"
               "exit codes: 0 ok, 2 bad arguments, 3 unreadable bag, 4 nothing to play, "
               "5 no known message type, 6 subscribers missing, "
               f"{EXIT_GRAPH_FAILED} a node or the recorder failed or the graph did not come "
               f"up, {EXIT_LOST} messages lost, {EXIT_INCOMPLETE} more of the run than "
               "--max-unassessed without a verdict, 130 interrupted")
    replay.add_argument("bag", nargs="?", default=None,
                        help=f"bag directory or name of a bundled bag (default: {DEFAULT_BAG})")
    replay.add_argument("-r", "--rate", type=float, default=1.0,
                        help="playback speed factor (default 1: recorded timing)")
    replay.add_argument("--fast", action="store_true",
                        help="as fast as possible without losing a message")
    replay.add_argument("-s", "--start-offset", type=float, default=0.0, metavar="S",
                        help="skip the first S seconds of the bag")
    replay.add_argument("-o", "--out", default="out", help="output directory (default out/)")
    replay.add_argument("--namespace", default="/",
                        help="run the graph under this namespace, e.g. /tractor1")
    replay.add_argument("--one-process", action="store_true",
                        help="run dynamics, stress and comparator in one process")
    replay.add_argument("--timeout", type=float, default=30.0, metavar="S",
                        help="end with outputs missing when none came for S s (default 30)")
    replay.add_argument("--max-unassessed", type=float, default=0.1, metavar="F",
                        help=f"exit {EXIT_INCOMPLETE} when more than this share of the run has "
                             "no verdict (default 0.1)")
    replay.add_argument("--progress", action=argparse.BooleanOptionalAction, default=None,
                        help="progress bar on stderr (default: when stderr is a terminal)")
    _foxglove_argument(replay)
    _params_file_argument(replay)
    _discovery_argument(replay)
    replay.set_defaults(run=_replay)

    analyze = commands.add_parser(
        "analyze", help="summary and report of a recorded run, or of a bag of inputs offline; "
                        "a season of many bags on Dask",
        formatter_class=argparse.RawDescriptionHelpFormatter,
        description=analysis_description, epilog=analysis_epilog())
    analysis_arguments(analyze)
    analyze.set_defaults(run=_analyze)

    for name, (_, text) in PASSED_ON.items():
        commands.add_parser(name, help=text, add_help=False)
    return parser


def main(argv=None) -> int:
    """Run ``soilcomp`` with ``argv`` (default: the command line); return the exit code.

    DDS discovery stays on this host unless ``--discovery subnet`` (monitor, replay) or
    ROS_AUTOMATIC_DISCOVERY_RANGE says otherwise (:func:`soilcomp_ros.graph.set_discovery`).
    """
    from soilcomp_ros.graph import set_discovery

    argv = sys.argv[1:] if argv is None else list(argv)
    if argv and argv[0] in PASSED_ON:
        import importlib

        set_discovery(None)
        return importlib.import_module(PASSED_ON[argv[0]][0]).main(argv[1:])
    parser = build_parser()
    args = parser.parse_args(argv)
    if args.command is None:
        parser.print_help()
        return 0
    set_discovery(getattr(args, "discovery", None))
    try:
        return args.run(args)
    except ValueError as err:
        print(f"soilcomp {args.command}: {err}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
