"""`auv vehicle new` and `auv vehicle check`: a vehicle folder copied, named, checked and flown by path (offline)."""

import math
import re
from pathlib import Path

import numpy as np
import pytest
import scipy.linalg
import yaml

from auv_bringup.cli import main
from auv_experiments.scenario import ScenarioError, load_scenario
from auv_experiments.vehicle_check import ERROR, OK, WARN, check_vehicle
from auv_rnf_controller.control_loop import make_scenario_controller
from auv_rnf_controller.designs import vehicle_arg
from auv_vehicles.folder import VEHICLES_DIR, renamed
from auv_vehicles.params import load_params

REMUS = VEHICLES_DIR / "remus100"


def _new(tmp_path: Path, *extra: str, name: str = "mysub") -> Path:
    dest = tmp_path / name
    assert main(["vehicle", "new", str(dest), "--from", "remus100", *extra]) == 0
    return dest


def test_new_copies_params_and_designs_and_names_the_copy(tmp_path, capsys):
    dest = _new(tmp_path)
    out = capsys.readouterr().out
    assert load_params(dest).name == "mysub"
    src_lines, new_lines = (REMUS / "params.yaml").read_text().splitlines(), (dest / "params.yaml").read_text().splitlines()
    assert [i for i, (a, b) in enumerate(zip(src_lines, new_lines, strict=True)) if a != b] == [0]  # only `name:`
    assert new_lines[0] == "name: mysub"
    shipped = sorted(p.name for p in (REMUS / "designs").iterdir())
    assert sorted(p.name for p in (dest / "designs").iterdir()) == shipped
    assert all((dest / "designs" / n).read_bytes() == (REMUS / "designs" / n).read_bytes() for n in shipped)
    assert f"auv vehicle check {dest}" in out and f"auv tune --vehicle {dest}" in out


def test_new_takes_a_name_and_can_leave_the_designs(tmp_path, capsys):
    dest = _new(tmp_path, "--no-designs", "--name", "Sub 1")
    assert load_params(dest).name == "Sub 1"
    assert sorted(p.name for p in dest.iterdir()) == ["params.yaml"]


def test_new_refuses_an_existing_destination(tmp_path, capsys):
    dest = tmp_path / "taken"
    dest.mkdir()
    (dest / "note.txt").write_text("mine")
    assert main(["vehicle", "new", str(dest), "--from", "remus100"]) == 2
    err = capsys.readouterr().err.strip()
    assert "\n" not in err and "exists" in err and str(dest) in err
    assert sorted(p.name for p in dest.iterdir()) == ["note.txt"]
    assert main(["vehicle", "new", str(tmp_path / "x"), "--from", "nope"]) == 2
    assert "unknown vehicle 'nope'" in capsys.readouterr().err and not (tmp_path / "x").exists()


def test_renamed_keeps_comments_and_adds_a_missing_name():
    text = "# my sub\nname: old  # the hull\nparameters:\n  m: {value: 1, unit: kg, source: \"sheet, p. 2\"}\n"
    assert renamed(text, "new") == text.replace("name: old", "name: new")
    assert renamed("parameters: {}\n", "x") == "name: x\nparameters: {}\n"
    assert yaml.safe_load(renamed(text, "123"))["name"] == "123"  # quoted when bare it would not be a string


def test_check_paper_passes_and_has_every_design(capsys):
    assert main(["vehicle", "check", "paper"]) == 0
    out = capsys.readouterr().out
    for kind in ("pid-tuned", "pid-tuned-ff", "lqi", "oracle", "rnf"):
        assert f"  ok    {kind}: flies rudder, yaw, pitch, depth" in out
    assert "rnf_yaw.npz: made" in out and "seed 101" in out and "excitation rmse" in out
    assert "tuned_gains.yaml: made 2026-12-15" in out
    assert "to make the missing designs" not in out
    assert out.strip().endswith("paper: 0 error(s), 1 warning(s)")  # the open-loop unstable yaw


