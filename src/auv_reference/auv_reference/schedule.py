"""The reference node's core: the scenario's signal, sampled on the control grid, and
which samples to publish by when.

The offline loop samples the signal here too (:func:`reference_window`), so the node and
the offline run hand the controller the same floats.
"""

from __future__ import annotations

import numpy as np

from auv_graph.scenario import Scenario, ScenarioError
from auv_reference.signals import Signal, make_signal
from auv_reference.spec import with_channel


def make_reference(scn: Scenario) -> Signal:
    """The scenario's reference signal."""
    try:
        return make_signal(with_channel(scn.reference, scn.channel), scn.duration, scn.seed)
    except ValueError as exc:
        raise ScenarioError(f"reference: {exc}") from None


def reference_window(signal: Signal, k: int, n: int, dt: float) -> np.ndarray:
    """r(t_k), r(t_{k+1}), … r(t_{k+n}): the one way both the loop and the node sample it."""
    return np.asarray(signal.value(np.arange(k, k + n + 1) * dt), dtype=float)


class ReferenceSchedule:
    """Which reference samples to publish by when, in batches.

    ``values[i]`` is r(t_i) of the scenario, i = 0 … steps + preview. ``epoch`` is the
    grid index the scenario's t = 0 falls on (0 in lockstep, the start in realtime).
    Once fewer than ``keep`` samples past the present are out, the samples up to
    ``ahead`` steps past it go out together: a batch wakes the subscribers once, not
    once per sample.
    """

    def __init__(self, values: np.ndarray, ahead: int, keep: int, epoch: int = 0) -> None:
        self.values = np.asarray(values, dtype=float)
        self.ahead, self.keep, self.epoch = int(ahead), int(keep), int(epoch)
        self.next = 0
        self.held: int | None = None

    def hold(self, now_index: int) -> list[tuple[int, float]]:
        """Before the loop runs (realtime): r(0) for each step up to ``ahead`` past now not yet out."""
        first = now_index if self.held is None else self.held + 1
        last = now_index + self.ahead
        self.held = last if self.held is None else max(self.held, last)
        return [(j, float(self.values[0])) for j in range(first, last + 1)]

    def start(self) -> int:
        """The loop runs: the signal's t = 0 is the first step not yet held (returned)."""
        self.epoch = 0 if self.held is None else self.held + 1
        return self.epoch

    def due(self, now_index: int) -> list[tuple[int, float]]:
        """(grid index, value) of the samples to publish at ``now_index`` (often none)."""
        now = now_index - self.epoch
        if self.next > now + self.keep:
            return []
        last = min(now + self.ahead, self.values.size - 1)
        out = [(self.epoch + i, float(self.values[i])) for i in range(self.next, last + 1)]
        self.next = max(self.next, last + 1)
        return out

    @property
    def finished(self) -> bool:
        return self.next >= self.values.size


