"""Oracle: constrained model-predictive control on the true plant, the best-achievable reference.

It reads the simulator's noise-free state (``Observation.true_state``) and designs on the
true (possibly perturbed) model, like the LQI, but it also knows the fin servo exactly:

* Prediction model: the plant's own step composed ``substeps`` times with the command
  held (the servo's exact first-order lag moves the fin first, then the exact ZOH of the
  linear model advances with the new fin angle), so in the servo's linear range the
  prediction at the control instants is the simulator's, not an approximation of it.
* Constraints: |u_k| ≤ max_angle and |u_k − δ_k| ≤ ρ = max_rate·h / (1 − e^(−h/τ)), with
  δ_k the predicted fin angle. Within that bound the servo's first plant step (its
  largest move towards the command) stays under max_rate·h, so the rate limit never
  acts and the linear prediction holds; the saturation never acts either.
* Cost over the horizon N (the reference known over all of it, ``ref_preview``):
  Σ q (y_k − r_k)² + r_u u_k² + r_Δ (u_k − u_{k−1})², with yaw errors wrapped.
  Move blocking: the first ``moves // 2`` moves are free steps, the rest of the horizon
  is split into equal blocks, so the QP has ``moves`` variables whatever N is.
* Offset-free: the moment and current disturbances are unknown. Each step the residual
  of the last one-step prediction (computed with the servo's exact nonlinear step) is
  projected by least squares onto the disturbance columns of the composed model and
  low-passed with time constant ``disturbance_tau``; the estimate is held constant over
  the horizon.

The condensed QP (variables: the blocked moves) has fixed matrices; each step only its
linear term and bounds change (``update(q=, l=, u=)``). When the unconstrained optimum
already meets every constraint it is the constrained optimum, and the QP solver is not
called; otherwise OSQP solves it, warm-started. The first move is then projected onto its
own bounds, so the command meets them exactly whatever the solver's tolerance.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy import sparse
from scipy.linalg import solve_discrete_are

from auv_rnf_controller.base import ControlOutput, Observation, channel_state, wrap_angle
from auv_rnf_controller.design_model import OUTPUT, design_states, plane_model, plane_states
from auv_rnf_controller.fin_model import servo_path
from auv_vehicles.models import discretize
from auv_vehicles.params import VehicleParams

MAX_HORIZON = 400
"""Longest horizon a setting may ask for [control steps]; the preview must be as long."""
DEFAULT_HORIZON = 60
"""Prediction horizon of a section that names none [control steps]: the preview the oracle asks of the
graph by default (a section that sets ``horizon`` gets that much)."""


@dataclass(frozen=True)
class OracleSettings:
    """Horizon, cost weights and solver limits (docs/oracle.md).

    Weights are relative to the output error's (``q_output`` per unit² of the output:
    rad² for angles, m² for depth); fin terms per rad².
    """

    horizon: int = DEFAULT_HORIZON
    moves: int = 16
    q_output: float = 1.0
    r_input: float = 1e-6
    r_move: float = 1e-3
    q_terminal: float = 0.0
    disturbance_tau: float = 0.01
    max_iter: int = 200
    eps: float = 1e-4


DEFAULT_SETTINGS = {
    "rudder": OracleSettings(r_input=0.0, r_move=1e-6),
    "yaw": OracleSettings(r_move=1e-2),
    "pitch": OracleSettings(r_move=1e-3),
    "depth": OracleSettings(r_move=0.3),
}
"""Per channel, chosen on tuning seeds 101–103 (200 s runs, docs/oracle.md)."""


@dataclass(frozen=True)
class StepModel:
    """One plant step h with the command held: z⁺ = M z + N c + G w over z = [x…, δ]."""

    M: np.ndarray
    N: np.ndarray
    G: np.ndarray
    out: int
    idx: list[int]
    alpha: float


DISTURBANCE_INPUTS = {"rudder": (), "yaw": ("Y_ext", "N_ext"), "pitch": ("M_ext",), "depth": ("M_ext", "w_c")}
"""The plane model's disturbance inputs the oracle plans with, per channel, in the order of its ``w``."""


