"""A discrete Kalman filter on a channel's design model: the state a controller flies on when it has
no simulator's true state (docs/physics.md, "Estimation").

The model is the LQI's (:func:`auv_rnf_controller.lqi.channel_model`: the plane's states the
channel keeps and the fin angle δ behind the servo's first-order lag, the input the fin command
u), augmented with the disturbances as random-walk states entering through the plane model's
disturbance columns (:attr:`auv_vehicles.models.LinearModel.E`), and with the gyro's bias when it
reads the angular rate:

========  ===============================  ================================  ============
channel   state x                          measurement z                     gyro (opt.)
========  ===============================  ================================  ============
rudder    [δ]                              [δr]                              —
yaw       [v, r, ψ, δ, N_ext]              [ψ, δr]                           r + b_r
pitch     [q, θ, δ, M_ext]                 [θ, δs]                           q + b_q
depth     [q, θ, z, δ, M_ext, w_c]         [θ, z, δs]                        q + b_q
========  ===============================  ================================  ============

(the gyro adds its bias b as the last state, a random constant). Signs and units are the
models' (:mod:`auv_vehicles.models`): NED/FRD, N_ext and M_ext in N·m, w_c in m/s positive down.

Discretisation at the control period h with the command held: (F, Γ) is the exact ZOH of the
augmented continuous model (:func:`auv_vehicles.models.discretize`); Q is Van Loan's exact
discretisation of the continuous process noise: each disturbance driven by white noise of
intensity 2σ²/τ (the driving noise of the simulator's Gauss–Markov process of std σ and time
constant τ, held as a random walk), the fin angle by a small intensity for what the linear lag
leaves out (the servo's rate limit, its plant-step sampling). R is diagonal: the sensors'
white-noise variances. Each control step::

    predict   x⁻ = F x + Γ u_{k−1},      P⁻ = F P Fᵀ + Q
    update    ν = z − H x⁻ (ψ wrapped to [−π, π)),  S = H P⁻ Hᵀ + R,  K = P⁻ Hᵀ S⁻¹
              x = x⁻ + K ν,              P = (I − K H) P⁻ (I − K H)ᵀ + K R Kᵀ  (Joseph form)

A measurement entry that is not finite is left out of the update (the rows of the others stay);
with none left the step predicts only. Both are counted, and a non-finite command is taken as
zero and counted, so no NaN ever enters the state.

P's path does not depend on x, u or z: it is a function of P alone, step by step (predict, then an
update with the same measurements present), and on a fixed model it soon repeats bit for bit (a
fixed point, or a cycle of a few steps; measured on the shipped sets: within 40–1,500 steps without
the gyro). The filter remembers each step's result by the bytes of the P it started from, and
takes it instead of computing it again: the same floats, without the matrix products. A gyro's bias
is a random constant whose variance keeps shrinking (P never repeated in 24,000 steps on the shipped
sets), so a filter that reads the gyro computes every step.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from scipy.linalg import expm, solve_discrete_are

from auv_graph.contract import Measurements
from auv_rnf_controller.base import wrap_angle
from auv_rnf_controller.design_model import channel_model, plane_model
from auv_rnf_controller.fin_model import servo_constants, servo_path
from auv_vehicles.models import discretize
from auv_vehicles.params import VehicleParams


@dataclass(frozen=True)
class NoiseModel:
    """What the filter assumes of the sensors and the disturbances: the scenario's ``disturbance``
    section's names and units (docs/physics.md, "Disturbances"); the defaults are the paper suite's
    levels (:data:`auv_experiments.suite.DISTURBANCE`), a gyro's of navigation grade.
    ``fin_process``: the fin angle's process noise [rad/√s], what the linear servo lag leaves out;
    ``heave_process``: the heave velocity's [m/s/√s] on a plane with heave, what the fin force's path
    through that lag and any heave force leave out (without it the NEES against the simulator was ~48
    for 4 states: the w–q combination no modelled noise drives was taken as known)."""

    noise_yaw: float = 0.00035
    noise_pitch: float = 0.00017
    noise_depth: float = 0.02
    noise_fins: float = 0.001
    noise_gyro: float = 0.001
    gyro_bias: float = 0.001
    yaw_moment_sigma: float = 10.0
    yaw_moment_tau: float = 5.0
    pitch_moment_sigma: float = 10.0
    pitch_moment_tau: float = 5.0
    vertical_current_sigma: float = 0.05
    vertical_current_tau: float = 30.0
    current_speed: float = 0.3
    current_speed_sigma: float = 0.1
    current_speed_tau: float = 60.0
    current_direction_sigma: float = 0.3
    current_direction_tau: float = 120.0
    fin_process: float = 0.00002
    heave_process: float = 0.001


def cross_current_intensity(noise: NoiseModel) -> float:
    """[m²/s³] The intensity of the white acceleration of the current across the hull, whose change
    forces the sway and yaw as −M_RB ν̇_c (docs/physics.md, "Disturbances"): from c = V sin(β − ψ),
    dc = sin(β − ψ) dV + V cos(β − ψ) dβ, averaged over the heading, each Gauss–Markov process
    driven at 2σ²/τ."""
    q_speed = 2.0 * noise.current_speed_sigma**2 / noise.current_speed_tau
    q_direction = 2.0 * noise.current_direction_sigma**2 / noise.current_direction_tau
    return 0.5 * (q_speed + noise.current_speed**2 * q_direction)


MEASURED = {"rudder": ("rudder",), "yaw": ("yaw", "rudder"), "pitch": ("pitch", "stern"),
            "depth": ("pitch", "depth", "stern")}
"""The :class:`Measurements` fields each channel's filter reads, in the order of z."""
DISTURBANCES = {"rudder": (), "yaw": ("N_ext",), "pitch": ("M_ext",), "depth": ("M_ext", "w_c")}
"""The plane model's disturbance inputs each channel's filter estimates (names of ``LinearModel.disturbances``)."""
_MEASURED_STATE = {"yaw": "psi", "pitch": "theta", "depth": "z", "rudder": "delta", "stern": "delta"}
_RATE_STATE = {"yaw": "r", "pitch": "q", "depth": "q"}


