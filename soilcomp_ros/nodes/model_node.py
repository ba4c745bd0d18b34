"""The base of the estimation nodes: parameters, QoS, the physics model, diagnostics, clock."""
from __future__ import annotations

from rclpy.clock import JumpThreshold
from rclpy.duration import Duration
from rclpy.node import Node

from soilcomp_ros.nodes.common import Diagnostics, DynamicParams, declare, qos_profiles
from soilcomp_ros.pipeline.health import OK, WARN, Status
from soilcomp_ros.pipeline.params import NODE_PARAMS, build_model

CLOCK_RESET = Duration(seconds=-1)
"""A jump of the node's clock back by more than this is a reset (a bag replayed again)."""


class ModelNode(Node):
    """A node of the estimation chain: its declared parameters, QoS, model and diagnostics.

    Subclasses set ``PARAMS`` and ``TOPICS`` and may override :meth:`reset` (the clock went
    back: forget every sample) and :meth:`reconfigure` (dynamic parameters changed).

    Parameters
    ----------
    name : str
        Node name, and the key of its parameters in the table.

    Attributes
    ----------
    params : dict
        The parameter values by name (dynamic ones updated as they are set).
    sensor_qos, graph_qos, graph_sub_qos
        QoS of the sensor subscriptions, and of the publishers and subscriptions of the
        graph's own topics (:func:`~soilcomp_ros.nodes.common.qos_profiles`).
    model : CompactionModel
        The physics core the parameters describe.
    diagnostics : Diagnostics
        The node's /diagnostics, hardware id the vehicle's name.
    """

    def __init__(self, name: str, **kwargs) -> None:
        super().__init__(name, **kwargs)
        params = NODE_PARAMS[name]
        self.params = declare(self, params)
        self.sensor_qos, self.graph_qos, self.graph_sub_qos = qos_profiles(
            self.params["lossless"])
        self.model = build_model(self.params)
        self.frame_id = self.params["frame_id"]
        self.diagnostics = Diagnostics(self, self.model.vehicle.name)
        DynamicParams(self, [p for p in params if p.dynamic], self.params, self.reconfigure)
        self.clock_resets = 0
        self._last_reset = ""
        self._jump_handle = self.get_clock().create_jump_callback(      # kept: it unregisters
            JumpThreshold(min_forward=None, min_backward=CLOCK_RESET, on_clock_change=True),
            post_callback=self._clock_jumped)
        self.diagnostics.add("clock", self._clock_status)
        self.diagnostics.add("model", self._model_status)

    def sample_time(self) -> float | None:
        """Return the node clock (sim time under use_sim_time) in s; None before it runs."""
        now = self.get_clock().now().nanoseconds
        return now * 1e-9 if now else None

    def _clock_jumped(self, jump) -> None:
        self.clock_resets += 1
        self._last_reset = (f"clock went back by {-jump.delta.nanoseconds * 1e-9:.3f} s: "
                            "every sample before it forgotten")
        self.get_logger().warning(self._last_reset)
        self.reset()

    def _clock_status(self) -> Status:
        values = {"resets": self.clock_resets}
        if self._last_reset:
            message, self._last_reset = self._last_reset, ""
            return Status(WARN, message, values)
        return Status(OK, "clock running forward", values)

    def _model_status(self) -> Status:
        """Return the vehicle and soil the node computes for (a recording names them so)."""
        vehicle, soil = self.model.vehicle.name, self.model.soil.name
        return Status(OK, f"{vehicle} on {soil}", {"vehicle": vehicle, "soil": soil})

    def reset(self) -> None:
        """Forget every sample (the clock was reset)."""

    def reconfigure(self, values: dict) -> None:
        """Take new values of the dynamic parameters; raise ValueError to refuse them."""
