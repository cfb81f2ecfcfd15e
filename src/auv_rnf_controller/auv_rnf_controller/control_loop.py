"""The controller node's functional core: assemble measurements, pair them with the
reference window, step the controller, and guard every input and output.

Rules (docs/interfaces.md says the same to driver authors):

* A measurement is the set of the parts a channel uses (:data:`auv_graph.contract.CHANNEL_PARTS`, plus the
  true state for the LQI and the MPC oracle) with one and the same stamp; the controller answers
  each complete set once, with a command stamped like the set. It does not wait for
  parts its channel never reads: each one it waited for would add a publish and a
  wake-up to the measurement-to-command latency. A set sent again (a lockstep plant's resend) gets the
  same answer again, without stepping the controller.
* The reference window r(t_k) … r(t_k+P) comes from samples keyed by grid index. In
  lockstep the window must be complete (the answer waits for it, exactly as offline);
  in realtime a missing sample takes the latest earlier one.
* Every input passes the gates of :mod:`auv_graph.plausibility` first: a part whose stamp
  lies in the future (or is stale) or whose frame id is not the contract's is dropped and
  counted; a set whose values are out of range or moved faster than the vehicle can (or a
  non-finite true state) is rejected and counted, and answered with the last valid
  command; a reference out of its channel's range or too far ahead is dropped and counted.
  A rejection makes the status ``degraded`` (WARN) for ``REJECT_HOLD_S``, with the reason.
* A non-finite controller output is rejected and counted, and the controller is reset to
  its safe start (its state would stay non-finite); so nothing non-finite or implausible
  ever reaches the fins.
* No valid measurement for ``timeout`` seconds: the safe command (fins neutral) is held
  until measurements return. A measurement left waiting for its reference window that
  long is answered with the last valid command and counted.
* An absolute reference (a mission; :func:`auv_graph.contract.absolute_reference`) is
  shaped by the :class:`~auv_rnf_controller.governor.Governor` from the output measured
  at the loop's first step, and the controller works in deviations from that output (its
  datum), the coordinates every design and network of the stack was made in. A driver may
  wrap its heading to [−π, π): every controller wraps its heading errors (``channel_error``).
  With ``governor: {adapt: true}`` on the reference its limits follow what the vehicle shows
  (:mod:`auv_rnf_controller.rate_adaptation`): lowered while the fins saturate or the output lags,
  and by the online estimate of the steady rate per unit fin; shown in the status
  (``governor_rate``, ``governor_scale``, ``governor_why``, ``estimate_*``) and logged when the
  rate moves by a tenth.
* A deviation reference (the paper's) is taken around the start. The simulator's outputs are
  already deviations from it; a driver's heading and depth are the vehicle's own, so with
  ``start_datum`` the loop takes its datum from the heading or depth measured at its first
  step, as for an absolute reference, and a depth sample that would lie above the surface from
  there is rejected (never commanded).
* Realtime: the interval of the measurement sets is judged by their stamps (the driver's
  clock), not by when they arrive (a loaded receiver's).
* A driver may declare its fin limit (:meth:`ControlLoop.declare_fins`): the commands are
  clamped to it, and a limit other than the scenario's is a warning.
* Vehicle mode (:class:`VehicleLoop`): each channel has its own loop with the rules above;
  a measurement set is answered once every channel has answered it, with the steering
  channel's rudder and the dive channel's stern planes in one command.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np

from auv_graph.contract import (
    NEUTRAL,
    PART_FRAMES,
    PART_TOPICS,
    RATE_TOLERANCE,
    Measurements,
    absolute_reference,
    fin_command,
    governor_settings,
    grid_index,
    reference_depth,
    reference_topic,
    step_ns,
)
from auv_graph.plausibility import Bound, Gate, bounds, stamp_problem
from auv_graph.reference_buffer import ReferenceBuffer
from auv_graph.scenario import Scenario, ScenarioError
from auv_rnf_controller.base import Controller, Observation
from auv_rnf_controller.factory import make_controller
from auv_rnf_controller.fin_model import FinEstimate
from auv_rnf_controller.governor import Governor
from auv_rnf_controller.rate_adaptation import ChannelRates, RateAdaptation
from auv_vehicles.capacity import capacity, steady_gains


def make_scenario_controller(scn: Scenario) -> Controller:
    """The scenario's controller (the controller node and the offline loop build it here)."""
    try:
        return make_controller(scn.controller, scn.channel, scn.vehicle_params(), scn.control_dt,
                               design_params=scn.design_params(), plant_dt=scn.plant_dt)
    except (ValueError, KeyError) as exc:
        raise ScenarioError(f"controller: {exc}") from None


