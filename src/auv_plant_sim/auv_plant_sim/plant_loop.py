"""The plant node's functional core: when to measure, which command to integrate, what to log.

Lockstep (:class:`LockstepPlant`): step k measures, then waits for the command stamped
t_k and integrates ``substeps`` plant steps with it, exactly the offline loop's order
(the offline loop, ``auv_experiments.closed_loop``, runs this very class). An unanswered set is sent again every
``RESEND_S``; no command within ``command_timeout`` (wall seconds) is a fault: counted,
logged, and the step is integrated with the fins neutral.

Realtime (:class:`RealtimePlant`): every tick of a wall-clock timer integrates one plant
step with the command in force, then every ``substeps`` ticks measures. A command
integrates from the tick after it arrives; with no valid command for ``command_timeout``
the fins go neutral until commands return.

Both take only plausible commands (:meth:`PlantLoop.command_problem`: finite, within
``COMMAND_FACTOR`` times the fin limit, the body frame, a realtime stamp neither in the
future nor older than ``command_timeout``); the node takes only the controller's
(:mod:`auv_graph.command_owner`). Without a valid command for ``peer_timeout`` wall seconds
(the controller is gone) :meth:`PlantLoop.peer_lost` says so, and the node ends the run.

Both log the series the offline loop records (t, ref, y, u, fin, …) through
:class:`RunLog`: y (measured), y_true (noise-free, what the metrics score) and fin
from the plant itself, u as the command integrated over the step, ref from the
reference topic by grid index, and the NN prediction error and the fallback flag from
controller/status. So ``metrics.json`` is computed by the same
function on the same numbers as offline.
"""

from __future__ import annotations

import io
import json
import math
from array import array
from collections import deque
from dataclasses import dataclass
from pathlib import Path
from typing import BinaryIO

import numpy as np

from auv_graph.contract import (
    FRAME_BODY,
    NEUTRAL,
    absolute_reference,
    fin_index,
    finite,
    grid_index,
    measurements,
    true_output,
)
from auv_graph.metrics import in_linear_range
from auv_graph.plausibility import command_problem, stamp_problem
from auv_graph.reference_buffer import ReferenceBuffer
from auv_graph.run_record import SERIES, TRACK, RunResult, VehicleResult, run_metrics
from auv_graph.scenario import Scenario
from auv_plant_sim.disturbance import DisturbanceConfig
from auv_plant_sim.models import Plant, plant_model

COUNTED_STATUS = ("fallback", "saturated", "guard")
STATUS_KEYS = ("ref", "nn_pred_err") + COUNTED_STATUS
"""The controller/status values a run log keeps per step (as one tuple: a long run's log
stays small; the whole status is ~2.6 kB a step as a dict)."""
NO_STATUS = (math.nan, math.nan) + (0.0,) * len(COUNTED_STATUS)
RESEND_S = 0.25
"""Lockstep: wall seconds after which an unanswered measurement set is sent again.

Reliable volatile topics can lose the first samples while discovery is still matching
the two sides; a resend (same stamp, same numbers, no new noise draw) is harmless, since
the controller answers a stamp once and repeats that answer for a repeated set.
"""


def make_vehicle(scn: Scenario) -> Plant:
    """The scenario's simulated vehicle, of the plant model its parameter set names (the plant
    node and the offline loop build it here)."""
    params = scn.vehicle_params()
    dist = DisturbanceConfig.from_dict(scn.disturbance)
    initial = {k: float(v) for k, v in scn.initial.items()}
    return plant_model(params.model).build(params, dist, scn.seed, scn.plant_dt, initial)


@dataclass
class Sample:
    """One control step's measurement, for the node to publish."""

    stamp_ns: int
    meas: dict[str, float]
    true_state: list[float]
    rates: tuple[float, float, float] | None = None
    """The gyro's (p, q, r) [rad/s], when the plant publishes rates (``PlantLoop.with_rates``)."""

    def part(self, name: str) -> tuple[float, ...]:
        """The values of one measurement part as its topic carries them (docs/interfaces.md):
        attitude (roll, pitch, yaw), depth (north, east, z), fins (rudder, stern, 0), true_state."""
        m = self.meas
        if name == "attitude":
            return m["roll"], m["pitch"], m["yaw"]
        if name == "depth":
            return m["north"], m["east"], m["depth"]
        if name == "fins":
            return m["rudder"], m["stern"], 0.0
        if name == "rates":
            return self.rates
        return tuple(self.true_state)


