"""Bring managed (lifecycle) nodes up through their standard services: configure, then activate.

What ``soilcomp monitor --bridges`` does for the bridges (``ros2 launch`` does the same with
launch_ros lifecycle events): each node is asked over ``<node>/change_state``
(lifecycle_msgs/ChangeState) to configure and, once inactive, to activate, the way
``ros2 lifecycle set <node> configure`` would. A node that does not come up is reported with
the reason; the others are brought up all the same.
"""
from __future__ import annotations

import os

import rclpy
from lifecycle_msgs.msg import State, Transition
from lifecycle_msgs.srv import ChangeState, GetState
from rclpy.executors import SingleThreadedExecutor

from soilcomp_ros.graph import TOOLS_ENCLAVE, security_args

#: The transitions that lead from a state to active.
STEPS = {State.PRIMARY_STATE_UNCONFIGURED: ((Transition.TRANSITION_CONFIGURE, "configure"),
                                            (Transition.TRANSITION_ACTIVATE, "activate")),
         State.PRIMARY_STATE_INACTIVE: ((Transition.TRANSITION_ACTIVATE, "activate"),),
         State.PRIMARY_STATE_ACTIVE: ()}


def bring_up(names, namespace: str = "/", timeout_s: float = 30.0) -> dict[str, str]:
    """Configure, then activate, each lifecycle node of ``names`` in ``namespace``.

    A node already inactive is only activated, one already active left as it is. Runs in a
    ROS context of its own (the caller needs none).

    Parameters
    ----------
    names : iterable of str
        Node names.
    namespace : str
        Their namespace, e.g. ``/tractor1``.
    timeout_s : float
        Longest wait for a node's service to appear and for each of its answers, s.

    Returns
    -------
    dict of str to str
        Why each node that did not come up failed (empty when all are active).
    """
    context = rclpy.Context()
    rclpy.init(args=security_args(TOOLS_ENCLAVE), context=context)
    node = rclpy.create_node(f"soilcomp_bring_up_{os.getpid()}", context=context,
                             start_parameter_services=False)
    executor = SingleThreadedExecutor(context=context)
    executor.add_node(node)
    prefix = namespace.rstrip("/")
    failed = {}
    try:
        for name in names:
            clients = [node.create_client(kind, f"{prefix}/{name}/{service}")
                       for kind, service in ((GetState, "get_state"),
                                             (ChangeState, "change_state"))]
            problem = _step_through(executor, *clients, timeout_s)
            if problem:
                failed[name] = problem
            for client in clients:
                node.destroy_client(client)
    finally:
        executor.shutdown()
        node.destroy_node()
        rclpy.shutdown(context=context)
    return failed


def _call(executor, client, request, timeout_s: float):
    """Return the answer to ``request``, or None when none came within ``timeout_s``."""
    future = client.call_async(request)
    executor.spin_until_future_complete(future, timeout_sec=timeout_s)
    return future.result() if future.done() else None


def _step_through(executor, get_state, change_state, timeout_s: float) -> str:
    """Return why the node behind the clients did not come up ("" when it is active)."""
    for client in (get_state, change_state):
        if not client.wait_for_service(timeout_sec=timeout_s):
            return f"no {client.srv_name} service within {timeout_s:g} s (did the node start?)"
    answer = _call(executor, get_state, GetState.Request(), timeout_s)
    if answer is None:
        return f"no answer to get_state within {timeout_s:g} s"
    state = answer.current_state
    if state.id not in STEPS:
        return f"in state {state.label}, not one that leads to active"
    for transition, label in STEPS[state.id]:
        answer = _call(executor, change_state,
                       ChangeState.Request(transition=Transition(id=transition)), timeout_s)
        if answer is None:
            return f"no answer to {label} within {timeout_s:g} s"
        if not answer.success:
            return f"{label} failed (the node's log says why)"
    return ""
