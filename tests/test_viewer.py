"""The Foxglove viewer: clients of the Foxglove protocol against a running graph, and the
shipped layout against the contract's topics and the vehicle's fin limits.

The DDS tests run real processes (a realtime graph through ``auv launch`` and the viewer), each
on its own ROS_DOMAIN_ID (90, 92), and read the server with two clients: the ``websockets``
library (offering ``foxglove.sdk.v1`` as the Foxglove app does) and the official npm client,
``@foxglove/ws-protocol`` on ``ws`` (offering its own name, ``foxglove.websocket.v1``), which the
test installs with npm. Both check the advertised channels, then binary messageData frames, whose
CDR payloads are decoded by ``rosbags`` (not the viewer's code) against the scenario and the
fins' limits.
"""

from __future__ import annotations

import base64
import json
import math
import os
import re
import shutil
import signal
import socket
import struct
import subprocess
import sys
import tempfile
import time
from collections.abc import Callable, Iterator
from contextlib import contextmanager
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
"""Its older name, the spec's and ``@foxglove/ws-protocol``'s; the viewer accepts it too."""
WS_PROTOCOL = {"@foxglove/ws-protocol": "0.8.0", "ws": "8.23.4"}
"""The npm packages of the official client's test, pinned (0.8.0: the newest on npm)."""
NODE_CLIENT = Path(__file__).with_name("foxglove_ws_client.cjs")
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


def test_an_address_not_of_this_machine_is_one_line_and_exit_2():
    proc = subprocess.run([*AUV_VIEW, "--host", "no-such-host.invalid"], env=ros_env(91), capture_output=True,
                          text=True, timeout=60)
    assert proc.returncode == 2, proc.stdout + proc.stderr
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1 and "cannot serve on no-such-host.invalid:8765" in lines[0] and "--host" in lines[0], lines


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


@contextmanager
def viewed_graph(tmp_path: Path, domain: int, viewer: list[str]) -> Iterator[tuple[str, Procs]]:
    """A realtime graph (a yaw sine, pid-tuned) and ``viewer`` serving it on a free port; its URL.

    Both are stopped with SIGINT at the end: the launcher exits 130, the viewer 0.
    """
    port = free_port()
    scn = scenario(tmp_path, "view", duration=600.0)
    with Procs(tmp_path, ros_env(domain)) as procs:
        served = procs.start("viewer", [*viewer, "--port", str(port)])
        launcher = procs.start("launch", [str(VENV / "bin" / "auv"), "launch", str(scn), "--mode", "realtime",
                                          "--domain-id", str(domain)])
        procs.wait_for_line("viewer", f"open connection ws://127.0.0.1:{port}", 30)
        yield f"ws://127.0.0.1:{port}", procs
        launcher.send_signal(signal.SIGINT)
        assert launcher.wait(timeout=30) == 128 + signal.SIGINT, procs.log("launch")
        served.send_signal(signal.SIGINT)
        assert served.wait(timeout=20) == 0, procs.log("viewer")


AMPLITUDE = 0.349
"""The yaw sine's amplitude [rad] in :func:`viewed_graph`'s scenario."""


@pytest.mark.ros
@pytest.mark.timeout(150)
def test_foxglove_client_gets_the_graphs_channels_and_decodes_their_messages(tmp_path):
    with viewed_graph(tmp_path, 90, VIEWER) as (url, _):
        with connect(url, subprotocols=[OLD_SUBPROTOCOL], open_timeout=10) as old:
            assert old.subprotocol == OLD_SUBPROTOCOL
            assert json.loads(old.recv(timeout=10))["op"] == "serverInfo"
        with pytest.raises(InvalidStatus, match="HTTP 400"), connect(url, subprotocols=["foxglove.websocket.v2"]):
            pass
        with connect(url, subprotocols=[OLD_SUBPROTOCOL, SUBPROTOCOL], open_timeout=10) as ws:
            assert ws.subprotocol == SUBPROTOCOL
            client = FoxgloveClient(ws, time.monotonic() + 90)
            client.wait_for_channels(set(TYPES))
            received = collect(client, list(TYPES), per_topic=40)
    assert client.info is not None and client.info["name"] == "auv viewer"
    served = set(client.channels)
    assert served <= contract_topics(), served  # the graph's topics only: no /rosout, no /parameter_events
    for topic, type_name in TYPES.items():
        channel = client.channels[topic]
        definition = (VENV / "share" / Path(type_name).parts[0] / "msg" / f"{Path(type_name).name}.msg").read_text()
        assert (channel["encoding"], channel["schemaName"], channel["schemaEncoding"]) == ("cdr", type_name, "ros2msg")
        assert channel["schema"].startswith(definition), topic
    check_messages(received, AMPLITUDE, math.radians(fin_limit_deg("paper")))


