"""Designs made on an identified vehicle folder, flown on the 6-DOF plant and on the identified
linear model (issue 29; docs/results.md, "Designs from the identified folder").

The 6-DOF folder it flies is the identified folder's ``params.yaml`` (what every controller
designs on) with the plant's ``model:`` and ``nonlinear:`` section, and the identified folder's
designs: nothing of the plant's own linear sheet reaches a controller. Per designed kind:

* a heading and depth sine in vehicle mode (yaw 0.2 rad and depth 2 m, 60 s periods, the
  suite's disturbance scaled to the identified vehicle), on the 5 evaluation seeds, flown on
  both plants: the heading RMSE on the 6-DOF plant against the identified model's, their ratio;
* the same on :data:`UNSEEN_SEEDS` on the 6-DOF plant: stable or not;
* the shipped lawn-mower survey (the same disturbance) on the 6-DOF plant: the largest heading
  error after the first 20 s of each turn (:func:`auv_experiments.governor_study.turn_errors`).

``--perturb`` (:func:`perturbation_table`): the adaptivity study's question asked of the 6-DOF plant, whose
coefficients are the nonlinear model's: the same sine on the 5 evaluation seeds, flown on the plant with one
group of its ``nonlinear:`` coefficients × 0.7 or × 1.3 (:data:`PERTURBATIONS`), the designs unchanged.

``settings``: a kind's ``controller`` section per channel (``{kind: {channel: section}}``, the
keys of docs/controllers.md: the LQI's ``weights``, the ``mpc``'s ``fin_margin``, ``horizon``,
``weights``, …), flown in every run of that kind on both plants; a kind with none flies its
designs and defaults. On the command line ``--settings`` takes the same as JSON or a YAML file.
"""

from __future__ import annotations

import argparse
import math
import shutil
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import yaml

from auv_experiments.closed_loop import run
from auv_experiments.governor_study import SURVEY, turn_errors, turn_starts
from auv_experiments.scenario import load_scenario, scenario_from_dict, shipped_scenarios_dir
from auv_experiments.suite import EVAL_SEEDS, disturbance_for
from auv_experiments.vehicle_check import check_vehicle
from auv_vehicles.folder import DESIGNS_DIR, PARAMS_FILE
from auv_vehicles.yaml_files import read_yaml

UNSEEN_SEEDS = (21, 22, 23, 24, 25)
"""Seeds no design step uses (tuning 101–103, evaluation 1–5)."""
SINE_DURATION = 120.0
"""[s] Two periods of the sine."""


PERTURBATIONS = {
    "rudder lift": ("Y_uudr", "N_uudr"),
    "stern-plane lift": ("Z_uuds", "M_uuds"),
    "Munk yaw moment": ("N_uv",),
    "Munk pitch moment": ("M_uw",),
}
"""The 6-DOF plant's coefficient groups :func:`perturbation_table` scales, each × 0.7 and × 1.3: a fin's lift
(its force and moment together) and the body's destabilising Munk moments."""
FACTORS = (0.7, 1.3)


def sixdof_folder(identified: Path, plant: Path, dest: Path, scale: dict[str, float] | None = None) -> Path:
    """``dest``: the identified folder's parameters and designs, flown by ``plant``'s model (``scale``: its
    ``nonlinear:`` coefficients by name times a factor)."""
    doc = read_yaml(identified / PARAMS_FILE)
    plant_doc = read_yaml(plant / PARAMS_FILE)
    doc["model"], doc["nonlinear"] = plant_doc["model"], plant_doc["nonlinear"]
    unknown = sorted(set(scale or {}) - set(doc["nonlinear"]))
    if unknown:
        raise ValueError(f"scale: {unknown} are not coefficients of the plant's nonlinear section")
    for name, factor in (scale or {}).items():
        doc["nonlinear"][name] = {**doc["nonlinear"][name], "value": doc["nonlinear"][name]["value"] * factor}
    doc["name"] = f"{doc.get('name', identified.name)}-6dof"
    dest.mkdir(parents=True, exist_ok=True)
    (dest / PARAMS_FILE).write_text(yaml.safe_dump(doc, sort_keys=False, allow_unicode=True, width=120))
    shutil.copytree(identified / DESIGNS_DIR, dest / DESIGNS_DIR, dirs_exist_ok=True)
    return dest


