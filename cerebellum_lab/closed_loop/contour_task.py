"""The contour task (paper Fig. 7): the ∞ contour as ``n_points`` sequential targets.

x = c_x + 0.5·R·sin 2γ, y = c_y + R·cos γ (``cerebellum_lab.task_measures``); the arm starts at γ = 0 and the
targets are γ_k = 2πk/n_points, k = 1..n_points, so the last one is the start: the contour is closed,
"starting from one point and ending back at the same point".  A point not reached within ``timeout_s``
is skipped.  The error is the distance of the true path from the continuous curve
(:func:`cerebellum_lab.task_measures.contour_error`, which the figures use too), its maximum after the paper's
first-order filter of ``filter_time_constant``.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import TYPE_CHECKING, Any

import numpy as np

from cerebellum_lab.closed_loop.plan import Goal, TaskPlan
from cerebellum_lab.closed_loop.task_registry import Task
from cerebellum_lab.config.schema import ContourTaskConfig
from cerebellum_lab.config.validate import check_in_workspace, check_non_negative, check_pair, check_positive
from cerebellum_lab.errors import ConfigError
from cerebellum_lab.robot.planar_arm import PlanarArm
from cerebellum_lab.task_measures import contour_curve, contour_error, contour_points, first_order_filter

if TYPE_CHECKING:
    from cerebellum_lab.closed_loop.results import LoopResult

_MM = 1000.0


def contour_plan(center: Sequence[float], radius: float, n_points: int, tolerance: float,
                 timeout_s: float, mirror: bool = False) -> TaskPlan:
    pts = contour_points(center, radius, n_points, include_start=True, mirror=mirror)
    goals = [Goal(p, tolerance, timeout_s, label=f"point {k}") for k, p in enumerate(pts[1:], start=1)]
    return TaskPlan("contour", pts[0], goals, meta={"contour_points": pts[1:]})


class ContourTask(Task):
    name = "contour"
    family = "contour"
    schema = ContourTaskConfig

    def validate(self, t: Mapping[str, Any]) -> None:
        check_positive(t, "task", "radius")
        check_non_negative(t, "task", "filter_time_constant")
        if not t["n_points"] >= 2:
            raise ConfigError("task.n_points", t["n_points"], "must be an integer >= 2")
        check_pair(t["center"], "task.center")

    def goal_count(self, t: Mapping[str, Any]) -> tuple[str, float]:
        return "task.n_points", float(t["n_points"])

    def plan(self, t: Mapping[str, Any], robot: PlanarArm, seed: int, margin: float) -> TaskPlan:
        c = np.asarray(list(t["center"]), float)
        dense = contour_curve(c, t["radius"], np.linspace(0, 2 * np.pi, 200))
        check_in_workspace(robot, dense, margin, "task.center", list(c), f"the contour (R = {t['radius']:g} m)")
        return contour_plan(c, t["radius"], t["n_points"], t["tolerance"], t["timeout_s"], t["mirror"])

    def curve_error(self, t: Mapping[str, Any], points: np.ndarray) -> np.ndarray:
        """The distance [m] of each point of the path from the task's continuous curve."""
        return contour_error(points, list(t["center"]), float(t["radius"]))

    def curve_record(self, t: Mapping[str, Any]) -> dict[str, Any]:
        """What the summary records of the curve the error was measured to (a figure measures the same)."""
        return {"contour_center": [float(x) for x in t["center"]], "contour_radius": float(t["radius"])}

    def metrics(self, t: Mapping[str, Any], result: LoopResult, plan: TaskPlan) -> dict[str, Any]:
        """The paper's contour error and times; ``contour_center`` and ``contour_radius`` record the curve
        the error was measured to, so that a figure of the run measures the same."""
        tau = float(t["filter_time_constant"])
        err = self.curve_error(t, result.x_true)
        filt = first_order_filter(err, tau, dt=result.dt)
        skipped = [i + 1 for i, r in enumerate(result.records) if not r.reached]
        last = result.records[-1] if result.records else None
        return {
            "max_error_mm": float(np.max(filt)) * _MM if len(filt) else None,
            "max_error_raw_mm": float(np.max(err)) * _MM if len(err) else None,
            "mean_error_mm": float(np.mean(err)) * _MM if len(err) else None,
            "completion_time_s": float(last.t_end) if last is not None and last.t_end is not None else None,
            "skipped_points": len(skipped),
            "skipped_indices": skipped,
            "filter_time_constant_s": tau,
            "contour_points": plan.meta["contour_points"].tolist(),
            "point_times_s": [float(r.t_end - r.t_start) for r in result.records],
            **self.curve_record(t),
        }

    def describe(self, summary: Mapping[str, Any]) -> str:
        return (f"max filtered contour error {summary['max_error_mm']:.2f} mm (raw {summary['max_error_raw_mm']:.2f}"
                f" mm), completed in {summary['completion_time_s']:.1f} s with {summary['skipped_points']} of "
                f"{len(summary['contour_points'])} points skipped")
