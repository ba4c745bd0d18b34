"""Synthesized field bags of the papers' scenarios: a documented, seeded generator (no ROS).

Run as ``python -m soilcomp_ros.bag.synthesize --out bags/ [--only NAME] [--seed N]``
(``--help``, ``--list``). Each scenario becomes ``<out>/<name>/``: a rosbag2 (version 9, one
zstd-chunked MCAP file, written with :class:`soilcomp_ros.bag.recorder.BagWriter`) and
``scenario.yaml`` (see :func:`scenario_record`). Same seed, same bytes.

The bags carry the sensor topics exactly as the sensor bridges publish them (reliable, depth 50,
header stamps = log times from ``START_NS``):

=========================  ==================================  ======  ======================
topic                      type                                rate    content
=========================  ==================================  ======  ======================
/vehicle/imu               sensor_msgs/msg/Imu                 100 Hz  REP 145 specific force
/vehicle/ground_speed      geometry_msgs/msg/TwistStamped      10 Hz   twist.linear.x, m/s
/vehicle/hitch_force       geometry_msgs/msg/WrenchStamped     10 Hz   x = -draught, z = -down
/vehicle/tire_pressure     sensor_msgs/msg/FluidPressure       1 Hz    per tire, absolute Pa
/soil/earth_pressure       soilcomp_ros/msg/EarthPressureScan  25 Hz   all gauges of a scan
/vehicle/fix               sensor_msgs/msg/NavSatFix           10 Hz   GNSS antenna, WGS 84
/vehicle/heading           geometry_msgs/msg/QuaternionStamped 10 Hz   yaw of travel, ENU
=========================  ==================================  ======  ======================

GNSS (scenarios with ``gnss``, see :func:`_gnss_messages`): the antenna above the body origin
(the map node's default ``antenna_x``, ``antenna_y`` = 0), on a field whose local east/north
metres are those of the UTM grid from ``FIELD_ORIGIN_DEG`` (the heading is turned to true
north by the grid convergence there); RTK-like noise ``FIX_NOISE_M`` per axis,
heading noise ``HEADING_NOISE_RAD``, drawn from a random stream of its own (so the other
streams of a scenario are the same with or without GNSS). The heading comes with every ground
speed once the vehicle first drove faster than ``HEADING_MIN_SPEED_MPS`` (as the VBOX bridge
holds it). A scenario's ``outage_s`` drops fixes and headings (not the ground speed).
The field day (``pattern`` "field_day", :func:`field_day_path`) drives parallel passes with
headland turns, one partly over another, one track twice, with the implement lifted in the
turns.

How a run is made: a speed profile (rest, start at ``A_START``, cruise, the scenario's
manoeuvre, stop at ``A_STOP`` once every gear has passed the gauges, rest), a lateral path for
the weaving run, and the draught of seed 000 eq. 16 (implement drag = total mass x adhesion
coefficient ``ADHESION``). The "measured" gauge stress is NOT the monitor's prediction: it is
the Frohlich stress (seed 000 eq. 14) of the contact patches of the physics core built on a
TRUTH soil that differs from the monitor's configuration (see ``TRUTH_*``), at each gauge's
true (displaced) position, for the true loads (unmeasured dynamic fluctuation included), times a
per-gauge cell action factor and the speed effect of seed 000 Fig. 16, plus a zero offset. Its
frequency comes from seed 000 eq. 22 inverted with the gauge's true thermal coefficient and the
true temperature, then noise and the collector's 0.01 Hz resolution; the published stress is
eq. 22 of that frequency and the measured temperature (0.1 degC) with the calibration of the
layout file, as the gauge bridge computes it. The expected risk is the worst level of the
monitor's own model (config/params/monitor.yaml) on the nominal, noise-free inputs.
"""
from __future__ import annotations

import argparse
import dataclasses
import math
import shutil
import sys
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import yaml
from scipy.signal import lfilter

from soilcomp_ros.bag.common import RELIABLE_QOS, build_typestore, message_definition
from soilcomp_ros.bag.recorder import BagWriter, TopicInfo
from soilcomp_ros.graph import config_dir
from soilcomp_ros.physics.config import load_soil, load_vehicle
from soilcomp_ros.physics.gauge import gauge_frequency, gauge_stress, load_gauge_layout
from soilcomp_ros.physics.loads import G_MPS2, Readings
from soilcomp_ros.physics.model import CompactionModel
from soilcomp_ros.physics.risk import RISK_CLASSES, RiskLevel
from soilcomp_ros.physics.stress import patch_profile
from soilcomp_ros.physics.vehicle import Track, Wheel
from soilcomp_ros.pipeline.params import build_model

NS = 1_000_000_000
START_NS = 1_750_000_000 * NS
"""Log time and header stamp of the first tick of every bag (2025-06-15T15:06:40Z)."""
BASE_HZ = 100
"""Tick rate of the time grid; every stream is a multiple of it."""
QOS = RELIABLE_QOS._replace(depth=50)
"""Offered QoS of the bridges' publishers: reliable, volatile, keep last 50 (GRAPH_QOS_DEPTH)."""
STANDARD_ATMOSPHERE_PA = 101325.0
REST_START_S, REST_END_S = 2.0, 1.5
A_START, A_STOP = 0.4, 0.5
"""Start and stop accelerations, m/s2."""
PASS_MARGIN_M = 2.0
"""Braking starts this far (m) after the last gear's rear end has passed the gauges."""
ADHESION = 0.3
"""Adhesion coefficient of seed 000 eq. 16 (implement drag = m g phi); assumed, not printed."""
TINE_SUCTION = 0.2
"""Downward soil force on the loosener's tines per unit draught (assumed)."""
ENGAGE_SPEED_MPS = 0.3
"""Draught builds up linearly with speed up to this speed (tool entering work)."""
ACCEL_PEAK, ACCEL_HOLD_S = 0.2, 1.0
"""seed000_accel: longitudinal acceleration ramps 0 -> 0.2 m/s2 (Table 3) over the passes."""
WEAVE_SMALL = (0.04, 2.0)
"""seed000_lateral: +-0.04 m/s2 (Table 4) weave, wavelength in wheelbases."""
WEAVE_LARGE = (0.3, 2.0 / 3.0)
"""seed000_lateral: the larger swing, opposite in sign under the two axles (1.5 wavelengths)."""
# Truth: what the field does and the monitor's configuration does not know.
TRUTH_CONCENTRATION = 2.5
"""Frohlich v of the field (monitor: the soil file's v = 2)."""
TRUTH_BEKKER_FACTOR = 0.8
"""kc and kphi of the field relative to the soil file (a softer, moister soil)."""
SPEED_EFFECT_PER_KMH = 0.02
"""Gauge stress drop per km/h above 3 km/h (seed 000 Fig. 16: -6 % at 6, -12 % at 9 km/h)."""
ACTION_FACTOR = (1.1, 1.3)
"""Cell action factor (over-registration of a stiff cell in soil), uniform per gauge."""
LATERAL_ERROR_M, DEPTH_ERROR_M, ALONG_ERROR_M = 0.02, 0.01, 0.05
"""Placement errors, normal per gauge, clipped at twice these."""
START_ERROR_M = 0.12
"""Error of the run's start line relative to the gauges (the odometer's origin), normal, clipped
at twice this: the monitor places the gauges ``along_track`` from where the speed starts."""
RESPONSE_LAG_S = 0.1
"""First-order lag of a buried cell's response to the passing load (soil-cell interaction)."""
ZERO_OFFSET_PA = 1500.0
"""Standard deviation of a gauge's zero offset after burial (clipped at twice this)."""
KT_FACTOR = (0.8, 1.2)
"""True thermal coefficient of a gauge relative to its calibration sheet."""
LOAD_FLUCTUATION = 0.04
"""Unmeasured dynamic gear-load fluctuation (tire hop, soil unevenness), relative amplitude."""
LOAD_FLUCTUATION_HZ = 2.2
GAUGE_WINDOW_M = 2.5
"""A gear adds stress at a gauge only within this distance along the track (m)."""
# Sensor noise (standard deviations) and resolutions.
IMU_NOISE = (0.05, 0.05, 0.08)
GYRO_NOISE = 0.005
BOUNCE = (0.15, 1.6)
"""Body bounce seen by the IMU on z while driving: amplitude m/s2, frequency Hz."""
SPEED_NOISE_MPS = 0.02
HITCH_NOISE_N = 150.0
DRAUGHT_WANDER = (0.06, 0.25)
"""Soil-driven draught variation: relative amplitude, frequency Hz; plus 3 % white noise."""
TPMS_NOISE_PA, TPMS_LSB_PA = 500.0, 100.0
FREQUENCY_NOISE_HZ, FREQUENCY_LSB_HZ = 0.3, 0.01
TEMPERATURE_NOISE_C, TEMPERATURE_LSB_C = 0.05, 0.1
SOIL_TEMPERATURE = (12.0, 4.0, 0.15, 0.3)
"""Soil temperature T(z) = a + b exp(-z / c) degC, rising by d exp(-z / c) degC over a run."""
RISK_NAMES = {RiskLevel.NO_RISK: "no_risk", RiskLevel.RISK: "risk",
              RiskLevel.HIGH_RISK: "high_risk"}

