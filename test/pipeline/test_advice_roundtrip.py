"""The overload scenario's advice, fed back as its inflation and loads, replays to its promise.

bags/seed000_overload goes through the nodes' own chain (OfflineChain, as the offline analysis
runs it) with the advisor stage beside it; the advice of its worst sample is then applied to
the bag itself: every tire pressure reading set to the advised (or planned) inflation, every
hitch force reading given the advised load change, and the modified bag replayed through the
chain again. The verdict of that sample must be the level promised.
"""
import dataclasses
import math
from collections import Counter
from contextlib import closing

import pytest

from soilcomp_ros.bag.common import build_typestore, open_bag
from soilcomp_ros.bag.offline import chain_of, find_scenario, offline_params
from soilcomp_ros.bag.reading import connections, messages
from soilcomp_ros.bag.run import INPUT_TOPICS
from soilcomp_ros.graph import bags_dir
from soilcomp_ros.physics.advice import AdviceReason
from soilcomp_ros.physics.risk import RiskLevel
from soilcomp_ros.pipeline.advisor import AdviceStage, worst_sample
from soilcomp_ros.pipeline.params import defaults

BAG = bags_dir() / "seed000_overload"


def replay(inflation_pa=None, hitch_change_n=0.0):
    """Return (verdicts, loads by stamp, advice samples, the worst moment's) of the run.

    The tires read ``inflation_pa`` (Pa, per tire; None: as recorded) and the hitch
    ``hitch_change_n`` (N) more down than recorded.
    """
    params, _ = offline_params(find_scenario(BAG))
    chain = chain_of(params)
    stage = AdviceStage.from_params(chain.loads.model, {**defaults("advisor"), **params})
    ambient = params["ambient_pressure"]
    verdicts, loads, samples, worst = {}, {}, [], None
    store = build_typestore()
    with closing(open_bag(BAG)) as reader:
        found = connections(reader, BAG, INPUT_TOPICS, required=("vehicle/imu",))
        for topic, msg in messages(reader, found, BAG, store, Counter(), skipped=Counter()):
            if topic == "vehicle/tire_pressure" and inflation_pa is not None:
                msg = dataclasses.replace(
                    msg, fluid_pressure=inflation_pa[msg.header.frame_id] + ambient)
            if topic == "vehicle/hitch_force":
                force = msg.wrench.force
                msg = dataclasses.replace(msg, wrench=dataclasses.replace(
                    msg.wrench, force=dataclasses.replace(force, z=force.z - hitch_change_n)))
            if topic == "vehicle/imu":
                out = chain.imu(msg)
                if out.verdict is not None:
                    verdicts[round(out.verdict.stamp_s, 6)] = out.verdict
                if out.estimate is not None and out.estimate.loads is not None:
                    loads[round(out.estimate.stamp_s, 6)] = out.estimate.loads.total_n
                if out.estimate is not None:
                    advised = stage.estimate(out.estimate)
                    if advised is not None:
                        samples.append(advised)
                # the run's worst moment: advised on when it comes
                overall = out.verdict.overall if out.verdict is not None else None
                if overall is not None and (worst is None or
                                            overall.worst_ratio > worst.advice.worst_ratio):
                    worst = stage.advise(out.estimate)
                continue
            {"vehicle/ground_speed": chain.speed, "vehicle/hitch_force": chain.hitch,
             "vehicle/tire_pressure": chain.tire_pressure,
             "soil/earth_pressure": chain.scan}[topic](msg)
            if topic == "vehicle/ground_speed":
                stage.speed(msg)
            elif topic == "vehicle/hitch_force":
                stage.hitch(msg)
    return verdicts, loads, samples, worst


@pytest.fixture(scope="module")
def overload():
    verdicts, _, samples, worst = replay()
    # the worst moment's advice is that of the highest verdict; the 1 Hz ones are below it
    assert worst.advice.worst_ratio == pytest.approx(max(
        v.overall.worst_ratio for v in verdicts.values() if v.overall is not None))
    assert worst_sample(samples).advice.worst_ratio <= worst.advice.worst_ratio
    return verdicts, worst


def test_the_overload_scenario_yields_advice(overload):
    verdicts, worst = overload
    advice = worst.advice
    assert advice.level == RiskLevel.HIGH_RISK
    assert verdicts[round(worst.stamp_s, 6)].overall.level == RiskLevel.HIGH_RISK
    assert advice.gear("rear_left").reason == AdviceReason.TIRE_OVERLOADED
    assert advice.gear("rear_right").reason == AdviceReason.RAISE_INFLATION
    assert advice.site_load_n == pytest.approx(36e3, rel=0.15)      # the load pins' reading
    # taking the whole hitch load off does not reach no risk: the plan is to risk
    assert math.isnan(advice.load_change_n[RiskLevel.NO_RISK])
    assert advice.plan_level == RiskLevel.RISK
    assert -advice.site_load_n <= advice.load_change_n[RiskLevel.RISK] < 0.0
    assert worst.lines[0].startswith("Overall at high risk")


def test_the_advised_inflation_replays_to_the_advised_level(overload):
    _, worst = overload
    advice = worst.advice
    inflation = {g.name: g.advised_inflation_pa if g.has_inflation_advice else g.inflation_pa
                 for g in advice.gears}
    verdicts, _, _, _ = replay(inflation_pa=inflation)
    replayed = verdicts[round(worst.stamp_s, 6)]
    assert replayed.overall.level == advice.advised_level
    assert replayed.overall.worst_ratio == pytest.approx(advice.advised_ratio, rel=1e-6)


def test_the_advised_inflation_and_load_replay_to_the_promised_level(overload):
    _, worst = overload
    advice = worst.advice
    change = advice.load_change_n[advice.plan_level]
    inflation = {g.name: g.plan_inflation_pa for g in advice.gears}
    verdicts, loads, _, _ = replay(inflation_pa=inflation, hitch_change_n=change)
    replayed = verdicts[round(worst.stamp_s, 6)]
    assert replayed.overall.level <= advice.plan_level == RiskLevel.RISK
    assert replayed.overall.level < advice.level                   # out of high risk
    # the loads are the planned ones (the split is linear in the hitch force)
    assert list(loads[round(worst.stamp_s, 6)]) == pytest.approx(
        [g.plan_load_n for g in advice.gears], rel=1e-6)