def observation(k: int, dt: float, window, meas: Measurements, true_state: dict | None) -> Observation:
    """Step k's Observation from the reference window r(t_k) … r(t_k+P) (P = len(window) − 1)."""
    return Observation(k=k, t=k * dt, ref=float(window[0]), meas=meas, ref_preview=tuple(map(float, window[1:])),
                       true_state=true_state)


USED_VALUES = {"attitude": slice(0, 3), "depth": slice(2, 3), "fins": slice(0, 2), "rates": slice(0, 3),
               "true_state": slice(None)}
"""The values of each part a controller reads (depth: z only; fins: rudder and stern; rates: p, q, r)."""
PENDING_LIMIT = 64
"""Incomplete measurement sets (stamps) kept before the oldest is dropped."""

WAITING, RUNNING, TIMEOUT = "waiting", "running", "measurement-timeout"
RATE_WINDOW = 40
"""Complete measurement sets whose median stamp interval is compared with the control period (realtime)."""
DATUM_CHANNELS = ("yaw", "depth")
"""The channels whose output has no natural zero (a heading, a depth): the model is the same
around any, so a deviation reference is taken around the measured start (``start_datum``)."""
FIN_LIMIT_TOLERANCE = 1e-6
"""[rad] A declared fin limit this close to the scenario's is the same limit."""
REJECT_HOLD_S = 1.0
"""Wall seconds the status stays degraded after a rejected input."""
PART_QUANTITIES = {"attitude": ("roll", "pitch", "yaw"), "depth": ("depth",), "fins": ("rudder", "stern"),
                   "rates": ("roll_rate", "pitch_rate", "yaw_rate")}
"""The quantities of each measurement part, in the order of its used values (depth: z, the third)."""
GATED = {"rudder": ("rudder",), "yaw": ("yaw", "rudder", "yaw_rate"), "pitch": ("pitch", "stern", "pitch_rate"),
         "depth": ("depth", "pitch", "stern", "pitch_rate")}
"""The quantities a channel's controllers use, which its gate checks (a quantity it does not
use, e.g. the yaw of a depth run, may do what it likes)."""
OUTPUT_QUANTITY = {"rudder": "rudder", "yaw": "yaw", "pitch": "pitch", "depth": "depth"}
"""The measured quantity that is each channel's output (its reference's range)."""


@dataclass
class Answer:
    """A command to publish: stamp [ns] (None: the node's clock now), fins, status."""

    stamp_ns: int | None
    fins: tuple[float, float]
    status: dict[str, float | str] = field(default_factory=dict)


class MeasurementAssembler:
    """Collects the parts of a measurement set by stamp; returns a set once it is complete."""

    def __init__(self, parts: Sequence[str]) -> None:
        self.parts = tuple(parts)
        self.pending: dict[int, dict[str, tuple[float, ...]]] = {}
        self.done = -1

    def add(self, stamp_ns: int, part: str, values: tuple[float, ...]) -> dict[str, tuple[float, ...]] | None:
        if stamp_ns <= self.done:
            return None
        got = self.pending.setdefault(stamp_ns, {})
        got[part] = values
        if len(got) < len(self.parts):
            if len(self.pending) > PENDING_LIMIT:
                del self.pending[min(self.pending)]
            return None
        del self.pending[stamp_ns]
        self.done = stamp_ns
        for s in [s for s in self.pending if s < stamp_ns]:
            del self.pending[s]
        return got


def to_measurements(parts: dict[str, tuple[float, ...]]) -> Measurements:
    """attitude (roll, pitch, yaw), depth (north, east, z), fins (rudder, stern), rates (p, q, r).

    A part the set does not hold reads NaN, so a controller that used it anyway would
    have its command rejected rather than act on a made-up value.
    """
    nan = math.nan
    roll, pitch, yaw = parts.get("attitude", (nan, nan, nan))
    rudder, stern = parts.get("fins", (nan, nan))[:2]
    p, q, r = parts.get("rates", (nan, nan, nan))[:3]
    return Measurements(roll, pitch, yaw, parts.get("depth", (nan, nan, nan))[2], rudder, stern, p, q, r)


def to_true_state(values: tuple[float, ...]) -> dict[str, np.ndarray]:
    """sim/true_state positions [v, r, ψ, q, θ, z, δr, δs] as the Observation's dict."""
    x = np.asarray(values, dtype=float)
    return {"steer": x[0:3], "dive": x[3:6], "fins": x[6:8]}


def gated_values(channel: str, parts: dict[str, tuple[float, ...]]) -> dict[str, float]:
    """The quantities of a measurement set that a channel's plausibility gate checks."""
    out = {}
    for name, values in parts.items():
        out.update(zip(PART_QUANTITIES.get(name, ()), values[USED_VALUES[name]], strict=False))
    return {q: out[q] for q in GATED[channel] if q in out}


