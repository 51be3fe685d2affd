"""The ∞ contour off the plane (``task=contour3d``, issue 27): the paper's ∞ (``task=contour``) on a plane of the
world tilted by ``tilt_deg`` about the x axis toward the camera's depth (:func:`~cerebellum_lab.task_measures.
contour_curve_3d`), for the spatial arm. The same points, skipping, filter and metrics as in the plane; the error is
the distance of the true 3-D path from the continuous tilted curve.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np

from cerebellum_lab.closed_loop.contour_task import ContourTask
from cerebellum_lab.closed_loop.plan import Goal, TaskPlan
from cerebellum_lab.config.schema import Contour3dTaskConfig
from cerebellum_lab.config.validate import check_in_workspace, check_non_negative, check_positive, check_vector
from cerebellum_lab.errors import ConfigError
from cerebellum_lab.robot.planar_arm import PlanarArm
from cerebellum_lab.task_measures import contour_error_3d, contour_points_3d, dense_curve_3d


class Contour3dTask(ContourTask):
    name = "contour3d"
    schema = Contour3dTaskConfig
    task_dim = 3

    def validate(self, t: Mapping[str, Any]) -> None:
        check_positive(t, "task", "radius")
        check_non_negative(t, "task", "filter_time_constant")
        if not t["n_points"] >= 2:
            raise ConfigError("task.n_points", t["n_points"], "must be an integer >= 2")
        check_vector(t["center"], "task.center", 3)
        tilt = t["tilt_deg"]
        if isinstance(tilt, bool) or not isinstance(tilt, (int, float)) or not -90.0 <= float(tilt) <= 90.0:
            raise ConfigError("task.tilt_deg", tilt, "must be an angle in [-90, 90] degrees (0: the vertical x–z "
                                                     "plane, 90: the horizontal one)")

    def plan(self, t: Mapping[str, Any], robot: PlanarArm, seed: int, margin: float) -> TaskPlan:
        c = np.asarray(list(t["center"]), float)
        tilt = float(t["tilt_deg"])
        check_in_workspace(robot, dense_curve_3d(c, t["radius"], tilt, 200), margin, "task.center", list(c),
                           f"the tilted contour (R = {t['radius']:g} m, tilt {tilt:g}°)")
        points = contour_points_3d(c, t["radius"], t["n_points"], tilt, include_start=True, mirror=t["mirror"])
        goals = [Goal(p, t["tolerance"], t["timeout_s"], label=f"point {k}") for k, p in enumerate(points[1:], start=1)]
        return TaskPlan("contour3d", points[0], goals, meta={"contour_points": points[1:]})

    def curve_error(self, t: Mapping[str, Any], points: np.ndarray) -> np.ndarray:
        return contour_error_3d(points, list(t["center"]), float(t["radius"]), float(t["tilt_deg"]))

    def curve_record(self, t: Mapping[str, Any]) -> dict[str, Any]:
        return {**super().curve_record(t), "contour_tilt_deg": float(t["tilt_deg"])}
