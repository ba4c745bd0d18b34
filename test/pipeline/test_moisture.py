"""Soil moisture readings: Pc of the suction measured, guards, staleness, and the verdict."""
import dataclasses
import math
from types import SimpleNamespace

import numpy as np
import pytest

from soilcomp_ros.graph import resolve_config
from soilcomp_ros.physics.config import ConfigError, load_soil
from soilcomp_ros.physics.loads import Readings
from soilcomp_ros.physics.soil import SEVERIANO_2013_CLASSES, WaterRetention, pc_severiano_2013
from soilcomp_ros.pipeline.chain import RiskJudge, StressEstimate
from soilcomp_ros.pipeline.health import ERROR, OK, STALE, WARN
from soilcomp_ros.pipeline.moisture import MoistureLimits, MoistureStrength
from soilcomp_ros.pipeline.params import build_model, defaults, moisture_limits

MOIST = load_soil(resolve_config("soils/seed000_black_soil_pedotransfer.yaml"))
TABLE = load_soil(resolve_config("soils/seed000_black_soil.yaml"))
CLAY, A, B = 0.15, *SEVERIANO_2013_CLASSES[0][1:]        # clay <= 20 %: Pc = 129 h^0.15 kPa
NAN = math.nan


def reading(t_s, depths, suction=None, water=None):
    """Return a SoilMoisture-like message stamped ``t_s`` (attributes as rclpy and rosbags)."""
    suction = [NAN] * len(depths) if suction is None else suction
    water = [NAN] * len(depths) if water is None else water
    sec = math.floor(t_s)
    header = SimpleNamespace(stamp=SimpleNamespace(sec=sec, nanosec=round((t_s - sec) * 1e9)))
    return SimpleNamespace(header=header, depths=depths, matric_suction=suction,
                           water_content=water)


def test_pedotransfer_soil_file_loads_with_its_retention_curve():
    assert MOIST.pedotransfer_model == "severiano_2013" and TABLE.pedotransfer_model is None
    assert MOIST.strength_profile().at(0.4) == pytest.approx(A * 3.0**B * 1e3)
    retention = MOIST.water_retention
    assert retention == WaterRetention(0.065, 0.41, 1.31e3, 1.89)
    h = np.array([1e3, 10e3, 1e6])
    assert retention.suction_pa(retention.water_content(h)) == pytest.approx(h)
    assert retention.water_content(0.0) == pytest.approx(0.41)


def test_a_suction_reading_gives_the_pc_of_the_pedotransfer_function_per_depth():
    moisture = MoistureStrength(MOIST)
    assert moisture.strength(0.0) is moisture.described
    assert moisture.reading(reading(10.0, [0.2, 0.6], [20e3, 60e3])) is None
    live = moisture.strength(11.0)
    assert live.depths_m == (0.2, 0.6) and live.source == "severiano_2013"
    assert live.at([0.2, 0.6]) == pytest.approx(pc_severiano_2013(CLAY, [20e3, 60e3]))
    assert live.at(0.4) == pytest.approx(np.mean(pc_severiano_2013(CLAY, [20e3, 60e3])))
    assert live.at(1.0) == pytest.approx(pc_severiano_2013(CLAY, 60e3))   # held below
    status = moisture.status(11.0)
    assert status.level == OK and "Pc from matric suction 20 kPa, 60 kPa" in status.message


def test_water_content_is_read_through_the_retention_curve():
    moisture = MoistureStrength(MOIST)
    theta = float(MOIST.water_retention.water_content(30e3))
    assert moisture.reading(reading(1.0, [0.3, 0.5], [NAN, 15e3], [theta, NAN])) is None
    assert moisture.strength(1.0).at([0.3, 0.5]) == \
        pytest.approx(pc_severiano_2013(CLAY, [30e3, 15e3]))


def test_stale_readings_give_the_described_pc_again():
    moisture = MoistureStrength(MOIST, MoistureLimits(timeout_s=60.0))
    moisture.reading(reading(100.0, [0.3], [50e3]))
    assert moisture.strength(159.0) is not moisture.described
    assert moisture.strength(161.0) is moisture.described
    status = moisture.status(161.0)
    assert status.level == STALE and "Pc from the soil description" in status.message
    assert moisture.status(None).level == STALE