class ControlLoop:
    """One controller core behind the graph's guards; times ``now`` are wall seconds.

    ``events`` collects what the node should log (a timeout, a recovery); the node
    takes them after each call. ``parts``: the measurement parts a set must hold before it is
    answered (:meth:`auv_graph.scenario.Scenario.measurement_parts`).
    """

    def __init__(self, controller: Controller, channel: str, dt: float, dt_ns: int, preview: int,
                 strict: bool, parts: tuple[str, ...], timeout: float, governor: Governor | None = None,
                 fin_estimate: FinEstimate | None = None, limits: dict[str, Bound] | None = None,
                 start_datum: bool = False, adaptation: RateAdaptation | None = None) -> None:
        self.ctrl, self.channel, self.dt, self.dt_ns = controller, channel, dt, dt_ns
        self.governor = governor
        self.adaptation = adaptation if governor is not None else None
        """The governor's limits watched and learned in flight (None: the design's, fixed)."""
        self.datum = 0.0
        self.start_datum = start_datum and governor is None and channel in DATUM_CHANNELS
        """A deviation reference around the output measured at the first step (a driver's)."""
        self.datum_set = False
        self.fin_limit = math.inf
        """[rad] The driver's declared fin limit (:meth:`declare_fins`); the commands are clamped to it."""
        self.seen: set[str] = set()
        """The measurement parts that came at all (what a start timeout names as missing)."""
        self.preview, self.strict, self.timeout = preview, strict, timeout
        self.fin_estimate = fin_estimate
        self.assembler = MeasurementAssembler([p for p in parts if not (fin_estimate and p == "fins")])
        self.refs = ReferenceBuffer()
        self.gate = Gate(limits or {})
        self.ref_lead = reference_depth(preview)
        self.state = WAITING
        self.last_cmd = NEUTRAL
        self.last_valid = -math.inf
        self.waiting: list[tuple[int, Measurements, dict | None, float]] = []
        self.counts = {"answered": 0, "rejected_measurements": 0, "rejected_references": 0,
                       "rejected_commands": 0, "missing_reference": 0, "measurement_timeouts": 0,
                       "repeated": 0, "rejected_stamps": 0, "rejected_frames": 0, "controller_resets": 0,
                       "deadline_overruns": 0, "foreign_publishers": 0, "setting_changes": 0,
                       "rejected_settings": 0}
        self.setting = ""
        """The last change of a live setting (:mod:`auv_rnf_controller.live_settings`), or its refusal."""
        self.core_status: dict[str, float] = {}
        self.events: list[str] = []
        self.last_answer: Answer | None = None
        self.warnings: dict[str, str] = {}
        self.set_stamps: list[int] = []
        self.rejection: tuple[float, str] | None = None
        self.now = 0.0
        self.gap_s = 0.0
        """Wall seconds the measurements stopped for (each measurement timeout, less one period):
        a realtime plant that stalled runs that much later than the wall clock says."""

    @property
    def has_reference(self) -> bool:
        return self.refs.latest is not None

    @property
    def parts(self) -> tuple[str, ...]:
        """The measurement parts this loop waits for."""
        return self.assembler.parts

    def add_reference(self, k: int, value: float, channel: str | None = None,
                      clock_k: int | None = None) -> list[Answer]:
        """A reference sample r(t_k) (of ``channel``, if given: it must be this loop's); answers
        any measurement that was waiting for it. ``clock_k``: the receiver's clock as a grid
        index (realtime; None: lockstep, where the newest answered step stands for now)."""
        if channel not in (None, self.channel):
            raise ValueError(f"a {channel} reference for the {self.channel} loop")
        why = self._reference_problem(k, value, clock_k)
        if why is not None or not self.refs.add(k, value):
            self.counts["rejected_references"] += 1
            self._rejected(f"{reference_topic(self.channel)}: {why or 'not finite'}")
            return []
        return self._retry_waiting()

    def _reference_problem(self, k: int, value: float, clock_k: int | None) -> str | None:
        """Out of the channel's output range, or further ahead than a reference publishes."""
        b = self.gate.limits.get(OUTPUT_QUANTITY[self.channel])
        if b is not None and math.isfinite(value) and not b.lo <= value <= b.hi:
            return f"{value:.6g} outside the {self.channel} range [{b.lo:.6g}, {b.hi:.6g}]"
        if self._above_surface(value):
            return (f"{value:.6g} m from the measured start at {self.datum:.6g} m is above the surface "
                    f"({value + self.datum:.6g} m)")
        now_k = clock_k if clock_k is not None else grid_index(max(self.assembler.done, 0), self.dt_ns)
        if k - now_k > self.ref_lead:
            return f"sample {k - now_k} steps ahead (at most {self.ref_lead})"
        return None

    def add_part(self, stamp_ns: int, part: str, values: tuple[float, ...], now: float,
                 clock_ns: int | None = None, frame: str | None = None) -> list[Answer]:
        """One part of a measurement set; the answer once the set is complete.

        ``clock_ns``: the receiver's clock (realtime; None: lockstep, see
        :func:`~auv_graph.plausibility.stamp_problem`); ``frame``: the header's frame id
        (None: not checked, offline)."""
        self.now = now
        self.seen.add(part)
        if part == self.assembler.parts[0] and self.last_answer is not None and stamp_ns == self.last_answer.stamp_ns:
            self.counts["repeated"] += 1
            return [self.last_answer]
        if frame is not None and PART_FRAMES[part] and frame != PART_FRAMES[part]:
            self.counts["rejected_frames"] += 1
            self._rejected(f"{PART_TOPICS[part]}: frame_id {frame!r}, the contract's is {PART_FRAMES[part]!r}")
            return []
        newest = self.assembler.done if self.assembler.done >= 0 else None
        why = stamp_problem(stamp_ns, clock_ns, self.timeout, newest, self.dt_ns)
        if why is not None:
            self.counts["rejected_stamps"] += 1
            self._rejected(f"{PART_TOPICS[part]}: {why}")
            return []
        parts = self.assembler.add(stamp_ns, part, values)
        return [] if parts is None else self._on_set(stamp_ns, parts, now)

    def _rejected(self, reason: str) -> None:
        """A rejected input: degraded for REJECT_HOLD_S, and said in the log (once per reason kind)."""
        first = self.rejection is None or self.now - self.rejection[0] > REJECT_HOLD_S
        self.rejection = (self.now, reason)
        if first:
            self.events.append(f"rejected input: {reason}")

    def _on_set(self, stamp_ns: int, parts: dict, now: float) -> list[Answer]:
        gated = gated_values(self.channel, parts)
        if self.fin_estimate is not None:
            parts = {**parts, "fins": self.fin_estimate.part()}
        meas = to_measurements(parts)
        ts = parts.get("true_state")
        why = self.gate.problem(stamp_ns, gated) if self.gate.limits else None
        if why is None and not all(all(map(math.isfinite, values[USED_VALUES[name]])) for name, values in parts.items()):
            why = "a value is not finite"
        if why is not None:
            self.counts["rejected_measurements"] += 1
            self._rejected(f"measurement at {stamp_ns * 1e-9:.3f} s: {why}")
            return [self._answer(stamp_ns)]
        self.gate.accept(stamp_ns, gated)
        self._valid_measurement(now)
        if not self.strict:
            self._check_rate(stamp_ns)
        true_state = to_true_state(ts) if ts is not None else None
        window = self._window(stamp_ns)
        if window is None and self.strict:
            self.waiting.append((stamp_ns, meas, true_state, now))
            return []
        if window is None:
            self.counts["missing_reference"] += 1
            return [self._answer(stamp_ns)]
        return [self._step(stamp_ns, window, meas, true_state)]

    def _valid_measurement(self, now: float) -> None:
        if self.state == TIMEOUT:
            self.events.append(f"measurements back after {now - self.last_valid:.2f} s; control resumed")
            self.gap_s += now - self.last_valid - self.dt
        self.last_valid, self.state = now, RUNNING

    def _check_rate(self, stamp_ns: int) -> None:
        """Realtime: the median stamp interval of the last RATE_WINDOW valid sets against the control
        period. Stamps, not arrival times: a receiver that is late on a loaded machine is not a driver
        measuring at the wrong rate."""
        self.set_stamps.append(stamp_ns)
        if len(self.set_stamps) < RATE_WINDOW:
            return
        interval = float(np.median(np.diff(self.set_stamps))) * 1e-9
        self.set_stamps.clear()
        if abs(interval / self.dt - 1.0) > RATE_TOLERANCE:
            self.warn("rate", f"measurement sets are stamped every {interval:.4f} s, the control period is "
                      f"{self.dt:g} s ({100 * (interval / self.dt - 1):+.0f} %): the designs assume the period")

    def warn(self, key: str, reason: str) -> None:
        """A condition that degrades the run: said once in the log and kept in the status."""
        if key not in self.warnings:
            self.warnings[key] = reason
            self.events.append(f"degraded: {reason}")

    def _window(self, stamp_ns: int) -> list[float] | None:
        k = grid_index(stamp_ns, self.dt_ns)
        return (self.refs.window if self.strict else self.refs.window_hold)(k, self.preview)

    def _step(self, stamp_ns: int, window: list[float], meas: Measurements,
              true_state: dict | None) -> Answer:
        k = grid_index(stamp_ns, self.dt_ns)
        extra = {}
        if self.governor is not None:
            commanded = window
            window, meas, true_state = self._shaped(k, window, meas, true_state)
            extra = {"ref_cmd": float(commanded[0])}
        elif self.start_datum:
            window, meas, true_state = self._around_start(k, window, meas, true_state)
            extra = {"datum": self.datum}
        out = self.ctrl.step(observation(k, self.dt, window, meas, true_state))
        absolute = self.governor is not None or self.start_datum
        ref = float(window[0]) + self.datum if absolute else float(window[0])
        self.core_status = {**out.status, "u": out.u, "ref": ref, **extra}
        if self.adaptation is not None:
            self._adapt(window[0], meas, out.u)
        if math.isfinite(out.u):
            self.last_cmd = fin_command(self.channel, self._clamped(out.u))
        else:
            self.counts["rejected_commands"] += 1
            self.counts["controller_resets"] += 1
            self.ctrl.reset()
            self._rejected(f"controller output {out.u} at {k * self.dt:.2f} s: controller reset to its start")
        return self._answer(stamp_ns)

    def _adapt(self, shaped: float, meas: Measurements, u: float) -> None:
        """The adaptation's step on the shaped reference and output (both relative to the datum) and the
        command: the governor's scale for the samples it shapes next, the status, a log line on a change."""
        ad, gov = self.adaptation, self.governor
        y = meas.output(self.channel)
        model_output = meas.yaw if self.channel == "yaw" else meas.pitch
        gov.scale_to(ad.step(shaped, y, u, gov.v, model_output))
        self.core_status.update(ad.status())
        if ad.changed():
            unit, k = ("°/s", math.degrees(1.0)) if self.channel == "yaw" else ("m/s", 1.0)
            self.events.append(f"governor: {self.channel} rate {gov.rate * k:.3g} {unit} "
                               f"({100 * gov.scale:.0f} % of the design's {gov.design_rate * k:.3g} {unit}): {ad.why}")

    @property
    def newest_ns(self) -> int:
        """The stamp of the newest complete measurement set (−1: none yet)."""
        return self.assembler.done

    def peer_lost(self, now: float, timeout: float) -> bool:
        """Measurements came and have been gone for ``timeout`` wall seconds: the driver is gone."""
        return math.isfinite(self.last_valid) and now - self.last_valid > timeout

    def note_compute(self, seconds: float) -> None:
        """The wall time one answer took: longer than the control period is a deadline overrun."""
        if seconds > self.dt:
            self.counts["deadline_overruns"] += 1

    def note_setting(self, refused: str | None, changed: Sequence[str]) -> None:
        """A live setting changed (``changed``: "name old -> new" each) or a change ``refused`` (why)."""
        if refused:
            self.counts["rejected_settings"] += 1
            self.setting = f"refused: {refused}"
        else:
            self.counts["setting_changes"] += len(changed)
            self.setting = "; ".join(changed)

    def note_publishers(self, others: Sequence[str]) -> None:
        """Other publishers on the command topic than this controller (node names)."""
        self.counts["foreign_publishers"] = len(others)
        if not others:
            self.warnings.pop("publishers", None)
        else:
            self.warn("publishers", f"another publisher on cmd/fins ({', '.join(others)}): only the "
                      "controller may steer; the plant rejects its commands")

    def _shaped(self, k: int, commanded: list[float], meas: Measurements, true_state: dict | None
                ) -> tuple[list[float], Measurements, dict | None]:
        """The governor's window and the measurement, both relative to the datum (see the module docstring)."""
        gov = self.governor
        y = meas.output(self.channel)
        if not gov.started:
            gov.start(k, y)
            self.datum = y
        shaped = gov.window(k, commanded)
        meas, true_state = self._relative(y, meas, true_state)
        return [v - self.datum for v in shaped], meas, true_state

    def _around_start(self, k: int, window: list[float], meas: Measurements, true_state: dict | None
                      ) -> tuple[list[float], Measurements, dict | None]:
        """A deviation reference around the output measured at the first step (``start_datum``): the
        window as given, the measurement relative to that datum."""
        y = meas.output(self.channel)
        if not self.datum_set:
            self.datum, self.datum_set = y, True
            self.events.append(f"{reference_topic(self.channel)} is a deviation around the measured start: "
                               f"{self.channel} {y:.6g} {'m' if self.channel == 'depth' else 'rad'}")
            window = self._start_window(k, window)
        meas, true_state = self._relative(y, meas, true_state)
        return window, meas, true_state

    def _start_window(self, k: int, window: list[float]) -> list[float]:
        """The first step's window once the datum is known: samples above the surface dropped (each
        held by the one before it; none left: hold the start)."""
        above = [j for j, v in self.refs.values.items() if self._above_surface(v)]
        if not above:
            return window
        self.refs.discard(above)
        self.counts["rejected_references"] += len(above)
        self._rejected(f"{reference_topic(self.channel)}: {len(above)} samples above the surface from the "
                       f"measured start at {self.datum:.6g} m")
        return (self.refs.window_hold(k, self.preview) if self.refs.values else None) or [0.0] * len(window)

    def _above_surface(self, value: float) -> bool:
        """A depth sample that, around the measured start, would command the vehicle above the surface."""
        return self.datum_set and self.channel == "depth" and value + self.datum < 0.0

    def _relative(self, y: float, meas: Measurements, true_state: dict | None
                  ) -> tuple[Measurements, dict | None]:
        """The measured output ``y`` (and the true state's) relative to the datum."""
        yaw = self.channel == "yaw"
        meas = meas._replace(**{"yaw" if yaw else "depth": y - self.datum})
        if true_state is not None:
            plane = "steer" if yaw else "dive"
            x = true_state[plane].copy()
            x[2] -= self.datum  # ψ of [v, r, ψ], z of [q, θ, z]
            true_state = {**true_state, plane: x}
        return meas, true_state

    def _clamped(self, u: float) -> float:
        """``u`` within the driver's declared fin limit (unchanged without one)."""
        if math.isinf(self.fin_limit):
            return u
        return min(max(u, -self.fin_limit), self.fin_limit)

    def declare_fins(self, max_angle: float, scenario: float, design: float, source: str = "the driver") -> None:
        """The vehicle's declared fin limit [rad]: commands are clamped to it from the next step;
        one other than the scenario's true (``scenario``) or design model's (``design``) is a warning."""
        self.fin_limit = max_angle
        why = fin_limit_mismatch(max_angle, scenario, design, source)
        if why:
            self.warn("fins", why)
        else:
            self.warnings.pop("fins", None)

    def waiting_for(self) -> str | None:
        """What the loop still waits for before its first valid measurement set (None: it had one)."""
        if self.state != WAITING:
            return None
        if not self.has_reference:
            return reference_topic(self.channel)
        missing = [PART_TOPICS[p] for p in self.parts if p not in self.seen]
        if missing:
            return ", ".join(missing)
        if self.rejection is not None:
            return f"a valid measurement set (the last rejected: {self.rejection[1]})"
        return f"a complete measurement set ({', '.join(PART_TOPICS[p] for p in self.parts)} never with one stamp)"

    def _answer(self, stamp_ns: int | None) -> Answer:
        if self.fin_estimate is not None:
            self.fin_estimate.advance(self.last_cmd)
        if stamp_ns is not None:
            self.counts["answered"] += 1
        answer = Answer(stamp_ns, self.last_cmd, self.status())
        if stamp_ns is not None:
            self.last_answer = answer
        return answer

    def _retry_waiting(self) -> list[Answer]:
        out = []
        while self.waiting:
            stamp_ns, meas, ts, _ = self.waiting[0]
            window = self._window(stamp_ns)
            if window is None:
                break
            self.waiting.pop(0)
            out.append(self._step(stamp_ns, window, meas, ts))
        return out

    def poll(self, now: float) -> list[Answer]:
        """Timeouts at wall time ``now``: the answers to publish (the neutral hold included)."""
        out = []
        while self.waiting and now - self.waiting[0][3] > self.timeout:
            stamp_ns = self.waiting.pop(0)[0]
            self.counts["missing_reference"] += 1
            self.events.append(f"no reference window for the measurement at {stamp_ns * 1e-9:.3f} s "
                               f"within {self.timeout:g} s; last command held")
            out.append(self._answer(stamp_ns))
        self.now = now
        if self.state == RUNNING and now - self.last_valid > self.timeout:
            self.state = TIMEOUT
            self.gate.reset()
            self.counts["measurement_timeouts"] += 1
            self.events.append(f"no valid measurement for {self.timeout:g} s: holding fins neutral")
        if self.state == TIMEOUT:
            self.last_cmd = NEUTRAL
            out.append(self._answer(None))
        return out

    def take_events(self) -> list[str]:
        events, self.events = self.events, []
        return events

    def status(self) -> dict[str, float | str]:
        """The controller/status record: mode, state and reason, the core's status and the guard counters."""
        state, reason = self.state_reason()
        setting = {"setting": self.setting} if self.setting else {}
        return {"mode": self.state, "state": state, "reason": reason, **self.core_status,
                **{k: float(v) for k, v in self.counts.items()}, **setting}

    def state_reason(self) -> tuple[str, str]:
        """:data:`auv_graph.contract.STATUS_STATES` state, and why."""
        if self.state == TIMEOUT:
            return "fault", f"no valid measurement for {self.timeout:g} s: fins neutral"
        if self.state == WAITING:
            if not self.has_reference:
                why = f"waiting for {reference_topic(self.channel)}"
            else:
                why = "waiting for a complete measurement set: " + ", ".join(PART_TOPICS[p] for p in self.assembler.parts)
            return "waiting", "; ".join([why, *self.warnings.values()])
        reasons = list(self.warnings.values())
        if self.rejection is not None and self.now - self.rejection[0] <= REJECT_HOLD_S:
            reasons.insert(0, f"rejected input: {self.rejection[1]}")
        if reasons:
            return "degraded", "; ".join(reasons)
        return "running", ""


