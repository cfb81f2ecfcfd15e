"""When a run of the graph has ended, and how: the one rule of ``auv launch`` and ``sim.launch.py``.

Pure (no ``launch``, no processes): the caller records what it saw, in the order it saw it,
and asks :func:`run_end`. The rule:

- the run's last node (the plant; the controller without a simulator) exiting 0 is the end
  of a complete run: exit 0 (the plant has written its results by then);
- any node exiting non-zero (or killed by a signal: a negative code) before that is a failure;
- another node exiting 0 is its own end of the run (a lockstep controller that answered the
  last step, a reference whose ``/clock`` reached it: both come a moment before the plant's
  exit). The last node then has ``grace`` seconds to finish; if it has not, the node ended
  before the run was complete (a reference stopped with SIGINT mid-run exits 0 too): a failure;
- a stop request (a signal to the launcher) before the end is a failure with its own code.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

EXIT_FAILED = 1
END_GRACE_S = 30.0
"""Wall seconds the last node has to finish once another node has ended by itself (exit 0).
At a run's end that takes the plant about a second (its last step, DRAIN_S, writing the run);
it is also longer than the plant's default ``peer_timeout`` (5 s), so a controller that left
early is first reported by the plant itself (exit 1, the run written as aborted)."""


@dataclass(frozen=True)
class NodeExit:
    """A node's process ended: its exit code (negative: killed by that signal) at ``at`` s."""

    name: str
    code: int
    at: float


@dataclass(frozen=True)
class Stop:
    """The launcher was asked to stop (``why``, e.g. ``SIGINT``) at ``at`` s; ``code`` its exit code."""

    why: str
    code: int
    at: float


Event = NodeExit | Stop


@dataclass(frozen=True)
class RunEnd:
    """The verdict: ``kind`` complete (``exit_code`` 0), failed or stopped; ``message`` one line."""

    kind: str
    exit_code: int
    message: str


def run_end(events: Sequence[Event], last: str, now: float, grace: float = END_GRACE_S) -> RunEnd | None:
    """The end of the run after ``events`` (in the order seen) at time ``now``, or None: still running."""
    ended: NodeExit | None = None
    for event in events:
        if ended is not None and event.at > ended.at + grace:
            break
        if isinstance(event, Stop):
            return RunEnd("stopped", event.code, f"{event.why}: stopping the graph (exit {event.code})")
        if event.code != 0:
            after = f" ('{ended.name}' had ended with exit 0)" if ended is not None else ""
            return _failed(f"node '{event.name}' died (exit code {event.code}){after}")
        if event.name == last:
            return RunEnd("complete", 0, f"{last} finished the scenario")
        ended = ended or event
    if ended is not None and now > ended.at + grace:
        return _failed(f"node '{ended.name}' ended (exit 0) and {last} had not finished the run {grace:g} s later")
    return None


def _failed(why: str) -> RunEnd:
    return RunEnd("failed", EXIT_FAILED, f"{why}: tearing the graph down")


def waiting(event: NodeExit, last: str, grace: float = END_GRACE_S) -> str:
    """The line for a node that ended by itself (exit 0) while the run goes on."""
    return f"{event.name} finished its part of the run (exit 0); waiting for {last} (at most {grace:g} s)"


class RunLog:
    """The events of one run as they come, and its verdict once :func:`run_end` gives one."""

    def __init__(self, last: str, grace: float = END_GRACE_S) -> None:
        self.last, self.grace = last, grace
        self.events: list[Event] = []
        self.verdict: RunEnd | None = None

    def exited(self, name: str) -> bool:
        return any(isinstance(e, NodeExit) and e.name == name for e in self.events)

    def add(self, event: Event) -> RunEnd | None:
        """Record ``event``; the verdict if this event decides the run (once), else None."""
        if self.verdict is None:
            self.events.append(event)
        return self.check(event.at)

    def check(self, now: float) -> RunEnd | None:
        """The verdict if the run is decided at ``now`` and was not before, else None."""
        if self.verdict is not None:
            return None
        self.verdict = run_end(self.events, self.last, now, self.grace)
        return self.verdict
