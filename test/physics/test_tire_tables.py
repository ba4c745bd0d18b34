"""Tire load tables: capacity by inflation and speed, the admissible inflation range, config."""
import math
from pathlib import Path

import numpy as np
import pytest
import yaml

from soilcomp_ros.physics.config import ConfigError, load_tire_tables, load_vehicle
from soilcomp_ros.physics.loads import G_MPS2
from soilcomp_ros.physics.tires import TRA_PRESSURE_EXPONENT, TireLoadTable
from soilcomp_ros.physics.vehicle import Wheel

CONFIG = Path(__file__).resolve().parents[2] / "config" / "vehicles"
TABLES = CONFIG / "tire_tables.yaml"
KMH = 1 / 3.6
LOAD_INDEX_KG = {158: 4250.0, 147: 3075.0}        # ISO 4000-1 / ETRTO load-index table
SPEED_FACTORS = {10: 1.50, 20: 1.23, 30: 1.07, 40: 1.00}   # tire_tables.yaml, assumption 3


def small_table(**changes):
    values = dict(designation="480/80R46 158A8", inflation_pa=(80e3, 160e3),
                  speed_mps=(10 * KMH, 40 * KMH),
                  capacity_n=((40e3, 30e3), (60e3, 40e3)), source="test")
    values.update(changes)
    return TireLoadTable(**values)


@pytest.mark.parametrize("tire, index", [("480/80R46 158A8", 158), ("420/90R30 147A8", 147)])
def test_bundled_tables_are_their_documented_fit(tire, index):
    # tire_tables.yaml: load index at 1.6 bar and 40 km/h, load ~ p^0.585, ETRTO speed
    # factors, rounded to 5 kg
    table = load_tire_tables(TABLES)[tire]
    assert table.designation == tire and "assumed" in table.source
    for i, pressure in enumerate(table.inflation_pa):
        for j, speed in enumerate(table.speed_mps):
            fit_kg = LOAD_INDEX_KG[index] * SPEED_FACTORS[round(speed / KMH)] \
                * (pressure / 160e3) ** TRA_PRESSURE_EXPONENT
            assert table.capacity_n[i][j] / G_MPS2 == pytest.approx(fit_kg, abs=2.5)
    assert table.capacity(160e3, 40 * KMH) == pytest.approx(LOAD_INDEX_KG[index] * G_MPS2)


def test_seed000_tractor_wheels_carry_their_tables():
    tractor = load_vehicle(CONFIG / "seed000_tractor.yaml")
    assert tractor.gear("rear_left").load_table.designation == "480/80R46 158A8"
    assert tractor.gear("front_right").load_table.designation == "420/90R30 147A8"
    crawler = load_vehicle(CONFIG / "t170_crawler.yaml")
    assert not any(isinstance(g, Wheel) for g in crawler.gears)


def test_capacity_interpolates_linearly_and_holds_below_the_lowest_speed():
    table = small_table()
    assert table.capacity(120e3, 10 * KMH) == pytest.approx(50e3)
    assert table.capacity(80e3, 25 * KMH) == pytest.approx(35e3)
    assert table.capacity(80e3, 0.0) == pytest.approx(40e3)          # no more below 10 km/h
    assert table.capacity(70e3, 10 * KMH) == 0.0                    # below the table
    assert table.capacity(170e3, 10 * KMH) == 0.0                   # above the table
    assert table.capacity(120e3, 45 * KMH) == 0.0                   # faster than the table


def test_inflation_range_is_the_lowest_pressure_carrying_the_load_up_to_the_highest():
    table = small_table()
    # 50 kN at 10 km/h: halfway between 40 kN (0.8 bar) and 60 kN (1.6 bar)
    allowed = table.inflation_range(50e3, 10 * KMH)
    assert (allowed.low_pa, allowed.high_pa) == pytest.approx((120e3, 160e3))
    assert allowed.admissible and allowed.contains(130e3) and not allowed.contains(110e3)
    # a light load: the table's lowest pressure
    assert table.inflation_range(1e3, 10 * KMH).low_pa == pytest.approx(80e3)
    # the capacity at the lowest admissible pressure is the load (round trip)
    for load in np.linspace(30e3, 40e3, 7):
        low = table.inflation_range(load, 40 * KMH).low_pa
        assert table.capacity(low, 40 * KMH) == pytest.approx(max(load, 30e3))


