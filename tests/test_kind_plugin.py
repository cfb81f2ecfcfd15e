"""A controller kind from outside the stack (tests/plugins/auv_example_kind, docs/controllers.md),
pip-installed into a folder of its own and put on PYTHONPATH: with no edit to the stack it is in
the kinds table, flown by ``auv simulate`` (a scenario and a suite), drawn and tabled by the
report, its declared design listed and tuned by ``auv tune`` and flown from the vehicle's
folder, and flown through the lockstep node graph (plant, reference and controller nodes),
there recorded and reported from the bag.

Everything that sees the plugin runs in a subprocess, so no other test's table of kinds has it.
"""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import pytest
import yaml
from graph_util import VENV, params_file, ros_env
from plugin_util import install_plugin, python, run

from auv_vehicles.folder import VEHICLES_DIR

KIND, TITLE = "example-pd", "PD (example plugin)"
DOMAIN = 27
"""This file's ROS_DOMAIN_ID."""
SCENARIO = {"name": "plugin-yaw", "channel": "yaw", "reference": {"kind": "sine", "amplitude": 0.2, "period": 60.0},
            "controller": {"kind": KIND, "kp": 3.0, "kd": 3.0}, "duration": 40.0, "seed": 3,
            "metrics": {"settle_time": 5.0}}


@pytest.fixture(scope="module")
def plugin_path(tmp_path_factory) -> Path:
    """The plugin installed into a folder of its own (tests/plugin_util.py)."""
    return install_plugin("auv_example_kind", tmp_path_factory.mktemp("plugin"))


def scenario_file(tmp: Path, **doc) -> Path:
    path = tmp / f"{SCENARIO['name']}.yaml"
    path.write_text(yaml.safe_dump(SCENARIO | doc, sort_keys=False))
    return path


def test_the_plugin_kind_is_in_the_table_and_its_section_checked(plugin_path):
    out = python(f"""
        from auv_experiments.scenario import scenario_from_dict
        from auv_graph.schema import ConfigError
        from auv_rnf_controller import kinds
        from auv_experiments.summary import kind_key
        print(kinds.names()[-1], kinds.title("{KIND}"), sorted(kinds.names(), key=kind_key)[-2])
        doc = {SCENARIO!r}
        scn = scenario_from_dict(doc)
        print(scn.measurement_parts(), scn.preview_steps)
        try:
            scenario_from_dict(doc | {{"controller": {{"kind": "{KIND}", "kp": -1.0}}}})
        except ConfigError as exc:
            print(exc)
    """, plugin_path).splitlines()
    assert out[0] == f"{KIND} {TITLE} {KIND}"  # in the table, last but the bound (the oracle closes a row)
    assert out[1] == "('attitude',) 10"  # it declares no parts beyond the channel's, and no preview
    assert out[2].startswith("controller.kp:")


def test_auv_simulate_flies_a_scenario_of_the_plugin_kind(plugin_path, tmp_path):
    run([str(VENV / "bin" / "auv"), "simulate", str(scenario_file(tmp_path)), "--out", str(tmp_path / "out")],
        plugin_path)
    metrics = json.loads((tmp_path / "out" / "metrics.json").read_text())
    assert metrics["controller"] == KIND and metrics["stable"] and metrics["rmse"] < 0.05


def test_a_suite_with_the_plugin_kind_and_the_report_with_its_figures(plugin_path, tmp_path):
    out = tmp_path / "suite"
    run([str(VENV / "bin" / "auv"), "simulate", "--suite", "paper", "--controllers", f"{KIND},pid-table3",
         "--channels", "yaw", "--seeds", "1", "--duration", "60", "--jobs", "1", "--quiet", "--out", str(out)],
        plugin_path)
    rows = json.loads((out / "suite.json").read_text())
    assert sorted({r["controller"] for r in rows}) == [KIND, "pid-table3"]
    assert KIND in (out / "suite_table.txt").read_text()
    report = tmp_path / "report"
    python(f"""
        from pathlib import Path
        from auv_experiments import report
        from auv_experiments.closed_loop import run
        from auv_experiments.recorded_runs import fin_limit, identity
        from auv_experiments.suite import scenario_for
        runs = []
        for kind in ("{KIND}", "pid-table3"):
            scn = scenario_for("yaw", "sine", {{"kind": kind}}, 1, duration=30.0)
            res = run(scn)
            runs.append({{**identity(scn, "offline"), "metrics": res.metrics, "series": res.series,
                          "u_max": fin_limit(scn), "path": ""}})
        report.write_report(Path("{report}"), runs)
    """, plugin_path)
    assert [r["controller"] for r in json.loads((report / "metrics.json").read_text())] == [KIND, "pid-table3"]
    md = (report / "report.md").read_text()
    assert f"| {KIND} |" in md.replace("`", "")
    assert (report / "figures" / "yaw-sine.png").stat().st_size > 10_000