IMU, SPEED, HITCH, TIRES, GAUGES = ("/vehicle/imu", "/vehicle/ground_speed",
                                    "/vehicle/hitch_force", "/vehicle/tire_pressure",
                                    "/soil/earth_pressure")
FIX, HEADING = "/vehicle/fix", "/vehicle/heading"
FIELD_ORIGIN_DEG = (47.2, 132.6)
"""Latitude, longitude of the field's local origin (an arbitrary point of the Sanjiang plain,
not a surveyed field; UTM zone 53N)."""
FIX_NOISE_M, HEADING_NOISE_RAD = 0.02, 0.005
HEADING_MIN_SPEED_MPS = 0.5
"""The VBOX bridge's default heading_min_speed."""
GNSS_SEED_STREAM = 1
"""The GNSS noise comes from ``default_rng([seed, GNSS_SEED_STREAM])``."""
# topic: (type, period in ticks, offset in ticks, frame_id)
STREAMS = {
    IMU: ("sensor_msgs/msg/Imu", 1, 0, "imu_link"),
    SPEED: ("geometry_msgs/msg/TwistStamped", 10, 3, "gnss_link"),
    HITCH: ("geometry_msgs/msg/WrenchStamped", 10, 6, "hitch"),
    TIRES: ("sensor_msgs/msg/FluidPressure", 100, 7, ""),
    GAUGES: ("soilcomp_ros/msg/EarthPressureScan", 4, 2, ""),
    FIX: ("sensor_msgs/msg/NavSatFix", 10, 5, "gnss_link"),
    HEADING: ("geometry_msgs/msg/QuaternionStamped", 10, 3, "gnss_link"),
}
TIRE_STAGGER_TICKS = 25
"""Tire i of the TPMS reports ``i * 25`` ticks after tire 0."""


@dataclass(frozen=True)
class Scenario:
    """One synthesized field run.

    Parameters
    ----------
    name, description : str
        Bag name and one sentence for people.
    vehicle_config, soil_config, gauge_layout : str
        Files relative to config/.
    seed : int
        Seed of every random draw of the run.
    speed_kmh : float
        Cruise speed, km/h.
    draught_n : float
        Mean horizontal pull on the hitch while working, N.
    hitch_down_n : float
        Downward hitch force beyond tine suction (e.g. an implement heavier than configured), N.
    tine_suction : float
        Downward tine force per unit draught (0 for a hook pull).
    inflation_pa : dict
        Gauge inflation per tire where it differs from the vehicle file, Pa.
    side_slope_deg : float
        Side slope, degrees, + with the vehicle's left side down.
    manoeuvre : {"cruise", "accelerate", "weave"}
        What happens while the gears pass the gauges.
    gnss : bool
        Publish /vehicle/fix and /vehicle/heading.
    pattern : {"", "field_day"}
        "" drives straight east over the gauges; "field_day" the field pattern (no gauges).
    outage_s : tuple
        (from, to) s of the run without fixes and headings; () for none.
    faults : tuple of tuple
        Sensor faults put into the bag (:func:`inject_faults`): ``("imu_nan", t_s,
        duration_s)``, ``("tire_glitch", t_s, gear, absolute_pa)``, ``("hitch_back", t_s,
        shift_s)``, ``("gauge_dies", t_s, gauge_id)``; times from the start of the run (s).
    """

    name: str
    description: str
    vehicle_config: str
    gauge_layout: str
    seed: int
    speed_kmh: float
    draught_n: float
    soil_config: str = "soils/seed000_black_soil.yaml"
    hitch_down_n: float = 0.0
    tine_suction: float = TINE_SUCTION
    inflation_pa: dict = field(default_factory=dict)
    side_slope_deg: float = 0.0
    manoeuvre: str = "cruise"
    gnss: bool = False
    pattern: str = ""
    outage_s: tuple = ()
    faults: tuple = ()


