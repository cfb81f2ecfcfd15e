"""The Foxglove viewer: a WebSocket client of the Foxglove protocol against a running graph,
and the shipped layout against the contract's topics and the vehicle's fin limits.

The DDS test runs real processes (a realtime graph through ``auv launch`` and the viewer) on
ROS_DOMAIN_ID 90, and reads the server with the ``websockets`` library: the advertised channels,
then binary messageData frames, whose CDR payloads are decoded by ``rosbags`` (not the viewer's
code) and checked against the scenario and the fins' limits.
"""

from __future__ import annotations

import json
import math
import re
import signal
import socket
import struct
import subprocess
import sys
import time
from pathlib import Path

import pytest
import yaml
from graph_util import VENV, Procs, ros_env, scenario
from websockets.exceptions import InvalidStatus
from websockets.sync.client import connect

from auv_bag import foxglove_layout
from auv_graph import contract

ROOT = Path(__file__).resolve().parents[1]
SHIPPED = ROOT / "src" / "auv_bag" / "config" / "auv.foxglove-layout.json"
VEHICLES = ROOT / "src" / "auv_vehicles" / "auv_vehicles" / "vehicles"
SUBPROTOCOL = "foxglove.sdk.v1"
"""The Foxglove WebSocket protocol as the SDK's server names it (docs/interfaces.md)."""
OLD_SUBPROTOCOL = "foxglove.websocket.v1"
"""Its older name, which Foxglove offers too; the server refuses a client that offers only this one."""
MESSAGE_DATA = 0x01
"""Opcode of a server's binary messageData frame: u32 subscription id, u64 log time [ns], payload."""
TYPES = {"/auv/state/attitude": "geometry_msgs/msg/Vector3Stamped", "/auv/state/fins": "geometry_msgs/msg/Vector3Stamped",
         "/auv/cmd/fins": "geometry_msgs/msg/Vector3Stamped", "/auv/reference/yaw": "geometry_msgs/msg/PointStamped",
         "/auv/controller/status": "diagnostic_msgs/msg/DiagnosticArray"}
"""The topics the test subscribes to and their types, as docs/interfaces.md gives them."""


def fin_limit_deg(vehicle: str) -> float:
    """The fins' max_angle [deg] read from the vehicle's params.yaml."""
    entry = yaml.safe_load((VEHICLES / vehicle / "params.yaml").read_text())["fins"]["max_angle"]
    assert entry["unit"] == "deg"
    return float(entry["value"])


def contract_topics(namespace: str = "/auv") -> set[str]:
    names = [contract.ATTITUDE, contract.DEPTH, contract.FINS, contract.COMMAND, contract.STATUS,
             contract.TRUE_STATE, *(f"reference/{c}" for c in contract.CHANNELS)]
    return {f"{namespace}/{n}" for n in names}


def layout_topics(layout: dict) -> set[str]:
    """Every topic a panel names: the part of each '/…' string before its first field."""
    text = json.dumps(layout["configById"])
    return {m for m in re.findall(r'"(/[A-Za-z0-9_/]+)', text)}


def mosaic_leaves(node) -> list[str]:
    if isinstance(node, str):
        return [node]
    return mosaic_leaves(node["first"]) + mosaic_leaves(node["second"])


def test_the_shipped_layout_is_the_generated_one_for_the_paper_vehicle():
    assert json.loads(SHIPPED.read_text()) == foxglove_layout.build_layout(fin_limit_deg("paper"))


def test_every_topic_in_the_layout_is_a_contract_topic_and_each_channel_plots_its_own():
    layout = json.loads(SHIPPED.read_text())
    assert layout_topics(layout) == contract_topics()
    panels = layout["configById"]
    expected = {"yaw": ("/auv/reference/yaw.point.x", "/auv/state/attitude.vector.z", "position[2]"),
                "pitch": ("/auv/reference/pitch.point.x", "/auv/state/attitude.vector.y", "position[4]"),
                "depth": ("/auv/reference/depth.point.x", "/auv/state/depth.point.z", "position[5]"),
                "rudder": ("/auv/reference/rudder.point.x", "/auv/state/fins.vector.x", "position[6]")}
    for channel, (ref, response, truth) in expected.items():
        values = [p["value"] for p in panels[f"Plot!{channel}"]["paths"]]
        assert values[0].startswith(ref) and values[1].startswith(response), values
        assert values[2].startswith(f"/auv/sim/true_state.{truth}"), values
    prediction = [p["value"] for p in panels["Plot!prediction"]["paths"]]
    assert '/auv/controller/status.status[0].values[:]{key=="nn_pred_err"}.value' in prediction
    assert '{key=="depth.nn_pred_err"}' in " ".join(prediction)
    assert panels["DiagnosticSummary!status"]["topicToRender"] == "/auv/controller/status"


