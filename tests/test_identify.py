"""auv identify: a simulated linear plant (noise, disturbances, a closed-loop random reference)
is identified, and the coefficients it was simulated with must lie within the intervals the
fit reports; the held-out fit; a run that does not excite the model refused; the command on
bags written in a recording's layout."""

from __future__ import annotations

import math
import shutil

import numpy as np
import pytest
import yaml
from rosbags.typesys import Stores, get_typestore

from auv_bag import qos
from auv_bag.writer import BagWriter
from auv_bringup.cli import main
from auv_experiments import closed_loop
from auv_experiments.scenario import scenario_from_dict
from auv_experiments.suite import DISTURBANCE
from auv_experiments.vehicle_check import check_vehicle
from auv_vehicles.folder import params_file
from auv_vehicles.identification.data import IdentificationError, make_record
from auv_vehicles.identification.run import identify
from auv_vehicles.params import load_params

pytestmark = pytest.mark.timeout(600)

TRUE_SCALE = {"N_r": 0.85, "N_delta": 1.15, "M_q": 1.2, "M_delta": 0.85}
"""The simulated plant: the paper set with these coefficients scaled; the prior is the paper set."""
DT, DURATION, SPLIT = 0.05, 480.0, 7200
JAZZY = get_typestore(Stores.ROS2_JAZZY)


def fly(scale: dict, disturbance: dict, yaw_ref: dict, depth_ref: dict, seed: int = 1,
        duration: float = DURATION) -> dict:
    """Heading and depth at once through the tuned PIDs (the yaw is open-loop unstable)."""
    doc = {"name": "identify", "channel": ["yaw", "depth"], "reference": {"yaw": yaw_ref, "depth": depth_ref},
           "controller": {"yaw": {"kind": "pid-tuned"}, "depth": {"kind": "pid-tuned"}},
           "vehicle": {"set": "paper", "overrides": {"scale": scale}, "design_overrides": {}},
           "disturbance": disturbance, "duration": duration, "seed": seed,
           "sample_times": {"plant": 0.01, "control": DT}}
    return closed_loop.run(scenario_from_dict(doc, "test")).series


def record(s: dict, name: str = "sim", rows: slice = slice(None)):
    cmd = np.column_stack([s["yaw.u"], s["depth.u"]])[rows]
    fins = np.column_stack([s["rudder"], s["stern"]])[rows]
    ref = np.column_stack([s["yaw.ref"], s["depth.ref"]])[rows]
    return make_record(name, DT, cmd, s["yaw"][rows], s["pitch"][rows], s["depth"][rows], fins, ref)


@pytest.fixture(scope="module")
def series() -> dict:
    return fly(TRUE_SCALE, DISTURBANCE,
               {"kind": "random", "amplitude": 0.17, "hold_min": 5.0, "hold_max": 15.0, "omega_n": 0.5},
               {"kind": "random", "amplitude": 1.0, "hold_min": 10.0, "hold_max": 30.0, "omega_n": 0.5})


@pytest.fixture(scope="module")
def ident(series):
    return identify([record(series)], load_params("paper"))


def truth(key: str) -> float:
    return load_params("paper")[key] * TRUE_SCALE.get(key, 1.0)


@pytest.mark.parametrize("plane", ["steering", "dive"])
def test_true_coefficients_lie_within_the_reported_intervals(ident, plane):
    fit = ident.planes[plane]
    outside = {k: (fit.values[k], fit.ci95(k), truth(k)) for k in fit.plane.free
               if not abs(fit.values[k] - truth(k)) <= fit.ci95(k)}
    assert not outside, f"identified, ±95 %, true: {outside}"


def test_the_fit_moves_off_the_prior_where_the_plant_differs(ident):
    """The perturbed fin coefficients: the prior lies outside their intervals (an identification
    that returned the prior would fail here)."""
    for plane, key in (("steering", "N_delta"), ("dive", "M_delta")):
        fit = ident.planes[plane]
        assert abs(fit.prior[key] - fit.values[key]) > fit.ci95(key), key


