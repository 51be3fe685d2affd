"""What a run of the closed loop leaves (:class:`LoopResult`): a data module, so that the tasks, the metrics and
the summary read it without importing the loop that makes it.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np

from cerebellum_lab.closed_loop.plan import ReachRecord


@dataclass
class LoopResult:
    """What a run of the closed loop leaves: the sampled trajectories and one record per goal.

    Attributes:
        dt: the control period (s).
        t: sample times (s), one per control period, shape (T,).
        theta: joint angles (rad), shape (T, n_joints).
        x_true: the marker's true position in the task space (m), shape (T, m): the plane's (x, y), m = 2, or
            a spatial arm's world (x, y, z), m = 3.
        x_camera: what the camera reported at each period, delayed by D (m), shape (T, m).
        target: the goal being pursued at each period (m), shape (T, m).
        records: one :class:`ReachRecord` per goal (reached or timed out, when, its path's samples).
        events: ``(t, text)`` for goal changes, repositioning and the like (the MCAP log's annotations).
        wall_s: wall-clock time of the loop (s).
        extra: the loop's own counts (marker lost, iterations, interrupted).
        signals: the controller's declared signals over this run (``Controller.signals``): float [K, columns],
            time first, by name (the cerebellum's ``prediction`` and ``e_pred``).
    """

    dt: float
    t: np.ndarray
    theta: np.ndarray
    x_true: np.ndarray
    x_camera: np.ndarray
    target: np.ndarray
    records: list[ReachRecord]
    events: list[tuple[float, str]]
    wall_s: float
    extra: dict[str, Any] = field(default_factory=dict)
    signals: dict[str, np.ndarray] = field(default_factory=dict)
