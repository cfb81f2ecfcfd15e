"""The summary of rows: their cells (source × channel × reference × controller), and the order
every table and figure shows them in.

A row's source carries its vehicle unless that is the paper set, so one vehicle's cells never
mix with another's. A row with an incomplete record is counted apart and stays out of the
numbers (:func:`complete`).
"""

from __future__ import annotations

import math
from collections import defaultdict
from collections.abc import Iterable, Sequence

from auv_rnf_controller import kinds

CHANNEL_ORDER = ("rudder", "yaw", "pitch", "depth")

VEHICLE_SEP = " · "
"""Between a row's source and its vehicle (another vehicle's runs are a source of their own)."""
SOURCE_LABELS = {"graph": "graph runs (from the bags)", "offline": "offline suite"}


def row_source(r: dict) -> str:
    """A row's source, with its vehicle unless that is the paper set: one vehicle's cells never
    mix with another's."""
    src, vehicle = r.get("source", ""), r.get("vehicle_set")
    return src if not vehicle or vehicle == "paper" else f"{src}{VEHICLE_SEP}{vehicle}"


def source_label(source: str) -> str:
    """A source as the page names it: ``offline · remus100`` is ``offline suite, remus100``."""
    base, _, vehicle = source.partition(VEHICLE_SEP)
    label = SOURCE_LABELS.get(base, base or "runs")
    return f"{label}, {vehicle}" if vehicle else label


def panel_order() -> tuple[str, ...]:
    """The panels of the paper's comparison picture, in table order (the kinds that declare ``panel``)."""
    return tuple(k for k in kinds.table_order() if kinds.installed()[k].panel)


def panel_key(kind: str, order: Sequence[str] | None = None) -> tuple[int, str]:
    """Sort key of a controller: ``order``'s kinds (default the panels) first, in its order, then any other by name."""
    order = panel_order() if order is None else order
    return (order.index(kind), "") if kind in order else (len(order), kind)


def kind_key(kind: str) -> tuple[int, str]:
    """Sort key of a controller in rows of tables and figures: the table's order (kinds.table_order)."""
    return panel_key(kind, kinds.table_order())


def channel_rank(channel: str) -> int:
    return CHANNEL_ORDER.index(channel) if channel in CHANNEL_ORDER else len(CHANNEL_ORDER)


def complete(row: dict) -> bool:
    """A row whose numbers are a run's result: an offline run, or a graph run with a complete bag."""
    return row.get("record", "complete") == "complete"


def summarise(rows: Iterable[dict]) -> list[dict]:
    """Per source, channel, reference, controller: runs, stable and tracking n/N, mean and worst RMSE
    of the true output, mean RMSE of the measured one, fin rate, saturation, over the runs with a
    complete record; those without one are counted apart, with what their bags lack."""
    cells: dict[tuple, list[dict]] = defaultdict(list)
    for r in rows:
        cells[(row_source(r), r["channel"], r["reference"], r["controller"])].append(r)
    out = []
    for (src, ch, ref, kind), rs in cells.items():
        done = [r for r in rs if complete(r)]
        out.append({"source": src, "channel": ch, "reference": ref, "controller": kind, "runs": len(done),
                    "record": record_note([r for r in rs if not complete(r)]), **_stats(done)})
    return sorted(out, key=lambda c: (c["source"], channel_rank(c["channel"]), c["reference"],
                                      panel_key(c["controller"])))


def record_note(incomplete: Sequence[dict]) -> str:
    """``complete``, the one incomplete run's record (``incomplete record (21 samples missing)``),
    or how many are incomplete and what they lack."""
    if not incomplete:
        return "complete"
    if len(incomplete) == 1:
        return str(incomplete[0]["record"])
    missing = sum(int(r.get("missing_samples") or 0) for r in incomplete)
    return f"{len(incomplete)} incomplete records" + (f" ({missing} samples missing)" if missing else "")


def _stats(rs: Sequence[dict]) -> dict:
    """The table's numbers over runs with a result (NaN, shown as n/a, when there is none)."""
    def mean(key: str) -> float:
        return sum(as_float(r.get(key)) for r in rs) / len(rs) if rs else math.nan

    rmse = [as_float(r.get("rmse")) for r in rs]
    return {"stable": sum(bool(r.get("stable")) for r in rs), "tracking": sum(bool(r.get("tracking")) for r in rs),
            "diverged": sum(math.isinf(v) for v in rmse),
            "rmse_mean": mean("rmse"), "rmse_worst": max(rmse, default=math.nan),
            "rmse_measured_mean": mean("rmse_measured"),
            "scored_output": "/".join(sorted({str(r.get("scored_output", "true")) for r in rs})),
            "fin_rate_rms": mean("fin_rate_rms"), "saturation": mean("saturation_fraction")}


def as_float(v: object) -> float:
    """A metric as a float; a missing one (None in JSON) is NaN."""
    return math.nan if v is None else float(v)

