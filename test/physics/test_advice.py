"""The advisor: inflation within the tire table, load limits, the vehicle's load change, moisture.

Every promise is checked by applying it in the model and judging it as the comparator does
(the per-gear and vehicle profiles against Pc at 0.3 m and deeper, Terranimo classes).
"""
import dataclasses
import math
from pathlib import Path

import numpy as np
import pytest

from soilcomp_ros.physics.advice import (
    SUBSOIL_DEPTH_M,
    AdviceReason,
    Advisor,
    OperatingPoint,
    level_ceiling,
)
from soilcomp_ros.physics.config import load_soil, load_vehicle
from soilcomp_ros.physics.loads import G_MPS2, Readings
from soilcomp_ros.physics.model import CompactionModel, depth_grid
from soilcomp_ros.physics.risk import HORN_FLEIGE, TERRANIMO, Classifier, RiskLevel
from soilcomp_ros.physics.soil import (
    SEVERIANO_2013_CLASSES,
    StrengthProfile,
    pc_schjonning_lamande_2018,
    pc_severiano_2013,
    suction_for_pc,
)

CONFIG = Path(__file__).resolve().parents[2] / "config"
TRACTOR = load_vehicle(CONFIG / "vehicles" / "seed000_tractor.yaml")
CRAWLER = load_vehicle(CONFIG / "vehicles" / "t170_crawler.yaml")
SOIL = load_soil(CONFIG / "soils" / "seed000_black_soil.yaml")
MIN_DEPTH_M = 0.3
KMH = 1 / 3.6
# bags/seed000_overload/scenario.yaml: 30 kN draught, 36 kN down on the hitch, 0.8 bar on every
# tire, a 10 deg side slope with the left side down, 3 km/h
OVERLOAD = Readings(speed_mps=3 * KMH, accel_y_mps2=-G_MPS2 * math.sin(math.radians(10)),
                    drawbar_force_n=30e3, drawbar_vertical_n=36e3,
                    inflation_pa=dict.fromkeys(TRACTOR.gear_names, 0.8e5))
# the bundled tractor runs (seed000_3kmh): the deep loosener's draught and suction, 1.8 bar
WORKING = Readings(speed_mps=3 * KMH, drawbar_force_n=25.8e3, drawbar_vertical_n=5.16e3)


def monitor_model(vehicle, soil=SOIL):
    """Return the model of config/params/monitor.yaml: Keller, 2 cm cells, 5 cm depths."""
    return CompactionModel(vehicle, soil, depths_m=depth_grid(0.05), wheel_cell_m=0.02)


@pytest.fixture(scope="module")
def tractor():
    return monitor_model(TRACTOR)


@pytest.fixture(scope="module")
def advisor(tractor):
    return Advisor(tractor, TERRANIMO, MIN_DEPTH_M)


def point(model, readings, site_load_n=None):
    loads = model.loads(readings)
    return OperatingPoint(loads.total_n, loads.lateral_shift_m, loads.longitudinal_shift_m,
                          readings.inflation_pa, readings.speed_mps, site_load_n=site_load_n)


def verdict(model, loads, lateral, along, inflation, strength=None):
    """Return the comparator's verdict: overall (vehicle profile) and per gear (own)."""
    strength = model.strength if strength is None else strength
    rows = model.depths_m >= MIN_DEPTH_M
    classify = Classifier(model.depths_m[rows], strength, TERRANIMO)
    profiles = model.profiles(model.patches(loads, lateral, along, inflation))
    per_gear = {p.name: classify(p.vertical_pa[rows]) for p in profiles.per_gear}
    return classify(profiles.vehicle.vertical_pa[rows]), per_gear


def at(p: OperatingPoint, **changes):
    return dataclasses.replace(p, **changes)


@pytest.fixture(scope="module")
def overload(tractor, advisor):
    p = point(tractor, OVERLOAD, site_load_n=36e3)
    return p, advisor.advise(p)


