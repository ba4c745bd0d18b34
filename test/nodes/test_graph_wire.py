"""graph_wire: ContactPatches and StressProfiles written and read as CDR agree with rclpy's."""
import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from rclpy.serialization import deserialize_message, serialize_message

from soilcomp_ros.bag.common import build_typestore
from soilcomp_ros.msg import (
    CompactionRisk,
    ContactPatch,
    ContactPatches,
    StressProfile,
    StressProfiles,
)
from soilcomp_ros.nodes import convert, graph_wire
from soilcomp_ros.physics.loads import Readings
from soilcomp_ros.physics.vehicle import Track
from soilcomp_ros.pipeline.params import build_model
from test.nodes.graph_harness import monitor_params

TEXT = st.text(st.characters(codec="utf-8", exclude_characters="\x00"), max_size=12)
STAMPS = (st.integers(-2**31, 2**31 - 1), st.integers(0, 2**32 - 1))
ACCEL = st.floats(-1.5, 1.5)            # m/s2: the load stays on every tire


@pytest.fixture(scope="module", params=["seed000_tractor.yaml", "t170_crawler.yaml"])
def model(request):
    return build_model({**monitor_params("stress"), "vehicle_config": f"vehicles/{request.param}"})


def evaluate(model, ax, ay):
    readings = Readings(speed_mps=1.5, accel_x_mps2=ax, accel_y_mps2=ay, drawbar_force_n=12e3,
                        inflation_pa={g.name: g.inflation_pa for g in model.vehicle.gears
                                      if not isinstance(g, Track)})
    loads, patches = model.loads_and_patches(readings)
    return readings, loads, patches, model.profiles(patches)


@settings(max_examples=15, deadline=None)
@given(*STAMPS, TEXT, TEXT, ACCEL, ACCEL)
def test_patches_written_are_read_by_rclpy_and_rclpys_are_read_back(model, sec, nanosec, frame,
                                                                    reason, ax, ay):
    readings, loads, patches, _ = evaluate(model, ax, ay)
    data = graph_wire.patches_cdr((sec, nanosec, frame), model.vehicle, loads, patches,
                                  readings.inflation_pa, reason)
    msg = deserialize_message(data, ContactPatches)
    assert (msg.header.stamp.sec, msg.header.stamp.nanosec, msg.header.frame_id) == \
        (sec, nanosec, frame)
    assert (msg.degraded, msg.degraded_reason) == (bool(reason), reason)
    for i, (gear, patch, got) in enumerate(zip(model.vehicle.gears, patches, msg.patches,
                                               strict=True)):
        assert (got.gear_name, got.model, got.area, got.load) == \
            (gear.name, patch.model, patch.area_m2, loads.total_n[i])
        assert (got.half_cells_x, got.half_cells_y) == (patch.lattice.half_nx,
                                                         patch.lattice.half_ny)
        assert math.isnan(got.inflation_pressure) == isinstance(gear, Track)
        np.testing.assert_array_equal(got.cell_load, patch.cell_load_n.ravel())
    assert len(serialize_message(msg)) == len(data)       # the same layout, padding aside
    read = graph_wire.read_patches(serialize_message(msg))
    assert read.stamp == (sec, nanosec, frame) and read.degraded_reason == reason
    for got, again in zip(msg.patches, convert.patches_from_msg(read.items, model.vehicle),
                          strict=True):
        np.testing.assert_array_equal(again.cell_load_n.ravel(), got.cell_load)


@settings(max_examples=15, deadline=None)
@given(*STAMPS, TEXT, TEXT, ACCEL, ACCEL)
def test_profiles_written_are_read_by_rclpy_and_rclpys_are_read_back(model, sec, nanosec, frame,
                                                                     reason, ax, ay):
    *_, profiles = evaluate(model, ax, ay)
    every = [*profiles.per_gear, profiles.vehicle]
    data = graph_wire.profiles_cdr((sec, nanosec, frame), every, reason)
    msg = deserialize_message(data, StressProfiles)
    assert [p.name for p in msg.profiles] == [p.name for p in every]
    for want, got in zip(every, msg.profiles, strict=True):
        np.testing.assert_array_equal(np.reshape(got.vertical_stress, want.vertical_pa.shape),
                                      want.vertical_pa)
        np.testing.assert_array_equal(got.mean_normal_stress, want.mean_normal_pa.ravel())
        assert got.concentration_factor == want.concentration_factor
    assert len(serialize_message(msg)) == len(data)
    read = graph_wire.read_profiles(serialize_message(msg))
    assert (read.stamp, read.degraded, read.degraded_reason) == \
        ((sec, nanosec, frame), bool(reason), reason)
    for want, got in zip(every, read.items, strict=True):
        again = convert.profile_from_msg(got)
        np.testing.assert_array_equal(again.vertical_pa, want.vertical_pa)
        np.testing.assert_array_equal(again.lateral_m, want.lateral_m)


