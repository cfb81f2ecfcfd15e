"""Tune every baseline on the tuning seeds and tuning plants, never on the evaluation ones.

Procedure (``auv tune``), per channel and variant (``plain`` PID; ``ff`` PID with the same
0.3 s reference preview the RNF has, plus a tuned reference-rate feedforward; ``rnf``, the
RNF's own outer depth loop; ``lqi``, the LQI's cost weights):

1. one objective for all of them (:func:`objective`): the mean over
   :data:`~auv_experiments.suite.TUNING_SEEDS` × {sine, random} × :data:`TUNING_PLANTS`
   (the nominal ``paper`` set and two perturbed tuning plants per channel, unlike any
   plant of the robustness study) at the suite's disturbance, 300 s runs, of the RMSE of
   the true output; a run that is not stable scores 10 × the reference amplitude; a run
   whose fin rate (RMS) exceeds :data:`FIN_RATE_SOFT_MAX` has its RMSE scaled up by the
   excess fraction, so the tuner does not buy RMSE with fins chattering at the servo's
   rate limit. So every design is given the same chance to be robust;
2. Nelder–Mead over the logarithms of the parameters (Kp, Ki, Kd [and Kff]; the LQI's
   output, rate and integral weights), from the previous tuning's result where the
   gains file has one, else from a hand start that stabilises the loop, at most
   ``max_evals`` evaluations;
3. depth: the inner pitch PID is tuned first, then the outer depth PID around it;
   variant ``rnf`` tunes only the outer depth PID of the RNF's cascade, around the RNF's
   own pitch loop (an outer loop tuned for one inner loop is not tuned for another).

The result, with its provenance (seeds, plants, duration, objective values), goes to
``auv_rnf_controller/config/tuned_gains.yaml``.
"""

from __future__ import annotations

import datetime as dt
import math

import numpy as np
import yaml
from scipy.optimize import minimize

from auv_experiments.closed_loop import run
from auv_experiments.suite import REFERENCE_KINDS, REFERENCES, TUNING_SEEDS, run_many, scenario_for
from auv_rnf_controller.tuned_gains import TUNED_GAINS_FILE, load_tuned_gains

TUNING_DURATION = 300.0
FIN_RATE_SOFT_MAX = math.radians(20.0)
PREVIEW_STEPS = 6  # 0.3 s at 0.05 s: the RNF's y_r(k+d) horizon (d = 3 at 0.1 s)
TUNING_PLANTS = {
    "rudder": ({},),
    "yaw": ({}, {"N_r": 0.8, "N_v": 1.15}, {"Y_delta": 1.2}),
    "pitch": ({}, {"M_q": 0.8, "M_delta": 0.85}, {"M_q": 1.2, "M_delta": 1.15}),
    "depth": ({}, {"M_q": 0.8, "M_delta": 0.85}, {"M_q": 1.2, "M_delta": 1.15}),
}
"""The plants every design is scored on: nominal and two perturbed ones per channel (scale
factors of the true plant; designs see the nominal model, the LQI the true one). None is
a plant of the robustness study (one coefficient × 0.7 or × 1.3); the rudder channel is
the servo alone, which no hull coefficient changes."""
VARIANTS = ("plain", "ff", "rnf", "lqi")
LQI_START = {"rudder": {"q_output": 1000.0, "q_integral": 100.0}, "yaw": {"q_output": 100.0, "q_rate": 1.0,
             "q_integral": 10.0}, "pitch": {"q_output": 1000.0, "q_rate": 1.0, "q_integral": 100.0},
             "depth": {"q_output": 10.0, "q_rate": 1.0, "q_integral": 1.0}}
START = {
    "rudder": {"kp": 1.0, "ki": 5.0, "kd": 0.01},
    "yaw": {"kp": 3.0, "ki": 0.3, "kd": 3.0},
    "pitch": {"kp": 3.0, "ki": 1.0, "kd": 1.0},
    "depth_outer": {"kp": 0.1, "ki": 0.005, "kd": 0.2},
}


def _amplitude(channel: str) -> float:
    return float(REFERENCES[channel]["sine"]["amplitude"])


def _controller(gains_doc: dict, variant: str, channel: str = "") -> dict:
    """The scenario's controller mapping that runs ``gains_doc`` in ``variant``."""
    if variant == "rnf":
        return {"kind": "rnf", "outer": gains_doc["depth_outer"]}
    if variant == "lqi":
        return {"kind": "lqi", "weights": gains_doc[channel]}
    return {"kind": "pid-tuned-ff" if variant == "ff" else "pid-tuned", "gains": gains_doc}


def tuning_scenarios(channel: str, spec: dict, duration: float = TUNING_DURATION) -> list:
    """The runs of one evaluation of the objective: seeds × references × tuning plants."""
    return [scenario_for(channel, ref, spec, s, plant, duration=duration)
            for plant in TUNING_PLANTS[channel] for ref in REFERENCE_KINDS for s in TUNING_SEEDS]


def objective(channel: str, rows: list[dict]) -> float:
    """The one tuning objective over a design's runs (module docstring, step 1)."""
    bad = 10.0 * _amplitude(channel)
    return float(np.mean([_penalised(r) if r["stable"] else bad for r in rows]))


def _score(channel: str, gains_doc: dict, variant: str, jobs: int) -> float:
    scns = tuning_scenarios(channel, _controller(gains_doc, variant, channel))
    return objective(channel, run_many(scns, jobs=jobs, progress=False, runner=_metrics_of))