_TRACTOR, _CRAWLER = "vehicles/seed000_tractor.yaml", "vehicles/t170_crawler.yaml"
_SEED000_GAUGES, _T170_GAUGES = "fields/seed000_gauges.yaml", "fields/t170_gauges.yaml"
_TRACTOR_DRAUGHT_N = ADHESION * (7770.0 + 1000.0) * G_MPS2   # seed 000 eq. 16, Table 1 masses
SCENARIOS = (
    Scenario("seed000_3kmh", "seed 000 tractor with the deep loosener at 3 km/h over the "
             "left-rear-tire gauges (seed 000 sec. 4.3.2, Table 2)", _TRACTOR, _SEED000_GAUGES,
             5001, 3.0, _TRACTOR_DRAUGHT_N),
    Scenario("seed000_6kmh", "the same at 6 km/h, with GNSS fix and heading", _TRACTOR,
             _SEED000_GAUGES, 5002, 6.0, _TRACTOR_DRAUGHT_N, gnss=True),
    Scenario("seed000_9kmh", "the same at 9 km/h", _TRACTOR, _SEED000_GAUGES, 5003, 9.0,
             _TRACTOR_DRAUGHT_N),
    Scenario("seed000_accel", "3 km/h, then longitudinal acceleration rising 0 -> 0.2 m/s2 "
             "while both axles pass the gauges (seed 000 Table 3)", _TRACTOR, _SEED000_GAUGES,
             5004, 3.0, _TRACTOR_DRAUGHT_N, manoeuvre="accelerate"),
    Scenario("seed000_lateral", "6 km/h weaving: +-0.04 m/s2 lateral acceleration (seed 000 "
             "Table 4), then a +-0.3 m/s2 swing of opposite sign under the front and the rear "
             "axle as they pass the gauges (sec. 4.3.3)", _TRACTOR, _SEED000_GAUGES, 5005, 6.0,
             _TRACTOR_DRAUGHT_N, manoeuvre="weave"),
    Scenario("seed000_overload", "overloaded and under-inflated: an implement ~3 t heavier "
             "than configured (30 kN down on the load pins), deeper work (30 kN draught), all "
             "tires at 0.8 bar, across a 10 deg side slope with the gauged left side down",
             _TRACTOR, _SEED000_GAUGES, 5006, 3.0, 30e3, hitch_down_n=30e3,
             inflation_pa={g: 0.8e5 for g in ("rear_left", "rear_right", "front_left",
                                                "front_right")},
             side_slope_deg=10.0),
    Scenario("t170_0kN", "T-170 crawler idle (0 kN on the hook) at 5 km/h over gauges at 20, "
             "50 and 80 cm under its left track (seed 001 Table 1)", _CRAWLER, _T170_GAUGES,
             5007, 5.0, 0.0, tine_suction=0.0),
    Scenario("t170_80kN", "T-170 crawler with 80 kN on the hook (seed 001 Table 1, PTC-12-40 "
             "plough) at 5 km/h over the same gauges", _CRAWLER, _T170_GAUGES, 5008, 5.0,
             80e3, tine_suction=0.0),
    Scenario("seed000_liftoff", "a heavy rear-mounted implement (45 kN down on the lower "
             "links) at high draught (48 kN) unloads the front axle to lift-off: the front "
             "wheels carry 0-1 kN and leave the ground with the draught's wander, while each "
             "rear tire carries about 65 kN", _TRACTOR, _SEED000_GAUGES, 5009, 6.0, 48e3,
             hitch_down_n=45e3, tine_suction=0.0),
    Scenario("seed000_faults", "the 6 km/h run with sensor faults: a 1 s burst of NaN IMU "
             "samples, one tire-pressure frame out of range, a hitch sample stamped 2.5 s "
             "early, and a gauge that dies mid-run", _TRACTOR, _SEED000_GAUGES, 5010, 6.0,
             _TRACTOR_DRAUGHT_N, faults=(("imu_nan", 8.0, 1.0),
                                        ("tire_glitch", 12.0, "rear_left", 5.0e6),
                                        ("hitch_back", 15.0, 2.5),
                                        ("gauge_dies", 14.0, "gauge_30cm_outer"))),
    Scenario("field_day", "seed 000 tractor with the deep loosener on a field: five 50 m "
             "passes at 5.4 km/h with headland turns (implement lifted), the third partly "
             "over the first, the fifth on the first's track, an 8 s GNSS outage in the "
             "third", _TRACTOR, "", 5011, 5.4, _TRACTOR_DRAUGHT_N, gnss=True,
             pattern="field_day", outage_s=(100.0, 108.0)),
)
SCENARIO_NAMES = tuple(s.name for s in SCENARIOS)


def scenario(name: str) -> Scenario:
    """Return the scenario called ``name``; ValueError naming the known ones otherwise."""
    for item in SCENARIOS:
        if item.name == name:
            return item
    raise ValueError(f"scenario {name!r} is unknown; known: {', '.join(SCENARIO_NAMES)}")


def default_config_dir() -> Path:
    """Return the source checkout's config/ when there is one, else the installed one."""
    source = Path(__file__).resolve().parents[2] / "config"
    return source if source.is_dir() else config_dir()


# --------------------------------------------------------------------------- motion
@dataclass(frozen=True)
class Phase:
    """A stretch of the run whose acceleration changes linearly (s, m/s2)."""

    duration_s: float
    accel_start: float
    accel_end: float

    def advance(self, speed_mps: float, tau_s):
        """Return (acceleration, speed gained, distance) ``tau_s`` (s) into the phase."""
        jerk = (self.accel_end - self.accel_start) / self.duration_s if self.duration_s else 0.0
        a = self.accel_start + jerk * tau_s
        dv = self.accel_start * tau_s + jerk * tau_s**2 / 2
        ds = speed_mps * tau_s + self.accel_start * tau_s**2 / 2 + jerk * tau_s**3 / 6
        return a, dv, ds


def plan_phases(speed_mps: float, manoeuvre: str, first_pass_m: float, last_pass_m: float,
                clear_m: float) -> list[Phase]:
    """Return the phases of a run: rest, start, cruise, manoeuvre, stop, rest.

    Parameters
    ----------
    speed_mps : float
        Cruise speed, m/s (> 0).
    manoeuvre : {"cruise", "accelerate", "weave"}
        "accelerate" ramps the acceleration linearly from 0 at 1 m before ``first_pass_m`` to
        ACCEL_PEAK at ``last_pass_m`` and holds it for 1 s; the others cruise.
    first_pass_m, last_pass_m : float
        Distances travelled (m) when the first and the last gear are over the gauges.
    clear_m : float
        Distance travelled (m) when every gear is clear of the gauges: braking starts there
        (or after the acceleration), so the passes happen at the intended speed.
    """
    phases = [Phase(REST_START_S, 0.0, 0.0), Phase(speed_mps / A_START, A_START, A_START)]
    start_m = speed_mps**2 / (2 * A_START)
    if manoeuvre == "accelerate":
        begin_m = first_pass_m - 1.0
        # ramp distance v T + peak T^2 / 6 = last_pass_m - begin_m, solved for T
        c = ACCEL_PEAK / 6
        ramp_s = (-speed_mps + math.sqrt(speed_mps**2 + 4 * c * (last_pass_m - begin_m))) / (2 * c)
        top = speed_mps + ACCEL_PEAK * ramp_s / 2 + ACCEL_PEAK * ACCEL_HOLD_S
        phases += [Phase((begin_m - start_m) / speed_mps, 0.0, 0.0),
                   Phase(ramp_s, 0.0, ACCEL_PEAK), Phase(ACCEL_HOLD_S, ACCEL_PEAK, ACCEL_PEAK),
                   Phase(top / A_STOP, -A_STOP, -A_STOP)]
    else:
        phases += [Phase((clear_m - start_m) / speed_mps, 0.0, 0.0),
                   Phase(speed_mps / A_STOP, -A_STOP, -A_STOP)]
    return phases + [Phase(REST_END_S, 0.0, 0.0)]


def motion(phases: list[Phase], t_s: np.ndarray):
    """Return distance (m), speed (m/s) and acceleration (m/s2) at times ``t_s`` (s)."""
    starts = np.concatenate([[0.0], np.cumsum([p.duration_s for p in phases])])
    v0, s0 = [0.0], [0.0]
    for p in phases:
        _, dv, ds = p.advance(v0[-1], p.duration_s)
        v0.append(v0[-1] + dv)
        s0.append(s0[-1] + ds)
    index = np.clip(np.searchsorted(starts, t_s, side="right") - 1, 0, len(phases) - 1)
    a, s, v = np.zeros_like(t_s), np.zeros_like(t_s), np.zeros_like(t_s)
    for i, p in enumerate(phases):
        sel = index == i
        ai, dv, ds = p.advance(v0[i], t_s[sel] - starts[i])
        a[sel], v[sel], s[sel] = ai, v0[i] + dv, s0[i] + ds
    v = np.maximum(v, 0.0)
    a[v == 0.0] = 0.0                       # at rest (and float round-off at the stop)
    return s, v, a


