"""The RNF factor study (``auv factors``): its settings, its summaries, training inside the cascade."""

import math
import subprocess
import sys

import matplotlib.image as mpimg
import numpy as np
import pytest

from auv_experiments import factor_study as fs
from auv_experiments import training
from auv_experiments.suite import REFERENCES, scenario_for
from auv_plant_sim.disturbance import DisturbanceConfig
from auv_rnf_controller.narma_l2 import NarmaL2
from auv_rnf_controller.rnf_factory import make_rnf


def row(kind, rmse, plant="nominal", ref="sine", stable=True, fallback=0, seed=1):
    return {"controller": kind, "perturbation": plant, "reference": ref, "rmse": rmse, "stable": stable,
            "fallback_steps": fallback, "steps": 100, "fin_rate_rms": math.radians(10.0), "cpu_s": 1.0,
            "seed": seed}


def test_every_channel_keeps_the_shipped_setting_and_only_depth_trains_in_the_cascade():
    for ch in fs.CHANNELS:
        labels = [s.label for s in fs.settings_for(ch, ["window"])]
        assert labels == [fs.SHIPPED, "100", "1000"]
    assert any(s.train_loop == "cascade" for s in fs.settings_for("depth"))
    assert not any(s.train_loop == "cascade" for s in fs.settings_for("yaw"))
    assert len({s.slug for s in fs.SETTINGS}) == len(fs.SETTINGS)


def test_every_setting_is_a_valid_rnf_configuration():
    from auv_rnf_controller.rnf_factory import rnf_config
    from auv_vehicles.params import load_params

    p = load_params("paper")
    for s in fs.SETTINGS:
        for ch in s.channels:
            cfg = rnf_config(s.overrides, ch, p, 0.05)
            assert all(getattr(cfg, k) == pytest.approx(v) for k, v in s.overrides.items() if k != "outer")


def test_summary_ratios_use_the_worst_cell_and_skip_diverged_baselines():
    rnf = [row("rnf", 0.02), row("rnf", 0.04, ref="random"), row("rnf", 0.06, plant="N_rx0.7")]
    base = [row("pid-tuned", 0.04), row("pid-tuned", 0.04, ref="random"),
            row("pid-tuned", math.inf, plant="N_rx0.7", stable=False),
            row("pid-tuned-ff", 0.02), row("lqi", 0.1)]
    m = fs.summarise("yaw", rnf, base)
    assert m["worst / pid-tuned"] == pytest.approx(1.0) and m["cells / pid-tuned"] == 2
    assert m["worst / pid-tuned-ff"] == pytest.approx(1.0) and m["cells / pid-tuned-ff"] == 1
    assert m["worst / lqi"] == pytest.approx(0.2)
    assert m["rmse nominal"] == pytest.approx(0.03) and m["rmse N_rx0.7"] == pytest.approx(0.06)
    assert m["stable"] == 3 and m["fin rate deg/s"] == pytest.approx(10.0)
    assert m["objective"] == pytest.approx(0.04) and math.isnan(m["worst / oracle"])


def test_a_diverged_run_costs_the_objective_ten_amplitudes_and_fast_fins_a_penalty():
    a = REFERENCES["yaw"]["sine"]["amplitude"]
    m = fs.summarise("yaw", [row("rnf", 0.02), row("rnf", math.inf, stable=False)], [])
    assert m["objective"] == pytest.approx((0.02 + 10 * a) / 2)
    fast = row("rnf", 0.02) | {"fin_rate_rms": math.radians(30.0)}
    assert fs.summarise("yaw", [fast], [])["objective"] == pytest.approx(0.02 * 1.5)


def test_the_choice_keeps_the_shipped_setting_unless_another_wins_by_the_margin():
    shipped, a, b = fs.SETTINGS[0], fs.SETTINGS[7], fs.SETTINGS[8]
    near = [(shipped, {"objective": 1.0}), (a, {"objective": 0.98}), (b, {"objective": 1.2})]
    assert fs.choice(near) == (shipped, 1.0)
    far = [(shipped, {"objective": 1.0}), (a, {"objective": 0.9}), (b, {"objective": 0.8})]
    assert fs.choice(far) == (b, pytest.approx(0.8))


def test_a_diverged_rnf_run_shows_in_its_plant_and_its_ratio():
    rnf = [row("rnf", 0.02), row("rnf", math.inf, stable=False, seed=2)]
    m = fs.summarise("yaw", rnf, [row("pid-tuned", 0.02)])
    assert math.isinf(m["rmse nominal"]) and math.isinf(m["worst / pid-tuned"])
    assert math.isnan(m["worst / lqi"]) and m["stable"] == 1
    table = fs.format_table("yaw", [(fs.SETTINGS[0], m | {"rmse N_rx0.7": 0.0, "rmse N_rx1.3": 0.0})])
    assert "diverged" in table and "1/2" in table


