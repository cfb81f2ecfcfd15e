"""A bad value in any section of a scenario is one error line and exit code 2, for every node and for
`auv simulate`: never a traceback, never a node that starts on it.

The table is made from the schemas themselves (every key of the header, the vehicle, the sample
times, the metrics, the reference kinds, the controller kinds, the disturbance and the initial
state), each given a value of the wrong kind. In this process each case builds each node's class
as ``run_node`` does and must raise what ``run_node`` turns into one line (a ParameterError or a
ConfigError); `auv simulate` runs on each. Real node processes then show the line and the exit code
for one bad key of every section.
"""

from __future__ import annotations

import copy
import subprocess
from collections.abc import Iterator
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import pytest
import yaml
from graph_util import DISTURBANCE, VENV, YAW_GAINS, ros_env

from auv_graph.scenario import HEADER, installed_sections
from auv_graph.schema import ConfigError, Field, Section
from auv_plant_sim.disturbance import DISTURBANCE as DISTURBANCE_SECTION
from auv_plant_sim.sections import INITIAL
from auv_reference.spec import signal_kinds
from auv_rnf_controller.settings import section

BASE = {"name": "bad", "channel": "yaw", "reference": {"kind": "sine", "amplitude": 0.349, "period": 60.0},
        "controller": {"kind": "pid-tuned", "gains": YAW_GAINS}, "disturbance": DISTURBANCE,
        "initial": {"psi": 0.0}, "duration": 5.0, "seed": 3, "metrics": {"settle_time": 1.0}}
RNF = {"kind": "rnf"}
NODES = {"plant_sim": ("auv_plant_sim.plant_node", "PlantNode"),
         "reference": ("auv_reference.reference_node", "ReferenceNode"),
         "controller": ("auv_rnf_controller.controller_node", "ControllerNode")}
NOT_CHECKED_HERE = {"reference", "controller", "disturbance", "initial"}
"""Header keys of type 'any': each is a section checked by its owner (its own cases below)."""


def bad_value(f: Field) -> object | None:
    """A value the field must refuse (None: the field takes anything)."""
    return {"float": "0.5x", "int": "3x", "bool": "maybe", "choice": "no-such-choice", "str": ["a", "list"],
            "path": "/no/such/file.npz", "section": "not a mapping", "table": "not a mapping"}.get(f.type)


def keys(section: Section, path: tuple[str, ...]) -> Iterator[tuple[tuple[str, ...], Field]]:
    """Every key of a section, nested sections' keys too (a table: its first allowed key)."""
    for name, f in section.fields.items():
        yield (*path, name), f
        if f.type == "section" and f.section is not None:
            yield from keys(f.section, (*path, name))
        if f.type == "table" and f.values is not None and f.keys:
            inner = f.values
            yield (*path, name, f.keys[0]), inner
            if inner.type == "section" and inner.section is not None:
                yield from keys(inner.section, (*path, name, f.keys[0]))


def with_value(doc: dict, path: tuple[str, ...], value: object) -> dict:
    out = copy.deepcopy(doc)
    d = out
    for k in path[:-1]:
        if not isinstance(d.get(k), dict):
            d[k] = {}
        d = d[k]
    d[path[-1]] = value
    return out


def cases() -> list[tuple[str, dict]]:
    """(the bad key's path, a scenario with that key's value bad), one per key of every section."""
    out: list[tuple[str, dict]] = []

    def add(base: dict, section: Section, prefix: tuple[str, ...], skip: set[str] = frozenset()) -> None:
        for path, f in keys(section, prefix):
            bad = bad_value(f)
            if bad is not None and path[len(prefix)] not in skip and path[-1] != "kind":
                out.append((".".join(path), with_value(base, path, bad)))

    add(BASE, HEADER, (), NOT_CHECKED_HERE)
    kinds = signal_kinds()
    for kind in ("sine", "random"):
        base = with_value(BASE, ("reference",), {"kind": kind, "amplitude": 0.349,
                                                 **({"period": 60.0} if kind == "sine" else {})})
        add(base, Section(kinds[kind]), ("reference",))
    add(BASE, section("pid-tuned"), ("controller",))
    add(with_value(BASE, ("controller",), RNF), section("rnf"), ("controller",))
    add(BASE, DISTURBANCE_SECTION, ("disturbance",))
    add(BASE, INITIAL, ("initial",))
    out += [("reference.kind", with_value(BASE, ("reference", "kind"), "wobble")),
            ("controller.kind", with_value(BASE, ("controller", "kind"), "magic"))]
    return out


CASES = cases()
SECTION_OF = {name: name.split(".")[0] for name, _ in CASES}
OWNER = {"reference": "reference", "controller": "controller", "disturbance": "plant_sim", "initial": "plant_sim"}
FILES = {"controller.weights"}
"""Keys that name a file: only the node that reads it checks it is there (on a vehicle, the nodes may run
on other computers, where the file is not)."""


