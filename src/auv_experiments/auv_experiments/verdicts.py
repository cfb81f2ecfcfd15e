"""What the summary's cells say: every controller against the best one per cell
(:func:`comparison`), and the paper's claims judged per source (:func:`claims`).

A verdict is worked from the cells' own numbers only; a cell with an incomplete record is
named as such, never read as "diverged" or as a claim that does not hold.
"""

from __future__ import annotations

import math
from collections import defaultdict
from collections.abc import Callable, Iterable, Sequence

from auv_experiments.summary import channel_rank, kind_key, row_source
from auv_experiments.tables import table_unit
from auv_rnf_controller import kinds as kind_table

OPEN_LOOP, PAPER, SUBJECT = (kind_table.with_role(r) for r in ("open-loop", "paper", "subject"))
"""The kinds the paper's claims are about: the fins held still, the paper's PID, the controller under study."""
CLAIMS = tuple((name, kind_table.installed()[name].claim) for name in (OPEN_LOOP, PAPER, SUBJECT)) + (
    ("robust", "\"superior performance in adapting to large random disturbances such as underwater flow\""),)
"""The paper's claims the summary judges: a key (a controller, or ``robust``) and the claim's text (a
controller's is the one its kind declares)."""


def by_source(cells: Iterable[dict]) -> dict[str, dict[tuple[str, str], dict[str, dict]]]:
    """source → (channel, reference) → controller → cell, in the tables' order."""
    out: dict[str, dict[tuple[str, str], dict[str, dict]]] = {}
    for c in cells:
        out.setdefault(c["source"], {}).setdefault((c["channel"], c["reference"]), {})[c["controller"]] = c
    return out


def cell_status(cell: dict) -> str:
    """``ok``, ``diverged`` (a run left the model's range), ``incomplete`` (a run's record is), ``empty``."""
    if cell["record"] != "complete":
        return "incomplete"
    if not cell["runs"] or math.isnan(cell["rmse_mean"]):
        return "empty"
    return "diverged" if math.isinf(cell["rmse_mean"]) else "ok"


def comparison(cells: Iterable[dict]) -> list[dict]:
    """Every cell's mean RMSE over the best (lowest) complete, finite one of its source, channel and
    reference; ``status`` says why a cell has no ratio (``ratio`` NaN then)."""
    out = []
    for src, groups in by_source(cells).items():
        for (ch, ref), kinds in groups.items():
            best = min((c["rmse_mean"] for c in kinds.values() if cell_status(c) == "ok"), default=math.nan)
            for kind, c in kinds.items():
                status = cell_status(c)
                ratio = math.nan
                if status == "ok":
                    ratio = c["rmse_mean"] / best if best > 0 else (1.0 if c["rmse_mean"] == 0 else math.nan)
                out.append({"source": src, "channel": ch, "reference": ref, "controller": kind, "status": status,
                            "ratio": ratio, "note": c["record"] if status == "incomplete" else status})
    return out


def _span(values: Sequence[float], fmt: str = ".3g") -> str:
    lo, hi = min(values), max(values)
    return f"{lo:{fmt}}" if f"{lo:{fmt}}" == f"{hi:{fmt}}" else f"{lo:{fmt}}–{hi:{fmt}}"


def _channels(groups: dict) -> list[str]:
    return sorted({ch for ch, _ in groups}, key=channel_rank)


def _kind_cells(groups: dict, channel: str, kind: str) -> list[dict]:
    return [kinds[kind] for (ch, _), kinds in groups.items() if ch == channel and kind in kinds]


def _kind_on_channel(cs: Sequence[dict]) -> str:
    """Stable, tracking, diverged n/N, the RMSE range over the references, and what is incomplete."""
    scale, unit = table_unit(cs[0]["channel"])
    n = sum(c["runs"] for c in cs)
    parts = [f"stable {sum(c['stable'] for c in cs)}/{n}", f"tracking {sum(c['tracking'] for c in cs)}/{n}"]
    diverged = sum(c["diverged"] for c in cs)
    if diverged:
        parts.append(f"diverged {diverged}/{n}")
    finite = [c["rmse_mean"] * scale for c in cs if cell_status(c) == "ok"]
    if finite:
        parts.append(f"mean RMSE {_span(finite)} {unit}")
    parts += [f"{c['reference']}: {c['record']}" for c in cs if c["record"] != "complete"]
    return f"{cs[0]['channel']}: " + ", ".join(parts)


def _verdict(states: dict[str, str], what: str = "") -> str:
    """From channel → state: ``holds on yaw, depth; not on rudder; incomplete record on pitch``, or with
    ``what``: ``beats the Table 3 PID: on yaw, depth; not on rudder``."""
    first = f"{what}: on" if what else "holds on"
    out = [f"{label} {', '.join(ch for ch, s in states.items() if s == state)}"
           for state, label in (("holds", first), ("not", "not on"), ("incomplete", "incomplete record on"))
           if state in states.values()]
    if what and out and not out[0].startswith(what):
        out[0] = f"{what}: {out[0]}"
    return "; ".join(out)


def _claim_kind(groups: dict, kind: str, holds: Callable[[int, int, int], bool]) -> tuple[str, str]:
    """(verdict, details) of a claim about one controller: per channel, ``holds(stable, tracking, n)``."""
    states, details = {}, []
    for ch in _channels(groups):
        cs = _kind_cells(groups, ch, kind)
        if not cs:
            continue
        details.append(_kind_on_channel(cs))
        n = sum(c["runs"] for c in cs)
        if any(c["record"] != "complete" for c in cs):
            states[ch] = "incomplete"
        else:
            states[ch] = "holds" if n and holds(sum(c["stable"] for c in cs), sum(c["tracking"] for c in cs), n) \
                else "not"
    if not states:
        return f"not run (no {kind} runs)", ""
    return _verdict(states), "; ".join(details)


