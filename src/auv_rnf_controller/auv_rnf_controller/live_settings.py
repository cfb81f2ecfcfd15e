"""The controller settings that may change in flight, checked on the design model before they act.

The controller node declares each one as a ROS parameter named by channel (``yaw.kp``,
``depth.outer.ki``, ``yaw.rnf.u_nn_max``, ``yaw.rnf.learning``; docs/interfaces.md lists them),
with its range and unit, initialised from the scenario and the vehicle's designs. A change
(one parameter or a set, all or nothing) takes effect at the next control step:

* a PID's gains bumplessly (:meth:`auv_rnf_controller.pid.Pid.retune`: the integrator takes up
  the jump); the RNF's PD has no integrator, so its output steps by ΔK_P·e once;
* a change is refused, with the reason, when it leaves the channel's linear loop
  (:mod:`auv_rnf_controller.linear_loop`, on the scenario's design model) unstable, or with a
  peak sensitivity above :data:`LIVE_MS_MAX` and above the loop's current one (a change may
  always add margin). The RNF's PD is checked alone: it must hold the loop when the network is
  off. The depth cascade checks the inner pitch loop and the outer loop around it.

Settings that cannot change in flight (the network's structure and sampling, a PID's preview,
every LQI and MPC setting, the kind) are declared read-only, each saying why.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass, replace
from typing import Any

from auv_graph.scenario import Scenario
from auv_rnf_controller import kinds
from auv_rnf_controller.cascade import DepthCascade
from auv_rnf_controller.control_loop import ControlLoop, VehicleLoop
from auv_rnf_controller.linear_loop import LoopModel
from auv_rnf_controller.pid import Pid
from auv_rnf_controller.rnf import RnfController
from auv_vehicles.params import VehicleParams

LIVE_MS_MAX = 3.0
"""Peak sensitivity a live change may not push a loop past (gain margin ≥ 1.5, phase margin ≥ 19°).
The loop-shaping designs keep 1.6 and the tuner 2.0; some tuned loops sit above 3 (the paper's
plain depth cascade: 3.5), and those may only move toward more margin."""
GAIN_MAX = 1000.0
"""Upper end of every gain's range (a parameter range needs one; the margin check is the real bound)."""


@dataclass(frozen=True)
class Setting:
    """One controller setting as a parameter: ``fixed`` says why it cannot change in flight ("": it can)."""

    name: str
    value: float | int | bool | str
    description: str
    unit: str = ""
    lo: float | None = None
    hi: float | None = None
    fixed: str = ""

    def text(self) -> str:
        """The parameter's description: meaning, unit, and for a fixed one why."""
        unit = f" [{self.unit}]" if self.unit else ""
        why = f"; read-only in flight: {self.fixed}" if self.fixed else "; live: takes effect at the next step"
        return f"{self.description}{unit}{why}"


def _units(output: str) -> dict[str, str]:
    """Units of a PID's gains whose error is in ``output`` (rad or m) and whose command is in rad."""
    return {"kp": f"rad/{output}", "ki": f"rad/({output}·s)", "kd": f"rad·s/{output}", "derivative_filter": "",
            "kff_rate": f"rad·s/{output}", "d_filter_tau": "s", "r_decay": "1/s"}


PID_KEYS = {"kp": ("proportional gain", 0.0), "ki": ("integral gain", 0.0), "kd": ("derivative gain", 0.0),
            "derivative_filter": ("N: derivative filter bandwidth N·Kp/Kd", 0.1),
            "kff_rate": ("reference-rate feedforward gain", 0.0)}
"""A PID's live gains: (meaning, lower end)."""
PD_KEYS = {"kp": ("the PD's proportional gain K_P (eq. 6)", 0.0, GAIN_MAX),
           "kd": ("the PD's derivative gain K_D (eq. 6)", 0.0, GAIN_MAX),
           "d_filter_tau": ("the PD's derivative low-pass time constant", 0.0, 10.0),
           "r_decay": ("R of the PD's decay e^{-Rt} (eq. 6)", 0.0, 1.0)}
NN_KEYS = {"u_nn_max": "largest network command |u_NN|", "du_nn_max": "largest change of u_NN per network step",
           "rho": "reference model e(k+d) = rho·e(k)", "pred_err_max": "guard: running RMS prediction error "
           "above which the network hands over to the PD", "learning": "online RPROP identification on"}
NN_FIXED = ("nn_period", "d", "n_hidden", "window")
"""RNF settings that are the trained network's own structure and sampling."""