def test_training_inside_the_cascade_excites_the_depth_loop(tmp_path):
    scn = scenario_for("depth", "random", {"kind": "rnf", "pretrain_iters": 20}, 101, duration=30.0)
    own = training.train(scn, tmp_path / "own.npz", log=lambda *a: None)
    cas = training.train(scn, tmp_path / "cascade.npz", log=lambda *a: None, loop="cascade")
    assert own["channel"] == "pitch" and cas["channel"] == "depth"
    assert own["samples"] == cas["samples"] == 600
    a, b = NarmaL2.load(tmp_path / "own.npz"), NarmaL2.load(tmp_path / "cascade.npz")
    assert a.config == b.config and not np.allclose(a.get_params(), b.get_params())
    ctrl = make_rnf({"kind": "rnf", "weights": str(tmp_path / "cascade.npz")}, "depth", scn.design_params(), 0.05)
    assert ctrl.channel == "depth" and ctrl.inner.network is not None
    with pytest.raises(ValueError, match="training loop"):
        training.train(scn, tmp_path / "x.npz", loop="elsewhere")


def test_cli_names_unknown_channels_and_factors(tmp_path):
    for args in (["--channels", "roll"], ["--factors", "colour"]):
        p = subprocess.run([sys.executable, "-m", "auv_bringup.cli", "factors", "--out", str(tmp_path), *args],
                           capture_output=True, text=True, timeout=60)
        assert p.returncode == 2 and "unknown" in p.stderr


def test_error_sources_switch_off_exactly_what_they_name():
    scn = scenario_for("yaw", "sine", {"kind": "pid-tuned"}, 101, duration=10.0)
    quiet = fs.source_scenario(scn, "no reference")
    assert quiet.reference["amplitude"] == 0.0 and quiet.disturbance == scn.disturbance
    noise = fs.source_scenario(scn, "noise only")
    given, left = DisturbanceConfig.from_dict(scn.disturbance), DisturbanceConfig.from_dict(noise.disturbance)
    assert left.noise_yaw == given.noise_yaw > 0
    assert left.yaw_moment_sigma == 0.0 and left.current_speed == 0.0 and given.yaw_moment_sigma > 0
    ref = fs.source_scenario(scn, "reference only")
    assert ref.reference == scn.reference and DisturbanceConfig.from_dict(ref.disturbance) == DisturbanceConfig()
    fast = fs.source_scenario(scn, "fin rate x2")
    rate = scn.vehicle_params().fins.max_rate
    assert fast.vehicle_params().fins.max_rate == fast.design_params().fins.max_rate == 2 * rate
    assert fast.disturbance == scn.disturbance
    pairs = fs.source_scenarios("yaw", "rnf-pd", seeds=(101,), duration=10.0)
    assert [src for src, _ in pairs].count("no reference") == 1 and len(pairs) == 8
    assert all(s.controller == {"kind": "rnf", "mode": "pd"} for _, s in pairs)
    with pytest.raises(ValueError, match="error source"):
        fs.source_scenario(scn, "moon")


def test_the_figure_draws_every_setting_and_a_diverged_cell(tmp_path):
    from auv_experiments.figures import factor_figure

    ok = {"rmse nominal": 0.005, "rmse N_rx0.7": 0.006, "rmse N_rx1.3": 0.004}
    lines = [(fs.SETTINGS[0], ok), (fs.SETTINGS[1], ok | {"rmse N_rx0.7": math.inf})]
    path = factor_figure("yaw", lines, tmp_path / "f.png")
    img = mpimg.imread(path)
    assert img.shape[0] >= 150 and img.shape[1] >= 600 and (img[..., :3].mean(axis=2) < 0.6).mean() > 0.005


def test_plants_can_be_chosen_and_sources_get_a_table_per_plant():
    scns = fs.scenarios("yaw", {"kind": "rnf"}, seeds=(101,), duration=10.0, plants=[{}, {"N_r": 0.6}])
    assert [s.vehicle_overrides["scale"] for s in scns] == [{}, {}, {"N_r": 0.6}, {"N_r": 0.6}]
    pairs = fs.source_scenarios("depth", "lqi", seeds=(101,), duration=10.0, plant={"M_q": 0.7})
    assert all(s.vehicle_overrides["scale"] == {"M_q": 0.7} for _, s in pairs)
    rows = [row("x", 0.01, plant=p) | {"kind": "rnf", "source": "all"} for p in ("nominal", "M_qx0.7")]
    text = fs.format_sources("depth", rows)
    assert "| nominal: controller" in text and "| M_qx0.7: controller" in text


def test_bad_plants_are_named_on_the_command_line(tmp_path):
    p = subprocess.run([sys.executable, "-m", "auv_bringup.cli", "factors", "--out", str(tmp_path),
                        "--plants", ";N_r=x"], capture_output=True, text=True, timeout=60)
    assert p.returncode == 2 and "'N_r=x': the factor must be a number" in p.stderr