@pytest.mark.parametrize("msg, words", [
    (reading(1.0, [0.3], [0.5e3]), "0.5 kPa at 0.3 m outside the plausible range [1, 1500]"),
    (reading(1.0, [0.3], [3e6]), "outside the plausible range"),
    (reading(1.0, [0.3], [NAN], [NAN]), "neither suction nor water content at 0.3 m"),
    (reading(1.0, [0.3], [NAN], [0.05]), "water_content must be in (0.065, 0.41]"),
    (reading(1.0, [0.3], [NAN], [0.5]), "water_content must be in"),
    (reading(1.0, [0.5, 0.3], [1e4, 1e4]), "must be increasing"),
    (reading(1.0, [-0.1], [1e4]), "must be increasing within [0, 2] m"),
    (reading(1.0, [NAN], [1e4]), "must be increasing"),
    (reading(1.0, [0.3, 0.5], [1e4]), "2 depths, 1 suctions"),
    (reading(1.0, [], []), "0 depths"),
])
def test_unusable_readings_are_rejected_and_pc_kept(msg, words):
    moisture = MoistureStrength(MOIST)
    moisture.reading(reading(0.5, [0.3], [40e3]))
    before = moisture.strength(1.0)
    assert words in moisture.reading(msg)
    assert moisture.strength(1.0) is before
    status = moisture.status(1.0)
    assert status.level == ERROR and words in status.message
    assert status.values["rejected"] == 1


def test_a_reading_back_in_time_is_rejected_and_a_reset_forgets():
    moisture = MoistureStrength(MOIST)
    moisture.reading(reading(10.0, [0.3], [40e3]))
    assert "before the last one" in moisture.reading(reading(5.0, [0.3], [20e3]))
    moisture.reset()
    assert moisture.strength(10.0) is moisture.described
    assert moisture.reading(reading(5.0, [0.3], [20e3])) is None


def test_water_content_without_a_retention_curve_is_rejected():
    moisture = MoistureStrength(dataclasses.replace(MOIST, water_retention=None))
    assert "no water retention curve" in moisture.reading(reading(1.0, [0.3], [NAN], [0.2]))


def test_a_soil_whose_pc_is_a_table_ignores_readings_with_a_warning():
    moisture = MoistureStrength(TABLE)
    assert "Pc is a table" in moisture.reading(reading(1.0, [0.3], [40e3]))
    assert moisture.strength(1.0) is moisture.described
    assert moisture.status(1.0).level == WARN
    assert moisture.status(2.0).level == OK
    assert "Pc from the soil description's table" in moisture.status(2.0).message


def test_bad_water_retention_in_a_soil_file_names_the_key(tmp_path):
    text = resolve_config("soils/seed000_black_soil_pedotransfer.yaml").read_text()
    for old, new, key in (("n: 1.89", "n: 0.9", "water_retention.n"),
                          ('air_entry: "1.31 kPa"', 'air_entry: "1.31 m"',
                           "water_retention.air_entry"),
                          ("saturated_water_content: 0.41", "saturated_water_content: 0.05",
                           "water_retention.residual_water_content")):
        path = tmp_path / "soil.yaml"
        path.write_text(text.replace(old, new))
        with pytest.raises(ConfigError) as err:
            load_soil(path)
        assert err.value.key == key


def test_a_moisture_change_moves_the_verdict_as_the_pedotransfer_function_says():
    values = {**defaults("comparator"), "soil_config": "soils/seed000_black_soil_pedotransfer.yaml"}
    model = build_model(values)
    judge = RiskJudge(model, "terranimo", 0.3)
    _, patches = model.loads_and_patches(Readings(drawbar_force_n=30e3,
                                                  drawbar_vertical_n=36e3))
    profiles = model.profiles(patches)
    stress = StressEstimate(0.0, [*profiles.per_gear, profiles.vehicle])
    wet = judge(stress)
    moisture = MoistureStrength(model.soil, moisture_limits(values))
    moisture.reading(reading(0.0, [0.0, 1.0], [12e3, 12e3]))
    judge.use_strength(moisture.strength(0.0))
    dry = judge(stress)
    # Pc = a h^b: four times the suction (3 -> 12 kPa) divides every ratio by 4^b
    assert dry.overall.worst_ratio == pytest.approx(wet.overall.worst_ratio / 4.0**B)
    assert dry.overall.worst_pc_pa == pytest.approx(wet.overall.worst_pc_pa * 4.0**B)
    judge.use_strength(moisture.strength(1e6))          # stale: the description's again
    assert judge(stress).overall.worst_ratio == pytest.approx(wet.overall.worst_ratio)
