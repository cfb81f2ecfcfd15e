"""Why the RNF misses the 0.75 × goal: one group of settings changed at a time (``auv factors``).

Each setting changes one factor of the shipped RNF (NN sample time, prediction horizon,
derivative filter, online window, iterations, step cap, guard, reference model, penalty
on u_NN changes, a prediction-bias estimate, network authority, pre-training) and is
scored on the tuning seeds only, 300 s runs, sine and random references, on the tuning
plants of the one tuning objective (:data:`auv_experiments.tuning.TUNING_PLANTS`: the
nominal plant and two perturbed ones per channel), so the RNF's settings are judged as
every baseline is tuned. A setting that changes what the network predicts or how it
is fitted (``retrain``) gets its own network, made as ``auv train`` makes the shipped
one (tuning seed 101 unless the setting says otherwise). The tuned PIDs, with and
without the preview, the LQI and the MPC oracle run on the same cells, so every setting has its
ratios to them.
"""

from __future__ import annotations

import dataclasses
import math
import time
from collections import defaultdict
from pathlib import Path

import numpy as np

from auv_experiments.closed_loop import run
from auv_experiments.executor import Executor, LocalPool
from auv_experiments.scenario import Scenario
from auv_experiments.study import tag
from auv_experiments.suite import REFERENCE_KINDS, TUNING_SEEDS, run_many, scenario_for
from auv_experiments.tables import table_unit
from auv_experiments.training import TRAIN_DURATION, TrainJob, train_many
from auv_experiments.tuning import TUNING_PLANTS, objective
from auv_rnf_controller import kinds
from auv_rnf_controller.rnf_factory import NAME as RNF

DURATION = 300.0
CHANNELS = ("yaw", "depth")
PLANTS = {ch: TUNING_PLANTS[ch] for ch in CHANNELS}
BASELINES = tuple(k for k in kinds.select(per_vehicle=True) if k != RNF)
"""The kinds designed for each vehicle the RNF's settings are compared with."""
SHIPPED = "shipped"


@dataclasses.dataclass(frozen=True)
class Setting:
    """One variant of the shipped RNF: ``overrides`` on its settings, maybe its own network."""

    factor: str
    label: str
    overrides: dict = dataclasses.field(default_factory=dict)
    retrain: bool = False
    train_loop: str = "own"
    train_seed: int = TUNING_SEEDS[0]
    channels: tuple[str, ...] = CHANNELS

    @property
    def slug(self) -> str:
        return "".join(c if c.isalnum() else "_" for c in f"{self.factor}-{self.label}")


_DEG = math.pi / 180.0
_GUARD_OFF = {"pred_err_max": 1e6, "g_max": 1e6, "sat_max": 1.0, "rate_sat_max": 1.0}
# The cascade's outer PID re-tuned around an inner pitch PD with K_P = 10 by the same
# procedure as the shipped one (`auv tune --variants rnf --channels depth` with
# CHANNEL_DEFAULTS pitch kp 10: nominal plant, tuning seeds, objective 0.0993 against
# 0.1021 around K_P = 15).
_OUTER_KP10 = {"kp": 0.4918072642940006, "ki": 0.09843082725168027, "kd": 0.013394412197820522,
               "kff_rate": 0.1408052320265537, "preview_steps": 6}
