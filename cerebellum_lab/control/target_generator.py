"""The paper's target generator TG: a constant-speed reference velocity pointing at the target.

    xdot_ref = speed * (x_d - x) / ||x_d - x||

``x`` is the position the controller believes the marker is at: the delayed camera reading for a plain
controller, a predicted position for a Smith predictor.  At the target (distance below ``eps``) the
reference is zero instead of undefined.
"""

from __future__ import annotations

import numpy as np


class TargetGenerator:
    def __init__(self, speed: float, eps: float = 1e-9):
        if speed <= 0:
            raise ValueError("target generator speed must be > 0")
        self.speed = float(speed)
        self.eps = float(eps)

    def reference(self, x_d: np.ndarray, x: np.ndarray) -> np.ndarray:
        e = np.asarray(x_d, dtype=float) - np.asarray(x, dtype=float)
        n = float(np.hypot(e[0], e[1])) if e.shape[0] == 2 else float(np.linalg.norm(e))  # hypot: the plane's bits
        if n < self.eps:
            return np.zeros_like(e)
        return self.speed * e / n