def plant_step_model(p: VehicleParams, channel: str, h: float) -> StepModel:
    """The simulator's plant step for a channel's states (servo lag first, then the exact ZOH)."""
    alpha = 1.0 - math.exp(-h / p.fins.time_constant)
    if channel == "rudder":
        return StepModel(np.array([[1.0 - alpha]]), np.array([alpha]), np.zeros((1, 0)), 0, [], alpha)
    m = plane_model(p, channel)
    idx = plane_states(m, channel)
    out = [m.states[i] for i in idx].index(OUTPUT[channel])
    wcols = [m.disturbances.index(d) for d in DISTURBANCE_INPUTS[channel]]
    n = len(idx)
    inputs = np.column_stack((m.B[idx], m.E[np.ix_(idx, wcols)]))
    Ad, Bd = discretize(m.A[np.ix_(idx, idx)], inputs, h)
    M = np.zeros((n + 1, n + 1))
    M[:n, :n], M[:n, n], M[n, n] = Ad, Bd[:, 0] * (1.0 - alpha), 1.0 - alpha
    N = np.concatenate((Bd[:, 0] * alpha, [alpha]))
    G = np.vstack((Bd[:, 1:], np.zeros((1, len(wcols)))))
    return StepModel(M, N, G, out, idx, alpha)


