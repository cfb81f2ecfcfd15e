"""The report's figures and pages from runs (offline runs here; the graph tests feed it bags)."""

import json

import matplotlib.image as mpimg

from auv_experiments import report
from auv_experiments.closed_loop import run
from auv_experiments.recorded_runs import fin_limit, identity
from auv_experiments.suite import scenario_for


def offline_run(channel, kind, seed=1, duration=20.0):
    scn = scenario_for(channel, "sine", {"kind": kind}, seed, duration=duration)
    res = run(scn)
    return {**identity(scn, "offline"), "metrics": res.metrics, "series": res.series,
            "u_max": fin_limit(scn), "path": ""}


def assert_drawn(path, min_side: int = 400) -> None:
    """A PNG that decodes to a real picture: big enough, and with ink in each quarter of it."""
    img = mpimg.imread(path)
    h, w = img.shape[:2]
    assert h >= min_side and w >= min_side, img.shape
    gray = img[..., :3].mean(axis=2)
    for rows in (slice(0, h // 2), slice(h // 2, h)):
        for cols in (slice(0, w // 2), slice(w // 2, w)):
            assert (gray[rows, cols] < 0.6).mean() > 0.002, "an empty quarter"


def test_a_figure_per_channel_and_reference_and_pages_that_name_them(tmp_path):
    runs = [offline_run("yaw", k) for k in ("pid-tuned", "none")] + [offline_run("depth", "pid-tuned")]
    paths = report.write_report(tmp_path, runs)
    figs = sorted(p.name for p in (tmp_path / "figures").iterdir())
    assert figs == ["depth-sine.png", "yaw-sine.png"]
    for f in figs:
        assert_drawn(tmp_path / "figures" / f)
    rows = json.loads(paths["metrics"].read_text())
    assert [r["controller"] for r in rows] == ["pid-tuned", "none", "pid-tuned"]
    assert [r["rmse"] for r in rows] == [r["metrics"]["rmse"] for r in runs]
    html, md = paths["html"].read_text(), paths["markdown"].read_text()
    assert "<figcaption>yaw-sine</figcaption>" in html
    assert html.count("data:image/png;base64,") == 3  # the two figures and the comparison
    assert_drawn(tmp_path / "comparison.png", min_side=250)
    assert "depth-sine.png" in md and "diverged" in html
