"""Odometer and GaugePredictor: distance along the track and stress at the buried gauges."""
import math

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from soilcomp_ros.graph import resolve_config
from soilcomp_ros.physics.gauge import load_gauge_layout
from soilcomp_ros.physics.loads import Readings
from soilcomp_ros.physics.stress import point_stress
from soilcomp_ros.pipeline.gauges import GaugePredictor, Odometer
from soilcomp_ros.pipeline.params import MODEL_PARAMS, build_model

MODEL = build_model({p.name: p.default for p in MODEL_PARAMS})
LAYOUT = load_gauge_layout(resolve_config("fields/seed000_gauges.yaml"))
LOADS = MODEL.loads(Readings(speed_mps=1.0, drawbar_force_n=12e3,
                             inflation_pa={g.name: g.inflation_pa for g in MODEL.vehicle.gears}))
INPUTS = (LOADS.total_n, LOADS.lateral_shift_m, LOADS.longitudinal_shift_m,
          {g.name: g.inflation_pa for g in MODEL.vehicle.gears})
PATCHES = MODEL.patches(*INPUTS)
MID20 = next(s for s in LAYOUT.sites if s.calibration.gauge_id == "gauge_20cm_mid")


def test_odometer_integrates_by_the_trapezoid_rule_and_ignores_steps_back():
    o = Odometer()
    assert math.isnan(o.at(0.0))
    o.add(0.0, 1.0)
    o.add(1.0, 3.0)                        # 2 m: the mean of 1 and 3 m/s over 1 s
    o.add(0.5, 100.0)                      # out of order: ignored
    assert o.distance_m == pytest.approx(2.0)
    assert o.at(1.5) == pytest.approx(3.5)                     # extrapolated at 3 m/s
    assert o.at(0.5) == pytest.approx(1.0)                     # interpolated in the history
    assert o.at(-5.0) == 0.0                                   # before the history: its start


@settings(max_examples=40, deadline=None)
@given(speed=st.floats(0.0, 15.0), dt=st.floats(0.01, 0.5), n=st.integers(2, 50),
       t=st.floats(0.0, 1.0))
def test_odometer_at_constant_speed_is_speed_times_time(speed, dt, n, t):
    o = Odometer()
    for k in range(n):
        o.add(k * dt, speed)
    query = t * (n - 1) * dt
    assert o.at(query) == pytest.approx(speed * query, rel=1e-9, abs=1e-9)


def test_predictor_refuses_a_layout_for_another_vehicle():
    other = type(LAYOUT)(LAYOUT.name, "left_track", LAYOUT.sites)
    with pytest.raises(ValueError, match="gear 'left_track' is not a running gear"):
        GaugePredictor(MODEL, other)


def predictor_at(distance_m):
    """Return a predictor whose vehicle stands ``distance_m`` along the track at t = 0."""
    p = GaugePredictor(MODEL, LAYOUT, window_m=2.0)
    assert p.set_patches(PATCHES, stamp_s=0.0) == []
    assert p.speed(-1.0, distance_m) == [] and p.speed(0.0, distance_m) == []   # 1 s at d m/s
    assert p.odometer.at(0.0) == pytest.approx(distance_m)
    return p


def test_prediction_is_the_frohlich_sum_of_the_gears_near_the_gauge():
    rear = MODEL.vehicle.gears[0]                 # rear_left: the gauges' gear (x = -1.1 m)
    p = predictor_at(MID20.along_track_m - rear.x_m)          # rear axle over the gauge
    patches = PATCHES
    v = MODEL.concentration_factor
    own = point_stress(patches[0], 0.0, 0.0, 0.2, v)[0]
    across = point_stress(patches[1], 0.0, 1.9, 0.2, v)[0]   # rear_right, 1.9 m to the side
    got = p.predict("gauge_20cm_mid", 0.0, 0.2, 0.0)
    assert got == pytest.approx(own + across, rel=1e-12)
    assert 50e3 < own < 300e3 and 0 < across < 1e-3 * own   # a loaded 480/80R46, 20 cm down
    # the front axle (2.85 m ahead) is out of the 2 m window
    assert abs(MODEL.vehicle.gears[2].x_m - rear.x_m) > p.window_m