def ws_protocol_modules() -> Path:
    """node_modules with :data:`WS_PROTOCOL`, installed by npm once into a cache folder.

    The folder is ``$AUV_NPM_CACHE`` or, by default, one in the system's temp directory named
    by the versions; npm's own cache makes a second install cheap. Skips only if npm or node
    is missing; a failing install fails the test.
    """
    npm, node = shutil.which("npm"), shutil.which("node")
    if npm is None or node is None:
        pytest.skip(f"the official client's test needs npm and node (npm: {npm}, node: {node})")
    tag = "-".join(f"{name.strip('@').replace('/', '-')}-{v}" for name, v in WS_PROTOCOL.items())
    folder = Path(os.environ.get("AUV_NPM_CACHE", Path(tempfile.gettempdir()) / "auv-npm")) / tag
    modules = folder / "node_modules"
    if all(installed_version(modules, name) == version for name, version in WS_PROTOCOL.items()):
        return modules
    folder.mkdir(parents=True, exist_ok=True)
    specs = [f"{name}@{version}" for name, version in WS_PROTOCOL.items()]
    proc = subprocess.run([npm, "install", "--no-audit", "--no-fund", "--no-save", "--prefix", str(folder), *specs],
                          capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, f"npm install {' '.join(specs)} failed:\n{proc.stderr[-2000:]}"
    for name, version in WS_PROTOCOL.items():
        assert installed_version(modules, name) == version, name
    return modules


def installed_version(modules: Path, name: str) -> str | None:
    manifest = modules / name / "package.json"
    return json.loads(manifest.read_text())["version"] if manifest.exists() else None


def run_node_client(modules: Path, url: str, offer: str, topics: list[str], count: int, timeout: float,
                    context: Callable[[], str]) -> list[dict]:
    """The events :data:`NODE_CLIENT` printed; asserts it got ``count`` messages of each topic
    (else says why, with ``context()``: the graph's log)."""
    proc = subprocess.run(["node", str(NODE_CLIENT), url, offer, ",".join(topics), str(count), str(int(timeout * 1000))],
                          env={**os.environ, "NODE_PATH": str(modules)}, capture_output=True, text=True,
                          timeout=timeout + 15)
    assert proc.returncode == 0, f"{proc.stderr}{proc.stdout[-1500:]}\nthe graph:\n{context()}"
    return [json.loads(line) for line in proc.stdout.splitlines()]


@pytest.mark.ros
@pytest.mark.timeout(480)
def test_the_official_npm_client_connects_with_its_own_subprotocol_and_decodes_the_graphs_messages(tmp_path):
    modules = ws_protocol_modules()
    runs: dict[str, list[dict]] = {}
    with viewed_graph(tmp_path, 92, AUV_VIEW) as (url, procs):
        for offer in ("default", SUBPROTOCOL):
            runs[offer] = run_node_client(modules, url, offer, list(TYPES), count=20, timeout=60,
                                          context=lambda: procs.log("launch")[-1500:])
    for offer, events in runs.items():
        opened = next(e for e in events if e["event"] == "open")
        assert opened["protocol"] == opened["offered"] == (OLD_SUBPROTOCOL if offer == "default" else offer)
        assert [e["name"] for e in events if e["event"] == "serverInfo"] == ["auv viewer"]
        channels = {c["topic"]: c for e in events if e["event"] == "advertise" for c in e["channels"]}
        assert set(channels) <= contract_topics() and set(TYPES) <= set(channels), sorted(channels)
        for topic, type_name in TYPES.items():
            assert channels[topic] == {"topic": topic, "encoding": "cdr", "schemaName": type_name,
                                       "schemaEncoding": "ros2msg"}
        received: dict[str, list[tuple[int, int, bytes]]] = {t: [] for t in TYPES}
        for e in events:  # Date.now() counts whole milliseconds: the receipt was before the next one
            if e["event"] == "message":
                received[e["topic"]].append((int(e["logTime"]), e["wallTimeMs"] * 10**6 + 10**6,
                                             base64.b64decode(e["data"])))
        assert min(len(v) for v in received.values()) >= 20, {t: len(v) for t, v in received.items()}
        check_messages(received, AMPLITUDE, math.radians(fin_limit_deg("paper")))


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
