"""The deployable MPC on the adaptivity study's perturbed plants (issue 30): is it stable on every one?

The adaptivity study's plants (:func:`auv_experiments.study.adaptivity_scenarios`: each yaw, pitch
and depth coefficient of ``study.PERTURBATIONS`` × 0.7 and × 1.3, sine and random references), flown
by the ``mpc`` kind on its filter's estimate from the measured output and fin (its defaults), by the
same kind with the gyro (``rates: true``, the gyro of ``tools/estimator_study.py``'s ``GYRO``, which
its filter assumes) and by the ``oracle`` (the true state) as the bound. The MPC designs on the
nominal model: the plant error is what it has to live with. Prints the stable runs per kind and the
distance from the oracle per cell (``study.format_oracle``), and writes the rows to ``--out``.
``--fin-margin M`` flies both MPC variants with ``fin_margin: M`` on every channel in place of the kind's
default.

``python tools/mpc_adaptivity.py [--seeds 1,2,3] [--duration 600] [--jobs N] [--fin-margin M] [--out runs/mpc-adaptivity]``
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

from estimator_study import GYRO, GYRO_SUFFIX

from auv_experiments import study, suite
from auv_experiments.scenario import Scenario, scenario_from_dict

GYRO_KIND = "mpc+gyro"
"""The gyro variant's name in the rows and tables."""


def scenarios(seeds: list[int], duration: float, fin_margin: float | None = None) -> list[Scenario]:
    """The adaptivity plants for ``mpc`` and ``oracle`` (the study's own scenarios), then the gyro variant of
    each ``mpc`` one; ``fin_margin``: that key in both MPC variants' sections (None: the kind's default)."""
    extra = {} if fin_margin is None else {"fin_margin": fin_margin}
    return [with_section(scn, extra) for scn in study.adaptivity_scenarios(("mpc", "oracle"), seeds, duration)] + [
        with_gyro(scn, extra) for scn in study.adaptivity_scenarios(("mpc",), seeds, duration)]


def with_section(scn: Scenario, extra: dict) -> Scenario:
    """An ``mpc`` run with the keys ``extra`` added to its controller section (other kinds as they are)."""
    if not extra or scn.controller.get("kind") != "mpc":
        return scn
    doc = scn.to_dict()
    doc["controller"] = {**doc["controller"], **extra}
    return scenario_from_dict(doc, "suite")


def with_gyro(scn: Scenario, extra: dict | None = None) -> Scenario:
    """The same run by the ``mpc`` kind reading the gyro, which the plant then has (and its filter assumes);
    ``extra``: keys added to its section."""
    doc = scn.to_dict()
    doc["name"] = scn.name + GYRO_SUFFIX
    doc["controller"] = {"kind": "mpc", "rates": True, "estimator": dict(GYRO), **(extra or {})}
    doc["disturbance"] = {**doc["disturbance"], **GYRO}
    return scenario_from_dict(doc, "suite")


def label(rows: list[dict], scns: list[Scenario]) -> list[dict]:
    """The perturbation of each row, and the gyro variant's rows under :data:`GYRO_KIND`."""
    for row, scn in zip(study.tag(rows, scns), scns, strict=True):
        if scn.name.endswith(GYRO_SUFFIX):
            row["controller"] = GYRO_KIND
    return rows


def stable_counts(rows: list[dict]) -> dict[str, str]:
    """Stable runs of all, per controller."""
    out: dict[str, list[int]] = {}
    for r in rows:
        c = out.setdefault(r["controller"], [0, 0])
        c[0] += bool(r["stable"])
        c[1] += 1
    return {k: f"{s}/{n}" for k, (s, n) in out.items()}


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--seeds", default="1,2,3", help="evaluation seeds (default %(default)s, the study's)")
    p.add_argument("--duration", type=float, default=suite.DURATION)
    p.add_argument("--jobs", type=int, default=None, help="worker processes (default: every core)")
    p.add_argument("--fin-margin", type=float, default=None,
                   help="fin_margin of both MPC variants on every channel (default: the kind's)")
    p.add_argument("--out", type=Path, default=Path("runs/mpc-adaptivity"))
    args = p.parse_args(argv)
    try:
        seeds = [int(s) for s in args.seeds.split(",")]
    except ValueError:
        p.error(f"--seeds: comma-separated integers, got {args.seeds!r}")
    if not args.duration > 0:
        p.error(f"--duration: must be > 0 s, got {args.duration}")
    scns = scenarios(seeds, args.duration, args.fin_margin)
    margin = "" if args.fin_margin is None else f", fin_margin {args.fin_margin:g}"
    print(f"mpc_adaptivity: {len(scns)} runs of {args.duration:g} s (mpc, {GYRO_KIND}, oracle; seeds {seeds}{margin})",
          flush=True)
    t0 = time.perf_counter()
    rows = label(suite.run_many(scns, jobs=args.jobs, progress=True), scns)
    args.out.mkdir(parents=True, exist_ok=True)
    (args.out / "rows.json").write_text(json.dumps(rows, indent=1, default=float))
    print(f"mpc_adaptivity: {time.perf_counter() - t0:.0f} s; stable: {stable_counts(rows)}")
    print(study.format_oracle(study.oracle_rows(rows)))
    return 0


if __name__ == "__main__":
    sys.exit(main())
