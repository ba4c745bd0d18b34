import functools
import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from soilcomp_ros.physics.contact import (
    CellLattice,
    ContactPatch,
    keller_contact,
    paper_contact,
    track_contact,
)
from soilcomp_ros.physics.sinkage import BEKKER_PRESETS
from soilcomp_ros.physics.stress import (
    InfluenceKernel,
    StressProfile,
    circular_axis_stress,
    patch_profile,
    point_stress,
    superpose,
)
from soilcomp_ros.physics.tires import parse_tire_size

REAR = parse_tire_size("480/80R46")
DEPTHS = np.arange(0.0, 1.0001, 0.025)
LATERAL = np.array([-0.2, -0.1, 0.0, 0.1, 0.2])
FAST = settings(max_examples=25, deadline=None, database=None)


def raw_patch(lattice, loads):
    """Build a patch from explicit cell loads (for tests of the propagation alone)."""
    loads = np.asarray(loads, dtype=float)
    area = np.count_nonzero(loads) * lattice.cell_m**2
    return ContactPatch(area, 0.0, 0.0, loads.sum() / area, loads.max() / lattice.cell_m**2,
                        math.nan, "test", lattice, loads)


def point_load_patch(load_n, cell_m=0.01):
    lattice = CellLattice(cell_m, 0, 0)
    return raw_patch(lattice, [[load_n]])


def uniform_disc(q_pa, radius_m, cell_m):
    lattice = CellLattice.covering(2 * radius_m, 2 * radius_m, cell_m)
    inside = np.hypot(lattice.x_m[:, None], lattice.y_m[None, :]) <= radius_m
    return raw_patch(lattice, inside * q_pa * cell_m**2)


# ---- closed forms --------------------------------------------------------------------------

@pytest.mark.parametrize("v", [2.0, 3.0, 5.0])
def test_single_point_load_is_seed_000_eq_21(v):
    # sigma_z = v P z^v / (2 pi r^(v+2)); mean normal = sigma_R / 3 with sigma_R = sigma_z / cos^2
    load, depths, lateral = 10e3, np.array([0.1, 0.3, 0.7]), np.array([0.0, 0.15, -0.4])
    profile = patch_profile(point_load_patch(load), depths, lateral, v, "point")
    z, y = depths[:, None], lateral[None, :]
    r = np.hypot(z, y)
    expected = v * load * z**v / (2 * math.pi * r ** (v + 2))
    np.testing.assert_allclose(profile.vertical_pa, expected, rtol=1e-12)
    np.testing.assert_allclose(profile.mean_normal_pa, expected * r**2 / z**2 / 3, rtol=1e-12)


def test_circular_axis_stress_eq_15_by_hand():
    # q = 100 kPa, R = 0.2 m, z = 0.2 m, v = 3: 100 (1 - (1/sqrt 2)^3) = 64.64 kPa
    assert circular_axis_stress(100e3, 0.2, 0.2, 3.0) == pytest.approx(64.645e3, rel=1e-4)
    assert circular_axis_stress(100e3, 0.2, 0.0, 3.0) == 100e3
    np.testing.assert_allclose(circular_axis_stress(1.0, 0.3, [0.0, 0.3], 2.0), [1.0, 0.5])


@FAST
@given(st.floats(0.08, 0.25), st.floats(10e3, 300e3), st.floats(1.5, 8.0))
def test_discretised_uniform_disc_matches_eq_15_on_its_axis(radius, q, v):
    cell = 0.005
    patch = uniform_disc(q, radius, cell)
    depths = np.array([0.05, 0.1, 0.2, 0.4, 0.8])
    profile = patch_profile(patch, depths, [0.0], v, "disc")
    radius_eff = math.sqrt(np.count_nonzero(patch.cell_load_n) * cell**2 / math.pi)
    np.testing.assert_allclose(profile.vertical_pa[:, 0],
                               circular_axis_stress(q, radius_eff, depths, v), rtol=0.01)


