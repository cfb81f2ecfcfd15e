"""Suite summaries and the RNF ratio table: diverged runs are named, never hidden in a ratio."""

import json
import math
import os

import pytest

from auv_experiments import study, suite


def row(kind, rmse, seed=1, channel="yaw", stable=True, fallback=0):
    return {"channel": channel, "reference": "sine", "controller": kind, "seed": seed, "rmse": rmse,
            "stable": stable, "fin_rate_rms": 0.1, "saturation_fraction": 0.0, "fallback_steps": fallback,
            "steps": 100, "duration": 4.95, "samples": 80}


def test_ratio_of_means_and_diverged_baselines():
    rows = [row("rnf", 0.01), row("rnf", 0.03, seed=2), row("pid-tuned", 0.04), row("pid-tuned", 0.04, seed=2),
            row("pid-table3", math.inf, stable=False), row("pid-table3", 0.1, seed=2)]
    (r,) = study.ratio_rows(rows)
    assert r["rnf/pid-tuned"] == 0.5
    assert r["rnf/pid-table3"] == "baseline diverged"
    assert r["rnf_stable"] == "2/2"
    assert "baseline diverged" in study.format_ratios([r])


def test_rnf_divergence_is_named():
    rows = [row("rnf", math.inf, stable=False), row("lqi", 0.01)]
    (r,) = study.ratio_rows(rows)
    assert r["rnf/lqi"] == "RNF diverged" and r["rnf_stable"] == "0/1"


def test_fallback_share_over_all_steps():
    (r,) = study.ratio_rows([row("rnf", 0.01, fallback=50), row("lqi", 0.01)])
    assert r["rnf_fallback_pct"] == 50.0


def test_suite_table_marks_divergence_and_converts_units():
    rows = [row("rnf", math.radians(1.0)), row("none", math.inf, stable=False)]
    table = suite.format_table(rows)
    assert "diverged" in table and "1.000" in table


def test_adaptivity_scenarios_perturb_only_the_true_plant():
    scns = study.adaptivity_scenarios(kinds=("lqi",), seeds=(1,), duration=10.0)
    assert len(scns) == 2 * 2 * (3 + 2 + 2)
    for s in scns:
        assert s.vehicle_params().values != s.design_params().values
        assert study.perturbation_label(s.vehicle_overrides["scale"]) != "nominal"


def test_the_adaptivity_study_flies_another_vehicle_on_the_channels_asked_for():
    scns = study.adaptivity_scenarios(kinds=("pid-tuned",), seeds=(1,), duration=10.0, vehicle="remus100",
                                      channels=("yaw",))
    assert len(scns) == 3 * 2 * 2 and {s.channel for s in scns} == {"yaw"}
    nominal = study.adaptivity_scenarios(kinds=("pid-tuned",), seeds=(1,), duration=10.0)[0].design_params()
    for s in scns:
        assert s.design_params().name == "remus100" and s.vehicle_params().name == "remus100*"  # * perturbed
        assert s.design_params().values != nominal.values
        assert s.vehicle_params().values != s.design_params().values
        assert s.disturbance == suite.disturbance_for("remus100")


def test_the_adaptivity_cli_on_remus100_tags_each_perturbed_plant_and_refuses_the_rudder(tmp_path, capsys):
    from auv_bringup.cli import main

    rc = main(["simulate", "--suite", "adaptivity", "--vehicle", "remus100", "--channels", "rudder",
               "--out", str(tmp_path), "--quiet"])
    assert rc == 2 and "'rudder' is not one of yaw, pitch, depth" in capsys.readouterr().err
    rc = main(["simulate", "--suite", "adaptivity", "--vehicle", "remus100", "--channels", "depth",
               "--controllers", "pid-tuned", "--seeds", "1", "--duration", "2", "--jobs", "1", "--quiet",
               "--out", str(tmp_path)])
    assert rc == 0
    rows = json.loads((tmp_path / "suite.json").read_text())
    assert sorted(r["perturbation"] for r in rows) == sorted(
        f"{c}x{f:g}" for c in ("M_delta", "M_q") for f in (0.7, 1.3) for _ in ("sine", "random"))
    assert {r["vehicle_set"] for r in rows} == {"remus100*"} and {r["channel"] for r in rows} == {"depth"}


def _name_of(scn) -> dict:
    return {"name": scn.name, "pid": os.getpid()}


@pytest.mark.timeout(60)
def test_run_many_starts_the_costly_runs_first_and_returns_rows_in_order():
    scns = suite.build_suite(kinds=("pid-tuned", "rnf"), seeds=(1, 2), channels=("yaw",), duration=5.0)
    assert [suite.run_cost(s) for s in scns] == [5.0, 5.0, 17.5, 17.5] * 2
    assert suite.costliest_first(scns) == [2, 3, 6, 7, 0, 1, 4, 5]
    rows = suite.run_many(scns, jobs=2, progress=False, runner=_name_of)
    assert [r["name"] for r in rows] == [s.name for s in scns]
    assert len({r["pid"] for r in rows} - {os.getpid()}) >= 1  # ran in the pool


def test_distance_from_the_oracle_per_cell():
    rows = [row("oracle", 0.01), row("oracle", 0.03, seed=2), row("pid-tuned", 0.04), row("pid-tuned", 0.06, seed=2),
            row("none", math.inf, stable=False), row("rnf", 0.02, channel="pitch")]
    (r,) = study.oracle_rows(rows)  # the pitch cell has no oracle run: left out
    assert r["pid-tuned"] == pytest.approx(2.5) and r["none"] == "diverged"
    assert r["oracle_rmse"] == pytest.approx(0.02)
    table = study.format_oracle([r])
    assert "| nominal | yaw | sine | 1.146 ° | diverged | 2.50 |" in table


def test_markdown_suite_table_shows_tracking_and_the_measured_rmse():
    a = row("pid-tuned", math.radians(0.5)) | {"tracking": True, "rmse_measured": math.radians(0.6)}
    b = row("pid-tuned", math.radians(1.5), seed=2) | {"tracking": False, "rmse_measured": math.radians(1.6)}
    table = suite.markdown_table([a, b])
    assert "| yaw | sine | pid-tuned | 2/2 | 1/2 | 1.000 | 1.500 | 1.100 | ° |" in table
    assert "commit" in suite.provenance() and "true output" in suite.provenance()
