"""A set with heave coefficients (``auv identify --heave`` writes M_w): the linear plant flies the
dive plane with heave and the LQI designs on it (:func:`auv_vehicles.models.dive_plane_model`).

Checked against python-control (the plant's stepping, the LQI gain) and against Fossen's equations
solved by hand in the test (the LQI's steady dive), never against the code's own solves.
"""

from __future__ import annotations

import dataclasses
import math

import control
import numpy as np
import pytest

from auv_plant_sim.vehicle import Vehicle
from auv_rnf_controller.base import Measurements, Observation
from auv_rnf_controller.design_model import channel_model, design_states
from auv_rnf_controller.lqi import DEFAULT_WEIGHTS, Lqi
from auv_vehicles.capacity import capacity, heave_trim, steady_gains
from auv_vehicles.models import dive_heave_model, has_heave
from auv_vehicles.params import load_params

DT = 0.05
M_W = 36.85
"""[N·s] The Munk moment identified on the 6-DOF REMUS 100 (docs/results.md): pitch–heave unstable."""


def heave_set(m_w: float = M_W):
    p = load_params("remus100")
    return dataclasses.replace(p, values={**p.values, "M_w": m_w})


def test_only_a_set_with_a_heave_coefficient_has_heave_in_its_plant():
    assert not has_heave(load_params("remus100")) and has_heave(heave_set())
    assert Vehicle(load_params("remus100")).x.size == 6
    assert Vehicle(heave_set()).states == ("v", "r", "psi", "w", "q", "theta", "z")


def test_the_plant_of_a_set_with_heave_steps_as_python_controls_zoh_of_the_heave_plane():
    """Stern planes through the servo, no disturbance: the plant's pitch and depth, and its true
    state's dive [q, θ, z], are python-control's ZOH response of the heave plane to the fin angles
    the servo held over each step. The steering plane, with the rudder at 0, stays at rest."""
    p, dt = heave_set(), 0.01
    veh = Vehicle(p, dt=dt)
    steps = 300
    cmd = 0.02 * np.sign(np.sin(np.arange(steps) * dt * 2.0 * np.pi / 2.0) + 1e-9)
    fins, dive, meas = [], [], []
    for c in cmd:
        veh.step((0.0, float(c)))
        fins.append(veh.fins[1])
        dive.append(veh.true_state()["dive"])
        meas.append((veh.measure()["pitch"], veh.measure()["depth"]))
    m = dive_heave_model(p)
    sysd = control.c2d(control.ss(m.A, m.B.reshape(-1, 1), np.eye(4), np.zeros((4, 1))), dt, "zoh")
    ref = control.forced_response(sysd, U=np.append(fins, 0.0), X0=np.zeros(4)).states
    expect = ref[1:, 1:].T  # after each step: [q, θ, z]
    np.testing.assert_allclose(np.asarray(dive), expect, rtol=1e-9, atol=1e-12)
    np.testing.assert_allclose(np.asarray(meas), expect[:, 1:], rtol=1e-9, atol=1e-12)
    assert abs(expect[-1, 1]) > 1e-3 and not veh.diverged("depth")  # pitched, inside the model's range
    assert np.all(veh.true_state()["steer"] == 0.0)


def _augmented(A: np.ndarray, B: np.ndarray, out: int):
    n = A.shape[0]
    sysd = control.c2d(control.ss(A, B.reshape(-1, 1), np.eye(n), np.zeros((n, 1))), DT, "zoh")
    Aa = np.eye(n + 1)
    Aa[:n, :n] = sysd.A
    Aa[n, out] = -DT
    return Aa, np.vstack((sysd.B, [[0.0]]))


@pytest.mark.parametrize("channel, output, rate", [("depth", 3, 2), ("pitch", 2, 1)])
def test_the_heave_designs_gain_is_python_controls_dlqr_on_w_q_theta_z_and_the_fin(channel, output, rate):
    """The design state is [w, q, θ, (z,) δ]: the heave plane (python-control's ZOH of the
    continuous model built here from the heave plane and the servo lag), the output and the
    rate-weighted state where the paper's dive design has them (depth: θ; pitch: q)."""
    p = heave_set()
    m = dive_heave_model(p)
    keep = [0, 1, 2, 3] if channel == "depth" else [0, 1, 2]
    n, tau = len(keep), p.fins.time_constant
    A = np.zeros((n + 1, n + 1))
    A[:n, :n], A[:n, n], A[n, n] = m.A[np.ix_(keep, keep)], m.B[keep], -1.0 / tau
    B = np.zeros(n + 1)
    B[n] = 1.0 / tau
    Aa, Ba = _augmented(A, B, output)
    w = DEFAULT_WEIGHTS[channel]
    Q = np.zeros((n + 2, n + 2))
    Q[output, output], Q[rate, rate], Q[n + 1, n + 1] = w.q_output, w.q_rate, w.q_integral
    K, _, E = control.dlqr(Aa, Ba, Q, np.array([[w.r_input]]))
    lqi = Lqi(channel, p, DT, p.fins.max_angle, estimator=_filter(p, channel))
    assert lqi.states == design_states(p, channel)
    np.testing.assert_allclose(lqi.K, np.asarray(K).ravel(), rtol=1e-6, atol=1e-9)
    assert np.all(np.abs(E) < 1.0)
    open_loop = np.linalg.eigvals(channel_model(p, channel)[0])
    assert open_loop.real.max() > 0  # the identified M_w makes the plane unstable; the design holds it


