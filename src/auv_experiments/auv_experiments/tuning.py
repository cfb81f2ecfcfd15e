"""Tune every baseline on the tuning seeds and tuning plants, never on the evaluation ones.

Procedure (``auv tune --vehicle V``), per channel and variant (``plain`` PID; ``ff`` PID
with the same 0.3 s reference preview the RNF has, plus a tuned reference-rate feedforward;
``rnf``, the RNF's own outer depth loop; ``lqi``, the LQI's cost weights; ``rnf-pd``, the
RNF's PD part, designed from the model by loop shaping alone, :mod:`loop_shaping`):

1. one objective for all of them (:func:`objective`): the mean over
   :data:`~auv_experiments.suite.TUNING_SEEDS` × {sine, random} × :data:`TUNING_PLANTS`
   (the nominal ``paper`` set and two perturbed tuning plants per channel, unlike any
   plant of the robustness study) at the suite's disturbance with its moments ×
   :data:`MOMENT_MARGIN`, 300 s runs, of the RMSE of
   the true output; a run that is not stable scores 10 × the reference amplitude; a run
   whose fin rate (RMS) exceeds :data:`FIN_RATE_SOFT_MAX` has its RMSE scaled up by the
   excess fraction, so the tuner does not buy RMSE with fins chattering at the servo's
   rate limit. So every design is given the same chance to be robust;
2. Nelder–Mead over the logarithms of the parameters (Kp, Ki, Kd [and Kff]; the LQI's
   output, rate and integral weights), from the previous tuning's result where the
   vehicle's gains file has one, else from the model's loop-shaping design
   (:func:`auv_experiments.loop_shaping.design_loop`; the LQI from a hand start), at most
   ``max_evals`` evaluations;
3. depth: the inner pitch PID is tuned first, then the outer depth PID around it;
   variant ``rnf`` tunes only the outer depth PID of the RNF's cascade, around the RNF's
   own pitch loop (an outer loop tuned for one inner loop is not tuned for another).

The tuning plants are the vehicle's own set scaled, and the disturbance is the suite's
scaled to what the vehicle carries (:func:`auv_experiments.suite.disturbance_for`), its
moments × :data:`MOMENT_MARGIN`. The result,
with its provenance (vehicle, command, commit, seeds, plants, duration, objective values),
goes to the vehicle's ``designs/tuned_gains.yaml`` (:mod:`auv_rnf_controller.designs`).
"""

from __future__ import annotations

import datetime as dt
import math

import numpy as np
import yaml
from scipy.optimize import minimize

from auv_experiments import loop_shaping
from auv_experiments.closed_loop import run
from auv_experiments.executor import Executor
from auv_experiments.suite import (
    DISTURBANCE,
    MOMENT_AXES,
    PAPER,
    REFERENCE_KINDS,
    REFERENCES,
    TUNING_SEEDS,
    disturbance_for,
    run_many,
    scenario_for,
    source,
)
from auv_rnf_controller.designs import design, gains_file, load_tuned_gains
from auv_vehicles.params import VehicleParams, load_params

TUNING_DURATION = 300.0
FIN_RATE_SOFT_MAX = math.radians(20.0)
MS_TUNE_MAX = 2.0
"""Peak sensitivity of the linear loop a tuned PID may reach before its objective is penalised
(gain margin ≥ 2, phase margin ≥ 29°); the loop-shaping designs start at 1.6."""
MS_PENALTY = 10.0
"""Objective factor per unit of peak sensitivity above :data:`MS_TUNE_MAX`."""
MS_LOOPS = ("rudder", "yaw", "pitch")
"""Loops whose model the tuner bounds (the cascade's outer loop is scored by simulation alone)."""
MOMENT_MARGIN = 1.15
"""Factor on the suite's disturbance moments in every tuning run. Three tuning seeds are few:
at the suite's own moments the optimiser took remus100's designs to the edge of what those
seeds survive, and the yaw LQI lost evaluation seed 1 (its sea starts with a 2.2σ moment
step, the tuning seeds' at most 1.0σ); the depth LQI tuned so lost 2 of 5 sine seeds.
Tuned at 1.15 × the moments, both held every evaluation seed (docs/tuning.md). The
``paper`` set's shipped designs were tuned before the margin (factor 1)."""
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
VARIANTS = ("plain", "ff", "rnf", "lqi", "rnf-pd", "cascade-ff")
MODEL_VARIANTS = ("rnf-pd", "cascade-ff")
"""Variants designed from the model alone (no simulation): the RNF's PD (loop shaping) and the
depth cascades' feedforward rate limit (:func:`auv_experiments.loop_shaping.feedforward_rate`)."""
CONTROL_DT = 0.05
NOISE = {"rudder": "noise_fins", "yaw": "noise_yaw", "pitch": "noise_pitch", "depth": "noise_depth"}
"""The suite's sensor noise each loop's design bounds the fin rate for."""
LQI_START = {"rudder": {"q_output": 1000.0, "q_integral": 100.0}, "yaw": {"q_output": 100.0, "q_rate": 1.0,
             "q_integral": 10.0}, "pitch": {"q_output": 1000.0, "q_rate": 1.0, "q_integral": 100.0},
             "depth": {"q_output": 10.0, "q_rate": 1.0, "q_integral": 1.0}}


