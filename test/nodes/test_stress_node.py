"""stress node, its own process, fed contact patches over DDS, good and bad.

One process serves the module (monitor.yaml, lossless QoS so that a single bad message cannot
be lost on the way). Bad patches give StressProfiles without profiles, not assessed with the
reason, and a WARN on /diagnostics; the node goes on with the next good ones.
"""
import dataclasses
import math
import time

import numpy as np
import pytest

from soilcomp_ros.msg import ContactPatch
from soilcomp_ros.nodes.common import WARN
from test.nodes.graph_harness import (
    Harness,
    NodeProcesses,
    instant_patches,
    reference_model,
    run_node,
)

PATCHES, PROFILES = "/soilcomp/contact_patches", "/soilcomp/stress_profiles"
STRESS_RTOL = 1e-5   # float32 Frohlich kernels


@pytest.fixture(scope="module")
def model():
    return reference_model()


@pytest.fixture(scope="module")
def graph(ros, tmp_path_factory, model):
    nodes = NodeProcesses(["stress"], tmp_path_factory.mktemp("stress"), args=["lossless:=true"])
    harness = Harness()
    try:
        harness.wait_matched([PATCHES], [PROFILES])
        harness.wait_for(lambda: send_until_answered(harness, model), 20.0, "first profiles")
        yield nodes, harness
    finally:
        codes = nodes.stop()
        harness.close()
    assert codes == [0], nodes.output()


def send_until_answered(harness, model) -> bool:
    ns = harness.now_ns()
    harness.publish(PATCHES, instant_patches(model, ns)[0])
    time.sleep(0.3)
    return bool(harness.stamped(PROFILES, ns))


def profiles_at(harness, ns):
    return harness.wait_stamped(PROFILES, ns)


def still_running(harness, model):
    """Check that a good message after a bad one is answered."""
    ns = harness.now_ns()
    harness.publish(PATCHES, instant_patches(model, ns)[0])
    assert profiles_at(harness, ns).profiles


def not_assessed(harness, model, ns, message):
    """Check that the patches stamped ``ns`` gave profiles not assessed, naming ``message``."""
    out = profiles_at(harness, ns)
    assert not out.profiles and message in out.not_assessed_reason, out.not_assessed_reason
    status = harness.wait_check("stress: profiles", WARN, "not assessed")
    assert message in status.message
    still_running(harness, model)


def test_profiles_equal_the_physics_core_with_the_input_stamp(h, model):
    ns = h.now_ns()
    msg, patches = instant_patches(model, ns, accel_y=-1.5)
    h.publish(PATCHES, msg)
    out = profiles_at(h, ns)
    expected = model.profiles(patches)
    assert out.header.frame_id == "base_footprint" and not out.degraded
    assert [p.name for p in out.profiles] == [*model.vehicle.gear_names, "vehicle"]
    for got, ref in zip(out.profiles, [*expected.per_gear, expected.vehicle], strict=True):
        np.testing.assert_allclose(got.vertical_stress, ref.vertical_pa.ravel(),
                                   rtol=STRESS_RTOL, atol=1e-6)
        np.testing.assert_allclose(got.mean_normal_stress, ref.mean_normal_pa.ravel(),
                                   rtol=STRESS_RTOL, atol=1e-6)
        np.testing.assert_allclose(got.depths, ref.depths_m)
        np.testing.assert_allclose(got.lateral_offsets, ref.lateral_m, atol=1e-12)
    h.wait_check("stress: profiles", 0, "profiles from fresh inputs")


def test_degraded_patches_give_degraded_profiles_and_a_warning(h, model):
    reason = "hitch_force: last valid sample is 1.50 s old (timeout 1 s): no hitch force"
    ns = h.now_ns()
    h.publish(PATCHES, instant_patches(model, ns, degraded=reason)[0])
    out = profiles_at(h, ns)
    assert out.degraded and out.degraded_reason == reason
    h.wait_check("stress: profiles", WARN, reason)


@pytest.mark.parametrize("field, value, message", [
    ("load", math.nan, "nan"),
    ("load", math.inf, "inf"),
    ("load", -5e3, "-5000"),
    ("lateral_shift", math.inf, "lateral_shift"),
    ("lateral_shift", 3.0, "outside"),
])
def test_nan_inf_and_out_of_range_patches_are_dropped_with_error(h, model, field, value,
                                                                 message):
    ns = h.now_ns()
    msg = instant_patches(model, ns)[0]
    setattr(msg.patches[0], field, value)
    h.publish(PATCHES, msg)
    not_assessed(h, model, ns, message)