def compose(step: StepModel, substeps: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(Φ, Γ, Γ_w) of one control step: ``substeps`` plant steps, command and disturbance held."""
    n = step.M.shape[0]
    Phi, Gam, Gw = np.eye(n), np.zeros(n), np.zeros_like(step.G)
    for _ in range(substeps):
        Phi, Gam, Gw = step.M @ Phi, step.M @ Gam + step.N, step.M @ Gw + step.G
    return Phi, Gam, Gw


def block_starts(horizon: int, moves: int) -> np.ndarray:
    """First step of each move block: ``moves // 2`` single steps, then equal blocks to the horizon."""
    if moves >= horizon:
        return np.arange(horizon)
    single = moves // 2
    rest = np.linspace(single, horizon, moves - single + 1)[:-1]
    return np.unique(np.concatenate((np.arange(single), np.round(rest).astype(int))))


def blocking_matrix(horizon: int, starts: np.ndarray) -> np.ndarray:
    """T (N × M): u = T v holds move i from starts[i] until the next start."""
    T = np.zeros((horizon, starts.size))
    for i, s in enumerate(starts):
        end = starts[i + 1] if i + 1 < starts.size else horizon
        T[s:end, i] = 1.0
    return T


def stacked_prediction(Phi: np.ndarray, Gam: np.ndarray, Gw: np.ndarray,
                       horizon: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Sx, Su, Sd with [z_1; …; z_N] = Sx z_0 + Su [u_0 … u_{N−1}] + Sd w (w held)."""
    n, nw = Phi.shape[0], Gw.shape[1]
    Sx, Su, Sd = np.zeros((horizon * n, n)), np.zeros((horizon * n, horizon)), np.zeros((horizon * n, nw))
    P, W, impulse = np.eye(n), np.zeros((n, nw)), [Gam]
    for _ in range(1, horizon):
        impulse.append(Phi @ impulse[-1])  # Φ^j Γ
    for k in range(horizon):
        W, P = Phi @ W + Gw, Phi @ P
        rows = slice(k * n, (k + 1) * n)
        Sx[rows], Sd[rows] = P, W
        Su[rows, : k + 1] = np.column_stack(impulse[k::-1])
    return Sx, Su, Sd


class Oracle:
    """Controller protocol; needs ``obs.true_state`` and a preview as long as the horizon."""

    reads_true_state = True
    """The oracle's state is ``sim/true_state``, which has no heave velocity: it refuses a design with heave."""

    def __init__(self, channel: str, params: VehicleParams, dt: float, settings: OracleSettings | None = None,
                 plant_dt: float = 0.01) -> None:
        self.channel, self.dt, self.p = channel, dt, params
        self.s = settings or DEFAULT_SETTINGS[channel]
        self.substeps = max(1, int(round(dt / plant_dt)))
        self.h = dt / self.substeps
        lim = params.fins
        self.u_max = lim.max_angle
        self.step_model = plant_step_model(params, channel, self.h)
        if self.reads_true_state and "w" in design_states(params, channel):
            raise ValueError(f"MPC oracle: the {channel} design of set '{params.name}' has the heave velocity w as "
                             "a state, which sim/true_state does not carry; fly the kind 'mpc' (on the estimate)")
        self.rate_bound = lim.max_rate * self.h / self.step_model.alpha
        self.Phi, self.Gam, self.Gw = compose(self.step_model, self.substeps)
        self.n, self.nw = self.Phi.shape[0], self.Gw.shape[1]
        self._estimator_setup()
        self._qp_setup()
        self.reset()

    # --- set-up ---------------------------------------------------------------------------------

    def _estimator_setup(self) -> None:
        """The exact one-step prediction pieces and the least-squares map of its residual.

        On the rudder (no plant states, no disturbance input) they are empty and never read.
        """
        n, sm = self.n - 1, self.step_model
        Ax, bx = sm.M[:n, :n], sm.N[:n] / sm.alpha  # plant block and fin column of the ZOH
        self._AxS = np.linalg.matrix_power(Ax, self.substeps)
        self._Bsub = np.column_stack([np.linalg.matrix_power(Ax, self.substeps - 1 - j) @ bx
                                      for j in range(self.substeps)])
        self._pinv = np.linalg.pinv(self.Gw[:n])
        self._beta = 1.0 - math.exp(-self.dt / self.s.disturbance_tau)
        alpha, dmax = sm.alpha, self.p.fins.max_rate * self.h
        self._servo = (self.u_max, dmax, alpha)

    def _qp_setup(self) -> None:
        s, n, N = self.s, self.n, self.s.horizon
        self.starts = block_starts(N, s.moves)
        T = blocking_matrix(N, self.starts)
        Sx, Su, Sd = stacked_prediction(self.Phi, self.Gam, self.Gw, N)
        self.Sx, self.Su, self.Sd, self.T = Sx, Su, Sd, T
        Cy = np.kron(np.eye(N), np.eye(n)[self.step_model.out])
        Gy = Cy @ Su @ T
        D = np.eye(N) - np.eye(N, k=-1)
        DT = D @ T
        H = s.q_output * Gy.T @ Gy + s.r_input * T.T @ T + s.r_move * DT.T @ DT
        # f = F @ [z0, w, u_prev, r_1 … r_N]
        F = np.hstack((s.q_output * Gy.T @ Cy @ Sx, s.q_output * Gy.T @ Cy @ Sd,
                       -s.r_move * DT.T[:, :1], -s.q_output * Gy.T))
        if s.q_terminal > 0:
            dH, dF = self._terminal_terms(Sx, Su @ T, Sd)
            H, F = H + dH, F + dF
        # The optimum does not change with the cost's scale, but OSQP's dual tolerance does:
        # scaled to a unit largest curvature, eps means the same on every channel.
        scale = 1.0 / float(np.max(np.diag(H)))
        H, F = 0.5 * scale * (H + H.T), scale * F
        # Rate rows at block starts: u_s − δ_s, δ_0 the measured fin, δ_k = a^k δ_0 + (Su u)_δ.
        Ldelta = np.zeros((N, N))
        Ldelta[1:] = Su[np.arange(N - 1) * n + (n - 1)]
        A_rate = ((np.eye(N) - Ldelta) @ T)[self.starts]
        a = self.Phi[n - 1, n - 1]
        self._a_pow = a ** self.starts.astype(float)
        m = self.starts.size
        self.A = np.vstack((np.eye(m), A_rate))
        self._l0 = np.concatenate((-self.u_max * np.ones(m), -self.rate_bound * np.ones(m)))
        self._u0 = -self._l0
        self.H, self.F = H, F
        self.K = -np.linalg.solve(H, F)
        self._m = m
        import osqp  # here, so scenario checks and the other kinds run without it

        self.qp = osqp.OSQP()
        # Adaptive ρ (refactoring the small KKT system now and then): with a fixed ρ the QPs
        # with many active bounds, the start of a saturation, ran into max_iter and a poor
        # answer there lost the unstable yaw.
        self.qp.setup(sparse.triu(sparse.csc_matrix(H), format="csc"), np.zeros(m), sparse.csc_matrix(self.A),
                      self._l0, self._u0, verbose=False, polishing=False, warm_starting=True, eps_abs=s.eps,
                      eps_rel=s.eps, max_iter=s.max_iter, adaptive_rho=True, adaptive_rho_interval=25,
                      check_termination=5)
        # An answer at max_iter is still a feasible-ish improvement on the warm start; the
        # first move is projected onto its bounds in any case.
        ok = osqp.SolverStatus
        self._usable = {int(ok.OSQP_SOLVED), int(ok.OSQP_SOLVED_INACCURATE), int(ok.OSQP_MAX_ITER_REACHED)}

    def _terminal_terms(self, Sx: np.ndarray, SuT: np.ndarray, Sd: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Cost beyond the horizon: (z_N − z_ss)ᵀ P (z_N − z_ss), P the unconstrained DARE's.

        z_ss is the steady state that holds y = r_N against the estimated disturbance; so a
        short horizon does not lose the unstable yaw or the slow depth beyond its end.
        """
        s, n, N = self.s, self.n, self.s.horizon
        C = np.eye(n)[self.step_model.out]
        Q = s.q_output * np.outer(C, C)
        R = np.array([[max(s.r_input + s.r_move, 1e-9 * s.q_output)]])
        P = s.q_terminal * solve_discrete_are(self.Phi, self.Gam.reshape(-1, 1), Q, R)
        # [[I − Φ, −Γ], [C, 0]] [z_ss; u_ss] = [Γ_w w; r]
        Kss = np.block([[np.eye(n) - self.Phi, -self.Gam.reshape(-1, 1)], [C.reshape(1, -1), np.zeros((1, 1))]])
        inv = np.linalg.inv(Kss)[:n]
        Mw, Mr = inv[:, :n] @ self.Gw, inv[:, n]
        last = slice((N - 1) * n, N * n)
        GN = SuT[last]
        dF_r = np.zeros((GN.shape[1], N))
        dF_r[:, -1] = -GN.T @ P @ Mr
        dF = np.hstack((GN.T @ P @ Sx[last], GN.T @ P @ (Sd[last] - Mw), np.zeros((GN.shape[1], 1)), dF_r))
        return GN.T @ P @ GN, dF

    def reset(self) -> None:
        self.w_hat = np.zeros(self.nw)
        self._last: tuple[np.ndarray, float] | None = None
        self.u_prev = 0.0
        self._warm = False
        self.solves = 0

    # --- per step -------------------------------------------------------------------------------

    def state(self, obs: Observation) -> np.ndarray:
        """z = [plant states of the channel…, its fin angle] from the true state."""
        return channel_state(obs, self.channel, self.step_model.idx, "MPC oracle")

    def _fin_path(self, delta: float, cmd: float) -> np.ndarray:
        """The servo's fin angles after each plant step of the last control step (exact, nonlinear)."""
        return servo_path(delta, cmd, self.substeps, *self._servo)

    def _update_disturbance(self, z: np.ndarray) -> None:
        """Low-passed least-squares disturbance from the residual of the last one-step prediction."""
        if self._last is None or not self.nw:
            return
        z_prev, cmd = self._last
        n = self.n - 1
        pred = self._AxS @ z_prev[:n] + self._Bsub @ self._fin_path(float(z_prev[n]), cmd)
        w_raw = self._pinv @ (z[:n] - pred)
        self.w_hat += self._beta * (w_raw - self.w_hat)

    def references(self, obs: Observation, y: float) -> np.ndarray:
        """r_1 … r_N from the preview (the last sample held if it is shorter), yaw unwrapped near y."""
        N = self.s.horizon
        prev = obs.ref_preview
        r = np.fromiter(prev[:N], float, min(N, len(prev))) if prev else np.full(1, obs.ref)
        if r.size < N:
            r = np.concatenate((r, np.full(N - r.size, r[-1])))
        if self.channel == "yaw":
            e0 = obs.ref - y
            r = r - (e0 - wrap_angle(e0))
        return r

    def plan(self, z: np.ndarray, r: np.ndarray) -> tuple[np.ndarray, bool, int]:
        """The blocked moves v for state z and references r; (v, constrained, solver iterations)."""
        f_in = np.concatenate((z, self.w_hat, [self.u_prev], r))
        v = self.K @ f_in
        lo_rate = self._a_pow * z[-1]
        Av = self.A @ v
        m = self._m
        if (np.all(np.abs(Av[:m]) <= self.u_max) and np.all(np.abs(Av[m:] - lo_rate) <= self.rate_bound)):
            self._warm = False
            return v, False, 0
        shift = np.concatenate((np.zeros(m), lo_rate))
        self.qp.update(q=self.F @ f_in, l=self._l0 + shift, u=self._u0 + shift)
        if not self._warm:
            self.qp.warm_start(x=v, y=np.zeros(2 * m))
        res = self.qp.solve(raise_error=False)
        self.solves += 1
        self._warm = True
        if res.info.status_val not in self._usable:
            return np.clip(v, -self.u_max, self.u_max), True, int(res.info.iter)
        return res.x, True, int(res.info.iter)

    def step(self, obs: Observation) -> ControlOutput:
        z = self.state(obs)
        self._update_disturbance(z)
        y = float(z[self.step_model.out])
        r = self.references(obs, y)
        v, constrained, iters = self.plan(z, r)
        delta = float(z[-1])
        lo = max(-self.u_max, delta - self.rate_bound)
        hi = min(self.u_max, delta + self.rate_bound)
        u = min(max(float(v[0]), lo), hi)
        self._last, self.u_prev = (z, u), u
        e = obs.ref - y
        e = wrap_angle(e) if self.channel == "yaw" else e
        return ControlOutput(u, {"saturated": float(abs(u) >= 0.999 * self.u_max), "error": e,
                                 "constrained": float(constrained), "qp_iter": float(iters)})

    def predict(self, z: np.ndarray, v: np.ndarray, w: np.ndarray | None = None) -> np.ndarray:
        """Predicted outputs y_1 … y_N for state z, blocked moves v and disturbance w (default the estimate)."""
        w = self.w_hat if w is None else w
        Z = self.Sx @ z + self.Su @ (self.T @ v) + self.Sd @ w
        return Z[self.step_model.out::self.n]
