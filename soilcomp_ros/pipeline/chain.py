"""The estimation chain without ROS: sensor samples in; loads, patches, profiles, risk out.

Three stages, one per node of the graph, and the gauge comparison:

- :class:`LoadEstimator` (dynamics_node): IMU, ground speed, hitch force and tire pressures
  -> an :class:`Estimate` per IMU sample due (loads, seed 000 eq. 5-8, 16-17; contact patches);
- :class:`StressEstimator` (stress_node): an Estimate -> a :class:`StressEstimate` (the
  Frohlich profiles under every gear and the vehicle, seed 000 eq. 14, 21);
- :class:`RiskJudge` (comparator_node): a StressEstimate -> a :class:`Verdict` against the
  precompression stress;
- :class:`GaugeComparator` (comparator_node): gauge scans, ground speed and contact patches ->
  predicted stress at the buried gauges, and their agreement (seed 000 Tables 2-4).

Every IMU sample that is due (one per ``publish_rate`` period of sample time) leads to one
Estimate, one StressEstimate and one Verdict, also when it cannot be assessed: its input was
rejected or the model failed, and the ``not_assessed_reason`` says why all the way down, so
that no sample passes without a verdict. The nodes call these stages with the messages they
receive (the stages read message attributes, so rclpy and rosbags messages serve alike);
:class:`OfflineChain` wires the same stages directly for the offline analysis.
"""
from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field

from soilcomp_ros.physics.agreement import RunningAgreement
from soilcomp_ros.physics.contact import ContactPatch
from soilcomp_ros.physics.loads import GearLoads
from soilcomp_ros.physics.risk import Classifier, RiskAssessment
from soilcomp_ros.physics.stress import StressProfile
from soilcomp_ros.pipeline.gauges import PENDING_LIMIT, GaugeComparison, GaugePredictor
from soilcomp_ros.pipeline.health import STALE, WARN, InputHealth, Status
from soilcomp_ros.pipeline.readings import InputLimits, RateLimiter, ReadingsAssembler, Rejected


def stamp_seconds(header) -> float:
    """Return a std_msgs/Header's stamp as seconds (float)."""
    return header.stamp.sec + header.stamp.nanosec * 1e-9


@dataclass(frozen=True, eq=False)
class Estimate:
    """The dynamics stage's result for one IMU sample due: loads and contact patches.

    ``loads`` and ``patches`` (gear order) are None when the sample was not assessed.
    """

    stamp_s: float
    loads: GearLoads | None = None
    patches: list[ContactPatch] | None = None
    inflation_pa: Mapping[str, float] = field(default_factory=dict)
    degraded_reason: str = ""
    not_assessed_reason: str = ""


@dataclass(frozen=True, eq=False)
class StressEstimate:
    """Stress profiles of one Estimate: one per gear (gear order), then the vehicle's.

    ``profiles`` is empty when the sample was not assessed.
    """

    stamp_s: float
    profiles: list[StressProfile] = field(default_factory=list)
    degraded_reason: str = ""
    not_assessed_reason: str = ""


@dataclass(frozen=True, eq=False)
class Verdict:
    """Compaction risk of one StressEstimate: overall (the vehicle profile) and per gear.

    ``overall`` is None, and ``per_gear`` empty, when the sample was not assessed.
    """

    stamp_s: float
    overall: RiskAssessment | None = None
    per_gear: dict[str, RiskAssessment] = field(default_factory=dict)
    degraded_reason: str = ""
    not_assessed_reason: str = ""


