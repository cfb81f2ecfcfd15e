"""The paper's experiment as a matrix of scenarios, run in parallel, summarised in one table.

Channels rudder, yaw, pitch, depth × references sine, random × controller kinds × the
five evaluation seeds, on the ``paper`` set with random current and moment
disturbances. Tuning (``auv tune``) uses :data:`TUNING_SEEDS`, disjoint from
:data:`EVAL_SEEDS`, so no baseline is scored on the seeds it was tuned on.

Disturbance levels: Gauss–Markov yaw and pitch moments σ = 10 N·m (τ = 5 s), a 0.3 m/s
current varying by σ = 0.1 m/s and 0.3 rad in direction, a vertical current σ = 0.05 m/s,
and navigation-grade sensor noise. On another vehicle (``vehicle``) the moments scale to
what it can carry (:func:`disturbance_for`): the same fraction of the moment its full fin
makes, plus in pitch its restoring moment at the linear range's limit
(:func:`moment_capacity`), so the suite asks every vehicle the same; currents and sensor
noise stay as they are. The LQI (tuned weights) stays stable on every evaluation and tuning seed
at these levels (tests/test_closed_loop.py: on the seed of the largest moment in ``make test``,
every seed in ``make test-slow``); much larger moments saturate the fins and
the open-loop unstable yaw runs away for every controller, the oracle too.
"""

from __future__ import annotations

import math
import os
import subprocess
from collections.abc import Callable, Iterable
from pathlib import Path

from auv_experiments.closed_loop import run
from auv_experiments.executor import Executor, LocalPool
from auv_experiments.scenario import Scenario, ScenarioError, scenario_from_dict
from auv_experiments.summary import summarise
from auv_experiments.tables import md_table, suite_head, table_cells, text_table
from auv_graph.metrics import LINEAR_RANGE
from auv_rnf_controller import kinds
from auv_rnf_controller.control_loop import make_scenario_controller
from auv_vehicles.params import VehicleParams, load_params

EVAL_SEEDS = (1, 2, 3, 4, 5)
TUNING_SEEDS = (101, 102, 103)
CHANNELS = ("rudder", "yaw", "pitch", "depth")
REFERENCE_KINDS = ("sine", "random")
SUITE_KINDS = kinds.select(suite=True)
"""The kinds of the default suite (those that declare ``suite``), in the order they run."""
BASELINE_KINDS = tuple(k for k in SUITE_KINDS if kinds.installed()[k].role != "subject")
"""The default suite's kinds but the one under study (which needs its networks trained first)."""
DURATION = 600.0

DISTURBANCE = {
    "yaw_moment_sigma": 10.0, "yaw_moment_tau": 5.0,
    "pitch_moment_sigma": 10.0, "pitch_moment_tau": 5.0,
    "current_speed": 0.3, "current_speed_sigma": 0.1, "current_speed_tau": 60.0,
    "current_direction_sigma": 0.3, "current_direction_tau": 120.0,
    "vertical_current_sigma": 0.05, "vertical_current_tau": 30.0,
    # Navigation-grade (INS) attitude: 0.02° heading, 0.01° pitch. With a 0.17° compass
    # the derivative terms (the paper's K_D = 7 most of all) drive the fins at their
    # 30°/s rate limit on noise and the PD loses the unstable yaw.
    "noise_yaw": 0.00035, "noise_pitch": 0.00017, "noise_depth": 0.02, "noise_fins": 0.001,
}

GYRO = {"noise_gyro": 0.001, "gyro_bias": 0.001}
"""[rad/s] The gyro of the runs that read ``state/rates`` (a kind's ``rates: true``): its noise per sample
and turn-on bias std, the Kalman filter's defaults (a MEMS-class rate sensor); the suite's own disturbance
has none, as its kinds read no gyro. The gyro has its own random stream: no other number of a run changes."""

MOMENT_AXES = {"yaw_moment_sigma": "N_delta", "pitch_moment_sigma": "M_delta"}
"""The suite's disturbance moments and the control derivative of the fin that opposes each."""
PAPER = "paper"


def fin_authority(p: VehicleParams, derivative: str) -> float:
    """The moment a full fin deflection makes [N·m]: |N_δ| or |M_δ| times the fin angle limit."""
    return abs(p[derivative]) * p.fins.max_angle


