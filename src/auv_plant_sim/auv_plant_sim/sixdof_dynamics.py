"""The nonlinear 6-DOF equations of motion of a torpedo-shaped AUV (Fossen 2011; Prestero 2001).

State x = [u, v, w, p, q, r, n, e, d, φ, θ, ψ]: body velocities relative to the water ν (FRD,
about the origin at the centre of buoyancy) and position and Euler ZYX angles η (NED).

    M ν̇ + C_RB(ν) ν + g(η) = τ_hyd(ν, δ) + τ_prop + τ_ext,    η̇ = J(η) ν (+ the current)

* M = M_RB + M_A: rigid body with the CG at r_G = (x_G, 0, z_G), and the added mass (with the
  cross terms Y_ṙ = N_v̇, Z_q̇ = M_ẇ of a hull with its fins aft).
* C_RB(ν) ν = [m (ω × ν₁ + ω × (ω × r_G)); ω × I_o ω + m r_G × (ω × ν₁)], the rigid-body
  Coriolis and centripetal terms (Fossen 2011, eq. 3.57 in vector form).
* τ_hyd: Prestero's combined coefficients. They hold the added-mass Coriolis C_A(ν) ν (e.g.
  X_vr = −Y_v̇, the Munk moment in N_uv and M_uw), the body and fin lift (Y_uv, Y_ur, …), the
  quadratic crossflow drag (Y_vv v|v|, …) and the fin lift ∝ u² δ (Y_uudr, M_uuds, …).
* τ_prop = [X_prop, 0, 0, K_prop, 0, 0]: a constant-rpm propeller, its thrust the drag at u₀,
  X_prop = −X_uu u₀|u₀|, so the vehicle trims at u₀ and slows when a turn adds drag; K_prop
  its torque, which rolls the hull until the CG's restoring moment balances it.
* g(η): weight W at r_G, buoyancy B at r_B = (0, 0, z_B) (Fossen 2011, eq. 4.6).

Every function takes plain floats; :func:`rk4` advances the state by one fixed step.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from auv_graph.schema import ConfigError
from auv_vehicles.params import VehicleParams

MASS = ("m", "W", "B", "x_G", "z_G", "z_B", "I_x", "I_y", "I_z")
ADDED_MASS = ("X_udot", "Y_vdot", "Y_rdot", "Z_wdot", "Z_qdot", "K_pdot", "M_wdot", "M_qdot", "N_vdot", "N_rdot")
HYDRO = (
    "X_uu", "X_wq", "X_qq", "X_vr", "X_rr",
    "Y_vv", "Y_rr", "Y_uv", "Y_ur", "Y_wp", "Y_pq", "Y_uudr",
    "Z_ww", "Z_qq", "Z_uw", "Z_uq", "Z_vp", "Z_rp", "Z_uuds",
    "K_pp", "K_prop",
    "M_ww", "M_qq", "M_uw", "M_uq", "M_vp", "M_rp", "M_uuds",
    "N_vv", "N_rr", "N_uv", "N_ur", "N_wp", "N_pq", "N_uudr",
)
COEFFICIENTS = MASS + ADDED_MASS + HYDRO
"""The names the ``nonlinear:`` section of a params.yaml must give (SI)."""


@dataclass(frozen=True)
class Hull:
    """One hull's coefficients, its mass matrix and the propeller thrust that trims it at u₀."""

    c: dict[str, float]
    u0: float
    thrust: float
    mass: np.ndarray
    mass_inv: np.ndarray


def mass_matrix(c: dict[str, float]) -> np.ndarray:
    """M = M_RB + M_A (6×6) in ν = [u, v, w, p, q, r]."""
    m, xg, zg = c["m"], c["x_G"], c["z_G"]
    M = np.diag([m - c["X_udot"], m - c["Y_vdot"], m - c["Z_wdot"],
                 c["I_x"] - c["K_pdot"], c["I_y"] - c["M_qdot"], c["I_z"] - c["N_rdot"]])
    # M_RB's −m S(r_G) block and its transpose (y_G = 0), then the added-mass cross terms.
    M[0, 4] = M[4, 0] = m * zg
    M[1, 3] = M[3, 1] = -m * zg
    M[1, 5] = m * xg - c["Y_rdot"]
    M[5, 1] = m * xg - c["N_vdot"]
    M[2, 4] = -m * xg - c["Z_qdot"]
    M[4, 2] = -m * xg - c["M_wdot"]
    return M