def _filter(p, channel):
    from auv_rnf_controller.estimator import KalmanFilter, filter_model

    return KalmanFilter(filter_model(p, channel, DT))


def fossen_steady_dive(p, c: float) -> tuple[float, float, float]:
    """(w, θ, δs) of a dive at ż = c, no pitch rate: M ν̇ + N ν = b δ + [0, −W (z_G − z_B) θ] with
    ν̇ = 0 and ż = w − u₀ θ = c, solved from the table's coefficients."""
    m, xg, u0, BG = p["m"], p["x_G"], p["u0"], p["W"] * (p["z_G"] - p["z_B"])
    Zw, Zq, Zd = p["Y_v"], -p["Y_r"], -p["Y_delta"]  # remus100 gives no heave forces: the mirrored sway ones
    N = np.array([[-Zw, -m * u0 - Zq], [-p["M_w"], m * xg * u0 - p["M_q"]]])
    b = np.array([Zd, p["M_delta"]])
    # N [w, 0] − b δ + [0, BG θ] = 0 and w − u0 θ = c
    lhs = np.array([[N[0, 0], 0.0, -b[0]], [N[1, 0], BG, -b[1]], [1.0, -u0, 0.0]])
    w, theta, delta = np.linalg.solve(lhs, np.array([0.0, 0.0, c]))
    return w, theta, delta


def test_the_capacity_of_a_set_with_heave_holds_its_steady_dive():
    """The pitch and sink rate per unit stern plane are the steady dive's; the depth rate the
    smaller of the sink on half the planes and u₀ θ_max."""
    p = heave_set()
    w, theta, delta = fossen_steady_dive(p, 1.0)
    assert steady_gains(p)[1] == pytest.approx(theta / delta, rel=1e-9)
    assert heave_trim(p)[1] == pytest.approx(1.0 / delta, rel=1e-9)
    cap = capacity(p)
    assert cap.depth_rate == pytest.approx(min(abs(1.0 / delta) * 0.5 * p.fins.max_angle, p["u0"] * math.radians(15.0)))
    weak = dataclasses.replace(p, fins=dataclasses.replace(p.fins, max_angle=0.05))  # small planes: uncapped
    assert capacity(weak).depth_rate == pytest.approx(abs(1.0 / delta) * 0.5 * 0.05, rel=1e-9)
    assert capacity(weak).depth_rate < weak["u0"] * math.radians(15.0)


def test_a_steady_dive_is_fossens_trim_with_heave():
    """ż_r = c constant: the LQI's reference state is the steady dive solved by hand."""
    p, c = heave_set(), 0.2
    u0 = p["u0"]
    w, theta, delta = fossen_steady_dive(p, c)
    lqi = Lqi("depth", p, DT, p.fins.max_angle, estimator=_filter(p, "depth"))
    z = 1.0
    obs = Observation(0, 0.0, z, Measurements(pitch=0.0, depth=z), (z + c * DT, z + 2 * c * DT))
    xr = lqi._reference_state(obs)
    s = lqi.states
    assert xr[s.index("z")] == z and xr[s.index("q")] == pytest.approx(0.0, abs=1e-12)
    assert xr[s.index("w")] == pytest.approx(w, rel=1e-9)
    assert xr[s.index("theta")] == pytest.approx(theta, rel=1e-9)
    assert xr[-1] == pytest.approx(delta, rel=1e-9)
    assert theta != pytest.approx(-c / u0, rel=1e-3)  # w = 0 would give the paper's θ = −ż/u₀


def test_the_true_state_lqi_refuses_a_design_with_heave_saying_why():
    with pytest.raises(ValueError, match="heave velocity w .*sim/true_state") as exc:
        Lqi("depth", heave_set(), DT, 0.26)
    assert str(exc.value).endswith("; fly it on the estimate (state: estimated)")
    Lqi("yaw", heave_set(), DT, 0.26)  # steering has no heave


def fossen_pitch_hold(p, theta: float) -> tuple[float, float]:
    """(w, δs) holding a pitch θ at q = 0: M ν̇ + N ν = b δ + [0, −W (z_G − z_B) θ] with ν̇ = 0, ν = [w, 0],
    solved from the table's coefficients (the heave forces mirrored from sway, as remus100 gives none)."""
    BG = p["W"] * (p["z_G"] - p["z_B"])
    Zw, Zd = p["Y_v"], -p["Y_delta"]
    # −Z_w w − Z_δ δ = 0 and −M_w w − M_δ δ + BG θ = 0
    lhs = np.array([[-Zw, -Zd], [-p["M_w"], -p["M_delta"]]])
    w, delta = np.linalg.solve(lhs, np.array([0.0, -BG * theta]))
    return w, delta