LAG_STEPS = 2000
"""Steps a logged row waits for its reference sample and its controller/status before it is
written out. A status arrives a step or two after its command; in lockstep 2000 steps are about
1.4 s of wall time at full speed, in realtime 100 s. Anything later is counted (``late_status``)."""


class RowSpool:
    """Rows of float64 appended to a file (or to memory), read back once at the end: the run's
    series is on disk as it runs, so a long run's memory stays flat (a killed plant leaves its
    rows in ``series.spool``, column names in ``series.spool.json``).

    Each row is one unbuffered write, so a write that fails (a full disk) loses nothing: the
    rows from there on are kept in memory, ``error`` says so, and :meth:`read` joins both."""

    def __init__(self, columns: tuple[str, ...], path: Path | None = None) -> None:
        self.columns, self.path = columns, path
        self.rows = self.on_disk = 0
        self.error = ""
        self.memory: io.BytesIO | None = None
        self.file: BinaryIO | None = None
        if path is None:
            self.memory = io.BytesIO()
            return
        path.parent.mkdir(parents=True, exist_ok=True)
        path.with_name(path.name + ".json").write_text(json.dumps({"columns": list(columns), "dtype": "float64"}))
        self.file = open(path, "wb", buffering=0)  # noqa: SIM115 - closed by read()

    def append(self, row: np.ndarray) -> None:
        data = row.tobytes()
        self.rows += 1
        if self.memory is None:
            try:
                written = self.file.write(data)
                if written == len(data):
                    self.on_disk += 1
                    return
                raise OSError(f"short write ({written} of {len(data)} bytes)")
            except OSError as exc:
                self.error = (f"cannot write {self.path} ({exc.strerror or exc}): rows from step {self.on_disk} "
                              "on are kept in memory")
                self.memory = io.BytesIO()
        self.memory.write(data)

    def read(self) -> dict[str, np.ndarray]:
        """Every row as one array per column (the spool file is removed: the run's files replace it)."""
        parts = []
        if self.file is not None:
            self.file.close()
            parts.append(np.fromfile(self.path, dtype=np.float64, count=self.on_disk * len(self.columns)))
            self.path.unlink()
            self.path.with_name(self.path.name + ".json").unlink()
        if self.memory is not None:
            parts.append(np.frombuffer(self.memory.getvalue(), dtype=np.float64))
        table = np.concatenate(parts).reshape(-1, len(self.columns))
        return {c: table[:, i].copy() for i, c in enumerate(self.columns)}


