"""A deployable MPC: the oracle's constrained MPC (:mod:`auv_rnf_controller.oracle`) flown on what a
vehicle has: the design model (not the true plant), the state and the disturbance its Kalman filter
estimates from the measured output and fin (:mod:`auv_rnf_controller.estimator`), and the reference
preview every kind gets (the graph's default, the RNF's), held beyond it over the horizon.

Only where the state and the disturbance come from differs from the oracle: each step the filter
predicts with the last command and updates with the measurement; its plant states and fin are the
MPC's z, and its disturbance states fill the oracle's disturbance inputs (yaw: N_ext, the sway
force Y_ext left at 0; pitch: M_ext; depth: M_ext and w_c), held over the horizon as the oracle holds
its own estimate.
"""

from __future__ import annotations

import numpy as np

from auv_graph.contract import body_rate
from auv_rnf_controller.base import Observation
from auv_rnf_controller.estimator import DISTURBANCES, KalmanFilter, measurement_vector
from auv_rnf_controller.oracle import DISTURBANCE_INPUTS, Oracle, OracleSettings
from auv_vehicles.params import VehicleParams


class EstimatedMpc(Oracle):
    """Controller protocol: the oracle's MPC on the ``estimator``'s state and disturbance."""

    reads_true_state = False

    def __init__(self, channel: str, params: VehicleParams, dt: float, estimator: KalmanFilter,
                 settings: OracleSettings | None = None, plant_dt: float = 0.01) -> None:
        self.estimator = estimator
        self._reads_rate = "rate" in estimator.model.measured
        super().__init__(channel, params, dt, settings, plant_dt)
        names, states = DISTURBANCE_INPUTS[channel], estimator.model.states
        self._w_from = [(names.index(d), states.index(d)) for d in DISTURBANCES[channel]]
        """(index in the oracle's w, index in the filter's x) of each disturbance the filter estimates."""

    def reset(self) -> None:
        super().reset()
        self.estimator.reset()

    def state(self, obs: Observation) -> np.ndarray:
        """z = [plant states…, fin] of the filter after this step's measurement (and the gyro's rate, if
        it reads it; the last command predicted)."""
        rate = body_rate(self.channel, obs.meas) if self._reads_rate else None
        x = self.estimator.step(self.u_prev, measurement_vector(self.channel, obs.meas, rate))
        return x[: self.n].copy()

    def references(self, obs: Observation, y: float) -> np.ndarray:
        """r_1 … r_N: the preview, continued beyond it at its last slope (the oracle holds its last
        sample; with a preview shorter than the horizon a held depth reference plans the dive to stop)."""
        r = super().references(obs, y)
        k = min(len(obs.ref_preview), r.size)
        if 0 < k < r.size:
            before = r[k - 2] if k > 1 else r[0] - (obs.ref_preview[0] - obs.ref)
            r[k:] = r[k - 1] + (r[k - 1] - before) * np.arange(1, r.size - k + 1)
        return r

    def _update_disturbance(self, z: np.ndarray) -> None:
        """The filter's disturbance estimate in the oracle's inputs."""
        x = self.estimator.x
        for i, j in self._w_from:
            self.w_hat[i] = x[j]
