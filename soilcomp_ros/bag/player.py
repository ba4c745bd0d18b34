"""Bag player: publishes a rosbag2's serialized messages on their topics with the recorded timing.

Run as ``python -m soilcomp_ros.bag.player BAG [options]`` (``--help`` lists them). Reads MCAP
and sqlite3 bags with rosbags, publishes /clock, and has an as-fast-as-possible mode that loses
nothing: it waits for the expected subscribers, offers reliable keep-all QoS and waits for every
batch to be acknowledged before sending the next.
"""
from __future__ import annotations

import argparse
import logging
import os
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path

import rclpy
from rclpy.context import Context
from rclpy.duration import Duration
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
from rosgraph_msgs.msg import Clock
from tqdm import tqdm

from soilcomp_ros.bag.common import (
    EXIT_INTERRUPTED,
    EXIT_OK,
    LOG,
    BagError,
    BagReadError,
    ClockJumpDetector,
    NothingToPlayError,
    SubscribersMissingError,
    UnknownTypesError,
    build_typestore,
    header_stamp_ns,
    message_class,
    open_bag,
    playback_qos,
    starts_with_header,
)
from soilcomp_ros.graph import TOOLS_ENCLAVE, security_args

_NS = 1_000_000_000
CLOCK_TOPIC = "/clock"
# A writer sees a reader before the reader has matched the writer; samples sent in between can
# be dropped by a volatile reader. Waiting this long (s) after the match closes that window.
SETTLE_S = 0.5
WATCH_S = 0.1
"""Longest wall time (s) between two calls of a playback's watch."""
FAST_ACKS = Path(__file__).with_name("fast_acks.xml")
"""Fast DDS profile of the player command in --fast mode: acknowledgements in ms, not s."""
PROFILE_VARIABLES = ("FASTRTPS_DEFAULT_PROFILES_FILE", "FASTDDS_DEFAULT_PROFILES_FILE")
@dataclass
class PlayOptions:
    """How to play a bag.

    Parameters
    ----------
    rate : float
        Playback speed factor (1 = recorded timing, 2 = twice as fast); ignored when ``fast``.
    start_offset_s : float
        Skip this much of the bag's beginning (s, >= 0).
    topics : list of str or None
        Topics to play; None plays all.
    loops : int
        Passes over the bag (>= 1), 0 for ever.
    fast : bool
        As fast as possible without loss (reliable, keep-all, acknowledged batches).
    wait_for_subscribers : int
        Before starting, wait until every waited-for topic has this many matched subscribers.
    wait_topics : list of str or None
        Topics whose subscribers are waited for; None means every played topic.
    wait_for : dict of str to int or None
        Matched subscribers to wait for per topic (names as played, namespace included);
        replaces ``wait_for_subscribers`` and ``wait_topics`` when given; topics the bag does
        not hold are not waited for.
    namespace : str
        Play every topic of the bag under this namespace (``/vehicle/imu`` -> ``/tractor1/
        vehicle/imu``); "" plays them as recorded.
    wait_timeout_s : float
        Give up waiting for subscribers (and for acknowledgements) after this long (s).
    clock : bool
        Publish rosgraph_msgs/Clock on /clock with the bag's time.
    clock_hz : float
        Highest /clock rate in bag time (Hz); 0 publishes a clock before every message.
    max_gap_s : float
        Gaps in the recording longer than this (s) are reported and skipped in timed playback.
    batch : int
        Messages sent between acknowledgement waits in fast mode; 0 waits for none (the
        caller paces the playback through the watch of :meth:`Player.play`).
    progress : bool or None
        tqdm progress bar on stderr; None shows it when stderr is a terminal.
    """

    rate: float = 1.0
    start_offset_s: float = 0.0
    topics: list[str] | None = None
    loops: int = 1
    fast: bool = False
    wait_for_subscribers: int = 0
    wait_topics: list[str] | None = None
    wait_for: dict[str, int] | None = None
    namespace: str = ""
    wait_timeout_s: float = 30.0
    clock: bool = True
    clock_hz: float = 100.0
    max_gap_s: float = 5.0
    batch: int = 100
    progress: bool | None = None

    def __post_init__(self):
        checks = {"rate": self.rate > 0, "start_offset_s": self.start_offset_s >= 0,
                  "loops": self.loops >= 0, "wait_for_subscribers": self.wait_for_subscribers >= 0,
                  "wait_timeout_s": self.wait_timeout_s > 0, "clock_hz": self.clock_hz >= 0,
                  "max_gap_s": self.max_gap_s > 0, "batch": self.batch >= 0}
        for name, ok in checks.items():
            if not ok:
                raise ValueError(f"PlayOptions.{name} out of range: {getattr(self, name)!r}")


