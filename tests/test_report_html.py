"""report.html as a reader opens it: rendered by headless Chromium (Debian's, driven by Playwright).

The report is built from a small real run: yaw runs recorded into bags as the graph's nodes
publish them (tests/test_bag_record.py's writer, one bag with samples left out) beside an
offline suite of two channels. The page must load with no console error, put the summary and
the comparison picture before the first full table, decode every image, sort its tables in
the browser, and say what the rows say. The screenshot (report.png) lands next to report.html.

Chromium is a system package: ``make browser`` (a prerequisite of ``make test``, and .ci/run)
installs it with apt. Without it this test fails, naming the command.
"""

from __future__ import annotations

import json
import math
import os
from pathlib import Path

import matplotlib.image as mpimg
import pytest
from test_bag_record import write_run

from auv_experiments import report, suite
from auv_experiments.closed_loop import run
from auv_experiments.recorded_runs import load_run

pytestmark = pytest.mark.timeout(120)
CHROMIUM = Path(os.environ.get("AUV_CHROMIUM", "/usr/bin/chromium"))
ARGS = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
        "--disable-background-networking", "--disable-component-update", "--disable-sync"]
GRAPH_KINDS = ("none", "pid-table3", "pid-tuned", "rnf")
DROP = {"ref": {5, 50, 51}, "cmd": {7}}  # 4 samples the "recorder" lost in the pid-table3 bag
DURATION = 20.0


@pytest.fixture(scope="module")
def built(tmp_path_factory) -> Path:
    """The report of a small run: graph rows from bags, offline rows from the suite."""
    tmp = tmp_path_factory.mktemp("report")
    runs = []
    for kind in GRAPH_KINDS:
        scn = suite.scenario_for("yaw", "sine", {"kind": kind}, 1, duration=DURATION)
        res = run(scn)
        drop = DROP if kind == "pid-table3" else None
        runs += load_run(write_run(tmp / kind, (scn, res), drop=drop, steps=len(res.series["t"])))
    scns = suite.build_suite(list(suite.BASELINE_KINDS) + ["rnf"], (1, 2), channels=("yaw", "depth"),
                             references=("sine",), duration=DURATION)
    rows = [{"source": "offline", **r} for r in suite.run_many(scns, jobs=1, progress=False)]
    out = tmp / "run"
    report.write_report(out, runs, rows, title="report test")
    return out


@pytest.fixture(scope="module")
def browser():
    if not CHROMIUM.is_file():
        pytest.fail(f"no Chromium at {CHROMIUM}: run `make browser` (apt-get install -y chromium)")
    try:
        from playwright.sync_api import sync_playwright
    except ImportError:
        pytest.fail("Playwright for Python is missing: pip install -r requirements.txt")
    with sync_playwright() as pw:
        b = pw.chromium.launch(executable_path=str(CHROMIUM), args=ARGS)
        yield b
        b.close()


@pytest.fixture(scope="module")
def page(built, browser):
    """The page opened from disk, with every console error and page error it raised."""
    pg = browser.new_page(viewport={"width": 1400, "height": 1000})
    errors: list[str] = []
    pg.on("console", lambda m: errors.append(f"console: {m.text}") if m.type == "error" else None)
    pg.on("pageerror", lambda e: errors.append(f"page error: {e}"))
    requests: list[str] = []
    pg.on("request", lambda r: requests.append(r.url))
    pg.goto((built / "report.html").as_uri(), wait_until="load")
    pg.screenshot(path=str(built / "report.png"), full_page=True)
    yield pg, errors, requests
    pg.close()


def test_the_page_loads_clean_self_contained_and_every_image_decodes(built, page):
    pg, errors, requests = page
    assert errors == []
    assert requests == [(built / "report.html").as_uri()], "the page fetched something besides itself"
    images = pg.eval_on_selector_all("img", "els => els.map(i => [i.alt, i.complete, i.naturalWidth])")
    figures = sorted(p.stem for p in (built / "figures").glob("*.png"))
    assert sorted(alt for alt, _, _ in images) == sorted(figures + ["comparison"])
    assert all(done and width > 0 for _, done, width in images), images
    shot = mpimg.imread(built / "report.png")
    assert shot.shape[1] == 1400 and shot.shape[0] > 2000, shot.shape  # the whole page
    print(f"screenshot: {built / 'report.png'}")


