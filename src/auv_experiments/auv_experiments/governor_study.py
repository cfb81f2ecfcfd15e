"""The shipped survey against a vehicle whose rudder is weaker than its design model's, flown
with and without the adapting governor (``reference.<channel>.governor.adapt``).

Why: the governor's limits come from the design model's capacity; a rudder that gives less asks
the fins for more than they have in every turn (docs/interfaces.md, "Absolute references and the
governor"). Each run is the shipped ``vehicle-lawnmower-rnf`` survey with both channels flown by
one controller kind, the true plant's rudder coefficients (Y_δ, N_δ) scaled, the designs made on
the nominal set. Measured per turn of the heading mission: the largest heading error against
the shaped reference (true heading) after the first :data:`TURN_SETTLE_S` of the turn, up to the
next turn, and when the heading first comes within :data:`ARRIVED` of the setpoint (the cost of
a slower reference); per run, the governor's lowest scale and the estimate's last steady gain.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from auv_experiments.closed_loop import run
from auv_experiments.executor import Executor
from auv_experiments.scenario import load_scenario, scenario_from_dict, shipped_scenarios_dir
from auv_experiments.suite import run_many
from auv_graph.scenario import Scenario
from auv_rnf_controller.base import wrap_angle
from auv_rnf_controller.control_loop import Answer

SURVEY = "vehicle-lawnmower-rnf"
TURN_SETTLE_S = 20.0
"""[s] A turn's first seconds, left out of its error (the vehicle is still rolling into it)."""
ARRIVED = math.radians(2.0)
"""[rad] The heading has arrived once it is this close to the setpoint."""
RUDDER = ("Y_delta", "N_delta")
"""The rudder coefficients a weaker rudder scales."""
STATUS = ("governor_scale", "governor_rate", "estimate_gain", "estimate_used")


def survey(kind: str, rudder: float, adapt: bool, seed: int = 1, duration: float | None = None) -> Scenario:
    """The shipped survey flown by ``kind`` on both channels, its plant's rudder × ``rudder``,
    its governors adapting or not."""
    doc = load_scenario(shipped_scenarios_dir() / f"{SURVEY}.yaml").to_dict()
    doc["name"] = f"{SURVEY.removesuffix('-rnf')}-{kind}-rudder{rudder:g}{'-adapt' if adapt else ''}-s{seed}"
    doc["controller"] = {ch: {"kind": kind} for ch in doc["controller"]}
    doc["vehicle"]["overrides"] = {"scale": dict.fromkeys(RUDDER, rudder)}
    doc["seed"] = seed
    if duration is not None:
        doc["duration"] = duration
    if adapt:
        for spec in doc["reference"].values():
            spec["governor"] = {"adapt": True}
    return scenario_from_dict(doc, doc["name"])


def turn_starts(scn: Scenario) -> list[float]:
    """[s] Where the heading mission's setpoint changes (the legs' ends but the last)."""
    legs = scn.reference["yaw"]["legs"]
    ends = np.cumsum([d for d, _ in legs])
    return [float(t) for t, (_, a), (_, b) in zip(ends, legs, legs[1:], strict=False) if a != b]


def turn_errors(series: dict[str, np.ndarray], starts: list[float], end: float) -> list[float]:
    """[rad] Per turn: the largest |shaped reference − true heading| from TURN_SETTLE_S after its start
    to the next turn, or to where the run ended (NaN: it ended before)."""
    t = series["t"]
    e = np.abs(wrap_angle(series["yaw.ref"] - series["yaw.y_true"]))
    out = []
    for i, t0 in enumerate(starts):
        t1 = starts[i + 1] if i + 1 < len(starts) else end
        m = (t >= t0 + TURN_SETTLE_S) & (t < t1)
        out.append(float(e[m].max()) if m.any() else math.nan)
    return out


def arrival_times(series: dict[str, np.ndarray], starts: list[float]) -> list[float]:
    """[s] Per turn: from its start until the true heading is within ARRIVED of the commanded setpoint."""
    t = series["t"]
    e = np.abs(wrap_angle(series["yaw.ref_cmd"] - series["yaw.y_true"]))
    out = []
    for t0 in starts:
        hit = np.flatnonzero((t >= t0 + 1.0) & (e < ARRIVED))
        out.append(float(t[hit[0]] - t0) if hit.size else math.nan)
    return out


KINDS = ("rnf", "pid-tuned")
RUDDERS = (1.0, 0.8, 0.7)
SEEDS = (1, 2, 3)


@dataclass
class Flight:
    """One run: its scenario's settings, the per-turn figures [rad, s], the governor's record."""

    kind: str
    rudder: float
    adapt: bool
    seed: int
    ended: float
    diverged: bool
    errors: list[float]
    arrivals: list[float]
    min_scale: float
    last_gain: float
    depth_rmse: float
    events: list[str] = field(default_factory=list)


