"""What flying on the Kalman filter's estimate costs the LQI: the paper suite's yaw and depth cells
(nominal plant, the suite's disturbances and sensor noise, 600 s), the LQI on its estimate (the
kind's default), the LQI on the simulator's true state (``state: true``) and the MPC oracle (true
state, the best achievable), over the evaluation seeds. Prints docs/results.md's table.

``python tools/estimator_study.py [--seeds 1,2,3,4,5] [--jobs N]``
"""

from __future__ import annotations

import argparse
import math
import statistics
import sys

from auv_experiments.suite import EVAL_SEEDS, run_many, scenario_for

VARIANTS = (("LQI on estimate", {"kind": "lqi"}), ("LQI on true state", {"kind": "lqi", "state": "true"}),
            ("MPC oracle", {"kind": "oracle"}))
CELLS = (("yaw", "sine"), ("yaw", "random"), ("depth", "sine"), ("depth", "random"))
UNIT = {"yaw": ("°", math.degrees(1.0)), "depth": ("m", 1.0)}


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--seeds", default=",".join(map(str, EVAL_SEEDS)))
    p.add_argument("--jobs", type=int, default=None)
    p.add_argument("--duration", type=float, default=600.0)
    args = p.parse_args(argv)
    seeds = [int(s) for s in args.seeds.split(",")]
    runs = [(cell, name, seed) for cell in CELLS for name, _ in VARIANTS for seed in seeds]
    spec = dict(VARIANTS)
    rows = run_many([scenario_for(ch, ref, spec[name], seed, duration=args.duration)
                     for (ch, ref), name, seed in runs], jobs=args.jobs, progress=False)
    rmse: dict[tuple, list[float]] = {}
    for ((ch, ref), name, _), row in zip(runs, rows, strict=True):
        rmse.setdefault((ch, ref, name), []).append(float(row["rmse"]))
    names = [n for n, _ in VARIANTS]
    print("| channel | reference | " + " | ".join(f"{n}, RMSE mean (worst)" for n in names)
          + " | estimate / true state | unit |")
    print("|---|---|" + "---|" * (len(names) + 2))
    for ch, ref in CELLS:
        unit, k = UNIT[ch]
        cells = [rmse[(ch, ref, n)] for n in names]
        text = [f"{k * statistics.fmean(v):.3f} ({k * max(v):.3f})" for v in cells]
        ratio = statistics.fmean(cells[0]) / statistics.fmean(cells[1])
        print(f"| {ch} | {ref} | " + " | ".join(text) + f" | {ratio:.2f} | {unit} |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