def test_servo_time_constant_within_its_interval(ident):
    true_tau = load_params("paper").fins.time_constant
    assert abs(ident.servo.tau - true_tau) <= ident.servo.ci95
    assert ident.servo.ci95 < 0.01


def test_held_out_fit_is_at_least_80_percent_and_beats_persistence(ident):
    for plane, held in ident.held_out.items():
        for out, fit in held.fit.items():
            assert fit >= 80.0, (plane, out, fit)
            assert fit > held.persistence[out], (plane, out)


def test_n4sid_from_the_reference_agrees_with_the_grey_box_on_the_heading(ident):
    """The indirect N4SID (reference → fin, heading) and the grey-box fit, two methods on the same
    data: within 15 % in gain and 10° in phase inside the reference's band."""
    cc = ident.cross_checks["steering"]
    assert cc.method.startswith("indirect")
    assert np.all(np.abs(cc.gain_ratio - 1.0) < 0.15), cc.gain_ratio
    assert np.all(np.abs(cc.phase_difference) < 10.0), cc.phase_difference


def test_a_run_that_does_not_excite_the_heading_is_refused():
    """A heading held in still water with perfect sensors: the rudder never moves."""
    s = fly({}, {}, {"kind": "step", "amplitude": 0.0}, {"kind": "step", "amplitude": 0.0})
    with pytest.raises(IdentificationError, match="steering: the data does not excite the model .*PRBS on "
                       "the heading channel"):
        identify([record(s)], load_params("paper"))


def test_a_heading_hold_in_a_weak_disturbance_is_refused_by_the_information_rule():
    """80 s at one heading in a 1 N·m yaw moment: the rudder moves (0.8°, past the first rule),
    but the data cannot bound the yaw damping (N_v to ±150 %, at most ±50 % allowed)."""
    weak = {"yaw_moment_sigma": 1.0, "noise_yaw": 0.00035, "noise_pitch": 0.00017, "noise_depth": 0.02,
            "noise_fins": 0.001}
    s = fly({}, weak, {"kind": "step", "amplitude": 0.0}, {"kind": "step", "amplitude": 0.0}, duration=80.0)
    assert np.std(s["rudder"]) > math.radians(0.5)
    with pytest.raises(IdentificationError, match=r"steering: the data does not excite the model \(\w+ would be "
                       r"known to ±\d+ % only, at most 50 % allowed\); fly rudder steps or a PRBS"):
        identify([record(s)], load_params("paper"), ("steering",))


