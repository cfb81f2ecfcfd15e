"""The recorder beside CPU hogs: messages lost per topic in a recorded lockstep graph.

Runs the tester's two cases of issue 15 (the rudder and the depth sine, uncontrolled, 120 s,
so 2,400 steps) as recorded lockstep graphs (``auv launch --record``), two at once as
``make run`` runs them, first alone, then beside ``--hogs`` busy loops (two, with the two
graphs' eight processes, make a load of about 8 on these 2 cores), then beside the hogs with
the recorder stopped (SIGSTOP) for ``--stall`` seconds every 2 s, the starved recorder a
busier machine makes (what lost the tester's samples). For each run and topic it prints
the messages in the bag, the gaps in the publishers' sequence numbers found in the bag
(:mod:`auv_bag.losses`), and what the recorder itself counted and wrote into the bag's
metadata; then the report's verdict on the run against the plant's own metrics.json.

    python benchmarks/bench_recorder_load.py [--hogs 2] [--stall 0.5] [--duration 120] [--repeats 1]
                                             [--skip-idle] [--domain 66]

Prints figures; not a test (exit 0 whatever it finds).
"""

from __future__ import annotations

import argparse
import json
import os
import signal
import subprocess
import sys
import tempfile
import threading
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

from auv_bag import losses, metadata
from auv_bringup.launcher import Graph, GraphOptions, child_env, node_specs, supervise
from auv_bringup.paper import write_scenarios
from auv_experiments import suite
from auv_experiments.recorded_runs import load_run

CASES = (("rudder", "none"), ("depth", "none"))
HOG = "while 1: pass"
STALL_EVERY_S = 2.0


def start_hogs(count: int) -> list[subprocess.Popen]:
    return [subprocess.Popen([sys.executable, "-c", HOG]) for _ in range(count)]


def stop_hogs(hogs: list[subprocess.Popen]) -> None:
    for hog in hogs:
        hog.kill()
        hog.wait()


def run_cases(paths: list[Path], tmp: Path, domain: int, hogs: int, stall: float,
              tag: str) -> list[tuple[Path, int]]:
    """The cases as recorded lockstep graphs at the same time (as ``make run`` runs two), each on its
    own domain, beside ``hogs`` busy loops; each run's directory and exit code."""
    busy = start_hogs(hogs)
    try:
        with ThreadPoolExecutor(len(paths)) as pool:
            futures = [pool.submit(run_case, path, tmp / f"{path.stem}-{tag}", domain + i, stall)
                       for i, path in enumerate(paths)]
            return [f.result() for f in futures]
    finally:
        stop_hogs(busy)


def run_case(scn_path: Path, out: Path, domain: int, stall: float) -> tuple[Path, int]:
    """One recorded graph; with ``stall`` > 0 its recorder is stopped (SIGSTOP) for that many
    seconds every STALL_EVERY_S, as a machine that starves it would."""
    opts = GraphOptions(scenario=scn_path, mode="lockstep", out=out, record=out / "bag")
    with open(out.parent / f"{out.name}.log", "w") as log:
        graph = Graph(node_specs(opts), child_env(domain), out=log)
        done = threading.Event()
        try:
            graph.start()
            if stall > 0:
                threading.Thread(target=stall_recorder, args=(graph, stall, done), daemon=True).start()
            return out, supervise(graph, lambda: False, 5.0)
        finally:
            done.set()
            graph.stop(5.0)


def stall_recorder(graph: Graph, stall: float, done: threading.Event) -> None:
    recorder = graph.procs["recorder"]
    while not done.wait(STALL_EVERY_S):
        recorder.send_signal(signal.SIGSTOP)
        done.wait(stall)
        recorder.send_signal(signal.SIGCONT)


