"""A task's plan of goals, and the supervisor that walks a plan during the closed loop.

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


class Supervisor:
    """Walks a plan: which target is active, when a goal is reached or abandoned, when to reposition.

    ``update`` is called once per control period with the camera reading; it returns the active target
    or None when the plan is finished.  ``pending_reposition`` tells the loop to move the arm before
    the goal that has just become active.
    """

    def __init__(self, plan: TaskPlan):
        self.plan = plan
        self.index = -1
        self.records: list[ReachRecord] = []
        self.pending_reposition: np.ndarray | None = None
        self.events: list[tuple[float, str]] = []

    @property
    def done(self) -> bool:
        return self.index >= len(self.plan.goals)

    @property
    def goal(self) -> Goal:
        return self.plan.goals[self.index]

    def _begin(self, t: float, k: int, x_true: np.ndarray) -> None:
        self.index += 1
        if self.done:
            self.pending_reposition = None
            self.events.append((t, "task done"))
            return
        g = self.goal
        self.pending_reposition = g.reposition_to
        start = x_true if g.reposition_to is None else g.reposition_to
        self.records.append(ReachRecord(self.index, g.label, np.array(start, float), g.target.copy(), t, k,
                                        g.measured))
        self.events.append((t, f"goal {self.index} start ({g.label})"))

    def start(self, t: float, k: int, x_true: np.ndarray) -> None:
        self._begin(t, k, x_true)

    def update(self, t: float, k: int, x_camera: np.ndarray, x_true: np.ndarray) -> np.ndarray | None:
        """Check the active goal against the camera reading; advance the plan when it is over.

        Returns the active target, or None when the plan is finished.  When the new goal needs a
        repositioning it is returned at once (the loop moves the arm and takes a fresh reading).
        """
        while not self.done:
            g, rec = self.goal, self.records[-1]
            reached = float(np.linalg.norm(x_camera - g.target)) <= g.tolerance
            timed_out = t - rec.t_start >= g.timeout_s - 1e-9
            if not (reached or timed_out):
                return g.target
            rec.t_end, rec.k_end, rec.reached, rec.x_end = t, k, reached, np.array(x_true, float)
            self.events.append((t, f"goal {self.index} {'reached' if reached else 'timed out'}"))
            self._begin(t, k, x_true)
            if not self.done and self.pending_reposition is not None:
                return self.goal.target
        return None