class _PidPart:
    """A PID's live gains at ``prefix``."""

    def __init__(self, prefix: str, pid: Pid, output: str, role: str) -> None:
        self.prefix, self.pid, self.output, self.role = prefix, pid, output, role

    def settings(self) -> list[Setting]:
        units, g = _units(self.output), self.pid.gains
        out = [Setting(self.prefix + k, float(getattr(g, k)), f"{self.role}: {what}", units[k], lo, GAIN_MAX)
               for k, (what, lo) in PID_KEYS.items()]
        out.append(Setting(self.prefix + "preview_steps", int(g.preview_steps), f"{self.role}: reference samples "
                           "the error looks ahead", "steps", fixed="the reference window is fixed at start"))
        return out

    def gains(self, values: Mapping[str, Any]) -> dict[str, float]:
        g = self.pid.gains
        return {k: float(values.get(self.prefix + k, getattr(g, k))) for k in PID_KEYS}

    def prepare(self, values: Mapping[str, Any]) -> Callable[[], None]:
        gains = replace(self.pid.gains, **self.gains(values))
        return lambda: self.pid.retune(gains)


class _RnfPart:
    """An RNF's live PD gains at ``prefix`` and its live network settings at ``prefix + 'rnf.'``."""

    def __init__(self, prefix: str, rnf: RnfController, output: str, role: str) -> None:
        self.prefix, self.rnf, self.output, self.role = prefix, rnf, output, role

    def _fields(self) -> dict[str, str]:
        """Parameter name → RnfConfig field."""
        out = {self.prefix + k: k for k in PD_KEYS}
        out |= {f"{self.prefix}rnf.{k}": ("online" if k == "learning" else k) for k in NN_KEYS}
        return out

    def settings(self) -> list[Setting]:
        c, units = self.rnf.config, _units(self.output)
        out = [Setting(self.prefix + k, float(getattr(c, k)), f"{self.role}: {what}", units[k], lo, hi)
               for k, (what, lo, hi) in PD_KEYS.items()]
        limits = {"u_nn_max": (0.0, c.u_max, "rad"), "du_nn_max": (1e-6, c.u_max, "rad"), "rho": (0.0, 1.0, ""),
                  "pred_err_max": (1e-6, 10.0, self.output)}
        for k, what in NN_KEYS.items():
            name = f"{self.prefix}rnf.{k}"
            if k == "learning":
                out.append(Setting(name, bool(c.online), f"{self.role}: {what}"))
            else:
                lo, hi, unit = limits[k]
                out.append(Setting(name, float(getattr(c, k)), f"{self.role}: {what}", unit, lo, hi))
        out += [Setting(f"{self.prefix}rnf.{k}", int(getattr(c, k)), f"{self.role}: RNF setting {k} (docs/rnf.md)",
                        fixed="the trained network's structure and sampling") for k in NN_FIXED]
        return out

    def gains(self, values: Mapping[str, Any]) -> dict[str, float]:
        c = self.rnf.config
        return {"kp": float(values.get(self.prefix + "kp", c.kp)), "kd": float(values.get(self.prefix + "kd", c.kd)),
                "d_filter_tau": float(values.get(self.prefix + "d_filter_tau", c.d_filter_tau))}

    def prepare(self, values: Mapping[str, Any]) -> Callable[[], None]:
        given = {f: values[name] for name, f in self._fields().items() if name in values}
        config = replace(self.rnf.config, **given)  # RnfConfig checks its own ranges (ValueError)

        def commit() -> None:
            self.rnf.config = config
        return commit


def _part(prefix: str, ctrl: Any, output: str, role: str) -> _PidPart | _RnfPart | None:
    if isinstance(ctrl, Pid):
        return _PidPart(prefix, ctrl, output, role)
    if isinstance(ctrl, RnfController):
        return _RnfPart(prefix, ctrl, output, role)
    return None


class ChannelSettings:
    """One channel's live settings: its controller's parts (the cascade: inner and outer) and
    the margin check on ``params`` (the design model) at control step ``dt``; ``loop`` (if any)
    counts the changes and refusals in its status."""

    def __init__(self, channel: str, ctrl: Any, kind: str, params: VehicleParams, dt: float,
                 loop: ControlLoop | None = None) -> None:
        self.channel, self.kind, self.params, self.dt, self.loop = channel, kind, params, dt, loop
        prefix = f"{channel}."
        output = "m" if channel == "depth" else "rad"
        if isinstance(ctrl, DepthCascade):
            self.inner = _part(prefix, ctrl.inner, "rad", "the depth cascade's inner pitch loop")
            self.outer = _part(prefix + "outer.", ctrl.outer, "m", "the depth cascade's outer depth loop")
        else:
            self.inner, self.outer = _part(prefix, ctrl, output, f"the {channel} loop"), None
        self.parts = [p for p in (self.inner, self.outer) if p is not None]
        self.model = LoopModel(params, channel, dt, cascade=self.outer is not None) if self.inner else None
        self.now = self.margin({})

    def settings(self) -> list[Setting]:
        note = kinds.installed()[self.kind].live_note if self.kind in kinds.installed() else ""
        why = f" (no live settings: {note})" if note and not self.parts else ""
        kind = Setting(f"{self.channel}.kind", self.kind, f"the {self.channel} controller's kind{why}",
                       fixed="a controller is built at start; restart with another scenario to change it")
        return [kind] + [s for p in self.parts for s in p.settings()]

    def margin(self, values: Mapping[str, Any]) -> float:
        """Peak sensitivity of the loop with ``values`` over the current settings (inf: unstable)."""
        if self.inner is None:
            return math.nan
        inner = self.inner.gains(values)
        if self.outer is not None:
            return self.model.outer_peak(inner, self.outer.gains(values))
        return self.model.peak(inner)

    def problem(self, values: Mapping[str, Any]) -> str | None:
        """Why ``values`` may not fly (None: they may)."""
        if self.inner is None:
            return None
        new, now = self.margin(values), self.now
        if not math.isfinite(new):
            return f"the {self.channel} loop would be unstable on the design model ({self.params.name})"
        if new > LIVE_MS_MAX and new > now:
            return (f"the {self.channel} loop's peak sensitivity would be {new:.2f} (now {now:.2f}); a change may "
                    f"not push it past {LIVE_MS_MAX:g} (too little gain and phase margin)")
        return None

    def prepare(self, values: Mapping[str, Any]) -> list[Callable[[], None]]:
        """What applies ``values`` (ValueError if a controller refuses them)."""
        return [p.prepare(values) for p in self.parts]