def _penalised(row: dict) -> float:
    excess = max(0.0, row["fin_rate_rms"] - FIN_RATE_SOFT_MAX) / FIN_RATE_SOFT_MAX
    return row["rmse"] * (1.0 + excess)


def _metrics_of(scn):
    return run(scn).metrics


def _names(key: str, variant: str) -> list[str]:
    """The parameters tuned, in the order of the search vector."""
    if variant == "lqi":
        return list(LQI_START[key])
    return ["kp", "ki", "kd"] + (["kff_rate"] if variant in ("ff", "rnf") else [])


def _start(key: str, variant: str) -> dict:
    """The previous tuning's result where the gains file has one (a warm start), else a hand start."""
    hand = LQI_START[key] if variant == "lqi" else START[key] | {"kff_rate": 0.3}
    try:
        previous = load_tuned_gains().get("gains", {}).get(variant, {}).get(key, {})
    except ValueError:
        previous = {}
    names = _names(key, variant)
    if not all(isinstance(previous.get(n), (int, float)) and previous[n] > 0 for n in names):
        return hand
    return {n: float(previous[n]) for n in names}


def _decode(x: np.ndarray, names: list[str], variant: str) -> dict:
    g = {n: float(math.exp(v)) for n, v in zip(names, x, strict=True)}
    if variant in ("ff", "rnf"):
        g["preview_steps"] = PREVIEW_STEPS
    return g


def tune_one(channel: str, key: str, variant: str, fixed: dict, max_evals: int, jobs: int,
             log=print) -> tuple[dict, float]:
    """Tune the settings under ``key`` (a channel or ``depth_outer``) with the others in ``fixed``."""
    names, start = _names(key, variant), _start(key, variant)
    x0 = np.array([math.log(start[n]) for n in names])

    def evaluate(x: np.ndarray) -> float:
        doc = dict(fixed)
        doc[key] = _decode(x, names, variant)
        val = _score(channel, doc, variant, jobs)
        log(f"  {key:11s} {variant:5s} {doc[key]} -> {val:.5g}")
        return val

    # Start with a simplex that spans a factor of two in each gain (scipy's default 5 % of
    # x0 is nothing in log space near log 1 = 0).
    simplex = np.vstack([x0] + [x0 + math.log(2.0) * np.eye(x0.size)[i] for i in range(x0.size)])
    res = minimize(evaluate, x0, method="Nelder-Mead",
                   options={"maxfev": max_evals, "xatol": 0.02, "fatol": 1e-5, "initial_simplex": simplex})
    return _decode(res.x, names, variant), float(res.fun)


def tune_all(max_evals: int = 60, jobs: int | None = None, channels=("rudder", "yaw", "pitch", "depth"),
             variants=("plain", "ff"), log=print) -> dict:
    """Tune every channel and variant; returns the tuned_gains document."""
    gains: dict = {v: {} for v in variants}
    scores: dict = {v: {} for v in variants}
    for variant in variants:
        if variant not in VARIANTS:
            raise ValueError(f"--variants: '{variant}' is not one of {', '.join(VARIANTS)}")
        for ch in channels:
            if variant == "lqi":
                gains[variant][ch], scores[variant][ch] = tune_one(ch, ch, variant, {}, max_evals, jobs, log)
            elif variant == "rnf":
                if ch == "depth":
                    gains[variant]["depth_outer"], scores[variant]["depth_outer"] = tune_one(
                        "depth", "depth_outer", variant, {}, max_evals, jobs, log)
            elif ch == "depth":
                if "pitch" not in gains[variant]:
                    gains[variant]["pitch"], scores[variant]["pitch"] = tune_one(
                        "pitch", "pitch", variant, {}, max_evals, jobs, log)
                fixed = {"pitch": gains[variant]["pitch"]}
                g, s = tune_one("depth", "depth_outer", variant, fixed, max_evals, jobs, log)
                gains[variant]["depth_outer"], scores[variant]["depth_outer"] = g, s
            elif ch not in gains[variant]:
                gains[variant][ch], scores[variant][ch] = tune_one(ch, ch, variant, {}, max_evals, jobs, log)
    return {
        "provenance": {
            "made_by": "auv tune", "date": dt.date.today().isoformat(), "seeds": list(TUNING_SEEDS),
            "references": list(REFERENCE_KINDS), "duration_s": TUNING_DURATION, "max_evals": max_evals,
            "plants": {ch: [dict(p) for p in TUNING_PLANTS[ch]] for ch in channels},
            "objective": "mean RMSE of the true output (rad or m) over seeds x references x tuning plants, "
                         "x (1 + fin-rate excess over 20 deg/s); not stable = 10 x amplitude",
            "objective_values": scores,
        },
        "gains": gains,
    }


def write_gains(doc: dict, path=TUNED_GAINS_FILE) -> None:
    """Write the gains; channels tuned before and not now are kept, with their provenance."""
    path.parent.mkdir(parents=True, exist_ok=True)
    if path.is_file():
        old = yaml.safe_load(path.read_text()) or {}
        for variant, gains in old.get("gains", {}).items():
            doc["gains"].setdefault(variant, {})
            for key, g in gains.items():
                doc["gains"][variant].setdefault(key, g)
        history = old.get("provenance", {})
        doc["provenance"]["earlier"] = [history] if "earlier" not in history else \
            history.pop("earlier") + [history]
    path.write_text("# Made by `auv tune` (auv_bringup/tuning.py); do not edit by hand.\n"
                    + yaml.safe_dump(doc, sort_keys=False))

