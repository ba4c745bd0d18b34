"""map node, its own process, fed fixes, headings, patches and profiles over DDS.

The map it writes at shutdown equals the map the ROS-free FieldMapper builds from the same
samples (the stage the offline analysis runs); the OccupancyGrid, the statistics service and
the outputs service answer while it runs; a field-map file of another field stops it at start.
"""
import json
import math
import time

import numpy as np
import pytest
import yaml
from geometry_msgs.msg import QuaternionStamped
from nav_msgs.msg import OccupancyGrid
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
from sensor_msgs.msg import NavSatFix
from shapely.geometry import shape
from std_srvs.srv import Trigger

from soilcomp_ros.mapping.field_map import FieldMap
from soilcomp_ros.msg import StressProfiles
from soilcomp_ros.nodes import convert
from soilcomp_ros.pipeline.chain import Estimate, StressEstimate
from soilcomp_ros.pipeline.mapper import FieldMapper, MapSettings
from test.mapping import drive
from test.nodes.graph_harness import Harness, NodeProcesses, run_node, stamp

FIX, HEADING = "/vehicle/fix", "/vehicle/heading"
PATCHES, PROFILES, RISK_MAP = ("/soilcomp/contact_patches", "/soilcomp/stress_profiles",
                               "/soilcomp/risk_map")
SAMPLES = 60


def samples(t0_s: float):
    """Yield the fixes, headings and chain outputs of a tractor driving 12 m east at 10 Hz.

    Stamped from ``t0_s`` (s): the node runs on its wall clock, as live, and gives up waiting
    for the fix after a sample once its clock is max_fix_gap past the sample's stamp.
    """
    loads, patches, profiles = drive.sample()
    inflation = {g.name: g.inflation_pa for g in drive.model().vehicle.gears}
    for k in range(SAMPLES):
        t = t0_s + k / 10
        lat, lon = drive.latlon(0.2 * k, 0.0)
        yield t, lat, lon, Estimate(t, loads, patches, inflation), StressEstimate(t, profiles)


def ros_messages(model, t0_s: float):
    for t, lat, lon, estimate, stress in samples(t0_s):
        ns = round(t * 1e9)
        fix = NavSatFix(latitude=lat, longitude=lon, altitude=100.0)
        fix.status.status = fix.status.STATUS_FIX
        fix.header.stamp, fix.header.frame_id = stamp(ns), "gnss_link"
        heading = QuaternionStamped()
        heading.header = fix.header
        heading.quaternion.w = 1.0                        # yaw 0: east
        head = convert.header(t, "base_footprint")
        head.stamp = stamp(ns)
        yield (fix, heading, convert.patches_msg(head, model.vehicle, estimate),
               convert.profiles_msg(head, stress))


@pytest.fixture(scope="module")
def graph(ros, tmp_path_factory):
    folder = tmp_path_factory.mktemp("map")
    # the node's own section: -p overrides do not win over monitor.yaml's /**/map section
    params = folder / "map.yaml"
    params.write_text(yaml.safe_dump({"/**/map": {"ros__parameters": {
        "output_dir": str(folder / "out"), "field_map": str(folder / "f.npz"),
        "map_rate": 5.0,
        # the samples are stamped from now on: on a loaded machine the fix that follows a
        # sample can come more than the default 1 s of the node's clock after its stamp
        "max_fix_gap": 30.0}}}))
    t0_s = float(math.floor(time.time()))
    nodes = NodeProcesses(["map"], folder, params_files=[params], args=["lossless:=true"])
    harness = Harness()
    node = harness.node
    transient = QoSProfile(depth=100, durability=DurabilityPolicy.TRANSIENT_LOCAL,
                           reliability=ReliabilityPolicy.RELIABLE)
    harness.pubs[FIX] = node.create_publisher(NavSatFix, FIX, transient)
    harness.pubs[HEADING] = node.create_publisher(QuaternionStamped, HEADING, transient)
    harness.pubs[PROFILES] = node.create_publisher(StressProfiles, PROFILES, transient)
    harness.received[RISK_MAP] = []
    node.create_subscription(OccupancyGrid, RISK_MAP, harness.received[RISK_MAP].append,
                             QoSProfile(depth=1, durability=DurabilityPolicy.TRANSIENT_LOCAL))
    try:
        harness.wait_for(lambda: all(node.count_subscribers(t) for t in
                                     (FIX, HEADING, PATCHES, PROFILES)), 30.0, "map node up")
        model = drive.model()
        first = next(ros_messages(model, t0_s))

        def first_fix_taken() -> bool:               # the sensor readers are volatile
            harness.publish(FIX, first[0])
            return call(harness, "/map/statistics").success
        harness.wait_for(first_fix_taken, 20.0, "the first fix taken")
        for messages in ros_messages(model, t0_s):
            for topic, msg in zip((FIX, HEADING, PATCHES, PROFILES), messages, strict=True):
                harness.publish(topic, msg)
        yield nodes, harness, folder, t0_s
    finally:
        codes = nodes.stop()
        harness.close()
    assert codes == [0], nodes.output()