class RunLog:
    """The offline loop's series, filled step by step from the graph and spooled out
    (:class:`RowSpool`) once its reference and status are in (:data:`LAG_STEPS`).

    An absolute (shaped) reference's ``ref`` is the governor's, from controller/status (what
    the controller was asked to track, and what the metrics score against); ``ref_cmd`` is
    the commanded setpoint from the reference topic.
    """

    def __init__(self, scn: Scenario, hold_reference: bool, spool: Path | None = None) -> None:
        self.scn, self.hold = scn, hold_reference
        self.shaped = absolute_reference(scn.reference)
        self.columns = SERIES + (("ref_cmd",) if self.shaped else ())
        self.spool = RowSpool(self.columns, spool)
        self.col = {c: i for i, c in enumerate(self.columns)}
        self.waiting: deque[tuple[int, np.ndarray]] = deque()
        self.refs = ReferenceBuffer(keep=2**62)  # pruned as rows are written, not by count
        self.status: dict[int, tuple[float, ...]] = {}
        self.counts = dict.fromkeys(COUNTED_STATUS, 0.0)
        self.written_grid = -(2**62)
        self.late_status = 0
        self.steps = 0

    def record(self, k: int, grid: int, meas: dict[str, float], true_state: list[float],
               applied: tuple[float, float], fins: tuple[float, float]) -> None:
        """Step k: its measurement, true state, the command integrated over it and the fins at its start."""
        m = measurements(meas)
        ch, c = self.scn.channel, self.col
        row = np.full(len(self.columns), np.nan)
        row[c["t"]], row[c["y"]] = k * self.scn.control_dt, m.output(ch)
        row[c["y_true"]], row[c["in_range"]] = true_output(ch, true_state), float(in_linear_range(ch, true_state))
        row[c["u"]], row[c["fin"]] = applied[fin_index(ch)], fins[fin_index(ch)]
        row[c["yaw"]], row[c["pitch"]], row[c["depth"]] = m.yaw, m.pitch, m.depth
        row[c["rudder"]], row[c["stern"]] = m.rudder, m.stern
        self.waiting.append((grid, row))
        self.steps = k + 1
        while len(self.waiting) > LAG_STEPS:
            self._write(*self.waiting.popleft())

    status_keys = STATUS_KEYS
    """The controller/status keys :meth:`add_status` reads (the others it never looks at)."""

    def add_status(self, grid: int, status: dict[str, float]) -> None:
        if grid <= self.written_grid:
            self.late_status += 1
            return
        self.status[grid] = tuple(_number(status.get(k, d)) for k, d in zip(STATUS_KEYS, NO_STATUS, strict=True))

    def add_reference(self, channel: str, k: int, value: float) -> None:
        self.refs.add(k, value)

    @property
    def has_reference(self) -> bool:
        return self.refs.latest is not None

    @property
    def spool_error(self) -> str:
        return self.spool.error

    def _write(self, g: int, row: np.ndarray) -> None:
        """Step row ``row`` (grid ``g``) with its reference and status, out to the spool."""
        c = self.col
        ref, nn_pred_err, *counted = self.status.get(g, NO_STATUS)
        if self.shaped:
            row[c["ref_cmd"]], row[c["ref"]] = self._reference(g), ref
        else:
            row[c["ref"]] = self._reference(g)
        row[c["nn_pred_err"]] = nn_pred_err
        for key, v in zip(COUNTED_STATUS, counted, strict=True):
            self.counts[key] += v
        self.spool.append(row)
        self.written_grid = g
        if self.spool.rows % LAG_STEPS == 0:
            self.refs.drop_before(g)
            self.status = {s: v for s, v in self.status.items() if s > g}

    def result(self, vehicle: Plant) -> RunResult:
        while self.waiting:
            self._write(*self.waiting.popleft())
        series = self.spool.read()
        return RunResult(self.scn, series, run_metrics(self.scn, series, vehicle, self.counts), self.counts)

    def _reference(self, g: int) -> float:
        if not self.hold:
            return self.refs.values.get(g, math.nan)
        window = self.refs.window_hold(g, 0)
        return math.nan if window is None else window[0]


def _number(v: float | str) -> float:
    """A status value as a float (a text value, which no kept key should be: NaN)."""
    return float(v) if isinstance(v, float | int) else math.nan


class VehicleLog:
    """Vehicle mode's log: one :class:`RunLog` per channel over the same steps, and the track."""

    def __init__(self, scn: Scenario, hold_reference: bool, spool: Path | None = None) -> None:
        self.scn = scn
        self.logs = {ch: RunLog(scn.sub(ch), hold_reference, _beside(spool, ch)) for ch in scn.channels}
        self.track = RowSpool(TRACK, _beside(spool, "track"))

    def record(self, k: int, grid: int, meas: dict[str, float], true_state: list[float],
               applied: tuple[float, float], fins: tuple[float, float]) -> None:
        for log in self.logs.values():
            log.record(k, grid, meas, true_state, applied, fins)
        self.track.append(np.array([meas["north"], meas["east"]]))

    @property
    def status_keys(self) -> tuple[str, ...]:
        """The controller/status keys :meth:`add_status` reads: each channel's, prefixed with it."""
        return tuple(f"{ch}.{k}" for ch, log in self.logs.items() for k in log.status_keys)

    def add_status(self, grid: int, status: dict[str, float]) -> None:
        for ch, log in self.logs.items():
            head = f"{ch}."
            log.add_status(grid, {k.removeprefix(head): v for k, v in status.items() if k.startswith(head)})

    def add_reference(self, channel: str, k: int, value: float) -> None:
        self.logs[channel].refs.add(k, value)

    @property
    def has_reference(self) -> bool:
        return all(log.has_reference for log in self.logs.values())

    @property
    def steps(self) -> int:
        return min(log.steps for log in self.logs.values())

    def result(self, vehicle: Plant) -> VehicleResult:
        track = {k: v[:self.steps] for k, v in self.track.read().items()}
        return VehicleResult(self.scn, {ch: log.result(vehicle) for ch, log in self.logs.items()}, track)

    @property
    def late_status(self) -> int:
        return sum(log.late_status for log in self.logs.values())

    @property
    def spool_error(self) -> str:
        return next((e for e in [*(log.spool_error for log in self.logs.values()), self.track.error] if e), "")