def fly(kind: str, rudder: float, adapt: bool, seed: int = 1, duration: float | None = None) -> Flight:
    """Fly one survey (:func:`survey`) offline and measure it."""
    return measure(survey(kind, rudder, adapt, seed, duration))


def measure(scn: Scenario) -> Flight:
    """Fly a survey scenario of :func:`survey` offline and measure it (a study's runner)."""
    status: dict[str, list[float]] = {k: [] for k in STATUS}
    events: list[str] = []

    def watch(k: int, answer: Answer, logged: list[str]) -> None:
        for key in STATUS:
            status[key].append(float(answer.status.get(f"yaw.{key}", math.nan)))
        events.extend(f"{k * scn.control_dt:.2f} s {e}" for e in logged)

    res = run(scn, watch=watch)
    starts = turn_starts(scn)
    yaw, depth = res.metrics["channels"]["yaw"], res.metrics["channels"]["depth"]
    scale = np.array(status["governor_scale"])
    gain = np.array(status["estimate_gain"])
    adapt = bool(scn.reference["yaw"].get("governor", {}).get("adapt"))
    return Flight(scn.controller["yaw"]["kind"], float(scn.vehicle_overrides["scale"][RUDDER[1]]), adapt, scn.seed,
                  float(res.series["t"][-1]), bool(yaw.get("diverged")),
                  turn_errors(res.series, starts, scn.duration), arrival_times(res.series, starts),
                  float(np.nanmin(scale)) if np.isfinite(scale).any() else 1.0,
                  float(gain[-1]) if gain.size else math.nan, float(depth["rmse"]), events)


def run_study(kinds: tuple[str, ...] = KINDS, rudders: tuple[float, ...] = RUDDERS, seeds: tuple[int, ...] = SEEDS,
              jobs: int | None = None, progress: bool = True, executor: Executor | None = None) -> list[Flight]:
    """Every kind × rudder × seed, with and without the adapting governor, on ``executor``."""
    scns = [survey(kind, rudder, adapt, seed) for seed in seeds for rudder in rudders for kind in kinds
            for adapt in (False, True)]
    return run_many(scns, jobs=jobs, progress=progress, runner=measure, executor=executor)


def table(flights: list[Flight]) -> str:
    """A markdown table of the flights: the per-turn errors [°] and arrival times [s]."""
    lines = ["| kind | rudder | seed | governor | ended [s] | max error after 20 s, per turn [°] | arrival per turn [s] "
             "| lowest scale | steady gain [1/s] | depth RMSE [m] |", "|---|---|---|---|---|---|---|---|---|---|"]
    for f in flights:
        errs = ", ".join("—" if math.isnan(e) else f"{math.degrees(e):.2f}" for e in f.errors)
        arr = ", ".join("—" if math.isnan(a) else f"{a:.0f}" for a in f.arrivals)
        end = f"{f.ended:.0f}" + (" (diverged)" if f.diverged else "")
        gain = "—" if math.isnan(f.last_gain) else f"{f.last_gain:.3f}"
        lines.append(f"| {f.kind} | ×{f.rudder:g} | {f.seed} | {'adapting' if f.adapt else 'design'} | {end} | {errs} "
                     f"| {arr} | {f.min_scale:.2f} | {gain} | {f.depth_rmse:.3f} |")
    return "\n".join(lines)


LOST = math.pi / 2
"""[rad] A turn whose error passed this lost the heading (the run diverged in it)."""


def summary(flights: list[Flight]) -> str:
    """Per kind and rudder, over the seeds: runs that finished, turns begun and lost (:data:`LOST`), and
    over the turns kept the largest and median error after 20 s [°] and the mean arrival [s]."""
    lines = ["| kind | rudder | governor | runs finished | turns lost / flown past 20 s | worst error, turns kept [°] "
             "| median error, turns kept [°] | mean arrival, turns kept [s] |", "|---|---|---|---|---|---|---|---|"]
    keys = dict.fromkeys((f.kind, f.rudder, f.adapt) for f in flights)
    for kind, rudder, adapt in keys:
        group = [f for f in flights if (f.kind, f.rudder, f.adapt) == (kind, rudder, adapt)]
        turns = [(e, a) for f in group for e, a in zip(f.errors, f.arrivals, strict=True) if not math.isnan(e)]
        kept = [(e, a) for e, a in turns if e < LOST]
        errs, arr = [e for e, _ in kept], [a for _, a in kept if not math.isnan(a)]
        done = sum(not f.diverged for f in group)
        worst = f"{math.degrees(max(errs)):.2f}" if errs else "—"
        median = f"{math.degrees(float(np.median(errs))):.2f}" if errs else "—"
        mean = f"{np.mean(arr):.0f}" if arr else "—"
        lines.append(f"| {kind} | ×{rudder:g} | {'adapting' if adapt else 'design'} | {done}/{len(group)} "
                     f"| {len(turns) - len(kept)} / {len(turns)} | {worst} | {median} | {mean} |")
    return "\n".join(lines)
