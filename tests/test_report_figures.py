"""The report's figures and pages from runs (offline runs here; the graph tests feed it bags)."""

import json

from auv_experiments import report
from auv_experiments.closed_loop import run
from auv_experiments.suite import scenario_for


def offline_run(channel, kind, seed=1, duration=20.0):
    scn = scenario_for(channel, "sine", {"kind": kind}, seed, duration=duration)
    res = run(scn)
    return {**report.identity(scn, "offline"), "metrics": res.metrics, "series": res.series,
            "u_max": report.fin_limit(scn), "path": ""}


def test_a_figure_per_channel_and_reference_and_pages_that_name_them(tmp_path):
    runs = [offline_run("yaw", k) for k in ("pid-tuned", "none")] + [offline_run("depth", "pid-tuned")]
    paths = report.write_report(tmp_path, runs)
    figs = sorted(p.name for p in (tmp_path / "figures").iterdir())
    assert figs == ["depth-sine.png", "yaw-sine.png"]
    assert all((tmp_path / "figures" / f).stat().st_size > 10_000 for f in figs)
    rows = json.loads(paths["metrics"].read_text())
    assert [r["controller"] for r in rows] == ["pid-tuned", "none", "pid-tuned"]
    html, md = paths["html"].read_text(), paths["markdown"].read_text()
    assert "<figcaption>yaw-sine</figcaption>" in html and html.count("data:image/png;base64,") == 2
    assert "depth-sine.png" in md and "diverged" in html
