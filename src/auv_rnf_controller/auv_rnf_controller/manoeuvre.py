"""The kind ``manoeuvre``: the standard open-loop manoeuvres that show what a vehicle does, to
fly against any plant or driver and record (``auv launch --record``) for identification.

Its ``controller`` section (angles in rad, times in s):

* ``manoeuvre``: ``zigzag`` (ITTC: fin ``fin`` until the output has moved ``switch`` from where
  the manoeuvre began, in the direction that fin moves it, then the opposite fin until it is
  ``switch`` past the start the other way, and so on: a yaw channel's heading zigzag, a pitch or
  depth channel's pitch zigzag), ``step`` (fin ``fin`` from ``start`` on), ``turn`` (the same
  programme on the rudder, named for the turning circle it flies) or ``prbs`` (±``fin``, each
  level held a whole number of ``hold`` periods, at random with ``seed``: an excitation);
* ``start``: fins neutral before it (the vehicle settles), ``max_duration``: neutral after it;
* the envelope: ``max_pitch`` |θ| and ``max_depth_change`` |z − z at the start|; once left, the
  fins are neutral for the rest of the run and ``aborted`` is 1 in the status (with
  ``abort``: 1 pitch, 2 depth, 3 duration).

Which way a fin moves the output is the design model's (:func:`auv_vehicles.models.channel_sign`,
the sign every controller of this package uses). The reference is not read.
"""

from __future__ import annotations

import math

import numpy as np

from auv_graph.schema import Section, choice, integer, number
from auv_rnf_controller.base import ControlOutput, Observation, wrap_angle
from auv_rnf_controller.kinds import Kind
from auv_vehicles.models import channel_sign
from auv_vehicles.params import VehicleParams

MANOEUVRES = ("zigzag", "turn", "step", "prbs")
ABORT_PITCH, ABORT_DEPTH, ABORT_DURATION = 1.0, 2.0, 3.0
SETTINGS = Section({
    "manoeuvre": choice("zigzag", MANOEUVRES, "the manoeuvre"),
    "fin": number(math.radians(10.0), "fin deflection |δ|", "rad", lo=0.0, hi=math.pi / 2),
    "switch": number(math.radians(10.0), "zigzag: the output's move from its start that reverses the fin",
                     "rad", lo=1e-6, hi=math.pi),
    "start": number(5.0, "fins neutral before the manoeuvre", "s", lo=0.0),
    "hold": number(2.0, "prbs: the shortest time a level is held", "s", lo=1e-3),
    "seed": integer(1, "prbs: the sequence's seed", lo=0),
    "max_duration": number(math.inf, "fins neutral after this long from the start of the run", "s", lo=0.0),
    "max_pitch": number(math.radians(30.0), "envelope: |pitch| that ends the manoeuvre", "rad", lo=0.0),
    "max_depth_change": number(math.inf, "envelope: |depth − depth at the start| that ends it", "m", lo=0.0),
}, "a standard manoeuvre")


def watched(channel: str) -> str:
    """What a channel's zigzag watches: the heading for the rudder's channels, the pitch for the
    stern planes' (a depth zigzag is a pitch zigzag: depth follows pitch)."""
    return "yaw" if channel in ("yaw", "rudder") else "pitch"


class Manoeuvre:
    """One channel's manoeuvre, stepped once per control period."""

    def __init__(self, channel: str, dt: float, sign: float, settings: dict) -> None:
        self.channel, self.dt, self.sign = channel, dt, sign
        self.s = SETTINGS.check(settings, "controller", fill=True)
        self.reset()

    def reset(self) -> None:
        self.direction = 1.0
        self.origin: float | None = None
        self.depth0: float | None = None
        self.aborted = 0.0
        self.levels = np.random.default_rng(self.s["seed"]).choice((-1.0, 1.0), size=1 << 16)

    def _output(self, obs: Observation) -> float:
        return obs.meas.yaw if watched(self.channel) == "yaw" else obs.meas.pitch

    def _envelope(self, obs: Observation) -> float:
        if self.depth0 is None:
            self.depth0 = obs.meas.depth
        if abs(obs.meas.pitch) > self.s["max_pitch"]:
            return ABORT_PITCH
        if abs(obs.meas.depth - self.depth0) > self.s["max_depth_change"]:
            return ABORT_DEPTH
        if obs.t >= self.s["max_duration"]:
            return ABORT_DURATION
        return 0.0

    def step(self, obs: Observation) -> ControlOutput:
        self.aborted = self.aborted or self._envelope(obs)
        if self.aborted or obs.t < self.s["start"]:
            return ControlOutput(0.0, {"saturated": 0.0, "aborted": float(bool(self.aborted)),
                                       "abort": self.aborted, "direction": 0.0})
        fin = self.s["fin"] * self._level(obs)
        return ControlOutput(fin, {"saturated": 0.0, "aborted": 0.0, "abort": 0.0, "direction": math.copysign(1.0, fin)})

    def _level(self, obs: Observation) -> float:
        kind, since = self.s["manoeuvre"], obs.t - self.s["start"]
        if kind in ("turn", "step"):
            return 1.0
        if kind == "prbs":
            return float(self.levels[int(since / self.s["hold"]) % self.levels.size])
        y = self._output(obs)
        if self.origin is None:
            self.origin = y
        moved = self.sign * self.direction * wrap_angle(y - self.origin)
        if moved >= self.s["switch"]:
            self.direction = -self.direction
        return self.direction


def _build(spec: dict, channel: str, params: VehicleParams, design: VehicleParams, dt: float,
           plant_dt: float) -> Manoeuvre:
    settings = {k: v for k, v in spec.items() if k != "kind"}
    return Manoeuvre(channel, dt, channel_sign(design, watched(channel)), settings)


KIND = Kind("manoeuvre", "standard manoeuvre (open loop)", _build, SETTINGS, order=90,
            live_note="a manoeuvre is a fixed programme, set in the scenario")