@FAST
@given(st.floats(0.05, 0.4), st.floats(2.0, 10.0),
       st.lists(st.floats(0.0, 5e3), min_size=9, max_size=9).filter(lambda w: sum(w) > 1.0))
def test_vertical_stress_integrated_over_a_plane_is_the_load(z, v, weights):
    # a point load loses cos^v(theta) beyond the plane's edge: at 20 z that is < 0.3 %
    lattice = CellLattice(0.02, 1, 1)
    patch = raw_patch(lattice, np.reshape(weights, (3, 3)))
    step = z / 8
    grid = np.arange(-20 * z, 20 * z + step / 2, step)
    kernel = InfluenceKernel(lattice, [z], grid, v, x_planes_m=grid)
    vertical, _ = kernel.stresses(patch)
    assert vertical.sum() * step**2 == pytest.approx(patch.load_n, rel=0.01)


def test_surface_row_is_the_contact_stress():
    patch = keller_contact(40e3, REAR, 180e3, 180e3)
    kernel = InfluenceKernel(patch.lattice, [0.0], patch.lattice.y_m, 2.0, dtype=np.float64)
    profile = kernel.profile(patch, "surface")
    centre_row = patch.cell_load_n[patch.lattice.half_nx] / patch.lattice.cell_m**2
    np.testing.assert_allclose(profile.vertical_pa[0], centre_row, rtol=1e-12, atol=1e-9)
    np.testing.assert_allclose(profile.mean_normal_pa[0], centre_row, rtol=1e-12, atol=1e-9)
    outside = InfluenceKernel(patch.lattice, [0.0], [2.0], 2.0).profile(patch, "off")
    assert outside.vertical_pa[0, 0] == 0.0


# ---- properties of the propagation ---------------------------------------------------------

@FAST
@given(st.floats(10e3, 60e3), st.floats(80e3, 250e3), st.floats(1.5, 8.0))
def test_stress_under_a_uniform_tire_patch_decays_with_depth(load, inflation, v):
    patch = paper_contact(load, REAR, inflation, BEKKER_PRESETS["north_gower_loam"],
                          cone_index_pa=1.5e6)
    profile = patch_profile(patch, DEPTHS, [0.0], v, "centre")
    centre = profile.vertical_pa[:, 0]
    assert centre[0] == pytest.approx(patch.mean_stress_pa, rel=0.02)
    # the first 2.5 cm (2.5 cells) carry a discretisation ripple of order 1e-4
    assert centre[1] < centre[0] * (1 + 1e-3)
    assert np.all(np.diff(centre[1:]) < 0.0)
    assert np.all(np.diff(profile.mean_normal_pa[1:, 0]) < 0.0)


@functools.cache
def rear_kernel(v):
    """Kernel on the lattice of the longest rear patch tested (lowest p / p_rec)."""
    return InfluenceKernel(keller_contact(10e3, REAR, 80e3, 180e3).lattice, DEPTHS, LATERAL, v)


CONCENTRATIONS = st.sampled_from([1.5, 2.0, 3.0, 4.0, 5.0, 6.0, 8.0, 10.0])


@FAST
@given(st.floats(10e3, 60e3), st.floats(80e3, 250e3), st.sampled_from([1.5, 2, 3, 4, 5, 6]))
def test_keller_stress_decays_with_depth_below_its_lateral_structure(load, inflation, v):
    # Keller's stress peaks off-centre (at b/2 - 1/delta, 1/delta = 0.17 m here), so in the top
    # ~15 cm single points between the peaks may gain stress with depth (physically, and
    # confirmed with 2.5 mm cells). Below 20 cm every point under the tire loses stress for
    # the usual v <= 6; a very concentrated v = 10 still gathers stress under the tire edges
    # down to ~25 cm.
    patch = keller_contact(load, REAR, inflation, 180e3, cells=rear_kernel(v).lattice)
    vertical = rear_kernel(v).profile(patch, "keller").vertical_pa
    deep = DEPTHS >= 0.2
    assert np.all(np.diff(vertical[deep], axis=0) < 0.0)
    assert np.all(vertical[deep][0] < vertical[0].max())