def _taper(p: np.ndarray, begin: float, full: float, end_full: float, end: float) -> np.ndarray:
    """Cosine-tapered window over track positions: 0 before ``begin``, 1 on [full, end_full]."""
    rise = np.clip((p - begin) / (full - begin), 0.0, 1.0)
    fall = np.clip((end - p) / (end - end_full), 0.0, 1.0)
    return 0.5 * (1 - np.cos(np.pi * rise)) * 0.5 * (1 - np.cos(np.pi * fall))


def weave_path(p_m: np.ndarray, speed_mps: float, wheelbase_m: float, cruise_m: tuple,
               passes_m: tuple) -> np.ndarray:
    """Lateral path offset (m, + left) over track positions ``p_m`` of the weaving run.

    The small weave (``WEAVE_SMALL``) spans the cruise stretch ``cruise_m``; the larger swing
    (``WEAVE_LARGE``, 1.5 wavelengths per wheelbase) peaks at + under the first pass and - under
    the second pass of ``passes_m`` (CoG distances, m). A sine path Y sin(k p) driven at speed v
    has lateral acceleration v^2 k^2 Y, which fixes Y from the wanted acceleration.
    """
    y = np.zeros_like(p_m)
    first, second = passes_m
    for (accel, waves), window, phase_at in (
            (WEAVE_SMALL, (cruise_m[0], cruise_m[0] + 2, cruise_m[1] - 2, cruise_m[1]), None),
            (WEAVE_LARGE, (first - 2.5, first - 0.5, second + 0.5, second + 2.5), first)):
        k = 2 * math.pi / (waves * wheelbase_m)
        amplitude = accel / (speed_mps**2 * k**2)
        shape = -np.cos(k * (p_m - phase_at)) if phase_at is not None else np.sin(k * p_m)
        y += amplitude * shape * _taper(p_m, *window)
    return y


# --------------------------------------------------------------------------- the run
@dataclass
class Run:
    """All signals of a synthesized run on the tick grid (SI), built by :func:`simulate`."""

    scenario: Scenario
    t_s: np.ndarray
    distance_m: np.ndarray
    speed_mps: np.ndarray
    specific_force: np.ndarray     # (n, 3) m/s2, REP 145, noise-free
    yaw_rate_radps: np.ndarray
    path_y_m: object               # callable: track position (m) -> lateral offset (m)
    draught_n: np.ndarray          # nominal (noise-free, no wander)
    hitch_down_n: np.ndarray
    inflation_pa: dict
    passes_s: dict = field(default_factory=dict)
    messages: list = field(default_factory=list)   # (tick, order, topic, rosbags message)
    truth: dict = field(default_factory=dict)
    east_m: np.ndarray | None = None              # body origin on the field (m), per tick
    north_m: np.ndarray | None = None
    yaw_rad: np.ndarray | None = None             # heading of travel, ENU (rad)


def monitor_model(config: Path, item: Scenario, parameters: dict) -> CompactionModel:
    """Build the monitor's CompactionModel (``parameters``: monitor.yaml names) for ``item``."""
    return build_model({**parameters, "vehicle_config": str(config / item.vehicle_config),
                        "soil_config": str(config / item.soil_config)})


def monitor_parameters(config: Path) -> dict:
    """Return the model and risk parameters of config/params/monitor.yaml."""
    from soilcomp_ros.bag.offline import monitor_params

    values = monitor_params(config / "params" / "monitor.yaml")
    keys = ("contact_model", "concentration_factor", "cone_index", "risk_classes",
            "contact_cell", "depth_step", "risk_min_depth")
    return {key: values[key] for key in keys}


def simulate(item: Scenario, config: Path, seed: int | None = None) -> Run:
    """Synthesize every message of a scenario and the truth behind the gauge readings.

    Parameters
    ----------
    item : Scenario
        The scenario.
    config : Path
        The config/ directory its files are relative to.
    seed : int, optional
        Replaces ``item.seed``.

    Returns
    -------
    Run
        Signals, the time-ordered messages (rosbags objects) and the truth record.
    """
    if seed is not None:
        item = dataclasses.replace(item, seed=seed)
    rng = np.random.default_rng(item.seed)
    vehicle = load_vehicle(config / item.vehicle_config)
    if item.pattern == "field_day":
        return _simulate_field(item, vehicle, rng)
    layout = load_gauge_layout(config / item.gauge_layout)
    along = layout.sites[0].along_track_m
    xs = [g.x_m for g in vehicle.gears]
    halves = [_half_length(g) for g in vehicle.gears]
    first_pass, last_pass = along - max(xs), along - min(xs)
    clear_m = along - min(x - h for x, h in zip(xs, halves, strict=True)) + PASS_MARGIN_M
    v_c = item.speed_kmh / 3.6
    phases = plan_phases(v_c, item.manoeuvre, first_pass, last_pass, clear_m)
    n = int(math.ceil(sum(p.duration_s for p in phases) * BASE_HZ)) + 1
    t = np.arange(n) / BASE_HZ
    s, v, ax = motion(phases, t)
    if item.manoeuvre == "weave":
        wheelbase = max(xs) - min(xs)
        cruise = (v_c**2 / (2 * A_START) + 1.0, clear_m)
        fine = np.arange(-5.0, clear_m + 10.0, 0.001)
        y_fine = weave_path(fine, v_c, wheelbase, cruise, (first_pass, last_pass))

        def path(p):
            return np.interp(p, fine, y_fine)

        heading = np.interp(s, fine, np.gradient(y_fine, fine))
        y_t = path(s)
        path_yaw = np.arctan(heading)
        ay = np.gradient(np.gradient(y_t, 1 / BASE_HZ), 1 / BASE_HZ)
        yaw = np.gradient(heading, 1 / BASE_HZ)
    else:
        def path(p):
            return np.zeros_like(np.asarray(p, dtype=float))

        ay, yaw = np.zeros(n), np.zeros(n)
        y_t, path_yaw = np.zeros(n), np.zeros(n)
    slope = math.radians(item.side_slope_deg)
    force = np.column_stack([ax, ay - G_MPS2 * math.sin(slope),
                             np.full(n, G_MPS2 * math.cos(slope))])
    engaged = np.clip(v / ENGAGE_SPEED_MPS, 0.0, 1.0)
    draught = item.draught_n * engaged
    inflation = {g.name: item.inflation_pa.get(g.name, g.inflation_pa)
                 for g in vehicle.gears if isinstance(g, Wheel)}
    run = Run(item, t, s, v, force, yaw, path, draught,
              item.hitch_down_n + item.tine_suction * draught, inflation)
    run.passes_s = {g.name: float(np.interp(along - g.x_m, s, t)) for g in vehicle.gears}
    run.east_m, run.north_m, run.yaw_rad = s, y_t, path_yaw       # straight east
    _sensor_messages(run, vehicle, rng, v_c)
    _gauge_messages(run, vehicle, layout, config, rng)
    _gnss_messages(run)
    run.messages.sort(key=lambda m: (m[0], m[1]))
    inject_faults(run, item.faults)
    return run


FIELD_PASS_M, FIELD_LEAD_IN_M = 50.0, 5.0
"""Length of a field-day pass, and the straight before the first (m)."""
FIELD_LANES_M = (0.0, 8.0, 1.65, 9.65, 0.0)
"""North offsets (m) of the passes in the order driven, east, west, east...: the third 1.65 m
beside the first (its right wheels 0.25 m inside the first's left wheel tracks: 1.9 m track
width), the fourth beside the second, the fifth on the first's track. Each headland turn is a
half circle to the left whose diameter is the offset between two passes (3.2-4.8 m radius)."""


