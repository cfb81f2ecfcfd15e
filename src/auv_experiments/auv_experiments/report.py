"""``auv report``: a test report of recorded runs, read top-down, as markdown and one self-contained HTML page.

A run directory is what ``auv launch SCN --out RUN --record RUN/bag`` writes: the series
and metrics are rebuilt from the bag (:mod:`auv_experiments.bag_series`), never taken from
the plant's own files, so the report shows what went over the wire. Rows from elsewhere
(the offline suite) join the tables and metrics.json, marked by their ``source``.

The page reads as an engineer reads a test report: what was asked and what was found (the
paper's claims beside what these rows measured), one picture of every controller's RMSE
against the best one per cell (:func:`comparison`), the figures (one per channel ×
reference, a panel per controller, the lowest seed of each; one per vehicle-mode mission),
then the raw data: a table per source, sortable in the browser by an inline script. Every
number comes from the rows; a cell with an incomplete record says so, never "diverged".
Every summary table is formatted by :func:`auv_experiments.tables.table_cells`; :func:`regenerate_docs` rewrites the
generated tables of docs/results.md and the README's figure from a run.
"""

from __future__ import annotations

import base64
import html
import json
import math
import re
from collections import defaultdict
from collections.abc import Callable, Sequence
from functools import partial
from pathlib import Path

from auv_experiments.figures import comparison_figure, draw_figures
from auv_experiments.recorded_runs import load_run, metrics_row
from auv_experiments.summary import (
    as_float,
    channel_rank,
    complete,
    kind_key,
    row_source,
    source_label,
    summarise,
)
from auv_experiments.tables import TABLE_HEAD, md_rows, md_table, table_cells
from auv_experiments.verdicts import claims, comparison

LEGEND = ("RMSE after the settling time, of the output named under *scored*: *true* is the noise-free "
          "output (sim/true_state), *measured* what the sensors said (a bag without the true state); "
          "*RMSE measured* beside it. *diverged*: the run left the linear model's range (RMSE infinite). "
          "*Stable*: bounded error, inside the linear range, no saturation-driven growth; *tracking*: stable "
          "with an RMSE under a fifth of the reference's own spread (docs/metrics.md). *record*: *complete*, "
          "or *incomplete record (N samples missing)* for a run whose bag lacks samples of the steps it ran "
          "(a recorder that lost messages, a corrupt chunk): such a run is no result, neither stable nor "
          "diverged, and stays out of the numbers (n/N count the complete runs only).")

# ---- the summary: what was asked, what was found ----------------------------------------------------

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


# ---- the pages --------------------------------------------------------------------------------------

def full_tables(rows: Sequence[dict], cells: Sequence[dict]) -> list[tuple[str, str]]:
    """(title, markdown table) of the raw data: a table per source, then the offline suite's RNF ratio
    and oracle distance tables (:mod:`auv_experiments.study`) where every one of its records is complete."""
    from auv_experiments import study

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
        rudder_oracle = any((c["channel"], c["controller"]) == ("rudder", "oracle") for c in self.cells)
        self.legend = COMPARISON_LEGEND + (RUDDER_NOTE if rudder_oracle else "")


def markdown(page: Page) -> str:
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


SORT_SCRIPT = """
function sortKey(s) {
  s = s.trim();
  if (s === 'diverged') return [0, Infinity];
  var m = /^[\\u00d7]?(-?[0-9.]+(?:e[-+]?[0-9]+)?)(?:\\/([0-9]+))?/.exec(s);
  if (m) return [0, m[2] ? parseFloat(m[1]) / Math.max(parseFloat(m[2]), 1) : parseFloat(m[1])];
  return [1, s];
}
function compareKeys(a, b) {
  if (a[0] !== b[0]) return a[0] - b[0];
  if (a[0] === 1) return a[1].localeCompare(b[1]);
  return a[1] === b[1] ? 0 : (a[1] < b[1] ? -1 : 1);
}
document.querySelectorAll('table.sortable').forEach(function (table) {
  var heads = table.tHead.rows[0].cells;
  Array.prototype.forEach.call(heads, function (th, i) {
    th.title = 'click to sort';
    th.addEventListener('click', function () {
      var up = th.getAttribute('aria-sort') !== 'ascending';
      Array.prototype.forEach.call(heads, function (h) { h.removeAttribute('aria-sort'); });
      th.setAttribute('aria-sort', up ? 'ascending' : 'descending');
      var body = table.tBodies[0], rows = Array.prototype.slice.call(body.rows);
      rows.sort(function (a, b) {
        return compareKeys(sortKey(a.cells[i].textContent), sortKey(b.cells[i].textContent)) * (up ? 1 : -1);
      });
      rows.forEach(function (r) { body.appendChild(r); });
    });
  });
});
"""
STYLE = ("body{font-family:sans-serif;margin:2em;max-width:110em}table{border-collapse:collapse;margin:1em 0}"
         "td,th{border:1px solid #bbb;padding:2px 8px;text-align:right;vertical-align:top}th{background:#eee}"
         "table.claims td,table.claims th{text-align:left}table.sortable th{cursor:pointer}"
         "th[aria-sort=ascending]::after{content:' \\25B2'}th[aria-sort=descending]::after{content:' \\25BC'}"
         "img{max-width:100%}figure{margin:1.5em 0}")


