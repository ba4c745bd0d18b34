import math
from pathlib import Path

import pytest
import yaml

from soilcomp_ros.physics.config import ConfigError, load_soil, load_vehicle
from soilcomp_ros.physics.units import UnitError, parse_quantity
from soilcomp_ros.physics.vehicle import Hitch, Implement, Track, Vehicle, Wheel

CONFIG = Path(__file__).resolve().parents[2] / "config"
TRACTOR = CONFIG / "vehicles" / "seed000_tractor.yaml"
CRAWLER = CONFIG / "vehicles" / "t170_crawler.yaml"
SOIL = CONFIG / "soils" / "seed000_black_soil.yaml"


@pytest.mark.parametrize(("text", "dimension", "si"), [
    ("7770 kg", "mass", 7770.0), ("25.3 t", "mass", 25300.0), ("1.8 bar", "pressure", 1.8e5),
    ("42 cm", "length", 0.42), ("-1.5 m", "length", -1.5), ("9 km/h", "speed", 2.5),
    ("28.2 deg", "angle", math.radians(28.2)), ("1.2e3 kPa", "pressure", 1.2e6),
    ("24.9 kN/m^(n+1)", "stiffness_c", 24.9e3), ("1.35 g/cm3", "density", 1350.0),
])
def test_parse_quantity_converts_to_si(text, dimension, si):
    assert parse_quantity(text, dimension) == pytest.approx(si)


@pytest.mark.parametrize(("text", "dimension"), [
    ("7770 m", "mass"), ("7770", "mass"), (7770, "mass"), ("kg 7770", "mass"),
    ("1e999 kg", "mass"), ("1.8 bars", "pressure"), ("", "length"),
])
def test_parse_quantity_rejects_bad_quantities(text, dimension):
    with pytest.raises(UnitError):
        parse_quantity(text, dimension)


def test_seed000_tractor_matches_table1_in_body_frame():
    v = load_vehicle(TRACTOR)
    assert v.mass_kg == 7770.0 and v.implement.mass_kg == 1000.0  # Table 1
    assert v.total_mass_kg == 8770.0
    rear = v.gear("rear_left")
    assert rear.tire.width_m == pytest.approx(0.48)
    assert rear.tire.diameter_m == pytest.approx(46 * 0.0254 + 2 * 0.48 * 0.8)  # 1.936 m
    assert rear.inflation_pa == pytest.approx(1.8e5)                        # sec. 4.1
    front = v.gear("front_left")
    # Table 1 prints 762 mm as the front "outer diameter": it is the 30-inch rim
    assert front.tire.rim_diameter_m == pytest.approx(0.762)
    assert front.tire.diameter_m == pytest.approx(1.518)
    assert front.pendulum_axle and not rear.pendulum_axle
    # file frame is rear-axle based; body frame origin is below the CoG (1.10 m ahead of it)
    assert rear.x_m == pytest.approx(-1.10) and front.x_m == pytest.approx(1.75)
    assert v.hitch.x_m == pytest.approx(-2.10) and v.implement.x_m == pytest.approx(-2.70)


def test_crawlers_load():
    t170 = load_vehicle(CRAWLER)
    track = t170.gears[0]
    assert isinstance(track, Track)
    assert (track.length_m, track.width_m, len(track.roller_x_m)) == (2.88, 0.51, 6)
    assert track.x_m == pytest.approx(-0.165)          # CoG 0.165 m ahead (seed 001 eq. 4)
    pipe = load_vehicle(CONFIG / "vehicles" / "pipelayer_crawler.yaml")
    assert pipe.mass_kg == 25300.0 and len(pipe.gears[1].roller_x_m) == 14  # seed 002
    assert pipe.gears[1].name == "right_track" and pipe.gears[1].y_m == -1.2
    assert pipe.gears[0].x_m - pipe.gears[0].length_m / 2 == pytest.approx(-2.839)


def _variant(tmp_path, source, edit):
    data = yaml.safe_load(source.read_text())
    edit(data)
    if "tire_tables" in data:                  # a file named relative to the vehicle file
        (tmp_path / data["tire_tables"]).write_text(
            (source.parent / data["tire_tables"]).read_text())
    path = tmp_path / "variant.yaml"
    path.write_text(yaml.safe_dump(data))
    return path


