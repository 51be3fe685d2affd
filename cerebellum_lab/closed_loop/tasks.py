"""The three tasks as plans of goals, and the supervisor that walks a plan during the closed loop.

A task is a list of ``Goal``s.  A goal is reached when the *camera* reading (delayed, what a real
supervisor sees) comes within ``tolerance`` of the target, or abandoned after ``timeout_s``.  Metrics are
computed afterwards from the true path (``metrics.py``).

* random  — ``n_targets`` random targets, each reached from the previous one (the first from ``start``).
  Targets are FK images of joint angles drawn uniformly inside the joint range shrunk by the workspace
  margin, so every target is reachable with margin; a target is redrawn until its distance from the
  previous one is in [min_distance, max_distance] and the whole straight segment stays inside the margin
  workspace (the joint-limited workspace is not convex).
* radial  — 8 targets ``radius`` from ``center``, 45° apart (0° = +x), each reached from the centre,
  repeated ``repetitions`` times.  Before each reach the arm is brought back to the centre: either
  repositioned (a position move outside the experiment, like a UR ``movej``; each reach is then
  independent, as the paper states) or servoed back by the controller (an unmeasured reach).
* contour — the ∞ contour x = c_x + 0.5·R·sin 2γ, y = c_y + R·cos γ; the arm starts at γ = 0 and the
  targets are γ_k = 2πk/n_points, k = 1..n_points, so the last one is the start: the contour is
  closed, "starting from one point and ending back at the same point".
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np

from cerebellum_lab.errors import ConfigError
from cerebellum_lab.robot.planar_arm import PlanarArm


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
    name: str
    start: np.ndarray
    goals: list[Goal]
    contour_points: np.ndarray | None = None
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


def radial_targets(center: Sequence[float], radius: float, n_targets: int, rotation_deg: float = 0.0) -> np.ndarray:
    """The star's targets, target 0 at ``rotation_deg`` from +x, counter-clockwise."""
    angles = 2.0 * np.pi * np.arange(n_targets) / n_targets + np.radians(rotation_deg)
    return np.asarray(center, float) + radius * np.stack([np.cos(angles), np.sin(angles)], axis=1)


def contour_points(center: Sequence[float], radius: float, n_points: int, include_start: bool = False,
                   mirror: bool = False) -> np.ndarray:
    """Points of the ∞ contour at γ_k = 2πk/n (k = 1..n, or 0..n with the start)."""
    k = np.arange(0 if include_start else 1, n_points + 1)
    return contour_curve(center, radius, 2.0 * np.pi * k / n_points, mirror)


def contour_curve(center: Sequence[float], radius: float, gamma: np.ndarray, mirror: bool = False) -> np.ndarray:
    """x = cx ± 0.5 R sin 2γ, y = cy + R cos γ. The mirror image (x ↦ 2cx − x, the minus sign) is the same
    curve traversed the other way round: every segment is followed in the opposite direction, so a
    controller trained on one is tested on motions it never made, over the same path."""
    c = np.asarray(center, float)
    sign = -1.0 if mirror else 1.0
    return np.stack([c[0] + sign * 0.5 * radius * np.sin(2.0 * gamma), c[1] + radius * np.cos(gamma)], axis=1)


def radial_plan(center: Sequence[float], radius: float, n_targets: int, repetitions: int, order: str,
                return_mode: str, tolerance: float, timeout_s: float, rotation_deg: float = 0.0) -> TaskPlan:
    c = np.asarray(center, float)
    targets = radial_targets(c, radius, n_targets, rotation_deg)
    if order == "by_target":
        seq = [(i, r) for i in range(n_targets) for r in range(repetitions)]
    elif order == "by_round":
        seq = [(i, r) for r in range(repetitions) for i in range(n_targets)]
    else:
        raise ValueError(f"unknown radial order {order!r}")
    goals: list[Goal] = []
    for n, (i, r) in enumerate(seq):
        label = f"target {i} rep {r}"
        if return_mode == "reposition":
            goals.append(Goal(targets[i], tolerance, timeout_s, reposition_to=c, label=label))
        elif return_mode == "servo":
            if n > 0:
                goals.append(Goal(c, tolerance, timeout_s, measured=False, label="return to centre"))
            goals.append(Goal(targets[i], tolerance, timeout_s, label=label))
        else:
            raise ValueError(f"unknown radial return_mode {return_mode!r}")
    return TaskPlan("radial", c, goals, meta={"targets": targets, "sequence": seq})


def contour_plan(center: Sequence[float], radius: float, n_points: int, tolerance: float,
                 timeout_s: float, mirror: bool = False) -> TaskPlan:
    pts = contour_points(center, radius, n_points, include_start=True, mirror=mirror)
    goals = [Goal(p, tolerance, timeout_s, label=f"point {k}") for k, p in enumerate(pts[1:], start=1)]
    return TaskPlan("contour", pts[0], goals, contour_points=pts[1:])


def random_plan(robot: PlanarArm, rng: np.random.Generator, start: Sequence[float], n_targets: int,
                min_distance: float, max_distance: float, margin: float, tolerance: float, timeout_s: float,
                max_tries: int = 10000, region_center: Sequence[float] | None = None,
                region_radius: float | None = None) -> TaskPlan:
    """Random reachable targets, each ``min_distance``…``max_distance`` from the previous one, with the
    straight path inside the workspace; with a region, also within ``region_radius`` of its centre."""
    lo, hi = robot.lower + margin, robot.upper - margin
    centre = None if region_center is None or region_radius is None else np.asarray(region_center, float)
    prev = np.asarray(start, float)
    goals: list[Goal] = []
    for i in range(n_targets):
        for _ in range(max_tries):
            x = robot.fk(rng.uniform(lo, hi))
            d = float(np.linalg.norm(x - prev))
            if centre is not None and float(np.linalg.norm(x - centre)) > region_radius:
                continue
            if min_distance <= d <= max_distance and robot.segment_in_workspace(prev, x, margin):
                break
        else:
            raise ConfigError("task.min_distance", min_distance,
                              f"no reachable random target {i} within [{min_distance:g}, {max_distance:g}] m of "
                              f"[{prev[0]:.3f}, {prev[1]:.3f}] in {max_tries} draws (the workspace and task.region "
                              "are smaller); lower task.min_distance or task.max_distance")
        goals.append(Goal(x, tolerance, timeout_s, label=f"target {i}"))
        prev = x
    return TaskPlan("random", np.asarray(start, float), goals)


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
