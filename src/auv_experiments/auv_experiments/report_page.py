"""What both of the report's pages show, in the order a reader needs it, and the page as markdown.

The page reads as an engineer reads a test report: what was asked and what was found (the
paper's claims beside what these rows measured, :mod:`auv_experiments.verdicts`), one
picture of every controller's RMSE against the best one per cell, the figures, then the raw
data: a table per source. Every number comes from the rows; a cell with an incomplete
record says so, never "diverged". :mod:`auv_experiments.report_html` writes the same page
as HTML.
"""

from __future__ import annotations

import math
from collections import defaultdict
from collections.abc import Callable, Sequence
from functools import partial
from pathlib import Path

from auv_experiments import study
from auv_experiments.summary import as_float, channel_rank, complete, kind_key, row_source, source_label, summarise
from auv_experiments.tables import TABLE_HEAD, md_table, table_cells
from auv_experiments.verdicts import claims

LEGEND = ("RMSE after the settling time, of the output named under *scored*: *true* is the noise-free "
          "output (sim/true_state), *measured* what the sensors said (a bag without the true state); "
          "*RMSE measured* beside it. *diverged*: the run left the linear model's range (RMSE infinite). "
          "*Stable*: bounded error, inside the linear range, no saturation-driven growth; *tracking*: stable "
          "with an RMSE under a fifth of the reference's own spread (docs/metrics.md). *record*: *complete*, "
          "or *incomplete record (N samples missing)* for a run whose bag lacks samples of the steps it ran "
          "(a recorder that lost messages, a corrupt chunk): such a run is no result, neither stable nor "
          "diverged, and stays out of the numbers (n/N count the complete runs only).")
ASKED = ("The paper (Figures 6–12) compares, per channel (rudder, yaw, pitch, depth) and reference (sine, "
         "random), the uncontrolled vehicle, a Ziegler–Nichols PID (Table 3) and its RNF under random currents "
         "and moments. This run asks the same of each controller it ran, beside baselines tuned on seeds "
         "disjoint from the evaluation seeds and the MPC oracle (the best achievable). Every number below is "
         "computed from this run's rows (metrics.json); a cell with an incomplete record says so.")
COMPARISON_LEGEND = ("Each column is one channel and reference of one source; each square is a controller's "
                     "mean RMSE over the best mean RMSE in its column (1 is the best; log colour scale). "
                     "*diverged*: a run of that controller left the linear model's range; *incomplete*: a run's "
                     "record is incomplete, so the cell has no result.")
NO_FIGURES = "No figures: the figures are drawn from recorded runs (their series), and this report has none."
RUDDER_NOTE = " On the rudder the oracle's error is at the level of rounding, so the ratios there are huge; read the tables."


def _names(rows: Sequence[dict], key: str, order: Callable = str) -> str:
    """The distinct values of ``key`` in ``rows``, sorted by ``order``, as a comma list."""
    return ", ".join(str(v) for v in sorted({r[key] for r in rows if key in r}, key=order))


def what_was_run(rows: Sequence[dict]) -> list[str]:
    """One line per source: how many runs of which channels, references, controllers, seeds, lengths."""
    per: dict[str, list[dict]] = defaultdict(list)
    for r in rows:
        per[row_source(r)].append(r)
    out = []
    for src in sorted(per):
        rs = per[src]
        names = partial(_names, rs)
        incomplete = sum(not complete(r) for r in rs)
        longest = max((as_float(r.get("duration")) for r in rs if complete(r)), default=math.nan)
        runs = f"{len(rs)} run{'' if len(rs) == 1 else 's'}"
        out.append(f"{source_label(src)}: {runs}; channels {names('channel', channel_rank)}; references "
                   f"{names('reference')}; controllers {names('controller', kind_key)}; seeds {names('seed', int)}"
                   + (f"; up to {longest:g} s each" if math.isfinite(longest) else "")
                   + (f"; {incomplete} with an incomplete record" if incomplete else ""))
    return out


def full_tables(rows: Sequence[dict], cells: Sequence[dict]) -> list[tuple[str, str]]:
    """(title, markdown table) of the raw data: a table per source, then the offline suite's RNF ratio
    and oracle distance tables (:mod:`auv_experiments.study`) where every one of its records is complete."""
    out = []
    for src in sorted({c["source"] for c in cells}):
        mine = [c for c in cells if c["source"] == src]
        out.append((f"{source_label(src)}: every cell", md_table(TABLE_HEAD, table_cells(mine))))
    for src in sorted({row_source(r) for r in rows}):
        mine = [r for r in rows if row_source(r) == src]
        if not all(complete(r) for r in mine):
            continue
        ratio, oracle = study.ratio_rows(mine), study.oracle_rows(mine)
        if any(k.startswith("rnf/") for r in ratio for k in r):
            out.append((f"{source_label(src)}: the RNF against each baseline (mean RMSE ratio; < 1: the RNF is "
                        "better)", study.format_ratios(ratio)))
        if oracle:
            out.append((f"{source_label(src)}: distance from the oracle (mean RMSE over the oracle's)",
                        study.format_oracle(oracle)))
    return out


def claims_table(found: Sequence[dict], sources: Sequence[str]) -> tuple[list[str], list[list[tuple[str, str]]]]:
    """(head, rows of (verdict, details) cells) of the claims table; the first cell is the claim."""
    head = ["the paper claims"] + [f"measured: {source_label(s)}" for s in sources]
    rows = [[(c["claim"], "")] + [c["found"].get(s, ("not run", "")) for s in sources] for c in found]
    return head, rows


class Page:
    """What both pages show, in the order a reader needs it: what was asked and found, the comparison
    picture, the figures, then the full tables."""

    def __init__(self, title: str, rows: Sequence[dict], figures: Sequence[Path], comparison_png: Path | None):
        self.title, self.rows, self.figures, self.comparison_png = title, list(rows), list(figures), comparison_png
        self.cells = summarise(rows)
        self.sources = sorted({c["source"] for c in self.cells})
        self.claims = claims_table(claims(self.cells, self.rows), self.sources)
        self.run = what_was_run(self.rows)
        self.tables = full_tables(self.rows, self.cells)
        rudder_oracle = any((c["channel"], c["controller"]) == ("rudder", study.BOUND) for c in self.cells)
        self.legend = COMPARISON_LEGEND + (RUDDER_NOTE if rudder_oracle else "")


def markdown(page: Page) -> str:
    """The page as report.md: the figures linked from figures/, the comparison beside it."""
    head, rows = page.claims
    lines = [f"# {page.title}", "", "## Summary", "", f"**What was asked.** {ASKED}", "", "**What was run.**", ""]
    lines += [f"- {line}" for line in page.run] + ["", "**What was found.**", ""]
    lines.append(md_table(head, [[f"**{v}**" + (f": {d}" if d else "") for v, d in r] for r in rows]))
    lines += ["", "## Every controller against the best in each cell", ""]
    lines += ([f"![comparison]({page.comparison_png.name})", ""] if page.comparison_png else []) + \
        [page.legend, "", "## Figures per channel and reference", ""]
    lines += [f"![{p.stem}](figures/{p.name})" for p in page.figures] or [NO_FIGURES]
    lines += ["", "## Full tables", "", LEGEND]
    for title, table in page.tables:
        lines += ["", f"### {title}", "", table]
    return "\n".join(lines) + "\n"