class LoadEstimator:
    """Loads and contact patches of every gear from the vehicle's sensor messages.

    Parameters
    ----------
    model : CompactionModel
        The vehicle on its soil.
    limits : InputLimits
        Plausible ranges, timeouts and expected rates of the inputs.
    publish_rate_hz : float
        Largest rate of Estimates in sample time (0: every IMU sample).
    """

    def __init__(self, model, limits: InputLimits, publish_rate_hz: float) -> None:
        self.model = model
        self.inputs = ReadingsAssembler(model.vehicle, limits)
        self.rate = RateLimiter(publish_rate_hz)
        self.misnamed_tires = InputHealth("tire_pressure", rejection_level=WARN)
        """Tire-pressure samples of tires the vehicle does not have (another vehicle's)."""

    def imu(self, msg) -> Estimate | None:
        """Take an Imu message; return the Estimate when the sample is due, else None."""
        stamp = stamp_seconds(msg.header)
        a, w = msg.linear_acceleration, msg.angular_velocity
        result = self.inputs.imu(stamp, a.x, a.y, a.z, self.rate, msg.header.frame_id,
                                 (w.x, w.y, w.z))
        if result is None:
            return None
        if isinstance(result, Rejected):
            return Estimate(stamp, not_assessed_reason=f"sample rejected: {result.reason}")
        readings, degraded = result
        try:
            loads, patches = self.model.loads_and_patches(readings)
        except ValueError as err:
            return Estimate(stamp, degraded_reason=degraded,
                            not_assessed_reason=f"no estimate: {err}")
        return Estimate(stamp, loads, patches, readings.inflation_pa, degraded)

    def speed(self, msg) -> Rejected | None:
        """Take a TwistStamped (twist.linear.x: forward ground speed, m/s)."""
        return self.inputs.speed(stamp_seconds(msg.header), msg.twist.linear.x)

    def hitch(self, msg) -> Rejected | None:
        """Take a WrenchStamped: the implement's force on the tractor (N)."""
        force = msg.wrench.force
        return self.inputs.hitch(stamp_seconds(msg.header), force.x, force.z,
                                 msg.header.frame_id)

    def tire_pressure(self, msg) -> Rejected | None:
        """Take a FluidPressure: absolute pressure (Pa) of the tire in the wheel frame frame_id."""
        rejected = self.inputs.tire_pressure(stamp_seconds(msg.header), msg.header.frame_id,
                                             msg.fluid_pressure)
        if rejected is not None and rejected.input == "tire_pressure":
            self.misnamed_tires.reject(rejected.reason)
        return rejected

    @property
    def health(self) -> dict[str, InputHealth]:
        """Health of every input by name."""
        return self.inputs.health

    def reset(self) -> None:
        """Forget every sample and start the rate afresh (the clock was reset)."""
        self.inputs.reset()
        self.rate.reset()


class StressEstimator:
    """Stress profiles of an Estimate's contact patches (seed 000 eq. 14, 21)."""

    def __init__(self, model) -> None:
        self.model = model

    def __call__(self, estimate: Estimate) -> StressEstimate:
        """Return the profiles of ``estimate`` (not assessed when it was not, or on error)."""
        if estimate.not_assessed_reason:
            return StressEstimate(estimate.stamp_s, [], estimate.degraded_reason,
                                  estimate.not_assessed_reason)
        try:
            profiles = self.model.profiles(estimate.patches)
        except ValueError as err:
            return StressEstimate(estimate.stamp_s, [], estimate.degraded_reason,
                                  f"no stress profiles: {err}")
        return StressEstimate(estimate.stamp_s, [*profiles.per_gear, profiles.vehicle],
                              estimate.degraded_reason)