def test_check_a_fresh_copy_lists_the_designs_to_make_in_order(tmp_path, capsys):
    dest = _new(tmp_path, "--no-designs")
    capsys.readouterr()
    assert main(["vehicle", "check", str(dest)]) == 0  # missing designs are warnings: the vehicle is valid
    out = capsys.readouterr().out
    assert "no designs/tuned_gains.yaml yet" in out
    assert f"rnf yaw: vehicle '{dest}' has no RNF design (its PD) for yaw" in out
    assert f"`auv tune --vehicle {dest} --variants lqi --channels depth`" in out
    steps = out.split("to make the missing designs, in this order:\n")[1].splitlines()[:4]
    assert [s.strip() for s in steps] == [
        f"auv tune --vehicle {dest} --variants rnf-pd --channels rudder,yaw,pitch",
        f"auv train --vehicle {dest} --channels rudder,yaw,pitch",
        f"auv tune --vehicle {dest} --variants plain,ff,lqi --channels rudder,yaw,pitch,depth",
        f"auv tune --vehicle {dest} --variants rnf --channels depth",
    ]
    assert "  ok    oracle: flies rudder, yaw, pitch, depth" in out  # the oracle needs no design


def test_check_a_copy_with_designs_says_whose_they_are(tmp_path):
    check = check_vehicle(_new(tmp_path))
    copied = [f for f in check.findings if "made for vehicle" in f.message]
    assert len(copied) == 1 and copied[0].level == WARN and copied[0].data["made_for"] == ["remus100"]


def test_check_a_params_file_without_a_coefficient_is_one_error(tmp_path, capsys):
    dest = _new(tmp_path, "--no-designs")
    path = dest / "params.yaml"
    path.write_text(re.sub(r"(?m)^  N_r:.*\n", "", path.read_text()))
    capsys.readouterr()
    assert main(["vehicle", "check", str(dest)]) == 1
    errors = [line for line in capsys.readouterr().out.splitlines() if line.startswith("  error")]
    assert errors == [f"  error {path}: missing parameters ['N_r']"]


def test_check_reports_a_broken_yaml_and_an_unknown_vehicle_on_one_line(tmp_path):
    dest = _new(tmp_path, "--no-designs")
    (dest / "params.yaml").write_text("parameters: [\n")
    for check in (check_vehicle(dest), check_vehicle("nope")):
        assert [f.level for f in check.findings] == [ERROR] and "\n" not in check.findings[0].message
    assert "not valid YAML" in check_vehicle(dest).findings[0].message


def _unstable_yaw_by_hand(v: dict) -> float:
    """The unstable root of det(λ M + N) = 0, the sway-yaw characteristic polynomial, from the table."""
    m, xg, u0 = v["m"], v["x_G"], v["u0"]
    M11, M12, M21, M22 = m - v["Y_vdot"], m * xg - v["Y_rdot"], m * xg - v["N_vdot"], v["I_z"] - v["N_rdot"]
    N11, N12, N21, N22 = -v["Y_v"], m * u0 - v["Y_r"], -v["N_v"], m * xg * u0 - v["N_r"]
    a = M11 * M22 - M12 * M21
    b = M11 * N22 + M22 * N11 - M12 * N21 - M21 * N12
    c = N11 * N22 - N12 * N21
    return (-b + math.sqrt(b * b - 4 * a * c)) / (2 * a)


def test_paper_unstable_yaw_time_constant_matches_the_closed_form(capsys):
    lam = _unstable_yaw_by_hand(load_params("paper").values)
    assert lam == pytest.approx(0.48, abs=0.005)  # docs/physics.md: steering poles 0, −2.45, +0.48
    steering = check_vehicle("paper").topic("stability")[0]
    assert steering.level == WARN and steering.data["plane"] == "steering"
    assert steering.data["unstable_time_constants"] == [pytest.approx(1.0 / lam, rel=1e-9)]
    main(["vehicle", "check", "paper"])
    assert f"grows by e in {1.0 / lam:.3g} s" in capsys.readouterr().out


def test_remus100_yaw_is_open_loop_unstable_and_its_pitch_stable():
    steering, dive = check_vehicle("remus100").topic("stability")
    assert (steering.data["plane"], steering.level, len(steering.data["unstable_time_constants"])) == ("steering", WARN, 1)
    assert (dive.data["plane"], dive.level, dive.data["unstable_time_constants"]) == ("dive", OK, [])
    assert steering.data["unstable_time_constants"][0] == pytest.approx(
        1.0 / _unstable_yaw_by_hand(load_params("remus100").values))


