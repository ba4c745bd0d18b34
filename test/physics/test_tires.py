import math

import pytest

from soilcomp_ros.physics.tires import parse_tire_size, recommended_inflation_pa


def test_rear_tire_of_seed_000():
    # seed 000 section 4.1 and Table 1: rear 480/80R46
    tire = parse_tire_size("480/80R46")
    assert tire.width_m == pytest.approx(0.480)
    assert tire.aspect_ratio == pytest.approx(0.80)
    assert tire.rim_diameter_m == pytest.approx(46 * 0.0254)
    assert tire.section_height_m == pytest.approx(0.384)
    assert tire.diameter_m == pytest.approx(1.1684 + 2 * 0.384)
    assert tire.radius_m == pytest.approx(tire.diameter_m / 2)


def test_front_tire_of_seed_000_table_1():
    # Table 1 prints "tire outer diameter (r) 762 mm" and "tire width (b) 420 mm" for the
    # 420/90R30 front tire. 762 mm is exactly the 30 in rim diameter; the outer diameter of the
    # designation is 0.762 + 2 * 0.42 * 0.90 = 1.518 m (its radius, 759 mm, is also close to
    # the printed number). We implement the designation; the test records both readings.
    tire = parse_tire_size("420/90R30")
    assert tire.width_m == pytest.approx(0.420)
    assert tire.rim_diameter_m == pytest.approx(0.762)
    assert tire.diameter_m == pytest.approx(1.518)
    assert tire.radius_m == pytest.approx(0.759)
    assert abs(tire.radius_m - 0.762) < 0.005


@pytest.mark.parametrize(("text", "width", "aspect", "rim_in"), [
    ("650/65R38", 0.650, 0.65, 38),
    ("IF 710/70R42", 0.710, 0.70, 42),
    ("VF 480/80 R46 161D", 0.480, 0.80, 46),
    ("480/80R46 158A8/155B", 0.480, 0.80, 46),
    ("540/65R28", 0.540, 0.65, 28),  # seed 004 Table 3, tire TA
    ("420/70R30", 0.420, 0.70, 30),  # seed 004 Table 3, tire TB
    ("  420/90r30 ", 0.420, 0.90, 30),
])
def test_metric_designations(text, width, aspect, rim_in):
    tire = parse_tire_size(text)
    assert (tire.width_m, tire.aspect_ratio) == pytest.approx((width, aspect))
    assert tire.rim_diameter_m == pytest.approx(rim_in * 0.0254)


@pytest.mark.parametrize("text", ["18.4R38", "18.4-38"])
def test_inch_series_is_the_85_series_equivalent(text):
    # 18.4R38 is the 460/85R38 equivalent: width 18.4 in, nominal aspect 0.85
    tire = parse_tire_size(text)
    assert tire.width_m == pytest.approx(18.4 * 0.0254)
    assert tire.aspect_ratio == pytest.approx(0.85)
    assert tire.diameter_m == pytest.approx(parse_tire_size("460/85R38").diameter_m, rel=0.02)


@pytest.mark.parametrize("text", ["", "480/80", "480-80R46", "R46", "480/80R46x", "48/80R46",
                                  "480/8R46", "480/150R46", "tractor", "480/80R4.6"])
def test_garbled_sizes_raise_naming_the_size(text):
    with pytest.raises(ValueError, match="tire size"):
        parse_tire_size(text)


def test_non_string_raises():
    with pytest.raises(ValueError, match="tire size"):
        parse_tire_size(480)


def test_recommended_inflation_follows_the_tra_load_exponent():
    # load capacity ~ p^0.585: 20 % more load needs 1.2^(1/0.585) = 1.366 times the pressure
    assert recommended_inflation_pa(24e3, 20e3, 160e3) == pytest.approx(
        160e3 * 1.2 ** (1 / 0.585))
    assert recommended_inflation_pa(20e3, 20e3, 160e3) == pytest.approx(160e3)
    assert recommended_inflation_pa(30e3, 20e3, 100e3, exponent=1.0) == pytest.approx(150e3)
    # monotone in the load
    assert recommended_inflation_pa(10e3, 20e3, 160e3) < 160e3


@pytest.mark.parametrize(("args", "name"), [
    ((-1.0, 20e3, 160e3), "load_n"), ((math.nan, 20e3, 160e3), "load_n"),
    ((1e3, 0.0, 160e3), "reference_load_n"), ((1e3, 2e3, math.inf), "reference_inflation_pa"),
])
def test_recommended_inflation_bad_inputs(args, name):
    with pytest.raises(ValueError, match=name):
        recommended_inflation_pa(*args)


def test_recommended_inflation_bad_exponent():
    with pytest.raises(ValueError, match="exponent"):
        recommended_inflation_pa(1e3, 2e3, 1e5, exponent=0.0)