class RiskJudge:
    """Compaction risk of stress profiles against the soil's precompression stress.

    Parameters
    ----------
    model : CompactionModel
        Gives the vehicle, the depth grid and the strength profile (which it must have).
    classes : str or RiskClasses
        Risk classes of stress / Pc.
    min_depth_m : float
        Risk is judged at this depth and below, m.
    """

    def __init__(self, model, classes, min_depth_m: float) -> None:
        if model.strength is None:
            raise ValueError(f"soil {model.soil.name!r} has no precompression-stress profile "
                             "to compare with")
        self.model = model
        self.names = (*model.vehicle.gear_names, "vehicle")
        self.strength = model.strength
        """The Pc profile judged against: the soil description's, or a live one (moisture)."""
        self.configure(classes, min_depth_m)

    def configure(self, classes, min_depth_m: float) -> None:
        """Set the risk classes and the shallowest depth judged (m).

        Raises
        ------
        ValueError
            On unknown classes, or a depth below the deepest of the profiles.
        """
        depths = self.model.depths_m
        rows = depths >= min_depth_m
        if not (math.isfinite(min_depth_m) and rows.any()):
            raise ValueError(f"risk_min_depth {min_depth_m!r} m is below the deepest profile "
                             f"depth ({depths.max():g} m)")
        self._classify = Classifier(depths[rows], self.strength, classes)
        self._rows = rows
        self.classes = self._classify.classes

    def use_strength(self, strength) -> None:
        """Judge against another Pc profile from now on (a soil-moisture reading's)."""
        if strength is not self.strength:
            self.strength = strength
            self._classify = Classifier(self._classify.depths_m, strength, self.classes)

    def __call__(self, stress: StressEstimate) -> Verdict:
        """Return the verdict on ``stress`` (not assessed when it was not, or on error)."""
        if stress.not_assessed_reason:
            return Verdict(stress.stamp_s, None, {}, stress.degraded_reason,
                           stress.not_assessed_reason)
        try:
            names = tuple(p.name for p in stress.profiles)
            if names != self.names:
                raise ValueError(f"stress profiles for {names}, expected {self.names}")
            assessments = [self._classify(p.vertical_pa[self._rows]) for p in stress.profiles]
        except ValueError as err:
            return Verdict(stress.stamp_s, None, {}, stress.degraded_reason,
                           f"no verdict: {err}")
        per_gear = dict(zip(self.names[:-1], assessments[:-1], strict=True))
        return Verdict(stress.stamp_s, assessments[-1], per_gear, stress.degraded_reason)


@dataclass(frozen=True)
class PredictionScan:
    """Predicted stress at the gauges of one scan (those a gear was passing), Pa.

    ``stamp`` is the scan message's own header stamp (exact, for the prediction's header).
    """

    stamp_s: float
    comparisons: tuple[GaugeComparison, ...]
    stamp: object = None


