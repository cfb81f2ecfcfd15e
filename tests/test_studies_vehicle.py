"""The adaptation and bandwidth studies: what each start is, what is scaled, how windows are scored."""

from __future__ import annotations

import math

import numpy as np
import pytest

from auv_experiments import adaptation as ad
from auv_experiments import bandwidth as bw
from auv_experiments.suite import scenario_for
from auv_rnf_controller.control_loop import make_scenario_controller
from auv_rnf_controller.designs import design
from auv_vehicles.params import load_params


def test_a_ported_design_scales_only_the_gains_that_drive_a_fin():
    assert ad.fin_scale() == pytest.approx(20.0 / 25.0)
    got = ad.ported_gains({"kp": 10.0, "ki": 1.0, "kd": 5.0, "kff_rate": 0.5, "preview_steps": 6, "rho": 0.7})
    assert got == pytest.approx({"kp": 8.0, "ki": 0.8, "kd": 4.0, "kff_rate": 0.4, "preview_steps": 6, "rho": 0.7})


def test_the_ported_rnf_is_the_paper_design_on_remus_fins():
    paper = design(load_params("paper"), "rnf", "yaw", "")
    spec = ad.controller_spec("ported", "yaw")
    ctrl = make_scenario_controller(scenario_for("yaw", "random", spec, 1, duration=5.0, vehicle="remus100"))
    assert ctrl.config.kp == pytest.approx(0.8 * paper["kp"]) and ctrl.config.rho == paper["rho"]
    assert ctrl.config.u_max == pytest.approx(math.radians(20.0)), "the fin limit is remus100's"
    assert spec["weights"].endswith("vehicles/paper/designs/rnf_yaw.npz")
    depth = ad.controller_spec("pid-ported", "depth")
    assert depth["gains"]["depth_outer"] == design(load_params("paper"), "plain", "depth_outer", "")


def test_an_untrained_start_is_not_the_pretrained_network():
    rows = [ad._run(ad.Case(start, "yaw", 1, duration=60.0)) for start in ("designed", "untrained")]
    assert rows[0]["windows"] != rows[1]["windows"]
    assert len(rows[0]["windows"]) == 1 and rows[0]["rmse"] > 0


def test_the_pd_only_start_is_remus100s_rnf_with_no_network_output():
    ctrl = make_scenario_controller(scenario_for("yaw", "random", ad.controller_spec("pd-only", "yaw"), 1,
                                                 duration=5.0, vehicle="remus100"))
    assert ctrl.config.mode == "pd" and ctrl.config.kp == design(load_params("remus100"), "rnf", "yaw", "")["kp"]
    row = ad._run(ad.Case("pd-only", "yaw", 1, duration=60.0))
    designed = ad._run(ad.Case("designed", "yaw", 1, duration=60.0))
    assert row["windows"] != designed["windows"] and row["stable"]


def test_the_summary_scores_the_last_window_against_designed():
    rows = [{"channel": "yaw", "start": "designed", "stable": True, "windows": [2.0, 1.0]},
            {"channel": "yaw", "start": "ported", "stable": True, "windows": [4.0, 1.5]},
            {"channel": "yaw", "start": "ported", "stable": False, "windows": [4.0, math.inf]}]
    summ = {s["start"]: s for s in ad.summary(rows)}
    assert summ["designed"]["last_vs_designed"] == 1.0
    assert summ["ported"]["stable"] == 1 and summ["ported"]["runs"] == 2
    assert summ["ported"]["last_vs_designed"] == math.inf, "a lost run is not averaged away"
    assert "diverged" in ad.markdown(list(summ.values()))


def test_the_bandwidth_cells_fly_their_own_sine():
    cell = bw.Cell("remus100", "yaw", "pid-tuned", 15.0, 1, duration=30.0)
    scn = cell.scenario()
    assert scn.reference == {"kind": "sine", "amplitude": bw.AMPLITUDE["yaw"], "period": 15.0}
    assert scn.vehicle_set == "remus100" and scn.name.endswith("-T15")
    row = bw._run(cell)
    assert row["relative"] == pytest.approx(row["rmse"] / bw.AMPLITUDE["yaw"])
    assert len(bw.cells()) == len(bw.VEHICLES) * len(bw.KINDS) * len(bw.SEEDS) * sum(map(len, bw.PERIODS.values()))


def test_the_fastest_bandwidth_reference_is_within_half_the_fins_capacity():
    from auv_vehicles.capacity import capacity

    for name in bw.VEHICLES:
        cap = capacity(load_params(name))
        for ch, rate in (("yaw", cap.turn_rate), ("depth", cap.depth_rate)):
            fastest = bw.AMPLITUDE[ch] * 2 * np.pi / min(bw.PERIODS[ch])
            assert fastest <= rate, (name, ch, fastest, rate)