def test_a_set_with_heave_is_checked_on_the_dive_plane_its_designs_use(tmp_path, capsys):
    """M_w = 36.85 N·s (the Munk moment identified on the 6-DOF REMUS 100): the check shows the
    pitch–heave plane (w, q, θ) and its unstable mode, the eigenvalues of Fossen's pencil
    det(s·M + N − G) built here from the coefficients (the other heave terms mirrored from sway,
    Prestero 2001), not the heave-free (q, θ) plane that is stable."""
    dest = _new(tmp_path, "--no-designs")
    doc = yaml.safe_load((dest / "params.yaml").read_text())
    doc["parameters"]["M_w"] = {"value": 36.85, "unit": "N*s", "source": "test"}
    (dest / "params.yaml").write_text(yaml.safe_dump(doc, sort_keys=False))
    v = load_params("remus100").values
    m, xg, u0, bg = v["m"], v["x_G"], v["u0"], v["W"] * (v["z_G"] - v["z_B"])
    Z_wdot, Z_qdot, M_wdot, Z_w, Z_q = v["Y_vdot"], -v["Y_rdot"], -v["N_vdot"], v["Y_v"], -v["Y_r"]
    mass = np.diag([1.0, 1.0, 1.0])
    mass[:2, :2] = [[m - Z_wdot, -m * xg - Z_qdot], [-m * xg - M_wdot, v["I_y"] - v["M_qdot"]]]
    forces = np.array([[Z_w, m * u0 + Z_q, 0.0], [36.85, v["M_q"] - m * xg * u0, -bg], [0.0, 1.0, 0.0]])
    by_hand = scipy.linalg.eigvals(forces, mass)
    dive = check_vehicle(dest).topic("stability")[1]
    assert dive.data["plane"] == "dive" and dive.level == WARN
    np.testing.assert_allclose(sorted(dive.data["eigenvalues"], key=lambda z: (z.real, z.imag)),
                               sorted(by_hand, key=lambda z: (z.real, z.imag)), rtol=1e-9, atol=1e-12)
    grows = [z for z in by_hand if z.real > 0]  # one oscillatory pair: +0.428 ± j·ω 1/s
    assert len(grows) == 2 and grows[0] == pytest.approx(np.conj(grows[1]))
    assert dive.data["unstable_time_constants"] == [pytest.approx(1.0 / grows[0].real)]
    main(["vehicle", "check", str(dest)])
    out = capsys.readouterr().out
    assert "dive plane (w, q, θ): open-loop unstable" in out and "Munk moment M_w" in out
    assert "dive plane (q, θ)" not in out
    assert "dive plane (q, θ): stable" in _check_text(_new(tmp_path, "--no-designs", name="plain"), capsys)


def _check_text(dest: Path, capsys) -> str:
    main(["vehicle", "check", str(dest)])
    return capsys.readouterr().out


def test_fin_authority_of_paper_is_76_nm_per_rad_times_25_degrees():
    yaw, pitch, half = check_vehicle("paper").topic("fin authority")
    full = 76.0 * math.radians(25.0)
    for f in (yaw, pitch):
        assert f.data["full_moment"] == pytest.approx(full) and f.data["sigma"] == 10.0
        assert f.data["ratio"] == pytest.approx(10.0 / full)
    assert {"turn_rate", "depth_rate"} <= set(half.data)


def test_paper_literal_signs_are_flagged():
    warned = {f.data.get("coefficient") for f in check_vehicle("paper-literal").topic("signs") if f.level == WARN}
    assert {"Y_v", "N_r", "M_q"} <= warned and None in warned  # None: the rudder's yaw effect against N_delta


def test_a_scenario_flies_the_copy_by_path_with_its_own_designs(tmp_path):
    dest = _new(tmp_path)
    bare = _new(tmp_path, "--no-designs", name="bare")
    doc = {"channel": "yaw", "reference": {"kind": "sine", "amplitude": 0.2, "period": 60.0},
           "controller": {"kind": "rnf"}, "duration": 10.0, "vehicle": {"set": str(dest)}}
    path = tmp_path / "scn.yaml"
    path.write_text(yaml.safe_dump(doc))
    scn = load_scenario(path)
    assert scn.vehicle_params().name == "mysub" and scn.vehicle_params().folder == dest
    make_scenario_controller(scn)  # the copy's own PD and network
    path.write_text(yaml.safe_dump(doc | {"vehicle": {"set": str(bare)}}))
    with pytest.raises(ScenarioError, match=re.escape(f"`auv tune --vehicle {bare} --variants rnf-pd --channels yaw`")):
        make_scenario_controller(load_scenario(path))  # nothing falls back to another vehicle's designs