@dataclass
class PlayResult:
    """What a playback did: messages published per topic, wall time, warnings.

    ``skipped_messages`` counts per topic the messages not published because their bytes do
    not decode as the topic's type (a subscriber could not take them).

    ``started_s`` is the monotonic time (s) at which publishing began, once the subscribers
    had matched and settled; ``wall_s`` is the playing time from then on (s).
    """

    counts: dict[str, int] = field(default_factory=dict)
    wall_s: float = 0.0
    started_s: float = 0.0
    clock_messages: int = 0
    skipped_topics: dict[str, str] = field(default_factory=dict)
    gaps: int = 0
    backwards_stamps: dict[str, int] = field(default_factory=dict)
    skipped_messages: dict[str, int] = field(default_factory=dict)

    @property
    def total(self) -> int:
        """Messages published on all bag topics (/clock not included)."""
        return sum(self.counts.values())


def rclpy_qos(qos) -> QoSProfile:
    """Convert a rosbags Qos to an rclpy QoSProfile (history, depth, reliability, durability)."""
    return QoSProfile(history=HistoryPolicy(qos.history.value), depth=max(qos.depth, 1),
                      reliability=ReliabilityPolicy(qos.reliability.value),
                      durability=DurabilityPolicy(qos.durability.value))


class Player:
    """Plays one rosbag2 through publishers of ``node``.

    Parameters
    ----------
    node : rclpy.node.Node
        Node that owns the publishers (it needs no spinning).
    bag : Path or str
        Bag directory or .mcap/.db3 file.
    options : PlayOptions
        Playback options.

    Raises
    ------
    BagReadError
        The bag cannot be opened.
    NothingToPlayError
        The bag is empty, or none of the selected topics is in it.
    UnknownTypesError
        None of the selected topics has an importable message type.
    """

    def __init__(self, node: Node, bag, options: PlayOptions | None = None):
        self.node = node
        self.bag = Path(bag)
        self.options = options or PlayOptions()
        self.result = PlayResult()
        self._store = build_typestore()
        self._reader = open_bag(self.bag)
        try:
            self._connections = self._select_connections()
            self._publishers = self._create_publishers()
        except BaseException:
            self._reader.close()
            raise
        self._clock_pub = (node.create_publisher(Clock, CLOCK_TOPIC, 10)
                           if self.options.clock else None)
        self._watch = None
        self._watched_s = 0.0

    def _select_connections(self):
        reader, opts = self._reader, self.options
        if reader.message_count == 0:
            raise NothingToPlayError(f"bag {self.bag} is empty (no messages)")
        in_bag = {c.topic for c in reader.connections}
        wanted = set(opts.topics) if opts.topics else in_bag
        if missing := sorted(wanted - in_bag):
            LOG.warning("bag %s has no topic %s", self.bag, ", ".join(missing))
        connections = [c for c in reader.connections if c.topic in wanted]
        if opts.clock and any(c.topic == CLOCK_TOPIC for c in connections):
            LOG.warning("bag %s: its own %s is not replayed (the player publishes the clock)",
                        self.bag, CLOCK_TOPIC)
            connections = [c for c in connections if c.topic != CLOCK_TOPIC]
        if not connections or not sum(c.msgcount for c in connections):
            raise NothingToPlayError(f"bag {self.bag}: no messages on the selected topics "
                                     f"{sorted(wanted)}")
        return connections

    def _create_publishers(self):
        publishers, kept = {}, []
        for conn in self._connections:
            try:
                cls = message_class(conn.msgtype, self._store)
            except ValueError as err:
                self.result.skipped_topics[conn.topic] = str(err)
                LOG.warning("bag %s: topic %s skipped: %s", self.bag, conn.topic, err)
                continue
            if conn.topic not in publishers:
                qos = playback_qos(conn.ext.offered_qos_profiles, self.options.fast)
                publishers[conn.topic] = self.node.create_publisher(
                    cls, self.played_name(conn.topic), rclpy_qos(qos))
                self.result.counts[conn.topic] = 0
            kept.append(conn)
        if not any(c.msgcount for c in kept):
            for pub in publishers.values():
                self.node.destroy_publisher(pub)
            raise UnknownTypesError(f"bag {self.bag}: no topic has an importable message type "
                                    f"({self.result.skipped_topics})")
        self._connections = kept
        self._header_topics = {c.topic for c in kept
                               if starts_with_header(self._reader.typestore, c.msgtype)}
        return publishers

    @property
    def duration_s(self) -> float:
        """Bag time one pass plays (s): the bag's span less the start offset."""
        span = (self._reader.end_time - self._reader.start_time) / _NS
        return max(span - self.options.start_offset_s, 0.0)

    @property
    def topics(self) -> list[str]:
        """Topics this player publishes (as in the bag)."""
        return sorted(self._publishers)

    def topics_in_bag(self) -> dict[str, int]:
        """Messages per topic (as in the bag) that one pass plays."""
        counts = {}
        for conn in self._connections:
            counts[conn.topic] = counts.get(conn.topic, 0) + conn.msgcount
        return counts

    def played_name(self, topic: str) -> str:
        """Return the name a bag topic is played on (under ``options.namespace``)."""
        namespace = self.options.namespace.rstrip("/")
        return f"{namespace}{topic}" if namespace else topic

    @property
    def end_ns(self) -> int:
        """Bag time of the last message (ns)."""
        return self._reader.end_time

    def publish_clock(self, stamp_ns: int) -> None:
        """Publish /clock at ``stamp_ns`` (ns), e.g. past the bag's end to fire timers."""
        if self._clock_pub:
            self._clock_pub.publish(Clock(clock=_time_msg(stamp_ns)))
            self.result.clock_messages += 1

    def wait_for_subscribers(self, watch=None) -> None:
        """Block until the waited-for topics have the expected subscribers matched.

        ``watch`` (optional) is called every 20 ms and may raise to give up.

        Raises
        ------
        SubscribersMissingError
            They did not match within ``options.wait_timeout_s``.
        """
        opts = self.options
        publishers = {self.played_name(t): p for t, p in self._publishers.items()}
        if self._clock_pub:
            publishers[CLOCK_TOPIC] = self._clock_pub
        need = opts.wait_for
        if need is None:
            need = dict.fromkeys(opts.wait_topics or self.topics, opts.wait_for_subscribers)
        else:
            need = {t: n for t, n in need.items() if t in publishers}
        need = {t: n for t, n in need.items() if n}
        if not need:
            return
        if unknown := sorted(set(need) - set(publishers)):
            raise SubscribersMissingError(f"cannot wait for subscribers of {unknown}: "
                                          f"not played from bag {self.bag}")
        deadline = time.monotonic() + opts.wait_timeout_s
        while True:
            short = {t: publishers[t].get_subscription_count() for t in need}
            short = {t: f"{count} of {need[t]}" for t, count in short.items() if count < need[t]}
            if not short:
                time.sleep(SETTLE_S)
                return
            if time.monotonic() > deadline:
                raise SubscribersMissingError(
                    f"bag {self.bag}: after {opts.wait_timeout_s} s these topics lack "
                    f"subscribers: {short}")
            if watch is not None:
                watch()
            time.sleep(0.02)

    def play(self, watch=None) -> PlayResult:
        """Wait for subscribers, then play the bag ``options.loops`` times.

        ``watch`` (optional) is called at least every ``WATCH_S`` of wall time while waiting
        and playing, and may raise to stop the playback (a subscriber process died).

        Returns
        -------
        PlayResult
            Counts per topic, also available as ``result`` when playback stops on an error.

        Raises
        ------
        BagReadError
            The bag turns out corrupt while reading; messages before the fault were published.
        SubscribersMissingError
            Subscribers did not match in time.
        """
        opts = self.options
        self.wait_for_subscribers(watch)
        self._watch = watch
        self._watched_s = time.monotonic()
        total = sum(c.msgcount for c in self._connections) * (opts.loops or 1)
        show = sys.stderr.isatty() if opts.progress is None else opts.progress
        started = self.result.started_s = time.monotonic()
        with tqdm(total=total, unit="msg", file=sys.stderr, disable=not show,
                  desc=self.bag.name) as bar:
            passes = 0
            while opts.loops == 0 or passes < opts.loops:
                self._play_once(bar)
                passes += 1
            if opts.batch:
                self._flush()
        self.result.wall_s = time.monotonic() - started
        for topic, count in sorted(self.result.skipped_messages.items()):
            LOG.warning("bag %s: skipped %d message(s) of %s that do not decode", self.bag,
                        count, topic)
        return self.result

    def _messages(self):
        start = self._reader.start_time + round(self.options.start_offset_s * _NS)
        try:
            for conn, stamp, raw in self._reader.messages(connections=self._connections,
                                                          start=start):
                if self._decodes(conn, raw):
                    yield conn, stamp, raw
        except BagError:
            raise
        except Exception as err:  # rosbags raises many kinds on corrupt records
            raise BagReadError(f"bag {self.bag} is corrupt after {self.result.total} messages: "
                               f"{' '.join(str(err).split())}") from err

    def _decodes(self, conn, raw) -> bool:
        """Whether ``raw`` decodes as the topic's type; count and warn (once) when not."""
        try:
            self._store.deserialize_cdr(raw, conn.msgtype)
            return True
        except Exception as err:  # rosbags raises several kinds on bytes it cannot decode
            skipped = self.result.skipped_messages
            skipped[conn.topic] = skipped.get(conn.topic, 0) + 1
            if skipped[conn.topic] == 1:
                LOG.warning("bag %s: skipping the messages of %s that do not decode as %s "
                            "(first: %s)", self.bag, conn.topic, conn.msgtype,
                            " ".join(str(err).split()))
            return False

    def _play_once(self, bar) -> None:
        opts, result = self.options, self.result
        jumps = ClockJumpDetector(str(self.bag), round(opts.max_gap_s * _NS))
        clock_step = round(_NS / opts.clock_hz) if opts.clock_hz else 0
        last_clock = None
        base_bag = base_wall = None
        pending = set()
        for conn, stamp, raw in self._messages():
            if jumps.recording_gap(conn.topic, stamp) and base_bag is not None:
                base_bag, base_wall = stamp, time.monotonic()
            if conn.topic in self._header_topics and len(raw) >= 12 and raw[1] == 1:
                jumps.header_stamp(conn.topic, header_stamp_ns(raw))
            if not opts.fast:
                if base_bag is None:
                    base_bag, base_wall = stamp, time.monotonic()
                delay = base_wall + (stamp - base_bag) / _NS / opts.rate - time.monotonic()
                while delay > 0:
                    time.sleep(min(delay, WATCH_S))
                    self._check_watch()
                    delay = base_wall + (stamp - base_bag) / _NS / opts.rate - time.monotonic()
            if self._clock_pub and (last_clock is None or stamp - last_clock >= clock_step):
                self._clock_pub.publish(Clock(clock=_time_msg(stamp)))
                result.clock_messages += 1
                last_clock = stamp
            self._publishers[conn.topic].publish(bytes(raw))
            result.counts[conn.topic] += 1
            bar.update()
            self._check_watch()
            if opts.fast and opts.batch:
                pending.add(conn.topic)
                if sum(result.counts.values()) % opts.batch == 0:
                    self._flush(pending)
                    pending = set()
        result.gaps += jumps.gaps
        for topic, n in jumps.backwards.items():
            result.backwards_stamps[topic] = result.backwards_stamps.get(topic, 0) + n

    def _check_watch(self) -> None:
        if self._watch is not None and time.monotonic() - self._watched_s >= WATCH_S:
            self._watched_s = time.monotonic()
            self._watch()

    def _flush(self, topics=None) -> None:
        """Wait until subscribers acknowledged what ``topics`` published (all when None)."""
        step = Duration(nanoseconds=round(WATCH_S * _NS))
        for topic in sorted(topics if topics is not None else self._publishers):
            deadline = time.monotonic() + self.options.wait_timeout_s
            while not self._publishers[topic].wait_for_all_acked(step):
                self._check_watch()
                if time.monotonic() > deadline:
                    LOG.warning("bag %s: subscribers of %s did not acknowledge within %.1f s",
                                self.bag, topic, self.options.wait_timeout_s)
                    break

    def close(self) -> None:
        """Close the bag and destroy the publishers."""
        self._reader.close()
        for pub in self._publishers.values():
            self.node.destroy_publisher(pub)
        if self._clock_pub:
            self.node.destroy_publisher(self._clock_pub)

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()
        return False


