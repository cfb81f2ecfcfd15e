"""Node-graph speed: lockstep steps/s against the bare DDS round trip, realtime latency, CPU per node.

Prints its figures; not a test. Starts the real nodes as processes (through
:mod:`auv_bringup.launcher`) on ROS_DOMAIN_ID 39, localhost discovery.
``python benchmarks/bench_graph.py [--lockstep-duration S] [--realtime-duration S] [--kinds K ...]``.

Lockstep: one shipped scenario per controller kind (``LOCKSTEP``, and the vehicle-mode survey),
each flown for ``--lockstep-duration`` sim seconds, beside the bare rclpy round-trip rate
between two processes measured in the same run (``bench_pingpong.py``'s back-to-back
cadence, before and after the graphs: machines and minutes differ, so the figure is the
ratio). Targets (issue 31): >= 60 % of the round-trip rate, >= 40 % in vehicle mode. A run
that ends before its last step (diverged, aborted) or misses a command stops the benchmark
with its reason: a short run would time the start-up, not the stepping.
Realtime: latency p50 <= 1 ms, p99 <= 3 ms; the recorder's cost on the p99 <= 10 %. Runs with
and without the recorder alternate (``--pairs``), and the medians are compared, since one
run's p99 moves by tens of percent on this machine; the machine's own stalls of a lone
process are printed first as the floor under any p99.
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from auv_bringup.launcher import PLANT, Graph, GraphOptions, child_env, node_specs
from auv_graph.scenario import load_scenario, resolve_scenario

DOMAIN = 39
CLK_TCK = os.sysconf("SC_CLK_TCK")
LOCKSTEP = {"none": "pitch-sine-none.yaml", "pid-table3": "rudder-sine-pid-table3.yaml",
            "pid-tuned": "yaw-random-pid-tuned.yaml", "pid-tuned-ff": "yaw-sine-pid-tuned-ff.yaml",
            "lqi": "pitch-sine-lqi.yaml", "rnf": "yaw-random-rnf.yaml",
            "vehicle mode (rnf survey)": "vehicle-lawnmower-rnf.yaml"}
"""The shipped scenario each lockstep figure flies (share/auv_bringup/scenarios)."""
REALTIME = "yaw-random-pid-tuned.yaml"
VEHICLE_TARGET, TARGET = 0.40, 0.60


class ShortRunError(RuntimeError):
    """A benchmark run that did not fly what it was to measure."""


def cpu_seconds(pid: int) -> float | None:
    """utime + stime of a process from /proc/<pid>/stat (None once it is gone)."""
    try:
        fields = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()
    except (OSError, IndexError):
        return None
    return (int(fields[11]) + int(fields[12])) / CLK_TCK


def run_graph(tmp: Path, scenario: str, mode: str, duration: float, record: bool = False,
              tag: str = "") -> tuple[dict, dict[str, float]]:
    """Run a shipped scenario once for ``duration``; graph.json of the plant and each node's CPU
    share while stepping. ShortRunError if it ended early, diverged or missed a command."""
    tag = mode + ("-rec" if record else "") + tag
    scn = resolve_scenario(scenario)
    out = tmp / f"out-{tag}"
    specs = node_specs(GraphOptions(scenario=scn, mode=mode, duration=duration, out=out,
                                    record=tmp / f"bag-{tag}" if record else None))
    env = child_env(DOMAIN) | {"ROS_AUTOMATIC_DISCOVERY_RANGE": "LOCALHOST"}
    with open(tmp / f"{tag}.log", "w") as log:
        graph = Graph(specs, env, out=log)
        graph.start()
        try:
            cpu = _sample_cpu(graph, tmp / f"{tag}.log")
        finally:
            graph.stop(5.0)
    g = json.loads((out / "graph.json").read_text())
    check_complete(scenario, g, json.loads((out / "metrics.json").read_text()), duration, mode)
    return g, cpu


def check_complete(scenario: str, g: dict, metrics: dict, duration: float, mode: str) -> None:
    """ShortRunError unless the run flew every step of ``duration``, stayed stable and (lockstep)
    answered every command."""
    steps = round(duration / load_scenario(resolve_scenario(scenario)).control_dt)
    why = []
    if g["steps"] != steps:
        why.append(f"{g['steps']} of {steps} steps")
    flat = _flat(metrics)
    bad = sorted(k for k, v in flat if (k.endswith("stable") and v is False) or (k.endswith("diverged") and v is True))
    if bad:
        why.append("not stable: " + ", ".join(bad))
    if mode == "lockstep" and g["missed_commands"]:
        why.append(f"{g['missed_commands']} missed commands")
    if why:
        raise ShortRunError(f"{scenario} ({mode}, {duration:g} s) did not run as measured: {'; '.join(why)}")


def _flat(d: dict, prefix: str = "") -> list[tuple[str, object]]:
    out = []
    for k, v in d.items():
        out += _flat(v, f"{prefix}{k}.") if isinstance(v, dict) else [(f"{prefix}{k}", v)]
    return out


def _sample_cpu(graph: Graph, log: Path) -> dict[str, float]:
    """CPU per node (fraction of one core) from 'graph ready' to the plant's last sample."""
    while "graph ready" not in log.read_text():
        if graph.exited():
            raise RuntimeError(f"graph did not start: {log.read_text()}")
        time.sleep(0.05)
    pids = {name: p.pid for name, p in graph.procs.items()}
    start = {name: cpu_seconds(pid) for name, pid in pids.items()}
    t0 = time.monotonic()
    last, t1 = dict(start), t0
    while PLANT not in graph.exited():
        now = {name: cpu_seconds(pid) for name, pid in pids.items()}
        if "finished" not in log.read_text() and all(v is not None for v in now.values()):
            last, t1 = now, time.monotonic()
        time.sleep(0.1)
    wall = max(t1 - t0, 1e-9)
    return {name: (last[name] - start[name]) / wall for name in pids}


