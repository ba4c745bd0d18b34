"""A run's time series (no ROS): what the graph produced, from a recording or offline.

:class:`Run` is the one data model the summary and the report read; :class:`RunBuilder`
collects it sample by sample from either source (``soilcomp_ros.bag.recorded`` and
``soilcomp_ros.bag.offline``), so that both sources end in the same arrays and warnings.
"""
from __future__ import annotations

import math
from collections import Counter
from dataclasses import dataclass, field

import numpy as np

from soilcomp_ros.physics.model import CONTACT_MODELS
from soilcomp_ros.pipeline.health import rejection_warning

INPUT_TOPICS = {
    "vehicle/imu": "sensor_msgs/msg/Imu",
    "vehicle/ground_speed": "geometry_msgs/msg/TwistStamped",
    "vehicle/hitch_force": "geometry_msgs/msg/WrenchStamped",
    "vehicle/tire_pressure": "sensor_msgs/msg/FluidPressure",
    "soil/earth_pressure": "soilcomp_ros/msg/EarthPressureScan",
}
"""The graph's sensor inputs, relative names, and their types."""
GNSS_TOPICS = {
    "vehicle/fix": "sensor_msgs/msg/NavSatFix",
    "vehicle/heading": "geometry_msgs/msg/QuaternionStamped",
}
"""The map node's inputs from the GNSS receiver (a bag without them has no field map)."""
MOISTURE_TOPICS = {"soil/moisture": "soilcomp_ros/msg/SoilMoisture"}
"""The soil-moisture input of the comparator and the advisor (without it: the described Pc)."""
OUTPUT_TOPICS = {
    "soilcomp/loads": "soilcomp_ros/msg/VehicleLoads",
    "soilcomp/contact_patches": "soilcomp_ros/msg/ContactPatches",
    "soilcomp/stress_profiles": "soilcomp_ros/msg/StressProfiles",
    "soilcomp/risk": "soilcomp_ros/msg/CompactionRisk",
    "soilcomp/gauge_prediction": "soilcomp_ros/msg/EarthPressureScan",
}
"""The graph's outputs, relative names, and their types."""
NOT_ASSESSED = 3
"""RiskAssessment.NOT_ASSESSED."""
LEVELS = (0, 1, 2, NOT_ASSESSED)
"""NO_RISK, RISK, HIGH_RISK and NOT_ASSESSED (CompactionRisk.msg)."""


def relative_topic(topic: str, namespace: str = "/") -> str | None:
    """Return ``topic`` relative to ``namespace`` ("/tractor1/soilcomp/risk" -> "soilcomp/risk").

    None when the topic is not under the namespace.
    """
    prefix = namespace.rstrip("/") + "/"
    return topic[len(prefix):] if topic.startswith(prefix) else None


@dataclass
class GaugeSeries:
    """Measured and predicted stress at one buried gauge over a run.

    Attributes
    ----------
    gauge_id : str
        Gauge identifier.
    depth_m, lateral_m : float
        Depth (m, + down) and lateral offset from the gear centreline (m, + left).
    measured_t_s, measured_pa : ndarray
        Stamps (s) and stresses (Pa) of the readings.
    predicted_t_s, predicted_pa : ndarray
        Stamps (s) and predicted stresses (Pa) while the gear passes (seed 000 eq. 14).
    """

    gauge_id: str
    depth_m: float
    lateral_m: float
    measured_t_s: np.ndarray
    measured_pa: np.ndarray
    predicted_t_s: np.ndarray
    predicted_pa: np.ndarray