def test_more_load_or_speed_never_allows_a_lower_pressure():
    table = load_tire_tables(TABLES)["480/80R46 158A8"]
    for speed in np.linspace(0.0, 40 * KMH, 9):
        lows = [table.inflation_range(f, speed).low_pa for f in np.linspace(5e3, 41e3, 40)]
        assert np.all(np.diff(lows) >= 0.0)
    for load in (20e3, 30e3, 40e3):
        lows = [table.inflation_range(load, v).low_pa for v in np.linspace(0.0, 40 * KMH, 9)]
        assert np.all(np.diff(lows) >= 0.0)


def test_overload_and_speed_beyond_the_table_are_not_admissible_with_the_reason():
    table = load_tire_tables(TABLES)["480/80R46 158A8"]
    over = table.inflation_range(65.8e3, 3 * KMH)       # the overload run's left rear tire
    assert not over.admissible and math.isnan(over.low_pa) and not over.contains(160e3)
    assert "65.8 kN is more than the 480/80R46 158A8 carries at 3 km/h" in over.reason
    assert "62.5 kN at 1.6 bar" in over.reason
    fast = table.inflation_range(20e3, 50 * KMH)
    assert not fast.admissible and "50 km/h is above" in fast.reason


@pytest.mark.parametrize("changes, message", [
    (dict(inflation_pa=(160e3, 80e3)), "inflation_pa .* strictly increasing"),
    (dict(speed_mps=(1.0,)), "capacity_n .* 2 rows of 1 loads"),
    (dict(capacity_n=((40e3, 30e3), (35e3, 25e3))), "rise with inflation"),
    (dict(capacity_n=((40e3, 45e3), (60e3, 70e3))), "not rise with speed"),
    (dict(capacity_n=((40e3, math.nan), (60e3, 40e3))), "finite and > 0"),
    (dict(capacity_n=(("a", 1), (2, 3))), "table of numbers"),
])
def test_bad_tables_raise_naming_the_problem(changes, message):
    with pytest.raises(ValueError, match=message):
        small_table(**changes)


def write_tables(tmp_path, entry):
    path = tmp_path / "tables.yaml"
    path.write_text(yaml.safe_dump({"tires": [entry]}))
    return path


ENTRY = {"tire": "480/80R46 158A8", "source": "test", "inflation": ["0.8 bar", "1.6 bar"],
         "speed": ["10 km/h", "40 km/h"], "load": [["4000 kg", "3000 kg"],
                                                   ["6000 kg", "4000 kg"]]}


@pytest.mark.parametrize("change, key", [
    ({"load": [["4000 kg", "3000 kg"], ["6000 kg", "4000 m"]]}, "tires[0].load[1]"),
    ({"load": [["4000 kg", "3000 kg"], ["3000 kg", "2000 kg"]]}, "tires[0].load"),
    ({"speed": ["10 km/h", "4 m"]}, "tires[0].speed[1]"),
    ({"tire": "tractor"}, "tires[0].tire"),
    ({"colour": "black"}, "tires[0].colour"),
    ({"load": "4000 kg"}, "tires[0].load"),
])
def test_table_file_errors_name_file_and_key(tmp_path, change, key):
    path = write_tables(tmp_path, {**ENTRY, **change})
    with pytest.raises(ConfigError) as err:
        load_tire_tables(path)
    assert err.value.key == key and str(path) in str(err.value)


def test_a_tire_without_a_table_gets_none(tmp_path):
    text = (CONFIG / "seed000_tractor.yaml").read_text()
    (tmp_path / "tire_tables.yaml").write_text(yaml.safe_dump({"tires": [ENTRY]}))
    vehicle = tmp_path / "tractor.yaml"
    vehicle.write_text(text.replace('"420/90R30 147A8"', '"420/90R30"'))
    tractor = load_vehicle(vehicle)
    assert tractor.gear("front_left").load_table is None
    assert tractor.gear("rear_left").load_table.capacity(160e3, 0.0) == \
        pytest.approx(6000 * G_MPS2)
    missing = tmp_path / "other.yaml"
    missing.write_text(text.replace("tire_tables.yaml", "nowhere.yaml"))
    with pytest.raises(ConfigError, match="cannot read"):
        load_vehicle(missing)