def _amplitude(channel: str) -> float:
    return float(REFERENCES[channel]["sine"]["amplitude"])


def _controller(gains_doc: dict, variant: str, channel: str = "") -> dict:
    """The scenario's controller mapping that runs ``gains_doc`` in ``variant``."""
    if variant == "rnf":
        return {"kind": "rnf", "outer": gains_doc["depth_outer"]}
    if variant == "lqi":
        return {"kind": "lqi", "weights": gains_doc[channel]}
    return {"kind": "pid-tuned-ff" if variant == "ff" else "pid-tuned", "gains": gains_doc}


def tuning_scenarios(channel: str, spec: dict, duration: float = TUNING_DURATION, vehicle: str = PAPER) -> list:
    """The runs of one evaluation of the objective: seeds × references × tuning plants."""
    dist = tuning_disturbance(vehicle)
    return [scenario_for(channel, ref, spec, s, plant, duration=duration, vehicle=vehicle, disturbance=dist)
            for plant in TUNING_PLANTS[channel] for ref in REFERENCE_KINDS for s in TUNING_SEEDS]


def tuning_disturbance(vehicle: str = PAPER) -> dict:
    """The suite's disturbance on ``vehicle`` with its moments × :data:`MOMENT_MARGIN`."""
    return {k: v * MOMENT_MARGIN if k in MOMENT_AXES else v for k, v in disturbance_for(vehicle).items()}


def objective(channel: str, rows: list[dict]) -> float:
    """The one tuning objective over a design's runs (module docstring, step 1)."""
    bad = 10.0 * _amplitude(channel)
    return float(np.mean([_penalised(r) if r["stable"] else bad for r in rows]))


def _score(channel: str, gains_doc: dict, variant: str, jobs: int, vehicle: str, key: str = "",
           executor: Executor | None = None) -> float:
    return _scores(channel, [gains_doc], variant, jobs, vehicle, key, executor)[0]


def _scores(channel: str, docs: list[dict], variant: str, jobs: int | None, vehicle: str, key: str = "",
            executor: Executor | None = None) -> list[float]:
    """The objective of each gains document; all their runs go to the executor as one batch."""
    batches = [tuning_scenarios(channel, _controller(doc, variant, channel), vehicle=vehicle) for doc in docs]
    rows = run_many([s for b in batches for s in b], jobs=jobs, progress=False, runner=_metrics_of,
                    executor=executor)
    values, at = [], 0
    for doc, batch in zip(docs, batches, strict=True):
        value = objective(channel, rows[at:at + len(batch)])
        at += len(batch)
        if key in MS_LOOPS and variant in ("plain", "ff"):
            value *= sensitivity_penalty(loop_shaping.peak_sensitivity(load_params(vehicle), key, CONTROL_DT,
                                                                       doc[key]))
        values.append(value)
    return values


def sensitivity_penalty(ms: float) -> float:
    """Factor on the objective of a PID whose linear loop's peak sensitivity passes :data:`MS_TUNE_MAX`.

    The tuning seeds and plants are few: a PID tuned on them alone went to the edge of the
    loop's robustness (remus100's yaw at M_s 2.3 and pitch at 3.6) and diverged on 1–2 of
    5 evaluation seeds. Unstable closed loops (M_s = inf) are left to the simulation's score."""
    if not math.isfinite(ms):
        return 1.0 + MS_PENALTY
    return 1.0 + MS_PENALTY * max(0.0, ms - MS_TUNE_MAX)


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


def _start(key: str, variant: str, p: VehicleParams, fixed: dict) -> dict:
    """The previous tuning's result where the vehicle's gains file has one (a warm start), else the
    model's loop-shaping design (the LQI: a hand start)."""
    previous = load_tuned_gains(p).get("gains", {}).get(variant, {}).get(key, {})
    names = _names(key, variant)
    if all(isinstance(previous.get(n), (int, float)) and previous[n] > 0 for n in names):
        return {n: float(previous[n]) for n in names} | _extras(previous, names)
    if variant == "lqi":
        return dict(LQI_START[key])
    start = model_design(p, key, variant, fixed).gains()
    # Nelder–Mead works on logarithms: a zero gain starts at a small one instead.
    return {n: max(float(start.get(n, 0.3)), 1e-3) for n in names} | _extras(start, names)


