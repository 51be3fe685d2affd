"""Fixed delay lines in whole control periods (camera and encoder latency).

``push(x)`` stores this period's sample and returns the sample pushed ``delay`` periods ago.  Before the
line has filled it returns the sample it was primed with (the sensor saw the arm at rest before the run).
With ``delay == 0`` it returns ``x`` itself.
"""

from __future__ import annotations

from collections import deque

import numpy as np


class DelayLine:
    """A sensor's latency of ``delay`` whole control periods: ``push`` gives what was pushed ``delay``
    calls ago (the primed value until the line has filled), so a reading is as old as the hardware's."""

    def __init__(self, delay: int, initial: np.ndarray):
        if int(delay) != delay or delay < 0:
            raise ValueError(f"delay must be a non-negative integer number of periods, got {delay!r}")
        self.delay = int(delay)
        self._buf: deque[np.ndarray] = deque(maxlen=self.delay + 1)
        self.prime(initial)

    def prime(self, value: np.ndarray) -> None:
        """Fill the line with ``value`` (used at start and after a repositioning)."""
        v = np.array(value, dtype=float, copy=True)
        self._buf.clear()
        for _ in range(self.delay + 1):
            self._buf.append(v.copy())

    def push(self, x: np.ndarray) -> np.ndarray:
        self._buf.append(np.array(x, dtype=float, copy=True))
        return self._buf[0].copy()