def fin_limit_mismatch(declared: float, scenario: float, design: float, source: str = "the driver") -> str | None:
    """Why a vehicle's declared fin limit [rad] does not fit the scenario's (None: it does)."""
    if abs(declared - scenario) <= FIN_LIMIT_TOLERANCE and abs(declared - design) <= FIN_LIMIT_TOLERANCE:
        return None
    return (f"{source} declares fins of ±{math.degrees(declared):.4g}°, the scenario's vehicle "
            f"±{math.degrees(scenario):.4g}° and its design model ±{math.degrees(design):.4g}° (vehicle.overrides.fins, "
            f"design_overrides.fins): commands clamped to ±{math.degrees(min(declared, design)):.4g}°")


MODE_RANK = (RUNNING, WAITING, TIMEOUT)
STATE_RANK = ("running", "degraded", "waiting", "fault")
"""A vehicle's mode and state are its worst channel's, in these orders."""


class VehicleLoop:
    """Vehicle mode: a steering and a dive channel, each behind its own :class:`ControlLoop`,
    answered together in one fin command (rudder from the first, stern planes from the second).

    Status keys are the channel loops' own, prefixed ``<channel>.``; ``mode`` is the worst.
    """

    def __init__(self, loops: dict[str, ControlLoop]) -> None:
        self.loops = loops
        self.channels = tuple(loops)
        self.parts = tuple(dict.fromkeys(p for lp in loops.values() for p in lp.assembler.parts))
        self.answered: dict[int, dict[str, Answer]] = {}
        """Channel answers by stamp until every channel has answered (older stamps then dropped)."""

    @property
    def has_reference(self) -> bool:
        return all(lp.has_reference for lp in self.loops.values())

    def add_reference(self, k: int, value: float, channel: str | None = None,
                      clock_k: int | None = None) -> list[Answer]:
        if channel not in self.loops:
            raise ValueError(f"a reference for {channel!r}: vehicle mode takes {', '.join(self.channels)}")
        return self._combine(channel, self.loops[channel].add_reference(k, value, clock_k=clock_k))

    def add_part(self, stamp_ns: int, part: str, values: tuple[float, ...], now: float,
                 clock_ns: int | None = None, frame: str | None = None) -> list[Answer]:
        out = []
        for ch, lp in self.loops.items():
            if part in lp.assembler.parts:
                out += self._combine(ch, lp.add_part(stamp_ns, part, values, now, clock_ns, frame))
        return out

    @property
    def newest_ns(self) -> int:
        return min(lp.newest_ns for lp in self.loops.values())

    @property
    def gap_s(self) -> float:
        return max(lp.gap_s for lp in self.loops.values())

    def peer_lost(self, now: float, timeout: float) -> bool:
        return any(lp.peer_lost(now, timeout) for lp in self.loops.values())

    def note_compute(self, seconds: float) -> None:
        next(iter(self.loops.values())).note_compute(seconds)

    def note_publishers(self, others: Sequence[str]) -> None:
        next(iter(self.loops.values())).note_publishers(others)

    def declare_fins(self, max_angle: float, scenario: float, design: float, source: str = "the driver") -> None:
        """Each channel's commands within the declared limit; a mismatch is warned once (the first channel)."""
        first, *rest = self.loops.values()
        first.declare_fins(max_angle, scenario, design, source)
        for lp in rest:
            lp.fin_limit = max_angle

    def waiting_for(self) -> str | None:
        missing = [w for w in (lp.waiting_for() for lp in self.loops.values()) if w]
        return "; ".join(dict.fromkeys(missing)) or None

    def _combine(self, channel: str, answers: list[Answer]) -> list[Answer]:
        out = []
        for a in answers:
            got = self.answered.setdefault(a.stamp_ns, {})
            got[channel] = a
            if len(got) == len(self.loops):
                self.answered = {s: v for s, v in self.answered.items() if s > a.stamp_ns}
                out.append(self._joined(a.stamp_ns, got))
        return out

    def _joined(self, stamp_ns: int | None, got: dict[str, Answer]) -> Answer:
        steer, dive = (got[ch] for ch in self.channels)
        return Answer(stamp_ns, (steer.fins[0], dive.fins[1]), self._status({ch: a.status for ch, a in got.items()}))

    def _status(self, by_channel: dict[str, dict]) -> dict[str, float | str]:
        mode = max((st.get("mode", WAITING) for st in by_channel.values()), key=MODE_RANK.index)
        state = max((st.get("state", "waiting") for st in by_channel.values()), key=STATE_RANK.index)
        reason = "; ".join(f"{ch}: {st['reason']}" for ch, st in by_channel.items() if st.get("reason"))
        return {"mode": mode, "state": state, "reason": reason,
                **{f"{ch}.{k}": v for ch, st in by_channel.items() for k, v in st.items()
                   if k not in ("mode", "state", "reason")}}

    def warn(self, key: str, reason: str) -> None:
        next(iter(self.loops.values())).warn(key, reason)

    def poll(self, now: float) -> list[Answer]:
        out, hold = [], False
        for ch, lp in self.loops.items():
            answers = lp.poll(now)
            hold = hold or any(a.stamp_ns is None for a in answers)
            out += self._combine(ch, [a for a in answers if a.stamp_ns is not None])
        if hold:
            steer, dive = (self.loops[ch] for ch in self.channels)
            out.append(Answer(None, (steer.last_cmd[0], dive.last_cmd[1]), self.status()))
        return out

    def take_events(self) -> list[str]:
        return [f"{ch}: {e}" for ch, lp in self.loops.items() for e in lp.take_events()]

    def status(self) -> dict[str, float | str]:
        return self._status({ch: lp.status() for ch, lp in self.loops.items()})


