"""The radial task (paper Fig. 6): targets ``radius`` from ``center``, each reached from the centre.

``n_targets`` targets (8: 45° apart, 0° = +x, turned by ``rotation_deg``), repeated ``repetitions`` times
in the ``order`` by_target or by_round.  Before each reach the arm is brought back to the centre: either
repositioned (a position move outside the experiment, like a UR ``movej``; each reach is then
independent, as the paper states) or servoed back by the controller (an unmeasured reach).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

from cerebellum_lab.closed_loop.plan import Goal, TaskPlan
from cerebellum_lab.closed_loop.task_registry import ReachingTask
from cerebellum_lab.config.schema import RadialTaskConfig
from cerebellum_lab.config.validate import check_in_workspace, check_pair, check_positive
from cerebellum_lab.errors import ConfigError
from cerebellum_lab.robot.planar_arm import PlanarArm


def radial_targets(center: Sequence[float], radius: float, n_targets: int, rotation_deg: float = 0.0) -> np.ndarray:
    """The star's targets, target 0 at ``rotation_deg`` from +x, counter-clockwise."""
    angles = 2.0 * np.pi * np.arange(n_targets) / n_targets + np.radians(rotation_deg)
    return np.asarray(center, float) + radius * np.stack([np.cos(angles), np.sin(angles)], axis=1)


def radial_plan(center: Sequence[float], radius: float, n_targets: int, repetitions: int, order: str,
                return_mode: str, tolerance: float, timeout_s: float, rotation_deg: float = 0.0) -> TaskPlan:
    targets = radial_targets(center, radius, n_targets, rotation_deg)
    return star_plan("radial", center, targets, repetitions, order, return_mode, tolerance, timeout_s)


def star_plan(name: str, center: Sequence[float], targets: np.ndarray, repetitions: int, order: str,
              return_mode: str, tolerance: float, timeout_s: float) -> TaskPlan:
    """Reaches from ``center`` to each of ``targets`` (any dimension), repeated in ``order``, the arm brought
    back between them as ``return_mode`` says."""
    c = np.asarray(center, float)
    n_targets = len(targets)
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
    return TaskPlan(name, c, goals, meta={"targets": targets, "sequence": seq})


def check_star_keys(t: Mapping[str, Any]) -> None:
    """The keys a star of reaches shares, in the plane or in 3-D: its order and how the arm comes back."""
    if t["order"] not in ("by_target", "by_round"):
        raise ConfigError("task.order", t["order"], "must be by_target or by_round")
    if t["return_mode"] not in ("reposition", "servo"):
        raise ConfigError("task.return_mode", t["return_mode"], "must be reposition or servo")


class RadialTask(ReachingTask):
    name = "radial"
    family = "radial"
    schema = RadialTaskConfig

    def validate(self, t: Mapping[str, Any]) -> None:
        check_positive(t, "task", "radius", "n_targets", "repetitions")
        check_star_keys(t)
        if not -360.0 <= t["rotation_deg"] <= 360.0:
            raise ConfigError("task.rotation_deg", t["rotation_deg"], "must be a finite angle in [-360, 360] degrees")
        check_pair(t["center"], "task.center")

    def goal_count(self, t: Mapping[str, Any]) -> tuple[str, float]:
        """Every reach (and, with return_mode servo, every return), named by the larger of the two keys."""
        per_target = 2 if t["return_mode"] == "servo" else 1
        key = "task.n_targets" if t["n_targets"] >= t["repetitions"] else "task.repetitions"
        return key, float(t["n_targets"]) * float(t["repetitions"]) * per_target

    def plan(self, t: Mapping[str, Any], robot: PlanarArm, seed: int, margin: float) -> TaskPlan:
        c = np.asarray(list(t["center"]), float)
        check_in_workspace(robot, c, margin, "task.center", list(c), "the radial centre")
        targets = radial_targets(c, t["radius"], t["n_targets"], t["rotation_deg"])
        check_in_workspace(robot, targets, margin, "task.center", list(c),
                           f"the radial star (radius {t['radius']:g} m)", segments_from=c)
        return radial_plan(c, t["radius"], t["n_targets"], t["repetitions"], t["order"], t["return_mode"],
                           t["tolerance"], t["timeout_s"], t["rotation_deg"])