def designed_kinds(folder: Path) -> list[str]:
    """The kinds ``auv vehicle check`` finds designs for on both yaw and depth."""
    found = check_vehicle(folder).topic("designs")
    return [f.data["kind"] for f in found
            if "kind" in f.data and not f.data.get("missing") and {"yaw", "depth"} <= set(f.data.get("channels", ()))]


def _controller(kind: str, channels, settings: dict | None) -> dict:
    """The scenario's ``controller`` section: ``kind`` on each channel with its ``settings`` for it."""
    given = settings or {}
    unknown = set(given) - set(channels)
    if unknown:
        raise ValueError(f"settings of kind {kind!r}: no channel {sorted(unknown)} in this scenario "
                         f"(its channels: {', '.join(channels)})")
    return {ch: {"kind": kind, **dict(given.get(ch) or {})} for ch in channels}


def sine(folder: Path, kind: str, seed: int, disturbance: dict, settings: dict | None = None) -> dict:
    """The vehicle-mode heading and depth sine; its metrics (``settings``: the kind's section per channel)."""
    doc = {"name": f"sine-{kind}-s{seed}", "channel": ["yaw", "depth"],
           "reference": {"yaw": {"kind": "sine", "amplitude": 0.2, "period": 60.0},
                         "depth": {"kind": "sine", "amplitude": 2.0, "period": 60.0}},
           "controller": _controller(kind, ("yaw", "depth"), settings), "duration": SINE_DURATION,
           "seed": seed, "disturbance": disturbance, "vehicle": {"set": str(folder)}}
    return run(scenario_from_dict(doc, doc["name"])).metrics


def survey_errors(folder: Path, kind: str, disturbance: dict, seed: int = 1,
                  settings: dict | None = None) -> tuple[list[float], bool]:
    """The shipped survey on ``folder`` flown by ``kind``: per turn the largest heading error after
    its first 20 s [rad], and whether the run diverged."""
    doc = load_scenario(shipped_scenarios_dir() / f"{SURVEY}.yaml").to_dict()
    doc["name"] = f"survey-{kind}-s{seed}"
    doc["controller"] = _controller(kind, tuple(doc["controller"]), settings)
    doc["vehicle"] = {"set": str(folder)}
    doc["disturbance"] = {**doc["disturbance"], **{k: v for k, v in disturbance.items() if "moment_sigma" in k}}
    doc["seed"] = seed
    scn = scenario_from_dict(doc, doc["name"])
    res = run(scn)
    return turn_errors(res.series, turn_starts(scn), scn.duration), bool(res.metrics["diverged"])


@dataclass
class KindResult:
    kind: str
    rmse_6dof: list[float]       # [rad] per evaluation seed (NaN: diverged)
    rmse_model: list[float]      # [rad] the identified linear model's
    stable_eval: int
    stable_unseen: int
    survey_worst: float          # [rad]
    survey_diverged: bool

    @property
    def ratio(self) -> float:
        return float(np.mean(self.rmse_6dof) / np.mean(self.rmse_model))


def _rmse(m: dict) -> float:
    return math.nan if m["diverged"] else float(m["channels"]["yaw"]["rmse"])


def evaluate_kinds(identified: Path, plant: Path, kinds: list[str] | None = None,
                   settings: dict | None = None) -> list[KindResult]:
    """Per kind (default: the designed ones) the flights of the module docstring; ``settings``:
    ``{kind: {channel: section}}``."""
    settings = settings or {}
    kinds = list(kinds or designed_kinds(identified))
    if set(settings) - set(kinds):
        raise ValueError(f"settings for {sorted(set(settings) - set(kinds))}: not among the kinds flown "
                         f"({', '.join(kinds)})")
    sixdof = sixdof_folder(identified, plant, identified.parent / f"{identified.name}-6dof")
    dist = disturbance_for(str(identified))
    out = []
    for kind in kinds:
        given = settings.get(kind)
        six = [sine(sixdof, kind, s, dist, given) for s in EVAL_SEEDS]
        lin = [sine(identified, kind, s, dist, given) for s in EVAL_SEEDS]
        unseen = [sine(sixdof, kind, s, dist, given) for s in UNSEEN_SEEDS]
        errors, diverged = survey_errors(sixdof, kind, dist, settings=given)
        out.append(KindResult(kind, [_rmse(m) for m in six], [_rmse(m) for m in lin],
                              sum(bool(m["stable"]) for m in six), sum(bool(m["stable"]) for m in unseen),
                              float(np.nanmax(errors)) if np.isfinite(errors).any() else math.nan,
                              diverged or bool(np.isnan(errors).any())))
    return out


