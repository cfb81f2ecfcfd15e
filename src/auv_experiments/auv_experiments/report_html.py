"""The report's page as one self-contained HTML file: the PNGs as base64 data URIs, the full
tables sortable in the browser by an inline script; nothing is fetched."""

from __future__ import annotations

import base64
import html
import re
from collections.abc import Sequence
from pathlib import Path

from auv_experiments.report_page import ASKED, LEGEND, NO_FIGURES, Page
from auv_experiments.tables import md_rows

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