def must_refuse(node: str, name: str) -> bool:
    return name not in FILES or OWNER.get(SECTION_OF[name]) == node


def write(tmp: Path, name: str, doc: dict) -> Path:
    path = tmp / f"{name}.yaml"
    path.write_text(yaml.safe_dump(doc, sort_keys=False))
    return path


def test_the_table_covers_every_section_and_the_sections_every_node_checks():
    sections = set(SECTION_OF.values())
    assert {"vehicle", "sample_times", "metrics", "duration", "seed", "preview_steps", "reference", "controller",
            "disturbance", "initial"} <= sections
    assert set(installed_sections()) == {"reference", "controller", "disturbance", "initial", "vehicle"}
    assert len(CASES) > 60  # every key, not a sample: the RNF alone has dozens
    assert FILES <= set(SECTION_OF) and must_refuse("controller", "controller.weights")


@pytest.fixture(scope="module")
def rclpy_args():
    """Build a node class in this process with the scenario of a case, as run_node does (rclpy.init with
    the node's arguments; shut down after), on a domain of its own with discovery on localhost."""
    import rclpy

    def build(node: str, scn: Path) -> None:
        import importlib

        module, cls = NODES[node]
        make = getattr(importlib.import_module(module), cls)
        with pytest.MonkeyPatch.context() as env:
            env.setenv("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")
            rclpy.init(args=["--ros-args", "-r", "__ns:=/auv", "-p", f"scenario:={scn}", "-p", "mode:=realtime",
                             "-p", "start_timeout:=0.5"], domain_id=19)
            try:
                made = make()
                made.destroy_node()
            finally:
                rclpy.try_shutdown()
    return build


@pytest.mark.parametrize("node", list(NODES))
def test_every_bad_key_stops_every_node_with_an_error_run_node_turns_into_one_line(node, rclpy_args, tmp_path):
    from auv_graph.ros_io import ParameterError

    accepted, crashed = [], []
    for i, (name, doc) in enumerate(CASES):
        if not must_refuse(node, name):
            continue
        scn = write(tmp_path, f"case{i}", doc)
        try:
            rclpy_args(node, scn)
            accepted.append(name)
        except (ParameterError, ConfigError):
            pass
        except Exception as exc:  # noqa: BLE001 - what the test looks for: any other error is a traceback
            crashed.append(f"{name}: {type(exc).__name__}: {exc}")
    assert not crashed, "\n".join(crashed)
    assert not accepted, f"{node} started on a bad value of: {', '.join(accepted)}"


def test_auv_simulate_gives_one_line_and_exit_2_for_every_bad_key(tmp_path, capsys):
    from auv_bringup.cli import main

    wrong = []
    for i, (name, doc) in enumerate(CASES):
        scn = write(tmp_path, f"case{i}", doc)
        code = main(["simulate", str(scn), "--out", str(tmp_path / "out")])
        err = capsys.readouterr().err.strip().splitlines()
        if code != 2 or len(err) != 1 or name.split(".")[-1] not in err[0]:
            wrong.append(f"{name}: exit {code}, {err}")
    assert not wrong, "\n".join(wrong)


PROCESS_CASES = ("duration", "reference.amplitude", "controller.gains.rudder.kp", "disturbance.noise_yaw")
"""One bad key of the header and of each node's own section, for the process runs (the table above runs
every key in this process)."""


@pytest.mark.ros
def test_a_node_process_prints_one_line_and_exits_2_for_a_bad_key_of_any_section(tmp_path):
    """The real processes, for a bad key of the header and of each node's own section (so each node
    also meets two sections it does not own): exit 2 and one line on the console (rcl's log line:
    'cannot start: ... <key> ...'), no traceback."""
    env = ros_env(96)
    docs = dict(CASES)
    runs = [(node, name, write(tmp_path, f"{node}-{i}", docs[name]))
            for node in NODES for i, name in enumerate(PROCESS_CASES)]

    def run(case: tuple[str, str, Path]) -> tuple[str, str, int, str]:
        node, name, scn = case
        exe = str(VENV / "bin" / node)
        proc = subprocess.run([exe, "--ros-args", "-r", "__ns:=/auv", "-p", f"scenario:={scn}", "-p",
                               "mode:=realtime"], env=env, capture_output=True, text=True, timeout=60)
        return node, name, proc.returncode, (proc.stdout + proc.stderr).strip()

    with ThreadPoolExecutor(2) as pool:
        results = list(pool.map(run, runs))
    wrong = [f"{node} {name}: exit {code}: {out}" for node, name, code, out in results
             if code != 2 or len(out.splitlines()) != 1 or "cannot start" not in out
             or name.split(".")[-1] not in out or "Traceback" in out]
    assert not wrong, "\n\n".join(wrong)