def field_day_path(step_m: float = 0.01):
    """Return the field day's path every ``step_m`` of distance.

    Distance, east, north (m), ENU yaw (rad), curvature (1/m, + left) and whether the implement
    works (on the passes).
    """
    pieces = [(FIELD_LEAD_IN_M, 0.0, False)]
    for k, lane in enumerate(FIELD_LANES_M):
        pieces.append((FIELD_PASS_M, 0.0, True))
        if k + 1 < len(FIELD_LANES_M):
            radius = abs(FIELD_LANES_M[k + 1] - lane) / 2.0
            pieces.append((math.pi * radius, 1.0 / radius, False))
    lengths = [p[0] for p in pieces]
    s = np.arange(0.0, sum(lengths) + step_m / 2, step_m)
    which = np.minimum(np.searchsorted(np.cumsum(lengths), s, side="right"), len(pieces) - 1)
    curvature = np.array([p[1] for p in pieces])[which]
    working = np.array([p[2] for p in pieces])[which]
    yaw = np.concatenate([[0.0], np.cumsum((curvature[1:] + curvature[:-1]) / 2 * step_m)])
    mid = (yaw[1:] + yaw[:-1]) / 2
    east = np.concatenate([[0.0], np.cumsum(np.cos(mid) * step_m)]) - FIELD_LEAD_IN_M
    north = np.concatenate([[0.0], np.cumsum(np.sin(mid) * step_m)])
    return s, east, north, yaw, curvature, working


def _simulate_field(item: Scenario, vehicle, rng) -> Run:
    """Return the field day run: :func:`field_day_path` at the cruise speed, start to stop."""
    s_path, east, north, yaw_path, curvature, working = field_day_path()
    v_c = item.speed_kmh / 3.6
    start_m, stop_m = v_c**2 / (2 * A_START), v_c**2 / (2 * A_STOP)
    phases = [Phase(REST_START_S, 0.0, 0.0), Phase(v_c / A_START, A_START, A_START),
              Phase((s_path[-1] - start_m - stop_m) / v_c, 0.0, 0.0),
              Phase(v_c / A_STOP, -A_STOP, -A_STOP), Phase(REST_END_S, 0.0, 0.0)]
    n = int(math.ceil(sum(p.duration_s for p in phases) * BASE_HZ)) + 1
    t = np.arange(n) / BASE_HZ
    s, v, ax = motion(phases, t)
    s = np.minimum(s, s_path[-1])
    k = np.interp(s, s_path, curvature)
    force = np.column_stack([ax, v**2 * k, np.full(n, G_MPS2)])
    draught = item.draught_n * np.clip(v / ENGAGE_SPEED_MPS, 0.0, 1.0) * \
        np.interp(s, s_path, working.astype(float))
    inflation = {g.name: item.inflation_pa.get(g.name, g.inflation_pa)
                 for g in vehicle.gears if isinstance(g, Wheel)}
    run = Run(item, t, s, v, force, v * k, lambda p: np.zeros_like(np.asarray(p, float)),
              draught, item.hitch_down_n + item.tine_suction * draught, inflation)
    run.east_m, run.north_m = np.interp(s, s_path, east), np.interp(s, s_path, north)
    run.yaw_rad = np.interp(s, s_path, yaw_path)
    _sensor_messages(run, vehicle, rng, v_c)
    _gnss_messages(run)
    run.messages.sort(key=lambda m: (m[0], m[1]))
    return run


def _gnss_messages(run: Run) -> None:
    """Fix and heading messages of a scenario with ``gnss`` (see the module docstring)."""
    item = run.scenario
    if not item.gnss:
        return
    from pyproj import Transformer

    from soilcomp_ros.mapping.projection import FieldProjection, crs_metres, utm_crs

    rng = np.random.default_rng([item.seed, GNSS_SEED_STREAM])
    crs = utm_crs(*FIELD_ORIGIN_DEG)
    e0, n0 = crs_metres(crs, *FIELD_ORIGIN_DEG)
    convergence = FieldProjection(crs, (e0, n0)).convergence_rad   # the path is on the grid
    n = run.t_s.size
    out = np.zeros(n, bool)
    if item.outage_s:
        out = (run.t_s >= item.outage_s[0]) & (run.t_s < item.outage_s[1])
    ticks = _ticks(FIX, n)
    ticks = ticks[~out[ticks]]
    noise = rng.normal(0.0, FIX_NOISE_M, (ticks.size, 2))
    lon, lat = Transformer.from_crs(crs, "EPSG:4326", always_xy=True).transform(
        e0 + run.east_m[ticks] + noise[:, 0], n0 + run.north_m[ticks] + noise[:, 1])
    for i, la, lo in zip(ticks, lat, lon, strict=True):
        run.messages.append((int(i), 5, FIX, (float(la), float(lo))))
    fast = run.speed_mps >= HEADING_MIN_SPEED_MPS
    held = np.maximum.accumulate(np.where(fast, np.arange(n), 0))   # last tick moving
    ticks = _ticks(HEADING, n)
    ticks = ticks[np.maximum.accumulate(fast)[ticks] & ~out[ticks]]
    yaw = run.yaw_rad[held[ticks]] - convergence + rng.normal(0.0, HEADING_NOISE_RAD,
                                                              ticks.size)
    for i, y in zip(ticks, yaw, strict=True):
        run.messages.append((int(i), 6, HEADING, float((y + math.pi) % (2 * math.pi) - math.pi)))


def inject_faults(run: Run, faults) -> None:
    """Put the scenario's sensor faults into ``run.messages`` (and list them in the truth).

    ``imu_nan``: every IMU sample of [t, t + duration) reads NaN on all axes; ``tire_glitch``:
    the gear's first tire-pressure frame from t reads ``absolute_pa``; ``hitch_back``: the first
    hitch sample from t is stamped ``shift_s`` earlier (its log time stays); ``gauge_dies``: the
    scans from t leave the gauge out.
    """
    nan3 = np.full(3, math.nan)
    done = set()
    for k, (tick, order, topic, payload, *shift) in enumerate(run.messages):
        t = tick / BASE_HZ
        for i, (kind, start, *args) in enumerate(faults):
            if t < start or (kind in ("tire_glitch", "hitch_back") and i in done):
                continue
            if kind == "imu_nan" and topic == IMU and t < start + args[0]:
                payload = (nan3, payload[1])
            elif kind == "tire_glitch" and topic == TIRES and payload[0] == args[0]:
                payload, _ = (payload[0], float(args[1])), done.add(i)
            elif kind == "hitch_back" and topic == HITCH:
                shift, _ = [-round(args[0] * NS)], done.add(i)
            elif kind == "gauge_dies" and topic == GAUGES:
                payload = (payload[0], [r for r in payload[1] if r[0].gauge_id != args[0]])
        run.messages[k] = (tick, order, topic, payload, *shift)
    run.truth["faults"] = [list(f) for f in faults]


def _ticks(topic: str, n: int, extra_offset: int = 0) -> np.ndarray:
    _, period, offset, _ = STREAMS[topic]
    return np.arange(offset + extra_offset, n, period)