SETTINGS: tuple[Setting, ...] = (
    Setting("defaults", SHIPPED),
    Setting("NN sample time", "0.05 s, d 6", {"nn_period": 1, "d": 6}, retrain=True),
    Setting("NN sample time", "0.2 s, d 2", {"nn_period": 4, "d": 2}, retrain=True),
    Setting("horizon", "d 2 (0.2 s)", {"d": 2}, retrain=True),
    Setting("horizon", "d 5 (0.5 s)", {"d": 5}, retrain=True),
    Setting("derivative filter", "tau 0.05 s", {"d_filter_tau": 0.05}, retrain=True),
    Setting("derivative filter", "tau 0.2 s", {"d_filter_tau": 0.2}, retrain=True),
    Setting("window", "100", {"window": 100}),
    Setting("window", "1000", {"window": 1000}),
    Setting("iterations", "0 (online off)", {"online": False}),
    Setting("iterations", "3 per step", {"online_iters": 3}),
    Setting("step cap", "delta_max 0.02", {"online_delta_max": 0.02}),
    Setting("guard", "off", _GUARD_OFF),
    Setting("guard", "sat 20 %, pred 0.02", {"sat_max": 0.2, "pred_err_max": 0.02}),
    Setting("reference model", "rho 0.5", {"rho": 0.5}),
    Setting("reference model", "rho 0.9", {"rho": 0.9}),
    Setting("u_NN change penalty", "lambda 0.03", {"lam_du": 0.03}),
    Setting("u_NN change penalty", "lambda 0.3", {"lam_du": 0.3}),
    Setting("disturbance estimate", "bias tau 1 s", {"bias_tau": 1.0}),
    Setting("authority", "u_NN 2x, rate 2x", {"u_nn_max": 16 * _DEG, "du_nn_max": 2 * _DEG}),
    Setting("pre-training", "300 iterations", {"pretrain_iters": 300}, retrain=True),
    Setting("pre-training", "5000 iterations", {"pretrain_iters": 5000}, retrain=True),
    Setting("pre-training", "seed 102", retrain=True, train_seed=TUNING_SEEDS[1]),
    Setting("inner pitch PD", "K_P 10 (paper)", {"kp": 10.0}, retrain=True, channels=("depth",)),
    Setting("inner pitch PD", "K_P 10, outer re-tuned", {"kp": 10.0, "outer": _OUTER_KP10}, retrain=True,
            channels=("depth",)),
    Setting("pre-training", "inside the cascade", retrain=True, train_loop="cascade", channels=("depth",)),
)


def settings_for(channel: str, factors: list[str] | None = None) -> list[Setting]:
    """The settings studied on ``channel`` (the shipped one always, to compare with)."""
    return [s for s in SETTINGS if channel in s.channels
            and (factors is None or s.factor in factors or s.label == SHIPPED)]


def weights_path(setting: Setting, channel: str, out: Path) -> Path | None:
    """Where a setting's own network is kept under ``out`` (None: the setting flies the shipped one)."""
    return out / "weights" / f"{channel}-{setting.slug}.npz" if setting.retrain else None


def train_job(setting: Setting, channel: str) -> TrainJob:
    """The excitation that makes a setting's network, as ``auv train`` makes the shipped one."""
    spec = {"kind": RNF, **setting.overrides}
    return TrainJob(scenario_for(channel, "random", spec, setting.train_seed, duration=TRAIN_DURATION),
                    setting.train_loop)


def train_missing(pairs: list[tuple[str, Setting]], out: Path, log=print, executor: Executor | None = None) -> None:
    """Make the networks of the (channel, setting) pairs that need their own and have none under ``out`` yet,
    all at once on the executor."""
    todo = [(ch, s) for ch, s in pairs if (p := weights_path(s, ch, out)) is not None and not p.is_file()]
    train_many([train_job(s, ch) for ch, s in todo], [weights_path(s, ch, out) for ch, s in todo], log, executor)


def scenarios(channel: str, controller: dict, seeds=TUNING_SEEDS, duration: float = DURATION,
              plants: list[dict] | None = None) -> list[Scenario]:
    """The cells of one controller: ``plants`` (default the channel's :data:`PLANTS`) × references × seeds."""
    return [scenario_for(channel, ref, controller, s, plant, duration)
            for plant in (PLANTS[channel] if plants is None else plants) for ref in REFERENCE_KINDS for s in seeds]


def plant_labels(summary: dict) -> list[str]:
    """The plants of a summary line, in their order."""
    return [k.removeprefix("rmse ") for k in summary if k.startswith("rmse ")]