def _beside(spool: Path | None, part: str) -> Path | None:
    """A vehicle-mode log's spool for one of its parts (a channel, the track), beside ``spool``."""
    return None if spool is None else spool.with_name(f"{spool.stem}-{part}{spool.suffix}")


def make_log(scn: Scenario, hold_reference: bool, spool: Path | None = None) -> RunLog | VehicleLog:
    """The run log; ``spool``: the file its rows go to as the run goes (None: memory, offline)."""
    return VehicleLog(scn, hold_reference, spool) if scn.vehicle_mode else RunLog(scn, hold_reference, spool)


LATE_SAID = 5
"""Late commands a run logs one by one (step and latency), to place a stall; later ones are counted."""
LATE_KEPT = 1000
"""Late commands whose clock times graph.json keeps (``late_command_times_s``), to place them all."""
SLOW_FACTOR = 0.95
"""A realtime run whose vehicle time is below this share of its wall time says so at the end."""
MAX_CATCH_UP_S = 1.0
"""[s] The longest hold-up a realtime plant makes up at once (``RealtimePlant``): longer than the
controller's measurement timeout, so a stall the loop survives costs the vehicle no time."""
RECENT_STAMPS = 64
"""Measurements whose step a late command's log line can name (3.2 s at 20 Hz)."""