def test_the_profiles_come_from_the_cell_loads_of_the_message(h, model):
    ns = h.now_ns()
    msg, patches = instant_patches(model, ns)
    # move half the load of the first gear's left cells to its right cells: the stress node
    # sums what the message carries, it does not rebuild the patch from the load
    cells = np.array(msg.patches[0].cell_load).reshape(patches[0].cell_load_n.shape)
    half = cells.shape[1] // 2
    cells[:, :half] += 0.5 * cells[:, half + 1:][:, ::-1]
    cells[:, half + 1:] *= 0.5
    msg.patches[0].cell_load = cells.ravel().tolist()
    h.publish(PATCHES, msg)
    out = profiles_at(h, ns)
    moved = [dataclasses.replace(patches[0], cell_load_n=cells), *patches[1:]]
    expected = model.profiles(moved).per_gear[0].vertical_pa.ravel()
    np.testing.assert_allclose(out.profiles[0].vertical_stress, expected, rtol=STRESS_RTOL,
                               atol=1e-6)
    assert not np.allclose(expected, model.profiles(patches).per_gear[0].vertical_pa.ravel(),
                           rtol=1e-2)


def cells_changed(msg, change):
    patch = msg.patches[0]
    cells = list(patch.cell_load)
    if change == "nan cell":
        cells[3] = math.nan
    elif change == "negative cell":
        cells[len(cells) // 2] = -10.0
    elif change == "short":
        cells = cells[:-1]
    elif change == "sum":
        cells = [2.0 * c for c in cells]
    elif change == "cell size":
        patch.cell_size = 0.04
        patch.half_cells_x, patch.half_cells_y = patch.half_cells_x // 2, patch.half_cells_y // 2
        cells = cells[:(2 * patch.half_cells_x + 1) * (2 * patch.half_cells_y + 1)]
        patch.load = sum(cells)
    elif change == "too many cells":
        patch.half_cells_y += 100
        cells += [0.0] * (200 * (2 * patch.half_cells_x + 1))
    patch.cell_load = cells


@pytest.mark.parametrize("change, message", [
    ("nan cell", "cell load nan N at cell 3"),
    ("negative cell", "cell load -10.0 N"),
    ("short", "cell loads for"),
    ("sum", "cell loads sum to"),
    ("cell size", "has cells of 0.04 m, the model's are 0.02 m"),
    ("too many cells", "reach beyond the patch"),
])
def test_corrupt_cell_loads_are_dropped_with_error(h, model, change, message):
    ns = h.now_ns()
    msg = instant_patches(model, ns)[0]
    cells_changed(msg, change)
    h.publish(PATCHES, msg)
    not_assessed(h, model, ns, message)


@pytest.mark.parametrize("change", ["reversed", "missing", "renamed"])
def test_patches_for_the_wrong_gears_are_dropped_with_error(h, model, change):
    ns = h.now_ns()
    msg = instant_patches(model, ns)[0]
    if change == "reversed":
        msg.patches = list(reversed(msg.patches))
    elif change == "missing":
        msg.patches = list(msg.patches[:-1])
    else:
        msg.patches = [*msg.patches[:-1], ContactPatch(gear_name="middle_buster", load=1e4)]
    h.publish(PATCHES, msg)
    not_assessed(h, model, ns, str(model.vehicle.gear_names))


@pytest.mark.parametrize("args, names", [
    (["soil_config:=/nonexistent/soil.yaml"], "/nonexistent/soil.yaml"),
    (["contact_cell:=0.5"], "contact_cell"),
    (["concentration_factor:=-1.0"], "concentration_factor"),
    (["contact_model:=magic"], "contact_model"),
    (["soil_config:={bad}"], "bad_soil.yaml"),
])
def test_malformed_config_exits_with_a_clear_message(tmp_path, args, names):
    bad = tmp_path / "bad_soil.yaml"
    bad.write_text("name: mud\nbulk_density: [1, 2\n")
    done = run_node("stress", args=[a.format(bad=bad) for a in args])
    assert done.returncode == 2, done.stderr
    assert "stress_node: cannot start:" in done.stderr and names in done.stderr
    assert "Traceback" not in done.stderr + done.stdout


def test_patches_not_assessed_upstream_pass_on_with_their_reason(h, model):
    ns = h.now_ns()
    msg = instant_patches(model, ns)[0]
    msg.patches, msg.not_assessed_reason = [], "sample rejected: imu: ax is nan"
    h.publish(PATCHES, msg)
    out = profiles_at(h, ns)
    assert not out.profiles and out.not_assessed_reason == msg.not_assessed_reason
