"""The summary tables' one formatter and the table helpers every table of the package uses.

:func:`table_cells` writes the columns of every summary table (the report's, the suite's
text and markdown tables, docs/results.md's); :func:`md_table` and :func:`text_table` lay
them out. A leaf: it imports nothing of the package, so every module may use it.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence


def display_unit(channel: str) -> tuple[float, str]:
    """(scale from SI, unit name) a channel's values are shown in: metres for depth, degrees else."""
    return (1.0, "m") if channel == "depth" else (180.0 / math.pi, "deg")


def table_unit(channel: str) -> tuple[float, str]:
    """:func:`display_unit` as the tables write it (° for degrees)."""
    scale, unit = display_unit(channel)
    return scale, "°" if unit == "deg" else unit


TABLE_HEAD = ("source", "channel", "reference", "controller", "record", "stable", "tracking", "scored",
              "RMSE mean", "RMSE worst", "RMSE measured", "unit", "fin rate °/s", "sat %")
SUITE_HEAD = ("channel", "reference", "controller", "stable", "tracking", "RMSE mean", "RMSE worst",
              "RMSE measured", "unit", "fin rate °/s", "sat %")
"""The suite's columns (docs/results.md); *record* joins them where a run's record is incomplete."""
TEXT_COLUMNS = {"source", "channel", "reference", "controller", "record", "scored", "unit"}


def table_cells(cells: Iterable[dict], head: Sequence[str] = TABLE_HEAD) -> list[list[str]]:
    """The one formatter of every summary table (report, suite, docs): the columns of ``head``,
    RMSE in ° (angles) or m (depth), fin rate in °/s, saturation in %."""
    out = []
    for c in cells:
        scale, unit = table_unit(c["channel"])
        text = {"source": c["source"], "channel": c["channel"], "reference": c["reference"],
                "controller": c["controller"], "record": c["record"], "stable": f"{c['stable']}/{c['runs']}",
                "tracking": f"{c['tracking']}/{c['runs']}", "scored": c["scored_output"] or "n/a",
                "RMSE mean": _fmt(c["rmse_mean"] * scale), "RMSE worst": _fmt(c["rmse_worst"] * scale),
                "RMSE measured": _fmt(c["rmse_measured_mean"] * scale), "unit": unit,
                "fin rate °/s": _fmt(math.degrees(c["fin_rate_rms"]), 1), "sat %": _fmt(100 * c["saturation"], 1)}
        out.append([text[h] for h in head])
    return out


def suite_head(cells: Sequence[dict]) -> tuple[str, ...]:
    """:data:`SUITE_HEAD`, with *record* after the controller when some cell's record is incomplete."""
    if all(c["record"] == "complete" for c in cells):
        return SUITE_HEAD
    return SUITE_HEAD[:3] + ("record",) + SUITE_HEAD[3:]


def md_table(head: Sequence[str], rows: Sequence[Sequence[str]]) -> str:
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    return "\n".join(lines + ["| " + " | ".join(r) + " |" for r in rows])


def text_table(head: Sequence[str], rows: Sequence[Sequence[str]]) -> str:
    """Fixed-width columns for a terminal: names left-aligned, numbers right-aligned."""
    widths = [max(len(x) for x in col) for col in zip(head, *rows, strict=True)]

    def line(cells: Sequence[str]) -> str:
        return "  ".join(c.ljust(w) if h in TEXT_COLUMNS else c.rjust(w)
                         for c, w, h in zip(cells, widths, head, strict=True)).rstrip()

    return "\n".join([line(head)] + [line(r) for r in rows])


def md_rows(table: str) -> tuple[list[str], list[list[str]]]:
    """(head, rows) of a markdown table as :func:`md_table` and :mod:`auv_experiments.study` write them."""
    lines = [[c.strip() for c in line.strip().strip("|").split("|")] for line in table.splitlines()
             if line.startswith("|")]
    return lines[0], lines[2:]


def _fmt(v: float, digits: int = 3) -> str:
    if math.isinf(v):
        return "diverged"
    return "n/a" if math.isnan(v) else f"{v:.{digits}f}"