def _level(noise: NoiseModel, disturbance: str) -> tuple[float, float]:
    """(σ, τ) of a disturbance input."""
    name = {"N_ext": "yaw_moment", "M_ext": "pitch_moment", "w_c": "vertical_current"}[disturbance]
    return getattr(noise, f"{name}_sigma"), getattr(noise, f"{name}_tau")


def _sensor_sigma(noise: NoiseModel, field: str) -> float:
    return {"yaw": noise.noise_yaw, "pitch": noise.noise_pitch, "depth": noise.noise_depth,
            "rudder": noise.noise_fins, "stern": noise.noise_fins, "rate": noise.noise_gyro}[field]


def van_loan(A: np.ndarray, Qc: np.ndarray, h: float) -> tuple[np.ndarray, np.ndarray]:
    """(F, Q_d) of ẋ = A x + w, E[w wᵀ] = Qc δ(t): F = e^{Ah}, Q_d = ∫₀ʰ e^{As} Qc e^{Aᵀs} ds (Van Loan 1978)."""
    n = A.shape[0]
    M = np.zeros((2 * n, 2 * n))
    M[:n, :n], M[:n, n:], M[n:, n:] = -A, Qc, A.T
    E = expm(M * h)
    F = E[n:, n:].T
    Q = F @ E[:n, n:]
    return F, 0.5 * (Q + Q.T)


@dataclass(frozen=True)
class FilterModel:
    """x⁺ = F x + Γ u + w (E[wwᵀ] = Q), z = H x + v (E[vvᵀ] = R); ``wrapped``: the rows of z that are
    angles compared on the circle; ``x0``, ``P0``: the start (at rest, the disturbances at their
    stationary spread, the plant states at the filter's steady-state spread). ``servo``: (plant
    steps per period, max angle, max change per step, lag factor) of the fin servo
    (:mod:`auv_rnf_controller.fin_model`); ``lag``: 1 − e^(−h/τ), the linear lag's share over a period."""

    F: np.ndarray
    G: np.ndarray
    Q: np.ndarray
    H: np.ndarray
    R: np.ndarray
    states: tuple[str, ...]
    measured: tuple[str, ...]
    wrapped: np.ndarray
    x0: np.ndarray
    P0: np.ndarray
    servo: tuple[int, float, float, float]
    lag: float

    @property
    def fin(self) -> int:
        """The fin angle's index in x."""
        return self.states.index("delta")

    def effective_command(self, delta: float, u: float) -> float:
        """The command that moves the linear lag from ``delta`` to where the servo's rate limit and
        saturation take the fin over the period (``u`` itself while neither acts)."""
        end = float(servo_path(delta, u, *self.servo)[-1])
        return delta + (end - delta) / self.lag


