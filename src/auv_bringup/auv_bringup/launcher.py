"""``auv launch``: the node graph as processes, without ROS's launch system (pure subprocess).

Each node (reference, controller, plant_sim, and a recorder if asked) is its own process,
started with ``--ros-args`` (namespace, the mode's params file from ``config/``, any extra
params files, then ``-p`` overrides). Their log lines come out prefixed with the node's
name. Ctrl-C (SIGINT) or SIGTERM is passed on to every node. The run ends when the plant
has finished the scenario (exit 0); with ``--no-sim`` (a vehicle's driver instead of the
simulator, realtime only) when the controller has run the scenario's duration. If any node
dies before that, the whole graph is torn down with a message naming it and a non-zero exit.

Children get their own session (so a terminal's Ctrl-C reaches them once, through the
launcher) and the parent-death signal SIGTERM (so a launcher that is killed outright
does not leave nodes behind).
"""

from __future__ import annotations

import ctypes
import os
import shutil
import signal
import subprocess
import sys
import threading
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import TextIO

CONFIG_DIR = Path(__file__).parent / "config"
NODES = (("auv_reference", "reference"), ("auv_rnf_controller", "controller"), ("auv_plant_sim", "plant_sim"))
PLANT = "plant_sim"
RECORDER = ("auv_bag", "recorder")
CHILD_ENV = {
    "PYTHONUNBUFFERED": "1",
    "RCUTILS_COLORIZED_OUTPUT": "0",
    "RCUTILS_LOGGING_BUFFERED_STREAM": "1",
    # Fast DDS publishes reliable samples from the calling thread instead of a sender thread:
    # ten times less latency per message for a graph that steps on every command.
    "RMW_FASTRTPS_PUBLICATION_MODE": "SYNCHRONOUS",
}
EXIT_NODE_DIED, EXIT_USAGE, EXIT_INTERRUPTED = 1, 2, 130
POLL_S = 0.05
PR_SET_PDEATHSIG = 1


class LaunchError(RuntimeError):
    """The graph cannot be started (an executable or file is missing)."""


@dataclass
class NodeSpec:
    name: str
    argv: list[str]


@dataclass
class GraphOptions:
    scenario: Path
    mode: str = "lockstep"
    duration: float | None = None
    seed: int | None = None
    out: Path | None = None
    namespace: str = "/auv"
    params_files: Sequence[Path] = ()
    record: Path | None = None
    extra: dict[str, list[str]] = field(default_factory=dict)
    """More ``--ros-args`` items per node name (for tests and benchmarks)."""
    sim: bool = True
    """False (``--no-sim``): no plant_sim; a vehicle's driver serves the state topics, and
    the run ends when the controller has run the scenario's duration (realtime only)."""

    @property
    def last(self) -> str:
        """The node whose exit 0 ends the run: the plant, or the controller without one."""
        return PLANT if self.sim else "controller"


def find_executable(package: str, exe: str) -> str | None:
    """``<prefix>/lib/<package>/<exe>`` on AMENT_PREFIX_PATH (as ``ros2 run``), else on PATH."""
    for prefix in filter(None, os.environ.get("AMENT_PREFIX_PATH", "").split(os.pathsep)):
        path = Path(prefix) / "lib" / package / exe
        if path.is_file() and os.access(path, os.X_OK):
            return str(path)
    return shutil.which(exe)


def _param(name: str, value: object) -> list[str]:
    text = repr(float(value)) if isinstance(value, float) else str(value)
    return ["-p", f"{name}:={text}"]


def node_specs(opts: GraphOptions) -> list[NodeSpec]:
    """The command line of every node of the graph, recorder first, plant last."""
    specs = _recorder(opts) if opts.record is not None else []
    # Recording: every node waits for the recorder on its topics before it publishes, so a
    # lockstep run (faster than the recorder's discovery) loses nothing.
    wait = ["-p", f"wait_for_subscriber_nodes:=[{specs[0].name}]"] if specs else []
    for package, exe in NODES:
        if exe == PLANT and not opts.sim:
            continue
        path = find_executable(package, exe)
        if path is None:
            raise LaunchError(f"executable '{exe}' of {package} not found (run `make setup`)")
        specs.append(NodeSpec(exe, [path, "--ros-args", *_ros_args(opts, exe), *wait]))
    return specs


def _ros_args(opts: GraphOptions, exe: str) -> list[str]:
    args = ["-r", f"__ns:={opts.namespace}", "--params-file", str(CONFIG_DIR / f"{opts.mode}.yaml")]
    for f in opts.params_files:
        args += ["--params-file", str(f)]
    args += _param("scenario", opts.scenario.resolve()) + _param("mode", opts.mode)
    if opts.seed is not None:
        args += _param("seed", int(opts.seed))
    if opts.duration is not None:
        args += _param("duration", float(opts.duration))
    if exe == PLANT and opts.out is not None:
        args += _param("output_dir", opts.out.resolve())
    if exe == "reference" and opts.mode == "lockstep":
        args += _param("use_sim_time", "true")
    return args + opts.extra.get(exe, [])


def _recorder(opts: GraphOptions) -> list[NodeSpec]:
    """The recorder (another package's executable) if it is installed, else nothing."""
    path = find_executable(*RECORDER)
    if path is None:
        print("[launch] --record: no 'recorder' executable installed; not recording", flush=True)
        return []
    argv = [path, "-o", str(opts.record), "--all"] + (["--use-sim-time"] if opts.mode == "lockstep" else [])
    return [NodeSpec("recorder", argv)]