def test_gear_patch_and_profile_are_those_of_the_whole_model(tractor):
    loads = tractor.loads(OVERLOAD)
    patches = tractor.patches(loads.total_n, loads.lateral_shift_m,
                              loads.longitudinal_shift_m, OVERLOAD.inflation_pa)
    profiles = tractor.profiles(patches)
    for i, name in enumerate(TRACTOR.gear_names):
        patch = tractor.gear_patch(i, loads.total_n[i], loads.lateral_shift_m[i],
                                   loads.longitudinal_shift_m[i], OVERLOAD.inflation_pa[name])
        np.testing.assert_array_equal(patch.cell_load_n, patches[i].cell_load_n)
        np.testing.assert_array_equal(tractor.gear_profile(i, patch).vertical_pa,
                                      profiles.per_gear[i].vertical_pa)
    # the wheels of an axle are one class; the two axles are two
    assert tractor.gear_classes == (0, 0, 2, 2)


def test_overload_yields_advice_for_every_gear_and_the_vehicle(overload):
    p, advice = overload
    assert advice.level == RiskLevel.HIGH_RISK and advice.limiting_depth_m >= MIN_DEPTH_M
    rear_left, rear_right, front_left, front_right = advice.gears
    # 65.8 kN on the left rear tire is beyond its table at 3 km/h (62.5 kN at 1.6 bar)
    assert rear_left.reason == AdviceReason.TIRE_OVERLOADED
    assert "more than the 480/80R46 158A8 carries" in rear_left.note
    assert not rear_left.has_inflation_advice
    # the right rear tire at 0.8 bar is below its table's pressure for 50.7 kN: raise it
    assert rear_right.reason == AdviceReason.RAISE_INFLATION
    assert rear_right.advised_inflation_pa > rear_right.inflation_pa
    assert front_left.reason == front_right.reason == AdviceReason.NO_ACTION
    # load advice for all: the largest wheel loads at no risk and at risk
    for gear in advice.gears:
        assert 0 < gear.max_load_n[RiskLevel.NO_RISK] < gear.max_load_n[RiskLevel.RISK]
    assert rear_left.max_load_n[RiskLevel.NO_RISK] < rear_left.load_n
    # the hitch carries 36 kN: taking it all off is not enough for no risk, but reaches risk
    assert advice.load_site == "hitch"
    assert math.isnan(advice.load_change_n[RiskLevel.NO_RISK])
    assert "taking all 36 kN off the hitch" in advice.load_change_note
    assert -36e3 < advice.load_change_n[RiskLevel.RISK] < 0
    # the soil's Pc is a table: the Pc needed, but no suction
    assert advice.required_pc_pa > advice.pc_pa and math.isnan(advice.required_suction_pa)
    assert "not a function of matric suction" in advice.moisture_note


def test_advised_pressure_lies_within_the_table_for_its_load_and_speed(tractor, advisor):
    for readings in (OVERLOAD, WORKING, dataclasses.replace(WORKING, speed_mps=25 * KMH)):
        p = point(tractor, readings)
        for gear, advice in zip(TRACTOR.gears, advisor.advise(p).gears, strict=True):
            if not advice.has_inflation_advice:
                continue
            table = gear.load_table
            assert table.capacity(advice.advised_inflation_pa, readings.speed_mps) >= \
                advice.load_n * (1 - 1e-9)
            assert table.inflation_pa[0] <= advice.advised_inflation_pa <= table.inflation_pa[-1]
            assert advice.allowed.contains(advice.advised_inflation_pa)