LQI_SOFTEN = 10.0 ** 0.5
"""Factor the output and integral weights of the LQI's hand start are divided by, per try."""


def _stabilising_lqi_start(channel: str, start: dict, jobs: int | None, log, vehicle: str,
                           executor: Executor | None = None) -> dict:
    """The hand start, softened (output and integral weights / √10 per try, at most 4) until every
    tuning run is stable: a search that starts among diverged runs sees a flat objective."""
    w = dict(start)
    for _ in range(4):
        rows = run_many(tuning_scenarios(channel, {"kind": "lqi", "weights": w}, vehicle=vehicle), jobs=jobs,
                        progress=False, runner=_metrics_of, executor=executor)
        lost = sum(not r["stable"] for r in rows)
        if lost == 0:
            return w
        log(f"  lqi start {w}: {lost} of {len(rows)} tuning runs diverge; softening")
        w = {k: v / LQI_SOFTEN if k in ("q_output", "q_integral") else v for k, v in w.items()}
    return w


def _extras(doc: dict, names: list[str]) -> dict:
    """Settings a design fixes and the tuner keeps (the derivative filter of a loop-shaped start)."""
    return {k: doc[k] for k in ("derivative_filter",) if k in doc and k not in names}


def _sigma(key: str) -> float:
    return float(DISTURBANCE[NOISE["depth" if key == "depth_outer" else key]])


def model_design(p: VehicleParams, key: str, variant: str, fixed: dict) -> loop_shaping.Design:
    """The loop-shaping design of a loop (``depth_outer``: around the pitch loop in ``fixed``, or
    around the vehicle's RNF pitch PD for variant ``rnf``)."""
    if key != "depth_outer":
        return loop_shaping.design_loop(p, key, CONTROL_DT, _sigma(key), integral=variant != "rnf-pd")
    inner = design(p, "rnf", "pitch", "RNF design (its PD) for pitch") if variant == "rnf" else fixed["pitch"]
    return loop_shaping.design_depth_outer(p, CONTROL_DT, loop_shaping.as_design(inner), _sigma(key))


def _decode(x: np.ndarray, names: list[str], variant: str, extras: dict | None = None) -> dict:
    g = {n: float(math.exp(v)) for n, v in zip(names, x, strict=True)} | dict(extras or {})
    if variant in ("ff", "rnf"):
        g["preview_steps"] = PREVIEW_STEPS
    return g


def tune_one(channel: str, key: str, variant: str, fixed: dict, max_evals: int, jobs: int | None,
             log=print, vehicle: str = PAPER, executor: Executor | None = None,
             batch: bool = False) -> tuple[dict, float]:
    """Tune the settings under ``key`` (a channel or ``depth_outer``) with the others in ``fixed``.

    ``batch``: :func:`nelder_mead_batched` (scipy's path, each step's candidates run as one batch)."""
    p = load_params(vehicle)
    names, start = _names(key, variant), _start(key, variant, p, fixed)
    if variant == "lqi" and not load_tuned_gains(p).get("gains", {}).get("lqi", {}).get(key):
        start = _stabilising_lqi_start(channel, start, jobs, log, vehicle, executor)
    extras = _extras(start, names)
    x0 = np.array([math.log(start[n]) for n in names])

    def evaluate_all(xs: list[np.ndarray]) -> list[float]:
        docs = [dict(fixed) | {key: _decode(x, names, variant, extras)} for x in xs]
        values = _scores(channel, docs, variant, jobs, vehicle, key, executor)
        for doc, val in zip(docs, values, strict=True):
            log(f"  {key:11s} {variant:5s} {doc[key]} -> {val:.5g}")
        return values

    # Start with a simplex that spans a factor of two in each gain (scipy's default 5 % of
    # x0 is nothing in log space near log 1 = 0).
    simplex = np.vstack([x0] + [x0 + math.log(2.0) * np.eye(x0.size)[i] for i in range(x0.size)])
    if batch:
        x, fun, _ = nelder_mead_batched(evaluate_all, simplex, max_evals, xatol=0.02, fatol=1e-5)
    else:
        res = minimize(lambda x: evaluate_all([x])[0], x0, method="Nelder-Mead",
                       options={"maxfev": max_evals, "xatol": 0.02, "fatol": 1e-5, "initial_simplex": simplex})
        x, fun = res.x, res.fun
    return _decode(x, names, variant, extras), float(fun)