def _die_with_parent() -> None:
    """In the child before exec: SIGTERM when the launcher goes away."""
    try:
        ctypes.CDLL(None, use_errno=True).prctl(PR_SET_PDEATHSIG, signal.SIGTERM)
    except (OSError, AttributeError):
        pass


class Graph:
    """The running processes, their prefixed output, and teardown."""

    def __init__(self, specs: Sequence[NodeSpec], env: dict[str, str], out: TextIO = sys.stdout) -> None:
        self.specs, self.env, self.out = list(specs), env, out
        self.procs: dict[str, subprocess.Popen] = {}
        self._lock = threading.Lock()
        self._threads: list[threading.Thread] = []

    def say(self, name: str, line: str) -> None:
        with self._lock:
            self.out.write(f"[{name}] {line.rstrip()}\n")
            self.out.flush()

    def start(self) -> None:
        for spec in self.specs:
            self.procs[spec.name] = subprocess.Popen(
                spec.argv, env=self.env, stdin=subprocess.DEVNULL, stdout=subprocess.PIPE,
                stderr=subprocess.STDOUT, text=True, errors="replace", bufsize=1,
                start_new_session=True, preexec_fn=_die_with_parent)
        for name, proc in self.procs.items():
            self.say("launch", f"started {name} (pid {proc.pid})")
            thread = threading.Thread(target=self._pump, args=(name, proc), daemon=True)
            thread.start()
            self._threads.append(thread)

    def _pump(self, name: str, proc: subprocess.Popen) -> None:
        for line in proc.stdout:
            self.say(name, line)

    def exited(self) -> dict[str, int]:
        """Nodes that have ended, with their exit codes."""
        return {n: p.returncode for n, p in self.procs.items() if p.poll() is not None}

    def stop(self, timeout: float) -> None:
        """SIGINT every node still running; SIGTERM, then SIGKILL, whatever outlives ``timeout``."""
        for sig, wait in ((signal.SIGINT, timeout), (signal.SIGTERM, 2.0), (signal.SIGKILL, 2.0)):
            alive = [p for p in self.procs.values() if p.poll() is None]
            for p in alive:
                p.send_signal(sig)
            deadline = time.monotonic() + wait
            while any(p.poll() is None for p in alive) and time.monotonic() < deadline:
                time.sleep(POLL_S)
        for thread in self._threads:
            thread.join(timeout=1.0)


def child_env(domain_id: int | None) -> dict[str, str]:
    env = dict(os.environ)
    for key, value in CHILD_ENV.items():
        env.setdefault(key, value)
    if domain_id is not None:
        env["ROS_DOMAIN_ID"] = str(domain_id)
    return env


def supervise(graph: Graph, stop_requested: Callable[[], bool], shutdown_timeout: float,
              last: str = PLANT) -> int:
    """Wait for ``last`` to finish or a node to die; tear down; the launcher's exit code."""
    while True:
        if stop_requested():
            graph.say("launch", "interrupted: stopping the graph")
            graph.stop(shutdown_timeout)
            return EXIT_INTERRUPTED
        ended = graph.exited()
        if ended.get(last) == 0:
            graph.say("launch", f"{last} finished the scenario: stopping the graph")
            graph.stop(shutdown_timeout)
            return 0
        if ended:
            name, code = next(iter(ended.items()))
            graph.say("launch", f"ERROR: node '{name}' died (exit code {code}): tearing the graph down")
            graph.stop(shutdown_timeout)
            return EXIT_NODE_DIED
        time.sleep(POLL_S)


def run_graph(opts: GraphOptions, domain_id: int | None = None, shutdown_timeout: float = 5.0,
              stop_requested: Callable[[], bool] = lambda: False, out: TextIO = sys.stdout) -> int:
    """Run the graph until the plant finishes, without touching signal handlers (any thread).

    0, or 1 (a node died), 2 (cannot start), 130 (``stop_requested``). Log lines go to ``out``.
    """
    if not (CONFIG_DIR / f"{opts.mode}.yaml").is_file():
        print(f"auv launch: unknown mode '{opts.mode}'; allowed: lockstep, realtime", file=sys.stderr)
        return EXIT_USAGE
    if not opts.sim and opts.mode != "realtime":
        print("auv launch: --no-sim needs --mode realtime (lockstep time comes from the simulator's /clock)",
              file=sys.stderr)
        return EXIT_USAGE
    try:
        specs = node_specs(opts)
    except LaunchError as exc:
        print(f"auv launch: {exc}", file=sys.stderr)
        return EXIT_USAGE
    graph = Graph(specs, child_env(domain_id), out)
    try:
        graph.start()
        return supervise(graph, stop_requested, shutdown_timeout, opts.last)
    finally:
        graph.stop(shutdown_timeout)


def launch_graph(opts: GraphOptions, domain_id: int | None = None, shutdown_timeout: float = 5.0) -> int:
    """:func:`run_graph` with Ctrl-C and SIGTERM stopping the graph (main thread only)."""
    requested = threading.Event()
    stop_signals = (signal.SIGINT, signal.SIGTERM)
    previous = {sig: signal.signal(sig, lambda *_: requested.set()) for sig in stop_signals}
    try:
        return run_graph(opts, domain_id, shutdown_timeout, requested.is_set)
    finally:
        for sig, handler in previous.items():
            signal.signal(sig, handler)
