"""Node-graph speed: lockstep steps/s, realtime measurement→command latency, CPU per node.

Prints its figures; not a test. Starts the real nodes as processes (through
:mod:`auv_bringup.launcher`) on ROS_DOMAIN_ID 39, localhost discovery.
``python benchmarks/bench_graph.py [--lockstep-duration S] [--realtime-duration S]``.
Targets: lockstep >= 1,000 steps/s; realtime latency p50 <= 1 ms, p99 <= 3 ms; the recorder's
cost on the p99 <= 10 %. Realtime runs with and without the recorder alternate (``--pairs``),
and the medians are compared, since one run's p99 moves by tens of percent on this machine;
the machine's own stalls of a lone process are printed first as the floor under any p99.
"""

from __future__ import annotations

import argparse
import json
import os
import tempfile
import time
from pathlib import Path

import numpy as np
import yaml

from auv_bringup.launcher import PLANT, Graph, GraphOptions, child_env, node_specs

DOMAIN = 39
CLK_TCK = os.sysconf("SC_CLK_TCK")
SCENARIO = {"name": "bench", "channel": "yaw",
            "reference": {"kind": "sine", "amplitude": 0.349, "period": 60.0},
            "controller": {"kind": "pid-tuned", "gains": {"yaw": {"kp": 3.0, "ki": 0.3, "kd": 3.0}}},
            "disturbance": {"yaw_moment_sigma": 10.0, "noise_yaw": 0.003}, "seed": 1}


def cpu_seconds(pid: int) -> float | None:
    """utime + stime of a process from /proc/<pid>/stat (None once it is gone)."""
    try:
        fields = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()
    except (OSError, IndexError):
        return None
    return (int(fields[11]) + int(fields[12])) / CLK_TCK


def run_graph(tmp: Path, mode: str, duration: float, record: bool = False,
              tag: str = "") -> tuple[dict, dict[str, float]]:
    """Run the graph once; graph.json of the plant and each node's CPU share while stepping."""
    tag = mode + ("-rec" if record else "") + tag
    scn = tmp / f"{tag}.yaml"
    scn.write_text(yaml.safe_dump(SCENARIO | {"duration": duration}))
    out = tmp / f"out-{tag}"
    specs = node_specs(GraphOptions(scenario=scn, mode=mode, out=out, record=tmp / f"bag-{tag}" if record else None))
    env = child_env(DOMAIN) | {"ROS_AUTOMATIC_DISCOVERY_RANGE": "LOCALHOST"}
    with open(tmp / f"{tag}.log", "w") as log:
        graph = Graph(specs, env, out=log)
        graph.start()
        try:
            cpu = _sample_cpu(graph, tmp / f"{tag}.log")
        finally:
            graph.stop(5.0)
    return json.loads((out / "graph.json").read_text()), cpu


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


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--lockstep-duration", type=float, default=300.0, help="sim seconds (0.05 s steps)")
    ap.add_argument("--realtime-duration", type=float, default=30.0, help="wall = sim seconds, per run")
    ap.add_argument("--pairs", type=int, default=2, help="realtime runs without/with the recorder, interleaved")
    args = ap.parse_args()
    load = os.getloadavg()[0]
    print(f"machine: {os.cpu_count()} cores, load average {load:.1f}; Fast DDS, "
          f"RMW_FASTRTPS_PUBLICATION_MODE={child_env(None)['RMW_FASTRTPS_PUBLICATION_MODE']}")
    m = machine_stalls(10.0)
    print(f"machine baseline, one idle process: sleep(10 ms) overshoot p50 {m['sleep_over_p50']:.2f} ms, "
          f"p99 {m['sleep_over_p99']:.2f} ms; a busy loop is stopped > 4 ms {m['busy_gaps']:.1f} times/s, "
          f"{100 * m['busy_stalled']:.1f} % of the time")
    with tempfile.TemporaryDirectory() as d:
        tmp = Path(d)
        g, cpu = run_graph(tmp, "lockstep", args.lockstep_duration)
        print(f"lockstep: {g['steps']} steps in {g['wall_s']:.2f} s = {g['steps_per_s']:.0f} steps/s "
              f"(target >= 1000), {g['steps_per_s'] * 0.05:.0f} x real time; "
              f"missed commands {g['missed_commands']}")
        print("  CPU per node while stepping: " + ", ".join(f"{n} {100 * c:.0f} %" for n, c in cpu.items()))
        plain, recorded = [], []
        for i in range(args.pairs):
            g, cpu = run_graph(tmp, "realtime", args.realtime_duration, tag=f"-{i}")
            plain.append(g)
            print(f"realtime 100 Hz run {i + 1}: {g['latency_samples']} commands, measurement->command latency "
                  f"{latency(g)}; neutral holds {g['neutral_holds']}")
            print("  CPU per node: " + ", ".join(f"{n} {100 * c:.1f} %" for n, c in cpu.items()))
            r, cpu = run_graph(tmp, "realtime", args.realtime_duration, record=True, tag=f"-{i}")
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