def machine_stalls(seconds: float) -> dict[str, float]:
    """What this machine does to a lone 100 Hz loop: sleep(10 ms) overshoot, and gaps in a busy loop.

    The baseline for the realtime figures: no graph can have a latency p99 below the
    stalls the machine puts on a single process that does nothing else.
    """
    over = []
    end = time.monotonic() + seconds / 2
    while time.monotonic() < end:
        t = time.perf_counter()
        time.sleep(0.01)
        over.append((time.perf_counter() - t - 0.01) * 1e3)
    gaps, stalled = 0, 0.0
    end = time.monotonic() + seconds / 2
    last = time.perf_counter()
    while time.monotonic() < end:
        now = time.perf_counter()
        if now - last > 0.004:
            gaps += 1
            stalled += now - last
        last = now
    return {"sleep_over_p50": float(np.percentile(over, 50)), "sleep_over_p99": float(np.percentile(over, 99)),
            "busy_gaps": gaps / (seconds / 2), "busy_stalled": stalled / (seconds / 2)}


def latency(g: dict) -> str:
    return (f"p50 {g['latency_ms_p50']:.2f} ms, p90 {g['latency_ms_p90']:.2f} ms, p99 {g['latency_ms_p99']:.2f} ms, "
            f"max {g['latency_ms_max']:.1f} ms")


def lockstep_figures(tmp: Path, kinds: list[str], duration: float) -> None:
    """Each kind's lockstep steps/s against the bare round-trip rate of the same minutes."""
    before = bare_rate(5.0)
    rows = [(kind, *run_graph(tmp, LOCKSTEP[kind], "lockstep", duration, tag=f"-{i}"))
            for i, kind in enumerate(kinds)]
    after = bare_rate(5.0)
    bare = (before + after) / 2
    print(f"bare rclpy round trip, back to back: {before:.0f}/s before the graphs, {after:.0f}/s after")
    for kind, g, cpu in rows:
        target = VEHICLE_TARGET if kind.startswith("vehicle") else TARGET
        ratio = g["steps_per_s"] / bare
        print(f"lockstep {kind} ({LOCKSTEP[kind]}): {g['steps']} steps in {g['wall_s']:.2f} s = "
              f"{g['steps_per_s']:.0f} steps/s = {100 * ratio:.0f} % of the round trip "
              f"(target >= {100 * target:.0f} %{'' if ratio >= target else ': NOT MET'})")
        per_step = {n: 1e3 * c * g["wall_s"] / g["steps"] for n, c in cpu.items()}
        print("  CPU per step: " + ", ".join(f"{n} {ms:.2f} ms ({100 * cpu[n]:.0f} % of a core)"
                                            for n, ms in per_step.items()))