def filter_model(p: VehicleParams, channel: str, dt: float, noise: NoiseModel | None = None,
                 rates: bool = False, plant_dt: float = 0.01) -> FilterModel:
    """The filter of a channel's design model at control period ``dt`` (``rates``: it reads the gyro;
    ``plant_dt``: the servo's step)."""
    noise = noise or NoiseModel()
    A, B, _, idx = channel_model(p, channel)
    plane = plane_model(p, channel)
    names = tuple(plane.states[i] for i in idx) if plane is not None else ()
    dist = DISTURBANCES[channel]
    n = A.shape[0]
    rates = rates and channel in _RATE_STATE
    states = names + ("delta",) + dist + (("gyro_bias",) if rates else ())
    N = len(states)
    Ac, Bc = np.zeros((N, N)), np.zeros(N)
    Ac[:n, :n], Bc[:n] = A, B
    qc = np.zeros(N)
    qc[n - 1] = noise.fin_process**2
    if "w" in names:
        qc[names.index("w")] = noise.heave_process**2
    Qc = np.zeros((N, N))
    if channel == "yaw":  # the current's change: the force −m v̇_c in sway, −m x_G v̇_c in yaw
        g = np.zeros(N)
        g[: n - 1] = plane.E[idx][:, :2] @ np.array([-p["m"], -p["m"] * p["x_G"]])
        Qc += cross_current_intensity(noise) * np.outer(g, g)
    P0 = np.zeros(N)
    for j, d in enumerate(dist):
        col = plane.disturbances.index(d)
        Ac[: n - 1, n + j] = plane.E[idx, col]
        sigma, tau = _level(noise, d)
        qc[n + j], P0[n + j] = 2.0 * sigma**2 / tau, sigma**2
    if rates:
        P0[-1] = noise.gyro_bias**2
    F, Gam = discretize(Ac, Bc, dt)
    _, Q = van_loan(Ac, Qc + np.diag(qc), dt)
    measured = MEASURED[channel] + (("rate",) if rates else ())
    H = np.zeros((len(measured), N))
    for i, m in enumerate(measured):
        H[i, states.index(_RATE_STATE[channel] if m == "rate" else _MEASURED_STATE[m])] = 1.0
        if m == "rate":
            H[i, -1] = 1.0
    R = np.diag([_sensor_sigma(noise, m) ** 2 for m in measured])
    wrapped = np.array([m == "yaw" for m in measured])
    # The steady-state predicted covariance, on the disturbances' (and bias') stationary spread.
    P_ss = solve_discrete_are(F.T, H.T, Q + 1e-12 * np.eye(N), R)
    substeps = max(1, int(round(dt / plant_dt)))
    servo = (substeps, *servo_constants(p.fins, dt / substeps))
    lag = 1.0 - math.exp(-dt / p.fins.time_constant)
    return FilterModel(F, Gam, Q, H, R, states, measured, wrapped, np.zeros(N), P_ss + np.diag(P0), servo, lag)


COVARIANCE_STEPS_KEPT = 2048
"""How many covariance steps of each kind a filter remembers; past that it forgets them all and starts
again (a repeating path fits in far fewer)."""


def _remembered(memo: dict | None, P: np.ndarray, step):
    """``step(P)`` for the covariance ``P``, from ``memo`` when this P was seen before (the same bytes,
    so the same floats); what is remembered is read-only, so no caller can change it in place.
    ``memo`` None: computed every time."""
    if memo is None:
        return step(P)
    key = P.tobytes()
    out = memo.get(key)
    if out is None:
        if len(memo) >= COVARIANCE_STEPS_KEPT:
            memo.clear()
        out = step(P)
        for a in out if isinstance(out, tuple) else (out,):
            a.flags.writeable = False
        memo[key] = out
    return out


