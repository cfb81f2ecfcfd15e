"""``example-pd``: a PD on the channel's error, the worked example of docs/controllers.md.

``u = sign · clip(kp·e + kd·ė, ±u_max)``, with ``ė`` the error's difference over one control
step (smoothed over ``d_filter_tau``) and ``sign`` the channel's plant sign. Its scenario
section: ``controller: {kind: example-pd, kp: ..., kd: ..., d_filter_tau: ...}``.
"""

from __future__ import annotations

import math

from auv_graph.schema import Section, number
from auv_rnf_controller.base import ControlOutput, Observation, channel_error
from auv_rnf_controller.kinds import Kind
from auv_vehicles.models import channel_sign
from auv_vehicles.params import VehicleParams

SETTINGS = Section({
    "kp": number(3.0, "proportional gain [rad of fin per unit of error]", lo=0.0),
    "kd": number(3.0, "derivative gain [rad of fin per unit of error/s]", lo=0.0),
    "d_filter_tau": number(0.2, "time constant of the derivative's low-pass filter", "s", lo=0.0),
}, "the example PD")


class ExamplePd:
    """The Controller protocol (auv_rnf_controller.base): ``channel``, ``dt``, ``reset``, ``step``."""

    def __init__(self, channel: str, dt: float, kp: float, kd: float, d_filter_tau: float, u_max: float,
                 sign: float) -> None:
        self.channel, self.dt = channel, dt
        self.kp, self.kd, self.u_max, self.sign = kp, kd, u_max, sign
        self.alpha = dt / (d_filter_tau + dt)
        self.reset()

    def reset(self) -> None:
        self.e_last: float | None = None
        self.de = 0.0

    def step(self, obs: Observation) -> ControlOutput:
        e = channel_error(self.channel, obs.ref, obs.meas.output(self.channel))
        raw = 0.0 if self.e_last is None else (e - self.e_last) / self.dt
        self.de += self.alpha * (raw - self.de)
        self.e_last = e
        v = self.kp * e + self.kd * self.de
        u = max(-self.u_max, min(self.u_max, v))
        return ControlOutput(self.sign * u, {"saturated": float(not math.isclose(u, v))})


def build(spec: dict, channel: str, params: VehicleParams, design: VehicleParams, dt: float,
          plant_dt: float) -> ExamplePd:
    """The PD of a checked ``controller`` section, on the design model's fin limit and sign."""
    s = SETTINGS.check({k: v for k, v in spec.items() if k != "kind"}, "controller", fill=True)
    return ExamplePd(channel, dt, s["kp"], s["kd"], s["d_filter_tau"], design.fins.max_angle,
                     channel_sign(design, channel))


KIND = Kind("example-pd", "PD (example plugin)", build, SETTINGS)