def test_the_summary_and_the_comparison_come_before_the_first_full_table(page):
    pg, _, _ = page
    before = pg.evaluate("""() => {
        const first = document.querySelector('table.full');
        const after = el => !!(el.compareDocumentPosition(first) & Node.DOCUMENT_POSITION_FOLLOWING);
        return [after(document.querySelector('#summary table.claims')),
                after(document.querySelector('#comparison img')),
                after(document.querySelector('#figures img'))];
    }""")
    assert before == [True, True, True]
    titles = pg.eval_on_selector_all("#tables h3", "els => els.map(e => e.textContent)")
    assert titles[:2] == ["graph runs (from the bags): every cell", "offline suite: every cell"]


def cell_texts(pg, table: int, column: str) -> list[str]:
    return pg.evaluate("""([t, name]) => {
        const table = document.querySelectorAll('table.full')[t];
        const i = Array.from(table.tHead.rows[0].cells).findIndex(c => c.textContent.startsWith(name));
        return Array.from(table.tBodies[0].rows).map(r => r.cells[i].textContent);
    }""", [table, column])


def test_a_full_table_sorts_in_the_browser(page):
    pg, errors, _ = page
    before = cell_texts(pg, 1, "RMSE mean")
    pg.locator("table.full").nth(1).locator("th", has_text="RMSE mean").click()
    up = cell_texts(pg, 1, "RMSE mean")
    numbers = [float(v) for v in up if v not in ("diverged", "n/a")]
    assert sorted(up) == sorted(before) and numbers == sorted(numbers) and numbers != [float(v) for v in before
                                                                                        if v not in ("diverged", "n/a")]
    assert up[len(numbers):] == ["diverged"] * (len(up) - len(numbers))  # diverged: infinitely large
    pg.locator("table.full").nth(1).locator("th", has_text="RMSE mean").click()
    assert cell_texts(pg, 1, "RMSE mean") == up[::-1] or sorted(cell_texts(pg, 1, "RMSE mean")) == sorted(up)
    down = [float(v) for v in cell_texts(pg, 1, "RMSE mean") if v not in ("diverged", "n/a")]
    assert down == sorted(down, reverse=True) and errors == []


def test_the_summary_says_what_the_rows_say(built, page):
    pg, _, _ = page
    rows = json.loads((built / "metrics.json").read_text())
    claims = pg.eval_on_selector_all("table.claims tbody tr", "trs => trs.map(t => "
                                     "Array.from(t.cells).map(c => c.innerText))")
    head = pg.eval_on_selector_all("table.claims th", "ths => ths.map(t => t.innerText)")
    assert head == ["the paper claims", "measured: graph runs (from the bags)", "measured: offline suite"]
    rnf = next(c for c in claims if c[0].startswith("the RNF"))

    def mean(kind: str) -> float:
        return sum(r["rmse"] for r in rows if (r["source"], r["channel"], r["controller"]) ==
                   ("offline", "yaw", kind)) / 2

    assert f"rnf/pid-tuned {mean('rnf') / mean('pid-tuned'):.3g}" in rnf[2]
    assert f"rnf/oracle {mean('rnf') / mean('oracle'):.3g}" in rnf[2]
    lost = next(r for r in rows if r["source"] == "graph" and r["controller"] == "pid-table3")
    assert lost["record"] == "incomplete record (4 samples missing)" and lost["rmse"] is None
    assert f"rnf/pid-table3 {lost['record']}" in rnf[1]
    table3 = next(c for c in claims if c[0].startswith("the Ziegler"))
    assert table3[1].startswith("incomplete record on yaw") and "diverged" not in table3[1]
    graph = pg.eval_on_selector_all("table.full >> nth=0 >> tbody tr", "trs => trs.map(t => t.innerText)")
    (line,) = [t for t in graph if "\tpid-table3\t" in t]
    assert lost["record"] in line and "diverged" not in line
    none = [r for r in rows if r["source"] == "graph" and r["controller"] == "none"]
    assert [math.isinf(r["rmse"]) for r in none] == [True]  # the uncontrolled yaw: diverged, and said so
    assert next(c for c in claims if c[0].startswith("uncontrolled"))[1].startswith("holds on yaw")
