"""Linear steering and dive-plane models (Fossen 1994/2011; Healey & Lienard 1993).

Sign conventions, written down once for the whole stack:

* Frames: NED earth frame, body frame FRD (x forward, y starboard, z down), Euler ZYX.
  Yaw ψ positive turning to starboard (clockwise seen from above), pitch θ positive
  nose up, depth z positive down.
* Fins: rudder δr and stern planes δs in rad, signs as in the parameter set: the
  control derivatives Y_δ, N_δ, M_δ say what a positive deflection does. In the
  ``paper`` set N_δ = M_δ = −76 N·m/rad: a positive rudder turns the bow to port,
  positive stern planes pitch the nose down (and so increase depth).
* Steering, x = [v, r, ψ], input δr, disturbance w = [Y_ext [N], N_ext [N·m]]:
  M ν̇ + N(u₀) ν = b δr + w, ψ̇ = r, with
  M = [[m − Y_v̇, m x_G − Y_ṙ], [m x_G − N_v̇, I_z − N_ṙ]],
  N = [[−Y_v, m u₀ − Y_r], [−N_v, m x_G u₀ − N_r]], b = [Y_δ, N_δ].
  v is the sway velocity relative to the water: a constant current does not change
  these dynamics (it only moves the vehicle over ground); a changing current enters
  as the force −M_RB ν̇_c, which :mod:`disturbance` adds to w.
* Dive plane, x = [q, θ, z], input δs, disturbance w = [M_ext [N·m], w_c [m/s]]:
  (I_y − M_q̇) q̇ = (M_q − m x_G u₀) q − W (z_G − z_B) θ + M_δ δs + M_ext,
  θ̇ = q, ż = −u₀ θ + w_c (vertical current, positive down).
* Dive plane with heave (:func:`dive_heave_model`), x = [w, q, θ, z], the same input and
  disturbance: M [ẇ, q̇] + N(u₀) [w, q] = b δs + [0, −W (z_G − z_B) θ + M_ext], θ̇ = q,
  ż = w − u₀ θ + w_c, with
  M = [[m − Z_ẇ, −m x_G − Z_q̇], [−m x_G − M_ẇ, I_y − M_q̇]],
  N = [[−Z_w, −m u₀ − Z_q], [−M_w, m x_G u₀ − M_q]], b = [Z_δ, M_δ]. The heave
  coefficients a set does not give are its sway ones mirrored (:data:`HEAVE_MIRROR`: an
  axisymmetric hull, heave ↔ sway and pitch ↔ −yaw, the stern planes' force opposite to the
  rudder's for the same sign of moment). With w held at zero its (q, θ, z) rows are
  :func:`dive_model`'s. A set that gives any heave coefficient (``auv identify --heave``
  writes M_w) has this dive plane everywhere a model is read (:func:`dive_plane_model`): the
  linear plant flies it and the model-based designs are cut from it.

The paper's printed a_ij are garbled (squared, dimensionally inconsistent terms); the
matrices here are derived from the form above. The tests check them against the
equations of motion and the simulated vehicle against python-control.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.linalg import expm

from auv_vehicles.params import OPTIONAL_COEFFICIENTS, VehicleParams


@dataclass(frozen=True)
class LinearModel:
    """ẋ = A x + B u + E w for one channel pair (steering or dive plane)."""

    A: np.ndarray
    B: np.ndarray  # (n,)
    E: np.ndarray  # (n, n_w)
    states: tuple[str, ...]
    disturbances: tuple[str, ...]


def steering_mass_damping(p: VehicleParams) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The steering M, N(u₀) and b of the docstring above."""
    m, xg, u0 = p["m"], p["x_G"], p["u0"]
    M = np.array([[m - p["Y_vdot"], m * xg - p["Y_rdot"]], [m * xg - p["N_vdot"], p["I_z"] - p["N_rdot"]]])
    N = np.array([[-p["Y_v"], m * u0 - p["Y_r"]], [-p["N_v"], m * xg * u0 - p["N_r"]]])
    b = np.array([p["Y_delta"], p["N_delta"]])
    return M, N, b


def steering_model(p: VehicleParams) -> LinearModel:
    """Steering: x = [v, r, ψ], u = δr, w = [Y_ext, N_ext]."""
    M, N, b = steering_mass_damping(p)
    Minv = np.linalg.inv(M)
    A = np.zeros((3, 3))
    A[:2, :2] = -Minv @ N
    A[2, 1] = 1.0
    B = np.zeros(3)
    B[:2] = Minv @ b
    E = np.zeros((3, 2))
    E[:2, :] = Minv
    return LinearModel(A, B, E, ("v", "r", "psi"), ("Y_ext", "N_ext"))


def dive_model(p: VehicleParams) -> LinearModel:
    """Dive plane: x = [q, θ, z], u = δs, w = [M_ext, w_c]."""
    Jy = p["I_y"] - p["M_qdot"]
    A = np.array([
        [(p["M_q"] - p["m"] * p["x_G"] * p["u0"]) / Jy, -p["W"] * (p["z_G"] - p["z_B"]) / Jy, 0.0],
        [1.0, 0.0, 0.0],
        [0.0, -p["u0"], 0.0],
    ])
    B = np.array([p["M_delta"] / Jy, 0.0, 0.0])
    E = np.array([[1.0 / Jy, 0.0], [0.0, 0.0], [0.0, 1.0]])
    return LinearModel(A, B, E, ("q", "theta", "z"), ("M_ext", "w_c"))