def test_advised_inflation_gives_the_promised_levels(tractor, advisor):
    for readings in (OVERLOAD, WORKING):
        p = point(tractor, readings)
        advice = advisor.advise(p)
        inflation = {g.name: g.advised_inflation_pa if g.has_inflation_advice else
                     g.inflation_pa for g in advice.gears}
        overall, per_gear = verdict(tractor, p.load_n, p.lateral_shift_m,
                                    p.longitudinal_shift_m, inflation)
        assert overall.level == advice.advised_level
        assert overall.worst_ratio == pytest.approx(advice.advised_ratio, rel=1e-9)
        for gear in advice.gears:
            one = {**p.inflation_pa, gear.name: inflation[gear.name]}
            alone = verdict(tractor, p.load_n, p.lateral_shift_m, p.longitudinal_shift_m,
                            one)[1][gear.name]
            assert alone.level == gear.advised_level, gear.name
            assert alone.worst_ratio == pytest.approx(gear.advised_ratio, rel=1e-9)


def test_no_pressure_of_the_table_beats_the_advised_one(tractor, advisor):
    p = point(tractor, WORKING)
    advice = advisor.advise(p)
    rear = advice.gear("rear_left")
    for pressure in np.linspace(rear.allowed.low_pa, rear.allowed.high_pa, 9):
        ratio = verdict(tractor, p.load_n, p.lateral_shift_m, p.longitudinal_shift_m,
                        {"rear_left": pressure})[1]["rear_left"].worst_ratio
        assert ratio >= rear.advised_ratio * (1 - 1e-9)


def test_subsoil_inflation_cannot_help_then_load_and_strength_are_named(advisor, tractor):
    # the working tractor at 1.8 bar: at risk at 0.30 m; its table's lowest pressure lowers
    # sigma_z / Pc by a few per cent only (Arvidsson and Keller 2007)
    advice = advisor.advise(point(tractor, WORKING))
    rear = advice.gear("rear_left")
    assert rear.level == RiskLevel.RISK and rear.limiting_depth_m >= SUBSOIL_DEPTH_M
    assert rear.reason == AdviceReason.INFLATION_CANNOT_HELP
    assert rear.advised_inflation_pa == pytest.approx(0.8e5)
    assert 0.85 * rear.worst_ratio < rear.advised_ratio < rear.worst_ratio
    assert "above its table's 1.6 bar" in rear.note
    assert rear.max_load_n[RiskLevel.NO_RISK] < rear.load_n


@pytest.mark.parametrize("readings", [OVERLOAD, WORKING], ids=["overload", "working"])
def test_wheel_load_limits_hold_and_are_the_largest(tractor, advisor, readings):
    p = point(tractor, readings)
    advice = advisor.advise(p)
    inflation = {g.name: g.inflation_pa for g in advice.gears}
    for i, gear in enumerate(advice.gears):
        for level, limit in gear.max_load_n.items():
            for factor, holds in ((1.0, True), (1.0 + 2.5 * advisor.tolerance, False)):
                loads = np.array(p.load_n, dtype=float)
                loads[i] = limit * factor
                judged = verdict(tractor, loads, p.lateral_shift_m, p.longitudinal_shift_m,
                                 inflation)[1][gear.name]
                assert (judged.level <= level) == holds, (gear.name, level, factor)


def test_more_load_never_allows_a_higher_pressure(tractor, advisor):
    # along a class bound, a heavier wheel must run softer: the largest load at a level does
    # not rise with the inflation pressure; and the table never lets more load run softer
    p = point(tractor, WORKING)
    limits = []
    for pressure in (0.8e5, 1.0e5, 1.2e5, 1.4e5, 1.6e5):
        advice = advisor.advise(at(p, inflation_pa={"rear_left": pressure}))
        limits.append([advice.gear("rear_left").max_load_n[level] for level in
                       (RiskLevel.NO_RISK, RiskLevel.RISK)])
    assert np.all(np.diff(np.array(limits), axis=0) <= 0.0)
    lows = []
    for scale in np.linspace(0.6, 1.6, 6):
        advice = advisor.advise(at(p, load_n=np.array(p.load_n) * scale))
        lows.append(advice.gear("rear_left").allowed.low_pa)
    assert np.all(np.diff(lows) >= 0.0)


