"""What a run did to the soil (no ROS): peaks per depth, time at each level, gauges, gaps.

:func:`summarize` reduces a :class:`~soilcomp_ros.bag.run.Run` to a :class:`RunSummary`:
peak vertical stress at each depth per running gear, time at each risk level, every interval
without a verdict (not assessed, or no verdict at all) with its reason, and the agreement of
predicted with measured stress per gauge (r and bias, seed 000 Tables 2-4).
"""
from __future__ import annotations

import dataclasses
import math
from collections import Counter
from dataclasses import dataclass

import numpy as np

from soilcomp_ros.bag.run import LEVELS, NOT_ASSESSED, GaugeSeries, Run
from soilcomp_ros.physics.agreement import RunningAgreement

STAMP_MATCH_S = 1e-6
"""A predicted and a measured gauge reading with stamps this close (s) are one pair."""
GAP_FACTOR = 2.0
"""A step between verdicts longer than this many median steps is a gap without a verdict."""
GAUGE_SILENCE_FACTOR = 10.0
"""A gauge silent for this many of its median steps is reported (it stopped sending)."""


@dataclass(frozen=True)
class GaugeAgreement:
    """Agreement of predicted with measured stress at one gauge (seed 000 Tables 2-4).

    Attributes
    ----------
    gauge_id : str
        Gauge identifier.
    depth_m, lateral_m : float
        Gauge depth and lateral offset (m).
    n : int
        Pairs compared (readings while the gear passes).
    r : float
        Pearson correlation of the pairs (NaN with fewer than 2 or no variance).
    bias_pa, rmse_pa : float
        Mean and RMS of predicted minus measured (Pa), NaN without pairs.
    peak_measured_pa, peak_predicted_pa : float
        Largest measured (all readings) and predicted stress (Pa), NaN without any.
    """

    gauge_id: str
    depth_m: float
    lateral_m: float
    n: int
    r: float
    bias_pa: float
    rmse_pa: float
    peak_measured_pa: float
    peak_predicted_pa: float


@dataclass(frozen=True)
class Gap:
    """An interval of a run without a verdict.

    Its start (s after the run's start), length (s) and why: the reason of the verdicts not
    assessed, or that none came.
    """

    start_s: float
    length_s: float
    reason: str


@dataclass(frozen=True)
class RunSummary:
    """What happened to the soil in a run.

    Attributes
    ----------
    source : str
        "recorded" or "offline".
    bags : tuple of str
        Bags read.
    duration_s : float
        Last minus first stamp (s).
    depths_m : ndarray
        Depth grid (m).
    peak_stress_pa : dict of str to ndarray
        Per gear and "vehicle": largest vertical stress over time and lateral at each depth (Pa).
    pc_pa : ndarray
        Precompression stress at ``depths_m`` (Pa); empty without a strength profile.
    peak_load_n, peak_contact_stress_pa : dict of str to float
        Per gear: largest total load (N) and mean contact stress (Pa).
    time_at_level_s : dict of str to ndarray
        Per "overall" and gear: seconds at NO_RISK, RISK, HIGH_RISK and NOT_ASSESSED.
    worst_level : dict of str to int
        Per "overall" and gear: highest level assessed (-1 without assessed verdicts).
    worst_ratio : dict of str to float
        Per "overall" and gear: largest stress / Pc ratio.
    risk_classes : str
        Risk classes of the verdicts.
    gauges : dict of str to GaugeAgreement
        Per gauge.
    gaps : tuple of Gap
        Every interval without a verdict.
    warnings : tuple of str
        Problems with the input.
    info : dict
        Scenario and vehicle, when known.
    field_map : tuple of str
        What the field map says (area per level, passes, compaction per depth); empty
        without a map.
    advice : tuple of str
        What would bring the soil out of risk at the run's worst moment, in plain words, after
        a line naming the moment; empty without a verdict.
    start_s : float
        First stamp of the run (s since the epoch); NaN when unknown.
    distance_m : float
        Distance travelled (m, from the ground speed); NaN without ground speed.
    field : str
        The field map's field name and CRS; empty without a map.
    worst_depth_m : dict of str to float
        Per "overall" and gear: the depth of the verdicts' largest stress / Pc (m), as the
        verdict gave it; NaN when none was assessed or the depth was not recorded.
    """

    source: str
    bags: tuple
    duration_s: float
    depths_m: np.ndarray
    peak_stress_pa: dict
    pc_pa: np.ndarray
    peak_load_n: dict
    peak_contact_stress_pa: dict
    time_at_level_s: dict
    worst_level: dict
    worst_ratio: dict
    risk_classes: str
    gauges: dict
    gaps: tuple
    warnings: tuple
    info: dict
    field_map: tuple = ()
    advice: tuple = ()
    start_s: float = math.nan
    distance_m: float = math.nan
    field: str = ""
    worst_depth_m: dict = dataclasses.field(default_factory=dict)

    def peak_at(self, name: str, depth_m: float) -> float:
        """Return the peak vertical stress of ``name`` at ``depth_m`` (m), linear in depth (Pa)."""
        return float(np.interp(depth_m, self.depths_m, self.peak_stress_pa[name]))

    def pc_at(self, depth_m: float) -> float:
        """Return the precompression stress at ``depth_m`` (m) (Pa); NaN without a profile."""
        return float(np.interp(depth_m, self.depths_m, self.pc_pa)) if self.pc_pa.size \
            else math.nan

    @property
    def unassessed_s(self) -> float:
        """Total length of the intervals without a verdict (s)."""
        return float(sum(g.length_s for g in self.gaps))