def test_no_prediction_far_from_the_gauges_or_without_loads():
    assert math.isnan(predictor_at(0.0).predict("gauge_20cm_mid", 0.0, 0.2, 0.0))
    p = GaugePredictor(MODEL, LAYOUT)
    p.odometer.add(0.0, 0.0)
    assert math.isnan(p.predict("gauge_20cm_mid", 0.0, 0.2, 0.0))
    with pytest.raises(KeyError):
        p.reading("gauge_1m_nowhere", 0.0, 1.0, 0.0, 1e4)


def events_for_a_pass():
    """Speed, patches and gauge readings of a pass over the gauges, in stamp order."""
    events = []
    for k in range(0, 60):                         # speed 10 Hz at 10 m/s, 31 m at 3.1 s
        events.append(("speed", 0.1 * k + 0.05, 10.0))
    for k in range(0, 60):
        events.append(("patches", 0.1 * k, None))
    for k in range(0, 150):
        events.append(("gauge", 0.04 * k + 0.01, MID20.calibration.gauge_id))
    return sorted(events, key=lambda e: e[1])


def replay(order):
    p = GaugePredictor(MODEL, LAYOUT)
    out = []
    for kind, stamp_s, value in order:
        if kind == "speed":
            out += p.speed(stamp_s, value)
        elif kind == "patches":
            out += p.set_patches(PATCHES, stamp_s=stamp_s)
        else:
            out += p.reading(value, stamp_s, 0.2, 0.0, 5e4)
    return {c.stamp_s: c.predicted_pa for c in out}


def test_a_pass_gives_a_stress_peak_at_the_gauge():
    result = replay(events_for_a_pass())
    stamps = sorted(t for t, v in result.items() if not math.isnan(v))
    assert stamps and all(0.7 * 3.1 < t < 1.3 * 3.6 for t in stamps)
    peak = max(stamps, key=lambda t: result[t])
    # the odometer starts at the first speed sample (0.05 s); the rear axle is 1.1 m behind
    # the body origin, so it is over the gauge at 31.1 m
    assert peak == pytest.approx(0.05 + (MID20.along_track_m - MODEL.vehicle.gears[0].x_m)
                                 / 10.0, abs=0.025)


@settings(max_examples=15, deadline=None)
@given(st.data())
def test_comparisons_do_not_depend_on_the_arrival_order_of_the_topics(data):
    """Each topic keeps its own order; how the three interleave is up to the executor."""
    events = events_for_a_pass()
    streams = {kind: [e for e in events if e[0] == kind] for kind in ("speed", "patches", "gauge")}
    order = []
    while any(streams.values()):
        kind = data.draw(st.sampled_from([k for k, v in streams.items() if v]))
        order.append(streams[kind].pop(0))
    reference = replay(events)
    shuffled = replay(order)
    done = set(reference) & set(shuffled)            # the last readings may still wait
    assert len(done) >= len(reference) - 3
    for t in done:
        assert shuffled[t] == pytest.approx(reference[t], rel=1e-12, nan_ok=True)


def test_readings_waiting_too_long_are_dropped_oldest_first(monkeypatch):
    import soilcomp_ros.pipeline.gauges as gauges

    monkeypatch.setattr(gauges, "PENDING_LIMIT", 5)
    p = GaugePredictor(MODEL, LAYOUT)
    for k in range(8):                       # no speed yet: every reading waits
        assert p.reading("gauge_20cm_mid", 0.1 * k, 0.2, 0.0, 5e4) == []
    assert p.dropped == 3
    done = p.set_patches(PATCHES, stamp_s=1.0) + p.speed(0.0, 1.0) + p.speed(1.0, 1.0)
    assert sorted(round(c.stamp_s, 1) for c in done) == [0.3, 0.4, 0.5, 0.6, 0.7]