class PlantLoop:
    """What both modes share: the vehicle, the log, the fault counters and the events to log."""

    def __init__(self, scn: Scenario, vehicle: Plant, dt_ns: int, command_timeout: float,
                 hold_reference: bool, peer_timeout: float = math.inf, spool: Path | None = None) -> None:
        self.scn, self.vehicle, self.dt_ns, self.timeout = scn, vehicle, dt_ns, command_timeout
        self.peer_timeout = peer_timeout
        self.last_command = math.nan
        self.log = make_log(scn, hold_reference, spool)
        self.k = 0
        self.done = False
        self.pending: tuple[int, dict[str, float], list[float], tuple[float, float]] | None = None
        self.counts = {"missed_commands": 0, "stale_commands": 0, "neutral_holds": 0,
                       "implausible_commands": 0, "foreign_commands": 0, "late_commands": 0}
        self.rejection_said = ""
        self.spool_said = False
        self.latencies = array("d")  # 8 B a realtime step
        self.late_at = array("d")  # [s] the ROS clock when each late command came, the first LATE_KEPT
        self.measured: dict[int, int] = {}  # stamp (ns) -> step, the last RECENT_STAMPS measurements
        self.events: list[str] = []
        self.wall = [math.nan, math.nan]
        self.with_rates = False
        """Read the gyro with each measurement (its own random stream: no other number changes)."""

    def measure(self, stamp_ns: int, now: float) -> Sample:
        """Measure step k (one sensor-noise draw, as offline) and remember it for the log."""
        if math.isnan(self.wall[0]):
            self.wall[0] = now
        m = self.vehicle.measure()
        ts = self.vehicle.true_state()
        true_state = ts["steer"].tolist() + ts["dive"].tolist() + ts["fins"].tolist()  # TRUE_STATE_NAMES order
        self.pending = (stamp_ns, m, true_state, (true_state[-2], true_state[-1]))
        if self.counts["late_commands"] < LATE_SAID:  # to name a late command's step in the log
            self.measured[stamp_ns] = self.k
            if len(self.measured) > RECENT_STAMPS:
                del self.measured[next(iter(self.measured))]
        return Sample(stamp_ns, m, true_state, self.vehicle.rates() if self.with_rates else None)

    def _close_step(self, applied: tuple[float, float]) -> None:
        """Log step k with the command integrated over it; finish on divergence or at the end."""
        stamp_ns, m, true_state, fins = self.pending
        self.log.record(self.k, grid_index(stamp_ns, self.dt_ns), m, true_state, applied, fins)
        if self.log.spool_error and not self.spool_said:
            self.spool_said = True
            self.events.append(f"run log: {self.log.spool_error}")
        self.pending = None
        self.k += 1
        if self.k >= self.scn.steps or any(self.vehicle.diverged(ch) for ch in self.scn.channels):
            self.done = True

    def note_latency(self, stamp_ns: int, now_ns: int) -> None:
        """A command's latency from its measurement; over a control period it is a late command
        (a deadline overrun: it integrates a step later than the loop was designed for)."""
        latency = (now_ns - stamp_ns) * 1e-9
        self.latencies.append(latency)
        if latency > self.scn.control_dt:
            self.counts["late_commands"] += 1
            late = self.counts["late_commands"]
            if late <= LATE_KEPT:
                self.late_at.append(now_ns * 1e-9)
            if late <= LATE_SAID:
                more = " (further late commands are only counted)" if late == LATE_SAID else ""
                step = self.measured.get(stamp_ns)
                answer = f"the answer to step {step}'s measurement" if step is not None else "an answer"
                self.events.append(f"late command at step {self.k}: {answer}, {latency * 1e3:.0f} ms after "
                                   f"it, over the {self.scn.control_dt * 1e3:g} ms control period{more}")

    def command_problem(self, fins: tuple[float, float], frame: str, stamp_ns: int,
                        clock_ns: int | None) -> str | None:
        """Why a command from the controller is implausible (counted and logged), or None.
        ``clock_ns``: the plant's clock (realtime; None: lockstep, whose stamps are the grid's)."""
        why = command_problem(self.vehicle.params.fins.max_angle, fins)
        if why is None and frame != FRAME_BODY:
            why = f"frame_id {frame!r}, the contract's is {FRAME_BODY!r}"
        if why is None and clock_ns is not None:
            why = stamp_problem(stamp_ns, clock_ns, self.timeout, None, self.dt_ns)
        if why is not None:
            self.counts["implausible_commands"] += 1
            kind = why.split(" ", 1)[0]
            if kind != self.rejection_said:
                self.rejection_said = kind
                self.events.append(f"rejected a command: {why} (fins: the last valid command, then neutral)")
        return why

    def peer_lost(self, now: float) -> bool:
        """No valid command for ``peer_timeout`` since the run started: the controller is gone."""
        if math.isnan(self.wall[0]):
            return False
        since = self.wall[0] if math.isnan(self.last_command) else self.last_command
        return now - since > self.peer_timeout

    def take_events(self) -> list[str]:
        events, self.events = self.events, []
        return events

    def summary(self, now: float) -> dict:
        """graph.json: timing, latency and fault counts of the run (not part of metrics.json)."""
        wall = now - self.wall[0] if math.isfinite(self.wall[0]) else math.nan
        lat = np.asarray(self.latencies) * 1e3
        out = {"steps": self.k, "wall_s": wall, "steps_per_s": self.k / wall if wall > 0 else math.nan,
               "rejected_commands": self.vehicle.rejected_commands, **self.counts,
               "late_status": self.log.late_status}
        if self.late_at:
            out["late_command_times_s"] = list(self.late_at)
        if lat.size:
            out.update({"latency_ms_p50": float(np.percentile(lat, 50)),
                        "latency_ms_p90": float(np.percentile(lat, 90)),
                        "latency_ms_p99": float(np.percentile(lat, 99)),
                        "latency_ms_max": float(lat.max()), "latency_samples": int(lat.size)})
        return out


