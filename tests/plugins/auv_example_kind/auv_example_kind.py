"""``example-pd``: a PD on the channel's error, the worked example of docs/controllers.md.

``u = sign · clip(kp·e + kd·ė, ±u_max)``, with ``ė`` the error's difference over one control
step (smoothed over ``d_filter_tau``) and ``sign`` the channel's plant sign. Its scenario
section: ``controller: {kind: example-pd, kp: ..., kd: ..., d_filter_tau: ...}``, over the
vehicle's tuned gains for the channel where it has them (``gains.example-pd.<channel>`` in its
``designs/tuned_gains.yaml``, made by ``auv tune --variants example-pd``), else the defaults.
"""

from __future__ import annotations

import math

from auv_graph.contract import CHANNELS
from auv_graph.schema import Section, number
from auv_rnf_controller.base import ControlOutput, Observation, channel_error
from auv_rnf_controller.designs import design, has_design
from auv_rnf_controller.kinds import TUNE, Design, Kind, Tuning, per_channel
from auv_vehicles.models import channel_sign
from auv_vehicles.params import VehicleParams

NAME = "example-pd"
"""The kind's name, and where its tuned gains are kept (``gains.example-pd.<channel>``)."""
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


def build(spec: dict, channel: str, params: VehicleParams, model: VehicleParams, dt: float,
          plant_dt: float) -> ExamplePd:
    """The PD of a checked ``controller`` section over the vehicle's tuned gains, on the design
    model's fin limit and sign."""
    tuned = design(model, NAME, channel, "example PD gains") if has_design(model, NAME, channel) else {}
    s = SETTINGS.check(tuned | {k: v for k, v in spec.items() if k != "kind"}, "controller", fill=True)
    return ExamplePd(channel, dt, s["kp"], s["kd"], s["d_filter_tau"], model.fins.max_angle,
                     channel_sign(model, channel))


def candidate(gains: dict, channel: str) -> dict:
    """The controller section ``auv tune`` flies a candidate's gains with."""
    return {"kind": NAME, **gains[channel]}


TUNED = Design(NAME, CHANNELS, TUNE, step=3, present=lambda p, loop: True,
               tune=Tuning("search", per_channel(CHANNELS), candidate, start={ch: {"kp": 3.0, "kd": 3.0}
                                                                                for ch in CHANNELS},
                           doc="the example PD's gains"))
"""Its gains per channel, tuned by ``auv tune --variants example-pd`` from a hand start; optional
(a vehicle without them flies the defaults), so never missing."""
KIND = Kind(NAME, "PD (example plugin)", build, SETTINGS, designs=(TUNED,), store=NAME)