def _sensor_messages(run: Run, vehicle, rng, v_c: float) -> None:
    """IMU, ground speed, hitch force and tire pressure messages, with noise."""
    n = run.t_s.size
    moving = np.clip(run.speed_mps / v_c, 0.0, 1.0)
    bounce = BOUNCE[0] * np.sin(2 * np.pi * BOUNCE[1] * run.t_s + rng.uniform(0, 2 * np.pi))
    run.truth["bounce_mps2"] = bounce * moving
    accel = run.specific_force + np.column_stack([np.zeros(n), np.zeros(n), bounce * moving])
    accel = accel + rng.normal(0.0, IMU_NOISE, size=(n, 3))
    rates = rng.normal(0.0, GYRO_NOISE, size=(n, 3))
    rates[:, 2] += run.yaw_rate_radps
    for i in _ticks(IMU, n):
        run.messages.append((int(i), 0, IMU, (accel[i], rates[i])))
    speed = np.maximum(run.speed_mps + rng.normal(0.0, SPEED_NOISE_MPS, n), 0.0)
    speed[run.speed_mps == 0.0] = 0.0          # a standing GNSS box reads 0
    for i in _ticks(SPEED, n):
        run.messages.append((int(i), 1, SPEED, speed[i]))
    wander = 1.0 + DRAUGHT_WANDER[0] * np.sin(2 * np.pi * DRAUGHT_WANDER[1] * run.t_s
                                              + rng.uniform(0, 2 * np.pi))
    wander += rng.normal(0.0, 0.03, n)
    draught_true = run.draught_n * wander
    down_true = run.hitch_down_n + run.scenario.tine_suction * (draught_true - run.draught_n)
    run.truth["draught_n"], run.truth["hitch_down_n"] = draught_true, down_true
    noise = rng.normal(0.0, HITCH_NOISE_N, size=(n, 2))
    for i in _ticks(HITCH, n):
        run.messages.append((int(i), 2, HITCH, (-(draught_true[i] + noise[i, 0]),
                                                -(down_true[i] + noise[i, 1]))))
    for k, (gear, pressure) in enumerate(run.inflation_pa.items()):
        ticks = _ticks(TIRES, n, TIRE_STAGGER_TICKS * k)
        read = pressure + rng.normal(0.0, TPMS_NOISE_PA, ticks.size)
        read = np.round(read / TPMS_LSB_PA) * TPMS_LSB_PA + STANDARD_ATMOSPHERE_PA
        for i, value in zip(ticks, read, strict=True):
            run.messages.append((int(i), 3, TIRES, (gear, float(value))))


def truth_model(vehicle, soil) -> CompactionModel:
    """Return the physics core on the field's TRUE soil (TRUTH_* constants)."""
    field_soil = dataclasses.replace(soil, kc=soil.kc * TRUTH_BEKKER_FACTOR,
                                     kphi=soil.kphi * TRUTH_BEKKER_FACTOR,
                                     concentration_factor=TRUTH_CONCENTRATION)
    return CompactionModel(vehicle, field_soil, wheel_cell_m=0.02)


def _gauge_messages(run: Run, vehicle, layout, config: Path, rng) -> None:
    """Earth-pressure messages: truth stress -> eq. 22 frequency -> bridge stress."""
    n, sites = run.t_s.size, layout.sites
    m = len(sites)
    gauges = {
        "action_factor": rng.uniform(*ACTION_FACTOR, m),
        "lateral_error_m": np.clip(rng.normal(0, LATERAL_ERROR_M, m), -2 * LATERAL_ERROR_M,
                                   2 * LATERAL_ERROR_M),
        "depth_error_m": np.clip(rng.normal(0, DEPTH_ERROR_M, m), -2 * DEPTH_ERROR_M,
                                 2 * DEPTH_ERROR_M),
        "along_error_m": np.clip(rng.normal(0, ALONG_ERROR_M, m), -2 * ALONG_ERROR_M,
                                 2 * ALONG_ERROR_M),
        "zero_offset_pa": np.clip(rng.normal(0, ZERO_OFFSET_PA, m), -2 * ZERO_OFFSET_PA,
                                  2 * ZERO_OFFSET_PA),
        "kt_factor": rng.uniform(*KT_FACTOR, m),
    }
    start_error = float(np.clip(rng.normal(0, START_ERROR_M), -2 * START_ERROR_M,
                                2 * START_ERROR_M))
    run.truth["start_error_m"] = round(start_error, 4)
    phases = rng.uniform(0, 2 * np.pi, len(vehicle.gears))
    ticks = _ticks(GAUGES, n)
    t = run.t_s[ticks]
    stress = _true_stress(run, vehicle, layout, config, gauges, ticks, phases, start_error)
    # a gauge buried e farther along is reached e / v later
    delay = gauges["along_error_m"][None, :] / np.maximum(run.speed_mps[ticks], 0.1)[:, None]
    stress = np.column_stack([np.interp(t - delay[:, j], t, stress[:, j])
                              for j in range(m)])
    keep = math.exp(-(t[1] - t[0]) / RESPONSE_LAG_S)
    stress = lfilter([1.0 - keep], [1.0, -keep], stress, axis=0)
    speed_kmh = run.speed_mps[ticks] * 3.6
    speed_effect = 1.0 - SPEED_EFFECT_PER_KMH * np.maximum(speed_kmh - 3.0, 0.0)
    a, b, c, rise = SOIL_TEMPERATURE
    duration = run.t_s[-1]
    records = []
    for j, site in enumerate(sites):
        cal = site.calibration
        z = cal.depth_m
        temperature = a + b * math.exp(-z / c) + rise * math.exp(-z / c) * t / duration
        measured = (gauges["action_factor"][j] * speed_effect * stress[:, j]
                    + gauges["zero_offset_pa"][j])
        field_cal = dataclasses.replace(cal, kt_pa_per_degc=cal.kt_pa_per_degc
                                        * gauges["kt_factor"][j])
        frequency = gauge_frequency(field_cal, measured, temperature)
        frequency = frequency + rng.normal(0.0, FREQUENCY_NOISE_HZ, frequency.size)
        frequency = np.round(frequency / FREQUENCY_LSB_HZ) * FREQUENCY_LSB_HZ
        read_t = temperature + rng.normal(0.0, TEMPERATURE_NOISE_C, t.size)
        read_t = np.round(read_t / TEMPERATURE_LSB_C) * TEMPERATURE_LSB_C
        published = gauge_stress(cal, frequency, read_t)
        records.append((frequency, read_t, published))
    for k, i in enumerate(ticks):
        scan = [(site.calibration, *(float(r[k]) for r in records[j][::-1]))
                for j, site in enumerate(sites)]
        run.messages.append((int(i), 4, GAUGES, (layout.name, scan)))
    run.truth["gauges"] = {
        site.calibration.gauge_id: {
            **{key: round(float(values[j]), 4 if key != "zero_offset_pa" else 1)
               for key, values in gauges.items()},
            "peak_true_stress_pa": round(float(stress[:, j].max()), 1),
            "peak_published_stress_pa": round(float(records[j][2].max()), 1)}
        for j, site in enumerate(sites)}


def _half_length(gear) -> float:
    """Half the length of a track (m), 0 for a wheel."""
    return gear.length_m / 2 if isinstance(gear, Track) else 0.0