def test_a_bare_folder_name_is_a_vehicle_here(tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    assert main(["vehicle", "new", "mysub", "--from", "remus100", "--no-designs"]) == 0
    assert main(["vehicle", "new", "paper", "--from", "remus100", "--no-designs"]) == 0
    out = capsys.readouterr().out
    assert "auv vehicle check mysub" in out and "auv vehicle check ./paper" in out  # a shipped name means the shipped
    assert main(["vehicle", "check", "mysub"]) == 0
    assert load_params("mysub").folder == Path("mysub") and vehicle_arg(load_params("mysub")) == "mysub"
    assert load_params("paper").folder == VEHICLES_DIR / "paper"
    assert vehicle_arg(load_params("./paper")) == "./paper"


def test_check_says_coefficients_from_a_sheet_are_not_identified():
    found = check_vehicle("remus100").topic("identification")
    assert [f.level for f in found] == [OK] and "not identified from bags" in found[0].message


def test_check_shows_an_identifications_intervals_and_held_out_fit_and_warns_where_too_poor(tmp_path):
    """A params.yaml as `auv identify` writes it (each identified value with its 95 % interval,
    the identification: section with the held-out fits): N_v at ±20 % and the yaw fit 91.2 % pass,
    N_delta at ±60 % (3/5) and the pitch fit 72.5 % are warned about."""
    dest = _new(tmp_path, "--no-designs")
    path = dest / "params.yaml"
    doc = yaml.safe_load(path.read_text())
    for key, ci_share in (("N_v", 0.2), ("N_delta", 0.6)):
        entry = doc["parameters"][key]
        entry["ci95"] = abs(float(entry["value"])) * ci_share
    doc["identification"] = {"fitted_on": ["zigzag1", "prbs2"], "held_out": "zigzag3", "horizon_s": 1.0,
                             "held_out_fit_percent": {"steering": {"yaw": 91.2}, "dive": {"pitch": 72.5}}}
    path.write_text(yaml.safe_dump(doc, sort_keys=False))
    found = check_vehicle(dest).topic("identification")
    assert found[0].level == OK
    assert found[0].message == "identified from zigzag1, prbs2: 2 coefficients, each known to ±60 % or better (95 %)"
    warned = [f for f in found if f.level == WARN]
    assert [f.data.get("key") or f.data["output"] for f in warned] == ["N_delta", "pitch"]
    assert "known to ±60 % only" in warned[0].message
    assert warned[1].message.startswith("dive: held-out pitch predicted 1 s ahead with fit 72.5 % on zigzag3, "
                                        "below 80 %")
    ok_fit = [f for f in found if f.data.get("output") == "yaw"]
    assert ok_fit[0].level == OK and "fit 91.2 %" in ok_fit[0].message


def test_check_shows_each_tuned_designs_validation_and_warns_where_runs_were_lost(tmp_path):
    dest = _new(tmp_path)
    path = dest / "designs" / "tuned_gains.yaml"
    doc = yaml.safe_load(path.read_text())
    doc["provenance"]["validation"] = {"lqi": {
        "yaw": {"seeds": [104, 113], "runs": 60, "lost": 0, "softened": 2, "lost_before": 8},
        "depth": {"seeds": [104, 113], "runs": 60, "lost": 3, "softened": 4, "lost_before": 11},
        "pitch": {"runs": "sixty"}, "rudder": {"seeds": [], "runs": 6, "lost": 0, "softened": 0}}}
    path.write_text(yaml.safe_dump(doc, sort_keys=False))
    found = {f.data.get("key", f.message): f for f in check_vehicle(dest).findings if "validation" in f.message}
    assert found["yaw"].level == OK and found["yaw"].message == \
        "lqi.yaw: lost 0 of 60 runs on validation seeds 104–113 after 2 softenings (before: 8)"
    assert found["depth"].level == WARN and found["depth"].data["lost"] == 3
    assert [f.level for k, f in found.items() if k not in ("yaw", "depth")] == [WARN, WARN]  # the two that do not read
