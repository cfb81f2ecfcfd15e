"""The report's summary and tables from rows written out by hand: the numbers are the rows' own
means and ratios, worked here independently; an incomplete record is named, never "diverged"."""

import json
import math
import re
from pathlib import Path

import pytest

from auv_bringup.cli import main as auv
from auv_experiments import figures, report, study, suite, summary, tables, verdicts

INCOMPLETE = "incomplete record (21 samples missing)"


def row(kind, rmse, seed=1, channel="yaw", reference="sine", source="offline", stable=None, tracking=None):
    stable = math.isfinite(rmse) if stable is None else stable
    return {"source": source, "channel": channel, "reference": reference, "controller": kind, "seed": seed,
            "record": "complete", "rmse": rmse, "rmse_measured": rmse, "stable": stable,
            "tracking": stable if tracking is None else tracking, "fin_rate_rms": 0.1, "saturation_fraction": 0.0,
            "scored_output": "true", "fallback_steps": 0, "steps": 100, "duration": 30.0}


def lost(kind, seed=1, channel="yaw", reference="sine", source="graph"):
    """A graph run whose bag lacks samples: no metrics, as bag_series reports it."""
    return {**row(kind, 0.0, seed, channel, reference, source), "record": INCOMPLETE, "missing_samples": 21,
            "rmse": None, "rmse_measured": None, "stable": None, "tracking": None, "diverged": False}


ROWS = [row("none", math.inf), row("none", math.inf, seed=2),
        row("pid-table3", 0.04, tracking=False), row("pid-table3", 0.06, seed=2, tracking=False),
        row("pid-tuned", 0.02), row("pid-tuned", 0.03, seed=2), row("rnf", 0.01), row("rnf", 0.015, seed=2),
        row("oracle", 0.005), row("oracle", 0.005, seed=2),
        row("none", 2.0, channel="depth", stable=False), row("pid-tuned", 0.1, channel="depth"),
        row("rnf", 0.2, channel="depth"),
        row("none", math.inf, source="graph"), row("pid-table3", 0.05, source="graph", tracking=False),
        lost("rnf"), row("rnf", 0.011, seed=2, source="graph")]


def entry(entries, source, channel, kind):
    (e,) = [e for e in entries if (e["source"], e["channel"], e["controller"]) == (source, channel, kind)]
    return e


def test_the_comparison_is_each_mean_over_the_best_mean_of_its_cell():
    entries = verdicts.comparison(summary.summarise(ROWS))
    assert entry(entries, "offline", "yaw", "oracle")["ratio"] == 1.0
    assert entry(entries, "offline", "yaw", "rnf")["ratio"] == pytest.approx((0.01 + 0.015) / 2 / 0.005)
    assert entry(entries, "offline", "yaw", "pid-table3")["ratio"] == pytest.approx(0.05 / 0.005)
    assert entry(entries, "offline", "depth", "rnf")["ratio"] == pytest.approx(2.0)  # best here: pid-tuned
    none = entry(entries, "offline", "yaw", "none")
    assert none["status"] == "diverged" and math.isnan(none["ratio"])
    # one lost seed makes the whole graph cell incomplete: no ratio, and not the diverged one beside it
    rnf = entry(entries, "graph", "yaw", "rnf")
    assert (rnf["status"], rnf["note"]) == ("incomplete", INCOMPLETE) and math.isnan(rnf["ratio"])
    assert entry(entries, "graph", "yaw", "pid-table3")["ratio"] == 1.0  # the best complete one


def found(rows, claim_start, source):
    (c,) = [c for c in verdicts.claims(summary.summarise(rows), rows) if c["claim"].startswith(claim_start)]
    return c["found"][source]


def test_the_claims_are_judged_on_the_rows_counts_and_ratios():
    verdict, details = found(ROWS, "uncontrolled", "offline")
    assert verdict == "holds on yaw, depth"
    assert "yaw: stable 0/2, tracking 0/2, diverged 2/2" in details and "depth: stable 0/1" in details
    verdict, details = found(ROWS, "the Ziegler", "offline")
    assert verdict == "holds on yaw" and "mean RMSE 2.86 °" in details  # 0.05 rad
    verdict, details = found(ROWS, "the RNF", "offline")
    assert verdict == ("beats the Table 3 PID: on yaw; beats every other controller of this run: not on yaw, depth")
    assert f"rnf/pid-tuned {0.0125 / 0.025:.3g}" in details and f"rnf/pid-tuned {0.2 / 0.1:.3g}" in details
    assert f"rnf/oracle {0.0125 / 0.005:.3g}" in details
    verdict, details = found(ROWS, '"superior', "offline")
    assert verdict == "the RNF is stable on every run; no controller is stable more often"
    assert "rnf 3/3" in details and "none 0/3" in details and "plants: nominal" in details


def test_an_incomplete_cell_says_so_in_the_summary_and_is_never_called_diverged():
    verdict, details = found(ROWS, "the RNF", "graph")
    assert verdict == "beats the Table 3 PID: incomplete record on yaw; " \
                      "beats every other controller of this run: incomplete record on yaw"
    assert f"rnf/pid-table3 RNF {INCOMPLETE}" in details and "diverged" not in details
    verdict, _ = found(ROWS, '"superior', "graph")
    assert verdict == "incomplete record on some RNF cells"


