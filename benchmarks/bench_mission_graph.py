"""The shipped survey through the lockstep node graph, every designed kind, on paper and remus100.

For each (vehicle, kind) it writes the shipped lawn-mower mission with that kind on both
channels (remus100: the suite's moments scaled to its fins), runs it with ``auv launch
--mode lockstep`` (real nodes over DDS, a free domain, localhost discovery), runs the same
scenario offline, and prints whether the graph run was stable, each channel's RMSE,
whether the graph's metrics equal the offline ones exactly, and the wall time.

    python benchmarks/bench_mission_graph.py [--vehicles paper,remus100] [--kinds rnf,lqi]
"""

from __future__ import annotations

import argparse
import json
import math
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import yaml

from auv_experiments.closed_loop import run
from auv_experiments.scenario import load_scenario, scenario_from_dict
from auv_experiments.suite import disturbance_for

KINDS = ("rnf", "pid-tuned", "pid-tuned-ff", "lqi", "oracle")


def mission(vehicle: str, kind: str) -> dict:
    doc = load_scenario("vehicle-lawnmower-rnf").to_dict()
    doc.pop("preview_steps")  # each kind's own preview (the oracle's horizon)
    doc["name"] = f"{vehicle}-lawnmower-{kind}"
    doc["controller"] = {"yaw": {"kind": kind}, "depth": {"kind": kind}}
    if vehicle != "paper":
        doc["vehicle"] = {"set": vehicle}
        doc["disturbance"] |= {k: v for k, v in disturbance_for(vehicle).items() if k.endswith("moment_sigma")}
    return doc


def fly(doc: dict, work: Path) -> dict:
    path = work / f"{doc['name']}.yaml"
    path.write_text(yaml.safe_dump(doc, sort_keys=False))
    out = work / doc["name"]
    t0 = time.perf_counter()
    auv = Path(sys.executable).with_name("auv")
    proc = subprocess.run([str(auv), "launch", str(path), "--mode", "lockstep", "--out", str(out)],
                          capture_output=True, text=True, timeout=600, env=os.environ.copy())
    wall = time.perf_counter() - t0
    if proc.returncode != 0 or not (out / "metrics.json").is_file():
        return {"rc": proc.returncode, "wall": wall, "error": (proc.stdout + proc.stderr)[-500:]}
    graph = json.loads((out / "metrics.json").read_text())
    offline = run(scenario_from_dict(doc)).metrics
    return {"rc": 0, "wall": wall, "graph": graph, "equal": json.dumps(graph, sort_keys=True, default=str)
            == json.dumps(json.loads(json.dumps(offline, default=float)), sort_keys=True, default=str)}


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--vehicles", default="paper,remus100")
    p.add_argument("--kinds", default=",".join(KINDS))
    args = p.parse_args(argv)
    work = Path(tempfile.mkdtemp(prefix="mission-graph-"))
    bad = 0
    for vehicle in args.vehicles.split(","):
        for kind in args.kinds.split(","):
            r = fly(mission(vehicle, kind), work)
            if r["rc"] != 0:
                bad += 1
                print(f"{vehicle:9s} {kind:13s} launch rc {r['rc']} ({r['wall']:.0f} s): {r['error']}")
                continue
            m, ch = r["graph"], r["graph"]["channels"]
            bad += not (m["stable"] and r["equal"])
            print(f"{vehicle:9s} {kind:13s} stable={m['stable']} yaw {math.degrees(ch['yaw']['rmse']):.3f}° "
                  f"depth {ch['depth']['rmse']:.3f} m  equal to offline: {r['equal']}  ({r['wall']:.0f} s)", flush=True)
    print(f"bench_mission_graph: {bad} run(s) not stable or not equal to offline ({work})")
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