@pytest.mark.parametrize("readings, site_load_n", [(OVERLOAD, 36e3), (WORKING, 5.16e3)],
                         ids=["overload", "working"])
def test_vehicle_load_change_at_the_hitch_gives_the_promised_level(tractor, advisor, readings,
                                                                    site_load_n):
    # applied as the hitch force of the readings: the whole physics (load split, shifts)
    p = point(tractor, readings, site_load_n)
    advice = advisor.advise(p)
    for level, change in advice.load_change_n.items():
        if math.isnan(change):
            continue
        assert change >= -site_load_n
        changed = dataclasses.replace(readings,
                                      drawbar_vertical_n=readings.drawbar_vertical_n + change)
        loads = tractor.loads(changed)
        plan = {g.name: advisor._plan_inflation(i, g.advised_inflation_pa if
                                                g.has_inflation_advice else g.inflation_pa,
                                                loads.total_n[i], readings.speed_mps)
                for i, g in enumerate(advice.gears)}
        overall = verdict(tractor, loads.total_n, loads.lateral_shift_m,
                          loads.longitudinal_shift_m, plan)[0]
        assert overall.level <= level, (level, change, overall.reason)
    # the plan is the change to the best level a load change reaches
    plan_level = min(level for level, change in advice.load_change_n.items()
                     if math.isfinite(change))
    assert advice.plan_level == plan_level
    changed = dataclasses.replace(readings, drawbar_vertical_n=readings.drawbar_vertical_n
                                  + advice.load_change_n[plan_level])
    loads = tractor.loads(changed)
    np.testing.assert_allclose([g.plan_load_n for g in advice.gears], loads.total_n, rtol=1e-9)
    overall = verdict(tractor, loads.total_n, loads.lateral_shift_m, loads.longitudinal_shift_m,
                      {g.name: g.plan_inflation_pa for g in advice.gears})[0]
    assert overall.level <= plan_level


def test_the_load_change_plan_is_the_gears_loads_and_pressures(tractor, advisor):
    # with the hitch's load unknown, the working tractor reaches no risk by a change at the
    # hitch (more than its 5.2 kN: an upward force, as a front ballast would act)
    p = point(tractor, WORKING)
    advice = advisor.advise(p)
    change = advice.load_change_n[RiskLevel.NO_RISK]
    assert change < -5.16e3
    loads = tractor.loads(dataclasses.replace(WORKING, drawbar_vertical_n=5.16e3 + change))
    np.testing.assert_allclose([g.plan_load_n for g in advice.gears], loads.total_n,
                               rtol=1e-9)
    plan = {g.name: g.plan_inflation_pa for g in advice.gears}
    for gear, table_gear in zip(advice.gears, TRACTOR.gears, strict=True):
        assert table_gear.load_table.inflation_range(gear.plan_load_n,
                                                     WORKING.speed_mps).contains(
            gear.plan_inflation_pa)
    overall = verdict(tractor, loads.total_n, loads.lateral_shift_m,
                      loads.longitudinal_shift_m, plan)[0]
    assert overall.level == RiskLevel.NO_RISK


def test_centre_of_gravity_site_spreads_the_change_like_the_weight(tractor):
    advisor = Advisor(tractor, TERRANIMO, MIN_DEPTH_M, load_site="centre_of_gravity")
    advice = advisor.advise(point(tractor, WORKING))
    change = advice.load_change_n[RiskLevel.NO_RISK]
    assert advice.load_site == "centre_of_gravity" and change < 0
    static = tractor.loads(Readings()).total_n
    shares = np.array([g.plan_load_n - g.load_n for g in advice.gears]) / change
    np.testing.assert_allclose(shares, static / static.sum(), rtol=1e-9)