@settings(max_examples=10, deadline=None)
@given(*STAMPS, TEXT, TEXT, ACCEL, ACCEL)
def test_risk_written_is_read_by_rclpy(model, sec, nanosec, frame, reason, ax, ay):
    *_, profiles = evaluate(model, ax, ay)
    risk = model.risk(profiles)
    data = graph_wire.risk_cdr((sec, nanosec, frame), risk.overall, risk.per_gear,
                               model.strength, "terranimo", reason)
    msg = deserialize_message(data, CompactionRisk)
    assert (msg.header.stamp.sec, msg.header.stamp.nanosec, msg.header.frame_id) == \
        (sec, nanosec, frame)
    for got, (name, want) in zip([msg.overall, *msg.gears],
                                 [("overall", risk.overall), *risk.per_gear.items()],
                                 strict=True):
        assert (got.name, got.level, got.worst_depth, got.worst_ratio, got.worst_stress,
                got.reason) == (name, want.level, want.worst_depth_m, want.worst_ratio,
                                want.worst_stress_pa, want.reason)
    np.testing.assert_array_equal(msg.precompression_stress, model.strength.pc_pa)
    np.testing.assert_array_equal(msg.strength_depths, model.strength.depths_m)
    assert (msg.risk_classes, msg.degraded, msg.degraded_reason) == \
        ("terranimo", bool(reason), reason)
    assert len(serialize_message(msg)) == len(data)


def test_empty_fields_and_big_endian_cdr_are_read():
    msg = StressProfiles(profiles=[StressProfile(name="empty"), StressProfile(
        name="one", depths=[0.5], lateral_offsets=[0.0], vertical_stress=[1e3],
        mean_normal_stress=[5e2], concentration_factor=3.0)])
    read = graph_wire.read_profiles(serialize_message(msg))
    assert [p.name for p in read.items] == ["empty", "one"]
    assert read.items[0].depths.size == 0 and read.items[1].vertical_stress.tolist() == [1e3]
    assert graph_wire.read_patches(serialize_message(ContactPatches())).items == []
    store = build_typestore()
    Header, Time = store.types["std_msgs/msg/Header"], store.types["builtin_interfaces/msg/Time"]
    patch = store.types["soilcomp_ros/msg/ContactPatch"](
        gear_name="rear_left", model="keller2005", area=0.5, length=0.6, width=0.4,
        mean_stress=1e5, peak_stress=2e5, sinkage=0.02, load=5e4, lateral_shift=0.01,
        inflation_pressure=1.6e5, longitudinal_shift=0.0, cell_size=0.1, half_cells_x=1,
        half_cells_y=0, cell_load=np.array([1e4, 3e4, 1e4]))
    rosbags_msg = store.types["soilcomp_ros/msg/ContactPatches"](
        header=Header(stamp=Time(sec=3, nanosec=4), frame_id="base_link"), patches=[patch],
        degraded=True, degraded_reason="speed stale")
    for little in (True, False):
        data = store.serialize_cdr(rosbags_msg, "soilcomp_ros/msg/ContactPatches",
                                   little_endian=little)
        read = graph_wire.read_patches(data)
        assert (read.stamp, read.degraded_reason) == ((3, 4, "base_link"), "speed stale")
        assert read.items[0].cell_load.tolist() == [1e4, 3e4, 1e4]
        assert read.items[0].half_cells_x == 1 and read.items[0].inflation_pressure == 1.6e5


def test_truncated_or_foreign_data_raise_value_error():
    msg = ContactPatches(patches=[ContactPatch(gear_name="g", cell_load=[1.0, 2.0])])
    data = serialize_message(msg)
    whole = graph_wire.read_patches(data)
    assert whole.items[0].cell_load.tolist() == [1.0, 2.0]
    for cut in range(len(data) - 3):          # the last three bytes are padding
        with pytest.raises(ValueError, match="unreadable ContactPatches"):
            graph_wire.read_patches(data[:cut])
    with pytest.raises(ValueError, match="not plain CDR"):
        graph_wire.read_profiles(b"\x00\x03" + data[2:])