class LockstepPlant(PlantLoop):
    """Measure k, wait for the command stamped t_k, integrate, measure k+1."""

    def __init__(self, scn: Scenario, vehicle: Plant, dt_ns: int, command_timeout: float,
                 peer_timeout: float = math.inf, spool: Path | None = None) -> None:
        super().__init__(scn, vehicle, dt_ns, command_timeout, hold_reference=False, peer_timeout=peer_timeout,
                         spool=spool)
        self.deadline = math.inf
        self.sample: Sample | None = None
        self.sent_at = math.inf
        self.counts["resent"] = 0

    def next_sample(self, now: float) -> Sample:
        self.deadline, self.sent_at = now + self.timeout, now
        self.sample = self.measure(self.k * self.dt_ns, now)
        return self.sample

    def resend_due(self, now: float) -> Sample | None:
        """Step k's set again, if it has gone unanswered for RESEND_S."""
        if self.pending is None or now - self.sent_at <= RESEND_S:
            return None
        self.sent_at = now
        self.counts["resent"] += 1
        return self.sample

    def command(self, stamp_ns: int, fins: tuple[float, float], now: float = math.nan) -> bool:
        """A (plausible) command arrived; True when it was step k's and the step is integrated."""
        if self.pending is None or grid_index(stamp_ns, self.dt_ns) != self.k:
            self.counts["stale_commands"] += 1
            return False
        self.last_command = now
        self._integrate(fins)
        return True

    def check_timeout(self, now: float) -> bool:
        """True when step k's command is overdue and the step was integrated with the last valid one."""
        if self.pending is None or now <= self.deadline:
            return False
        self.counts["missed_commands"] += 1
        self.events.append(f"no command for step {self.k} (t = {self.k * self.scn.control_dt:.2f} s) within "
                           f"{self.timeout:g} s: fault, fins neutral {NEUTRAL} for the step")
        self._integrate(NEUTRAL)
        return True

    def _integrate(self, fins: tuple[float, float]) -> None:
        for _ in range(self.scn.substeps):
            self.vehicle.step(fins)
        self._close_step(fins)


