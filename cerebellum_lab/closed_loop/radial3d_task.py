"""The radial task in 3-D (``task=radial3d``, issue 27): targets ``radius`` from ``center`` along ±x, ±y, ±z and,
with ``diagonals``, the eight diagonals (±1, ±1, ±1)/√3, turned by ``rotation_deg`` about the vertical, each
reached from the centre, as ``task=radial`` does in the plane (the same plan: order, repetitions, repositioning).
World coordinates (m): the spatial arm's task space; ±y is the stereo rig's depth, where its error is largest
(``robot/stereo_camera.py``).
"""

from __future__ import annotations

import itertools
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

from cerebellum_lab.closed_loop.plan import TaskPlan
from cerebellum_lab.closed_loop.radial_task import check_star_keys, star_plan
from cerebellum_lab.closed_loop.task_registry import ReachingTask
from cerebellum_lab.config.schema import Radial3dTaskConfig
from cerebellum_lab.config.validate import check_in_workspace, check_positive, check_vector
from cerebellum_lab.errors import ConfigError
from cerebellum_lab.robot.planar_arm import PlanarArm


def radial3d_directions(diagonals: bool) -> np.ndarray:
    """Unit directions: +x, −x, +y, −y, +z, −z, then (with ``diagonals``) the eight (±1, ±1, ±1)/√3."""
    axes = np.vstack([sign * np.eye(3)[k] for k in range(3) for sign in (1.0, -1.0)])
    if not diagonals:
        return axes
    corners = np.array(list(itertools.product((1.0, -1.0), repeat=3))) / np.sqrt(3.0)
    return np.vstack([axes, corners])


def radial3d_targets(center: Sequence[float], radius: float, diagonals: bool, rotation_deg: float = 0.0) -> np.ndarray:
    """The star's targets, its directions turned by ``rotation_deg`` about the vertical z axis (counter-clockwise
    seen from above): the held-out star of the paper experiments, as ``task=radial``'s is turned in its plane."""
    angle = np.radians(float(rotation_deg))
    turn = np.array([[np.cos(angle), -np.sin(angle), 0.0], [np.sin(angle), np.cos(angle), 0.0], [0.0, 0.0, 1.0]])
    return np.asarray(center, float) + radius * radial3d_directions(diagonals) @ turn.T


class Radial3dTask(ReachingTask):
    name = "radial3d"
    family = "radial"
    schema = Radial3dTaskConfig
    task_dim = 3

    def validate(self, t: Mapping[str, Any]) -> None:
        check_positive(t, "task", "radius", "repetitions")
        if not isinstance(t["diagonals"], bool):
            raise ConfigError("task.diagonals", t["diagonals"], "must be true or false")
        check_star_keys(t)
        check_vector(t["center"], "task.center", 3)
        rotation = t["rotation_deg"]
        if isinstance(rotation, bool) or not isinstance(rotation, (int, float)) or not -360.0 <= rotation <= 360.0:
            raise ConfigError("task.rotation_deg", rotation, "must be a finite angle in [-360, 360] degrees")

    def goal_count(self, t: Mapping[str, Any]) -> tuple[str, float]:
        per_target = 2 if t["return_mode"] == "servo" else 1
        n_targets = len(radial3d_directions(bool(t["diagonals"])))
        return "task.repetitions", float(n_targets) * float(t["repetitions"]) * per_target

    def plan(self, t: Mapping[str, Any], robot: PlanarArm, seed: int, margin: float) -> TaskPlan:
        c = np.asarray(list(t["center"]), float)
        check_in_workspace(robot, c, margin, "task.center", list(c), "the radial centre")
        targets = radial3d_targets(c, t["radius"], bool(t["diagonals"]), float(t["rotation_deg"]))
        check_in_workspace(robot, targets, margin, "task.center", list(c),
                           f"the 3-D radial star (radius {t['radius']:g} m)", segments_from=c)
        return star_plan("radial3d", c, targets, t["repetitions"], t["order"], t["return_mode"], t["tolerance"],
                         t["timeout_s"])