def measure(scn: Scenario) -> dict:
    """One run's metrics, its plant label and the CPU it took."""
    t0 = time.process_time()
    row = run(scn).metrics
    row["cpu_s"] = time.process_time() - t0
    return tag([row], [scn])[0]


def _cells(rows: list[dict]) -> dict[tuple[str, str], list[dict]]:
    cells: dict[tuple[str, str], list[dict]] = defaultdict(list)
    for r in rows:
        cells[(r["perturbation"], r["reference"])].append(r)
    return cells


def _mean_rmse(rows: list[dict]) -> float:
    """Mean RMSE of a cell's runs: inf if any diverged, NaN if the cell has none."""
    if not rows:
        return math.nan
    return float(np.mean([r["rmse"] for r in rows])) if all(r["stable"] for r in rows) else math.inf


def summarise(channel: str, rows: list[dict], baselines: list[dict]) -> dict:
    """A setting's line: the tuning objective, RMSE per plant, worst-cell ratio to each
    baseline, fallback, fin rate, CPU."""
    cells, base = _cells(rows), defaultdict(list)
    for r in baselines:
        base[(r["controller"], r["perturbation"], r["reference"])].append(r)
    out: dict = {"stable": sum(r["stable"] for r in rows), "runs": len(rows),
                 "objective": objective(channel, rows) if rows else math.nan}
    for plant in dict.fromkeys(r["perturbation"] for r in rows):
        out[f"rmse {plant}"] = _mean_rmse([r for r in rows if r["perturbation"] == plant])
    for kind in BASELINES:
        ratios = [_mean_rmse(rs) / b for (p, ref), rs in cells.items()
                  if math.isfinite(b := _mean_rmse(base[(kind, p, ref)]))]
        out[f"worst / {kind}"] = max(ratios) if ratios else math.nan
        out[f"cells / {kind}"] = len(ratios)
    out["fallback %"] = 100 * float(np.mean([r["fallback_steps"] / max(r["steps"], 1) for r in rows]))
    out["fin rate deg/s"] = math.degrees(float(np.mean([r["fin_rate_rms"] for r in rows])))
    out["cpu s/run"] = float(np.median([r["cpu_s"] for r in rows]))
    return out


def unit(channel: str) -> tuple[str, float]:
    """(symbol, scale from SI) for the study's tables."""
    scale, name = table_unit(channel)
    return name, scale


def _fmt(v: float, scale: float = 1.0, digits: int = 3) -> str:
    return "diverged" if math.isinf(v) else ("–" if math.isnan(v) else f"{v * scale:.{digits}f}")


def format_table(channel: str, lines: list[tuple[Setting, dict]]) -> str:
    """A markdown table of one channel's settings."""
    name, scale = unit(channel)
    plants = plant_labels(lines[0][1]) if lines else []
    head = (["factor", "setting", "stable", f"objective [{name}]"] + [f"RMSE {p} [{name}]" for p in plants]
            + [f"worst / {k}" for k in BASELINES] + ["fallback %", "fin °/s", "CPU s/run"])
    out = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for s, m in lines:
        cols = [s.factor, s.label, f"{m['stable']}/{m['runs']}", _fmt(m["objective"], scale)]
        cols += [_fmt(m[f"rmse {p}"], scale) for p in plants]
        cols += [_fmt(m[f"worst / {k}"], digits=2) for k in BASELINES]
        cols += [f"{m['fallback %']:.1f}", f"{m['fin rate deg/s']:.1f}", f"{m['cpu s/run']:.2f}"]
        out.append("| " + " | ".join(cols) + " |")
    return "\n".join(out)