@FAST
@given(st.floats(10e3, 60e3), CONCENTRATIONS)
def test_symmetric_load_gives_a_symmetric_profile(load, v):
    patch = keller_contact(load, REAR, 160e3, 180e3, cells=rear_kernel(v).lattice)
    profile = rear_kernel(v).profile(patch, "sym")
    # the default float32 kernel sums mirrored rows in different orders: rounding ~1e-7
    np.testing.assert_allclose(profile.vertical_pa, profile.vertical_pa[:, ::-1], rtol=1e-5)
    np.testing.assert_allclose(profile.mean_normal_pa, profile.mean_normal_pa[:, ::-1],
                               rtol=1e-5)


@FAST
@given(st.lists(st.floats(0.0, 1e3), min_size=25, max_size=25),
       st.lists(st.floats(0.0, 1e3), min_size=25, max_size=25), st.floats(1.5, 10.0),
       st.sampled_from([(0.0,), (0.0, 0.5, -1.0)]))
def test_more_load_never_lowers_stress(base, extra, v, planes):
    lattice = CellLattice(0.02, 2, 2)
    kernel = InfluenceKernel(lattice, DEPTHS, LATERAL, v, x_planes_m=planes)
    low = raw_patch(lattice, np.reshape(base, (5, 5)) + 1e-3)
    high = raw_patch(lattice, low.cell_load_n + np.reshape(extra, (5, 5)))
    for before, after in zip(kernel.stresses(low), kernel.stresses(high), strict=True):
        assert np.all(after >= before)


def test_lateral_shift_raises_stress_on_the_loaded_side():
    # seed 000 section 4.3.3: inner and outer stress change in opposite directions
    centred = keller_contact(35e3, REAR, 180e3, 180e3)
    shifted = keller_contact(35e3, REAR, 180e3, 180e3, lateral_shift_m=0.04)
    kernel = InfluenceKernel(centred.lattice, [0.1, 0.2, 0.3], [-0.16, 0.0, 0.16], 2.0)
    before, after = kernel.profile(centred, "c"), kernel.profile(shifted, "s")
    assert np.all(after.vertical_pa[:, 2] > before.vertical_pa[:, 2])  # left (+y)
    assert np.all(after.vertical_pa[:, 0] < before.vertical_pa[:, 0])  # right


# ---- the kernel ----------------------------------------------------------------------------

def test_folded_kernel_equals_the_unfolded_one():
    patch = keller_contact(35e3, REAR, 150e3, 180e3, lateral_shift_m=0.03)
    folded = InfluenceKernel(patch.lattice, DEPTHS, LATERAL, 3.0, dtype=np.float64)
    unfolded = InfluenceKernel(patch.lattice, DEPTHS, LATERAL, 3.0, x_planes_m=(0.0, 1.0),
                               dtype=np.float64)
    for a, b in zip(folded.stresses(patch), unfolded.stresses(patch), strict=True):
        np.testing.assert_allclose(a[0], b[0], rtol=1e-12)


def direct_stresses(patch, planes, depths, lateral, v):
    """Seed 000 eq. 21 summed cell by cell: (2, planes, depths, lateral), Pa."""
    loads = patch.cell_load_n.ravel()
    x, y = patch.cell_x_m.ravel(), patch.cell_y_m.ravel()
    out = np.zeros((2, len(planes), len(depths), len(lateral)))
    for i, plane in enumerate(planes):
        for j, z in enumerate(depths):
            for k, point in enumerate(lateral):
                r2 = (x - plane) ** 2 + (y - point) ** 2 + z**2
                radial = v * loads / (2 * math.pi * r2) * (z * z / r2) ** (v / 2 - 1)
                out[:, i, j, k] = (radial * z * z / r2).sum(), (radial / 3).sum()
    return out


