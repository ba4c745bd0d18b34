"""foxglove_node, its own process over DDS, watched by a Foxglove WebSocket client on loopback.

The client speaks foxglove.websocket.v1 as the Foxglove app does: it gets the channel
advertisements, subscribes to soilcomp/risk and soilcomp/stress_depth, and decodes the
messages of verdicts (and their stress profiles) this test publishes.
"""
import itertools
import json
import struct
import time
from pathlib import Path

import pytest
from rclpy.parameter import Parameter
from rclpy.qos import DurabilityPolicy, QoSProfile
from rclpy.serialization import deserialize_message
from websockets.sync.client import connect

from soilcomp_ros.graph import load_graph, node_command, overrides_file, start_process
from soilcomp_ros.msg import CompactionRisk, RiskAssessment, StressProfile, StressProfiles
from soilcomp_ros.nodes.common import OK
from soilcomp_ros.nodes.foxglove_layout import layout_json
from soilcomp_ros.nodes.foxglove_layout import main as layout_main
from soilcomp_ros.nodes.foxglove_node import (
    SERVED_TOPICS,
    STRESS_DEPTH,
    FoxgloveNode,
    stress_depth,
)
from soilcomp_ros.pipeline.params import NODE_PARAMS, foxglove_url
from test.nodes.graph_harness import Harness, stamp

ROOT = Path(__file__).resolve().parents[2]
SUBPROTOCOL = "foxglove.sdk.v1"
MESSAGE_DATA = 0x01
"""Opcode of a binary Message Data frame: opcode, subscription id (u32), log time (u64)."""


@pytest.fixture(scope="module")
def view(ros, tmp_path_factory):
    """Yield (harness, port) with the Foxglove node running on a free port of 127.0.0.1."""
    folder = tmp_path_factory.mktemp("foxglove")
    spec = load_graph(["foxglove"])[0]
    port_file = overrides_file(folder / "port.yaml", [spec], {"server_port": 0})
    log = folder / "foxglove.log"
    with open(log, "w") as out:
        process = start_process(node_command(spec, params_files=[port_file]), stdout=out,
                                stderr=out)
    harness = Harness()
    harness.pubs["/soilcomp/risk"] = harness.node.create_publisher(
        CompactionRisk, "/soilcomp/risk",
        QoSProfile(depth=10, durability=DurabilityPolicy.TRANSIENT_LOCAL))
    try:
        harness.wait_for(lambda: harness.checks("foxglove: server", OK) or process.poll(),
                         20.0, "the node's diagnostics")
        assert process.poll() is None, log.read_text()
        status = harness.checks("foxglove: server", OK)[-1]
        harness.wait_for(lambda: all(harness.pubs[t].get_subscription_count() for t in
                                     ("/soilcomp/risk", "/soilcomp/stress_profiles")),
                         10.0, "the node's subscriptions")
        yield harness, int(status.values["port"])
        assert process.poll() is None, log.read_text()
    finally:
        process.terminate()
        code = process.wait(timeout=10)
        harness.close()
    assert code == 0, log.read_text()


def verdict(ns, reason):
    """Return a CompactionRisk stamped ``ns``: high risk at 0.3 m, Pc 100 kPa at 0, 200 at 1 m."""
    risk = CompactionRisk(strength_depths=[0.0, 1.0], precompression_stress=[100e3, 200e3],
                          risk_classes="terranimo")
    risk.header.stamp = stamp(ns)
    risk.overall = RiskAssessment(name="overall", level=RiskAssessment.HIGH_RISK,
                                  worst_depth=0.3, worst_ratio=1.5, worst_stress=195e3,
                                  reason=reason)
    risk.gears = [RiskAssessment(name="rear", level=RiskAssessment.HIGH_RISK, reason=reason)]
    return risk