@pytest.mark.parametrize(("edit", "key", "words"), [
    (lambda d: d["gears"][1].update(presure="1 bar"), "gears[1].presure", "unknown key"),
    (lambda d: d.update(colour="green"), "colour", "unknown key"),
    (lambda d: d["cog"].pop("height"), "cog.height", "missing"),
    (lambda d: d.pop("gears"), "gears", "missing"),
    (lambda d: d.update(mass="7770 m"), "mass", "not a mass unit"),
    (lambda d: d.update(mass="-7770 kg"), "mass", "must be > 0"),
    (lambda d: d["gears"][0].update(inflation="0 bar"), "gears[0].inflation", "> 0"),
    (lambda d: d["gears"][0].update(tire="480/80X46"), "gears[0].tire", "480/80X46"),
    (lambda d: d["cog"].update(x="3.5 m"), "gears", "centre of gravity"),
    (lambda d: d["gears"][2].update(type="hover"), "gears[2].type", "one of"),
    (lambda d: d["implement"].update(carried_fraction=1.5), "implement.carried_fraction",
     "outside"),
    (lambda d: d["gears"][3].update(name="front_left"), "gears", "uniquely"),
])
def test_vehicle_errors_name_file_and_key(tmp_path, edit, key, words):
    path = _variant(tmp_path, TRACTOR, edit)
    with pytest.raises(ConfigError) as info:
        load_vehicle(path)
    assert info.value.key == key
    assert str(path) in str(info.value) and key in str(info.value)
    assert words in str(info.value)


def test_track_roller_outside_track_names_key(tmp_path):
    path = _variant(tmp_path, CRAWLER, lambda d: d["gears"][0]["rollers"].append("1.6 m"))
    with pytest.raises(ConfigError, match=r"gears\[0\]\.rollers: .*within"):
        load_vehicle(path)


def test_unreadable_and_non_mapping_files(tmp_path):
    with pytest.raises(ConfigError, match="cannot read"):
        load_vehicle(tmp_path / "absent.yaml")
    bad = tmp_path / "list.yaml"
    bad.write_text("- 1\n- 2\n")
    with pytest.raises(ConfigError, match="expected a mapping"):
        load_vehicle(bad)


def test_seed000_soil_matches_table1():
    soil = load_soil(SOIL)
    assert soil.kc == pytest.approx(24.9e3) and soil.kphi == pytest.approx(3.573e6)
    assert soil.n == 1.09 and soil.cohesion_pa == pytest.approx(2.5e3)
    assert soil.friction_angle_rad == pytest.approx(math.radians(28.2))
    assert soil.shear_modulus_k_m == pytest.approx(0.041) and soil.concentration_factor == 2
    assert soil.strength_profile().at(0.3) == pytest.approx(90e3)


def test_soil_pedotransfer_block(tmp_path):
    def edit(d):
        d.update(clay_fraction=0.15, matric_suction="10 kPa")
        d["precompression"] = {"depths": ["0 m", "0.5 m"], "pedotransfer": "severiano_2013"}
    soil = load_soil(_variant(tmp_path, SOIL, edit))
    # Severiano et al. (2013), clay <= 20 %: Pc = 129 h^0.15 kPa with h = 10 kPa
    assert soil.strength_profile().at(0.2) == pytest.approx(129e3 * 10**0.15)


@pytest.mark.parametrize(("edit", "key"), [
    (lambda d: d.update(cohesion="2.5 m"), "cohesion"),
    (lambda d: d.update(friction_angle="-3 deg"), "friction_angle"),
    (lambda d: d.update(porosity=0.4), "porosity"),
    (lambda d: d.pop("kc"), "kc"),
    (lambda d: d.update(n="1.09"), "n"),
    (lambda d: d["precompression"]["pc"].__setitem__(1, "-5 kPa"), "precompression.pc[1]"),
    (lambda d: d["precompression"]["depths"].__setitem__(0, "0 kPa"),
     "precompression.depths[0]"),
])
def test_soil_errors_name_file_and_key(tmp_path, edit, key):
    path = _variant(tmp_path, SOIL, edit)
    with pytest.raises(ConfigError) as info:
        load_soil(path)
    assert info.value.key == key and str(path) in str(info.value)


def test_dataclasses_reject_impossible_values():
    from soilcomp_ros.physics.tires import parse_tire_size

    tire = parse_tire_size("480/80R46")
    wheels = (Wheel("a", 1.0, 0.9, tire, 1.8e5, 1.8e5), Wheel("b", -1.0, -0.9, tire, 1.8e5, 1.8e5))
    with pytest.raises(ValueError, match="mass_kg"):
        Vehicle("v", -1.0, 1.0, wheels)
    with pytest.raises(ValueError, match="inflation_pa"):
        Wheel("a", 1.0, 0.9, tire, math.nan, 1.8e5)
    with pytest.raises(ValueError, match="support"):
        Track("t", 0.0, 1.0, 2.88, 0.51, (-1.0, 1.0), support="round")
    with pytest.raises(ValueError, match="carried_fraction"):
        Implement(1000.0, -2.0, 0.7, carried_fraction=-0.1)
    with pytest.raises(ValueError, match="hitch.x_m"):
        Hitch(math.inf, 0.5)
    with pytest.raises(ValueError, match="gears"):
        Vehicle("v", 1000.0, 1.0, (wheels[0], Wheel("b", 2.0, -0.9, tire, 1.8e5, 1.8e5)))