@dataclass
class Run:
    """Time series of one run (stamps in s, SI units), from a recorded bag or offline.

    Attributes
    ----------
    source : str
        "recorded" or "offline".
    bags : tuple of str
        The bag(s) read.
    gear_names : tuple of str
        Running gears in vehicle order.
    start_s, end_s : float
        First and last stamp of the messages read (s).
    load_t_s, load_n : ndarray
        Stamps (s) and total vertical load per gear (N), shape (n, n_gear).
    contact_t_s, contact_stress_pa : ndarray
        Stamps (s) and mean contact stress per gear (Pa), shape (n, n_gear).
    stress_t_s : ndarray
        Stamps of the stress profiles (s).
    profile_names : tuple of str
        The gears, then "vehicle".
    depths_m : ndarray
        Depth grid of the profiles (m).
    peak_stress_pa : ndarray
        Largest vertical stress across the lateral grid per sample, profile and depth (Pa),
        shape (n, n_profile, n_depth).
    risk_t_s : ndarray
        Stamps of the CompactionRisk verdicts (s).
    risk_names : tuple of str
        "overall", then the gears.
    risk_level, risk_ratio : ndarray
        Level (0/1/2, 3 not assessed) and worst stress / Pc ratio (NaN when not assessed)
        per verdict and name, shape (n, n_name); ``risk_depth_m`` (a keyword field, last) the
        depth of that ratio (m, NaN when not assessed or not recorded).
    not_assessed_reasons : list of str
        The reason of every verdict not assessed, in stamp order of those verdicts.
    risk_classes : str
        Name of the risk classes ("terranimo", "horn_fleige"); "" when no verdicts.
    strength_depths_m, pc_pa : ndarray
        Precompression stress profile used (m, Pa); empty when the soil has none.
    gauges : dict of str to GaugeSeries
        Per gauge, in order of first reading.
    degraded : int
        Outputs marked degraded (stale inputs replaced by nominal values).
    warnings : list of str
        What the summary should tell about the input (missing topics, rejected samples...).
    counts : dict of str to int
        Messages read per topic.
    info : dict
        Scenario (name, description, expected_risk) and vehicle name, when known.
    field_map : FieldMap or None
        The field map the run built (``soilcomp_ros.mapping``); None without GNSS or Pc.
    advice : tuple of str
        What would bring the soil out of risk at the run's worst moment, in plain words (the
        advisor's, ``soilcomp_ros.pipeline.advice_text``); empty without a verdict.
    advice_t_s : float
        Stamp of that moment (s); NaN without one.
    speed_t_s, speed_mps : ndarray
        Stamps (s) and ground speed (m/s, forward +) of vehicle/ground_speed; empty without.
    """

    source: str
    bags: tuple
    gear_names: tuple
    start_s: float
    end_s: float
    load_t_s: np.ndarray
    load_n: np.ndarray
    contact_t_s: np.ndarray
    contact_stress_pa: np.ndarray
    stress_t_s: np.ndarray
    profile_names: tuple
    depths_m: np.ndarray
    peak_stress_pa: np.ndarray
    risk_t_s: np.ndarray
    risk_names: tuple
    risk_level: np.ndarray
    risk_ratio: np.ndarray
    not_assessed_reasons: list
    risk_classes: str
    strength_depths_m: np.ndarray
    pc_pa: np.ndarray
    gauges: dict
    degraded: int = 0
    warnings: list = field(default_factory=list)
    counts: dict = field(default_factory=dict)
    info: dict = field(default_factory=dict)
    field_map: object = None
    advice: tuple = ()
    advice_t_s: float = math.nan
    speed_t_s: np.ndarray = field(default_factory=lambda: np.zeros(0))
    speed_mps: np.ndarray = field(default_factory=lambda: np.zeros(0))
    risk_depth_m: np.ndarray | None = None

    def __post_init__(self) -> None:
        if self.risk_depth_m is None:
            self.risk_depth_m = np.full(self.risk_ratio.shape, math.nan)

    def distance_at(self, t_s) -> np.ndarray | None:
        """Return the distance travelled (m) from the run's start at stamps ``t_s`` (s).

        The integral of the ground speed's magnitude (trapezoids), constant before the first
        and after the last speed sample; None without speed samples.
        """
        if self.speed_t_s.size < 2:
            return None
        speed = np.abs(self.speed_mps)
        travelled = np.concatenate(
            [[0.0], np.cumsum(np.diff(self.speed_t_s) * (speed[1:] + speed[:-1]) / 2)])
        return np.interp(np.asarray(t_s, dtype=float), self.speed_t_s, travelled)

    def output_counts(self) -> dict[str, int]:
        """Return the messages per graph output topic (relative name) the run holds."""
        return {"soilcomp/loads": len(self.load_t_s),
                "soilcomp/contact_patches": len(self.contact_t_s),
                "soilcomp/stress_profiles": len(self.stress_t_s),
                "soilcomp/risk": len(self.risk_t_s),
                "soilcomp/gauge_prediction": self.counts.get("soilcomp/gauge_prediction", 0)}