def test_auv_tune_lists_and_tunes_the_plugin_kinds_design_into_the_vehicles_folder(plugin_path, tmp_path):
    """A tiny budget: 2 evaluations of 5 s runs (the tuning runs' duration shortened in the process)."""
    assert f"{KIND} (the example PD's gains)" in " ".join(run([str(VENV / "bin" / "auv"), "tune", "--help"],
                                                              plugin_path).split())
    vehicle = tmp_path / "mine"
    shutil.copytree(VEHICLES_DIR / "paper", vehicle)
    out = python(f"""
        import sys
        from auv_bringup.cli import main
        from auv_experiments import tuning
        full = tuning.tuning_scenarios
        tuning.tuning_scenarios = lambda channel, spec, duration=0.0, vehicle="", **kw: full(channel, spec, 5.0, vehicle,
                                                                                          **kw)
        main(["tune", "--vehicle", "{vehicle}", "--variants", "{KIND}", "--channels", "yaw", "--max-evals", "2",
              "--jobs", "1"])
        from auv_experiments.suite import scenario_for
        from auv_rnf_controller.control_loop import make_scenario_controller
        ctrl = make_scenario_controller(scenario_for("yaw", "sine", {{"kind": "{KIND}"}}, 1, duration=5.0,
                                                     vehicle="{vehicle}"))
        print(ctrl.kp, ctrl.kd)
    """, plugin_path).splitlines()
    doc = yaml.safe_load((vehicle / "designs" / "tuned_gains.yaml").read_text())
    tuned = doc["gains"][KIND]["yaw"]
    assert set(tuned) == {"kp", "kd"} and f"--variants {KIND} " in doc["provenance"]["command"]
    assert doc["gains"]["plain"] == yaml.safe_load((VEHICLES_DIR / "paper" / "designs" / "tuned_gains.yaml")
                                                   .read_text())["gains"]["plain"], "the other designs are kept"
    assert out[-1] == f"{tuned['kp']} {tuned['kd']}"  # the kind flies the gains tuned for the vehicle


@pytest.mark.ros
@pytest.mark.lockstep
def test_the_lockstep_graph_flies_the_plugin_kind_and_the_report_reads_its_bag(plugin_path, tmp_path):
    out = tmp_path / "run"
    log = run([str(VENV / "bin" / "auv"), "launch", str(scenario_file(tmp_path)), "--mode", "lockstep",
               "--out", str(out), "--record", str(out / "bag"), "--domain-id", str(DOMAIN),
               "--params-file", str(params_file(tmp_path))], plugin_path, env=ros_env(DOMAIN), timeout=180)
    assert "plant_sim finished the scenario" in log
    offline = tmp_path / "offline"
    run([str(VENV / "bin" / "auv"), "simulate", str(scenario_file(tmp_path)), "--out", str(offline)], plugin_path)
    graph, want = (json.loads((d / "metrics.json").read_text()) for d in (out, offline))
    assert graph["rmse"] == want["rmse"] and graph["stable"]  # the same cores, bit for bit
    report = tmp_path / "report"
    run([str(VENV / "bin" / "auv"), "report", str(out), "--out", str(report)], plugin_path)
    assert [r["controller"] for r in json.loads((report / "metrics.json").read_text())] == [KIND]
    assert (report / "figures" / "yaw-sine.png").is_file()
