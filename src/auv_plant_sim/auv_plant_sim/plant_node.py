"""The ``plant_sim`` node: the simulated vehicle behind the topics a real driver would serve.

A thin shell over the plant model the vehicle names (:mod:`auv_plant_sim.models`; the
``linear`` one by default) and the stepping rules of :mod:`auv_plant_sim.plant_loop`.
Publishes ``state/attitude``, ``state/depth``, ``state/fins`` and ``sim/true_state`` each
control step (and ``/clock`` in lockstep);
subscribes ``cmd/fins``, and for the run log ``reference/<channel>`` (each channel's, in vehicle
mode) and, for the RNF
(the one controller that reports an NN prediction error and fallbacks),
``controller/status``. The run log goes to disk as the run goes (``series.spool``,
:class:`~auv_plant_sim.plant_loop.RowSpool`). At the end (the scenario's, or a divergence) it
says why on ``sim/status``, writes the run (``output_dir``) and exits 0.

Only the controller steers: commands from any publisher but the ``controller_node``'s (by
its GID, :mod:`auv_graph.command_owner`) are rejected, counted and logged, and so is an
implausible command (:meth:`~auv_plant_sim.plant_loop.PlantLoop.command_problem`). Without
a valid command for ``peer_timeout`` the controller is gone: the run is written as aborted
and the node exits 1.
"""

from __future__ import annotations

import json
import signal
import sys
import tempfile
import time
from collections.abc import Callable
from pathlib import Path

from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import PointStamped, Vector3Stamped
from rclpy.clock import Clock, ClockType
from rosgraph_msgs.msg import Clock as ClockMsg
from sensor_msgs.msg import JointState

from auv_graph import cdr
from auv_graph.command_owner import CommandOwner
from auv_graph.contract import (
    ATTITUDE,
    CLOCK,
    COMMAND,
    DEPTH,
    FINS,
    FRAME_BODY,
    FRAME_NED,
    PLANT_STATUS,
    RATES,
    STATUS,
    TRUE_STATE,
    TRUE_STATE_NAMES,
    absolute_reference,
    grid_index,
    reference_depth,
    reference_topic,
    step_ns,
)
from auv_graph.ros_io import (
    LOG_QOS,
    NEWEST_QOS,
    STATE_QOS,
    GraphNode,
    Param,
    ParameterError,
    fq_name,
    reference_qos,
    run_end_array,
    run_node,
    stamped_reader,
    status_reader,
    to_time,
)
from auv_plant_sim.plant_loop import MAX_CATCH_UP_S, SLOW_FACTOR, LockstepPlant, RealtimePlant, Sample, make_vehicle
from auv_plant_sim.sections import SECTIONS

PARAMS = (
    Param("rate_hz", 100.0, "realtime: plant integration rate [Hz] (replaces sample_times.plant; the "
          "control period must be a whole number of plant steps); lockstep uses the scenario's",
          lo=1.0, hi=1000.0),
    Param("command_timeout", 0.5, "wall seconds without a valid command before the fault path: realtime "
          "holds the fins neutral, lockstep integrates the step with the last valid command",
          lo=0.001, hi=60.0),
    Param("max_catch_up", MAX_CATCH_UP_S, "realtime: the longest hold-up [s] the plant makes up at once by "
          "integrating the steps it missed, so the vehicle's time keeps to the wall clock (0: one step per tick)",
          lo=0.0, hi=60.0),
    Param("publish_rates", False, "also publish state/rates: the gyro's (p, q, r) [rad/s] about FRD, with the "
          "scenario's disturbance.noise_gyro and gyro_bias"),
    Param("output_dir", "", "directory for series.npz/.csv, metrics.json, graph.json and scenario.yaml at "
          "the end of the run ('' writes nothing)"),
    Param("controller_node", "controller", "the node whose cmd/fins steer (a relative name is in this "
          "node's namespace); every other publisher's commands are rejected"),
)
EXIT_PEER_LOST = 1
DRAIN_S = 0.3
"""Wall seconds to keep taking late status messages after the last step, before writing."""


