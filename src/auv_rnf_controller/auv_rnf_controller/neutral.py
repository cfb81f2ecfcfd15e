"""The kind ``none``: fins held at zero, what the vehicle does with no controller (the open-loop response)."""

from __future__ import annotations

from auv_rnf_controller.base import ControlOutput, Observation
from auv_rnf_controller.kinds import Kind
from auv_vehicles.params import VehicleParams


class Neutral:
    """Fins held at zero: what the vehicle does with no controller."""

    def __init__(self, channel: str, dt: float) -> None:
        self.channel, self.dt = channel, dt

    def reset(self) -> None:
        pass

    def step(self, obs: Observation) -> ControlOutput:
        return ControlOutput(0.0, {"saturated": 0.0})


def _build(spec: dict, channel: str, params: VehicleParams, design: VehicleParams, dt: float,
           plant_dt: float) -> Neutral:
    return Neutral(channel, dt)


KIND = Kind("none", "uncontrolled (fins neutral)", _build, order=0, role="open-loop", suite=True, panel=True,
            claim="uncontrolled: the vehicle is unstable")
