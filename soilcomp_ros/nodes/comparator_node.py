"""comparator_node: predicted stress against soil strength and against the buried gauges.

Every StressProfiles message is classified against the soil's precompression-stress profile
(Terranimo's 0.5 / 1.1 x Pc, or Horn and Fleige) and published as CompactionRisk. Every
earth-pressure reading is compared with the stress the physics core predicts at that gauge:
the running gear's latest contact patch, placed by integrating the ground speed from the start
of the run, summed by Frohlich (seed 000 eq. 14) at the gauge's depth and lateral offset. The
running correlation r and bias per gauge (seed 000 Tables 2-4) go to /diagnostics.
"""
import math
import sys
from functools import partial

import numpy as np
from builtin_interfaces.msg import Time
from geometry_msgs.msg import TwistStamped
from rclpy.clock import Clock, ClockType
from std_msgs.msg import Header

from soilcomp_ros.graph import resolve_config
from soilcomp_ros.msg import CompactionRisk, ContactPatches, EarthPressure, StressProfiles
from soilcomp_ros.nodes import convert, graph_wire, wire
from soilcomp_ros.nodes.common import (
    ERROR,
    LOSSLESS,
    OK,
    WARN,
    ModelNode,
    Param,
    node_main,
)
from soilcomp_ros.physics.agreement import RunningAgreement
from soilcomp_ros.physics.gauge import load_gauge_layout
from soilcomp_ros.physics.model import Profiles
from soilcomp_ros.pipeline.gauges import PENDING_LIMIT, GaugePredictor
from soilcomp_ros.pipeline.params import MODEL_PARAMS

PARAMS = (*MODEL_PARAMS, LOSSLESS,
          Param("gauge_layout", "fields/seed000_gauges.yaml",
                "field set-up of the buried gauges (relative to config/); empty: no gauges"),
          Param("agreement_window", 2.0,
                "compare gauges only while the running gear is this close along the track", "m",
                (0.1, 100.0)))

PATCHES_WAITING = 20
"""Serialized ContactPatches the comparator keeps before it places them anyway."""
PATCHES_WAIT_S = 0.25
"""Longest wait of serialized ContactPatches (s, steady clock) for a risk or a gauge sample."""

TOPICS = ("in  /soilcomp/stress_profiles soilcomp_ros/StressProfiles",
          "in  /soilcomp/contact_patches soilcomp_ros/ContactPatches",
          "in  /vehicle/ground_speed geometry_msgs/TwistStamped",
          "in  /soil/earth_pressure soilcomp_ros/EarthPressure",
          "out /soilcomp/risk soilcomp_ros/CompactionRisk",
          "out /soilcomp/gauge_prediction soilcomp_ros/EarthPressure (predicted, per reading)",
          "out /diagnostics diagnostic_msgs/DiagnosticArray (risk, gauge r and bias)")