def moment_capacity(p: VehicleParams, derivative: str) -> float:
    """The moment the vehicle carries inside its linear range [N·m]: the full fin's
    (:func:`fin_authority`) plus, in pitch, the hydrostatic restoring moment W (z_G − z_B) θ
    at the range's pitch limit (:data:`auv_graph.metrics.LINEAR_RANGE`); yaw has no restoring moment.

    A moment beyond the fins is taken up by pitching the hull: the paper set's restoring
    moment at 30° (38.5 N·m) is more than its full stern planes' (33.2 N·m), remus100's
    (3.07 N·m) less than its fins' 4.83 N·m. Scaled by the fins alone, the suite's pitch
    moment on remus100 passed its full fins on evaluation seed 4 (a 4.1σ excursion) and
    pitched the hull to 42° under every controller, the MPC oracle too."""
    full = fin_authority(p, derivative)
    if derivative != "M_delta":
        return full
    return full + max(p["W"] * (p["z_G"] - p["z_B"]), 0.0) * LINEAR_RANGE["theta"]


def disturbance_for(vehicle: str = PAPER) -> dict:
    """The suite's disturbance on ``vehicle``: each moment the same fraction of the vehicle's
    :func:`moment_capacity` as on the ``paper`` set (yaw 10 N·m of 33.2 N·m, 30 %; pitch
    10 N·m of 71.7 N·m, 14 %); the rest unchanged."""
    if vehicle == PAPER:
        return dict(DISTURBANCE)
    p, ref = load_params(vehicle), load_params(PAPER)
    out = dict(DISTURBANCE)
    for key, derivative in MOMENT_AXES.items():
        out[key] = DISTURBANCE[key] * moment_capacity(p, derivative) / moment_capacity(ref, derivative)
    return out


_DEG = math.pi / 180.0
REFERENCES = {
    "rudder": {"sine": {"kind": "sine", "amplitude": 10 * _DEG, "period": 20.0},
               "random": {"kind": "random", "amplitude": 10 * _DEG, "hold_min": 4.0, "hold_max": 12.0,
                          "omega_n": 2.0}},
    # ω_n = 0.3 rad/s keeps the reference's turn rate (≤ 0.077 rad/s) well inside the
    # 0.14 rad/s that a full 25° rudder can hold on the `paper` set; at 0.5 rad/s even the
    # oracle saturates and the unstable yaw runs away.
    "yaw": {"sine": {"kind": "sine", "amplitude": 20 * _DEG, "period": 60.0},
            "random": {"kind": "random", "amplitude": 20 * _DEG, "hold_min": 15.0, "hold_max": 45.0,
                       "omega_n": 0.3}},
    "pitch": {"sine": {"kind": "sine", "amplitude": 10 * _DEG, "period": 40.0},
              "random": {"kind": "random", "amplitude": 10 * _DEG, "hold_min": 10.0, "hold_max": 30.0,
                         "omega_n": 0.8}},
    "depth": {"sine": {"kind": "sine", "amplitude": 5.0, "period": 120.0},
              "random": {"kind": "random", "amplitude": 5.0, "hold_min": 30.0, "hold_max": 90.0,
                         "omega_n": 0.15}},
}


def parse_perturb(text: str | None) -> dict[str, float]:
    """``"N_v=0.7,N_r=0.7"`` → scale factors (the robustness study's plant error)."""
    if not text:
        return {}
    out = {}
    for item in text.split(","):
        key, sep, val = item.partition("=")
        if not sep:
            raise ValueError(f"--perturb: '{item}' is not NAME=FACTOR")
        try:
            out[key.strip()] = float(val)
        except ValueError:
            raise ValueError(f"--perturb: '{item}': the factor must be a number") from None
    return out


def scenario_for(channel: str, reference: str, controller: dict, seed: int, perturb: dict | None = None,
                 duration: float = DURATION, vehicle: str = PAPER, disturbance: dict | None = None) -> Scenario:
    """One cell run of the suite; the controller designs on the nominal set whatever the perturbation.
    ``disturbance``: in place of the suite's (:func:`disturbance_for`), e.g. the tuner's harsher one."""
    prefix = "" if vehicle == PAPER else f"{load_params(vehicle).name}-"
    doc = {
        "name": f"{prefix}{channel}-{reference}-{controller['kind']}-s{seed}",
        "vehicle": {"set": str(vehicle), "overrides": {"scale": dict(perturb or {})}, "design_overrides": {}},
        "channel": channel, "reference": REFERENCES[channel][reference], "controller": controller,
        "disturbance": disturbance_for(vehicle) if disturbance is None else disturbance,
        "duration": duration, "seed": seed,
        "sample_times": {"plant": 0.01, "control": 0.05}, "metrics": {"settle_time": 30.0},
    }
    return scenario_from_dict(doc, "suite")