def _cdr(type_name: str, stamp_ns: int, x: float, y: float, z: float) -> bytes:
    t = JAZZY.types
    header = t["std_msgs/msg/Header"](stamp=t["builtin_interfaces/msg/Time"](
        sec=stamp_ns // 1_000_000_000, nanosec=stamp_ns % 1_000_000_000), frame_id="ned")
    if type_name.endswith("PointStamped"):
        msg = t[type_name](header=header, point=t["geometry_msgs/msg/Point"](x=x, y=y, z=z))
    else:
        msg = t[type_name](header=header, vector=t["geometry_msgs/msg/Vector3"](x=x, y=y, z=z))
    return bytes(JAZZY.serialize_cdr(msg, type_name))


def write_bag(path, s: dict, rows: range) -> None:
    """The run's measurements and commands on the graph's topics, as a recording has them."""
    v3, pt = "geometry_msgs/msg/Vector3Stamped", "geometry_msgs/msg/PointStamped"
    w = BagWriter(path)
    ch = {name: w.add_topic(f"/auv/{name}", typ, [qos.make_profile()])
          for name, typ in (("state/attitude", v3), ("state/depth", pt), ("state/fins", v3), ("cmd/fins", v3),
                            ("reference/yaw", pt), ("reference/depth", pt))}
    for k in rows:
        stamp = 1_000_000_000 + k * 50_000_000
        w.write(ch["state/attitude"], stamp, _cdr(v3, stamp, 0.0, s["pitch"][k], s["yaw"][k]))
        w.write(ch["state/depth"], stamp, _cdr(pt, stamp, s["north"][k], s["east"][k], s["depth"][k]))
        w.write(ch["state/fins"], stamp, _cdr(v3, stamp, s["rudder"][k], s["stern"][k], 0.0))
        w.write(ch["cmd/fins"], stamp + 1_000_000, _cdr(v3, stamp, s["yaw.u"][k], s["depth.u"][k], 0.0))
        for channel in ("yaw", "depth"):
            w.write(ch[f"reference/{channel}"], stamp, _cdr(pt, stamp, s[f"{channel}.ref"][k], 0.0, 0.0))
    w.close()


@pytest.fixture(scope="module")
def vehicle(tmp_path_factory):
    folder = tmp_path_factory.mktemp("vehicle") / "mysub"
    folder.mkdir()
    shutil.copy(params_file("paper"), folder / "params.yaml")
    return folder


def test_identify_command_on_bags_writes_params_with_intervals(series, vehicle, tmp_path, capsys):
    n = series["t"].size
    write_bag(tmp_path / "run1", series, range(SPLIT))
    write_bag(tmp_path / "run2", series, range(SPLIT, n))
    code = main(["identify", str(tmp_path / "run1"), str(tmp_path / "run2"), "--vehicle", str(vehicle),
                 "--out", str(tmp_path / "out")])
    out = capsys.readouterr().out
    assert code == 0
    assert "held-out yaw: fit" in out and "N4SID cross-check, indirect" in out
    written = load_params(tmp_path / "out")
    doc = yaml.safe_load((tmp_path / "out" / "params.yaml").read_text())
    for key in ("N_v", "N_r", "Y_delta", "N_delta", "M_q", "M_delta", "z_G"):
        entry = doc["parameters"][key]
        assert "identified from run1" in entry["source"] and "95 % CI" in entry["source"]
        ci = float(entry["source"].split("95 % CI ±")[1].split(";")[0])
        assert abs(written[key] - truth(key)) <= ci, key
    assert doc["parameters"]["I_z"] == yaml.safe_load(params_file("paper").read_text())["parameters"]["I_z"]
    assert math.isclose(written.fins.time_constant, 0.1, rel_tol=0.02)
    found = check_vehicle(tmp_path / "out").topic("identification")
    assert found[0].message.startswith("identified from run1: 7 coefficients, each known to ±"), found[0]
    assert all(f.message.endswith("on run2") for f in found if "output" in f.data and f.level == "ok")
    fits = {f.data["output"]: f.data["fit"] for f in found if "output" in f.data}
    assert set(fits) == {"yaw", "pitch", "depth"} and fits == {
        o: v for plane in doc["identification"]["held_out_fit_percent"].values() for o, v in plane.items()}


def test_identify_command_refuses_bad_input_in_one_line(series, vehicle, tmp_path, capsys):
    w = BagWriter(tmp_path / "empty")
    w.add_topic("/other", "std_msgs/msg/Float64", [qos.make_profile()])
    w.close()
    assert main(["identify", str(tmp_path / "empty"), "--vehicle", str(vehicle)]) == 2
    err = capsys.readouterr().err.strip().splitlines()[-1]
    assert err.startswith("auv identify: ") and "no messages on /auv/state/attitude" in err
    bad = dict(series)
    bad["yaw"] = series["yaw"].copy()
    bad["yaw"][100] = math.nan
    write_bag(tmp_path / "nan", bad, range(2000))
    assert main(["identify", str(tmp_path / "nan"), "--vehicle", str(vehicle)]) == 2
    assert "non-finite values in yaw" in capsys.readouterr().err.strip().splitlines()[-1]
    write_bag(tmp_path / "short", series, range(400))
    assert main(["identify", str(tmp_path / "short"), "--vehicle", str(vehicle)]) == 2
    assert "at least 60 s" in capsys.readouterr().err.strip().splitlines()[-1]
