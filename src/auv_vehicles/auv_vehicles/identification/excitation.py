"""Refuse data that does not excite a plane's model, naming the manoeuvre to fly.

Two rules, checked before the fit: the plane's fin must move (standard deviation of its angle
about its mean at least :data:`MIN_FIN_STD`), and the information the data holds about each
free coefficient at the vehicle's values, s² (JᵀJ)⁻¹ of the predictor's innovations, must
bound it to :data:`MAX_REL_STD` of its value (one standard error): a coefficient the data
cannot bound would be fitted to noise.
"""

from __future__ import annotations

import math

import numpy as np

from auv_vehicles.identification.data import IdentificationError
from auv_vehicles.identification.fit import Problem, covariance, jacobian, start

MIN_FIN_STD = math.radians(0.2)
"""Least fin activity [rad] (std about the mean) a plane is identified from."""
MAX_REL_STD = 0.5
"""Largest standard error of a free coefficient, relative to its value, the data may leave."""


def check_excitation(problem: Problem) -> np.ndarray:
    """The start of the fit if the data excites the plane; IdentificationError naming the manoeuvre if not."""
    plane = problem.plane
    fins = np.concatenate([d.fins.mean(axis=1) for d in problem.data])
    activity = float(np.std(fins))
    if activity < MIN_FIN_STD:
        raise IdentificationError(
            f"{plane.name}: the data does not excite the model (fin std {math.degrees(activity):.3f}°, at least "
            f"{math.degrees(MIN_FIN_STD):g}° needed); fly {plane.manoeuvre}")
    theta = start(problem)
    nf = len(plane.free)
    cov = covariance(jacobian(problem.residuals, theta)[:, :nf], problem.residuals(theta))
    rel = np.sqrt(np.abs(np.diag(cov)))
    worst = int(np.argmax(rel))
    if not rel[worst] <= MAX_REL_STD:
        raise IdentificationError(
            f"{plane.name}: the data does not excite the model ({plane.free[worst]} would be known to "
            f"±{100 * rel[worst]:.0f} % only, at most {100 * MAX_REL_STD:.0f} % allowed); fly {plane.manoeuvre}")
    return theta
