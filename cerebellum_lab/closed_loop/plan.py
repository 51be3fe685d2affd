"""A task's plan of goals (walked during the closed loop by :mod:`~.supervisor`), and the record of each goal.

A plan is a start and a list of ``Goal``s.  A goal is reached when the *camera* reading (delayed, what a
real supervisor sees) comes within ``tolerance`` of the target, or abandoned after ``timeout_s``.  Metrics
are computed afterwards from the true path (``metrics.py``).  Which goals a task has is the task's own
business: each task is one class in the registry (``task_registry``), the shipped ones in
``random_task``, ``radial_task`` and ``contour_task``.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np


@dataclass(frozen=True)
class Goal:
    target: np.ndarray
    tolerance: float
    timeout_s: float
    reposition_to: np.ndarray | None = None  # teleport the arm here (at rest) before this goal
    measured: bool = True  # False for servoed returns to the radial centre
    label: str = ""


@dataclass
class TaskPlan:
    """The goals of one run; ``meta`` holds what the task's metrics need besides the path (the radial
    sequence of targets and repetitions, the contour's points)."""

    name: str
    start: np.ndarray
    goals: list[Goal]
    meta: dict = field(default_factory=dict)

    def nominal_duration(self, speed: float, first: int = 0) -> float:
        """Straight-line time at ``speed`` of the plan's goals from ``first`` on (for the progress bar)."""
        pos, total = (self.start if first == 0 else self.goals[first - 1].target), 0.0
        for g in self.goals[first:]:
            if g.reposition_to is not None:
                pos = g.reposition_to
            total += float(np.linalg.norm(g.target - pos)) / speed
            pos = g.target
        return total


@dataclass
class ReachRecord:
    """One goal as it happened (times are simulated seconds, positions the true ones)."""

    index: int
    label: str
    start: np.ndarray
    target: np.ndarray
    t_start: float
    k_start: int
    measured: bool
    t_end: float | None = None
    k_end: int | None = None
    reached: bool = False
    x_end: np.ndarray | None = None  # true position when the goal ended (before any repositioning)
