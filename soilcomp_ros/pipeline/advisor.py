"""The advisor's work without ROS: an operating point each sample in, advice when it is due.

:class:`AdviceStage` is what the advisor node runs and what the offline analysis can run beside
the chain (:meth:`AdviceStage.estimate` takes the dynamics stage's Estimate): it keeps the
ground speed (the tire tables' speed), the hitch force (the load its site carries) and the
soil moisture (the Pc advised on, ``pipeline.moisture``) of the samples it is given, and
advises (``physics.advice.Advisor``) on a sample when ``period_s`` of sample time has passed
since the last advice, or at once when its inputs changed: a gear's load by more than
``load_tolerance`` of its load (or of the mean gear load, if that is more), an inflation
pressure or a tire table's lowest pressure for its load and speed by more than
``inflation_tolerance_pa``, a gear lifting off or landing, the Pc profile.
A sample not assessed gives an advice not assessed, with the reason, on the same terms.
"""
from __future__ import annotations

import math
from collections.abc import Callable, Iterable
from dataclasses import dataclass
from functools import partial

import numpy as np

from soilcomp_ros.physics.advice import Advice, Advisor, OperatingPoint
from soilcomp_ros.physics.vehicle import Wheel
from soilcomp_ros.pipeline.advice_text import advice_lines
from soilcomp_ros.pipeline.moisture import MoistureLimits, MoistureStrength
from soilcomp_ros.pipeline.readings import InputLimits, ReadingsAssembler, Rejected


def _stamp(header) -> float:
    return header.stamp.sec + header.stamp.nanosec * 1e-9


@dataclass(frozen=True, eq=False)
class AdviceSample:
    """The advice on one sample, or why there is none.

    Attributes
    ----------
    stamp_s : float
        Stamp of the sample (s).
    advice : Advice or None
        None when the sample was not assessed.
    lines : tuple of str
        The advice in plain words (``advice_text.advice_lines``); the reason when none.
    degraded_reason, not_assessed_reason : str
        Why the inputs were degraded, and why there is no advice ("" when there is).
    """

    stamp_s: float
    advice: Advice | None
    lines: tuple[str, ...]
    degraded_reason: str = ""
    not_assessed_reason: str = ""


@dataclass(frozen=True, eq=False)
class _Inputs:
    """What the last advice was given: its changes call for a new one."""

    loads: np.ndarray
    inflation: np.ndarray
    lowest: np.ndarray
    strength: object
    assessed: bool


def point_from_estimate(estimate, speed_mps: float | None = None,
                        site_load_n: float | None = None) -> OperatingPoint | None:
    """Return the OperatingPoint of a chain Estimate (None when it was not assessed)."""
    if estimate.not_assessed_reason or estimate.loads is None:
        return None
    loads = estimate.loads
    inflation = {k: v for k, v in estimate.inflation_pa.items() if math.isfinite(v)}
    return OperatingPoint(loads.total_n, loads.lateral_shift_m, loads.longitudinal_shift_m,
                          inflation, speed_mps, estimate.patches, site_load_n)


def _advice_sample(advisor: Advisor, stamp_s: float, point: OperatingPoint, strength,
                   degraded_reason: str) -> AdviceSample:
    """Return the AdviceSample of ``advisor``'s advice at ``point`` against ``strength``."""
    try:
        advice = advisor.advise(point, strength)
    except ValueError as err:
        return AdviceSample(stamp_s, None, (f"No advice: {err}.",), degraded_reason,
                            f"no advice: {err}")
    return AdviceSample(stamp_s, advice, tuple(advice_lines(advice)), degraded_reason)