def hold_durations(t_s) -> np.ndarray:
    """Return how long each verdict at stamps ``t_s`` (s, increasing) holds (s).

    A verdict holds until the next one, at most ``GAP_FACTOR`` median intervals (a gap in the
    record is not time at a level); the last holds one median interval; a single verdict 0 s.
    """
    t = np.asarray(t_s, dtype=float)
    if t.size < 2:
        return np.zeros(t.size)
    steps = np.diff(t)
    median = float(np.median(steps))
    return np.append(np.clip(steps, 0.0, GAP_FACTOR * median), median)


def verdict_gaps(run: Run) -> list[Gap]:
    """Return every interval without a verdict: runs of NOT_ASSESSED, and silences.

    A run of consecutive NOT_ASSESSED verdicts is one gap (reason: the most frequent reason
    of its verdicts); a step between verdicts of more than ``GAP_FACTOR`` median steps is a
    gap of the excess ("no verdict came"), as is a run without any verdict.
    """
    t = run.risk_t_s
    if not t.size:
        length = run.end_s - run.start_s
        return [Gap(0.0, length if math.isfinite(length) else 0.0, "no verdict came")]
    held = hold_durations(t)
    steps = np.diff(t)
    median = float(np.median(steps)) if steps.size else 0.0
    overall = run.risk_level[:, 0]
    reasons = iter(run.not_assessed_reasons)
    gaps, current = [], None
    for i, level in enumerate(overall):
        if level == NOT_ASSESSED:
            reason = next(reasons, "not assessed")
            if current is None:
                current = [t[i], 0.0, Counter()]
            current[1] += held[i]
            current[2][reason] += 1
        elif current is not None:
            gaps.append(_gap(run, current))
            current = None
        if i < steps.size and steps[i] > GAP_FACTOR * median:
            if current is not None:
                gaps.append(_gap(run, current))
                current = None
            gaps.append(Gap(t[i] + held[i] - run.start_s, steps[i] - held[i],
                            "no verdict came (no IMU sample due, or the graph lost it)"))
    if current is not None:
        gaps.append(_gap(run, current))
    return gaps


def _gap(run: Run, current) -> Gap:
    start, length, reasons = current
    return Gap(start - run.start_s, length, reasons.most_common(1)[0][0])