def hull(params: VehicleParams) -> Hull:
    """The hull of a parameter set's ``nonlinear:`` section; a ConfigError (one line) names what is missing."""
    c = params.nonlinear
    missing = [k for k in COEFFICIENTS if k not in c]
    if missing:
        where = f"{params.folder / 'params.yaml'}: " if params.folder else ""
        raise ConfigError(f"{where}nonlinear: the 6-DOF model needs {', '.join(missing)}")
    c = {k: float(c[k]) for k in COEFFICIENTS}
    u0 = params["u0"]
    M = mass_matrix(c)
    return Hull(c, u0, -c["X_uu"] * u0 * abs(u0), M, np.linalg.inv(M))


def rigid_body_coriolis(c: dict[str, float], nu: tuple[float, ...]) -> tuple[float, ...]:
    """C_RB(ν) ν: m (ω × ν₁ + ω × (ω × r_G)) and ω × I_o ω + m r_G × (ω × ν₁)."""
    u, v, w, p, q, r = nu
    m, xg, zg = c["m"], c["x_G"], c["z_G"]
    ax, ay, az = q * w - r * v, r * u - p * w, p * v - q * u          # ω × ν₁
    bx, by, bz = q * zg, r * xg - p * zg, -q * xg                     # ω × r_G (y_G = 0)
    cx, cy, cz = q * bz - r * by, r * bx - p * bz, p * by - q * bx    # ω × (ω × r_G)
    ix, iy, iz = c["I_x"] * p, c["I_y"] * q, c["I_z"] * r
    return (m * (ax + cx), m * (ay + cy), m * (az + cz),
            q * iz - r * iy + m * (-zg * ay),
            r * ix - p * iz + m * (zg * ax - xg * az),
            p * iy - q * ix + m * (xg * ay))


def hydrodynamics(c: dict[str, float], nu: tuple[float, ...], rudder: float, stern: float) -> tuple[float, ...]:
    """τ_hyd: Prestero's combined drag, lift, added-mass Coriolis and fin terms."""
    u, v, w, p, q, r = nu
    uu = u * u
    return (
        c["X_uu"] * u * abs(u) + c["X_wq"] * w * q + c["X_qq"] * q * q + c["X_vr"] * v * r + c["X_rr"] * r * r,
        c["Y_vv"] * v * abs(v) + c["Y_rr"] * r * abs(r) + c["Y_uv"] * u * v + c["Y_ur"] * u * r
        + c["Y_wp"] * w * p + c["Y_pq"] * p * q + c["Y_uudr"] * uu * rudder,
        c["Z_ww"] * w * abs(w) + c["Z_qq"] * q * abs(q) + c["Z_uw"] * u * w + c["Z_uq"] * u * q
        + c["Z_vp"] * v * p + c["Z_rp"] * r * p + c["Z_uuds"] * uu * stern,
        c["K_pp"] * p * abs(p),
        c["M_ww"] * w * abs(w) + c["M_qq"] * q * abs(q) + c["M_uw"] * u * w + c["M_uq"] * u * q
        + c["M_vp"] * v * p + c["M_rp"] * r * p + c["M_uuds"] * uu * stern,
        c["N_vv"] * v * abs(v) + c["N_rr"] * r * abs(r) + c["N_uv"] * u * v + c["N_ur"] * u * r
        + c["N_wp"] * w * p + c["N_pq"] * p * q + c["N_uudr"] * uu * rudder,
    )


def restoring(c: dict[str, float], phi: float, theta: float) -> tuple[float, ...]:
    """g(η): weight at r_G and buoyancy at r_B = (0, 0, z_B), in the body frame."""
    W, B = c["W"], c["B"]
    sp, cp, st, ct = math.sin(phi), math.cos(phi), math.sin(theta), math.cos(theta)
    bz = c["z_G"] * W - c["z_B"] * B
    bx = c["x_G"] * W
    return ((W - B) * st, -(W - B) * ct * sp, -(W - B) * ct * cp,
            bz * ct * sp, bz * st + bx * ct * cp, -bx * ct * sp)