def _time_msg(stamp_ns: int):
    from builtin_interfaces.msg import Time

    return Time(sec=stamp_ns // _NS, nanosec=stamp_ns % _NS)


def build_parser() -> argparse.ArgumentParser:
    """Return the argument parser of the player command."""
    parser = argparse.ArgumentParser(
        prog="soilcomp play",
        description="Play a rosbag2 (MCAP or sqlite3) on its topics with the recorded timing.",
        epilog="exit codes: 0 ok, 1 other error, 2 usage, 3 bag unreadable/corrupt, "
               "4 nothing to play (empty bag, topics or offset), 5 no importable message type, "
               "6 subscribers missing, 130 interrupted")
    parser.add_argument("bag", type=Path, help="bag directory, or one .mcap/.db3 file")
    parser.add_argument("-r", "--rate", type=float, default=1.0,
                        help="speed factor (default 1: recorded timing)")
    parser.add_argument("-s", "--start-offset", type=float, default=0.0, metavar="S",
                        help="skip the first S seconds of the bag")
    parser.add_argument("-t", "--topics", nargs="+", metavar="TOPIC",
                        help="play only these topics")
    parser.add_argument("-l", "--loop", type=int, default=1, metavar="N",
                        help="play N times (0: for ever; default 1)")
    parser.add_argument("--fast", action="store_true",
                        help="as fast as possible, losing nothing (reliable, keep-all, "
                             "acknowledged batches)")
    parser.add_argument("--wait-for-subscribers", type=int, default=0, metavar="N",
                        help="start when each waited-for topic has N subscribers")
    parser.add_argument("--wait-topics", nargs="+", metavar="TOPIC",
                        help="topics whose subscribers are waited for (default: all played)")
    parser.add_argument("--wait-timeout", type=float, default=30.0, metavar="S",
                        help="give up waiting for subscribers/acknowledgements after S s")
    parser.add_argument("--no-clock", action="store_true", help="do not publish /clock")
    parser.add_argument("--clock-hz", type=float, default=100.0,
                        help="highest /clock rate in bag time (0: before every message)")
    parser.add_argument("--max-gap", type=float, default=5.0, metavar="S",
                        help="report (and skip in timed playback) recording gaps over S s")
    parser.add_argument("--namespace", default="",
                        help="play every topic under this namespace (e.g. /tractor1)")
    parser.add_argument("--progress", action=argparse.BooleanOptionalAction, default=None,
                        help="progress bar on stderr (default: when stderr is a terminal)")
    return parser


def main(argv=None) -> int:
    """Run the player command with ``argv`` (default: the command line); return the exit code."""
    args = build_parser().parse_args(argv)
    logging.basicConfig(level=logging.INFO, format="%(levelname)s: %(message)s")
    try:
        options = PlayOptions(
            rate=args.rate, start_offset_s=args.start_offset, topics=args.topics,
            loops=args.loop, fast=args.fast, wait_for_subscribers=args.wait_for_subscribers,
            wait_topics=args.wait_topics, wait_timeout_s=args.wait_timeout,
            clock=not args.no_clock, clock_hz=args.clock_hz, max_gap_s=args.max_gap,
            progress=args.progress, namespace=args.namespace)
    except ValueError as err:
        print(f"error: {err}", file=sys.stderr)
        return 2
    if args.fast and not any(os.environ.get(name) for name in PROFILE_VARIABLES):
        os.environ["FASTRTPS_DEFAULT_PROFILES_FILE"] = str(FAST_ACKS)   # see the file
    context = Context()  # its own context: main() also runs inside a process that uses rclpy
    rclpy.init(args=security_args(TOOLS_ENCLAVE), context=context)
    node = Node("soilcomp_player", context=context)
    player = None
    try:
        player = Player(node, args.bag, options)
        player.play()
        code = EXIT_OK
    except BagError as err:
        LOG.error("%s", err)
        code = err.exit_code
    except KeyboardInterrupt:
        code = EXIT_INTERRUPTED
    finally:
        if player is not None:
            _print_summary(player.result)
            player.close()
        node.destroy_node()
        rclpy.try_shutdown(context=context)
    return code


def _print_summary(result: PlayResult) -> None:
    for topic, count in sorted(result.counts.items()):
        print(f"{topic}\t{count}")
    rate = result.total / result.wall_s if result.wall_s else 0.0
    print(f"total\t{result.total}\t{result.wall_s:.3f} s\t{rate:.0f} msg/s", flush=True)


if __name__ == "__main__":
    sys.exit(main())