class _BudgetError(Exception):
    """The evaluation budget ran out in the middle of a step (scipy's _MaxFuncCallError)."""


def nelder_mead_batched(evaluate_all, simplex: np.ndarray, maxfev: int, xatol: float = 1e-4,
                        fatol: float = 1e-4) -> tuple[np.ndarray, float, int]:
    """scipy's Nelder–Mead (``minimize(method="Nelder-Mead")`` with ``initial_simplex``, no bounds,
    not adaptive) on the same path, point for point, with each step's candidates evaluated as
    one batch: the initial simplex; the reflection, expansion and both contractions of a step
    (before knowing which of them scipy will need); a shrink's points. ``evaluate_all(xs)``
    returns the objective of each point. Returns (x, f(x), the evaluations scipy counts);
    the wall time per step is one batch's, the CPU up to 4 evaluations' where scipy spends 1–2."""
    rho, chi, psi, sigma = 1.0, 2.0, 0.5, 0.5
    sim = np.asarray(simplex, dtype=float).copy()
    n = sim.shape[1]
    fsim = np.full((n + 1,), np.inf, dtype=float)
    calls = [0]

    def take(values: list[float], i: int) -> float:
        """The i-th value of a batch, counted as one of scipy's calls (scipy would stop first)."""
        if calls[0] >= maxfev:
            raise _BudgetError
        calls[0] += 1
        return values[i]

    first = evaluate_all([np.copy(x) for x in sim[:min(n + 1, maxfev)]])
    try:
        for k in range(n + 1):
            fsim[k] = take(first, k)
    except _BudgetError:
        pass
    ind = np.argsort(fsim)
    sim, fsim = np.take(sim, ind, 0), np.take(fsim, ind, 0)
    while calls[0] < maxfev:
        if np.max(np.ravel(np.abs(sim[1:] - sim[0]))) <= xatol and np.max(np.abs(fsim[0] - fsim[1:])) <= fatol:
            break
        try:
            _step(evaluate_all, sim, fsim, take, (rho, chi, psi, sigma))
        except _BudgetError:
            pass
        ind = np.argsort(fsim)
        sim, fsim = np.take(sim, ind, 0), np.take(fsim, ind, 0)
    return sim[0], float(np.min(fsim)), calls[0]


def _step(evaluate_all, sim: np.ndarray, fsim: np.ndarray, take, coefficients: tuple) -> None:
    """One step of scipy's Nelder–Mead on ``sim``/``fsim`` in place, its four candidates as one batch."""
    rho, chi, psi, sigma = coefficients
    n = sim.shape[1]
    xbar = np.add.reduce(sim[:-1], 0) / n
    xr = (1 + rho) * xbar - rho * sim[-1]
    xe = (1 + rho * chi) * xbar - rho * chi * sim[-1]
    xc = (1 + psi * rho) * xbar - psi * rho * sim[-1]
    xcc = (1 - psi) * xbar + psi * sim[-1]
    values = evaluate_all([np.copy(xr), np.copy(xe), np.copy(xc), np.copy(xcc)])
    fxr = take(values, 0)
    if fxr < fsim[0]:
        fxe = take(values, 1)
        sim[-1], fsim[-1] = (xe, fxe) if fxe < fxr else (xr, fxr)
        return
    if fxr < fsim[-2]:
        sim[-1], fsim[-1] = xr, fxr
        return
    if fxr < fsim[-1]:
        fxc = take(values, 2)
        if fxc <= fxr:
            sim[-1], fsim[-1] = xc, fxc
            return
    else:
        fxcc = take(values, 3)
        if fxcc < fsim[-1]:
            sim[-1], fsim[-1] = xcc, fxcc
            return
    shrunk = [sim[0] + sigma * (sim[j] - sim[0]) for j in range(1, n + 1)]
    values = evaluate_all([np.copy(x) for x in shrunk])
    for j in range(1, n + 1):
        sim[j] = shrunk[j - 1]
        fsim[j] = take(values, j - 1)