def perturbation_table(identified: Path, plant: Path, kinds: list[str] | None = None,
                       settings: dict | None = None) -> str:
    """Per kind and perturbed plant (:data:`PERTURBATIONS` × :data:`FACTORS`): the sine's stable seeds of 5
    and the heading RMSE where all held, as markdown."""
    settings = settings or {}
    kinds = list(kinds or designed_kinds(identified))
    dist = disturbance_for(str(identified))
    lines = ["| plant | " + " | ".join(kinds) + " |", "|---|" + "---|" * len(kinds)]
    for label, names in PERTURBATIONS.items():
        for factor in FACTORS:
            tag = f"{label.replace(' ', '-')}-x{factor}"
            folder = sixdof_folder(identified, plant, identified.parent / f"{identified.name}-6dof-{tag}",
                                   {n: factor for n in names})
            cells = []
            for kind in kinds:
                runs = [sine(folder, kind, s, dist, settings.get(kind)) for s in EVAL_SEEDS]
                held = sum(bool(m["stable"]) for m in runs)
                rmse = f", {math.degrees(np.mean([_rmse(m) for m in runs])):.2f}°" if held == len(runs) else ""
                cells.append(f"{held}/{len(runs)}{rmse}")
            lines.append(f"| {label} × {factor} | " + " | ".join(cells) + " |")
    return "\n".join(lines)


def table(results: list[KindResult]) -> str:
    lines = ["| kind | heading RMSE, 6-DOF [°] | identified model [°] | ratio | stable, eval seeds | stable, unseen "
             "seeds | survey: worst heading error after 20 s of a turn [°] |",
             "|---|---|---|---|---|---|---|"]
    for r in results:
        worst = f"{math.degrees(r.survey_worst):.1f}" + (" (diverged)" if r.survey_diverged else "")
        lines.append(f"| {r.kind} | {math.degrees(np.mean(r.rmse_6dof)):.2f} | {math.degrees(np.mean(r.rmse_model)):.2f}"
                     f" | {r.ratio:.2f} | {r.stable_eval}/5 | {r.stable_unseen}/5 | {worst} |")
    return "\n".join(lines)


def evaluate(identified: Path, plant: Path, jobs: int = 1) -> str:
    """The table of :func:`evaluate_kinds` (``jobs`` is kept for the command line; the runs are serial)."""
    return table(evaluate_kinds(identified, plant))


def read_settings(text: str | None) -> dict:
    """``--settings``: JSON, or the path of a YAML file, of ``{kind: {channel: section}}``."""
    if not text:
        return {}
    path = Path(text)
    doc = read_yaml(path) if not text.lstrip().startswith("{") and path.is_file() else yaml.safe_load(text)
    if not isinstance(doc, dict) or not all(isinstance(v, dict) for v in doc.values()):
        raise ValueError(f"--settings: a mapping of kind to {{channel: section}}, got {text!r}")
    return doc


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(prog="python -m auv_experiments.sixdof_evaluation", description=__doc__.split("\n\n")[0])
    ap.add_argument("identified", type=Path, help="the identified vehicle folder (its parameters and designs)")
    ap.add_argument("plant", type=Path, help="the 6-DOF plant's folder (its model: and nonlinear: sections)")
    ap.add_argument("kinds", nargs="?", default="", help="comma list of kinds (default: the designed ones)")
    ap.add_argument("--settings", default="", help="JSON or a YAML file: {kind: {channel: controller section}}")
    ap.add_argument("--perturb", action="store_true", help="the sine on the 6-DOF plant with its fin lift and "
                    "Munk moments x 0.7 and x 1.3 instead (the evaluation seeds)")
    args = ap.parse_args(argv)
    if args.perturb:
        print(perturbation_table(args.identified, args.plant, args.kinds.split(",") if args.kinds else None,
                                 read_settings(args.settings)))
        return
    print(table(evaluate_kinds(args.identified, args.plant, args.kinds.split(",") if args.kinds else None,
                               read_settings(args.settings))))


if __name__ == "__main__":
    main()
