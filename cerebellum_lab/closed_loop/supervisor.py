"""The supervisor that walks a task's plan during the closed loop: which goal is active, when it is reached
(the *camera* reading within its tolerance: what a real supervisor sees) or abandoned, and when the arm is
repositioned. The plan and the goals' records are :mod:`~.plan`'s.
"""

from __future__ import annotations

import numpy as np

from cerebellum_lab.closed_loop.plan import Goal, ReachRecord, TaskPlan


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