def test_planes_at_plus_and_minus_x_share_rows_for_an_asymmetric_patch():
    # a track's planes at -+x: the even part of one row serves both, the odd part with
    # opposite signs; the plane through the centre has no odd part
    planes = (-1.3, -0.7, 0.0, 0.7, 1.3)
    lattice = CellLattice(0.04, 8, 3)
    patch = raw_patch(lattice, np.random.default_rng(7).random(lattice.shape) * 50.0)
    depths = np.array([0.05, 0.3, 0.8])
    kernel = InfluenceKernel(lattice, depths, LATERAL, 3.0, x_planes_m=planes,
                             dtype=np.float64)
    assert kernel._even.shape[1] == 2 * 3 * depths.size * LATERAL.size   # planes 0, 0.7, 1.3
    assert kernel._odd.shape[1] == 2 * 2 * depths.size * LATERAL.size    # 0.7, 1.3
    np.testing.assert_allclose(kernel.stacked(patch),
                               direct_stresses(patch, planes, depths, LATERAL, 3.0),
                               rtol=1e-12)
    vertical = kernel.stresses(patch)[0]
    assert not np.allclose(vertical[0], vertical[-1]), "the patch is asymmetric"


@pytest.mark.parametrize("planes", [(0.0,), (0.5,), (0.0, 1.5), (-0.4, 0.4, 2.0)])
def test_patches_on_any_smaller_or_finer_lattice_fold_onto_the_kernel(planes):
    # embedded (same cells), summed into blocks (finer cells), a centre row alone: each cell
    # goes to the kernel cell its centre falls in, even and odd parts alike
    kernel = InfluenceKernel(CellLattice(0.04, 6, 4), [0.2, 0.5], LATERAL, 3.0,
                             x_planes_m=planes, dtype=np.float64)
    rng = np.random.default_rng(3)
    for sub in (CellLattice(0.04, 6, 4), CellLattice(0.04, 2, 3), CellLattice(0.04, 0, 2),
                CellLattice(0.02, 9, 5), CellLattice(0.01, 1, 0)):
        patch = raw_patch(sub, rng.random(sub.shape))
        rows = np.rint(sub.x_m / 0.04).astype(int)
        columns = np.rint(sub.y_m / 0.04).astype(int)
        blocks = np.zeros(kernel.lattice.shape)
        np.add.at(blocks, (rows[:, None] + 6, columns[None, :] + 4), patch.cell_load_n)
        reference = raw_patch(kernel.lattice, blocks)
        np.testing.assert_allclose(kernel.stacked(patch),
                                   direct_stresses(reference, planes, [0.2, 0.5], LATERAL, 3.0),
                                   rtol=1e-12)


def test_smaller_patch_embeds_in_a_larger_lattice():
    patch = keller_contact(25e3, REAR, 180e3, 180e3)
    big = CellLattice(patch.lattice.cell_m, patch.lattice.half_nx + 7, patch.lattice.half_ny + 3)
    kernel_big = InfluenceKernel(big, DEPTHS, LATERAL, 2.0, dtype=np.float64)
    own = patch_profile(patch, DEPTHS, LATERAL, 2.0, "own")
    np.testing.assert_allclose(kernel_big.profile(patch, "big").vertical_pa, own.vertical_pa,
                               rtol=1e-12)
    with pytest.raises(ValueError, match="does not fit"):
        InfluenceKernel(CellLattice(0.01, 3, 3), DEPTHS, LATERAL, 2.0).stresses(patch)


def test_offset_plane_sees_the_patch_from_the_side():
    # a plane 2 m ahead of a wheel: far smaller stress, symmetric in +-x
    patch = keller_contact(30e3, REAR, 180e3, 180e3)
    kernel = InfluenceKernel(patch.lattice, [0.3, 0.6], [0.0], 3.0, x_planes_m=(0.0, 2.0, -2.0))
    vertical, _ = kernel.stresses(patch)
    assert np.all(vertical[1] < 0.05 * vertical[0])
    np.testing.assert_allclose(vertical[1], vertical[2], rtol=1e-5)