def kinematics(nu: tuple[float, ...], phi: float, theta: float, psi: float) -> tuple[float, ...]:
    """η̇ = J(η) ν: the NED velocity R(Θ) ν₁ and the Euler rates T(Θ) ω (ZYX)."""
    u, v, w, p, q, r = nu
    sf, cf, st, ct, ss, cs = (math.sin(phi), math.cos(phi), math.sin(theta), math.cos(theta),
                              math.sin(psi), math.cos(psi))
    return (
        cs * ct * u + (cs * st * sf - ss * cf) * v + (cs * st * cf + ss * sf) * w,
        ss * ct * u + (ss * st * sf + cs * cf) * v + (ss * st * cf - cs * sf) * w,
        -st * u + ct * sf * v + ct * cf * w,
        p + (sf * q + cf * r) * st / ct,
        cf * q - sf * r,
        (sf * q + cf * r) / ct,
    )


def body_from_ned(a: tuple[float, float, float], phi: float, theta: float, psi: float) -> tuple[float, ...]:
    """R(Θ)ᵀ a: a NED vector in the body frame."""
    sf, cf, st, ct, ss, cs = (math.sin(phi), math.cos(phi), math.sin(theta), math.cos(theta),
                              math.sin(psi), math.cos(psi))
    n, e, d = a
    return (cs * ct * n + ss * ct * e - st * d,
            (cs * st * sf - ss * cf) * n + (ss * st * sf + cs * cf) * e + ct * sf * d,
            (cs * st * cf + ss * sf) * n + (ss * st * cf - cs * sf) * e + ct * cf * d)


def generalised_force(h: Hull, x: np.ndarray | list[float], fins: tuple[float, float],
                      tau_ext: tuple[float, ...]) -> np.ndarray:
    """τ_hyd + τ_prop + τ_ext − C_RB(ν) ν − g(η): what M ν̇ equals."""
    nu = tuple(float(a) for a in x[:6])
    hyd = hydrodynamics(h.c, nu, fins[0], fins[1])
    cor = rigid_body_coriolis(h.c, nu)
    g = restoring(h.c, float(x[9]), float(x[10]))
    prop = (h.thrust, 0.0, 0.0, h.c["K_prop"], 0.0, 0.0)
    return np.array([hyd[i] + prop[i] + tau_ext[i] - cor[i] - g[i] for i in range(6)])


def derivative(h: Hull, x: np.ndarray, fins: tuple[float, float], tau_ext: tuple[float, ...],
               current: tuple[float, float, float]) -> np.ndarray:
    """ẋ: ν̇ = M⁻¹ (the generalised force), η̇ = J(η) ν plus the current over ground (NED)."""
    nu_dot = h.mass_inv.dot(generalised_force(h, x, fins, tau_ext))
    eta_dot = kinematics(tuple(x[:6].tolist()), float(x[9]), float(x[10]), float(x[11]))
    out = np.empty(12)
    out[:6] = nu_dot
    out[6:] = eta_dot
    out[6] += current[0]
    out[7] += current[1]
    out[8] += current[2]
    return out


def rk4(h: Hull, x: np.ndarray, dt: float, fins: tuple[float, float], tau_ext: tuple[float, ...],
        current: tuple[float, float, float]) -> np.ndarray:
    """One classical Runge–Kutta step of length dt, fins, external forces and current held."""
    k1 = derivative(h, x, fins, tau_ext, current)
    k2 = derivative(h, x + 0.5 * dt * k1, fins, tau_ext, current)
    k3 = derivative(h, x + 0.5 * dt * k2, fins, tau_ext, current)
    k4 = derivative(h, x + dt * k3, fins, tau_ext, current)
    return x + (dt / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4)


def trim_roll(c: dict[str, float]) -> float:
    """The roll angle at which the CG's restoring moment balances the propeller torque [rad]."""
    return math.asin(c["K_prop"] / (c["z_G"] * c["W"] - c["z_B"] * c["B"]))
