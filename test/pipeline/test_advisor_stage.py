"""The advisor stage: when advice is due, what it takes from speed, hitch and moisture."""
import math
from types import SimpleNamespace

import numpy as np
import pytest

from soilcomp_ros.physics.advice import Advisor, OperatingPoint
from soilcomp_ros.physics.loads import Readings
from soilcomp_ros.physics.risk import RiskLevel
from soilcomp_ros.pipeline.advisor import AdviceStage, point_from_estimate, worst_sample
from soilcomp_ros.pipeline.chain import Estimate
from soilcomp_ros.pipeline.params import build_model, defaults

KMH = 1 / 3.6


@pytest.fixture(scope="module")
def model():
    return build_model(defaults("advisor"))


def header(t_s):
    sec = math.floor(t_s)
    return SimpleNamespace(stamp=SimpleNamespace(sec=sec, nanosec=round((t_s - sec) * 1e9)))


def speed_msg(t_s, mps):
    return SimpleNamespace(header=header(t_s), twist=SimpleNamespace(
        linear=SimpleNamespace(x=mps)))


def hitch_msg(t_s, pull_n, down_n):
    return SimpleNamespace(header=header(t_s), wrench=SimpleNamespace(
        force=SimpleNamespace(x=-pull_n, z=-down_n)))


def estimate(model, t_s, readings):
    loads, patches = model.loads_and_patches(readings)
    return Estimate(t_s, loads, patches, readings.inflation_pa)


WORKING = Readings(speed_mps=3 * KMH, drawbar_force_n=25.8e3, drawbar_vertical_n=5.16e3)


def fed(model, **kwargs):
    stage = AdviceStage(model, "terranimo", 0.3, **kwargs)
    stage.speed(speed_msg(0.0, 3 * KMH))
    stage.hitch(hitch_msg(0.0, 25.8e3, 5.16e3))
    return stage


def test_the_stage_advises_as_the_advisor_with_its_speed_and_hitch_load(model):
    stage = fed(model)
    sample = stage.estimate(estimate(model, 0.1, WORKING))
    assert sample.advice is not None and not sample.degraded_reason
    assert sample.advice.site_load_n == pytest.approx(5.16e3)
    assert sample.advice.speed_mps == pytest.approx(3 * KMH)
    loads = model.loads(WORKING)
    expected = Advisor(model, "terranimo", 0.3).advise(OperatingPoint(
        loads.total_n, loads.lateral_shift_m, loads.longitudinal_shift_m, {}, 3 * KMH,
        site_load_n=5.16e3))
    assert sample.advice.worst_ratio == pytest.approx(expected.worst_ratio)
    assert sample.advice.load_change_n[RiskLevel.RISK] == \
        pytest.approx(expected.load_change_n[RiskLevel.RISK])
    assert sample.lines[0].startswith("Overall at risk")


def test_advice_once_per_period_and_at_once_when_an_input_changes(model):
    stage = fed(model, period_s=1.0)
    due = [t for t in np.arange(0.1, 2.35, 0.1)
           if stage.estimate(estimate(model, float(t), WORKING)) is not None]
    assert due == pytest.approx([0.1, 1.1, 2.1])
    # a load change beyond the tolerance (5 %): at once
    heavier = Readings(**{**WORKING.__dict__, "drawbar_vertical_n": 12e3})
    assert stage.estimate(estimate(model, 2.2, heavier)) is not None
    # an inflation change beyond 5 kPa: at once; within it: not
    nominal = {g.name: g.inflation_pa for g in model.vehicle.gears}
    slightly = Readings(**{**heavier.__dict__, "inflation_pa": {
        **nominal, "rear_left": nominal["rear_left"] + 3e3}})
    assert stage.estimate(estimate(model, 2.3, slightly)) is None
    softer = Readings(**{**heavier.__dict__, "inflation_pa": {
        **nominal, "rear_left": nominal["rear_left"] - 20e3}})
    assert stage.estimate(estimate(model, 2.4, softer)) is not None
    # the speed crossing into a table's other column moves the lowest pressure: at once
    stage.speed(speed_msg(2.45, 30 * KMH))
    assert stage.estimate(estimate(model, 2.5, softer)) is not None


def test_changes_every_sample_are_advised_on_no_sooner_than_the_minimum_gap(model):
    # a bumpy track: the hitch load swings beyond the load tolerance at every 10 Hz sample
    stage = fed(model, period_s=1.0, min_gap_s=0.25)
    swing = [Readings(**{**WORKING.__dict__, "drawbar_vertical_n": v}) for v in (5e3, 12e3)]
    due = [round(t, 1) for i, t in enumerate(np.arange(0.1, 1.55, 0.1))
           if stage.estimate(estimate(model, float(t), swing[i % 2])) is not None]
    assert due == [0.1, 0.4, 0.7, 1.0, 1.3]
    eager = fed(model, period_s=1.0)                       # without a gap: every sample
    assert all(eager.estimate(estimate(model, 0.1 * (i + 1), swing[i % 2])) is not None
               for i in range(6))