def build_suite(kinds: Iterable[str] = BASELINE_KINDS, seeds: Iterable[int] = EVAL_SEEDS,
                perturb: dict | None = None, channels: Iterable[str] = CHANNELS,
                references: Iterable[str] = REFERENCE_KINDS, duration: float = DURATION,
                vehicle: str = PAPER) -> list[Scenario]:
    return [scenario_for(ch, ref, {"kind": k}, s, perturb, duration, vehicle)
            for ch in channels for ref in references for k in kinds for s in seeds]


def missing_designs(kinds: Iterable[str], channels: Iterable[str] = CHANNELS, vehicle: str = PAPER) -> dict:
    """``{(kind, channel): why}`` for each cell the vehicle has no design for (the message names the command)."""
    out = {}
    for kind in kinds:
        for ch in channels:
            try:
                make_scenario_controller(scenario_for(ch, "sine", {"kind": kind}, 1, duration=1.0, vehicle=vehicle))
            except ScenarioError as exc:
                out[(kind, ch)] = str(exc)
    return out


def _run_one(scn: Scenario) -> dict:
    """A suite row: the run's metrics and the vehicle it flew (the report keeps vehicles apart)."""
    return run(scn).metrics | {"vehicle_set": scn.vehicle_params().name}


def run_cost(scn: Scenario) -> float:
    """Expected CPU of a run, in baseline-run units per simulated second: its kind's declared ``cost``
    (600 s on one core here: the RNF 2.6–2.8 s with its online training, the MPC oracle about
    1.5 s, none/PID/LQI 0.5–0.9 s)."""
    k = kinds.installed().get(str(scn.controller.get("kind")))
    return (k.cost if k is not None else 1.0) * scn.duration


def costliest_first(scenarios: list[Scenario]) -> list[int]:
    """Indices of ``scenarios`` by falling :func:`run_cost`, ties in their given order."""
    return sorted(range(len(scenarios)), key=lambda i: -run_cost(scenarios[i]))


def run_many(scenarios: list, jobs: int | None = None, progress: bool = True,
             runner: Callable[[Scenario], dict] = _run_one, executor: Executor | None = None) -> list[dict]:
    """Run scenarios (or a study's tasks) with a progress bar on ``executor`` (default: a local
    pool of ``jobs`` processes, every core); the rows come back in the order of ``scenarios``.

    In parallel the costliest runs start first (longest-processing-time order), so no
    long run is left alone on one core at the end while the others idle.
    """
    if not scenarios:
        return []
    executor = executor or LocalPool(jobs)
    return executor.map(runner, scenarios, costliest_first(scenarios), progress=progress)


def format_table(rows: list[dict]) -> str:
    """The suite table as fixed-width text: :func:`auv_experiments.tables.table_cells`, the one formatter."""
    cells = summarise(rows)
    head = suite_head(cells)
    return text_table(head, table_cells(cells, head))


def markdown_table(rows: list[dict]) -> str:
    """:func:`format_table` as markdown, for docs/results.md."""
    cells = summarise(rows)
    head = suite_head(cells)
    return md_table(head, table_cells(cells, head))


def provenance() -> str:
    """Where a table came from: :func:`source`, and what its RMSE is."""
    return f"{source()}; RMSE of the true output after the settling time (docs/metrics.md)"


def source() -> str:
    """Where a result came from: the commit (and whether the tree had changes), the machine's cores."""
    here = Path(__file__).resolve().parent
    try:
        commit = subprocess.run(["git", "rev-parse", "--short", "HEAD"], cwd=here, capture_output=True,
                                text=True, timeout=10).stdout.strip()
        dirty = subprocess.run(["git", "status", "--porcelain", "--untracked-files=no"], cwd=here,
                               capture_output=True, text=True, timeout=10).stdout.strip()
    except (OSError, subprocess.SubprocessError):
        commit, dirty = "", ""
    where = f"commit {commit}" + (" with uncommitted changes" if dirty else "") if commit else "no git checkout"
    return f"{where}, {os.cpu_count()} cores"
