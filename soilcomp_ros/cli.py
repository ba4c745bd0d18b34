"""The ``soilcomp`` command: start the graph, replay bags, analyse them."""
import argparse
import sys
import time

from soilcomp_ros import __version__


def _monitor(args) -> int:
    """Start the graph of config/graph.yaml and wait until interrupted or a node exits."""
    from soilcomp_ros.graph import interrupt_on_signals, load_graph, start_nodes, stop_nodes

    interrupt_on_signals()
    groups = ["monitor", "bridges"] if args.bridges else ["monitor"]
    specs = load_graph(groups)
    processes = start_nodes(specs, use_sim_time=args.use_sim_time)
    print(f"soilcomp monitor: started {', '.join(s.name for s in specs)} "
          f"(Ctrl-C stops)", file=sys.stderr)
    try:
        while all(p.poll() is None for p in processes):
            time.sleep(0.2)
    except KeyboardInterrupt:
        pass
    failed = [(s.name, p.returncode) for s, p in zip(specs, processes, strict=True)
              if p.poll() not in (None, 0)]
    stop_nodes(processes)
    for name, code in failed:
        print(f"soilcomp monitor: node {name} exited with {code}", file=sys.stderr)
    return 1 if failed else 0


def _replay(args) -> int:
    from soilcomp_ros.bag.replay import run

    return run(args)


def build_parser() -> argparse.ArgumentParser:
    """Return the argument parser of ``soilcomp``."""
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
                         help="also start the sensor bridges (live hardware)")
    monitor.add_argument("--use-sim-time", action="store_true",
                         help="nodes follow /clock (for bag replay)")
    monitor.set_defaults(run=_monitor)

    replay = commands.add_parser(
        "replay", help="replay a bag through the live graph, print the summary, write plots",
        description="Start the graph, play a bag into it (with /clock), record its outputs, "
                    "then print a summary per running gear and write PNG plots and an HTML "
                    "page. Exit codes: 0 ok, 2 bad arguments, 3 unreadable bag, 4 nothing to "
                    "play, 5 no known message type, 6/7 the graph did not come up or failed.")
    replay.add_argument("bag", nargs="?", default=None,
                        help="bag directory or name of a bundled bag (default: seed000_6kmh)")
    replay.add_argument("-r", "--rate", type=float, default=1.0,
                        help="playback speed factor (default 1: recorded timing)")
    replay.add_argument("--fast", action="store_true",
                        help="as fast as possible without losing a message")
    replay.add_argument("-s", "--start-offset", type=float, default=0.0, metavar="S",
                        help="skip the first S seconds of the bag")
    replay.add_argument("-o", "--out", default="out", help="output directory (default out/)")
    replay.add_argument("--progress", action=argparse.BooleanOptionalAction, default=None,
                        help="progress bar on stderr (default: when stderr is a terminal)")
    replay.set_defaults(run=_replay)
    return parser


def main(argv=None) -> int:
    """Run ``soilcomp`` with ``argv`` (default: the command line); return the exit code."""
    parser = build_parser()
    args = parser.parse_args(argv)
    if args.command is None:
        parser.print_help()
        return 0
    try:
        return args.run(args)
    except ValueError as err:
        print(f"soilcomp {args.command}: {err}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
