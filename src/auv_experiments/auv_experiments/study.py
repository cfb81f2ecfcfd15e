"""The adaptivity study and the RNF ratio tables of docs/results.md.

Adaptivity: the true plant has one coefficient scaled by 0.7 or 1.3 (N_v, N_r, N_δ on
the steering channel yaw; M_q, M_δ on the dive-plane channels pitch and depth); every
controller keeps its nominal design (tuned gains, pre-trained network), except the LQI
oracle, which knows the true plant. The rudder channel is the fin servo alone and no
coefficient changes it, so it is left out.
"""

from __future__ import annotations

import math
from collections import defaultdict

from auv_experiments.scenario import Scenario
from auv_experiments.suite import EVAL_SEEDS, REFERENCE_KINDS, scenario_for
from auv_experiments.tables import table_unit

STUDY_KINDS = ("pid-table3", "pid-tuned", "pid-tuned-ff", "lqi", "oracle", "rnf")
PERTURBATIONS = {
    "yaw": ("N_v", "N_r", "N_delta"),
    "pitch": ("M_q", "M_delta"),
    "depth": ("M_q", "M_delta"),
}
FACTORS = (0.7, 1.3)
RATIO_TO = ("pid-table3", "pid-tuned", "pid-tuned-ff", "lqi", "oracle")


def perturbation_label(perturb: dict | None) -> str:
    return ",".join(f"{k}x{v:g}" for k, v in sorted((perturb or {}).items())) or "nominal"


def adaptivity_scenarios(kinds=STUDY_KINDS, seeds=EVAL_SEEDS, duration: float = 600.0) -> list[Scenario]:
    out = []
    for channel, coefs in PERTURBATIONS.items():
        for coef in coefs:
            for factor in FACTORS:
                for ref in REFERENCE_KINDS:
                    for kind in kinds:
                        for seed in seeds:
                            out.append(scenario_for(channel, ref, {"kind": kind}, seed, {coef: factor}, duration))
    return out


def tag(rows: list[dict], scenarios: list[Scenario]) -> list[dict]:
    """Add the perturbation label to each row (rows and scenarios in the same order)."""
    for row, scn in zip(rows, scenarios, strict=True):
        row["perturbation"] = perturbation_label((scn.vehicle_overrides or {}).get("scale"))
    return rows


def _by_cell_and_kind(rows: list[dict]) -> dict[tuple, dict[str, list[dict]]]:
    """(perturbation, channel, reference) → controller kind → its runs."""
    cells: dict[tuple, dict[str, list[dict]]] = defaultdict(lambda: defaultdict(list))
    for r in rows:
        cells[(r.get("perturbation", "nominal"), r["channel"], r["reference"])][r["controller"]].append(r)
    return cells


def ratio_rows(rows: list[dict]) -> list[dict]:
    """Per (perturbation, channel, reference): RNF mean RMSE over each baseline's, with RNF fin use."""
    cells = _by_cell_and_kind(rows)
    out = []
    for (pert, ch, ref), by_kind in sorted(cells.items()):
        rnf = by_kind.get("rnf")
        if not rnf:
            continue
        mean = {k: sum(x["rmse"] for x in v) / len(v) for k, v in by_kind.items()}
        row = {"perturbation": pert, "channel": ch, "reference": ref,
               "rnf_stable": f"{sum(bool(x['stable']) for x in rnf)}/{len(rnf)}",
               "rnf_fin_rate_deg_s": math.degrees(sum(x["fin_rate_rms"] for x in rnf) / len(rnf)),
               "rnf_saturation_pct": 100 * sum(x["saturation_fraction"] for x in rnf) / len(rnf),
               "rnf_fallback_pct": 100 * sum(x.get("fallback_steps", 0) / _steps(x) for x in rnf) / len(rnf)}
        for k in RATIO_TO:
            if k in mean:
                row[f"rnf/{k}"] = _divide(mean["rnf"], mean[k])
        out.append(row)
    return out


def _steps(row: dict) -> int:
    """Control steps of a run (older rows lack ``steps``: derive it from the duration at 0.05 s)."""
    return max(int(row.get("steps") or round(row["duration"] / 0.05) + 1), 1)


def _divide(rnf: float, base: float) -> float | str:
    """RNF mean RMSE over the baseline's; a word where either diverged on some seed."""
    if math.isinf(rnf):
        return "both diverged" if math.isinf(base) else "RNF diverged"
    if math.isinf(base):
        return "baseline diverged"
    return rnf / base if base > 0 else math.nan


def _ratio(v: float | str) -> str:
    return v if isinstance(v, str) else f"{v:.2f}"


def format_ratios(rows: list[dict]) -> str:
    """A markdown table of :func:`ratio_rows`; "0 (base diverged)" where the baseline diverged on a seed."""
    cols = [c for c in (f"rnf/{k}" for k in RATIO_TO) if any(c in r for r in rows)]
    head = "| plant | channel | reference | RNF stable | " + " | ".join(cols) + \
        " | RNF fin rate °/s | RNF sat % | RNF fallback % |"
    lines = [head, "|" + "---|" * (head.count("|") - 1)]
    for r in rows:
        ratios = " | ".join(_ratio(r[c]) if c in r else "–" for c in cols)
        lines.append(f"| {r['perturbation']} | {r['channel']} | {r['reference']} | {r['rnf_stable']} | {ratios} | "
                     f"{r['rnf_fin_rate_deg_s']:.1f} | {r['rnf_saturation_pct']:.1f} | {r['rnf_fallback_pct']:.1f} |")
    return "\n".join(lines)


def oracle_rows(rows: list[dict]) -> list[dict]:
    """Per (perturbation, channel, reference): every controller's mean RMSE over the oracle's.

    1.0 is the best achievable; a word where a controller diverged on some seed. Cells
    without an oracle run are left out.
    """
    cells = _by_cell_and_kind(rows)
    out = []
    for (pert, ch, ref), by_kind in sorted(cells.items()):
        if "oracle" not in by_kind:
            continue
        mean = {k: sum(x["rmse"] for x in v) / len(v) for k, v in by_kind.items()}
        row: dict = {"perturbation": pert, "channel": ch, "reference": ref, "oracle_rmse": mean["oracle"]}
        for k in mean:
            if k != "oracle":
                row[k] = "diverged" if math.isinf(mean[k]) else _divide(mean[k], mean["oracle"])
        out.append(row)
    return out


def format_oracle(rows: list[dict]) -> str:
    """A markdown table of :func:`oracle_rows`: each controller's distance from the oracle."""
    kinds = [k for k in ("none", "pid-table3", "pid-tuned", "pid-tuned-ff", "lqi", "rnf")
             if any(k in r for r in rows)]
    kinds += sorted({k for r in rows for k in r} - set(kinds) - {"perturbation", "channel", "reference",
                                                                 "oracle_rmse"})
    head = "| plant | channel | reference | oracle RMSE | " + " | ".join(f"{k} / oracle" for k in kinds) + " |"
    lines = [head, "|" + "---|" * (head.count("|") - 1)]
    for r in rows:
        scale, unit = table_unit(r["channel"])
        ratios = " | ".join(_ratio(r[k]) if k in r else "–" for k in kinds)
        lines.append(f"| {r['perturbation']} | {r['channel']} | {r['reference']} | "
                     f"{r['oracle_rmse'] * scale:.3f} {unit} | {ratios} |")
    return "\n".join(lines)