def test_the_pages_read_top_down_with_graph_and_offline_tables_apart(tmp_path):
    files = report.write_report(tmp_path, [], ROWS, title="t")
    md = files["markdown"].read_text()
    heads = [line for line in md.splitlines() if line.startswith("#")]
    assert heads[:4] == ["# t", "## Summary", "## Every controller against the best in each cell",
                         "## Figures per channel and reference"]
    assert heads[4:7] == ["## Full tables", "### graph runs (from the bags): every cell",
                          "### offline suite: every cell"]
    assert md.index("![comparison](comparison.png)") < md.index("| source | channel |")
    graph, offline = md.split("### graph runs (from the bags): every cell")[1].split("### offline suite: every cell")
    assert "| graph |" in graph and "| offline |" not in graph and "| offline |" in offline and "| graph |" not in offline
    # the offline source is complete: its RNF ratio table follows; the graph one has a lost run: none for it
    assert study.format_ratios(study.ratio_rows([r for r in ROWS if r["source"] == "offline"])) in md
    assert "### graph runs (from the bags): the RNF" not in md
    html = files["html"].read_text()
    assert html.index("id='summary'") < html.index("id='comparison'") < html.index("class='full sortable'")
    assert not re.search(r"<(script|link|img)[^>]+(src|href)=['\"]?https?:", html), "the page fetches nothing"


def test_one_formatter_for_the_text_and_markdown_suite_tables():
    rows = [r for r in ROWS if r["source"] == "offline"]
    md = [[c.strip() for c in line.strip("|").split("|")] for line in suite.markdown_table(rows).splitlines()]
    text = [line.split() for line in suite.format_table(rows).splitlines()]
    assert md[0] == list(tables.SUITE_HEAD) and md[1][0] == "---"
    assert [r for r in md[2:]] == text[1:]  # the same cells, one per column
    assert ["yaw", "sine", "rnf", "2/2", "2/2", f"{math.degrees(0.0125):.3f}", f"{math.degrees(0.015):.3f}"] == \
        md[2:][[r[2] for r in md[2:]].index("rnf")][:7]
    # a suite cell without a result is n/a, and a lost record gets its own column; never "diverged"
    mixed = suite.markdown_table([lost("rnf", source="offline"), row("lqi", 0.01)])
    assert "record" in mixed.splitlines()[0] and INCOMPLETE in mixed
    assert "diverged" not in mixed and "| n/a | n/a | n/a |" in mixed


def docs_copy(tmp_path: Path) -> Path:
    root = tmp_path / "root"
    (root / "docs" / "img").mkdir(parents=True)
    real = Path(__file__).resolve().parents[1] / "docs" / "results.md"
    (root / "docs" / "results.md").write_text(real.read_text())
    return root


def test_docs_tables_and_the_readme_figure_come_from_a_run_with_one_command(tmp_path, capsys):
    root, run = docs_copy(tmp_path), tmp_path / "run"
    offline = [r for r in ROWS if r["source"] == "offline"]
    (run / "figures").mkdir(parents=True)
    (run / "metrics.json").write_text(json.dumps(ROWS, default=float))
    (run / "figures" / "yaw-random.png").write_bytes(b"\x89PNG the figure")
    before = (root / "docs" / "results.md").read_text()
    assert auv(["report", "--docs", str(run), "--root", str(root)]) == 0
    after = (root / "docs" / "results.md").read_text()
    for name, body in (("suite-table", suite.markdown_table(offline)),
                       ("ratio-table", study.format_ratios(study.ratio_rows(offline))),
                       ("oracle-table", study.format_oracle(study.oracle_rows(offline)))):
        block = re.search(rf"<!-- generated: {name} by `auv report --docs {re.escape(str(run))}` -->\n(.*?)\n"
                          rf"<!-- end generated: {name} -->", after, re.S)
        assert block and block.group(1) == body, name
    outside = re.compile(r"<!-- generated: .*?<!-- end generated: [a-z-]+ -->", re.S)
    assert outside.split(after) == outside.split(before)  # nothing else changed
    assert (root / "docs" / "img" / "yaw-random.png").read_bytes() == b"\x89PNG the figure"
    assert "yaw-random.png" in capsys.readouterr().out


@pytest.mark.parametrize("setup, message", [
    (lambda run, root: None, "no metrics.json (auv run-paper) or suite.json"),
    (lambda run, root: (run / "suite.json").write_text("[]"), "no offline suite rows"),
    (lambda run, root: ((run / "suite.json").write_text(json.dumps([row("rnf", 0.1)])),
                        (root / "docs" / "results.md").write_text("# no blocks\n")), "no generated block 'suite-table'"),
])
def test_docs_regeneration_refuses_with_one_line_and_exit_2(tmp_path, capsys, setup, message):
    root, run = docs_copy(tmp_path), tmp_path / "run"
    run.mkdir()
    setup(run, root)
    assert auv(["report", "--docs", str(run), "--root", str(root)]) == 2
    err = capsys.readouterr().err
    assert message in err and len(err.strip().splitlines()) == 1


def test_a_second_vehicles_runs_are_a_source_of_their_own():
    """remus100's yaw rows beside the paper set's: their cells, ratios and labels never mix."""
    remus = [{**row("pid-tuned", 0.5), "vehicle_set": "remus100"}, {**row("oracle", 0.25), "vehicle_set": "remus100"}]
    paper = [{**row("pid-tuned", 0.02), "vehicle_set": "paper"}, row("oracle", 0.005)]
    cells = summary.summarise(remus + paper)
    sources = {c["source"] for c in cells}
    assert sources == {"offline", "offline · remus100"}
    entries = verdicts.comparison(cells)
    assert entry(entries, "offline · remus100", "yaw", "pid-tuned")["ratio"] == pytest.approx(2.0)
    assert entry(entries, "offline", "yaw", "pid-tuned")["ratio"] == pytest.approx(4.0)
    assert summary.source_label("offline · remus100") == "offline suite, remus100"
    assert figures.figure_name("remus100", "yaw", "sine") == "remus100-yaw-sine.png"
    assert figures.figure_name("paper", "yaw", "sine") == "yaw-sine.png"
