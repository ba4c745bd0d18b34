"""The soil memory across passes: Pc raised to the stress reached, density on the virgin line."""
import math

import numpy as np
import pytest

from soilcomp_ros.graph import resolve_config
from soilcomp_ros.physics.config import load_soil
from soilcomp_ros.physics.rut import RepeatedLoadSoil, density_after_rut
from soilcomp_ros.physics.soil_memory import CompressionLine, pass_over

LINE = CompressionLine(compression_index=0.12, initial_bulk_density_kg_m3=1300.0)
PC0 = np.array([60e3, 120e3, 100e3])               # three depths of one cell


def passes(stresses, pc0=PC0, cells=4):
    """Drive ``stresses`` (one per pass, Pa per depth) over ``cells`` equal cells x depths."""
    pc = np.broadcast_to(pc0, (cells, pc0.size)).copy()
    ratios = []
    for stress in stresses:
        ratio, pc = pass_over(pc, np.broadcast_to(stress, pc.shape))
        ratios.append(ratio)
    return ratios, pc


def test_a_pass_above_pc_precompresses_the_soil_to_the_stress_reached():
    stress = np.array([90e3, 100e3, 80e3])          # above Pc at 1 depth of 3
    (ratio,), pc = passes([stress])
    np.testing.assert_allclose(ratio, np.broadcast_to(stress / PC0, ratio.shape))
    np.testing.assert_array_equal(pc[0], [90e3, 120e3, 100e3])


def test_a_second_pass_at_the_same_load_does_nothing_more():
    stress = np.array([90e3, 130e3, 80e3])
    (first, second), pc = passes([stress, stress])
    assert first[0].tolist() == pytest.approx([1.5, 130 / 120, 0.8])
    # judged on the new state: where the first pass compacted, the second reaches Pc exactly
    assert second[0].tolist() == pytest.approx([1.0, 1.0, 0.8])
    (_,), pc_once = passes([stress])
    np.testing.assert_array_equal(pc, pc_once)
    np.testing.assert_array_equal(LINE.bulk_density(PC0, pc), LINE.bulk_density(PC0, pc_once))


def test_a_heavier_third_pass_compacts_further_by_the_virgin_line():
    light, heavy = np.array([90e3, 130e3, 80e3]), np.array([120e3, 150e3, 90e3])
    (_, _, third), pc = passes([light, light, heavy])
    assert third[0].tolist() == pytest.approx([120 / 90, 150 / 130, 0.9])
    np.testing.assert_array_equal(pc[0], [120e3, 150e3, 100e3])
    density_two = LINE.bulk_density(PC0, passes([light, light])[1][0])
    density_three = LINE.bulk_density(PC0, pc[0])
    # eq. 2: v falls by lambda ln(sigma_3 / Pc_2) where the third pass exceeded Pc
    v2, v3 = 2650.0 / density_two, 2650.0 / density_three
    np.testing.assert_allclose(v2 - v3, [0.12 * math.log(120 / 90), 0.12 * math.log(150 / 130),
                                         0.0], atol=1e-12)
    assert (density_three > density_two)[:2].all() and density_three[2] == 1300.0


def test_the_density_depends_on_the_largest_stress_alone_not_the_path():
    steps = [np.full(3, s) for s in (130e3, 150e3, 200e3)]
    _, pc_steps = passes(steps)
    _, pc_once = passes([steps[-1]])
    np.testing.assert_allclose(LINE.bulk_density(PC0, pc_steps), LINE.bulk_density(PC0, pc_once))


def test_no_compaction_below_pc():
    _, pc = passes([0.9 * PC0, 0.5 * PC0, np.zeros(3)])
    np.testing.assert_array_equal(pc[0], PC0)
    np.testing.assert_array_equal(LINE.bulk_density(PC0, pc), 1300.0)
    np.testing.assert_array_equal(LINE.settlement_ratio(PC0, pc), 0.0)


def test_density_is_seed001_eq29_of_the_layer_settlement():
    pc = PC0 * np.array([1.5, 2.0, 3.0])
    h_over_h = LINE.settlement_ratio(PC0, pc)
    layer = RepeatedLoadSoil(modulus_pa=16e6, poisson_ratio=0.3, initial_density_kg_m3=1300.0,
                             deformation_depth_m=0.30)
    np.testing.assert_allclose(density_after_rut(0.30 * h_over_h, layer),
                               LINE.bulk_density(PC0, pc), rtol=1e-12)
    # a doubling of Pc with lambda 0.12 from 1300 kg/m3: v 2.0385 -> 1.9553, +4.3 %
    assert LINE.bulk_density(1.0, 2.0) == pytest.approx(2650 / (2650 / 1300 - 0.12 * math.log(2)))
    assert LINE.bulk_density(1.0, 2.0) / 1300 - 1 == pytest.approx(0.0425, abs=5e-4)


def test_the_soil_cannot_get_denser_than_its_particles():
    assert LINE.bulk_density(1.0, 1e300) == pytest.approx(2650.0)


@pytest.mark.parametrize("kwargs", [dict(compression_index=0.0, initial_bulk_density_kg_m3=1300),
                                    dict(compression_index=math.nan,
                                         initial_bulk_density_kg_m3=1300),
                                    dict(compression_index=0.1, initial_bulk_density_kg_m3=2700),
                                    dict(compression_index=0.1, initial_bulk_density_kg_m3=0)])
def test_impossible_lines_are_refused(kwargs):
    with pytest.raises(ValueError, match="must be"):
        CompressionLine(**kwargs)


def test_the_line_of_the_bundled_soil_and_of_a_soil_without_one():
    soil = load_soil(resolve_config("soils/seed000_black_soil.yaml"))
    assert CompressionLine.of(soil) == CompressionLine(0.12, 1300.0)
    assert CompressionLine.of(load_soil(resolve_config("soils/north_gower_loam.yaml"))) is None
