"""config/security/policy.xml (SROS2) against the nodes' topic tables and the commands' topics.

Every node's profile allows exactly the topics its TOPICS table names (publish "out",
subscribe "in", relative names as the table has them), plus what every ROS 2 node uses:
/rosout, /parameter_events, /clock (use_sim_time) and its parameter services; a bridge also
its lifecycle services. The commands' profiles allow what they play and record.
"""
import xml.etree.ElementTree as ET
from pathlib import Path

import pytest

from soilcomp_ros.graph import load_graph, spec_nodes
from soilcomp_ros.pipeline.params import BRIDGES

ROOT = Path(__file__).resolve().parents[1]
POLICY = ROOT / "config" / "security" / "policy.xml"
NODE_PUBLISH = {"/rosout", "/parameter_events"}
NODE_SUBSCRIBE = {"/clock", "/parameter_events"}
PARAMETER_SERVICES = {"~describe_parameters", "~get_parameter_types", "~get_parameters",
                      "~get_type_description", "~list_parameters", "~set_parameters",
                      "~set_parameters_atomically"}
LIFECYCLE_SERVICES = {"~change_state", "~get_available_states", "~get_available_transitions",
                      "~get_state", "~get_transition_graph"}


def node_class(name: str):
    """Return the holder of node ``name``'s TOPICS table (chain node class, bridge module)."""
    import importlib

    if name in BRIDGES:
        return importlib.import_module(f"soilcomp_ros.nodes.{name}")
    module = importlib.import_module(f"soilcomp_ros.nodes.{name}_node")
    return next(v for v in vars(module).values() if getattr(v, "NAME", None) == name)


def node_topics(name: str):
    """Return the TOPICS table of the node ``name``."""
    return node_class(name).TOPICS


def own_services(name: str) -> set:
    """Return the node's own services as the policy names them (``~/x`` -> ``~x``)."""
    return {s.replace("~/", "~") for s in getattr(node_class(name), "SERVICES", ())}


def rules(profile, kind: str, mode: str) -> set:
    """Return the names a profile allows for (topics|services, publish|subscribe|reply|...)."""
    names = set()
    for block in profile.findall(kind):
        assert set(block.attrib) <= {"publish", "subscribe", "reply", "request"}
        if block.get(mode) == "ALLOW":
            names |= {e.text for e in block}
    return names


@pytest.fixture(scope="module")
def profiles():
    root = ET.parse(POLICY).getroot()
    assert root.tag == "policy" and root.get("version") == "0.2.0"
    found = {}
    for enclave in root.find("enclaves"):
        for profile in enclave.find("profiles"):
            assert profile.get("ns") == "/", "topics are relative to the graph's namespace"
            found.setdefault(enclave.get("path"), {})[profile.get("node")] = profile
    return found


def test_every_process_of_the_graph_has_an_enclave_with_a_profile_per_node(profiles):
    specs = load_graph(["monitor", "monitor_one_process", "bridges", "foxglove"])
    expected = {f"/soilcomp/{spec.name or spec.executable}": set(spec_nodes(spec))
                for spec in specs}
    expected["/soilcomp/tools"] = {"soilcomp_player", "soilcomp_replay", "soilcomp_recorder",
                                   "soilcomp_bring_up"}
    assert {path: set(nodes) for path, nodes in profiles.items()} == expected


def test_each_node_may_use_exactly_the_topics_of_its_table(profiles):
    checked = 0
    for path, nodes in profiles.items():
        for name, profile in nodes.items():
            if path == "/soilcomp/tools":
                continue
            table = node_topics(name)
            lifecycle = name in BRIDGES
            assert rules(profile, "topics", "publish") == \
                {t.name for t in table if t.direction == "out"} | NODE_PUBLISH | (
                    {"~transition_event"} if lifecycle else set()), (path, name)
            assert rules(profile, "topics", "subscribe") == \
                {t.name for t in table if t.direction == "in"} | NODE_SUBSCRIBE, (path, name)
            assert rules(profile, "services", "reply") == \
                PARAMETER_SERVICES | (LIFECYCLE_SERVICES if lifecycle else set()) | \
                own_services(name), (path, name)
            assert not rules(profile, "services", "request"), (path, name)
            checked += 1
    assert checked == 5 + 5 + len(BRIDGES) + 1   # the chain apart, in one process; foxglove


def test_the_commands_may_play_the_inputs_record_the_outputs_and_bring_up_the_bridges(profiles):
    """A bag of inputs holds what the bridges publish and the chain's other inputs."""
    from soilcomp_ros.bag.recorder import NODE_NAME as RECORDER
    from soilcomp_ros.bag.replay import RECORDED_TOPICS
    from soilcomp_ros.graph import CHAIN_NODES

    tools = profiles["/soilcomp/tools"]
    chain = [t for n in CHAIN_NODES for t in node_topics(n)]
    bridged = {t.name for b in BRIDGES for t in node_topics(b) if t.direction == "out"}
    unmade = {t.name for t in chain if t.direction == "in"} - {
        t.name for t in chain if t.direction == "out"}
    inputs = (bridged | unmade) - {"/diagnostics"}
    for player in ("soilcomp_player", "soilcomp_replay"):
        assert rules(tools[player], "topics", "publish") == inputs | {"/clock"} | NODE_PUBLISH
    assert rules(tools[RECORDER], "topics", "subscribe") == set(RECORDED_TOPICS) | \
        NODE_SUBSCRIBE
    assert rules(tools["soilcomp_bring_up"], "services", "request") == {
        f"{b}/{s}" for b in BRIDGES for s in ("get_state", "change_state")}


def test_with_sros2_on_every_process_runs_in_its_enclave_of_the_policy(profiles, monkeypatch):
    from soilcomp_ros.graph import TOOLS_ENCLAVE, node_command, security_args

    specs = load_graph(["monitor", "monitor_one_process", "bridges", "foxglove"])
    monkeypatch.delenv("ROS_SECURITY_ENABLE", raising=False)
    assert not any("--enclave" in node_command(s) for s in specs) and not security_args("/x")
    monkeypatch.setenv("ROS_SECURITY_ENABLE", "true")
    enclaves = set()
    for spec in specs:
        command = node_command(spec)
        assert command.index("--enclave") > command.index("--ros-args")
        enclaves.add(command[command.index("--enclave") + 1])
    assert security_args(TOOLS_ENCLAVE) == ["--ros-args", "--enclave", TOOLS_ENCLAVE]
    assert enclaves | {TOOLS_ENCLAVE} == set(profiles)
