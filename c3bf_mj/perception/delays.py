"""A delay of whole control ticks, exact to the tick."""

from __future__ import annotations

from collections import deque

import numpy as np


class DelayLine:
    """``push(v)`` returns the value pushed ``ticks`` calls earlier; before that, ``initial``.

    ``ticks = 0`` is the identity (the same array back, no copy).
    """

    def __init__(self, ticks: int, initial: np.ndarray):
        if ticks < 0:
            raise ValueError(f"a delay needs ticks >= 0, got {ticks}")
        self.ticks = int(ticks)
        self._queue: deque = deque([np.array(initial, dtype=float)] * self.ticks)

    def push(self, value: np.ndarray) -> np.ndarray:
        if self.ticks == 0:
            return value
        self._queue.append(np.array(value, dtype=float))
        return self._queue.popleft()