def bare_rate(seconds: float) -> float:
    """Round trips per second between two bare rclpy processes (bench_pingpong's back to back)."""
    sys.path.insert(0, str(Path(__file__).parent))
    from bench_pingpong import back_to_back_rate

    return back_to_back_rate(seconds)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--lockstep-duration", type=float, default=300.0, help="sim seconds per kind")
    ap.add_argument("--kinds", nargs="+", choices=list(LOCKSTEP), default=list(LOCKSTEP), metavar="KIND",
                    help=f"lockstep figures to make (default all: {', '.join(LOCKSTEP)})")
    ap.add_argument("--realtime-duration", type=float, default=30.0, help="wall = sim seconds, per run")
    ap.add_argument("--pairs", type=int, default=2, help="realtime runs without/with the recorder, interleaved (0: none)")
    args = ap.parse_args()
    load = os.getloadavg()[0]
    print(f"machine: {os.cpu_count()} cores, load average {load:.1f}; Fast DDS, "
          f"RMW_FASTRTPS_PUBLICATION_MODE={child_env(None)['RMW_FASTRTPS_PUBLICATION_MODE']}")
    m = machine_stalls(10.0)
    print(f"machine baseline, one idle process: sleep(10 ms) overshoot p50 {m['sleep_over_p50']:.2f} ms, "
          f"p99 {m['sleep_over_p99']:.2f} ms; a busy loop is stopped > 4 ms {m['busy_gaps']:.1f} times/s, "
          f"{100 * m['busy_stalled']:.1f} % of the time")
    try:
        with tempfile.TemporaryDirectory() as d:
            tmp = Path(d)
            lockstep_figures(tmp, args.kinds, args.lockstep_duration)
            if args.pairs:
                realtime_figures(tmp, args.realtime_duration, args.pairs)
    except ShortRunError as exc:
        raise SystemExit(f"bench_graph: {exc}") from None


def realtime_figures(tmp: Path, duration: float, pairs: int) -> None:
    """Measurement-to-command latency with and without the recorder, interleaved."""
    plain, recorded = [], []
    for i in range(pairs):
        g, cpu = run_graph(tmp, REALTIME, "realtime", duration, tag=f"-{i}")
        plain.append(g)
        print(f"realtime run {i + 1} ({REALTIME}): {g['latency_samples']} commands, measurement->command latency "
              f"{latency(g)}; neutral holds {g['neutral_holds']}")
        print("  CPU per node: " + ", ".join(f"{n} {100 * c:.1f} %" for n, c in cpu.items()))
        r, cpu = run_graph(tmp, REALTIME, "realtime", duration, record=True, tag=f"-{i}")
        recorded.append(r)
        print(f"  with the recorder (--all): {latency(r)}")
        print("  CPU per node: " + ", ".join(f"{n} {100 * c:.1f} %" for n, c in cpu.items()))
    for q, target in (("p50", "<= 1 ms"), ("p90", ""), ("p99", "<= 3 ms")):
        a = float(np.median([g[f"latency_ms_{q}"] for g in plain]))
        b = float(np.median([g[f"latency_ms_{q}"] for g in recorded]))
        print(f"latency {q}: {a:.2f} ms{f' (target {target})' if target else ''}; with the recorder "
              f"{b:.2f} ms, cost {100 * (b / a - 1):+.0f} %" + (" (target <= 10 %)" if q == "p99" else ""))


if __name__ == "__main__":
    main()