def test_crawler_gets_load_advice_only():
    model = monitor_model(CRAWLER)
    readings = Readings(speed_mps=5 * KMH, drawbar_force_n=80e3)
    advice = Advisor(model, TERRANIMO, MIN_DEPTH_M).advise(point(model, readings))
    assert advice.level == RiskLevel.NO_RISK
    for gear in advice.gears:
        assert gear.is_track and gear.reason == AdviceReason.TRACK
        assert not gear.has_inflation_advice and math.isnan(gear.inflation_pa)
        assert gear.max_load_n[RiskLevel.NO_RISK] > gear.load_n     # a reserve
    # the reserve at the hitch: the vehicle stays at no risk with it, not with 10 % more
    change = advice.load_change_n[RiskLevel.NO_RISK]
    assert change > 0
    for extra, holds in ((change, True), (change * 1.1 + 2e3, False)):
        loads = model.loads(dataclasses.replace(readings, drawbar_vertical_n=extra))
        overall = verdict(model, loads.total_n, loads.lateral_shift_m,
                          loads.longitudinal_shift_m, {})[0]
        assert (overall.level == RiskLevel.NO_RISK) == holds


def test_a_tire_without_table_gets_load_advice_with_the_reason(tractor):
    bare = dataclasses.replace(TRACTOR, gears=tuple(
        dataclasses.replace(g, load_table=None) if g.name.startswith("front") else g
        for g in TRACTOR.gears))
    model = monitor_model(bare)
    advice = Advisor(model, TERRANIMO, MIN_DEPTH_M).advise(point(model, WORKING))
    front = advice.gear("front_left")
    assert front.reason == AdviceReason.NO_TIRE_DATA and not front.has_inflation_advice
    assert "no load/inflation table for tire '420/90R30 147A8'" in front.note
    assert front.max_load_n[RiskLevel.NO_RISK] > front.load_n


def test_lifted_gear_and_unknown_speed(tractor, advisor):
    readings = dataclasses.replace(WORKING, drawbar_vertical_n=60e3, drawbar_force_n=60e3)
    loads = tractor.loads(readings)
    assert loads.lifted[2:].all()
    advice = advisor.advise(at(point(tractor, readings), speed_mps=None))
    assert advice.gear("front_left").reason == AdviceReason.LIFTED
    assert all(math.isnan(v) for v in advice.load_change_n.values())
    assert "off the ground" in advice.load_change_note
    assert advice.speed_mps == pytest.approx(40 * KMH) and "speed unknown" in advice.speed_note


@pytest.mark.parametrize("model_name, clay", [("severiano_2013", 0.18),
                                              ("severiano_2013", 0.45),
                                              ("schjonning_lamande_2018", 0.25)])
def test_suction_for_pc_inverts_the_pedotransfer_functions(model_name, clay):
    suction = np.array([5e3, 30e3, 300e3])
    if model_name == "severiano_2013":
        pc = pc_severiano_2013(clay, suction)
        assert suction_for_pc(pc, clay, model=model_name) == pytest.approx(suction)
    else:
        pc = pc_schjonning_lamande_2018(1450.0, clay, suction)
        assert suction_for_pc(pc, clay, 1450.0, model_name) == pytest.approx(suction)


def moist_soil(suction_pa=1e3, clay=0.18):
    """Return the seed000 soil, wet (1 kPa), its Pc from Severiano et al. (2013)."""
    return dataclasses.replace(SOIL, clay_fraction=clay, matric_suction_pa=suction_pa,
                               precompression=StrengthProfile.from_pedotransfer(
                                   (0.0, 1.0), clay, suction_pa, model="severiano_2013"))


def test_moisture_moves_pc_and_the_verdict_as_the_pedotransfer_function_says():
    soil = moist_soil()
    model = monitor_model(TRACTOR, soil)
    advisor = Advisor(model, TERRANIMO, MIN_DEPTH_M)
    p = point(model, WORKING)
    wet = advisor.advise(p)
    drier = soil.strength_at_suction(40e3)
    b = SEVERIANO_2013_CLASSES[0][2]                   # clay <= 20 %: Pc = 129 h^0.15
    assert drier.at(0.5) / soil.strength_profile().at(0.5) == pytest.approx(40.0 ** b)
    dry = advisor.advise(p, drier)
    # the stress is the same: the ratio falls as Pc rises
    assert dry.worst_ratio == pytest.approx(wet.worst_ratio / 40.0 ** b, rel=1e-9)
    assert wet.level == RiskLevel.RISK and dry.level == RiskLevel.NO_RISK
    assert dry.suction_pa == pytest.approx(40e3) and wet.suction_pa == pytest.approx(1e3)