def _prose(text: str) -> str:
    """Markdown prose as HTML: escaped, *emphasis* in italics."""
    return re.sub(r"\*([^*]+)\*", r"<i>\1</i>", html.escape(text))


def _img(path: Path, alt: str) -> str:
    return (f'<img alt="{html.escape(alt)}" src="data:image/png;base64,'
            f'{base64.b64encode(path.read_bytes()).decode()}">')


def _html_table(head: Sequence[str], rows: Sequence[Sequence[str]], cls: str) -> str:
    esc = html.escape
    return (f"<table class='{cls}'><thead><tr>" + "".join(f"<th>{esc(h)}</th>" for h in head) + "</tr></thead>\n"
            "<tbody>" + "\n".join("<tr>" + "".join(f"<td>{esc(c)}</td>" for c in r) + "</tr>" for r in rows)
            + "</tbody></table>")


def html_page(page: Page) -> str:
    """One file with everything in it: the PNGs as base64 data URIs, the sorting script inline."""
    esc = html.escape
    head, rows = page.claims
    claims_html = ("<table class='claims'><thead><tr>" + "".join(f"<th>{esc(h)}</th>" for h in head)
                   + "</tr></thead><tbody>" + "".join(
                       "<tr>" + "".join(f"<td><b>{esc(v)}</b>" + (f"<br>{esc(d)}" if d else "") + "</td>"
                                        for v, d in r) + "</tr>" for r in rows) + "</tbody></table>")
    picture = (f"<figure id='comparison'>{_img(page.comparison_png, 'comparison')}"
               f"<figcaption>{_prose(page.legend)}</figcaption></figure>" if page.comparison_png
               else f"<p id='comparison'>{_prose(page.legend)} (no runs)</p>")
    figs = "\n".join(f"<figure>{_img(p, p.stem)}<figcaption>{esc(p.stem)}</figcaption></figure>"
                     for p in page.figures) or f"<p>{esc(NO_FIGURES)}</p>"
    tables = "\n".join(f"<h3>{esc(t)}</h3>\n" + _html_table(*md_rows(table), "full sortable")
                       for t, table in page.tables)
    run = "".join(f"<li>{esc(line)}</li>" for line in page.run)
    return (f"<!DOCTYPE html>\n<html><head><meta charset='utf-8'><title>{esc(page.title)}</title>"
            f"<style>{STYLE}</style></head><body><h1>{esc(page.title)}</h1>\n"
            f"<section id='summary'><h2>Summary</h2><p><b>What was asked.</b> {esc(ASKED)}</p>"
            f"<p><b>What was run.</b></p><ul>{run}</ul><p><b>What was found.</b></p>{claims_html}</section>\n"
            f"<section id='comparison-section'><h2>Every controller against the best in each cell</h2>{picture}"
            f"</section>\n<section id='figures'><h2>Figures per channel and reference</h2>\n{figs}</section>\n"
            f"<section id='tables'><h2>Full tables</h2><p>{_prose(LEGEND)}</p>\n{tables}</section>\n"
            f"<script>{SORT_SCRIPT}</script></body></html>\n")


def write_report(out: Path, runs: Sequence[dict], extra_rows: Sequence[dict] = (),
                 title: str = "AUV control: recorded runs") -> dict[str, Path]:
    """metrics.json, report.md, report.html, comparison.png and figures/*.png of ``runs`` (+ ``extra_rows``)
    into ``out``."""
    out.mkdir(parents=True, exist_ok=True)
    rows = [metrics_row(r) for r in runs] + list(extra_rows)
    (out / "metrics.json").write_text(json.dumps(rows, indent=1, default=float))
    figures = draw_figures(runs, out / "figures")
    entries = comparison(summarise(rows))
    picture = comparison_figure(entries, out / "comparison.png", source_label) if entries else None
    page = Page(title, rows, figures, picture)
    (out / "report.md").write_text(markdown(page))
    (out / "report.html").write_text(html_page(page))
    return {"metrics": out / "metrics.json", "markdown": out / "report.md", "html": out / "report.html"}


def report(paths: Sequence[Path], out: Path, ns: str = "/auv") -> dict[str, Path]:
    """``auv report``: load every run, then write the report."""
    return write_report(out, [run for p in paths for run in load_run(Path(p), ns)])
