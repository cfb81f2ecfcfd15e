"""``auv report``: a test report of recorded runs, read top-down, as markdown and one self-contained HTML page.

The runs' series and metrics are rebuilt from their bags (:mod:`auv_experiments.recorded_runs`);
rows from elsewhere (the offline suite) join the tables and metrics.json, marked by their
``source``. What the page shows is :class:`auv_experiments.report_page.Page`, its markdown
and HTML are :func:`~auv_experiments.report_page.markdown` and
:func:`~auv_experiments.report_html.html_page`; ``auv report --docs`` is
:mod:`auv_experiments.docs_tables`.
"""

from __future__ import annotations

import json
from collections.abc import Sequence
from pathlib import Path

from auv_experiments.figures import comparison_figure, draw_figures
from auv_experiments.recorded_runs import load_run, metrics_row
from auv_experiments.report_html import html_page
from auv_experiments.report_page import Page, markdown
from auv_experiments.summary import source_label, summarise
from auv_experiments.verdicts import comparison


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
