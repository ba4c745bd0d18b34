"""The ``soilcomp`` command: entry point to the package's tools."""
import argparse
import sys


def build_parser() -> argparse.ArgumentParser:
    """Return the argument parser of ``soilcomp``."""
    parser = argparse.ArgumentParser(
        prog="soilcomp",
        description="Live soil-compaction monitoring for tractors and crawlers (ROS 2).",
    )
    parser.add_argument("--version", action="store_true", help="print the version and exit")
    return parser


def main(argv=None) -> int:
    """Run ``soilcomp`` with ``argv`` (default: the command line); return the exit code."""
    args = build_parser().parse_args(argv)
    if args.version:
        from soilcomp_ros import __version__

        print(__version__)
    return 0


if __name__ == "__main__":
    sys.exit(main())