def topic_rows(bag: Path) -> list[str]:
    """Per topic: messages in the bag, sequence gaps in the bag, the recorder's own count."""
    meta = metadata.read(bag)
    counted = losses.recorded_losses(meta)
    gaps = losses.bag_sequence_gaps(bag)
    rows = []
    for topic in sorted(t.name for t in meta.topics):
        g = gaps.get(topic, losses.SequenceGaps())
        in_bag = f"{g.lost:6d}" if g.checked else "     -"
        own = "     -" if counted is None or topic not in counted else f"{counted[topic]:6d}"
        rows.append(f"    {topic:28s} {g.received:7d} {in_bag} {own}")
    return rows


def verdict(out: Path) -> tuple[str, bool]:
    """The report's row for the run beside the plant's metrics.json, and whether it is sound: a complete
    record gives the plant's figures, an incomplete one says so (it gives no figure as a result)."""
    plant = json.loads((out / "metrics.json").read_text())
    (run,) = load_run(out)
    m = run["metrics"]
    said = m["record"] if m["record"] != "complete" else "diverged" if m["diverged"] else \
        f"stable={m['stable']} rmse={m['rmse']:.6g}"
    same = m.get("rmse") == plant["rmse"] and m.get("stable") == plant["stable"]
    return (f"    report: {said}; plant: stable={plant['stable']} rmse={plant['rmse']:.6g} "
            f"({'equal' if same else 'DIFFERENT'})"), same or m["record"] != "complete"


def print_run(out: Path, code: int) -> bool:
    """A run's rows; False when it failed or its complete record's report differs from the plant's figures."""
    print(f"  {out.name}: exit {code}")
    if code != 0 or not (out / "bag" / "metadata.yaml").is_file():
        print(f"    failed; see {out}.log")
        return False
    row, same = verdict(out)
    print("\n".join([f"    {'topic':28s} {'in bag':>7s} {'gaps':>6s} {'own':>6s}", *topic_rows(out / "bag"), row]),
          flush=True)
    return same


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--hogs", type=int, default=2, help="busy loops beside the loaded runs (default 2)")
    ap.add_argument("--duration", type=float, default=120.0, help="run length [s] (default 120, as make run)")
    ap.add_argument("--stall", type=float, default=0.5, help="in the third set of runs, stop the recorder "
                    f"(SIGSTOP) for this many seconds every {STALL_EVERY_S:g} s (default 0.5)")
    ap.add_argument("--skip-idle", action="store_true", help="leave out the runs without hogs")
    ap.add_argument("--repeats", type=int, default=1, help="runs per case and load (default 1)")
    ap.add_argument("--domain", type=int, default=66, help="ROS_DOMAIN_ID of the first graph, the next ones count up "
                    "(default 66)")
    args = ap.parse_args()
    os.environ.setdefault("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")
    scns = [suite.scenario_for(ch, "sine", {"kind": kind}, 1, duration=args.duration) for ch, kind in CASES]
    print(f"recorded lockstep graphs, {args.duration:g} s, {os.cpu_count()} CPUs; per topic: messages in the "
          "bag, lost (sequence gaps in the bag), lost (the recorder's count in metadata.yaml)")
    bad: list[str] = []
    with tempfile.TemporaryDirectory(prefix="bench_recorder_load_") as tmp:
        paths = write_scenarios(scns, Path(tmp) / "scenarios")
        for hogs, stall in ((0, 0.0), (args.hogs, 0.0), (args.hogs, args.stall)):
            if (hogs, stall) == (0, 0.0) and args.skip_idle:
                continue
            for i in range(args.repeats):
                runs = run_cases(paths, Path(tmp), args.domain, hogs, stall, f"hogs{hogs}-stall{stall:g}-{i}")
                print(f"{len(paths)} graphs at once beside {hogs} hogs, recorder stalled {stall:g} s every "
                      f"{STALL_EVERY_S:g} s (load {os.getloadavg()[0]:.1f} at the end)")
                bad += [out.name for out, code in runs if not print_run(out, code)]
    if bad:
        print(f"bench_recorder_load: {len(bad)} run(s) failed or their complete record's report differs from the plant: "
              f"{', '.join(bad)}")
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