def format_baselines(channel: str, rows: list[dict]) -> str:
    """The baselines' RMSE per plant on the same cells, for scale."""
    name, scale = unit(channel)
    plants = list(dict.fromkeys(r["perturbation"] for r in rows))
    out = [f"| baseline | stable | objective [{name}] | " + " | ".join(f"RMSE {p} [{name}]" for p in plants)
           + " |", "|" + "---|" * (3 + len(plants))]
    for kind in BASELINES:
        rs = [r for r in rows if r["controller"] == kind]
        by = [_mean_rmse([r for r in rs if r["perturbation"] == p]) for p in plants]
        score = objective(channel, rs) if rs else math.nan
        out.append(f"| {kind} | {sum(r['stable'] for r in rs)}/{len(rs)} | {_fmt(score, scale)} | "
                   + " | ".join(_fmt(v, scale) for v in by) + " |")
    return "\n".join(out)


SOURCES = ("all", "no reference", "noise only", "reference only", "fin rate x2")
"""Where the error comes from: the suite's cell (``all``); the reference held at zero, so
only the disturbances and the sensor noise act; the sensor noise alone; the reference
alone, with no disturbance and no noise; and the whole cell with the fins' rate limit
doubled (true plant and design model), to see whether the actuator is what binds."""
RNF_PD = f"{RNF}-pd"
"""The RNF's PD part alone (``mode: pd``), a row of the error-source table."""
SOURCE_KINDS = tuple(k for k in kinds.select(per_vehicle=True) if kinds.installed()[k].role != "bound") + (RNF_PD,)


def source_scenario(scn: Scenario, source: str) -> Scenario:
    """``scn`` with only the error source ``source`` left acting."""
    if source not in SOURCES:
        raise ValueError(f"error source '{source}' is not one of {', '.join(SOURCES)}")
    dist = scn.disturbance
    if source in ("no reference", "noise only"):
        scn = dataclasses.replace(scn, reference=scn.reference | {"amplitude": 0.0})
    if source == "noise only":
        dist = {k: v for k, v in dist.items() if k.startswith("noise_")}
    elif source == "reference only":
        dist = {}
    elif source == "fin rate x2":
        fins = {"max_rate": 2.0 * scn.vehicle_params().fins.max_rate}
        scn = dataclasses.replace(scn, vehicle_overrides=scn.vehicle_overrides | {"fins": fins},
                                  design_overrides=(scn.design_overrides or {}) | {"fins": fins})
    return dataclasses.replace(scn, disturbance=dist, name=f"{scn.name}-{source.replace(' ', '-')}")


def source_scenarios(channel: str, kind: str, seeds=TUNING_SEEDS, duration: float = DURATION,
                     plant: dict | None = None) -> list[tuple[str, Scenario]]:
    """(source, scenario) of the cells of ``kind`` (:data:`RNF_PD`: the RNF's PD part alone) on
    ``plant`` (default nominal); with the reference at zero, sine and random are the same
    run, so only one is made."""
    spec = {"kind": RNF, "mode": "pd"} if kind == RNF_PD else {"kind": kind}
    out = []
    for source in SOURCES:
        refs = REFERENCE_KINDS[:1] if source in ("no reference", "noise only") else REFERENCE_KINDS
        out += [(source, source_scenario(scenario_for(channel, ref, spec, s, plant, duration), source))
                for ref in refs for s in seeds]
    return out


def format_sources(channel: str, rows: list[dict]) -> str:
    """RMSE per controller (rows) and error source (columns), a table per plant."""
    name, scale = unit(channel)
    out = []
    for plant in dict.fromkeys(r["perturbation"] for r in rows):
        mine = [r for r in rows if r["perturbation"] == plant]
        out += [f"| {plant}: controller | " + " | ".join(f"{src} [{name}]" for src in SOURCES) + " |",
                "|" + "---|" * (1 + len(SOURCES))]
        for kind in SOURCE_KINDS:
            cols = [_fmt(_mean_rmse([r for r in mine if r["kind"] == kind and r["source"] == src]), scale)
                    for src in SOURCES]
            out.append(f"| {kind} | " + " | ".join(cols) + " |")
        out.append("")
    return "\n".join(out).rstrip()


