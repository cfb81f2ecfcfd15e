"""What flying on the Kalman filter's estimate costs the LQI: the paper suite's yaw and depth cells
(nominal plant, the suite's disturbances and sensor noise, 600 s), the LQI on its estimate (the
kind's default), the LQI on the simulator's true state (``state: true``), the deployable MPC (the
``mpc`` kind: the oracle's MPC on the filter, the design model and the default 10-step preview)
and the MPC oracle (true state and plant, the whole horizon's reference: the best achievable), over
the evaluation seeds. Prints docs/results.md's table.

``python tools/estimator_study.py [--seeds 1,2,3,4,5] [--jobs N]``

The ``mpc`` runs are built from its :data:`auv_rnf_controller.mpc_kind.KIND` and flown in the loop
of the cell's LQI scenario (the same parts, fins and the channel's, and the same preview), so they
run before the kind's entry point is installed.
"""

from __future__ import annotations

import argparse
import dataclasses
import math
import statistics
import sys

from auv_experiments.closed_loop import run
from auv_experiments.scenario import Scenario
from auv_experiments.suite import EVAL_SEEDS, run_many, scenario_for
from auv_rnf_controller import mpc_kind

MPC = "MPC on estimate"
MPC_SUFFIX = "-as-mpc"
VARIANTS = (("LQI on estimate", {"kind": "lqi"}), ("LQI on true state", {"kind": "lqi", "state": "true"}),
            (MPC, {"kind": "lqi"}), ("MPC oracle", {"kind": "oracle"}))
CELLS = (("yaw", "sine"), ("yaw", "random"), ("depth", "sine"), ("depth", "random"))
UNIT = {"yaw": ("°", math.degrees(1.0)), "depth": ("m", 1.0)}


def fly_mpc(scn: Scenario) -> dict:
    """The ``mpc`` kind flown in the loop of ``scn`` (an LQI scenario: the parts and preview it gets)."""
    ctrl = mpc_kind.KIND.build({"kind": "mpc"}, scn.channel, scn.vehicle_params(), scn.design_params(),
                               scn.control_dt, scn.plant_dt)
    return run(scn, controller=ctrl).metrics


def fly(scn: Scenario) -> dict:
    """A cell's run; the MPC's are marked by their name (:data:`MPC_SUFFIX`)."""
    return fly_mpc(scn) if scn.name.endswith(MPC_SUFFIX) else run(scn).metrics


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--seeds", default=",".join(map(str, EVAL_SEEDS)))
    p.add_argument("--jobs", type=int, default=None)
    p.add_argument("--duration", type=float, default=600.0)
    args = p.parse_args(argv)
    seeds = [int(s) for s in args.seeds.split(",")]
    runs = [(cell, name, seed) for cell in CELLS for name, _ in VARIANTS for seed in seeds]
    spec = dict(VARIANTS)
    tasks = []
    for (ch, ref), name, seed in runs:
        scn = scenario_for(ch, ref, spec[name], seed, duration=args.duration)
        tasks.append(dataclasses.replace(scn, name=scn.name + MPC_SUFFIX) if name == MPC else scn)
    rows = run_many(tasks, jobs=args.jobs, progress=False, runner=fly)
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
