"""The PID kinds: ``pid-table3`` (the paper's Table 3 gains as printed, read as SI: rad/rad for
angles and rad/m for depth, one loop per channel, so depth is a single loop), ``pid-tuned`` and
``pid-tuned-ff`` (gains from the vehicle's ``designs/tuned_gains.yaml``, made by ``auv tune
--vehicle`` on seeds disjoint from the evaluation seeds; depth through the cascade; ``-ff`` adds
reference preview and feedforward).

Their ``controller`` sections: ``pid-table3``: ``gains``, a full set (with ``kp``) replacing
Table 3's; the tuned ones: ``gains.<loop>`` (loop: rudder, yaw, pitch, depth, depth_outer), each
merged over the tuned gains, or replacing them when it has ``kp``.
"""

from __future__ import annotations

import math

from auv_graph.contract import CHANNELS
from auv_graph.schema import Section, nested, table
from auv_rnf_controller.base import Controller
from auv_rnf_controller.cascade import depth_cascade
from auv_rnf_controller.designs import cascade_ff_rate, tuned
from auv_rnf_controller.kinds import TUNE, Design, Kind, Tuning, per_channel
from auv_rnf_controller.pid import PID_GAINS, Pid, PidGains
from auv_vehicles.models import channel_sign
from auv_vehicles.params import VehicleParams

TABLE3 = {
    "rudder": PidGains(kp=13.0, ki=4.8, kd=8.0),
    "yaw": PidGains(kp=1.2, ki=0.5, kd=0.75),
    "pitch": PidGains(kp=5.4, ki=4.3, kd=1.68),
    "depth": PidGains(kp=36.0, ki=32.0, kd=9.9),
}
GAIN_LOOPS = ("rudder", "yaw", "pitch", "depth", "depth_outer")
"""The loops a tuned PID's ``gains`` may name (depth_outer: the cascade's outer PID)."""
PID_PARAMS = ("kp", "ki", "kd")
"""The gains ``auv tune`` tunes of a PID; with feedforward, also the reference-rate one."""
FF_PARAMS = (*PID_PARAMS, "kff_rate")
PREVIEW_STEPS = 6  # 0.3 s at 0.05 s: the RNF's y_r(k+d) horizon (d = 3 at 0.1 s)
"""The reference preview a tuned cascade with feedforward flies: the same the RNF has."""
CASCADE_KEYS = per_channel(CHANNELS, depth=("pitch", "depth_outer"))
"""What a tuned PID's design holds per channel: depth is the cascade, its inner pitch PID first."""
CASCADE_FF = Design("cascade-ff", ("depth",), TUNE, step=2, present=lambda p, loop: True,
                    tune=Tuning("feedforward-rate", {"depth": ("cascade",)},
                                doc="the depth feedforward's rate limit of the cascades and the LQI, from the "
                                    "vehicle's capacity"))
"""The depth cascade's feedforward rate limit (``gains.<store>.cascade``, read by
:func:`~auv_rnf_controller.designs.cascade_ff_rate`), of every kind whose depth loop feeds the
reference rate forward; made before the designs flown with it. A vehicle without one flies with
no limit, so it is never missing."""


def pid(channel: str, gains: PidGains, p: VehicleParams, dt: float) -> Pid:
    """A PID on ``channel`` with the vehicle's fin limits."""
    return Pid(channel, gains, dt, p.fins.max_angle, channel_sign(p, channel), p.fins.max_rate)


def _table3(spec: dict, channel: str, params: VehicleParams, design: VehicleParams, dt: float,
            plant_dt: float) -> Controller:
    gains_over = spec.get("gains", {}) or {}
    base = TABLE3[channel].__dict__ | (gains_over if "kp" in gains_over else {})
    return pid(channel, PidGains.from_dict(base, "controller.gains"), design, dt)


def _gains_spec(name: str):
    """A tuned PID kind's candidate in ``auv tune``: its gains per loop."""
    return lambda gains, channel: {"kind": name, "gains": gains}


def _tuned(variant: str):
    """The builder of a tuned PID whose gains are the vehicle's ``gains.<variant>``."""
    ff = variant == "ff"

    def build(spec: dict, channel: str, params: VehicleParams, design: VehicleParams, dt: float,
              plant_dt: float) -> Controller:
        gains_over = spec.get("gains", {}) or {}
        if channel != "depth":
            return pid(channel, tuned(variant, channel, gains_over, design), design, dt)
        inner = pid("pitch", tuned(variant, "pitch", gains_over, design), design, dt)
        return depth_cascade(tuned(variant, "depth_outer", gains_over, design), inner, design, dt, feedforward=ff,
                             ff_rate_max=cascade_ff_rate(design, variant) if ff else math.inf)

    return build


_TUNED_SCHEMA = Section({"gains": table(nested(PID_GAINS), GAIN_LOOPS, "gains per loop over the tuned ones")})
_FIN_READER = ("fins",)
"""The PIDs' rate-aware anti-windup reads the measured fin angle."""

TABLE3_KIND = Kind("pid-table3", "PID, Table 3 gains", _table3,
                   Section({"gains": nested(PID_GAINS, "a full set replacing Table 3's")}), parts=_FIN_READER,
                   order=1, role="paper", suite=True, panel=True,
                   claim="the Ziegler–Nichols PID (Table 3) is stable but \"does not follow\" the references")
TUNED_KIND = Kind("pid-tuned", "PID, tuned", _tuned("plain"), _TUNED_SCHEMA, parts=_FIN_READER,
                  designs=(Design("plain", CHANNELS, TUNE, step=3, joins=True,
                                  tune=Tuning("pid-search", CASCADE_KEYS, _gains_spec("pid-tuned"), PID_PARAMS,
                                              doc="the PIDs")),),
                  order=2, suite=True, per_vehicle=True, panel=True, store="plain")
TUNED_FF_KIND = Kind("pid-tuned-ff", "PID, tuned + preview", _tuned("ff"), _TUNED_SCHEMA, parts=_FIN_READER,
                     designs=(Design("ff", CHANNELS, TUNE, step=3, joins=True,
                                     tune=Tuning("pid-search", CASCADE_KEYS, _gains_spec("pid-tuned-ff"), FF_PARAMS,
                                                 fixed={"preview_steps": PREVIEW_STEPS},
                                                 doc="the PIDs with reference preview and rate feedforward")),
                              CASCADE_FF),
                     order=3, suite=True, per_vehicle=True, store="ff")
