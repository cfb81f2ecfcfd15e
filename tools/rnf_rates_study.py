"""Does the RNF gain from the gyro's measured rate among its networks' inputs (issue 30, item 4)?

The paper suite's yaw, pitch and depth cells (nominal plant, the suite's disturbances and sensor
noise, the true output scored after 30 s) over the evaluation seeds, flown by the shipped RNF and
by the RNF with ``rates: true`` (the rate about the channel's axis, r or q, in φ of f and g; its
networks ``designs/rnf_<channel>_rates.npz`` from ``auv train --vehicle paper --channels yaw,pitch
--rates``), both in a plant whose gyro has :data:`auv_experiments.suite.GYRO`'s noise and bias (the
LQI and MPC ``rates`` runs' gyro; the shipped RNF reads no gyro, and the gyro has its own random
stream, so its runs are the suite's). Prints docs/results.md's table.

``python tools/rnf_rates_study.py [--seeds 1,2,3,4,5] [--jobs N] [--duration 600] [--cells yaw-sine,...]
[--out rows.json]``; ``--merge a.json,b.json`` prints the table of runs saved by ``--out`` (seeds flown
in parts) without flying any.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import math
import statistics
import sys

from auv_experiments.suite import EVAL_SEEDS, GYRO, REFERENCE_KINDS, run_many, scenario_for

VARIANTS = (("RNF (shipped)", {"kind": "rnf"}), ("RNF + gyro rate", {"kind": "rnf", "rates": True}))
CELLS = tuple((ch, ref) for ch in ("yaw", "pitch", "depth") for ref in REFERENCE_KINDS)
UNIT = {"yaw": ("°", math.degrees(1.0)), "pitch": ("°", math.degrees(1.0)), "depth": ("m", 1.0)}


def task(cell: tuple[str, str], spec: dict, seed: int, duration: float):
    """One run: the suite's cell with the gyro of :data:`GYRO` in the plant."""
    scn = scenario_for(*cell, dict(spec), seed, duration=duration)
    suffix = "-rates" if spec.get("rates") else ""
    return dataclasses.replace(scn, name=scn.name + suffix, disturbance={**scn.disturbance, **GYRO})


def _cell_text(rows: list[dict], scale: float) -> str:
    rmse = [float(r["rmse"]) for r in rows]
    stable = sum(bool(r["stable"]) for r in rows)
    if stable < len(rows):
        return f"{stable}/{len(rows)} stable"
    return f"{scale * statistics.fmean(rmse):.3f} ({scale * max(rmse):.3f})"


def table(saved: list[dict], duration: float) -> str:
    """The markdown table of saved runs (``{"channel", "reference", "variant", "seed", "metrics"}``)."""
    got: dict[tuple, list[dict]] = {}
    for r in sorted(saved, key=lambda r: r["seed"]):
        got.setdefault((r["channel"], r["reference"], r["variant"]), []).append(r["metrics"])
    names = [n for n, _ in VARIANTS]
    cells = [c for c in CELLS if all((*c, n) in got for n in names)]
    seeds = sorted({r["seed"] for r in saved})
    out = [f"seeds {','.join(map(str, seeds))}, {duration:g} s, gyro {GYRO}",
           "| channel | reference | " + " | ".join(f"{n}: RMSE mean (worst)" for n in names)
           + " | stable (shipped / rates) | rates / shipped (mean) | fallback % (shipped / rates) | unit |",
           "|---|---|" + "---|" * (len(names) + 4)]
    for ch, ref in cells:
        unit, k = UNIT[ch]
        rows = [got[(ch, ref, n)] for n in names]
        cols = [_cell_text(rs, k) for rs in rows]
        stab = " / ".join(f"{sum(bool(r['stable']) for r in rs)}/{len(rs)}" for rs in rows)
        means = [statistics.fmean(float(r["rmse"]) for r in rs) for rs in rows]
        ratio = f"{means[1] / means[0]:.2f}" if all(map(math.isfinite, means)) else "–"
        fb = " / ".join(f"{100 * statistics.fmean(r['fallback_steps'] / max(r['steps'], 1) for r in rs):.1f}"
                        for rs in rows)
        out.append(f"| {ch} | {ref} | " + " | ".join(cols) + f" | {stab} | {ratio} | {fb} | {unit} |")
    return "\n".join(out)


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--seeds", default=",".join(map(str, EVAL_SEEDS)))
    p.add_argument("--jobs", type=int, default=None)
    p.add_argument("--duration", type=float, default=600.0)
    p.add_argument("--cells", default=",".join(f"{c}-{r}" for c, r in CELLS),
                   help="comma list of CHANNEL-REFERENCE cells (default %(default)s)")
    p.add_argument("--out", help="also save every run's metrics to this JSON file")
    p.add_argument("--merge", help="comma list of --out files: print their table, fly nothing")
    args = p.parse_args(argv)
    if args.merge:
        saved = [r for f in args.merge.split(",") for r in json.loads(open(f).read())]
        print(table(saved, args.duration))
        return 0
    seeds = [int(s) for s in args.seeds.split(",")]
    cells = [tuple(c.split("-", 1)) for c in args.cells.split(",")]
    unknown = [c for c in cells if c not in CELLS]
    if unknown:
        p.error(f"--cells: unknown {unknown}; the cells are {', '.join(f'{c}-{r}' for c, r in CELLS)}")
    runs = [(cell, name, seed) for cell in cells for name, _ in VARIANTS for seed in seeds]
    spec = dict(VARIANTS)
    rows = run_many([task(cell, spec[name], seed, args.duration) for cell, name, seed in runs],
                    jobs=args.jobs, progress=False)
    saved = [{"channel": cell[0], "reference": cell[1], "variant": name, "seed": seed,
              "metrics": {k: row[k] for k in ("rmse", "stable", "fallback_steps", "steps")}}
             for (cell, name, seed), row in zip(runs, rows, strict=True)]
    if args.out:
        with open(args.out, "w") as f:
            json.dump(saved, f, indent=1)
    print(table(saved, args.duration))
    return 0


if __name__ == "__main__":
    sys.exit(main())