def test_the_fin_limit_lines_are_the_vehicles_limits_and_every_panel_is_placed_once():
    for vehicle in ("paper", "remus100"):
        limit = fin_limit_deg(vehicle)
        layout = foxglove_layout.build_layout(limit, "/other")
        lines = [p for p in layout["configById"]["Plot!fins"]["paths"] if "@add" in p["value"]]
        assert sorted(float(re.search(r"@add\(([-+0-9.e]+)\)", p["value"])[1]) for p in lines) == [-limit, limit]
        assert layout_topics(layout) == contract_topics("/other")
        leaves = mosaic_leaves(layout["layout"])
        assert sorted(leaves) == sorted(layout["configById"]) and len(set(leaves)) == len(leaves)
    with pytest.raises(ValueError, match="fin limit"):
        foxglove_layout.build_layout(math.nan)


def free_port() -> int:
    with socket.socket() as sock:
        sock.bind(("127.0.0.1", 0))
        return sock.getsockname()[1]


AUV_VIEW = [str(VENV / "bin" / "auv"), "view"]
VIEWER = [sys.executable, "-m", "auv_bag.viewer_node"]


def test_auv_view_writes_the_shipped_layout_for_the_paper_vehicle(tmp_path):
    out = tmp_path / "layout.json"
    proc = subprocess.run([*AUV_VIEW, "--write-layout", str(out)], env=ros_env(91), capture_output=True,
                          text=True, timeout=60)
    assert proc.returncode == 0, proc.stderr
    assert out.read_text() == SHIPPED.read_text()


@pytest.mark.parametrize("args, says", [(["--vehicle", "nope"], "unknown vehicle 'nope'"),
                                        (["--namespace", "a b"], "invalid namespace")])
def test_a_bad_layout_request_is_one_line_and_exit_2(tmp_path, args, says):
    proc = subprocess.run([*AUV_VIEW, "--write-layout", str(tmp_path / "x.json"), *args], env=ros_env(91),
                          capture_output=True, text=True, timeout=60)
    assert proc.returncode == 2 and not (tmp_path / "x.json").exists(), proc.stdout + proc.stderr
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1 and says in lines[0], lines


@pytest.mark.parametrize("command", [VIEWER, AUV_VIEW], ids=["viewer", "auv-view"])
def test_a_port_in_use_is_one_line_and_exit_2(command):
    with socket.socket() as busy:
        busy.bind(("127.0.0.1", 0))
        busy.listen()
        port = busy.getsockname()[1]
        proc = subprocess.run([*command, "--port", str(port)], env=ros_env(91), capture_output=True, text=True,
                              timeout=60)
    assert proc.returncode == 2, proc.stdout + proc.stderr
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1 and f"cannot serve on 127.0.0.1:{port}" in lines[0] and "in use" in lines[0], lines


class FoxgloveClient:
    """The client side of the Foxglove WebSocket protocol, on an open connection."""

    def __init__(self, ws, deadline: float) -> None:
        self.ws, self.deadline = ws, deadline
        self.channels: dict[str, dict] = {}
        self.info: dict | None = None

    def receive(self) -> str | bytes:
        left = self.deadline - time.monotonic()
        if left <= 0:
            raise AssertionError(f"deadline passed; channels {sorted(self.channels)}")
        return self.ws.recv(timeout=left)

    def handle_text(self, text: str) -> dict:
        msg = json.loads(text)
        if msg["op"] == "serverInfo":
            self.info = msg
        elif msg["op"] == "advertise":
            self.channels.update({c["topic"]: c for c in msg["channels"]})
        return msg

    def wait_for_channels(self, topics: set[str]) -> None:
        while not topics <= set(self.channels):
            data = self.receive()
            if isinstance(data, str):
                self.handle_text(data)

    def subscribe(self, subs: dict[int, str]) -> None:
        self.ws.send(json.dumps({"op": "subscribe", "subscriptions": [
            {"id": i, "channelId": self.channels[t]["id"]} for i, t in subs.items()]}))


