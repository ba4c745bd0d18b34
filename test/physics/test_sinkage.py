import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from soilcomp_ros.physics.sinkage import (
    BEKKER_PRESETS,
    BekkerParameters,
    bekker_pressure,
    bekker_sinkage,
    reece_sinkage,
    wheel_contact_stiffness,
    wheel_sinkage,
)
from soilcomp_ros.physics.tires import parse_tire_size

NGL, USL = BEKKER_PRESETS["north_gower_loam"], BEKKER_PRESETS["upland_sandy_loam"]
TA, TB = parse_tire_size("540/65R28"), parse_tire_size("420/70R30")  # seed 004 Table 3


def test_presets_are_the_papers_tables_in_si():
    # seed 004 Table 4 (kN/m^(n+1), kN/m^(n+2)); seed 000 Table 1 (N/m^(n+1), N/m^(n+2))
    assert (NGL.kc, NGL.kphi, NGL.n) == (41.6e3, 2471e3, 0.73)
    assert (USL.kc, USL.kphi, USL.n) == (65.5e3, 1418e3, 0.97)
    black = BEKKER_PRESETS["black_soil_sandy_loam"]
    assert (black.kc, black.kphi, black.n) == (24.9e3, 3.573e6, 1.09)


def test_bekker_eq_3_by_hand():
    # seed 004 eq. 3 for NGL, b = 0.54 m, z = 2 cm: (41.6e3/0.54 + 2471e3) * 0.02^0.73
    expected = (41.6e3 / 0.54 + 2471e3) * 0.02**0.73
    assert bekker_pressure(0.02, 0.54, NGL) == pytest.approx(expected)
    assert expected == pytest.approx(146.54e3, rel=1e-4)


@settings(max_examples=50, deadline=None, database=None)
@given(st.floats(1e3, 1e6), st.floats(0.1, 2.0),
       st.sampled_from(sorted(BEKKER_PRESETS)))
def test_bekker_sinkage_inverts_the_pressure(pressure, width, name):
    soil = BEKKER_PRESETS[name]
    z = bekker_sinkage(pressure, width, soil)
    assert bekker_pressure(z, width, soil) == pytest.approx(pressure, rel=1e-9)


def test_bekker_sinkage_is_vectorised_and_zero_at_zero():
    z = bekker_sinkage(np.array([0.0, 50e3, 100e3]), 0.5, USL)
    assert z[0] == 0.0 and 0.0 < z[1] < z[2]


@settings(max_examples=50, deadline=None, database=None)
@given(st.floats(1e3, 5e5), st.floats(0.2, 1.5), st.floats(1e3, 1e5), st.floats(1e5, 5e6),
       st.floats(0.3, 1.5))
def test_reece_sinkage_satisfies_seed_002_eq_15(pressure, width, kc2, kphi2, n):
    z = reece_sinkage(pressure, width, kc2, kphi2, n)
    assert (kc2 + width * kphi2) * (z / width) ** n == pytest.approx(pressure, rel=1e-9)


# seed 004 Table 5: estimated sinking (m) and equivalent contact stiffness (N/m), rear tire at
# 32 kN. The paper does not print its area model; the flat pressure of eq. 3 on the chord area
# b * 2 sqrt(D z - z^2) of the nominal outer diameter reproduces all four rows 2-3 % low in
# both sinkage and stiffness. The printed sinkages correspond to a diameter about 6-7 % smaller
# (a loaded radius, perhaps). We implement the formula and record both numbers.
TABLE_5 = [
    # soil, tire, printed z, printed stiffness, formula z, formula stiffness
    (NGL, TA, 0.024, 1.70e6, 0.0234, 1.67e6),
    (NGL, TB, 0.030, 1.36e6, 0.0291, 1.34e6),
    (USL, TA, 0.063, 0.77e6, 0.0614, 0.754e6),
    (USL, TB, 0.075, 0.65e6, 0.0732, 0.630e6),
]


@pytest.mark.parametrize(("soil", "tire", "paper_z", "paper_k", "formula_z", "formula_k"),
                         TABLE_5)
def test_seed_004_table_5(soil, tire, paper_z, paper_k, formula_z, formula_k):
    z = wheel_sinkage(32e3, tire.width_m, tire.diameter_m, soil)
    k = wheel_contact_stiffness(32e3, tire.width_m, tire.diameter_m, soil)
    assert z == pytest.approx(formula_z, abs=1e-4)
    assert k == pytest.approx(formula_k, rel=5e-3)
    assert z == pytest.approx(paper_z, rel=0.04)
    assert k == pytest.approx(paper_k, rel=0.04)
    assert z < paper_z  # the formula is consistently a little shallower than the print


def test_stiffness_is_the_derivative_of_the_load():
    b, d = TA.width_m, TA.diameter_m
    z1, z2 = wheel_sinkage(31.9e3, b, d, NGL), wheel_sinkage(32.1e3, b, d, NGL)
    assert wheel_contact_stiffness(32e3, b, d, NGL) == pytest.approx(200.0 / (z2 - z1), rel=1e-3)


def test_sinkage_to_the_axle_raises():
    with pytest.raises(ValueError, match="axle"):
        wheel_sinkage(1e7, 0.3, 1.0, USL)


@pytest.mark.parametrize(("kc", "kphi", "n", "name"), [
    (-1.0, 1e6, 1.0, "kc"), (1e3, math.nan, 1.0, "kphi"), (1e3, 1e6, 0.0, "n"),
    (1e3, 1e6, 4.0, "n"), (0.0, 0.0, 1.0, "kc \\+ kphi"), (1e3, 1e6, math.inf, "n"),
])
def test_bad_bekker_parameters(kc, kphi, n, name):
    with pytest.raises(ValueError, match=name):
        BekkerParameters(kc, kphi, n)


@pytest.mark.parametrize(("call", "name"), [
    (lambda: bekker_sinkage(-1.0, 0.5, NGL), "pressure_pa"),
    (lambda: bekker_sinkage(math.nan, 0.5, NGL), "pressure_pa"),
    (lambda: bekker_sinkage(1e4, 0.0, NGL), "width_m"),
    (lambda: bekker_pressure(-0.01, 0.5, NGL), "sinkage_m"),
    (lambda: reece_sinkage(1e4, -0.5, 1e3, 1e6, 1.0), "width_m"),
    (lambda: reece_sinkage(1e4, 0.5, 1e3, 1e6, math.nan), "n"),
    (lambda: wheel_sinkage(-3e4, 0.5, 1.5, NGL), "load_n"),
    (lambda: wheel_sinkage(3e4, 0.5, 0.0, NGL), "diameter_m"),
])
def test_bad_inputs_name_the_parameter(call, name):
    with pytest.raises(ValueError, match=name):
        call()