def _true_stress(run: Run, vehicle, layout, config: Path, gauges: dict, ticks: np.ndarray,
                 phases: np.ndarray, start_error_m: float) -> np.ndarray:
    """Return the true vertical stress at the gauges' true positions per gauge tick, Pa (n, m).

    The loads are the physics core's for the true readings (draught wander and body bounce
    included) times the unmeasured fluctuation ``LOAD_FLUCTUATION``; the patches are those of
    :func:`truth_model`; each gear within ``GAUGE_WINDOW_M`` (plus half its length) along the
    track and 1 m across adds its Frohlich stress (seed 000 eq. 14) at the gauge's true depth
    and lateral offset (placement error, and the weave's path offset at the gear), with the
    vehicle ``start_error_m`` (m) farther along than its odometer says.
    """
    model = truth_model(vehicle, load_soil(config / run.scenario.soil_config))
    truth, sites = run.truth, layout.sites
    depth = np.array([s.calibration.depth_m for s in sites]) + gauges["depth_error_m"]
    body_y = (vehicle.gear(layout.gear).y_m + gauges["lateral_error_m"]
              + np.array([s.calibration.lateral_m for s in sites]))
    along = sites[0].along_track_m           # load_gauge_layout: one cross-section
    gear_x = np.array([g.x_m for g in vehicle.gears])
    reach = GAUGE_WINDOW_M + np.array([_half_length(g) for g in vehicle.gears])
    across = np.array([np.min(np.abs(body_y - g.y_m)) < 1.0 for g in vehicle.gears])
    diagonal = np.arange(len(sites))
    stress = np.zeros((ticks.size, len(sites)))
    for k, i in enumerate(ticks):
        travelled = run.distance_m[i] + start_error_m
        dx = along - (travelled + gear_x)
        near = np.flatnonzero((np.abs(dx) <= reach) & across)
        if near.size == 0:
            continue
        force = run.specific_force[i]
        readings = Readings(
            speed_mps=float(run.speed_mps[i]), accel_x_mps2=float(force[0]),
            accel_y_mps2=float(force[1]),
            accel_z_mps2=float(force[2] + truth["bounce_mps2"][i] - G_MPS2),
            drawbar_force_n=float(truth["draught_n"][i]),
            drawbar_vertical_n=float(truth["hitch_down_n"][i]), inflation_pa=run.inflation_pa)
        loads = model.loads(readings)
        factor = 1.0 + LOAD_FLUCTUATION * np.sin(
            2 * np.pi * LOAD_FLUCTUATION_HZ * run.t_s[i] + phases)
        patches = model.patches(loads.total_n * factor, loads.lateral_shift_m,
                                loads.longitudinal_shift_m, run.inflation_pa)
        for g in near:
            gear = vehicle.gears[g]
            lateral = body_y - gear.y_m - float(run.path_y_m(travelled + gear.x_m))
            profile = patch_profile(patches[g], depth, lateral, model.concentration_factor,
                                    "truth", plane_x_m=float(dx[g]))
            stress[k] += profile.vertical_pa[diagonal, diagonal]
    return stress


# --------------------------------------------------------------------------- expected risk
def expected_risk(run: Run, model: CompactionModel, period_ticks: int = 10) -> dict:
    """Risk of the monitor's model on the nominal (noise-free) inputs, every 0.1 s.

    Parameters
    ----------
    run : Run
        The run (its nominal speed, specific force, draught, hitch force and inflation).
    model : CompactionModel
        The monitor's model (:func:`monitor_model`).
    period_ticks : int
        Sampling period in ticks (10: the dynamics node's 10 Hz publish rate).

    Returns
    -------
    dict
        ``expected_risk`` (worst overall level), ``expected_risk_per_gear`` (worst level per
        gear), ``expected_worst_ratio`` (largest overall stress / Pc), ``risk_class_margin``
        (relative distance of that ratio to the nearest class bound) and
        ``expected_risk_fraction`` (share of samples at each overall level).
    """
    levels, ratios, per_gear, seen = [], [], {}, {}
    for i in range(0, run.t_s.size, period_ticks):
        force = run.specific_force[i]
        values = (float(run.speed_mps[i]), float(force[0]), float(force[1]),
                  float(force[2] - G_MPS2), float(run.draught_n[i]), float(run.hitch_down_n[i]))
        risk = seen.get(values)
        if risk is None:             # rest and cruise repeat the same nominal inputs
            risk = seen[values] = model.evaluate(Readings(*values,
                                                          inflation_pa=run.inflation_pa)).risk
        levels.append(int(risk.overall.level))
        ratios.append(risk.overall.worst_ratio)
        for gear, assessment in risk.per_gear.items():
            per_gear[gear] = max(per_gear.get(gear, 0), int(assessment.level))
    worst = max(ratios)
    classes = model.risk_classes
    bounds = np.asarray((RISK_CLASSES[classes] if isinstance(classes, str) else classes).bounds)
    levels = np.array(levels)
    return {
        "expected_risk": RISK_NAMES[RiskLevel(levels.max())],
        "expected_risk_per_gear": {g: RISK_NAMES[RiskLevel(v)] for g, v in per_gear.items()},
        "expected_worst_ratio": round(float(worst), 4),
        "risk_class_margin": round(float(np.min(np.abs(worst - bounds) / bounds)), 4),
        "expected_risk_fraction": {name: round(float(np.mean(levels == int(level))), 4)
                                   for level, name in RISK_NAMES.items()},
    }