class ComparatorNode(ModelNode):
    """Compaction risk from predicted stress, and agreement of predictions with the gauges."""

    def __init__(self):
        super().__init__("comparator", PARAMS)
        p, sensor_qos, graph_qos = self.params, self.sensor_qos, self.graph_qos
        if self.model.strength is None:
            raise ValueError(f"parameter soil_config: soil {self.model.soil.name!r} has no "
                             "precompression-stress profile to compare with")
        self.classes = p["risk_classes"]
        self.publisher = self.create_publisher(CompactionRisk, "/soilcomp/risk", graph_qos)
        self.create_subscription(StressProfiles, "/soilcomp/stress_profiles", self.on_profiles,
                                 graph_qos, raw=True)
        self.published = 0
        self.waiting_patches = []    # serialized ContactPatches not yet given to the predictor
        # there with or without gauges: the node's topics do not depend on its configuration
        self.prediction_pub = self.create_publisher(EarthPressure, "/soilcomp/gauge_prediction",
                                                    graph_qos)
        self.layout = load_gauge_layout(resolve_config(p["gauge_layout"])) \
            if p["gauge_layout"] else None
        if self.layout is None:
            return
        self.predictor = GaugePredictor(self.model, self.layout, p["agreement_window"])
        self.agreement = {gauge_id: RunningAgreement() for gauge_id in self.predictor.sites}
        # r, bias and count per gauge, read when /diagnostics is published, not per reading
        self.agreement_values = {f"{gauge_id}.{key}": partial(getattr, a, name)
                                 for gauge_id, a in self.agreement.items()
                                 for key, name in (("r", "r"), ("bias_pa", "bias"), ("n", "n"))}
        self.headers = {}            # (sec, nanosec, frame_id) of each waiting reading
        self.reported_dropped = 0
        self.create_subscription(ContactPatches, "/soilcomp/contact_patches", self.on_patches,
                                 graph_qos, raw=True)
        self.create_timer(PATCHES_WAIT_S, self._take_patches,
                          clock=Clock(clock_type=ClockType.STEADY_TIME))
        self.create_subscription(TwistStamped, "/vehicle/ground_speed", self.on_speed, sensor_qos,
                                 raw=True)
        self.create_subscription(EarthPressure, "/soil/earth_pressure", self.on_gauge, sensor_qos,
                                 raw=True)

    def on_profiles(self, data: bytes) -> None:
        """Classify the profiles (serialized StressProfiles) and publish CompactionRisk."""
        try:
            msg = graph_wire.read_profiles(data)
            names = tuple(p.name for p in msg.items)
            if names != (*self.model.vehicle.gear_names, "vehicle"):
                raise ValueError(f"stress profiles for {names}, vehicle has "
                                 f"{self.model.vehicle.gear_names} and 'vehicle'")
            profiles = [convert.profile_from_msg(p) for p in msg.items]
            for profile in profiles:             # also above risk_min_depth: no verdict on
                _check_stress(profile)           # a corrupt profile
            risk = self.model.risk(Profiles(profiles[:-1], [], profiles[-1]))
        except ValueError as err:
            self.diagnostics.set("risk", ERROR, f"no verdict for this sample: {err}")
            return
        self.publisher.publish(graph_wire.risk_cdr(msg.stamp, risk.overall, risk.per_gear,
                                                   self.model.strength, self.classes,
                                                   msg.degraded_reason))
        self.published += 1
        level = WARN if msg.degraded or risk.overall.level else OK
        self.diagnostics.set("risk", level, risk.overall.reason
                             + (f" (degraded: {msg.degraded_reason})" if msg.degraded else ""),
                             published=self.published, risk_level=int(risk.overall.level))
        self._take_patches()

    def on_patches(self, data: bytes) -> None:
        """Keep serialized ContactPatches for the gauge predictor, handled after the risk.

        The stress node computes from the same message meanwhile: decoding it here and placing
        its patches now would take CPU from that, on the path to the CompactionRisk. The
        patches go to the predictor after the next risk is published, before the next speed
        or gauge sample (so the predictor sees every input in arrival order), and at the
        latest after ``PATCHES_WAIT_S`` or once ``PATCHES_WAITING`` wait.
        """
        self.waiting_patches.append(data)
        if len(self.waiting_patches) > PATCHES_WAITING:
            self._take_patches()

    def _take_patches(self) -> None:
        """Hand the waiting patches to the gauge predictor; compare the readings they complete."""
        if not self.waiting_patches:             # the usual case, at every gauge reading
            return
        waiting, self.waiting_patches = self.waiting_patches, []
        for data in waiting:
            try:
                msg = graph_wire.read_patches(data)
                patches = convert.patches_from_msg(msg.items, self.model.vehicle)
            except ValueError as err:
                self.diagnostics.set("gauges", ERROR, f"contact patches unusable: {err}")
                continue
            self._compare(self.predictor.set_patches, patches, msg.stamp_s)

    def on_speed(self, data: bytes) -> None:
        """Integrate the ground speed (serialized TwistStamped); compare what it completes."""
        self._take_patches()
        try:
            sec, nanosec, _, speed = wire.stamped(data, wire.TWIST_LINEAR_X)
        except ValueError as err:
            self.diagnostics.set("gauges", WARN, f"ground speed dropped: {err}")
            return
        if math.isfinite(speed):
            self._compare(self.predictor.speed, sec + nanosec * 1e-9, abs(speed))

    def on_gauge(self, data: bytes) -> None:
        """Take one gauge reading (serialized EarthPressure), compared once speed catches up."""
        self._take_patches()
        try:
            sec, nanosec, frame_id, gauge_id, depth, lateral, stress = wire.stamped(
                data, wire.EARTH_PRESSURE)
        except ValueError as err:
            self.diagnostics.set("gauges", WARN, f"gauge reading dropped: {err}")
            return
        if gauge_id not in self.predictor.sites:
            self.diagnostics.set("gauges", WARN, f"gauge {gauge_id!r} is not in the layout "
                                 f"{self.layout.name!r}")
            return
        if not math.isfinite(stress):
            self.diagnostics.set("gauges", WARN, f"gauge {gauge_id}: stress {stress}")
            return
        stamp_s = sec + nanosec * 1e-9
        self.headers[(gauge_id, stamp_s)] = (sec, nanosec, frame_id)
        self._compare(self.predictor.reading, gauge_id, stamp_s, depth, lateral, stress)

    def _compare(self, take, *sample) -> None:
        """Hand a sample to the predictor; publish and score the comparisons it completes."""
        try:
            comparisons = take(*sample)
        except ValueError as err:
            self.diagnostics.set("gauges", ERROR, f"no prediction at the gauges: {err}")
            return
        for c in comparisons:
            stamp = self.headers.pop((c.gauge_id, c.stamp_s), None)
            if stamp is None:                    # the same reading again (a resent sample)
                continue
            if math.isnan(c.predicted_pa):
                continue
            sec, nanosec, frame_id = stamp
            self.prediction_pub.publish(EarthPressure(
                header=Header(stamp=Time(sec=sec, nanosec=nanosec), frame_id=frame_id),
                gauge_id=c.gauge_id, depth=c.depth_m, lateral_offset=c.lateral_m,
                stress=c.predicted_pa, frequency=math.nan, temperature=math.nan))
            self.agreement[c.gauge_id].add(c.predicted_pa, c.measured_pa)
        dropped = self.predictor.dropped
        while len(self.headers) > PENDING_LIMIT:         # those of the dropped readings
            del self.headers[next(iter(self.headers))]
        if comparisons or dropped > self.reported_dropped:
            self.reported_dropped = dropped
            self.diagnostics.set("gauges", WARN if dropped else OK,
                                 f"{len(self.agreement)} gauges compared" + (
                                     f"; {dropped} readings dropped after waiting too long for "
                                     "ground speed and contact patches" if dropped else ""),
                                 dropped=dropped, **self.agreement_values)


def _check_stress(profile) -> None:
    """Raise ValueError naming the first cell with a non-finite or negative vertical stress."""
    vertical, mean = profile.vertical_pa, profile.mean_normal_pa
    if vertical.min() >= 0.0 and math.isfinite(vertical.sum() + mean.sum()):
        return                                   # the usual profile: two passes over it
    bad = ~np.isfinite(vertical) | (vertical < 0) | ~np.isfinite(mean)
    if bad.any():
        row, column = np.argwhere(bad)[0]
        raise ValueError(f"stress profile {profile.name!r}: vertical / mean normal stress "
                         f"{profile.vertical_pa[row, column]} / "
                         f"{profile.mean_normal_pa[row, column]} Pa at depth "
                         f"{profile.depths_m[row]:.3f} m, lateral {profile.lateral_m[column]:.3f} "
                         "m (finite, vertical >= 0 expected)")


def main(argv=None) -> int:
    """Run the comparator node (``--help`` lists topics and parameters)."""
    return node_main(ComparatorNode, __doc__.splitlines()[0], PARAMS, TOPICS, argv)


if __name__ == "__main__":
    sys.exit(main())
