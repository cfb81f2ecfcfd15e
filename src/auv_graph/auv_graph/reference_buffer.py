"""Reference samples by grid index, as the controller and the plant's run log keep them."""

from __future__ import annotations

import math


class ReferenceBuffer:
    """Reference samples by grid index; non-finite ones rejected."""

    def __init__(self, keep: int = 2000) -> None:
        self.values: dict[int, float] = {}
        self.latest: int | None = None
        self.keep = keep

    def add(self, k: int, value: float) -> bool:
        if not math.isfinite(value):
            return False
        self.values[k] = float(value)
        self.latest = k if self.latest is None else max(self.latest, k)
        if len(self.values) > 2 * self.keep:
            self._prune(self.latest - self.keep)
        return True

    def _prune(self, below: int) -> None:
        self.values = {k: v for k, v in self.values.items() if k >= below}

    def discard(self, keys: list[int]) -> None:
        """Forget these samples (rejected after they came); the latest is the newest one left."""
        for k in keys:
            self.values.pop(k, None)
        self.latest = max(self.values, default=None)

    def drop_before(self, k: int) -> None:
        """Forget the samples before ``k`` but the newest of them (a held window may still take it)."""
        older = [j for j in self.values if j < k]
        if older:
            self._prune(max(older))

    def window(self, k: int, n: int) -> list[float] | None:
        """r(k) … r(k+n), or None while any is missing."""
        values = self.values
        try:
            return [values[j] for j in range(k, k + n + 1)]
        except KeyError:
            return None

    def window_hold(self, k: int, n: int) -> list[float] | None:
        """r(k) … r(k+n), each missing sample taking the latest earlier one (None: no data)."""
        if self.latest is None:
            return None
        first = min(self.values)
        out, last = [], self.values[first]
        for j in range(k, k + n + 1):
            if j in self.values:
                last = self.values[j]
            elif j > self.latest:
                last = self.values[self.latest]
            elif j > first:
                last = self._before(j)
            out.append(last)
        return out

    def _before(self, j: int) -> float:
        while j not in self.values:
            j -= 1
        return self.values[j]