def test_not_assessed_samples_give_advice_not_assessed_once_then_per_period(model):
    stage = fed(model)
    assert stage.estimate(estimate(model, 0.1, WORKING)).advice is not None
    missing = Estimate(0.2, not_assessed_reason="sample rejected: imu: ax is nan")
    sample = stage.estimate(missing)                # a change: assessed -> not
    assert sample.advice is None and sample.not_assessed_reason.startswith("sample rejected")
    assert sample.lines == ("No advice: sample rejected: imu: ax is nan.",)
    assert stage.estimate(Estimate(0.3, not_assessed_reason="again")) is None
    assert stage.estimate(estimate(model, 0.4, WORKING)).advice is not None


def test_stale_speed_and_hitch_degrade_the_advice_with_the_reason(model):
    stage = fed(model)
    sample = stage.estimate(estimate(model, 5.0, WORKING))
    assert "ground_speed: last valid sample is 5.00 s old" in sample.degraded_reason
    assert "hitch_force: last valid sample is 5.00 s old" in sample.degraded_reason
    assert sample.advice.speed_note == "speed unknown: tire tables read at 40 km/h"
    assert sample.advice.site_load_n is None


def test_the_stage_advises_on_the_moisture_pc(model):
    moist = build_model({**defaults("advisor"),
                         "soil_config": "soils/seed000_black_soil_pedotransfer.yaml"})
    stage = fed(moist)
    reading = SimpleNamespace(header=header(0.05), depths=[0.3], matric_suction=[20e3],
                              water_content=[math.nan])
    assert stage.soil_moisture(reading) is None
    sample = stage.estimate(estimate(moist, 0.1, WORKING))
    assert sample.advice.suction_pa == pytest.approx(20e3)
    assert stage.health["soil_moisture"].received == 1
    stage.reset()
    assert stage.estimate(estimate(moist, 0.1, WORKING)).advice.suction_pa == \
        pytest.approx(3e3)


def test_worst_sample_and_point_from_estimate(model):
    stage = fed(model, period_s=0.05)
    samples = [stage.estimate(estimate(model, t, Readings(
        **{**WORKING.__dict__, "drawbar_vertical_n": down})))
        for t, down in ((0.1, 5e3), (0.2, 20e3), (0.3, 10e3))]
    samples.append(stage.estimate(Estimate(0.4, not_assessed_reason="x")))
    worst = worst_sample(samples)
    assert worst.stamp_s == pytest.approx(0.2)
    assert worst_sample([samples[-1]]) is None
    assert point_from_estimate(Estimate(0.0, not_assessed_reason="x")) is None
    point = point_from_estimate(estimate(model, 0.0, WORKING), 1.0, 2e3)
    assert point.speed_mps == 1.0 and point.site_load_n == 2e3 and len(point.patches) == 4


def test_advise_now_gives_the_advice_of_a_chosen_sample_and_keeps_the_period(model):
    stage = fed(model, period_s=1.0)
    assert stage.estimate(estimate(model, 0.1, WORKING)) is not None
    chosen = stage.advise(estimate(model, 0.2, WORKING))          # not due, advised anyway
    assert chosen.advice is not None and chosen.stamp_s == pytest.approx(0.2)
    assert stage.estimate(estimate(model, 0.3, WORKING)) is None  # the period is unchanged
    assert stage.estimate(estimate(model, 1.1, WORKING)) is not None
    missing = stage.advise(Estimate(1.2, not_assessed_reason="x"))
    assert missing.advice is None and missing.not_assessed_reason == "x"


def test_advice_later_is_that_of_its_moment_after_the_inputs_moved_on(model):
    # the chain advises on a run's worst sample when asked, long after it: the speed and
    # hitch load are those at the sample's stamp, though newer samples have pushed them out
    # of the stage's history and a 9 km/h speed is now valid
    stage = fed(model)
    chosen = estimate(model, 0.1, WORKING)
    now, later = stage.advise(chosen), stage.advise_later(chosen)
    for i in range(1, 1500):
        stage.speed(speed_msg(0.1 + 0.1 * i, 9 * KMH))
        stage.hitch(hitch_msg(0.1 + 0.1 * i, 40e3, 12e3))
    advised = later()
    assert advised.lines == now.lines and not advised.degraded_reason
    assert advised.advice.speed_mps == pytest.approx(3 * KMH)
    assert advised.advice.site_load_n == pytest.approx(5.16e3)
    assert stage.advise(chosen).degraded_reason        # asked now, its inputs are gone