# --------------------------------------------------------------------------- writing
def _stamp(types, stamp_ns: int):
    return types["builtin_interfaces/msg/Time"](sec=stamp_ns // NS, nanosec=stamp_ns % NS)


def to_message(types, topic: str, payload, stamp_ns: int):
    """Build the rosbags message of one synthesized sample of ``topic`` stamped ``stamp_ns``."""
    msgtype, _, _, frame = STREAMS[topic]
    header = types["std_msgs/msg/Header"]
    vector, cls = types["geometry_msgs/msg/Vector3"], types[msgtype]
    stamp = _stamp(types, stamp_ns)
    if topic == IMU:
        accel, rates = payload
        unknown = np.zeros(9)
        unknown[0] = -1.0
        return cls(header=header(stamp=stamp, frame_id=frame),
                   orientation=types["geometry_msgs/msg/Quaternion"](x=0.0, y=0.0, z=0.0, w=1.0),
                   orientation_covariance=unknown,
                   angular_velocity=vector(x=rates[0], y=rates[1], z=rates[2]),
                   angular_velocity_covariance=np.zeros(9),
                   linear_acceleration=vector(x=accel[0], y=accel[1], z=accel[2]),
                   linear_acceleration_covariance=np.zeros(9))
    if topic == SPEED:
        zero = vector(x=0.0, y=0.0, z=0.0)
        return cls(header=header(stamp=stamp, frame_id=frame), twist=types[
            "geometry_msgs/msg/Twist"](linear=vector(x=float(payload), y=0.0, z=0.0),
                                       angular=zero))
    if topic == HITCH:
        fx, fz = payload
        return cls(header=header(stamp=stamp, frame_id=frame), wrench=types[
            "geometry_msgs/msg/Wrench"](force=vector(x=float(fx), y=0.0, z=float(fz)),
                                        torque=vector(x=0.0, y=0.0, z=0.0)))
    if topic == TIRES:
        gear, absolute = payload
        return cls(header=header(stamp=stamp, frame_id=gear), fluid_pressure=absolute,
                   variance=0.0)
    if topic == FIX:
        latitude, longitude = payload
        variance = FIX_NOISE_M**2
        return cls(header=header(stamp=stamp, frame_id=frame),
                   status=types["sensor_msgs/msg/NavSatStatus"](status=2, service=1),
                   latitude=latitude, longitude=longitude, altitude=150.0,
                   position_covariance=np.diag([variance, variance, 4 * variance]).ravel(),
                   position_covariance_type=1)
    if topic == HEADING:
        return cls(header=header(stamp=stamp, frame_id=frame),
                   quaternion=types["geometry_msgs/msg/Quaternion"](
                       x=0.0, y=0.0, z=math.sin(payload / 2), w=math.cos(payload / 2)))
    layout_name, scan = payload
    cals, stress, temperature, frequency = zip(*scan, strict=True)
    return cls(header=header(stamp=stamp, frame_id=layout_name),
               gauge_ids=[c.gauge_id for c in cals],
               depths=np.array([c.depth_m for c in cals]),
               lateral_offsets=np.array([c.lateral_m for c in cals]),
               stress=np.array(stress), frequency=np.array(frequency),
               temperature=np.array(temperature))


def write_bag(run: Run, path: Path, store=None) -> dict[str, int]:
    """Write ``run``'s messages as the rosbag2 ``path`` (replaced if it exists); return counts.

    Log time = header stamp = ``START_NS`` + tick / ``BASE_HZ``, but for a message a fault
    stamped earlier (:func:`inject_faults`).
    """
    store = store or build_typestore()
    if path.exists():
        shutil.rmtree(path)
    writer = BagWriter(path, compression="zstd", split_s=math.inf, flush_s=None)
    topics = [t for t in STREAMS if any(m[2] == t for m in run.messages)]
    for topic in topics:
        msgtype = STREAMS[topic][0]
        writer.add_topic(TopicInfo(topic, msgtype, *message_definition(store, msgtype), [QOS]))
    try:
        for tick, _, topic, payload, *shift in run.messages:
            stamp = START_NS + tick * (NS // BASE_HZ)
            msg = to_message(store.types, topic, payload, stamp + sum(shift))
            writer.write(topic, stamp, bytes(store.serialize_cdr(msg, STREAMS[topic][0])))
    finally:
        writer.close()
    return {topic: count for topic, count in writer.counts.items() if count}


def scenario_record(run: Run, counts: dict, parameters: dict, risk: dict) -> dict:
    """Return the content of ``scenario.yaml`` (format 1) for a written bag.

    Keys: ``format``, ``name``, ``description``, ``synthesized`` (true), ``generator``,
    ``seed``, ``vehicle_config``, ``soil_config``, ``gauge_layout`` (relative to config/, the
    monitor's parameter names), ``parameters`` (the monitor model parameters the expected risk
    was computed with), ``start_time_ns``, ``duration_s``, ``cruise_speed_mps``,
    ``distance_m``, ``gauge_passes_s`` (time from the start when each gear's centre is over the
    gauges), ``inputs`` (mean draught and downward hitch force while working, N; inflation per
    tire, Pa; side slope, deg; manoeuvre), the ``expected_*`` risk keys of
    :func:`expected_risk`, ``truth`` (the perturbations, per gauge too) and ``topics``
    (topic -> type, count, rate_hz; tire pressure: rate per tire).
    """
    item = run.scenario
    working = run.speed_mps > 0.5 * item.speed_kmh / 3.6
    command = f"python -m soilcomp_ros.bag.synthesize --out bags/ --only {item.name}"
    if item.seed != scenario(item.name).seed:
        command += f" --seed {item.seed}"
    rates = {IMU: 100.0, SPEED: 10.0, HITCH: 10.0, TIRES: 1.0, GAUGES: 25.0, FIX: 10.0,
             HEADING: 10.0}
    return {
        "format": 1,
        "name": item.name,
        "description": item.description,
        "synthesized": True,
        "generator": command,
        "seed": item.seed,
        "vehicle_config": item.vehicle_config,
        "soil_config": item.soil_config,
        "gauge_layout": item.gauge_layout,
        "parameters": parameters,
        "start_time_ns": START_NS,
        "duration_s": round(float(run.t_s[-1]), 2),
        "cruise_speed_mps": round(item.speed_kmh / 3.6, 4),
        "distance_m": round(float(run.distance_m[-1]), 3),
        "gauge_passes_s": {g: round(t, 3) for g, t in run.passes_s.items()},
        "inputs": {
            "draught_n": round(float(np.mean(run.draught_n[working])), 1),
            "hitch_down_n": round(float(np.mean(run.hitch_down_n[working])), 1),
            "inflation_pa": {g: float(p) for g, p in run.inflation_pa.items()},
            "side_slope_deg": item.side_slope_deg,
            "manoeuvre": item.manoeuvre,
        },
        **risk,
        "truth": {
            "concentration_factor": TRUTH_CONCENTRATION,
            "bekker_factor": TRUTH_BEKKER_FACTOR,
            "speed_effect_per_kmh": SPEED_EFFECT_PER_KMH,
            "load_fluctuation": LOAD_FLUCTUATION,
            "response_lag_s": RESPONSE_LAG_S,
            "start_error_m": run.truth.get("start_error_m", 0.0),
            "gauges": run.truth.get("gauges", {}),
            "faults": run.truth.get("faults", []),
        },
        "topics": {topic: {"type": STREAMS[topic][0], "count": count,
                           "rate_hz": rates[topic]} for topic, count in counts.items()},
    }


def synthesize(item: Scenario, out: Path, config: Path, seed: int | None = None) -> dict:
    """Simulate ``item``, write ``out/<name>/`` (bag and scenario.yaml); return the record."""
    run = simulate(item, config, seed)
    bag = out / run.scenario.name
    scenario_file = bag / "scenario.yaml"
    counts = write_bag(run, bag)
    parameters = monitor_parameters(config)
    risk = expected_risk(run, monitor_model(config, run.scenario, parameters))
    record = scenario_record(run, counts, parameters, risk)
    scenario_file.write_text(yaml.safe_dump(record, sort_keys=False, width=96), "utf8")
    return record


def main(argv=None) -> int:
    """Write the bundled bags (``--help`` for the options)."""
    parser = argparse.ArgumentParser(
        prog="python -m soilcomp_ros.bag.synthesize",
        description="Write the synthesized field bags of the papers' scenarios (rosbag2 MCAP "
                    "and scenario.yaml per scenario). Seeded: the same seed gives the same "
                    "bytes.", epilog="scenarios: " + ", ".join(SCENARIO_NAMES))
    parser.add_argument("--out", type=Path, default=Path("bags"),
                        help="directory of the bags (default: bags)")
    parser.add_argument("--only", action="append", choices=SCENARIO_NAMES, metavar="NAME",
                        help="write only this scenario (repeatable)")
    parser.add_argument("--seed", type=int, help="replace the scenarios' own seeds")
    parser.add_argument("--config", type=Path, default=None,
                        help="config directory (default: the package's config/)")
    parser.add_argument("--list", action="store_true", help="list the scenarios and exit")
    args = parser.parse_args(argv)
    if args.list:
        for item in SCENARIOS:
            print(f"{item.name}\tseed {item.seed}\t{item.description}")
        return 0
    config = args.config or default_config_dir()
    for name in args.only or SCENARIO_NAMES:
        record = synthesize(scenario(name), args.out, config, args.seed)
        size = sum(f.stat().st_size for f in (args.out / name).iterdir())
        counts = " ".join(f"{t}={v['count']}" for t, v in record["topics"].items())
        print(f"{name}: {record['duration_s']:.1f} s, {size / 1e6:.2f} MB, expected "
              f"{record['expected_risk']} (ratio {record['expected_worst_ratio']}), {counts}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