class RealtimePlant(PlantLoop):
    """Realtime: the vehicle's time follows the wall clock (the ROS clock the ticks are stamped with).

    Each timer tick integrates the plant steps due by that clock since the last tick, each with
    the command in force: one, unless the process was held up (a loaded machine, a pause), when
    the steps it missed are made up at once, up to ``max_catch_up`` seconds of them. A vehicle
    does not wait for its simulator, and the references, on the wall clock, do not either: a
    plant that stepped once per tick fell behind them (75 % of real time on a starved 2-core
    machine) and the RNF lost the unstable yaw. Measurements are stamped on the run's grid (the
    first tick's time plus whole ticks); of several falling due in one tick only the newest is
    sent (``unsent_measurements``), the others are logged as measured. A stall longer than
    ``max_catch_up`` is not made up: the vehicle's time falls behind by the rest (``behind_s``,
    and ``realtime_factor`` below 1); ``max_catch_up`` 0 is one plant step per tick."""

    def __init__(self, scn: Scenario, vehicle: Plant, dt_ns: int, command_timeout: float,
                 peer_timeout: float = math.inf, spool: Path | None = None,
                 max_catch_up: float = MAX_CATCH_UP_S) -> None:
        super().__init__(scn, vehicle, dt_ns, command_timeout, hold_reference=True, peer_timeout=peer_timeout,
                         spool=spool)
        self.ticks = 0
        self.cmd = NEUTRAL
        self.cmd_time = -math.inf
        self.neutral = False
        self.origin_ns: int | None = None
        """[ns] The clock at tick 0, moved on by a stall that was not made up."""
        self.max_extra = int(math.floor(max_catch_up / scn.plant_dt + 1e-9))
        """Ticks a tick may make up beyond its own."""
        self.behind_ns = 0
        self.counts["catch_ups"] = 0
        self.counts["unsent_measurements"] = 0

    def command(self, fins: tuple[float, float], now: float) -> None:
        """The newest command; only a finite one counts as a sign of life."""
        self.cmd = fins
        if finite(*fins):
            self.cmd_time = self.last_command = now
            if self.neutral:
                self.neutral = False
                self.events.append("commands back: following them again")

    def in_force(self, now: float) -> tuple[float, float]:
        if now - self.cmd_time <= self.timeout:
            return self.cmd
        if not self.neutral:
            self.neutral = True
            self.counts["neutral_holds"] += 1
            self.events.append(f"no valid command for {self.timeout:g} s: fins neutral {NEUTRAL}")
        return NEUTRAL

    def summary(self, now: float) -> dict:
        """graph.json, with ``realtime_factor`` (vehicle time over wall time) and ``behind_s``
        (the vehicle time stalls longer than ``max_catch_up`` cost)."""
        out = super().summary(now)
        out["realtime_factor"] = self.k * self.scn.control_dt / out["wall_s"] if out["wall_s"] > 0 else math.nan
        out["behind_s"] = self.behind_ns * 1e-9
        return out

    def stamp(self, tick: int) -> int:
        """[ns] Tick ``tick``'s time on the run's grid (control steps fall on whole ``dt_ns``)."""
        return self.origin_ns + self._ns(tick)

    def _ns(self, ticks: int) -> int:
        """[ns] ``ticks`` plant ticks."""
        return ticks * self.dt_ns // self.scn.substeps

    def due(self, clock_ns: int) -> int:
        """How many ticks to integrate now, by the clock: those whose time has come (round to the
        nearest tick) since the last, up to ``max_extra`` more than one. None yet (a tick made up
        early on a late timer) is 0; a clock more than a control step behind the ticks (it stepped
        back) re-anchors the grid to it."""
        if self.origin_ns is None:
            self.origin_ns = clock_ns
        latest = ((clock_ns - self.origin_ns) * self.scn.substeps + self.dt_ns // 2) // self.dt_ns
        if latest < self.ticks - self.scn.substeps:
            self.origin_ns = clock_ns - self._ns(self.ticks)
            return 1
        extra = latest - self.ticks
        if extra > self.max_extra:
            lost = extra - self.max_extra
            self.origin_ns += self._ns(lost)
            self.behind_ns += self._ns(lost)
            if lost >= self.scn.substeps and self.counts["catch_ups"] < LATE_SAID:
                self.events.append(f"held up {self._ns(extra) * 1e-9:.2f} s at step {self.k}, longer than "
                                   f"max_catch_up: the vehicle's time fell {self._ns(lost) * 1e-9:.2f} s "
                                   "behind the wall clock")
            extra = self.max_extra
        return extra + 1

    def tick(self, clock_ns: int, now: float) -> Sample | None:
        """One timer tick at clock ``clock_ns`` (monotonic ``now``): integrate the ticks due (see
        the class docstring); the newest measurement that fell due, to send, or None."""
        n = self.due(clock_ns)
        sample, measured = None, 0
        if n <= 0:
            return None
        for j in range(n):
            got = self._one_tick(self.stamp(self.ticks), now - (n - 1 - j) * self.scn.plant_dt)
            if got is not None:
                sample, measured = got, measured + 1
            if self.done:
                break
        if n > 1:
            self._caught_up(n, max(measured - 1, 0))
        return sample

    def _caught_up(self, n: int, unsent: int) -> None:
        self.counts["catch_ups"] += 1
        self.counts["unsent_measurements"] += unsent
        said = self.counts["catch_ups"]
        if said <= LATE_SAID:
            more = " (further catch-ups are only counted)" if said == LATE_SAID else ""
            self.events.append(f"held up {(n - 1) * self.scn.plant_dt * 1e3:.0f} ms before step {self.k}: "
                               f"integrated {n} plant steps at once with the command in force, {unsent} "
                               f"measurement(s) not sent{more}")

    def _one_tick(self, stamp_ns: int, now: float) -> Sample | None:
        """Integrate one plant step with the command in force, then measure if it is time."""
        if self.ticks == 0:
            self.cmd_time = now
        else:
            applied = self.in_force(now)
            self.vehicle.step(applied)
            if self.ticks % self.scn.substeps == 0:
                self._close_step(applied)
        self.ticks += 1
        if self.done or (self.ticks - 1) % self.scn.substeps:
            return None
        return self.measure(stamp_ns, now)
