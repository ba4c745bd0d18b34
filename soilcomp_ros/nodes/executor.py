"""The executor every soilcomp_ros process spins, and the sweep that keeps it from losing messages.

rclpy's EventsExecutor dispatches each message from C++ as rmw reports it: several times less
overhead per message than the wait set the SingleThreadedExecutor rebuilds for each. It takes
as many messages as rmw counts, though, and in rare runs of the graph a message stayed in a
subscription's queue (a CompactionRisk missing at the end of a test, the comparator alive and
silent). So whenever the executor has had nothing to do for one spin timeout, :func:`spin_once`
takes what the queues still hold (:func:`take_left_behind`): a message whose event went missing
is handled one idle period late instead of never.
"""
import gc
import time

from rclpy.executors import SingleThreadedExecutor
from rclpy.subscription import Subscription

SPIN_TIMEOUT_S = 0.2
"""Longest wait of one spin (s): the caller looks at its stop flag at least this often."""


def make_executor(node=None):
    """Return rclpy's EventsExecutor, or a SingleThreadedExecutor where it cannot serve.

    The events executor takes no guard conditions: a node with any (a sensor bridge's reader
    hand-over), and an rclpy without it, get the SingleThreadedExecutor.
    """
    if node is None or not list(node.guards):
        try:
            from rclpy.experimental import EventsExecutor

            return EventsExecutor()
        except (ImportError, AttributeError):
            pass
    return SingleThreadedExecutor()


def take_left_behind(node) -> int:
    """Run the callback of every message still queued on ``node``'s subscriptions.

    Returns
    -------
    int
        The number of messages taken.
    """
    taken = 0
    for sub in node.subscriptions:
        with sub.handle:
            while (msg_info := sub.handle.take_message(sub.msg_type, sub.raw)) is not None:
                if sub._callback_type is Subscription.CallbackType.MessageOnly:
                    sub.callback(msg_info[0])
                else:
                    sub.callback(*msg_info)
                taken += 1
    return taken


def spin_once(executor, node, timeout_s: float = SPIN_TIMEOUT_S) -> int:
    """Spin ``executor`` once; after an idle wait of ``timeout_s``, sweep ``node``'s queues.

    Returns
    -------
    int
        The number of messages the sweep took (0 for the wait-set executor, which loses none).
    """
    start = time.monotonic()
    executor.spin_once(timeout_sec=timeout_s)
    if isinstance(executor, SingleThreadedExecutor) or time.monotonic() - start < timeout_s:
        return 0
    return take_left_behind(node)


def freeze_startup_heap() -> None:
    """Collect once, then leave every object alive now out of Python's cyclic GC.

    A node's start-up leaves a large heap (rclpy, numpy, the model and its kernels) that lives
    as long as the process; every full collection walked it again, a tenth of the
    comparator's CPU in a fast replay. Objects made later are collected as usual.
    """
    gc.collect()
    gc.freeze()