def test_off_centre_plane_of_a_patch_symmetric_in_x_is_the_direct_sum():
    # the odd part of K multiplies L_i - L_-i, exactly zero here
    patch = keller_contact(30e3, REAR, 160e3, 180e3, lateral_shift_m=0.02)
    assert np.array_equal(patch.cell_load_n, patch.cell_load_n[::-1])
    depths, lateral = np.array([0.1, 0.4]), np.array([-0.3, 0.0, 0.25])
    kernel = InfluenceKernel(patch.lattice, depths, lateral, 2.0, x_planes_m=(1.3,),
                             dtype=np.float64)
    vertical, _ = kernel.stresses(patch)
    dx = patch.cell_x_m.ravel() - 1.3
    dy = patch.cell_y_m.ravel()[None, :] - lateral[:, None]
    for i, z in enumerate(depths):
        r2 = dx**2 + dy**2 + z**2
        direct = (2.0 * patch.cell_load_n.ravel() * z**2 / (2 * math.pi * r2**2)).sum(axis=1)
        np.testing.assert_allclose(vertical[0, i], direct, rtol=1e-10)


@pytest.mark.parametrize("plane", [0.0, 0.7, -2.0])
def test_kernel_matches_direct_summation_for_an_asymmetric_track(plane):
    # a track patch is not symmetric in x: off-centre planes need the odd part of K too
    x = np.linspace(-1.0, 1.0, 11)
    patch = track_contact(x, 30e3 + 15e3 * x, 0.4)
    depths, lateral = np.array([0.1, 0.4]), np.array([-0.3, 0.0, 0.25])
    vertical, _ = InfluenceKernel(patch.lattice, depths, lateral, 4.0, x_planes_m=(plane,),
                                  dtype=np.float64).stresses(patch)
    dx = patch.cell_x_m.ravel() - plane
    dy = patch.cell_y_m.ravel()[None, :] - lateral[:, None]
    for i, z in enumerate(depths):
        r = np.sqrt(dx**2 + dy**2 + z**2)
        direct = (4.0 * patch.cell_load_n.ravel() * z**4 / (2 * math.pi * r**6)).sum(axis=1)
        np.testing.assert_allclose(vertical[0, i], direct, rtol=1e-10)


def test_large_kernels_are_built_in_chunks():
    patch = keller_contact(30e3, REAR, 180e3, 180e3)
    planes = np.linspace(-2.0, 2.0, 9)
    built = InfluenceKernel(patch.lattice, DEPTHS, LATERAL, 3.0, x_planes_m=planes,
                            dtype=np.float64)
    vertical, _ = built.stresses(patch)
    for k, plane in enumerate(planes[::4]):
        single = patch_profile(patch, DEPTHS, LATERAL, 3.0, "one", plane_x_m=plane)
        np.testing.assert_allclose(vertical[4 * k], single.vertical_pa, rtol=1e-12)


def test_default_float32_kernel_agrees_with_float64():
    patch = keller_contact(30e3, REAR, 180e3, 180e3)
    exact = InfluenceKernel(patch.lattice, DEPTHS, LATERAL, 3.0, dtype=np.float64)
    single = InfluenceKernel(patch.lattice, DEPTHS, LATERAL, 3.0)
    for a, b in zip(exact.stresses(patch), single.stresses(patch), strict=True):
        np.testing.assert_allclose(b, a, rtol=1e-5, atol=1e-3)


