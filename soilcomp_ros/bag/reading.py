"""Reading the project's topics out of a bag (no ROS): connections checked, messages decoded.

Topics are matched by their name relative to a namespace (``/tractor1/vehicle/imu`` is
``vehicle/imu`` under ``/tractor1``), so a recording of a namespaced graph reads like any other.
Messages are decoded by rosbags.
"""
from __future__ import annotations

import itertools
import sys

from soilcomp_ros.bag.common import (
    BagError,
    BagReadError,
    NothingToPlayError,
    UnknownTypesError,
)
from soilcomp_ros.bag.run import relative_topic

PROGRESS_MIN_MESSAGES = 5000
"""Bags with fewer messages than this get no progress bar."""


class MissingTopicError(NothingToPlayError):
    """A bag lacks the topics an analysis needs (names the bag and the topics)."""


class TopicTypeError(UnknownTypesError):
    """A topic has another message type than the analysis expects (names bag, topic, types)."""


def connections(reader, path, expected: dict, required=(), namespace: str = "/") -> dict:
    """Return the connections on the expected topics by relative name, types checked.

    Parameters
    ----------
    reader : AnyReader
        The open bag.
    path : path
        The bag, for messages.
    expected : dict
        Relative topic name -> message type.
    required : sequence of str
        Relative topics that must hold messages.
    namespace : str
        The namespace the topics are under.

    Raises
    ------
    NothingToPlayError
        The bag is empty; MissingTopicError when a required topic holds no message.
    TopicTypeError
        A topic has another type than expected.
    """
    if not reader.connections or not reader.message_count:
        raise NothingToPlayError(f"bag {path} is empty (no messages)")
    found = {}
    for conn in reader.connections:
        name = relative_topic(conn.topic, namespace)
        want = expected.get(name)
        if want is None:
            continue
        if conn.msgtype != want:
            raise TopicTypeError(f"bag {path}: topic {conn.topic} has type {conn.msgtype}, "
                                 f"expected {want}")
        found.setdefault(name, []).append(conn)
    present = {name for name, conns in found.items() if any(c.msgcount for c in conns)}
    missing = [t for t in required if t not in present]
    if missing:
        topics = sorted({c.topic for c in reader.connections})
        raise MissingTopicError(f"bag {path} has no messages on {', '.join(missing)} under "
                                f"namespace {namespace} (its topics: "
                                f"{', '.join(topics) or 'none'})")
    return found


def _progress(total: int, enabled: bool | None):
    """Return a tqdm bar on stderr (a no-op when disabled or short)."""
    if enabled is False or total < PROGRESS_MIN_MESSAGES:
        return _NoBar()
    from tqdm import tqdm

    return tqdm(total=total, file=sys.stderr, unit="msg", desc="analysis", leave=False,
                disable=None if enabled is None else not enabled, mininterval=0.5)


class _NoBar:
    def update(self, n=1):
        """Do nothing."""

    def close(self):
        """Do nothing."""


def messages(reader, found: dict, path, store, counts, progress: bool | None = None,
             start_ns: int | None = None, *, skipped):
    """Yield (relative topic, message) in log-time order, from log time ``start_ns`` on.

    ``counts`` (a Counter) counts the messages per relative topic; a message whose bytes do
    not decode as its topic's type is left out and counted in ``skipped`` (a Counter, by
    "<topic> (not decodable as <type>)").

    Raises
    ------
    BagReadError
        A record cannot be read (names the bag and the message).
    """
    conns = [c for cs in found.values() for c in cs]
    if not conns:                    # rosbags reads every connection when given none
        return
    names = {c.topic: name for name, cs in found.items() for c in cs}
    bar = _progress(sum(c.msgcount for c in conns), progress)
    raws, topic = iter(reader.messages(connections=conns, start=start_ns)), None
    try:
        for read in itertools.count(1):
            try:
                conn, _, raw = next(raws)
            except StopIteration:
                return
            except BagError:
                raise
            except Exception as err:  # rosbags raises many kinds on corrupt records
                after = f", after one of {topic}" if topic else ""
                start = f" (counted from log time {start_ns / 1e9:.3f} s)" \
                    if start_ns is not None else ""
                raise BagReadError(f"bag {path} is corrupt: cannot read message {read}"
                                   f"{start}{after}: "
                                   f"{' '.join(str(err).split())}") from err
            bar.update(1)
            topic = names[conn.topic]
            try:
                msg = store.deserialize_cdr(raw, conn.msgtype)
            except Exception:  # rosbags raises several kinds on bytes it cannot decode
                skipped[f"{topic} (not decodable as {conn.msgtype})"] += 1
                continue
            counts[topic] += 1
            yield topic, msg
    finally:
        bar.close()
