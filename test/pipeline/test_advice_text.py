"""The advice in plain words: the sentences of the summary, from real advice of the model."""
import dataclasses
import math

import pytest

from soilcomp_ros.graph import resolve_config
from soilcomp_ros.physics.advice import Advisor, OperatingPoint
from soilcomp_ros.physics.config import load_soil, load_vehicle
from soilcomp_ros.physics.loads import G_MPS2, Readings
from soilcomp_ros.physics.model import CompactionModel, depth_grid
from soilcomp_ros.physics.soil import StrengthProfile
from soilcomp_ros.pipeline.advice_text import advice_lines, bar, kn, kpa

KMH = 1 / 3.6
TRACTOR = load_vehicle(resolve_config("vehicles/seed000_tractor.yaml"))
SOIL = load_soil(resolve_config("soils/seed000_black_soil.yaml"))
MOIST = load_soil(resolve_config("soils/seed000_black_soil_pedotransfer.yaml"))
OVERLOAD = Readings(speed_mps=3 * KMH, accel_y_mps2=-G_MPS2 * math.sin(math.radians(10)),
                    drawbar_force_n=30e3, drawbar_vertical_n=36e3,
                    inflation_pa=dict.fromkeys(TRACTOR.gear_names, 0.8e5))
WORKING = Readings(speed_mps=3 * KMH, drawbar_force_n=25.8e3, drawbar_vertical_n=5.16e3)


def lines(vehicle, soil, readings, site_load_n=None):
    model = CompactionModel(vehicle, soil, depths_m=depth_grid(0.05), wheel_cell_m=0.02)
    loads = model.loads(readings)
    point = OperatingPoint(loads.total_n, loads.lateral_shift_m, loads.longitudinal_shift_m,
                           readings.inflation_pa, readings.speed_mps, site_load_n=site_load_n)
    return advice_lines(Advisor(model, "terranimo", 0.3).advise(point))


def test_numbers_read_as_they_are_set_and_weighed():
    assert (bar(1.8e5), bar(1e5), bar(1.1186e5), bar(0.8e5)) == \
        ("1.8 bar", "1.0 bar", "1.12 bar", "0.8 bar")
    assert (kn(65.8e3), kn(3.74e3), kn(-27.6e3)) == ("66 kN", "3.7 kN", "-28 kN")
    assert kpa(1.73e3) == "1.73 kPa" and kpa(212.9e3) == "213 kPa"


def test_overload_overloaded_and_under_inflated_tires_and_the_hitch():
    said = lines(TRACTOR, SOIL, OVERLOAD, 36e3)
    assert said[0] == "Overall at high risk: sigma_z 1.18 x Pc at 0.30 m (terranimo)."
    assert ("Rear left tire at 0.8 bar: subsoil at high risk at 0.30 m; overloaded: 65.9 kN is "
            "more than the 480/80R46 158A8 carries at 3 km/h (62.5 kN at 1.6 bar).") in said
    assert any(s.startswith("No pressure carries the load: take 45 kN off the rear left "
                            "wheel, or wait for a firmer soil (Pc 213 kPa at 0.30 m; now "
                            "90 kPa).") for s in said)
    assert any(s.startswith("Rear right tire at 0.8 bar: subsoil at risk at 0.30 m; below its "
                            "table's 1.12 bar for 50.7 kN at 3 km/h. Raise to 1.12 bar")
               for s in said)
    assert said[-1] == ("Taking all 36 kN off the hitch does not reach no risk; taking 27 kN "
                        "off the hitch brings the machine to risk, the rear left tire at 1.0 "
                        "bar and the rear right tire at 1.12 bar.")
    assert not any("Front" in s for s in said)                  # at no risk: nothing to say


def test_wheels_of_an_axle_reading_the_same_are_said_once():
    said = lines(TRACTOR, SOIL, WORKING, 5.16e3)
    assert ("Rear tires at 1.8 bar: subsoil at risk at 0.30 m, above its table's 1.6 bar. At "
            "0.8 bar, the lowest allowed for 37 kN at 3 km/h: still at risk (0.72 x Pc).") in said
    assert ("Inflation cannot help below 0.3 m: take 15 kN off each rear wheel, or wait for a "
            "firmer soil (Pc 140 kPa at 0.30 m; now 90 kPa).") in said


def test_lower_inflation_that_reaches_no_risk():
    # a Pc of 135 kPa: at risk at 1.8 bar, no risk at the table's 0.8 bar
    soil = dataclasses.replace(SOIL, precompression=StrengthProfile.uniform(135e3))
    said = lines(TRACTOR, soil, WORKING, 5.16e3)
    assert ("Rear tires at 1.8 bar: subsoil at risk at 0.30 m, above its table's 1.6 bar. At "
            "0.8 bar (allowed for 37 kN at 3 km/h): no risk.") in said
    assert not any(s.startswith("Inflation cannot help") for s in said)


def test_timing_names_the_suction_where_pc_follows_it():
    wet = dataclasses.replace(MOIST, matric_suction_pa=1e3,
                              precompression=MOIST.strength_at_suction(1e3))
    said = lines(TRACTOR, wet, WORKING, 5.16e3)
    cannot = [s for s in said if s.startswith("Inflation cannot help below 0.3 m: take ")]
    assert len(cannot) == 1 and "off each rear wheel, or wait until suction reaches " in \
        cannot[0] and cannot[0].endswith(" kPa.")
    assert said[-1].startswith("Take ") and said[-1].endswith(
        "off the hitch (5.2 kN on it now) for no risk, the rear tires at 0.8 bar.")


def test_a_crawler_at_no_risk_is_told_its_reserve():
    crawler = load_vehicle(resolve_config("vehicles/t170_crawler.yaml"))
    said = lines(crawler, SOIL, Readings(speed_mps=5 * KMH, drawbar_force_n=80e3))
    assert said[0].startswith("Overall no risk: sigma_z 0.39 x Pc")       # the T-170 at 14 t
    assert len(said) == 2 and said[1].startswith("The hitch could carry ")
    assert said[1].endswith(" more and the machine stay at no risk.")


def test_unknown_speed_is_noted():
    model = CompactionModel(TRACTOR, SOIL, depths_m=depth_grid(0.05), wheel_cell_m=0.02)
    loads = model.loads(WORKING)
    advice = Advisor(model, "terranimo", 0.3).advise(OperatingPoint(
        loads.total_n, loads.lateral_shift_m, loads.longitudinal_shift_m))
    said = advice_lines(advice)
    assert said[-1] == "Note: speed unknown: tire tables read at 40 km/h."
    assert any("allowed for 37 kN at 40 km/h" in s for s in said)


@pytest.mark.parametrize("name", ["rear_left", "front_right"])
def test_a_tire_without_table_is_said_to_get_load_advice(name):
    bare = dataclasses.replace(TRACTOR, gears=tuple(
        dataclasses.replace(g, load_table=None) if g.name == name else g
        for g in TRACTOR.gears))
    said = lines(bare, SOIL, WORKING, 5.16e3)
    label = name.replace("_", " ").capitalize()
    mentioned = [s for s in said if s.startswith(f"{label} tire")]
    if name == "rear_left":                               # at risk: named, with its load
        assert "no load/inflation table for the tire: load advice only" in mentioned[0]
        assert any(s.startswith("Load advice: take ") and "off the rear left wheel" in s
                   for s in said)
    else:                                                  # at no risk: nothing to say
        assert not mentioned
