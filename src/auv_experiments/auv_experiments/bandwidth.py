"""Each controller's error across reference bandwidth (issue 16, docs/results.md).

Sine references of falling period on yaw and depth, every designed kind, on the ``paper``
and ``remus100`` sets at their suite disturbances. The amplitudes are small enough that
the fastest reference stays inside what the vehicle can do on half its fins at the
shortest period (:data:`PERIODS`): heading 5°, depth 1 m. The result is the RMSE of the
true output relative to the reference amplitude, per kind and period.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

from auv_experiments.closed_loop import run
from auv_experiments.executor import Executor
from auv_experiments.suite import run_many, scenario_for
from auv_rnf_controller import kinds

PERIODS = {"yaw": (120.0, 60.0, 30.0, 20.0, 15.0, 10.0), "depth": (240.0, 120.0, 60.0, 40.0, 30.0, 20.0)}
AMPLITUDE = {"yaw": math.radians(5.0), "depth": 1.0}
KINDS = kinds.select(per_vehicle=True)
"""The kinds designed for each vehicle."""
VEHICLES = ("paper", "remus100")
SEEDS = (1, 2)
DURATION = 300.0


@dataclass(frozen=True)
class Cell:
    vehicle: str
    channel: str
    kind: str
    period: float
    seed: int
    duration: float = DURATION

    @property
    def controller(self) -> dict:
        return {"kind": self.kind}

    def scenario(self):
        scn = scenario_for(self.channel, "sine", {"kind": self.kind}, self.seed, duration=self.duration,
                           vehicle=self.vehicle)
        ref = {"kind": "sine", "amplitude": AMPLITUDE[self.channel], "period": self.period}
        return replace(scn, reference=ref, name=f"{scn.name}-T{self.period:g}")


def _run(cell: Cell) -> dict:
    m = run(cell.scenario()).metrics
    return {"vehicle": cell.vehicle, "channel": cell.channel, "kind": cell.kind, "period": cell.period,
            "seed": cell.seed, "stable": bool(m["stable"]), "rmse": m["rmse"],
            "relative": m["rmse"] / AMPLITUDE[cell.channel], "fin_rate_rms": m["fin_rate_rms"]}


def cells(vehicles=VEHICLES, kinds=KINDS, seeds=SEEDS, duration: float = DURATION) -> list[Cell]:
    return [Cell(v, ch, k, per, s, duration) for v in vehicles for ch in PERIODS for k in kinds
            for per in PERIODS[ch] for s in seeds]


def run_study(vehicles=VEHICLES, kinds=KINDS, seeds=SEEDS, duration: float = DURATION, jobs: int | None = None,
              progress: bool = True, executor: Executor | None = None) -> list[dict]:
    return run_many(cells(vehicles, kinds, seeds, duration), jobs=jobs, progress=progress, runner=_run,
                    executor=executor)


def markdown(rows: list[dict]) -> str:
    """Mean RMSE / amplitude per vehicle, channel, kind and period (diverged if any seed was lost)."""
    lines = []
    for v in dict.fromkeys(r["vehicle"] for r in rows):
        for ch in dict.fromkeys(r["channel"] for r in rows if r["vehicle"] == v):
            periods = PERIODS[ch]
            head = f"| {v} {ch} | " + " | ".join(f"T = {p:g} s" for p in periods) + " |"
            lines += ["", head, "|" + "---|" * (len(periods) + 1)]
            for k in dict.fromkeys(r["kind"] for r in rows):
                cells_ = []
                for per in periods:
                    rs = [r for r in rows if (r["vehicle"], r["channel"], r["kind"], r["period"]) == (v, ch, k, per)]
                    ok = rs and all(r["stable"] for r in rs)
                    cells_.append(f"{sum(r['relative'] for r in rs) / len(rs):.3f}" if ok else "diverged")
                lines.append(f"| {k} | " + " | ".join(cells_) + " |")
    return "\n".join(lines).strip()