class AdviceStage:
    """Advice at most once per period of sample time, and whenever its inputs change.

    Parameters
    ----------
    model : CompactionModel
        The vehicle on its soil, as the estimation nodes build it.
    classes, min_depth_m
        Risk classes and the shallowest depth judged (m), as the comparator's.
    limits : InputLimits, optional
        Timeouts and plausible ranges of the ground speed and the hitch force.
    moisture : MoistureLimits, optional
        Plausible suctions and the timeout of a soil-moisture reading.
    period_s : float
        Sample time between two advices at most (s).
    load_tolerance : float
        Relative change of a gear load (of the mean gear load, for a light gear) that is a
        change of the inputs.
    inflation_tolerance_pa : float
        Change of an inflation or of a table's lowest pressure that is a change (Pa); and the
        accuracy of a measured inflation (``Advisor.pressure_tolerance_pa``).
    inflation_step_pa, load_site
        As ``Advisor``.
    min_gap_s : float
        Sample time an advice on changed inputs waits at least after the last advice (s): on
        a bumpy track the wheel loads change by more than ``load_tolerance`` nearly every
        sample, and each advice costs about ten verdicts' work.
    """

    def __init__(self, model, classes, min_depth_m: float, limits: InputLimits | None = None,
                 moisture: MoistureLimits | None = None, period_s: float = 1.0,
                 load_tolerance: float = 0.05, inflation_tolerance_pa: float = 5e3,
                 inflation_step_pa: float = 10e3, load_site: str = "hitch",
                 min_gap_s: float = 0.0) -> None:
        if not (math.isfinite(period_s) and period_s > 0.0):
            raise ValueError(f"period_s must be > 0, got {period_s!r}")
        self.model = model
        self.inflation_step_pa, self.load_site = inflation_step_pa, load_site
        self.inflation_tolerance_pa = inflation_tolerance_pa
        self.configure(classes, min_depth_m)
        self.inputs = ReadingsAssembler(model.vehicle, limits or InputLimits())
        self.moisture = MoistureStrength(model.soil, moisture or MoistureLimits())
        self.period_s, self.load_tolerance = period_s, load_tolerance
        self.min_gap_s = min_gap_s
        self._tires = [(i, g) for i, g in enumerate(model.vehicle.gears)
                       if isinstance(g, Wheel)]
        self._last: _Inputs | None = None
        self._next_s = self._last_s = -math.inf

    @classmethod
    def from_params(cls, model, values: dict) -> AdviceStage:
        """Return the stage the advisor node runs with parameters ``values`` (by name).

        ``values`` holds the advisor's parameters (``pipeline.params.NODE_PARAMS["advisor"]``:
        its defaults overlaid with a parameter file's, e.g. the offline analysis's).
        """
        from soilcomp_ros.pipeline.params import advisor_limits, moisture_limits

        return cls(model, values["risk_classes"], values["risk_min_depth"],
                   advisor_limits(values), moisture_limits(values), values["advice_period"],
                   values["load_tolerance"], values["inflation_tolerance"],
                   values["inflation_step"], values["load_site"], values["advice_min_gap"])

    def configure(self, classes, min_depth_m: float) -> None:
        """Take new risk classes and depth judged (ValueError refuses them); advise anew."""
        self.advisor = Advisor(self.model, classes, min_depth_m, self.inflation_step_pa,
                               self.load_site,
                               pressure_tolerance_pa=self.inflation_tolerance_pa)
        self._last = None

    @property
    def health(self) -> dict:
        """InputHealth of the ground speed, the hitch force and the soil moisture."""
        return {"ground_speed": self.inputs.health["ground_speed"],
                "hitch_force": self.inputs.health["hitch_force"],
                "soil_moisture": self.moisture.health}

    def speed(self, msg) -> Rejected | None:
        """Take a TwistStamped (twist.linear.x: forward ground speed, m/s)."""
        return self.inputs.speed(_stamp(msg.header), msg.twist.linear.x)

    def hitch(self, msg) -> Rejected | None:
        """Take a WrenchStamped: the implement's force on the tractor (N, z up)."""
        force = msg.wrench.force
        return self.inputs.hitch(_stamp(msg.header), force.x, force.z)

    def soil_moisture(self, msg) -> str | None:
        """Take a SoilMoisture message; return why it was rejected, or None."""
        return self.moisture.reading(msg)

    def estimate(self, estimate) -> AdviceSample | None:
        """Take the dynamics stage's Estimate (chain.Estimate); return the advice when due."""
        return self.sample(estimate.stamp_s, point_from_estimate(estimate),
                           estimate.degraded_reason, estimate.not_assessed_reason)

    def advise(self, estimate) -> AdviceSample:
        """Return the advice on an Estimate now, due or not (the period is left as it is).

        For the advice of one chosen sample, e.g. a run's worst: call it when a verdict's
        overall sigma_z / Pc beats the run's so far, with the speed, hitch force and soil
        moisture of that moment still at hand; or see :meth:`advise_later`.
        """
        return self.advise_later(estimate)()

    def advise_later(self, estimate) -> Callable[[], AdviceSample]:
        """Return :meth:`advise` of an Estimate as a call to make later, when needed.

        The speed, hitch force and Pc of the estimate's stamp are taken now; the advice (the
        costly part) when the returned function is called. For a run's worst moment, which
        later samples may beat many times before the run ends.
        """
        return self._prepare(estimate.stamp_s, point_from_estimate(estimate),
                             estimate.degraded_reason, estimate.not_assessed_reason, True)

    def sample(self, stamp_s: float, point: OperatingPoint | None, degraded_reason: str = "",
               not_assessed_reason: str = "") -> AdviceSample | None:
        """Take one sample's operating point (None: not assessed); return the advice when due.

        The stage fills in the speed and the hitch's load valid at the sample's stamp (None,
        and a degraded reason, when stale) and the Pc of the soil moisture then.
        """
        advice = self._prepare(stamp_s, point, degraded_reason, not_assessed_reason, False)
        return None if advice is None else advice()

    def _prepare(self, stamp_s: float, point: OperatingPoint | None, degraded_reason: str,
                 not_assessed_reason: str, now: bool) -> Callable[[], AdviceSample] | None:
        """Return the advice on a sample, as a function of no argument, when it is due.

        None when it is not due (and not ``now``); the advice's inputs (speed, hitch load, Pc
        at the stamp) are taken here, the advice itself when the function is called.
        """
        reasons = [degraded_reason] if degraded_reason else []
        strength = self.moisture.strength(stamp_s)
        if point is None:
            inputs = _Inputs(np.zeros(0), np.zeros(0), np.zeros(0), strength, False)
            if not (now or self._due(stamp_s, inputs)):
                return None
            reason = not_assessed_reason or "no operating point"
            sample = AdviceSample(stamp_s, None, (f"No advice: {reason}.",), degraded_reason,
                                  reason)
            return lambda: sample
        speed, why = self.inputs.value_at("ground_speed", stamp_s)
        if why:
            reasons.append(why)
        site_load = point.site_load_n
        if self.advisor.load_site == "hitch" and site_load is None:
            hitch, why = self.inputs.value_at("hitch_force", stamp_s)
            site_load = hitch[1] if hitch is not None else None
            if why:
                reasons.append(why)
        point = OperatingPoint(point.load_n, point.lateral_shift_m, point.longitudinal_shift_m,
                               point.inflation_pa, speed if point.speed_mps is None
                               else point.speed_mps, point.patches, site_load)
        if not (now or self._due(stamp_s, self._inputs(point, strength))):
            return None
        return partial(_advice_sample, self.advisor, stamp_s, point, strength,
                       "; ".join(reasons))

    def _inputs(self, point: OperatingPoint, strength) -> _Inputs:
        speed = point.speed_mps if point.speed_mps is not None else math.inf
        inflation, lowest = [], []
        for i, gear in self._tires:
            inflation.append(point.inflation_pa.get(gear.name, gear.inflation_pa))
            table = gear.load_table
            allowed = None if table is None or not math.isfinite(speed) else \
                table.inflation_range(max(float(point.load_n[i]), 0.0), speed)
            lowest.append(allowed.low_pa if allowed is not None and allowed.admissible
                          else math.inf)
        return _Inputs(np.asarray(point.load_n, dtype=float), np.array(inflation),
                       np.array(lowest), strength, True)

    def _due(self, stamp_s: float, inputs: _Inputs) -> bool:
        """Whether the sample is advised on: its period is up, or its inputs changed.

        A change counts from ``min_gap_s`` after the last advice on.
        """
        due = stamp_s >= self._next_s or (stamp_s >= self._last_s + self.min_gap_s
                                          and self._changed(inputs))
        if due:
            self._last, self._next_s, self._last_s = inputs, stamp_s + self.period_s, stamp_s
        return due

    def _changed(self, new: _Inputs) -> bool:
        old = self._last
        if old is None or old.assessed != new.assessed or old.strength is not new.strength:
            return True
        if not new.assessed:
            return False
        if np.any((old.loads > 0.0) != (new.loads > 0.0)):
            return True                                       # a gear lifted off or landed
        # relative to the gear's load, or to the mean gear load for a light gear (a front
        # wheel unloaded by the draught swings by many per cent of its own load)
        scale = np.maximum(np.abs(old.loads), max(float(np.mean(np.abs(old.loads))), 1.0))
        if np.any(np.abs(new.loads - old.loads) > self.load_tolerance * scale):
            return True
        tolerance = self.inflation_tolerance_pa
        with np.errstate(invalid="ignore"):
            moved = np.abs(new.lowest - old.lowest) > tolerance
        admissible = np.isfinite(new.lowest) != np.isfinite(old.lowest)
        return bool(np.any(np.abs(new.inflation - old.inflation) > tolerance)
                    or np.any(moved & np.isfinite(new.lowest) & np.isfinite(old.lowest))
                    or np.any(admissible))

    def reset(self) -> None:
        """Forget every sample (the clock was reset)."""
        self.inputs.reset()
        self.moisture.reset()
        self._last, self._next_s, self._last_s = None, -math.inf, -math.inf


def worst_sample(samples: Iterable[AdviceSample]) -> AdviceSample | None:
    """Return the advice of the sample at the highest overall sigma_z / Pc (None without).

    The advice a run's summary gives: what would have brought its worst moment out of risk.
    """
    advised = [s for s in samples if s.advice is not None]
    return max(advised, key=lambda s: s.advice.worst_ratio, default=None)