def test_a_held_pitch_with_heave_is_fossens_trim():
    """A pitch reference held at θ_r: the LQI's reference state is θ_r, q = 0 and the (w, δs) that hold
    it against the restoring moment, solved by hand; a ramp's rate is q_r."""
    p, theta = heave_set(), 0.1
    w, delta = fossen_pitch_hold(p, theta)
    lqi = Lqi("pitch", p, DT, p.fins.max_angle, estimator=_filter(p, "pitch"))
    s = lqi.states
    xr = lqi._reference_state(Observation(0, 0.0, theta, Measurements(pitch=0.0), (theta, theta)))
    assert xr[s.index("theta")] == theta and xr[s.index("q")] == 0.0
    assert xr[s.index("w")] == pytest.approx(w, rel=1e-9) and xr[-1] == pytest.approx(delta, rel=1e-9)
    assert w != pytest.approx(0.0, abs=1e-6)
    ramp = lqi._reference_state(Observation(0, 0.0, theta, Measurements(pitch=0.0), (theta + 0.01 * DT,) * 2))
    assert ramp[s.index("theta")] == theta and ramp[s.index("q")] == pytest.approx(0.01, rel=1e-9)


def test_the_oracle_refuses_a_design_with_heave_and_the_mpc_kind_plans_on_it():
    """The oracle reads sim/true_state (no w): refused with the reason; the deployable MPC plans on the
    filter's [w, q, θ, z, δ], the heave plane's states, stepped as python-control's ZOH does."""
    from auv_rnf_controller.mpc import EstimatedMpc
    from auv_rnf_controller.oracle import Oracle

    p = heave_set()
    with pytest.raises(ValueError, match=r"^MPC oracle: the depth design of set '.*' has the heave velocity w as a state, "
                                         r"which sim/true_state does not carry; fly the kind 'mpc' \(on the estimate\)$"):
        Oracle("depth", p, DT)
    mpc = EstimatedMpc("depth", p, DT, _filter(p, "depth"))
    assert mpc.n == 5 and mpc.step_model.idx == [0, 1, 2, 3]
    m, h, a = dive_heave_model(p), mpc.h, mpc.step_model.alpha
    sysd = control.c2d(control.ss(m.A, np.column_stack((m.B, m.E)), np.eye(4), np.zeros((4, 3))), h, "zoh")
    np.testing.assert_allclose(mpc.step_model.M[:4, :4], sysd.A, rtol=1e-9, atol=1e-12)
    np.testing.assert_allclose(mpc.step_model.N[:4], np.asarray(sysd.B)[:, 0] * a, rtol=1e-9, atol=1e-12)
    np.testing.assert_allclose(mpc.step_model.G[:4], np.asarray(sysd.B)[:, 1:], rtol=1e-9, atol=1e-12)


def test_each_channels_design_states_are_named_with_the_fin_last():
    """The design state by name (the LQI finds its rate state and the MPC its fin by these): the
    plane's kept states in the plane's order, then the fin angle ``delta``, which the servo lag
    adds (docs/physics.md); with heave the dive plane keeps w."""
    p = load_params("paper")
    assert design_states(p, "rudder") == ("delta",)
    assert design_states(p, "yaw") == ("v", "r", "psi", "delta")
    assert design_states(p, "pitch") == ("q", "theta", "delta")
    assert design_states(p, "depth") == ("q", "theta", "z", "delta")
    assert design_states(heave_set(), "pitch") == ("w", "q", "theta", "delta")
    assert design_states(heave_set(), "depth") == ("w", "q", "theta", "z", "delta")


def test_the_gyro_of_a_plant_with_heave_reads_q_not_w_and_w_diverges_only_past_its_limit():
    """x = [v, r, ψ, w, q, θ, z]: the gyro's pitch rate is q (index 4), not the heave velocity w
    (index 3); a |w| of exactly 20 m/s is still in range, one just beyond it leaves the model's."""
    veh = Vehicle(heave_set())
    veh.x[:] = [0.0, 0.03, 0.0, 0.5, 0.02, 0.0, 0.0]
    assert veh._true_rates() == (0.0, 0.02, 0.03)
    at_limit = np.array([0.0, 0.0, 0.0, 20.0, 0.0, 0.0, 0.0])
    veh._check_divergence(at_limit)
    assert not veh.diverged("depth")
    veh._check_divergence(at_limit + np.array([0.0, 0.0, 0.0, 1e-9, 0.0, 0.0, 0.0]))
    assert veh.diverged("depth") and not veh.diverged("yaw")