HEAVE_MIRROR = {"Z_wdot": ("Y_vdot", 1.0), "Z_qdot": ("Y_rdot", -1.0), "M_wdot": ("N_vdot", -1.0),
                "Z_w": ("Y_v", 1.0), "Z_q": ("Y_r", -1.0), "M_w": ("N_v", -1.0), "Z_delta": ("Y_delta", -1.0)}
"""Each heave coefficient as (the sway coefficient it mirrors, its sign) on an axisymmetric hull
(Prestero 2001: Z_uw = Y_uv, Z_uq = −Y_ur, M_uw = −N_uv, Z_q̇ = −Y_ṙ, M_ẇ = −N_v̇, Z_uuds = −Y_uudr)."""


def heave_coefficients(p: VehicleParams) -> dict[str, float]:
    """The set's heave coefficients, each mirrored from its sway one (:data:`HEAVE_MIRROR`) where
    the set gives none."""
    return {k: p.values[k] if k in p.values else sign * p[src] for k, (src, sign) in HEAVE_MIRROR.items()}


def dive_heave_model(p: VehicleParams) -> LinearModel:
    """Dive plane with heave: x = [w, q, θ, z], u = δs, w = [M_ext, w_c]."""
    h = heave_coefficients(p)
    m, xg, u0 = p["m"], p["x_G"], p["u0"]
    M = np.array([[m - h["Z_wdot"], -m * xg - h["Z_qdot"]], [-m * xg - h["M_wdot"], p["I_y"] - p["M_qdot"]]])
    N = np.array([[-h["Z_w"], -m * u0 - h["Z_q"]], [-h["M_w"], m * xg * u0 - p["M_q"]]])
    Minv = np.linalg.inv(M)
    A = np.zeros((4, 4))
    A[:2, :2] = -Minv @ N
    A[:2, 2] = Minv @ np.array([0.0, -p["W"] * (p["z_G"] - p["z_B"])])
    A[2, 1] = 1.0
    A[3, 0], A[3, 2] = 1.0, -u0
    B = np.zeros(4)
    B[:2] = Minv @ np.array([h["Z_delta"], p["M_delta"]])
    E = np.zeros((4, 2))
    E[:2, 0] = Minv[:, 1]
    E[3, 1] = 1.0
    return LinearModel(A, B, E, ("w", "q", "theta", "z"), ("M_ext", "w_c"))


def has_heave(p: VehicleParams) -> bool:
    """Whether a set gives any heave coefficient (:data:`auv_vehicles.params.OPTIONAL_COEFFICIENTS`)."""
    return any(k in p.values for k in OPTIONAL_COEFFICIENTS)


def dive_plane_model(p: VehicleParams) -> LinearModel:
    """A set's dive plane: with heave (:func:`dive_heave_model`) if it gives a heave coefficient,
    else :func:`dive_model`."""
    return dive_heave_model(p) if has_heave(p) else dive_model(p)


def heave_hold(m: LinearModel) -> np.ndarray:
    """A dive plane with heave: the map (θ, q) → (w, δs) that holds ẇ = q̇ = 0 (a steady dive,
    or a pitch held). At q = 0 a dive at ż = w − u₀ θ has θ = ż / (h₀₀ − u₀) and δs = h₁₀ θ."""
    iw, iq, it = (m.states.index(s) for s in ("w", "q", "theta"))
    rows = np.column_stack((m.A, m.B))[[iw, iq]]
    return -np.linalg.solve(rows[:, [iw, -1]], rows[:, [it, iq]])


def discretize(A: np.ndarray, B: np.ndarray, h: float) -> tuple[np.ndarray, np.ndarray]:
    """Exact zero-order-hold discretisation: expm of the augmented matrix [[A, B], [0, 0]]·h."""
    B2 = B.reshape(A.shape[0], -1)
    n, k = B2.shape
    aug = np.zeros((n + k, n + k))
    aug[:n, :n] = A
    aug[:n, n:] = B2
    phi = expm(aug * h)
    Bd = phi[:n, n:]
    return phi[:n, :n], (Bd.ravel() if B.ndim == 1 else Bd)


def channel_sign(p: VehicleParams, channel: str) -> float:
    """Sign of the first non-zero Markov parameter from the fin to the channel output.

    This is the sign a controller multiplies its correction by (see
    :mod:`auv_rnf_controller.base`): +1 for the rudder channel, sign(b_r) for yaw,
    sign(b_q) for pitch and −sign(b_q)·sign(u₀) for depth (ż = −u₀ θ).
    """
    if channel == "rudder":
        return 1.0
    if channel == "yaw":
        model, row = steering_model(p), 2
    elif channel in ("pitch", "depth"):
        model, row = dive_model(p), 1 if channel == "pitch" else 2
    else:
        raise ValueError(f"unknown channel '{channel}'; allowed: rudder, yaw, pitch, depth")
    x = model.B.copy()
    for _ in range(4):
        if abs(x[row]) > 1e-12:
            return float(np.sign(x[row]))
        x = model.A @ x
    raise ValueError(f"channel '{channel}' is not controllable from its fin in set '{p.name}'")