def profiles(ns):
    """Return StressProfiles stamped ``ns``: a gear and the vehicle, 3 depths x 2 offsets."""
    msg = StressProfiles(profiles=[StressProfile(
        name=name, depths=[0.1, 0.3, 0.5], lateral_offsets=[0.0, 0.2],
        vertical_stress=stress, mean_normal_stress=[0.0] * 6, concentration_factor=5.0)
        for name, stress in (("rear", [220e3, 180e3, 150e3, 195e3, 90e3, 120e3]),
                             ("vehicle", [300e3, 280e3, 260e3, 250e3, 150e3, 170e3]))])
    msg.header.stamp = stamp(ns)
    return msg


def advertised(ws, timeout_s=10.0) -> dict:
    """Read control messages until the advertisements arrive; return the channels by topic."""
    deadline = time.monotonic() + timeout_s
    channels = {}
    while time.monotonic() < deadline and STRESS_DEPTH not in str(list(channels)):
        message = json.loads(ws.recv(timeout=timeout_s))
        if message["op"] == "advertise":
            channels.update({c["topic"]: c for c in message["channels"]})
    return channels


def test_a_client_gets_the_channels_and_the_verdicts(view):
    harness, port = view
    with connect(f"ws://127.0.0.1:{port}", subprotocols=[SUBPROTOCOL]) as ws:
        assert ws.subprotocol == SUBPROTOCOL
        channels = advertised(ws)
        assert set(channels) == {"/" + t.lstrip("/") for t in [*SERVED_TOPICS, STRESS_DEPTH]}
        risk = channels["/soilcomp/risk"]
        assert (risk["encoding"], risk["schemaName"], risk["schemaEncoding"]) == (
            "cdr", "soilcomp_ros/msg/CompactionRisk", "ros2msg")
        assert "MSG: soilcomp_ros/RiskAssessment" in risk["schema"]
        assert channels["/soilcomp/risk_map"]["schemaName"] == "nav_msgs/msg/OccupancyGrid"
        assert channels[f"/{STRESS_DEPTH}"]["encoding"] == "json"
        ws.send(json.dumps({"op": "subscribe", "subscriptions": [
            {"id": 1, "channelId": risk["id"]},
            {"id": 2, "channelId": channels[f"/{STRESS_DEPTH}"]["id"]}]}))
        received, depth_of = {}, {}      # depth_of: which came first -> its depth message
        deadline = time.monotonic() + 10.0
        for attempt in itertools.count():
            if len(received) == 2 and len(depth_of) == 2:
                break
            assert time.monotonic() < deadline, f"only {sorted(received)} {sorted(depth_of)}"
            ns = harness.now_ns()
            first = ("profiles", "risk")[attempt % 2]
            messages = {"profiles": ("/soilcomp/stress_profiles", profiles(ns)),
                        "risk": ("/soilcomp/risk", verdict(ns, f"sample {ns}"))}
            for kind in (first, *(k for k in messages if k != first)):   # either order
                harness.publish(*messages[kind])
                time.sleep(0.05)
            end = time.monotonic() + 0.3
            while time.monotonic() < end:
                try:
                    frame = ws.recv(timeout=0.05)
                except TimeoutError:
                    continue
                if isinstance(frame, bytes) and frame[0] == MESSAGE_DATA:
                    subscription, _ = struct.unpack_from("<IQ", frame, 1)
                    received[subscription] = frame[13:]
                    if subscription == 2 and json.loads(frame[13:])["stamp"] == {
                            "sec": ns // 10**9, "nsec": ns % 10**9}:
                        depth_of[first] = frame[13:]
    out = deserialize_message(received[1], CompactionRisk)
    assert out.overall.reason.startswith("sample ") and out.overall.worst_ratio == 1.5
    assert [g.name for g in out.gears] == ["rear"]
    depth = json.loads(received[2])
    assert depth["z"] == [-0.1, -0.3, -0.5]
    assert depth["precompression_stress"] == pytest.approx([110e3, 130e3, 150e3])
    (rear,) = depth["gears"]
    assert rear["name"] == "rear"
    assert rear["sigma_z"] == [220e3, 195e3, 120e3]       # the peak across the width
    assert rear["ratio"] == pytest.approx([2.0, 1.5, 0.8])
    assert depth["vehicle"]["sigma_z"] == [300e3, 260e3, 170e3]


def test_a_port_in_use_is_one_line_naming_it(view):
    _, port = view
    with pytest.raises(OSError, match=f"no Foxglove WebSocket server on 127.0.0.1:{port}: "
                                      ".*in use"):
        FoxgloveNode(parameter_overrides=[Parameter("server_port", value=port)])


def test_the_view_listens_on_loopback_unless_told_otherwise(tmp_path):
    defaults = {p.name: p.default for p in NODE_PARAMS["foxglove"]}
    assert defaults == {"server_address": "127.0.0.1", "server_port": 8765}
    assert foxglove_url([]) == "ws://127.0.0.1:8765"
    free = tmp_path / "free.yaml"          # port 0: the node picks one, the URL says where
    free.write_text("/**/foxglove:\n  ros__parameters:\n    server_port: 0\n")
    assert foxglove_url([free]) == "ws://127.0.0.1:<a free port: see the foxglove node's log>"


def test_the_packaged_layout_is_the_one_the_code_builds_and_names_served_topics():
    path = ROOT / "config" / "foxglove" / "soilcomp.json"
    assert path.read_text() == layout_json(), (
        f"regenerate: python -m soilcomp_ros.nodes.foxglove_layout > {path.relative_to(ROOT)}")
    served = {"/" + t.lstrip("/") for t in [*SERVED_TOPICS, STRESS_DEPTH]}
    named = {word.split(".")[0].split("[")[0] for word in
             json.dumps(json.loads(path.read_text())).replace('"', " ").split()
             if word.startswith("/soilcomp") or word.startswith("/diagnostics")}
    assert named and named <= served, named - served


def test_a_layout_for_a_namespace_and_a_vehicle_names_its_topics_and_gears(tmp_path, capsys):
    out = tmp_path / "tractor1.json"
    assert layout_main(["--namespace", "/tractor1/", "--vehicle-config",
                        "vehicles/t170_crawler.yaml", "-o", str(out)]) == 0
    text = out.read_text()
    words = json.dumps(json.loads(text)).replace('"', " ").split()
    named = {w.split(".")[0].split("[")[0] for w in words
             if w.startswith(("/tractor1", "/soilcomp", "/diagnostics"))}
    served = {f"/tractor1/{t.lstrip('/')}" for t in [*SERVED_TOPICS, STRESS_DEPTH]}
    assert named and named <= served | {"/diagnostics"}, named - served  # diagnostics: absolute
    assert "/soilcomp/" not in text.replace("/tractor1/soilcomp/", "")
    labels = [series["label"] for series in _series(json.loads(text), "Risk level")]
    assert labels == ["overall", "left_track", "right_track"]     # the vehicle's gears, by name
    assert "gear 0" not in text
    assert layout_main(["--vehicle-config", "vehicles/none.yaml"]) == 2
    assert "none.yaml" in capsys.readouterr().err


def _series(layout: dict, title: str) -> list:
    """Return the series of the panel titled ``title`` in a layout (found anywhere in it)."""
    found = []

    def walk(item):
        if isinstance(item, dict):
            if item.get("title") == title:
                found.extend(item.get("config", {}).get("paths", []))
            for value in item.values():
                walk(value)
        elif isinstance(item, list):
            for value in item:
                walk(value)
    walk(layout)
    return found


def test_a_sample_without_profiles_or_pc_has_no_depth_message_and_a_bad_grid_is_refused():
    risk = verdict(0, "")
    assert stress_depth(StressProfiles(not_assessed_reason="no load"), risk) is None
    assert stress_depth(profiles(0), CompactionRisk()) is None
    bad = profiles(0)
    bad.profiles[0].vertical_stress = [1.0]
    with pytest.raises(ValueError, match="rear"):
        stress_depth(bad, risk)