class RunBuilder:
    """Collects samples from either source and turns them into a Run."""

    def __init__(self, source: str, bags):
        self.source, self.bags = source, tuple(str(b) for b in bags)
        self.gear_names: tuple = ()
        self.profile_names: tuple = ()
        self.risk_names: tuple = ()
        self.depths_m = np.zeros(0)
        self.loads, self.contacts, self.stress, self.risk = [], [], [], []
        self.speeds: list = []
        self.risk_classes = ""
        self.strength = (np.zeros(0), np.zeros(0))
        self.measured: dict[str, list] = {}
        self.predicted: dict[str, list] = {}
        self.sites: dict[str, tuple[float, float]] = {}
        self.degraded: Counter = Counter()
        self.warnings: list[str] = []
        self.rejections: dict[str, tuple[int, str]] = {}
        self.counts: Counter = Counter()
        self.skipped: Counter = Counter()
        self.stamps = [math.inf, -math.inf]
        self.info: dict = {}
        self.field_map = None
        self.advice: tuple = ()
        self.advice_t_s = math.nan

    def stamp(self, t_s: float) -> None:
        """Widen the run's time span to ``t_s`` (s)."""
        if math.isfinite(t_s):
            self.stamps = [min(self.stamps[0], t_s), max(self.stamps[1], t_s)]

    def add_loads(self, t_s, names, total_n, degraded_reason: str) -> None:
        """Take one load estimate (N per gear)."""
        if not self._same("gear_names", tuple(names), "soilcomp/loads"):
            return
        self.loads.append((t_s, np.asarray(total_n, dtype=float)))
        if degraded_reason:
            self.degraded[degraded_reason] += 1

    def add_speed(self, t_s, speed_mps) -> None:
        """Take one ground-speed sample (m/s); a non-finite one is left out."""
        if math.isfinite(t_s) and math.isfinite(speed_mps):
            self.speeds.append((t_s, speed_mps))

    def add_contacts(self, t_s, names, mean_stress_pa, models=()) -> None:
        """Take one set of contact patches (mean stress per gear, Pa); none when not assessed.

        ``models`` are the patches' contact models (``ContactPatch.model``): a gear with a
        "track" patch goes into ``info["tracks"]``, one with a tire's into ``info["tires"]``
        (a lifted patch tells neither).
        """
        if not names:
            self.contacts.append((t_s, np.full(len(self.gear_names), math.nan)))
        elif self._same("gear_names", tuple(names), "soilcomp/contact_patches"):
            self.contacts.append((t_s, np.asarray(mean_stress_pa, dtype=float)))
            for name, model in zip(names, models, strict=False):
                if model in (*CONTACT_MODELS, "track"):
                    kind = "tracks" if model == "track" else "tires"
                    if name not in self.info.get(kind, ()):
                        self.info[kind] = (*self.info.get(kind, ()), name)

    def add_profiles(self, t_s, names, depths_m, vertical_pa) -> None:
        """Take one set of profiles: vertical_pa per profile, (n_depth, n_lateral) (Pa).

        A set without profiles (a sample not assessed) counts, with NaN stresses.
        """
        if not names:
            self.stress.append((t_s, None))
            return
        if not self._same("profile_names", tuple(names), "soilcomp/stress_profiles"):
            return
        if not self.depths_m.size:
            self.depths_m = np.asarray(depths_m, dtype=float)
        if any(np.shape(v)[0] != self.depths_m.size for v in vertical_pa) \
                or not np.array_equal(depths_m, self.depths_m):
            self.skipped["soilcomp/stress_profiles (depth grid changed)"] += 1
            return
        self.stress.append((t_s, np.array([np.max(v, axis=1) for v in vertical_pa],
                                          dtype=float)))

    def add_risk(self, t_s, names, levels, ratios, classes, strength,
                 not_assessed_reason: str = "", depths_m=None) -> None:
        """Take one verdict per name ("overall", then the gears): level, worst ratio, depth.

        ``depths_m``: the depth of each worst ratio (m); None when not known (NaN).
        """
        if not self._same("risk_names", tuple(names), "soilcomp/risk"):
            return
        depths = np.full(len(names), math.nan) if depths_m is None else \
            np.asarray(depths_m, dtype=float)
        self.risk.append((t_s, np.asarray(levels, dtype=np.int8),
                          np.asarray(ratios, dtype=float), not_assessed_reason, depths))
        self.risk_classes = classes
        if len(strength[0]):
            self.strength = tuple(np.asarray(s, dtype=float) for s in strength)

    def add_gauge(self, kind: str, gauge_id, t_s, depth_m, lateral_m, stress_pa) -> None:
        """Take a measured or predicted ("measured"/"predicted") reading (s, m, Pa).

        A reading that is not finite is left out (the gauge's health counts it).
        """
        if not (math.isfinite(stress_pa) and math.isfinite(t_s)):
            return
        self.sites.setdefault(gauge_id, (float(depth_m), float(lateral_m)))
        getattr(self, kind).setdefault(gauge_id, []).append((t_s, stress_pa))

    def add_rejections(self, name: str, rejected: int, last_reason: str) -> None:
        """Take an input's count of rejected samples and the last reason."""
        if rejected:
            self.rejections[name] = (rejected, last_reason)

    def _same(self, attr: str, names: tuple, topic: str) -> bool:
        """Keep the names of the first message; skip messages with other names."""
        if not getattr(self, attr):
            setattr(self, attr, names)
        if getattr(self, attr) == names:
            return True
        self.skipped[f"{topic} (names {names} differ from {getattr(self, attr)})"] += 1
        return False

    def build(self) -> Run:
        """Return the Run of everything taken (stamp order within each series)."""
        n_gear, n_prof = len(self.gear_names), len(self.profile_names)
        load_t, load = _stack(self.loads, (n_gear,))
        contact_t, contact = _stack(self.contacts, (n_gear,))
        nan_profiles = np.full((n_prof, self.depths_m.size), math.nan)
        stress_t, stress = _stack([(t, nan_profiles if v is None else v)
                                   for t, v in self.stress], (n_prof, self.depths_m.size))
        risk = sorted(self.risk, key=lambda r: r[0])
        n_risk = len(self.risk_names)
        risk_t = np.array([r[0] for r in risk], dtype=float)
        levels = np.array([r[1] for r in risk], dtype=np.int8).reshape(-1, n_risk)
        ratios = np.array([r[2] for r in risk], dtype=float).reshape(-1, n_risk)
        depths = np.array([r[4] for r in risk], dtype=float).reshape(-1, n_risk)
        reasons = [r[3] for r in risk if r[3]]
        gauges = {}
        for gauge_id, (depth, lateral) in self.sites.items():
            mt, mv = _columns(self.measured.get(gauge_id, []))
            pt, pv = _columns(self.predicted.get(gauge_id, []))
            gauges[gauge_id] = GaugeSeries(gauge_id, depth, lateral, mt, mv, pt, pv)
        warnings = list(self.warnings)
        warnings += [rejection_warning(name, n, reason)
                     for name, (n, reason) in sorted(self.rejections.items())]
        warnings += [f"skipped {n} message(s) of {what}" for what, n in self.skipped.items()]
        degraded = sum(self.degraded.values())
        if degraded:
            reason, _ = self.degraded.most_common(1)[0]
            warnings.append(f"{degraded} of {len(self.loads)} load estimates degraded, e.g. "
                            f"{reason}")
        start, end = self.stamps if self.stamps[0] <= self.stamps[1] else (math.nan, math.nan)
        return Run(self.source, self.bags, self.gear_names, start, end, load_t, load,
                   contact_t, contact, stress_t, self.profile_names, self.depths_m, stress,
                   risk_t, self.risk_names, levels, ratios, reasons, self.risk_classes,
                   *self.strength, gauges, degraded, warnings, dict(self.counts),
                   dict(self.info), self.field_map, self.advice, self.advice_t_s,
                   *_columns(self.speeds), risk_depth_m=depths)


def _stack(samples, shape) -> tuple[np.ndarray, np.ndarray]:
    samples = sorted(samples, key=lambda s: s[0])
    t = np.array([s[0] for s in samples], dtype=float)
    values = np.array([s[1] for s in samples], dtype=float).reshape((len(samples), *shape))
    return t, values


def _columns(pairs) -> tuple[np.ndarray, np.ndarray]:
    """Return stamps and values sorted by stamp, duplicates (two bags with one topic) once."""
    array = np.unique(np.array(pairs, dtype=float).reshape(-1, 2), axis=0)
    return array[:, 0], array[:, 1]
