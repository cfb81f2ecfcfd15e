"""The runs a vehicle is identified from, flown offline against its plant (docs/identification.md,
"The 6-DOF plant").

Each run flies both planes at once: one plane excited, the other held by the folder's tuned PID
at zero (a hull that is open-loop unstable in yaw turns circles under a pitch manoeuvre with the
rudder at zero, and its pitch–heave mode diverges under a heading zigzag with the planes at
zero). The excitations:

* :func:`heading_zigzag`: the ITTC zigzag on the rudder (kind ``manoeuvre``), pitch held;
* :func:`heading_excitation`, :func:`pitch_excitation`: a closed-loop random reference on one
  plane (the direct method of docs/identification.md), the other held;
* :func:`turning_flights`: the steering runs for a model that predicts zigzags (a random heading
  and a 20°/20° zigzag on one seed).

The disturbance is the caller's; the default :data:`CALM` is the suite's currents and sensor
noise without its yaw and pitch moments, the conditions in which such runs are flown.
"""

from __future__ import annotations

import math

import numpy as np

from auv_experiments import closed_loop
from auv_experiments.scenario import scenario_from_dict
from auv_experiments.suite import DISTURBANCE
from auv_vehicles.identification.data import Record, make_record

DT = 0.05
"""Control period of the runs [s]."""
CALM = {k: v for k, v in DISTURBANCE.items() if "moment" not in k}
"""The suite's currents and sensor noise, without its yaw and pitch moments."""
HOLD = {"kind": "step", "amplitude": 0.0}


def random_reference(amplitude: float, hold_min: float, hold_max: float) -> dict:
    """A random step reference of ``amplitude`` [rad or m], each level held ``hold_min``–``hold_max`` s."""
    return {"kind": "random", "amplitude": amplitude, "hold_min": hold_min, "hold_max": hold_max, "omega_n": 0.5}


def fly(vehicle: str, name: str, references: dict, controllers: dict, duration: float, seed: int,
        disturbance: dict | None = None) -> Record:
    """One two-plane run (channels: a steering one, then a dive one) as an identification record;
    a run that leaves the plant's range ends there (the record keeps the steps before it)."""
    steer, dive = references
    doc = {"name": name, "channel": [steer, dive], "reference": references, "controller": controllers,
           "vehicle": {"set": str(vehicle)}, "disturbance": CALM if disturbance is None else disturbance,
           "duration": duration, "seed": seed, "sample_times": {"plant": 0.01, "control": DT},
           "metrics": {"settle_time": 0.0}}
    s = closed_loop.run(scenario_from_dict(doc, name)).series
    return make_record(name, DT, np.column_stack([s[f"{steer}.u"], s[f"{dive}.u"]]), s["yaw"], s["pitch"],
                       s["depth"], np.column_stack([s["rudder"], s["stern"]]),
                       np.column_stack([s[f"{steer}.ref"], s[f"{dive}.ref"]]))


def heading_zigzag(vehicle: str, fin_deg: float, switch_deg: float, duration: float = 150.0, seed: int = 1,
                   disturbance: dict | None = None) -> Record:
    """A fin°/switch° heading zigzag, the pitch held at zero."""
    manoeuvre = {"kind": "manoeuvre", "manoeuvre": "zigzag", "fin": math.radians(fin_deg),
                 "switch": math.radians(switch_deg), "start": 2.0}
    return fly(vehicle, f"zigzag{fin_deg:g}-{switch_deg:g}-s{seed}", {"yaw": HOLD, "pitch": HOLD},
               {"yaw": manoeuvre, "pitch": {"kind": "pid-tuned"}}, duration, seed, disturbance)


def heading_excitation(vehicle: str, duration: float = 300.0, seed: int = 1, amplitude: float = 0.17,
                       disturbance: dict | None = None) -> Record:
    """A random heading reference (±``amplitude`` rad, 5–15 s holds) through the tuned PID, pitch held."""
    return fly(vehicle, f"heading-random-s{seed}", {"yaw": random_reference(amplitude, 5.0, 15.0), "pitch": HOLD},
               {"yaw": {"kind": "pid-tuned"}, "pitch": {"kind": "pid-tuned"}}, duration, seed, disturbance)


def pitch_excitation(vehicle: str, duration: float = 300.0, seed: int = 1, amplitude: float = 0.087,
                     disturbance: dict | None = None) -> Record:
    """A random pitch reference (±``amplitude`` rad, 3–8 s holds) through the tuned PID, heading held."""
    return fly(vehicle, f"pitch-random-s{seed}", {"yaw": HOLD, "pitch": random_reference(amplitude, 3.0, 8.0)},
               {"yaw": {"kind": "pid-tuned"}, "pitch": {"kind": "pid-tuned"}}, duration, seed, disturbance)


TURNING_AMPLITUDE = 0.35
"""Random heading amplitude [rad] (±20°) of :func:`turning_flights`."""


def turning_flights(vehicle: str, seed: int, disturbance: dict | None = None) -> list[Record]:
    """The steering runs whose fit predicts held-out heading zigzags (docs/identification.md, "The
    6-DOF plant"): a ±20° random heading (300 s) and a 20°/20° zigzag (150 s), both on ``seed``.

    Why the zigzag is in the fit: a zigzag on the 6-DOF hull turns at 15–40°/s and loses speed,
    which a calm random heading (≤ 4°/s) never does; fitted without it, the predictor's yaw-moment
    disturbance forgets in ~1 s what the turn has shown it, and the 1 s-ahead heading of a 20°/20°
    zigzag is predicted worse than persistence. The zigzag alone does not excite N_r enough
    (the excitation check refuses it); the random heading adds that."""
    return [heading_excitation(vehicle, seed=seed, amplitude=TURNING_AMPLITUDE, disturbance=disturbance),
            heading_zigzag(vehicle, 20.0, 20.0, seed=seed, disturbance=disturbance)]