class GaugeComparator:
    """Predicted stress at the buried gauges against their readings.

    Parameters
    ----------
    model : CompactionModel
        The vehicle and concentration factor (as the stress stage).
    layout : GaugeLayout
        The field set-up of the gauges.
    window_m : float
        A gear contributes while it is this close to a gauge along the track, m.
    rate_hz : float
        Expected scan rate of the collector, Hz (0: unchecked).
    """

    def __init__(self, model, layout, window_m: float, rate_hz: float = 0.0) -> None:
        self.layout = layout
        self.predictor = GaugePredictor(model, layout, window_m)
        self.agreement = {gauge_id: RunningAgreement() for gauge_id in self.predictor.sites}
        self.health = {gauge_id: InputHealth(gauge_id, rate_hz) for gauge_id in self.agreement}
        self.unknown = InputHealth("earth_pressure", rejection_level=WARN)
        """Readings of gauges the layout does not have, and unusable readings."""
        self._stamps = {}                  # stamp_s -> header stamp of scans not yet complete

    def scan(self, msg) -> list[PredictionScan]:
        """Take an EarthPressureScan; return the prediction scans now complete."""
        stamp = stamp_seconds(msg.header)
        comparisons = []
        for i, gauge_id in enumerate(msg.gauge_ids):
            health = self.health.get(gauge_id)
            stress = float(msg.stress[i])
            if health is None:
                self.unknown.reject(f"gauge {gauge_id!r} is not in the layout "
                                    f"{self.layout.name!r}")
                continue
            if not (math.isfinite(stress) and math.isfinite(stamp)):
                health.reject(f"{gauge_id}: stress {stress} at stamp {stamp}")
                continue
            health.accepted(stamp)
            self._stamps[stamp] = msg.header.stamp
            comparisons += self.predictor.reading(gauge_id, stamp, float(msg.depths[i]),
                                                  float(msg.lateral_offsets[i]), stress)
        return self._completed(comparisons)

    def speed(self, msg) -> list[PredictionScan]:
        """Take a TwistStamped (ground speed, m/s) for the odometer."""
        speed = msg.twist.linear.x
        if not math.isfinite(speed):
            return []
        return self._completed(self.predictor.speed(stamp_seconds(msg.header), abs(speed)))

    def patches(self, estimate: Estimate) -> list[PredictionScan]:
        """Take an Estimate's contact patches (nothing for one not assessed)."""
        if estimate.patches is None:
            return []
        return self._completed(self.predictor.set_patches(estimate.patches, estimate.stamp_s))

    def _completed(self, comparisons) -> list[PredictionScan]:
        """Score the comparisons with a prediction and group them by scan (stamp order)."""
        scans: dict[float, list] = {}
        for c in comparisons:
            scans.setdefault(c.stamp_s, [])
            if not math.isnan(c.predicted_pa):
                self.agreement[c.gauge_id].add(c.predicted_pa, c.measured_pa)
                scans[c.stamp_s].append(c)
        done = []
        for stamp_s, cs in sorted(scans.items()):
            stamp = self._stamps.pop(stamp_s, None)
            if cs:
                done.append(PredictionScan(stamp_s, tuple(cs), stamp))
        if len(self._stamps) > PENDING_LIMIT:            # those of readings dropped unresolved
            for stamp_s in sorted(self._stamps)[:len(self._stamps) - PENDING_LIMIT]:
                del self._stamps[stamp_s]
        return done

    def status(self, gauge_id: str, now_s: float | None, timeout_s: float) -> Status:
        """Return a gauge's status (STALE when silent for ``timeout_s``, s) and agreement."""
        status = self.health[gauge_id].status(now_s, timeout_s)
        a = self.agreement[gauge_id]
        message = status.message if status.level != STALE else \
            f"{status.message}: left out of the agreement"
        return Status(status.level, message, {**status.values, "n": a.n, "r": a.r,
                                               "bias_pa": a.bias})

    def reset(self) -> None:
        """Start afresh (the clock was reset): a new run over the gauges."""
        self.predictor = GaugePredictor(self.predictor.model, self.layout,
                                        self.predictor.window_m)
        for health in self.health.values():
            health.reset()
        self._stamps.clear()


@dataclass
class ChainOutputs:
    """What the chain produced from one input message (any of them may be empty)."""

    estimate: Estimate | None = None
    stress: StressEstimate | None = None
    verdict: Verdict | None = None
    predictions: list[PredictionScan] = field(default_factory=list)