def run_sources(channels=CHANNELS, seeds=TUNING_SEEDS, duration: float = DURATION, jobs: int | None = None,
                progress: bool = True, plants: list[dict] | None = None,
                executor: Executor | None = None) -> dict[str, list[dict]]:
    """Every controller of :data:`SOURCE_KINDS` under every error source, on each of ``plants``
    (default the nominal one); rows tagged ``kind``, ``source`` and ``perturbation``."""
    scns, tags = [], []
    for ch in channels:
        for kind in SOURCE_KINDS:
            for plant in plants or [{}]:
                for src, scn in source_scenarios(ch, kind, seeds, duration, plant):
                    scns.append(scn)
                    tags.append((ch, kind, src))
    rows = run_many(scns, jobs=jobs, progress=progress, runner=measure, executor=executor)
    out: dict[str, list[dict]] = {ch: [] for ch in channels}
    for r, (ch, kind, src) in zip(rows, tags, strict=True):
        out[ch].append(r | {"kind": kind, "source": src})
    return out


CHOICE_MARGIN = 0.03
"""A setting replaces the shipped one only if it lowers the tuning objective by more than
this fraction: the tuning seeds are few, and a change smaller than that is within what
another seed would move."""


def choice(lines: list[tuple[Setting, dict]]) -> tuple[Setting, float]:
    """The setting the one tuning objective picks, and its objective over the shipped one's.

    The shipped setting stands unless another beats its objective by more than
    :data:`CHOICE_MARGIN`; among those that do, the lowest objective wins.
    """
    shipped = next(m["objective"] for s, m in lines if s.label == SHIPPED)
    best, score = min(lines, key=lambda line: line[1]["objective"])
    if score["objective"] < (1.0 - CHOICE_MARGIN) * shipped:
        return best, score["objective"] / shipped
    return next(s for s, _ in lines if s.label == SHIPPED), 1.0


GOAL = 0.75
"""The issue's goal: RNF RMSE at most this times the tuned PID's."""


def goal_marks(baselines: list[dict]) -> dict[str, float]:
    """GOAL × each tuned PID's mean nominal RMSE (where it is stable), for the figure."""
    out = {}
    for kind in BASELINES[:2]:
        v = _mean_rmse([r for r in baselines if r["controller"] == kind and r["perturbation"] == "nominal"])
        if math.isfinite(v):
            out[f"{GOAL:g} x {kind} (nominal)"] = GOAL * v
    return out


def run_study(out: Path, channels=CHANNELS, factors: list[str] | None = None, seeds=TUNING_SEEDS,
              duration: float = DURATION, jobs: int | None = None, progress: bool = True, log=print,
              plants: list[dict] | None = None, executor: Executor | None = None) -> dict:
    """Train what the settings need, run every cell (on ``plants``, default each channel's
    :data:`PLANTS`), and return {channel: {baselines, settings}}."""
    scns: list[Scenario] = []
    tags: list[tuple[str, Setting | None]] = []
    executor = executor or LocalPool(jobs)
    train_missing([(ch, s) for ch in channels for s in settings_for(ch, factors)], out, log, executor)
    for ch in channels:
        for kind in BASELINES:
            batch = scenarios(ch, {"kind": kind}, seeds, duration, plants)
            scns += batch
            tags += [(ch, None)] * len(batch)
        for s in settings_for(ch, factors):
            w = weights_path(s, ch, out)
            spec = {"kind": RNF, **s.overrides} | ({"weights": str(w)} if w else {})
            batch = scenarios(ch, spec, seeds, duration, plants)
            scns += batch
            tags += [(ch, s)] * len(batch)
    rows = run_many(scns, jobs=jobs, progress=progress, runner=measure, executor=executor)
    result: dict = {}
    for ch in channels:
        base = [r for r, (c, s) in zip(rows, tags, strict=True) if c == ch and s is None]
        lines = []
        for s in settings_for(ch, factors):
            mine = [r for r, (c, t) in zip(rows, tags, strict=True) if c == ch and t == s]
            lines.append((s, summarise(ch, mine, base)))
        result[ch] = {"baselines": base, "settings": lines}
    return result