class LiveSettings:
    """Every channel's :class:`ChannelSettings` (one channel, or a vehicle's two)."""

    def __init__(self, channels: Mapping[str, ChannelSettings]) -> None:
        self.channels = dict(channels)
        self.settings = {s.name: s for ch in self.channels.values() for s in ch.settings()}

    def current(self, name: str) -> Any:
        """A setting's value now (its last accepted one)."""
        return self.settings[name].value

    def change(self, values: Mapping[str, Any]) -> tuple[str | None, list[str]]:
        """Apply ``values`` (parameter name → value) all or nothing: (None, what changed) or (why not, []);
        each channel's loop counts it (``setting_changes``, ``rejected_settings``)."""
        why, changed = self._change(values)
        if why:
            self.refuse(list(values), why)
            return why, changed
        for ch, cs in self.channels.items():
            mine = [c for c in changed if c.startswith(ch + ".")]
            if cs.loop is not None and mine:
                cs.loop.note_setting(None, mine)
        return why, changed

    def refuse(self, names: list[str], why: str) -> None:
        """Count a refused change of ``names`` (``rejected_settings``) on the channels they belong to;
        a name of no channel's (``use_sim_time``, a node parameter) on every channel."""
        mine = [ch for ch in self.channels if any(n.startswith(ch + ".") for n in names)] or list(self.channels)
        for ch in mine:
            loop = self.channels[ch].loop
            if loop is not None:
                loop.note_setting(why, [])

    def _change(self, values: Mapping[str, Any]) -> tuple[str | None, list[str]]:
        unknown = sorted(set(values) - set(self.settings))
        if unknown:
            return f"not a controller setting: {', '.join(unknown)}", []
        fixed = [n for n in values if self.settings[n].fixed and values[n] != self.settings[n].value]
        if fixed:
            return f"{fixed[0]} is read-only in flight: {self.settings[fixed[0]].fixed}", []
        for name, v in values.items():
            problem = _range_problem(self.settings[name], v)
            if problem:
                return problem, []
        by_channel = {ch: {n: v for n, v in values.items() if n.startswith(ch + ".")} for ch in self.channels}
        for ch, vals in by_channel.items():
            problem = self.channels[ch].problem(vals) if vals else None
            if problem:
                return problem, []
        try:
            commits = [c for ch, vals in by_channel.items() if vals for c in self.channels[ch].prepare(vals)]
        except ValueError as exc:
            return str(exc), []
        for commit in commits:
            commit()
        for ch, vals in by_channel.items():
            if vals:
                self.channels[ch].now = self.channels[ch].margin({})
        changed = []
        for vals in by_channel.values():
            for n, v in vals.items():
                if v != self.settings[n].value:
                    changed.append(f"{n} {self.settings[n].value!r} -> {v!r}")
                    self.settings[n] = replace(self.settings[n], value=v)
        return None, changed


def _range_problem(s: Setting, value: Any) -> str | None:
    """A value of the wrong type, not finite, or outside the setting's range."""
    if isinstance(s.value, bool) or isinstance(s.value, str):
        return None if type(value) is type(s.value) else f"{s.name}: must be a {type(s.value).__name__}"
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        return f"{s.name}: must be a finite number, got {value!r}"
    if s.lo is not None and not s.lo <= value <= s.hi:
        return f"{s.name}: must be in [{s.lo:g}, {s.hi:g}] {s.unit}".rstrip() + f", got {value!r}"
    return None


def for_loop(loop: ControlLoop | VehicleLoop, scn: Scenario) -> LiveSettings:
    """The live settings of a scenario's control loop (each channel on its own design model), whose
    changes and refusals each channel's loop counts in its status."""
    loops = loop.loops if isinstance(loop, VehicleLoop) else {scn.channel: loop}
    channels = {}
    for ch, lp in loops.items():
        sub = scn.sub(ch) if scn.vehicle_mode else scn
        channels[ch] = ChannelSettings(ch, lp.ctrl, str(sub.controller.get("kind", "")), sub.design_params(),
                                       sub.control_dt, lp)
    return LiveSettings(channels)
