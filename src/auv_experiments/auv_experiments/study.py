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
from collections.abc import Iterable

from auv_experiments.scenario import Scenario
from auv_experiments.suite import EVAL_SEEDS, PAPER, REFERENCE_KINDS, scenario_for
from auv_experiments.tables import table_unit
from auv_rnf_controller import kinds

SUBJECT = kinds.with_role("subject")
"""The kind under study: the ratio tables divide its RMSE by every other's."""
BOUND = kinds.with_role("bound")
"""The best achievable: the distance table divides every other's RMSE by its."""
STUDY_KINDS = tuple(k for k in kinds.select(suite=True) if kinds.installed()[k].role != "open-loop")
"""The adaptivity study's kinds: the default suite's but the open loop."""
PERTURBATIONS = {
    "yaw": ("N_v", "N_r", "N_delta"),
    "pitch": ("M_q", "M_delta"),
    "depth": ("M_q", "M_delta"),
}
FACTORS = (0.7, 1.3)
RATIO_TO = tuple(k for k in STUDY_KINDS if k != SUBJECT)


def perturbation_label(perturb: dict | None) -> str:
    return ",".join(f"{k}x{v:g}" for k, v in sorted((perturb or {}).items())) or "nominal"


def adaptivity_scenarios(kinds=STUDY_KINDS, seeds=EVAL_SEEDS, duration: float = 600.0, vehicle: str = PAPER,
                         channels: Iterable[str] | None = None) -> list[Scenario]:
    """Every perturbed plant of ``channels`` (default all of :data:`PERTURBATIONS`) × reference × kind × seed,
    on ``vehicle`` (a shipped name or a folder: its designs, its suite disturbance)."""
    out = []
    for channel in (PERTURBATIONS if channels is None else channels):
        for coef in PERTURBATIONS[channel]:
            for factor in FACTORS:
                for ref in REFERENCE_KINDS:
                    for kind in kinds:
                        for seed in seeds:
                            out.append(scenario_for(channel, ref, {"kind": kind}, seed, {coef: factor}, duration,
                                                    vehicle))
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
        rnf = by_kind.get(SUBJECT)
        if not rnf:
            continue
        mean = {k: sum(x["rmse"] for x in v) / len(v) for k, v in by_kind.items()}
        row = {"perturbation": pert, "channel": ch, "reference": ref,
               f"{SUBJECT}_stable": f"{sum(bool(x['stable']) for x in rnf)}/{len(rnf)}",
               f"{SUBJECT}_fin_rate_deg_s": math.degrees(sum(x["fin_rate_rms"] for x in rnf) / len(rnf)),
               f"{SUBJECT}_saturation_pct": 100 * sum(x["saturation_fraction"] for x in rnf) / len(rnf),
               f"{SUBJECT}_fallback_pct": 100 * sum(x.get("fallback_steps", 0) / _steps(x) for x in rnf) / len(rnf)}
        for k in RATIO_TO:
            if k in mean:
                row[f"{SUBJECT}/{k}"] = _divide(mean[SUBJECT], mean[k])
        out.append(row)
    return out


def _steps(row: dict) -> int:
    """Control steps of a run (older rows lack ``steps``: derive it from the duration at 0.05 s)."""
    return max(int(row.get("steps") or round(row["duration"] / 0.05) + 1), 1)


def _divide(rnf: float, base: float) -> float | str:
    """RNF mean RMSE over the baseline's; a word where either diverged on some seed."""
    if math.isinf(rnf):
        return "both diverged" if math.isinf(base) else f"{SUBJECT.upper()} diverged"
    if math.isinf(base):
        return "baseline diverged"
    return rnf / base if base > 0 else math.nan


def _ratio(v: float | str) -> str:
    return v if isinstance(v, str) else f"{v:.2f}"


def format_ratios(rows: list[dict]) -> str:
    """A markdown table of :func:`ratio_rows`; "0 (base diverged)" where the baseline diverged on a seed."""
    cols = [c for c in (f"{SUBJECT}/{k}" for k in RATIO_TO) if any(c in r for r in rows)]
    name = SUBJECT.upper()
    head = f"| plant | channel | reference | {name} stable | " + " | ".join(cols) + \
        f" | {name} fin rate °/s | {name} sat % | {name} fallback % |"
    lines = [head, "|" + "---|" * (head.count("|") - 1)]
    for r in rows:
        ratios = " | ".join(_ratio(r[c]) if c in r else "–" for c in cols)
        s = [r[f"{SUBJECT}_{key}"] for key in ("stable", "fin_rate_deg_s", "saturation_pct", "fallback_pct")]
        lines.append(f"| {r['perturbation']} | {r['channel']} | {r['reference']} | {s[0]} | {ratios} | "
                     f"{s[1]:.1f} | {s[2]:.1f} | {s[3]:.1f} |")
    return "\n".join(lines)


def oracle_rows(rows: list[dict]) -> list[dict]:
    """Per (perturbation, channel, reference): every controller's mean RMSE over the oracle's.

    1.0 is the best achievable; a word where a controller diverged on some seed. Cells
    without an oracle run are left out.
    """
    cells = _by_cell_and_kind(rows)
    out = []
    for (pert, ch, ref), by_kind in sorted(cells.items()):
        if BOUND not in by_kind:
            continue
        mean = {k: sum(x["rmse"] for x in v) / len(v) for k, v in by_kind.items()}
        row: dict = {"perturbation": pert, "channel": ch, "reference": ref, f"{BOUND}_rmse": mean[BOUND]}
        for k in mean:
            if k != BOUND:
                row[k] = "diverged" if math.isinf(mean[k]) else _divide(mean[k], mean[BOUND])
        out.append(row)
    return out


def format_oracle(rows: list[dict]) -> str:
    """A markdown table of :func:`oracle_rows`: each controller's distance from the oracle."""
    shown = [k for k in kinds.table_order() if k != BOUND and any(k in r for r in rows)]
    shown += sorted({k for r in rows for k in r} - set(shown) - {"perturbation", "channel", "reference",
                                                                 f"{BOUND}_rmse"})
    head = f"| plant | channel | reference | {BOUND} RMSE | " + " | ".join(f"{k} / {BOUND}" for k in shown) + " |"
    lines = [head, "|" + "---|" * (head.count("|") - 1)]
    for r in rows:
        scale, unit = table_unit(r["channel"])
        ratios = " | ".join(_ratio(r[k]) if k in r else "–" for k in shown)
        lines.append(f"| {r['perturbation']} | {r['channel']} | {r['reference']} | "
                     f"{r[f'{BOUND}_rmse'] * scale:.3f} {unit} | {ratios} |")
    return "\n".join(lines)