def collect(client: FoxgloveClient, topics: list[str], per_topic: int) -> dict[str, list[tuple[int, int, bytes]]]:
    """(log time, wall time at receipt, payload) per topic until each has ``per_topic`` messages.

    A subscription the server refuses as to an unknown channel is sent again under a new id:
    foxglove-sdk 0.30 can advertise a channel a moment before it accepts subscriptions to it
    (seen once here, a subscription sent as the advertisement came).
    """
    subs = {i + 1: topic for i, topic in enumerate(topics)}
    client.subscribe(subs)
    out: dict[str, list] = {t: [] for t in topics}
    while min(len(v) for v in out.values()) < per_topic:
        data = client.receive()
        if isinstance(data, str):
            msg = client.handle_text(data)
            unknown = re.search(r"Unknown channel ID: (\d+)", msg.get("message", "")) if msg["op"] == "status" else None
            if unknown:
                topic = next(t for t, c in client.channels.items() if c["id"] == int(unknown[1]))
                time.sleep(0.1)
                retry = {max(subs) + 1: topic}
                subs.update(retry)
                client.subscribe(retry)
            continue
        assert data[0] == MESSAGE_DATA
        sub_id, log_time = struct.unpack_from("<IQ", data, 1)
        out[subs[sub_id]].append((log_time, time.time_ns(), data[13:]))
    return out


def decode(payload: bytes, type_name: str):
    from rosbags.typesys import Stores, get_typestore

    return get_typestore(Stores.ROS2_JAZZY).deserialize_cdr(payload, type_name)


@pytest.mark.ros
@pytest.mark.timeout(150)
def test_foxglove_client_gets_the_graphs_channels_and_decodes_their_messages(tmp_path):
    domain, port = 90, free_port()
    scn = scenario(tmp_path, "view", duration=600.0)
    amplitude, limit = 0.349, math.radians(fin_limit_deg("paper"))
    env = ros_env(domain)
    with Procs(tmp_path, env) as procs:
        viewer = procs.start("viewer", [*VIEWER, "--port", str(port)])
        launcher = procs.start("launch", [str(VENV / "bin" / "auv"), "launch", str(scn), "--mode", "realtime",
                                          "--domain-id", str(domain)])
        procs.wait_for_line("viewer", f"open connection ws://127.0.0.1:{port}", 30)
        url = f"ws://127.0.0.1:{port}"
        with pytest.raises(InvalidStatus, match="HTTP 400"), connect(url, subprotocols=[OLD_SUBPROTOCOL]):
            pass
        with connect(url, subprotocols=[OLD_SUBPROTOCOL, SUBPROTOCOL], open_timeout=10) as ws:
            assert ws.subprotocol == SUBPROTOCOL
            client = FoxgloveClient(ws, time.monotonic() + 90)
            client.wait_for_channels(set(TYPES))
            received = collect(client, list(TYPES), per_topic=40)
        launcher.send_signal(signal.SIGINT)
        assert launcher.wait(timeout=30) == 128 + signal.SIGINT, procs.log("launch")
        viewer.send_signal(signal.SIGINT)
        assert viewer.wait(timeout=20) == 0, procs.log("viewer")
    assert client.info is not None and client.info["name"] == "auv viewer"
    served = set(client.channels)
    assert served <= contract_topics(), served  # the graph's topics only: no /rosout, no /parameter_events
    for topic, type_name in TYPES.items():
        channel = client.channels[topic]
        definition = (VENV / "share" / Path(type_name).parts[0] / "msg" / f"{Path(type_name).name}.msg").read_text()
        assert (channel["encoding"], channel["schemaName"], channel["schemaEncoding"]) == ("cdr", type_name, "ros2msg")
        assert channel["schema"].startswith(definition), topic
    check_messages(received, amplitude, limit)


def check_messages(received: dict[str, list[tuple[int, int, bytes]]], amplitude: float, limit: float) -> None:
    for topic, items in received.items():
        assert all(0 <= wall - log < 5e9 for log, wall, _ in items), topic  # log time: when the viewer took it
        msgs = [decode(payload, TYPES[topic]) for _, _, payload in items]
        if TYPES[topic].startswith("geometry_msgs"):
            stamps = [m.header.stamp.sec * 10**9 + m.header.stamp.nanosec for m in msgs]
            assert stamps == sorted(stamps) and len(set(stamps)) == len(stamps), topic
        if topic.endswith("reference/yaw"):
            assert all(abs(m.point.x) <= amplitude + 1e-9 for m in msgs)
        elif topic.endswith("state/attitude"):
            assert all(m.header.frame_id == contract.FRAME_NED for m in msgs)
            assert all(math.isfinite(m.vector.z) and abs(m.vector.z) < 2 * amplitude for m in msgs)
        elif topic.endswith("cmd/fins"):
            assert all(abs(m.vector.x) <= limit and m.vector.y == 0.0 for m in msgs)
        elif topic.endswith("state/fins"):
            assert all(m.header.frame_id == contract.FRAME_BODY and abs(m.vector.x) <= 1.2 * limit for m in msgs)
        else:
            states = {dict((kv.key, kv.value) for kv in m.status[0].values)["state"] for m in msgs}
            assert states <= set(contract.STATUS_STATES) and "running" in states, states
            assert {m.status[0].hardware_id for m in msgs} == {"pid-tuned"}
