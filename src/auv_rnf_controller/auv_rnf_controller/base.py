"""The one controller interface that the offline loop and the controller node both drive.

A controller is stepped once per control period with an :class:`Observation` and returns
a :class:`ControlOutput`: the fin command for its channel in radians, before the fin
servo (which saturates and rate-limits it again, as real fins do).

Channels and what they measure and command (SI units, radians):

========  =====================  ===================  ==========================
channel   output y               command u            plant sign (see ``models``)
========  =====================  ===================  ==========================
rudder    measured rudder δr     rudder command       +1 (servo tracks command)
yaw       yaw ψ                  rudder command       sign of b_r (rudder → ṙ)
pitch     pitch θ                stern-plane command  sign of b_q (stern → q̇)
depth     depth z (down +)       stern-plane command  −sign of b_q (ż = −u₀ θ)
========  =====================  ===================  ==========================

Every controller works on "positive-gain" error coordinates: it computes a correction
``v`` that should raise ``y`` and commands ``u = plant_sign · v``. That sign is derived
from the model once (:func:`auv_vehicles.models.channel_sign`) and written down here
only.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Protocol

import numpy as np

from auv_graph.contract import CHANNELS, Measurements

__all__ = ["CHANNELS", "ControlOutput", "Controller", "Measurements", "Observation", "channel_error",
           "channel_state", "wrap_angle"]

@dataclass(frozen=True)
class Observation:
    """Everything a controller may use at one control step.

    ``ref_preview[i]`` is the reference at ``t + (i + 1)·dt`` (the reference node
    publishes it; a preview of zero length means none is offered). ``true_state`` is the
    simulator's noise-free state, for the MPC oracle and the LQI with ``state: true`` only: ``{"steer": [v, r, ψ],
    "dive": [q, θ, z], "fins": [δr, δs]}``.
    """

    k: int
    t: float
    ref: float
    meas: Measurements
    ref_preview: tuple[float, ...] = ()
    true_state: dict[str, np.ndarray] | None = None


@dataclass
class ControlOutput:
    """The fin command [rad] and a status record for ``controller/status`` and metrics."""

    u: float
    status: dict[str, float] = field(default_factory=dict)


class Controller(Protocol):
    """What the offline loop and the controller node need of a controller."""

    channel: str
    dt: float

    def reset(self) -> None: ...

    def step(self, obs: Observation) -> ControlOutput: ...


def channel_state(obs: Observation, channel: str, idx: list[int], who: str) -> np.ndarray:
    """[the channel's plant states at ``idx``…, its fin angle] from the simulator's true state.

    The rudder channel's plant is the servo alone: its state is the fin angle. ``who``
    names the controller in the error when the observation has no true state.
    """
    ts = obs.true_state
    if ts is None:
        raise ValueError(f"the {who} needs the simulator's true state (true_state)")
    fins = ts["fins"]
    if channel == "rudder":
        return np.array([float(fins[0])])
    plant = ts["steer"] if channel == "yaw" else ts["dive"]
    delta = fins[0] if channel == "yaw" else fins[1]
    return np.concatenate((np.asarray(plant, float)[idx], [float(delta)]))


def wrap_angle(a: float) -> float:
    """Wrap an angle to [−π, π)."""
    return (a + math.pi) % (2.0 * math.pi) - math.pi


def channel_error(channel: str, ref: float, y: float) -> float:
    """Tracking error ``ref − y``; wrapped for yaw so a heading error never exceeds π."""
    e = ref - y
    return wrap_angle(e) if channel == "yaw" else e