def test_profiles_in_the_vehicle_frame_superpose_gears():
    # rear-left at y = +0.95 m, front-left 2.9 m ahead: profile under the rear axle
    rear = keller_contact(25e3, REAR, 180e3, 180e3)
    lateral = np.array([0.79, 0.95, 1.11])
    in_vehicle = InfluenceKernel(rear.lattice, DEPTHS, lateral, 2.0, gear_y_m=0.95,
                                 dtype=np.float64).profile(rear, "rear_left")
    own = patch_profile(rear, DEPTHS, lateral - 0.95, 2.0, "own")
    np.testing.assert_allclose(in_vehicle.vertical_pa, own.vertical_pa, rtol=1e-12)
    front = keller_contact(17e3, parse_tire_size("420/90R30"), 160e3, 160e3)
    from_front = InfluenceKernel(front.lattice, DEPTHS, lateral, 2.0, gear_x_m=2.9,
                                 gear_y_m=0.95).profile(front, "front_left")
    assert from_front.plane_x_m == 0.0
    total = superpose("left side", [in_vehicle, from_front])
    assert np.all(total.vertical_pa >= in_vehicle.vertical_pa)
    assert np.all(total.vertical_pa[-1] > in_vehicle.vertical_pa[-1])  # felt at 1 m
    with pytest.raises(ValueError, match="gear_y_m"):
        InfluenceKernel(rear.lattice, DEPTHS, lateral, 2.0, gear_y_m=math.nan)


def test_superpose_sums_gears_and_checks_grids():
    patch = keller_contact(30e3, REAR, 180e3, 180e3)
    left = patch_profile(patch, DEPTHS, LATERAL, 3.0, "left")
    both = superpose("axle", [left, left])
    assert isinstance(both, StressProfile) and both.name == "axle"
    np.testing.assert_allclose(both.vertical_pa, 2 * left.vertical_pa)
    other = patch_profile(patch, DEPTHS, LATERAL, 2.0, "v2")
    with pytest.raises(ValueError, match="different grid"):
        superpose("bad", [left, other])
    with pytest.raises(ValueError, match="empty"):
        superpose("none", [])


# ---- bad inputs ----------------------------------------------------------------------------

@pytest.mark.parametrize("v", [1.0, 0.5, 10.5, math.nan, math.inf, -3.0])
def test_concentration_factor_out_of_range(v):
    with pytest.raises(ValueError, match="concentration_factor"):
        InfluenceKernel(CellLattice(0.01, 1, 1), DEPTHS, LATERAL, v)
    with pytest.raises(ValueError, match="concentration_factor"):
        circular_axis_stress(1e5, 0.2, 0.3, v)


@pytest.mark.parametrize(("depths", "lateral", "planes", "name"), [
    ([-0.1, 0.2], LATERAL, (0.0,), "depths_m"),
    ([math.nan], LATERAL, (0.0,), "depths_m"),
    (DEPTHS, [], (0.0,), "lateral_m"),
    (DEPTHS, [0.0, math.inf], (0.0,), "lateral_m"),
    (DEPTHS, LATERAL, (math.nan,), "x_planes_m"),
])
def test_bad_grids(depths, lateral, planes, name):
    with pytest.raises(ValueError, match=name):
        InfluenceKernel(CellLattice(0.01, 1, 1), depths, lateral, 3.0, x_planes_m=planes)


@pytest.mark.parametrize(("args", "name"), [
    ((-1.0, 0.2, 0.1, 3.0), "q_pa"), ((1e5, 0.0, 0.1, 3.0), "radius_m"),
    ((1e5, 0.2, -0.1, 3.0), "z_m"), ((math.nan, 0.2, 0.1, 3.0), "q_pa"),
])
def test_circular_bad_inputs(args, name):
    with pytest.raises(ValueError, match=name):
        circular_axis_stress(*args)


@pytest.mark.parametrize("x, y, z", [(0.0, 0.0, 0.1), (0.3, -0.16, 0.2), (-1.2, 0.1, 0.3),
                                     (0.01, 0.02, 0.0), (0.0, 0.5, 0.8)])
def test_point_stress_is_the_kernel_sum_at_that_point(x, y, z):
    patch = keller_contact(30e3, parse_tire_size("480/80R46"), 180e3, 160e3, cells=0.02)
    kernel = patch_profile(patch, [z], [y], 3.0, "p", plane_x_m=x)
    vertical, mean = point_stress(patch, x, y, z, 3.0)
    assert vertical == pytest.approx(kernel.vertical_pa[0, 0], rel=1e-12, abs=1e-9)
    assert mean == pytest.approx(kernel.mean_normal_pa[0, 0], rel=1e-12, abs=1e-9)
    assert vertical > 0
