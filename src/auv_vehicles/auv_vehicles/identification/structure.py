"""What each plane identifies, what it holds at the vehicle's values, and its model for the predictor.

**Steering** (x = [v, r, ψ], only ψ measured). The transfer function δr → r has four numbers
(two poles, a zero, a gain): its numerator and denominator are the only things the data can
fix, so of the six coefficients Y_v, Y_r, N_v, N_r, Y_δ, N_δ only four can be identified
(the sensitivity of those four numbers to the six has rank 4). The sway damping Y_v and
Y_r are held (a hull's sway force is what slender-body theory predicts best, and holding
them leaves the best-conditioned set: condition 2.5 on ``paper``, 4.6 on ``remus100``,
against 5–14 for the other pairs); N_v, N_r (yaw damping, Munk moment) and the fin's
Y_δ, N_δ are fitted.

**Dive plane** (x = [q, θ, z], θ and z measured). θ/δs has three numbers: the damping
(M_q − m x_G u₀)/J_y, the restoring W (z_G − z_B)/J_y and the fin M_δ/J_y, J_y = I_y − M_q̇;
with J_y held, M_q, M_δ and z_G (the metacentric height) are fitted.

**Dive plane with heave** (``dive-heave``, x = [w, q, θ, z], θ and z measured;
:func:`auv_vehicles.models.dive_heave_model`). On a hull whose heave is free (the 6-DOF plant)
the Munk moment M_w w couples heave into pitch: with M_w > 0 the pitch–heave mode is unstable
(+0.42 ± 0.21j 1/s on ``remus100-6dof``), which the three-state plane can only fit as negative
pitch damping. Here M_w is fitted beside M_q, M_δ and z_G; the heave force terms Z_w, Z_q, Z_δ
and the heave added mass are held (the set's, or its sway ones mirrored, as Y_v and Y_r are held
in the steering plane). The depth rate ż = w − u₀ θ makes w observable from the depth.

Everything else (mass, inertia, added mass, x_G, z_B, W, u₀) is held at the vehicle's
values: the data cannot separate a mass from the damping it divides. Each plane's state
is augmented with its disturbances as first-order Gauss–Markov states (the yaw moment
N_ext; the pitch moment M_ext and the vertical current w_c), whose time constants and
intensities are fitted with the coefficients (they set the predictor's gain).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, replace

import numpy as np

from auv_vehicles.models import LinearModel, dive_heave_model, dive_model, heave_coefficients, steering_model
from auv_vehicles.params import VehicleParams

UNITS = {"Y_v": "N*s/m", "Y_r": "N*s", "N_v": "N*s", "N_r": "N*m*s", "Y_delta": "N/rad", "N_delta": "N*m/rad",
         "M_q": "N*m*s", "M_delta": "N*m/rad", "z_G": "m", "M_w": "N*s"}


@dataclass(frozen=True)
class Plane:
    """One plane's grey-box structure."""

    name: str
    free: tuple[str, ...]
    held: tuple[str, ...]
    outputs: tuple[str, ...]   # record fields measured
    fin: int                   # column of the fin in the record (0 rudder, 1 stern)
    disturbances: tuple[str, ...]
    manoeuvre: str             # what to fly when the data does not excite it
    model: Callable[[VehicleParams], LinearModel] = dive_model
    rows: tuple[int, ...] = (1, 2)         # the model's states that are the outputs
    disturbance_columns: tuple[int, ...] = (0, 1)  # the model's E columns the disturbance states drive

    def prior(self, params: VehicleParams) -> VehicleParams:
        """The set the plane is fitted from: ``params``, with the heave coefficients written out
        (:func:`auv_vehicles.models.heave_coefficients`) for a plane that has heave."""
        return with_values(params, heave_coefficients(params)) if self.model is dive_heave_model else params

    @property
    def n_noise(self) -> int:
        """Noise parameters: a log time constant and a log intensity ratio per disturbance,
        and per output beyond the first a log ratio of its measurement noise to the first's."""
        return 2 * len(self.disturbances) + len(self.outputs) - 1


STEERING = Plane("steering", ("N_v", "N_r", "Y_delta", "N_delta"),
                 ("m", "x_G", "u0", "I_z", "Y_vdot", "Y_rdot", "N_vdot", "N_rdot", "Y_v", "Y_r"),
                 ("yaw",), 0, ("N_ext",), "rudder steps or a PRBS on the heading channel (a closed-loop random "
                 "heading reference, or a zigzag)", steering_model, (2,), (1,))
_DIVE_MANOEUVRE = ("stern-plane steps or a PRBS on the pitch or depth channel (a closed-loop random depth "
                   "reference, or a depth zigzag)")
DIVE = Plane("dive", ("M_q", "M_delta", "z_G"),
             ("m", "x_G", "u0", "I_y", "M_qdot", "W", "z_B"),
             ("pitch", "depth"), 1, ("M_ext", "w_c"), _DIVE_MANOEUVRE)
DIVE_HEAVE = Plane("dive-heave", ("M_w", "M_q", "M_delta", "z_G"),
                   ("m", "x_G", "u0", "I_y", "M_qdot", "W", "z_B", "Z_wdot", "Z_qdot", "M_wdot", "Z_w", "Z_q",
                    "Z_delta"),
                   ("pitch", "depth"), 1, ("M_ext", "w_c"), _DIVE_MANOEUVRE, dive_heave_model, (2, 3))
PLANES = {"steering": STEERING, "dive": DIVE, "dive-heave": DIVE_HEAVE}


def with_values(params: VehicleParams, values: dict[str, float]) -> VehicleParams:
    """The set with some coefficients replaced (SI)."""
    return replace(params, values={**params.values, **values})


@dataclass(frozen=True)
class Augmented:
    """ẋ = A x + B δ for the plane's state and its disturbance states; y = C x."""

    A: np.ndarray
    B: np.ndarray
    C: np.ndarray
    n_plant: int


def augmented(plane: Plane, params: VehicleParams, taus: np.ndarray) -> Augmented:
    """The plane's linear model with Gauss–Markov disturbance states of time constants ``taus`` [s]."""
    model = plane.model(params)
    n, nd = model.A.shape[0], len(plane.disturbances)
    A = np.zeros((n + nd, n + nd))
    A[:n, :n] = model.A
    A[:n, n:] = model.E[:, list(plane.disturbance_columns)]
    A[n:, n:] = np.diag(-1.0 / taus)
    B = np.zeros(n + nd)
    B[:n] = model.B
    C = np.zeros((len(plane.rows), n + nd))
    for i, row in enumerate(plane.rows):
        C[i, row] = 1.0
    return Augmented(A, B, C, n)


def plant_matrices(plane: Plane, params: VehicleParams) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The plane's A, B and its measured outputs' C without disturbance states."""
    aug = augmented(plane, params, np.ones(len(plane.disturbances)))
    n = aug.n_plant
    return aug.A[:n, :n], aug.B[:n], aug.C[:, :n]