def make_governor(scn: Scenario) -> Governor | None:
    """The governor of a one-channel scenario with an absolute reference (None otherwise), its
    limits the design model's capacity (:func:`auv_vehicles.capacity.capacity`)."""
    if not absolute_reference(scn.reference):
        return None
    rate, accel = capacity(scn.design_params()).limits(scn.channel)
    return Governor(rate, accel, scn.control_dt, angular=scn.channel == "yaw")


def make_rate_adaptation(scn: Scenario) -> RateAdaptation | None:
    """The adapting limits of a one-channel scenario whose absolute reference asks for them
    (``reference.governor.adapt``; None otherwise), around the design model's capacity."""
    if not absolute_reference(scn.reference):
        return None
    settings = governor_settings(scn.reference)
    if not settings["adapt"]:
        return None
    p = scn.design_params()
    turn_gain, pitch_gain = steady_gains(p)
    rates = ChannelRates(scn.channel, turn_gain if scn.channel == "yaw" else pitch_gain,
                         capacity(p).limits(scn.channel)[0], p.fins.max_angle, p["u0"])
    return RateAdaptation(rates, scn.control_dt, settings["floor"], settings["estimate"])


def make_fin_estimate(scn: Scenario, fin_feedback: bool) -> FinEstimate | None:
    """Without fin feedback: the fin estimate a kind that reads ``state/fins`` then uses (None
    with feedback, or for a kind that reads no fin); the rudder channel cannot do without it."""
    if fin_feedback or "fins" not in scn.measurement_parts():
        return None
    if scn.channel == "rudder":
        raise ScenarioError("fin_feedback: the rudder channel's output is the measured rudder; it needs state/fins")
    return FinEstimate(scn.design_params().fins, scn.plant_dt, scn.substeps)