def call(harness, service: str) -> Trigger.Response:
    client = harness.node.create_client(Trigger, service)
    assert client.wait_for_service(timeout_sec=20.0)
    future = client.call_async(Trigger.Request())
    deadline = time.monotonic() + 20.0
    while not future.done() and time.monotonic() < deadline:
        time.sleep(0.05)
    harness.node.destroy_client(client)
    return future.result()


def test_the_statistics_service_answers_while_mapping(graph):
    _, harness, _, _ = graph
    harness.wait_for(lambda: json.loads(call(harness, "/map/statistics").message)
                     .get("mapped", 0) >= SAMPLES - 1, 20.0,
                     lambda: call(harness, "/map/statistics").message)
    stats = json.loads(call(harness, "/map/statistics").message)
    assert stats["crs"] == "EPSG:32632" and stats["cell_m"] == 0.5
    assert stats["worked_area_m2"] > 10.0 and stats["max_passes"] == 1
    assert sum(stats["level_area_m2"].values()) == pytest.approx(stats["worked_area_m2"])


def test_the_risk_map_is_an_occupancy_grid_of_the_levels(graph):
    _, harness, _, _ = graph
    harness.wait_for(lambda: harness.received[RISK_MAP], 20.0, "a risk map")
    grid = harness.received[RISK_MAP][-1]
    assert grid.header.frame_id == "map" and grid.info.resolution == pytest.approx(0.5)
    data = np.array(grid.data, dtype=np.int8)
    assert data.size == grid.info.width * grid.info.height
    assert set(np.unique(data).tolist()) <= {-1, 0, 50, 100} and (data >= 0).any()


def test_the_outputs_are_written_on_request(graph):
    _, harness, folder, _ = graph
    answer = call(harness, "/map/write_outputs")
    assert answer.success, answer.message
    geojson = json.loads((folder / "out" / "field.geojson").read_text())
    assert geojson["features"] and all(shape(f["geometry"]).is_valid
                                       for f in geojson["features"])
    assert (folder / "out" / "field.tif").stat().st_size > 0


def test_the_map_written_at_shutdown_equals_the_offline_stage(graph):
    nodes, harness, folder, t0_s = graph
    assert call(harness, "/map/statistics").success
    assert nodes.stop() == [0]
    offline = offline_mapper(t0_s)
    live = FieldMap.load(folder / "f.npz", "field", **offline.expected())
    offline = offline.map
    for name in ("column", "row", "ratio", "pc_pa", "passes", "last_s"):
        np.testing.assert_array_equal(getattr(live.cells(), name),
                                      getattr(offline.cells(), name))


def offline_mapper(t0_s: float = drive.T0) -> FieldMapper:
    model = drive.model()
    mapper = FieldMapper(model, MapSettings())
    for fix, heading, patches, profiles in ros_messages(model, t0_s):
        mapper.fix(fix)
        mapper.heading(heading)
        mapper.patches(convert.estimate_from_msg(patches, model.vehicle))
        mapper.stress(convert.stress_from_msg(profiles))
    mapper.flush()
    return mapper


def test_a_field_map_of_another_field_stops_the_node_naming_both(ros, tmp_path):
    mapper = offline_mapper()
    path = mapper.map.save(tmp_path / "north.npz")
    params = tmp_path / "map.yaml"
    params.write_text(yaml.safe_dump({"/**/map": {"ros__parameters": {
        "field_map": str(path), "field_name": "south"}}}))
    result = run_node("map", params_files=[params])
    assert result.returncode == 2
    assert "of field 'field' in EPSG:32632; this run maps field 'south'" in result.stderr
    assert math.isfinite(mapper.map.cells().ratio.max())
