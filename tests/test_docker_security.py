"""docker/: the compose file is private by default and runs SROS2, and the policy lets only the
controller publish cmd/fins. No Docker engine runs here, so the files are parsed and checked,
not run (README, Docker)."""

from __future__ import annotations

from fnmatch import fnmatchcase
from pathlib import Path
from xml.etree import ElementTree

import pytest
import yaml

from auv_graph.contract import ATTITUDE, COMMAND, DEPTH, FINS, STATUS, TRUE_STATE, reference_topic

DOCKER = Path(__file__).resolve().parents[1] / "docker"
NODES = ("plant_sim", "reference", "controller", "recorder")
NS = "/auv"


def compose(name: str = "compose.yaml") -> dict:
    return yaml.safe_load((DOCKER / name).read_text())


def fqn(name: str, ns: str, node: str) -> str:
    """A policy name as sros2 expands it: absolute, ~ the node's, else under the profile's namespace."""
    if name.startswith("/"):
        return name
    if name.startswith("~"):
        return f"{ns.rstrip('/')}/{node}{name[1:]}"
    return f"{ns.rstrip('/')}/{name}"


def grants() -> dict[str, dict[str, list[str]]]:
    """Per enclave: the topic patterns it may publish and subscribe (fully qualified)."""
    out = {}
    for enclave in ElementTree.parse(DOCKER / "security" / "policy.xml").getroot().iter("enclave"):
        rules = {"publish": [], "subscribe": []}
        for profile in enclave.iter("profile"):
            for topics in profile.iter("topics"):
                for kind in rules:
                    if topics.get(kind) == "ALLOW":
                        rules[kind] += [fqn(t.text, profile.get("ns"), profile.get("node")) for t in topics]
        out[enclave.get("path")] = rules
    return out


def allowed(enclave: str, kind: str, topic: str) -> bool:
    return any(fnmatchcase(topic, pattern) for pattern in grants()[enclave][kind])


def test_every_node_runs_in_its_own_enclave_with_security_enforced_on_localhost():
    services = compose()["services"]
    for name in NODES:
        env = services[name]["environment"]
        assert env["ROS_SECURITY_ENCLAVE_OVERRIDE"] == f"{NS}/{name}" and f"{NS}/{name}" in grants()
        assert env["ROS_SECURITY_ENABLE"] == "true" and env["ROS_SECURITY_STRATEGY"] == "Enforce"
        assert env["ROS_AUTOMATIC_DISCOVERY_RANGE"] == "LOCALHOST"
        assert services[name]["depends_on"]["keystore"]["condition"] == "service_completed_successfully"
        assert "keystore:/keystore:ro" in services[name]["volumes"]
    # No node has a network interface: they share the plant's loopback (and its shared memory).
    assert services["plant_sim"]["network_mode"] == "none" and services["plant_sim"]["ipc"] == "shareable"
    assert all(services[n]["network_mode"] == services[n]["ipc"] == "service:plant_sim" for n in NODES[1:])
    assert services["keystore"]["command"][0] == "/ws/security/keystore.sh"


def test_the_network_override_puts_every_node_on_the_network():
    services = compose("compose.network.yaml")["services"]
    for name in NODES:
        assert services[name]["network_mode"] == "host"
        assert services[name]["environment"]["ROS_AUTOMATIC_DISCOVERY_RANGE"] == "SUBNET"


def test_only_the_controller_may_publish_the_fin_command():
    cmd = f"{NS}/{COMMAND}"
    assert [e for e in grants() if allowed(e, "publish", cmd)] == [f"{NS}/controller"]
    assert allowed(f"{NS}/plant_sim", "subscribe", cmd)


@pytest.mark.parametrize("topic, publisher, subscribers", [
    (ATTITUDE, "plant_sim", ["controller"]), (DEPTH, "plant_sim", ["controller"]),
    (FINS, "plant_sim", ["controller"]), (TRUE_STATE, "plant_sim", ["controller"]),
    (STATUS, "controller", ["plant_sim"]), (reference_topic("yaw"), "reference", ["controller", "plant_sim"]),
    (reference_topic("depth"), "reference", ["controller", "plant_sim"]), ("clock", "plant_sim", ["reference"]),
])
def test_each_topic_of_the_graph_has_one_publisher_and_its_readers(topic, publisher, subscribers):
    name = f"{NS}/{topic}"
    assert [e for e in grants() if allowed(e, "publish", name)] == [f"{NS}/{publisher}"]
    assert all(allowed(f"{NS}/{s}", "subscribe", name) for s in subscribers + ["recorder"])


def test_the_image_has_sros2_and_the_keystore_script_uses_ros2_security():
    dockerfile = (DOCKER / "Dockerfile").read_text()
    assert "ros-jazzy-sros2" in dockerfile and "COPY docker/security /ws/security" in dockerfile
    script = (DOCKER / "security" / "keystore.sh").read_text()
    assert "ros2 security create_keystore" in script and "ros2 security generate_artifacts" in script