def make_loop(scn: Scenario, strict: bool, timeout: float, controller: Controller | None = None,
              fin_feedback: bool = True, start_datum: bool = False) -> ControlLoop | VehicleLoop:
    """The scenario's control loop: one channel's, or a vehicle's (one loop per channel).
    ``fin_feedback`` False: a driver without ``state/fins`` (see :func:`make_fin_estimate`);
    ``start_datum``: a driver's outputs, deviation references around the measured start."""
    def one(sub: Scenario, ctrl: Controller | None) -> ControlLoop:
        ctrl = ctrl or make_scenario_controller(sub)
        ctrl.reset()
        dt_ns = step_ns(sub.control_dt)
        return ControlLoop(ctrl, sub.channel, sub.control_dt, dt_ns, sub.preview_steps, strict=strict,
                           parts=sub.measurement_parts(), timeout=timeout, governor=make_governor(sub),
                           fin_estimate=make_fin_estimate(sub, fin_feedback),
                           limits=bounds(sub.design_params(), sub.disturbance), start_datum=start_datum,
                           adaptation=make_rate_adaptation(sub))

    if not scn.vehicle_mode:
        return one(scn, controller)
    if controller is not None:
        raise ValueError("a vehicle-mode scenario builds its own controllers, one per channel")
    return VehicleLoop({ch: one(scn.sub(ch), None) for ch in scn.channels})
