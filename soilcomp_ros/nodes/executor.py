"""The executor every soilcomp_ros process spins, and the sweep that keeps it from losing messages.

rclpy's EventsExecutor dispatches each message from C++ as rmw reports it: several times less
overhead per message than the wait set the SingleThreadedExecutor rebuilds for each. It takes
as many messages as rmw counts, though: should a message event go missing, the message would
stay in its subscription's queue. So whenever the executor has run no subscription callback for
one spin timeout, :func:`spin_once` takes what the queues still hold
(:func:`take_left_behind`): such a message is handled one idle period late instead of never.
"""
import gc
import inspect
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

    Idle means that no subscription callback of ``node`` ran in the spin: a callback that
    outlasts the timeout (a loaded machine) leaves the events queued behind it to the executor,
    in their order of arrival.

    Returns
    -------
    int
        The number of messages the sweep took (0 for the wait-set executor, which loses none).
    """
    counter = _CallbackCounter.of(node)
    before = counter.calls
    start = time.monotonic()
    executor.spin_once(timeout_sec=timeout_s)
    if isinstance(executor, SingleThreadedExecutor) or counter.calls != before or \
            time.monotonic() - start < timeout_s:
        return 0
    if counter.watch(node):                  # subscriptions made since: not counted so far
        return 0
    return take_left_behind(node)


class _CallbackCounter:
    """Subscription callbacks run on a node: every callback is wrapped to count itself."""

    def __init__(self) -> None:
        self.calls = 0

    @classmethod
    def of(cls, node) -> "_CallbackCounter":
        """Return the node's counter, made (and its callbacks wrapped) on the first call."""
        counter = getattr(node, "_soilcomp_callback_counter", None)
        if counter is None:
            counter = node._soilcomp_callback_counter = cls()
            counter.watch(node)
        return counter

    def watch(self, node) -> bool:
        """Wrap the callbacks of subscriptions not wrapped yet; return whether there were any."""
        new = [sub for sub in node.subscriptions if getattr(sub.callback, "counter", None)
               is not self]
        for sub in new:
            sub.callback = self.wrap(sub.callback)
        return bool(new)

    def wrap(self, callback):
        def counted(*args):
            self.calls += 1
            return callback(*args)
        counted.counter = self
        # rclpy picks message-only or message-and-info callbacks from the signature
        counted.__signature__ = inspect.signature(callback)
        return counted


def freeze_startup_heap() -> None:
    """Collect once, then leave every object alive now out of Python's cyclic GC.

    A node's start-up leaves a large heap (rclpy, numpy, the model and its kernels) that lives
    as long as the process; every full collection walked it again, a tenth of the
    comparator's CPU in a fast replay. Objects made later are collected as usual.
    """
    gc.collect()
    gc.freeze()