def summarize(run: Run) -> RunSummary:
    """Reduce a Run to its summary (peaks per depth, time at each level, gaps, gauges).

    Parameters
    ----------
    run : Run
        From :func:`~soilcomp_ros.bag.recorded.from_recorded` or
        :func:`~soilcomp_ros.bag.offline.offline`.

    Returns
    -------
    RunSummary
        Stresses in Pa, depths in m, times in s.
    """
    peaks = {name: (np.nanmax(run.peak_stress_pa[:, i], axis=0)
                    if np.isfinite(run.peak_stress_pa[:, i]).any()
                    else np.full(run.depths_m.size, math.nan))
             for i, name in enumerate(run.profile_names)}
    pc = np.interp(run.depths_m, run.strength_depths_m, run.pc_pa) if run.pc_pa.size \
        else np.zeros(0)
    held = hold_durations(run.risk_t_s)
    levels = run.risk_level
    time_at, worst_level, worst_ratio, worst_depth = {}, {}, {}, {}
    for i, name in enumerate(run.risk_names):
        time_at[name] = np.array([held[levels[:, i] == lv].sum() for lv in LEVELS])
        assessed = levels[:, i] != NOT_ASSESSED
        ratios = np.where(assessed & np.isfinite(run.risk_ratio[:, i]), run.risk_ratio[:, i],
                          -np.inf)
        worst = int(np.argmax(ratios)) if ratios.size else 0
        worst_level[name] = int(levels[assessed, i].max()) if assessed.any() else -1
        worst_ratio[name] = float(ratios[worst]) if ratios.size and ratios[worst] > -np.inf \
            else math.nan
        worst_depth[name] = float(run.risk_depth_m[worst, i]) \
            if math.isfinite(worst_ratio[name]) else math.nan

    def column_peak(values, i):
        column = values[:, i] if values.size else values
        return float(np.nanmax(column)) if np.isfinite(column).any() else math.nan

    warnings = list(run.warnings) + gauge_silences(run)
    return RunSummary(
        run.source, run.bags, run.end_s - run.start_s, run.depths_m, peaks, pc,
        {g: column_peak(run.load_n, i) for i, g in enumerate(run.gear_names)},
        {g: column_peak(run.contact_stress_pa, i) for i, g in enumerate(run.gear_names)},
        time_at, worst_level, worst_ratio, run.risk_classes,
        {gid: gauge_agreement(series) for gid, series in run.gauges.items()},
        tuple(verdict_gaps(run)), tuple(warnings), dict(run.info), map_lines(run),
        advice_lines(run), run.start_s, _distance(run),
        f"{run.field_map.field} ({run.field_map.crs})" if run.field_map is not None else "",
        worst_depth)


def _distance(run: Run) -> float:
    travelled = run.distance_at([run.end_s])
    return math.nan if travelled is None else float(travelled[0])


def advice_lines(run: Run) -> tuple:
    """Return the summary's advice: the moment it is for, then the advisor's plain words."""
    if not run.advice:
        return ()
    return (f"At {run.advice_t_s - run.start_s:.1f} s, the run's highest sigma_z / Pc:",
            *run.advice)


def map_lines(run: Run) -> tuple:
    """Return the summary's lines about the run's field map; none without a worked cell."""
    if run.field_map is None or run.field_map.bounds is None:
        return ()
    from soilcomp_ros.mapping.outputs import summary_lines

    return tuple(summary_lines(run.field_map, run.risk_classes))


def gauge_silences(run: Run) -> list[str]:
    """Return a warning for every gauge that stopped sending before the run's end."""
    warnings = []
    for g in run.gauges.values():
        t = g.measured_t_s
        if t.size < 3:
            continue
        step = float(np.median(np.diff(t)))
        silent = run.end_s - t[-1]
        if step > 0 and silent > GAUGE_SILENCE_FACTOR * step:
            warnings.append(f"gauge {g.gauge_id} sent nothing for the last {silent:.1f} s of "
                            f"the run (from {t[-1] - run.start_s:.1f} s)")
    return warnings


def gauge_agreement(series: GaugeSeries) -> GaugeAgreement:
    """Pair each prediction with the reading of the same stamp and return their agreement."""
    agreement = RunningAgreement()
    order = np.argsort(series.measured_t_s, kind="stable")
    measured_t, measured = series.measured_t_s[order], series.measured_pa[order]
    if measured_t.size:
        index = np.clip(np.searchsorted(measured_t, series.predicted_t_s), 1, measured_t.size)
        for t, predicted, lo in zip(series.predicted_t_s, series.predicted_pa, index,
                                    strict=True):
            near = lo - 1 if lo == measured_t.size or \
                abs(measured_t[lo - 1] - t) <= abs(measured_t[lo] - t) else lo
            if abs(measured_t[near] - t) <= STAMP_MATCH_S:
                agreement.add(float(predicted), float(measured[near]))
    return GaugeAgreement(
        series.gauge_id, series.depth_m, series.lateral_m, agreement.n, agreement.r,
        agreement.bias, agreement.rmse,
        float(series.measured_pa.max()) if series.measured_pa.size else math.nan,
        float(series.predicted_pa.max()) if series.predicted_pa.size else math.nan)