class OfflineChain:
    """The three nodes' stages wired directly: messages in, in log-time order; outputs out.

    Parameters
    ----------
    model : CompactionModel
        The vehicle on its soil.
    limits : InputLimits
        The dynamics node's input limits.
    publish_rate_hz : float
        The dynamics node's publish_rate.
    classes, min_depth_m
        The comparator's risk classes and risk_min_depth (None: no verdicts, the soil has no
        precompression stress).
    layout : GaugeLayout or None
        The comparator's gauge layout; None compares no gauges.
    window_m, gauge_rate_hz : float
        The comparator's agreement window (m) and expected scan rate (Hz).
    mapper : FieldMapper or None
        The map node's stage (``soilcomp_ros.pipeline.mapper``); None maps nothing.
    moisture : MoistureStrength or None
        The comparator's soil-moisture input (``soilcomp_ros.pipeline.moisture``): the Pc
        judged against; None judges against the soil description's.
    advisor : AdviceStage or None
        The advisor node's stage (``soilcomp_ros.pipeline.advisor``): it advises on the run's
        worst moment (``worst_advice``); None advises nothing.
    """

    def __init__(self, model, limits, publish_rate_hz, classes, min_depth_m, layout=None,
                 window_m: float = 2.0, gauge_rate_hz: float = 0.0, mapper=None,
                 moisture=None, advisor=None) -> None:
        self.loads = LoadEstimator(model, limits, publish_rate_hz)
        self.stress = StressEstimator(model)
        self.judge = None if model.strength is None else RiskJudge(model, classes, min_depth_m)
        self.gauges = None if layout is None else GaugeComparator(model, layout, window_m,
                                                                  gauge_rate_hz)
        self.mapper = mapper
        self.moisture = moisture
        self.advisor = advisor
        self._worst_ratio = -math.inf
        self._advise_worst = None          # AdviceStage.advise_later of the worst sample
        self._worst_advice = None

    def imu(self, msg) -> ChainOutputs:
        """Take an Imu message through the whole chain."""
        estimate = self.loads.imu(msg)
        if estimate is None:
            return ChainOutputs()
        stress = self.stress(estimate)
        verdict = None
        if self.judge is not None:
            if self.moisture is not None:
                self.judge.use_strength(self.moisture.strength(estimate.stamp_s))
            verdict = self.judge(stress)
        predictions = [] if self.gauges is None else self.gauges.patches(estimate)
        if self.mapper is not None:
            self.mapper.patches(estimate)
            self.mapper.stress(stress)
        if self.advisor is not None and verdict is not None and verdict.overall is not None \
                and verdict.overall.worst_ratio > self._worst_ratio:
            self._worst_ratio = verdict.overall.worst_ratio
            self._advise_worst, self._worst_advice = self.advisor.advise_later(estimate), None
        return ChainOutputs(estimate, stress, verdict, predictions)

    @property
    def worst_advice(self):
        """AdviceSample of the sample with the highest overall sigma_z / Pc so far (None: none).

        Advised when asked for, with the speed, hitch force and Pc of the sample's moment: a
        run's worst is beaten many times on the way, and each advice costs about ten verdicts.
        """
        if self._worst_advice is None and self._advise_worst is not None:
            self._worst_advice = self._advise_worst()
        return self._worst_advice

    def soil_moisture(self, msg) -> ChainOutputs:
        """Hand a SoilMoisture to the comparator's and the advisor's Pc."""
        if self.moisture is not None:
            self.moisture.reading(msg)
        if self.advisor is not None:
            self.advisor.soil_moisture(msg)
        return ChainOutputs()

    def fix(self, msg) -> ChainOutputs:
        """Hand a NavSatFix to the map."""
        if self.mapper is not None:
            self.mapper.fix(msg)
        return ChainOutputs()

    def heading(self, msg) -> ChainOutputs:
        """Hand a QuaternionStamped (heading of travel) to the map."""
        if self.mapper is not None:
            self.mapper.heading(msg)
        return ChainOutputs()

    def finish(self) -> None:
        """End of the input: map the samples still waiting for a position."""
        if self.mapper is not None:
            self.mapper.flush()

    def speed(self, msg) -> ChainOutputs:
        """Hand a TwistStamped to the dynamics stage, the advisor and the gauge odometer."""
        self.loads.speed(msg)
        if self.advisor is not None:
            self.advisor.speed(msg)
        return ChainOutputs(predictions=[] if self.gauges is None else self.gauges.speed(msg))

    def hitch(self, msg) -> ChainOutputs:
        """Hand a WrenchStamped to the dynamics stage and the advisor."""
        self.loads.hitch(msg)
        if self.advisor is not None:
            self.advisor.hitch(msg)
        return ChainOutputs()

    def tire_pressure(self, msg) -> ChainOutputs:
        """Hand a FluidPressure to the dynamics stage."""
        self.loads.tire_pressure(msg)
        return ChainOutputs()

    def scan(self, msg) -> ChainOutputs:
        """Hand an EarthPressureScan to the gauge comparison."""
        return ChainOutputs(predictions=[] if self.gauges is None else self.gauges.scan(msg))