def tune_all(max_evals: int = 60, jobs: int | None = None, channels=("rudder", "yaw", "pitch", "depth"),
             variants=("plain", "ff"), log=print, vehicle: str = PAPER, save=None,
             executor: Executor | None = None, batch: bool = False) -> dict:
    """Tune every channel and variant for ``vehicle``; returns the tuned_gains document.

    ``save(doc)``, if given, is called with the document so far after every loop, so an
    interrupted tune loses at most the loop it was in. ``executor`` runs every evaluation's
    runs; ``batch`` evaluates each Nelder–Mead step's candidates together (:func:`tune_one`)."""

    def one(channel: str, key: str, variant: str, fixed: dict) -> tuple[dict, float]:
        return tune_one(channel, key, variant, fixed, max_evals, jobs, log, vehicle, executor, batch)

    unknown = [v for v in variants if v not in VARIANTS]
    if unknown:
        raise ValueError(f"--variants: '{unknown[0]}' is not one of {', '.join(VARIANTS)}")
    if "rnf-pd" in variants and "rnf" in variants:
        raise ValueError("--variants: tune rnf (the RNF's outer depth loop) after `auv train`, since the "
                         "network sits in that loop: run --variants rnf-pd, then auv train, then --variants rnf")
    p = load_params(vehicle)
    gains: dict = {v: {} for v in variants if v not in MODEL_VARIANTS}
    scores: dict = {v: {} for v in variants}
    for variant in variants:
        for ch in channels:
            if variant == "cascade-ff":
                if ch == "depth":
                    rate = loop_shaping.feedforward_rate(p)
                    for v in ("ff", "rnf", "lqi"):
                        gains.setdefault(v, {})["cascade"] = {"ff_rate_max": rate}
                    scores[variant]["depth"] = {"ff_rate_max_deg_s": math.degrees(rate)}
                    log(f"  depth       cascade-ff feedforward at most {math.degrees(rate):.2f} deg/s")
            elif variant == "rnf-pd":
                loop = "pitch" if ch == "depth" else ch  # depth: the RNF runs on the pitch loop
                d = model_design(p, loop, variant, {})
                gains.setdefault("rnf", {})[loop] = d.rnf_pd()
                scores[variant][loop] = {"ms": d.ms, "fin_rate_noise": d.fin_rate_noise}
                log(f"  {loop:11s} rnf-pd {d.rnf_pd()} (M_s {d.ms:.2f}, fin-rate noise {d.fin_rate_noise:.3g} rad/s)")
            elif variant == "lqi":
                gains[variant][ch], scores[variant][ch] = one(ch, ch, variant, {})
            elif variant == "rnf":
                if ch == "depth":
                    gains[variant]["depth_outer"], scores[variant]["depth_outer"] = one(
                        "depth", "depth_outer", variant, {})
            elif ch == "depth":
                if "pitch" not in gains[variant]:
                    gains[variant]["pitch"], scores[variant]["pitch"] = one(
                        "pitch", "pitch", variant, {})
                fixed = {"pitch": gains[variant]["pitch"]}
                g, s = one("depth", "depth_outer", variant, fixed)
                gains[variant]["depth_outer"], scores[variant]["depth_outer"] = g, s
            elif ch not in gains[variant]:
                gains[variant][ch], scores[variant][ch] = one(ch, ch, variant, {})
            if save is not None:
                save(_document(gains, scores, channels, variants, max_evals, vehicle))
    return _document(gains, scores, channels, variants, max_evals, vehicle)


def _document(gains: dict, scores: dict, channels, variants, max_evals: int, vehicle: str) -> dict:
    """The tuned_gains document with its provenance."""
    return {
        "provenance": {
            "made_by": "auv tune", "vehicle": str(vehicle), "date": dt.date.today().isoformat(),
            "command": f"auv tune --vehicle {vehicle} --channels {','.join(channels)} --variants "
                       f"{','.join(variants)} --max-evals {max_evals}",
            "source": source(), "seeds": list(TUNING_SEEDS),
            "references": list(REFERENCE_KINDS), "duration_s": TUNING_DURATION, "max_evals": max_evals,
            "moment_margin": MOMENT_MARGIN,
            "plants": {ch: [dict(p) for p in TUNING_PLANTS[ch]] for ch in channels},
            "objective": "mean RMSE of the true output (rad or m) over seeds x references x tuning plants, "
                         "x (1 + fin-rate excess over 20 deg/s); not stable = 10 x amplitude; rnf-pd: "
                         f"loop shaping (MIGO, M_s <= {loop_shaping.MS_MAX}, fin-rate noise <= "
                         f"{loop_shaping.NOISE_SHARE:.0%} of the rate limit); cascade-ff: the capacity's depth "
                         "acceleration over u0",
            "objective_values": scores,
        },
        "gains": gains,
    }


def gains_path(vehicle: str = PAPER):
    """Where ``auv tune --vehicle`` writes: the vehicle's own designs folder."""
    return gains_file(load_params(vehicle))


def write_gains(doc: dict, path) -> None:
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
    path.write_text("# Made by `auv tune` (auv_experiments/tuning.py); do not edit by hand.\n"
                    + yaml.safe_dump(doc, sort_keys=False))