def rnf_ratio(rnf: dict, base: dict) -> float | str:
    """The RNF's mean RMSE over a baseline's in one cell; a word where either has no finite result."""
    for c, who in ((rnf, f"{SUBJECT.upper()} "), (base, "")):
        if c["record"] != "complete":
            return f"{who}{c['record']}"
    a, b = rnf["rmse_mean"], base["rmse_mean"]
    if math.isinf(a):
        return "both diverged" if math.isinf(b) else f"{SUBJECT.upper()} diverged"
    if math.isinf(b):
        return "baseline diverged"
    return a / b if b > 0 else "n/a"


def _rnf_against(groups: dict, channel: str, base: str) -> tuple[str, str] | None:
    """(details, state) of the RNF against one baseline on a channel over its references."""
    pairs = [kinds for (ch, _), kinds in groups.items() if ch == channel and SUBJECT in kinds and base in kinds]
    if not pairs:
        return None
    ratios = [rnf_ratio(k[SUBJECT], k[base]) for k in pairs]
    numbers = [r for r in ratios if isinstance(r, float)]
    words = sorted({r for r in ratios if isinstance(r, str)})
    text = ", ".join(([_span(numbers)] if numbers else []) + words)
    if any("incomplete record" in w for w in words):
        state = "incomplete"
    else:
        state = "holds" if all(isinstance(r, float) and r < 1 or r == "baseline diverged" for r in ratios) else "not"
    return f"{SUBJECT}/{base} {text}", state


def _claim_rnf(groups: dict) -> tuple[str, str]:
    """The RNF against the paper's PID and every other controller, per channel."""
    kinds = sorted({k for g in groups.values() for k in g} - {SUBJECT, OPEN_LOOP}, key=kind_key)
    paper_pid, every, details = {}, {}, []
    for ch in _channels(groups):
        cs = _kind_cells(groups, ch, SUBJECT)
        if not cs:
            continue
        n = sum(c["runs"] for c in cs)
        parts = [f"tracking {sum(c['tracking'] for c in cs)}/{n}"]
        states = []
        for base in kinds:
            got = _rnf_against(groups, ch, base)
            if got:
                parts.append(got[0])
                states.append(got[1])
                if base == PAPER:
                    paper_pid[ch] = got[1]
        if states:
            every[ch] = "incomplete" if "incomplete" in states else ("holds" if set(states) == {"holds"} else "not")
        details.append(f"{ch}: {SUBJECT.upper()} " + ", ".join(parts))
    if not details:
        return f"not run (no {SUBJECT} runs)", ""
    verdict = [v for v in (_verdict(paper_pid, "beats the Table 3 PID"),
                           _verdict(every, "beats every other controller of this run")) if v]
    return "; ".join(verdict) or "no baseline to compare with", "; ".join(details)


def _claim_robust(groups: dict, rows: Sequence[dict], source: str) -> tuple[str, str]:
    """Stable runs per controller over every cell of the source (its plants and disturbances)."""
    per: dict[str, list[dict]] = defaultdict(list)
    for kinds in groups.values():
        for kind, c in kinds.items():
            per[kind].append(c)
    counts = {k: (sum(c["stable"] for c in cs), sum(c["runs"] for c in cs),
                  sum(c["record"] != "complete" for c in cs)) for k, cs in per.items()}
    order = sorted(counts, key=kind_key)
    details = ", ".join(f"{k} {s}/{n}" + (f" (incomplete record in {i} of {len(per[k])} cells)" if i else "")
                        for k, (s, n, i) in ((k, counts[k]) for k in order))
    plants = sorted({str(r.get("perturbation", "nominal")) for r in rows if row_source(r) == source})
    details = f"stable runs: {details}; plants: {', '.join(plants)}"
    if plants == ["nominal"]:
        details += " (plant error is the adaptivity study's: auv simulate --suite adaptivity)"
    if SUBJECT not in counts:
        return f"not run (no {SUBJECT} runs)", details
    s, n, incomplete = counts[SUBJECT]
    name = SUBJECT.upper()
    if incomplete:
        return f"incomplete record on some {name} cells", details
    better = [k for k in order if k != SUBJECT and counts[k][1] and counts[k][0] / counts[k][1] > s / max(n, 1)]
    head = f"the {name} is stable on every run" if s == n else f"the {name} is not stable on {n - s} of {n} runs"
    return head + (f"; more often stable: {', '.join(better)}" if better else "; no controller is stable more often"), \
        details


def _never_stable(stable: int, tracking: int, n: int) -> bool:
    return stable == 0


def _stable_not_tracking(stable: int, tracking: int, n: int) -> bool:
    return stable == n and tracking == 0


def claims(cells: Sequence[dict], rows: Sequence[dict]) -> list[dict]:
    """One entry per paper claim: its text and, per source, (verdict, details) from this run's cells."""
    sources = by_source(cells)
    out = []
    for key, text in CLAIMS:
        found = {}
        for src, groups in sources.items():
            if key == SUBJECT:
                found[src] = _claim_rnf(groups)
            elif key == "robust":
                found[src] = _claim_robust(groups, rows, src)
            else:
                found[src] = _claim_kind(groups, key, _never_stable if key == OPEN_LOOP else _stable_not_tracking)
        out.append({"claim": text, "found": found})
    return out
