"""The offline closed loop: the same plant, reference and controller cores the nodes run.

Step k (t = k·dt_control): the vehicle is measured, the reference and its preview are
sampled, the controller computes the fin command, and the vehicle integrates
``substeps`` plant steps with it. The node graph's lockstep mode does exactly this over
DDS, which is why both give the same numbers.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from auv_bringup.metrics import compute_metrics
from auv_bringup.scenario import Scenario, ScenarioError
from auv_plant_sim.vehicle import Vehicle
from auv_reference.signals import make_signal
from auv_rnf_controller.base import Controller, Measurements, Observation
from auv_rnf_controller.factory import make_controller

SERIES = ("t", "ref", "y", "u", "fin", "yaw", "pitch", "depth", "rudder", "stern", "nn_pred_err")


@dataclass
class RunResult:
    scenario: Scenario
    series: dict[str, np.ndarray]
    metrics: dict
    status_counts: dict = field(default_factory=dict)

    def save(self, out: Path) -> None:
        """Write series.npz, series.csv, metrics.json and the scenario next to them."""
        out.mkdir(parents=True, exist_ok=True)
        np.savez(out / "series.npz", **self.series)
        cols = list(self.series)
        data = np.column_stack([self.series[c] for c in cols])
        np.savetxt(out / "series.csv", data, delimiter=",", header=",".join(cols), comments="", fmt="%.10g")
        (out / "metrics.json").write_text(json.dumps(self.metrics, indent=2, default=float))
        import yaml

        (out / "scenario.yaml").write_text(yaml.safe_dump(self.scenario.to_dict(), sort_keys=False))


def build(scn: Scenario) -> tuple[Vehicle, object, Controller]:
    """The vehicle, reference signal and controller of a scenario (validates all three)."""
    signal = make_reference(scn)
    return make_vehicle(scn), signal, make_scenario_controller(scn)


def make_reference(scn: Scenario):
    """The scenario's reference signal; the reference node builds it here too."""
    try:
        return make_signal(scn.reference, scn.duration, scn.seed)
    except ValueError as exc:
        raise ScenarioError(f"reference: {exc}") from None


def make_vehicle(scn: Scenario) -> Vehicle:
    """The scenario's simulated vehicle; the plant node builds it here too."""
    return Vehicle(scn.vehicle_params(), scn.disturbance, scn.seed, scn.plant_dt, scn.initial)


def make_scenario_controller(scn: Scenario) -> Controller:
    """The scenario's controller; the controller node builds it here too."""
    try:
        return make_controller(scn.controller, scn.channel, scn.vehicle_params(), scn.control_dt,
                               design_params=scn.design_params())
    except (ValueError, KeyError) as exc:
        raise ScenarioError(f"controller: {exc}") from None


def reference_window(signal, k: int, n: int, dt: float) -> np.ndarray:
    """r(t_k), r(t_{k+1}), … r(t_{k+n}): the one way both the loop and the node sample it."""
    return np.asarray(signal.value(np.arange(k, k + n + 1) * dt), dtype=float)


def measurements(m: dict[str, float]) -> Measurements:
    """Vehicle readings to the controller's Measurements."""
    return Measurements(m["roll"], m["pitch"], m["yaw"], m["depth"], m["rudder"], m["stern"])


def observation(k: int, dt: float, window, meas: Measurements, true_state: dict | None) -> Observation:
    """Step k's Observation from the reference window r(t_k) … r(t_k+P) (P = len(window) − 1).

    The offline loop and the controller node both build it here, so both hand the
    controller the same floats.
    """
    return Observation(k=k, t=k * dt, ref=float(window[0]), meas=meas,
                       ref_preview=tuple(float(r) for r in window[1:]), true_state=true_state)


def fin_command(channel: str, u: float) -> tuple[float, float]:
    """(rudder, stern) command for a channel's u; the other fin is held at zero."""
    return (u, 0.0) if channel in ("rudder", "yaw") else (0.0, u)


def run(scn: Scenario, controller: Controller | None = None) -> RunResult:
    """Run one scenario offline and measure it."""
    vehicle, signal, ctrl = build(scn)
    ctrl = controller or ctrl
    ctrl.reset()
    n, dt = scn.steps, scn.control_dt
    refs = reference_window(signal, 0, n + scn.preview_steps, dt)
    rec = {k: np.full(n, np.nan) for k in SERIES}
    fin_index = 0 if scn.channel in ("rudder", "yaw") else 1
    status_counts: dict[str, float] = {}
    last = n
    for k in range(n):
        m = vehicle.measure()
        meas = measurements(m)
        obs = observation(k, dt, refs[k:k + 1 + scn.preview_steps], meas, vehicle.true_state())
        out = ctrl.step(obs)
        _record(rec, k, obs, meas, out.u, vehicle.fins[fin_index], scn.channel)
        rec["nn_pred_err"][k] = out.status.get("nn_pred_err", np.nan)
        for key in ("fallback", "saturated", "guard"):
            status_counts[key] = status_counts.get(key, 0.0) + float(out.status.get(key, 0.0))
        cmd = fin_command(scn.channel, out.u)
        for _ in range(scn.substeps):
            vehicle.step(cmd)
        if vehicle.diverged(scn.channel):
            last = k + 1
            break
    series = {key: v[:last] for key, v in rec.items()}
    metrics = run_metrics(scn, series, vehicle, status_counts)
    return RunResult(scn, series, metrics, status_counts)


def _record(rec: dict, k: int, obs: Observation, meas: Measurements, u: float, fin: float, ch: str) -> None:
    rec["t"][k], rec["ref"][k], rec["y"][k], rec["u"][k], rec["fin"][k] = obs.t, obs.ref, meas.output(ch), u, fin
    rec["yaw"][k], rec["pitch"][k], rec["depth"][k] = meas.yaw, meas.pitch, meas.depth
    rec["rudder"][k], rec["stern"][k] = meas.rudder, meas.stern


def run_metrics(scn: Scenario, s: dict, vehicle: Vehicle, counts: dict) -> dict:
    """metrics.json of a run from its series; the plant node calls it on the series it logged."""
    nn = s["nn_pred_err"] if np.any(np.isfinite(s["nn_pred_err"])) else None
    met = compute_metrics(scn.channel, s["t"], s["ref"], s["y"], s["u"], s["fin"],
                          vehicle.params.fins.max_angle, scn.settle_time, vehicle.diverged(scn.channel), nn)
    met.update({"channel": scn.channel, "reference": scn.reference["kind"], "controller": scn.controller["kind"],
                "seed": scn.seed, "name": scn.name, "diverged": vehicle.diverged(scn.channel),
                "fallback_steps": int(counts.get("fallback", 0)), "steps": int(len(s["t"])),
                "rejected_commands": vehicle.rejected_commands})
    return {k: (None if isinstance(v, float) and math.isnan(v) else v) for k, v in met.items()}