def test_required_suction_reaches_no_risk_and_no_wetter_soil_does():
    soil = moist_soil()
    model = monitor_model(TRACTOR, soil)
    advisor = Advisor(model, TERRANIMO, MIN_DEPTH_M)
    p = point(model, WORKING)
    advice = advisor.advise(p)
    assert advice.level == RiskLevel.RISK and not advice.moisture_note
    required = advice.required_suction_pa
    assert required > advice.suction_pa
    judged = advisor.advise(p, soil.strength_at_suction(required))
    assert judged.level == RiskLevel.NO_RISK
    assert advisor.advise(p, soil.strength_at_suction(0.95 * required)).level > \
        RiskLevel.NO_RISK
    # on a heavy clay (Pc = 62.7 h^0.15) the overload needs more than drying can give
    clay = monitor_model(TRACTOR, moist_soil(clay=0.6))
    overload = Advisor(clay, TERRANIMO, MIN_DEPTH_M).advise(point(clay, OVERLOAD))
    assert math.isnan(overload.required_suction_pa)
    assert "beyond the wilting point (1500 kPa)" in overload.moisture_note


def test_level_ceilings_of_the_classes():
    assert level_ceiling(TERRANIMO, RiskLevel.NO_RISK) == 0.5
    assert level_ceiling(TERRANIMO, RiskLevel.RISK) == 1.1
    assert level_ceiling(HORN_FLEIGE, RiskLevel.RISK) == 1.25
    assert level_ceiling(TERRANIMO, RiskLevel.HIGH_RISK) == math.inf


@pytest.mark.parametrize("kwargs, message", [
    (dict(min_depth_m=1.5), "below the deepest"), (dict(inflation_step_pa=0.0), "> 0"),
    (dict(load_site="roof"), "load_site"), (dict(classes="nope"), "classes"),
    (dict(tolerance=0.7), "tolerance"),
])
def test_bad_advisor_settings_raise(tractor, kwargs, message):
    with pytest.raises(ValueError, match=message):
        Advisor(tractor, **kwargs)


def test_bad_operating_points_raise(advisor):
    with pytest.raises(ValueError, match="4 loads"):
        advisor.advise(OperatingPoint([1e3] * 3, [0.0] * 3, [0.0] * 3))
    with pytest.raises(ValueError, match="finite"):
        advisor.advise(OperatingPoint([math.nan] * 4, [0.0] * 4, [0.0] * 4))


def test_a_measured_pressure_within_the_sensor_accuracy_of_its_table_is_within_it(tractor):
    # the lightly loaded front tires at 0.8 bar less 2 kPa of sensor noise: no action; 10 kPa
    # below the table: raise
    p = point(tractor, OVERLOAD)
    for below, reason in ((2e3, AdviceReason.NO_ACTION), (10e3, AdviceReason.RAISE_INFLATION)):
        inflation = {**OVERLOAD.inflation_pa, "front_left": 0.8e5 - below}
        advice = Advisor(tractor, TERRANIMO, MIN_DEPTH_M).advise(at(p, inflation_pa=inflation))
        assert advice.gear("front_left").reason == reason
    assert Advisor(tractor, TERRANIMO, MIN_DEPTH_M, pressure_tolerance_pa=0.0).advise(
        at(p, inflation_pa={**OVERLOAD.inflation_pa, "front_left": 0.8e5 - 2e3})).gear(
        "front_left").reason == AdviceReason.RAISE_INFLATION