class PlantNode(GraphNode):
    time_sources = {"realtime": "the plant integrates on a wall-clock timer",
                    "lockstep": "the plant is the clock (it publishes /clock)"}

    def __init__(self) -> None:
        super().__init__("plant_sim", PARAMS, SECTIONS)
        scn = self.scenario()
        if not self.lockstep:
            scn = self.scenario(plant_rate=self.p["rate_hz"], blame="rate_hz")
        self.scn, self.dt_ns = scn, step_ns(scn.control_dt)
        self.vehicle = make_vehicle(scn)
        catch_up = {} if self.lockstep else {"max_catch_up": self.p["max_catch_up"]}
        plant = LockstepPlant if self.lockstep else RealtimePlant
        self.spool_dir = Path(self.p["output_dir"]) if self.p["output_dir"] else Path(tempfile.mkdtemp(prefix="plant-"))
        try:
            self.loop = plant(scn, self.vehicle, self.dt_ns, self.p["command_timeout"], self.p["peer_timeout"],
                              spool=self.spool_dir / "series.spool", **catch_up)
        except OSError as exc:
            raise ParameterError(f"parameter 'output_dir' ({self.p['output_dir']!r}): cannot write the run log "
                                 f"there: {exc.strerror or exc}") from None
        self.steady = Clock(clock_type=ClockType.STEADY_TIME)
        self.loop.with_rates = self.p["publish_rates"] or "rates" in scn.measurement_parts()
        self.owner = CommandOwner(self._controller_name())
        self._state_publishers()
        self.await_subscriber_nodes(self.run_publishers())
        self.cmd_sub = self.owned_subscription(Vector3Stamped, COMMAND, self.on_command,
                                               STATE_QOS if self.lockstep else NEWEST_QOS)
        self.aborted = ""
        self.summary: dict | None = None
        self.run_written = False
        read_point = stamped_reader(PointStamped)
        self.ref_subs = [self.create_subscription(PointStamped, reference_topic(ch),
                                                  self._on_reference(ch, read_point),
                                                  reference_qos(reference_depth(scn.preview_steps)), raw=True)
                         for ch in scn.channels]
        self.status_sub = None
        if scn.logs_controller_status() or any(absolute_reference(scn.sub(ch).reference) for ch in scn.channels):
            self.status_sub = self.read_subscription(DiagnosticArray, STATUS, status_reader(self.loop.log.status_keys),
                                                     self.on_status, LOG_QOS)
        self.start_deadline = time.monotonic() + self.p["start_timeout"]
        self.timer = self.create_timer(0.05, self.wait_for_graph, clock=self.steady)
        self.get_logger().info(f"{self.p['mode']} run of '{scn.name}' ({scn.channel}, {scn.steps} steps of "
                               f"{scn.control_dt:g} s, plant dt {scn.plant_dt:g} s, seed {scn.seed}); "
                               "waiting for the controller")

    def _controller_name(self) -> str:
        name = self.p["controller_node"]
        return name if name.startswith("/") else fq_name(self.get_namespace(), name)

    def _state_publishers(self) -> None:
        self.pub_attitude = self.step_publisher(Vector3Stamped, ATTITUDE)
        self.pub_depth = self.step_publisher(PointStamped, DEPTH)
        self.pub_fins = self.step_publisher(Vector3Stamped, FINS)
        self.pub_true = self.step_publisher(JointState, TRUE_STATE)
        self.pub_rates = self.step_publisher(Vector3Stamped, RATES) if self.loop.with_rates else None
        # Reliable (PUBLISH_QOS), unlike the time sources' best-effort CLOCK_QOS readers: a recorder gets every tick.
        self.pub_clock = self.step_publisher(ClockMsg, CLOCK) if self.lockstep else None
        self.pub_end = self.create_publisher(DiagnosticArray, PLANT_STATUS, STATE_QOS)
        by_part = {"attitude": (self.pub_attitude, self._attitude), "depth": (self.pub_depth, self._depth),
                   "fins": (self.pub_fins, self._fins)}
        if self.pub_rates is not None:
            by_part["rates"] = (self.pub_rates, self._rates)
        self.state_out = [by_part[p] for p in self.scn.publish_order(tuple(by_part))]
        self.controller_reads = [by_part[p][0] for p in self.scn.measurement_parts() if p in by_part]

    def run_publishers(self) -> list:
        pubs = [self.pub_attitude, self.pub_depth, self.pub_fins, self.pub_true, self.pub_end]
        pubs += [self.pub_rates] if self.pub_rates is not None else []
        return pubs + ([self.pub_clock] if self.pub_clock is not None else [])

    def wait_for_graph(self) -> None:
        """Start once the controller listens and answers (and reports status for the log; lockstep: and
        the reference is there)."""
        listening = all(self.listened(p) for p in self.controller_reads)
        self.owner.update(self.publishers_of(COMMAND))
        self.log_events()
        ready = listening and self.owner.present
        if self.status_sub is not None:
            ready = ready and self.status_sub.get_publisher_count() > 0
        if self.lockstep:
            ready = ready and self.loop.log.has_reference
        if ready:
            self.timer.cancel()
            self.start()
        elif time.monotonic() > self.start_deadline:
            self.get_logger().error(f"no controller (or reference) after {self.p['start_timeout']:g} s: "
                                    f"state topics listened to: {listening}, {self.owner.expected} "
                                    f"publishes {COMMAND}: {self.owner.present}")
            self.timer.cancel()
            self.finish(1)

    def start(self) -> None:
        self.get_logger().info("graph ready: running")
        if self.lockstep:
            period = min(self.p["command_timeout"] / 4, 0.05)
            self.timer = self.create_timer(period, self.check_timeout, clock=self.steady)
            self.publish(self.loop.next_sample(time.monotonic()))
        else:
            self.timer = self.create_timer(1.0 / self.p["rate_hz"], self.tick, clock=self.steady)

    @staticmethod
    def _attitude(s: Sample) -> bytes:
        return cdr.stamped(s.stamp_ns, FRAME_NED, *s.part("attitude"))

    @staticmethod
    def _depth(s: Sample) -> bytes:
        return cdr.stamped(s.stamp_ns, FRAME_NED, *s.part("depth"))

    @staticmethod
    def _fins(s: Sample) -> bytes:
        return cdr.stamped(s.stamp_ns, FRAME_BODY, *s.part("fins"))

    @staticmethod
    def _rates(s: Sample) -> bytes:
        return cdr.stamped(s.stamp_ns, FRAME_BODY, *s.part("rates"))

    def publish(self, s: Sample) -> None:
        """The step's measurements first, the parts the controller reads before the rest (it
        answers once it has those), then the truth and /clock. As serialized bytes
        (:mod:`auv_graph.cdr`), but the truth (when anyone subscribes to it)."""
        for pub, message in self.state_out:
            pub.publish(message(s))
        if self.pub_true.get_subscription_count():
            truth = JointState(name=list(TRUE_STATE_NAMES), position=s.true_state)
            truth.header.stamp = to_time(s.stamp_ns)
            self.pub_true.publish(truth)
        if self.pub_clock is not None:
            self.pub_clock.publish(cdr.clock(s.stamp_ns))

    def on_command(self, msg: cdr.Stamped, gid: bytes) -> None:
        """A cmd/fins sample: the controller's (by GID) and plausible, or rejected and counted."""
        if self.loop.done:
            return
        if not self.owner.knows(gid):
            self.owner.update(self.publishers_of(COMMAND))
        accepted = self.owner.accepts(gid)
        self.log_events()
        if not accepted:
            return
        fins, stamp = msg.values[:2], msg.stamp_ns
        clock_ns = None if self.lockstep else self.get_clock().now().nanoseconds
        if self.loop.command_problem(fins, msg.frame_id, stamp, clock_ns) is not None:
            self.log_events()
            return
        if not self.lockstep:
            self.loop.note_latency(stamp, clock_ns)
            self.loop.command(fins, time.monotonic())
        elif self.loop.command(stamp, fins, time.monotonic()):
            self.after_step()

    def peer_lost(self, now: float) -> bool:
        """The controller gone for ``peer_timeout``: say so and end the run as aborted."""
        if not self.loop.peer_lost(now):
            return False
        self.aborted = (f"no valid command from {self.owner.expected} for {self.p['peer_timeout']:g} s: "
                        "the controller is gone")
        self.get_logger().error(f"{self.aborted}; fins neutral, run aborted at step {self.loop.k}")
        self.end()
        return True

    def check_timeout(self) -> None:
        now = time.monotonic()
        if self.peer_lost(now):
            return
        if self.loop.check_timeout(now):
            self.after_step()
        elif (again := self.loop.resend_due(now)) is not None:
            self.publish(again)

    def after_step(self) -> None:
        self.log_events()
        if self.loop.done:
            self.end()
        else:
            self.publish(self.loop.next_sample(time.monotonic()))

    def tick(self) -> None:
        if self.peer_lost(time.monotonic()):
            return
        sample = self.loop.tick(self.get_clock().now().nanoseconds, time.monotonic())
        self.log_events()
        if sample is not None:
            self.publish(sample)
        if self.loop.done:
            self.end()

    def log_events(self) -> None:
        for event in self.owner.take_events() + self.loop.take_events():
            self.get_logger().warning(event)

    def _on_reference(self, channel: str, read: Callable[[bytes], cdr.Stamped]) -> Callable[[bytes], None]:
        def callback(data: bytes) -> None:
            msg = read(data)
            self.loop.log.add_reference(channel, grid_index(msg.stamp_ns, self.dt_ns), msg.values[0])
        return callback

    def on_status(self, msg: tuple[int, dict[str, float | str]]) -> None:
        stamp, status = msg
        self.loop.log.add_status(grid_index(stamp, self.dt_ns), status)

    def end(self) -> None:
        """Stop stepping, say why on sim/status; write the run once late status messages are in."""
        self.timer.cancel()
        self.pub_end.publish(run_end_array(self.get_clock().now().nanoseconds, self.get_fully_qualified_name(),
                                           *self.outcome()))
        self.loop.counts["foreign_commands"] = self.owner.foreign_commands
        self.summary = self.loop.summary(time.monotonic())
        self.timer = self.create_timer(DRAIN_S, self.write, clock=self.steady)

    def outcome(self) -> tuple[str, int, int, str]:
        """(outcome, last step, steps, why) of the run: aborted, diverged or complete."""
        steps = self.scn.steps
        if self.aborted:
            return "aborted", self.loop.k, steps, self.aborted
        gone = [ch for ch in self.scn.channels if self.vehicle.diverged(ch)]
        if gone:
            return "diverged", self.loop.k, steps, f"the {' and '.join(gone)} plane left the model's range"
        return "complete", self.loop.k, steps, ""

    def write(self) -> None:
        self.timer.cancel()
        written = self.write_run()
        self.await_acks(self.run_publishers())
        self.finish(EXIT_PEER_LOST if self.aborted or not written else 0)

    def interrupted(self, signum: int) -> None:
        """Stopped by a signal before the run was written (Ctrl-C, a launcher's teardown): the
        steps flown so far are written, marked aborted, so a run the graph lost is never taken
        for a whole one and nothing flown is lost. Files only: the context may be gone."""
        if self.run_written:
            return
        if self.loop.k == 0:
            self.get_logger().info(f"interrupted by {signal.Signals(signum).name} before the first step: "
                                   "nothing flown, nothing written")
            return
        self.aborted = self.aborted or (f"interrupted by {signal.Signals(signum).name} at step "
                                        f"{self.loop.k} of {self.scn.steps}")
        self.get_logger().warning(f"{self.aborted}: writing the steps flown so far")
        if self.summary is None:
            self.summary = self.loop.summary(time.monotonic())
        self.write_run()

    def write_run(self) -> bool:
        """The run's files (with ``output_dir``) and its last log lines; False if they could not
        be written."""
        self.run_written = True
        result = self.loop.log.result(self.vehicle)
        if not self.p["output_dir"]:
            self.spool_dir.rmdir()
        m, s = result.metrics, {**self.summary, "late_status": self.loop.log.late_status}
        faults = ", ".join(f"{k}={s[k]}" for k in ("missed_commands", "neutral_holds", "rejected_commands",
                                                    "implausible_commands", "foreign_commands"))
        blocks = m.get("channels", {self.scn.channel: m})
        rmse = ", ".join(f"{ch} rmse={b['rmse']}" for ch, b in blocks.items())
        self.get_logger().info(f"finished {s['steps']} steps in {s['wall_s']:.2f} s: {rmse} "
                               f"stable={m['stable']}, {faults}")
        if s.get("realtime_factor", 1.0) < SLOW_FACTOR:
            self.get_logger().warning(
                f"the vehicle's time ran at {100 * s['realtime_factor']:.0f} % of real time "
                f"({s['steps'] * self.scn.control_dt:.1f} s in {s['wall_s']:.1f} s; {s['behind_s']:.1f} s lost to "
                "hold-ups longer than max_catch_up): the references, on the wall clock, ran ahead of the vehicle")
        written = True
        if self.p["output_dir"]:
            out = Path(self.p["output_dir"])
            graph = {"mode": self.p["mode"], "command_timeout": self.p["command_timeout"], **s,
                     **({"aborted": self.aborted} if self.aborted else {})}
            try:
                result.save(out)
                (out / "graph.json").write_text(json.dumps(graph, indent=2, default=float))
                self.get_logger().info(f"run written to {out}")
            except OSError as exc:
                written = False
                self.get_logger().error(f"cannot write the run to {out} ({exc.strerror or exc}): its result is "
                                        "only in the lines above; exiting 1")
        return written


def main(args: list[str] | None = None) -> int:
    return run_node(PlantNode, "plant_sim", args)


if __name__ == "__main__":
    sys.exit(main())