def _covariance_update(P: np.ndarray, H: np.ndarray, R: np.ndarray, eye: np.ndarray
                       ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(K, S, P) of an update with the rows H, R (module docstring; Joseph form)."""
    S = H @ P @ H.T + R
    K = np.linalg.solve(S, H @ P).T  # P Hᵀ S⁻¹ (S, P symmetric)
    IKH = eye - K @ H
    return K, S, IKH @ P @ IKH.T + K @ R @ K.T


def measurement_vector(channel: str, meas: Measurements, rate: float | None = None) -> np.ndarray:
    """z of a channel's filter from the controller's measurements (``rate``: the gyro's r or q, if read)."""
    z = [getattr(meas, f) for f in MEASURED[channel]]
    return np.array(z + ([rate] if rate is not None else []), dtype=float)


class KalmanFilter:
    """The filter of the module docstring on a :class:`FilterModel`; ``counts`` what it refused."""

    def __init__(self, model: FilterModel) -> None:
        self.model = model
        self._eye = np.eye(model.x0.size)
        self._wrapped = np.flatnonzero(model.wrapped)
        remember = "gyro_bias" not in model.states  # the module docstring: P never repeats with it
        self._predicted: dict[bytes, np.ndarray] | None = {} if remember else None
        self._updated: dict[bytes, tuple[np.ndarray, np.ndarray, np.ndarray]] | None = {} if remember else None
        self.reset()

    def reset(self) -> None:
        """Back to the model's start (x0, P0); the next step updates without predicting."""
        self.x = self.model.x0.copy()
        self.P = self.model.P0.copy()
        self.started = False
        self.innovation = np.zeros(0)
        self.S = np.zeros((0, 0))
        self.counts = {"skipped_updates": 0, "dropped_measurements": 0, "rejected_commands": 0}

    def predict(self, u: float) -> None:
        """One control period with the command ``u`` held (a non-finite one counted and taken as 0),
        through the servo's limits (:meth:`FilterModel.effective_command`)."""
        if not math.isfinite(u):
            self.counts["rejected_commands"] += 1
            u = 0.0
        m = self.model
        u = m.effective_command(float(self.x[m.fin]), u)
        self.x = m.F @ self.x + m.G * u
        self.P = _remembered(self._predicted, self.P, lambda P: m.F @ P @ m.F.T + m.Q)

    def update(self, z: Sequence[float]) -> bool:
        """The measurement z (``model.measured`` order); its non-finite entries left out. False: none was used."""
        m = self.model
        z = np.asarray(z, dtype=float)
        ok = np.isfinite(z)
        if not ok.all():
            self.counts["dropped_measurements"] += int((~ok).sum())
        if not ok.any():
            self.counts["skipped_updates"] += 1
            self.innovation, self.S = np.zeros(0), np.zeros((0, 0))
            return False
        if ok.all():  # the usual set: the model's own H, R and wrapped rows, no re-indexing
            wrapped, nu = self._wrapped, z - m.H @ self.x
            K, S, P = _remembered(self._updated, self.P, lambda P: _covariance_update(P, m.H, m.R, self._eye))
        else:
            H, R = m.H[ok], m.R[np.ix_(ok, ok)]
            wrapped, nu = np.flatnonzero(m.wrapped[ok]), z[ok] - H @ self.x
            K, S, P = _covariance_update(self.P, H, R, self._eye)
        for i in wrapped:
            nu[i] = wrap_angle(nu[i])
        self.x = self.x + K @ nu
        self.P = P
        self.innovation, self.S = nu, S
        return True

    def step(self, u_prev: float, z: Sequence[float]) -> np.ndarray:
        """Predict over the last period with its command ``u_prev`` (not on the first step), then update
        with z; the estimate x."""
        if self.started:
            self.predict(u_prev)
        self.started = True
        self.update(z)
        return self.x

    def nis(self) -> float:
        """The last update's normalised innovation squared νᵀ S⁻¹ ν (NaN after a skipped one)."""
        if self.innovation.size == 0:
            return math.nan
        return float(self.innovation @ np.linalg.solve(self.S, self.innovation))
