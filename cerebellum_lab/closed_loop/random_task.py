"""The random task (paper Fig. 4): ``n_targets`` random targets, each reached from the previous one.

The first reach starts from ``start``.  Targets are FK images of joint angles drawn uniformly inside the
joint range shrunk by the workspace margin, so every target is reachable with margin; a target is redrawn
until its distance from the previous one is in [min_distance, max_distance] and the whole straight segment
stays inside the margin workspace (the joint-limited workspace is not convex).  With ``region``, targets
are also kept within ``region.radius`` of ``region.center``.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

from cerebellum_lab.closed_loop.plan import Goal, TaskPlan
from cerebellum_lab.closed_loop.task_registry import ReachingTask
from cerebellum_lab.config.schema import RandomTaskConfig
from cerebellum_lab.config.validate import check_in_workspace, check_non_negative, check_pair, check_positive
from cerebellum_lab.control import named_rng
from cerebellum_lab.errors import ConfigError
from cerebellum_lab.robot.planar_arm import PlanarArm


def random_plan(robot: PlanarArm, rng: np.random.Generator, start: Sequence[float], n_targets: int,
                min_distance: float, max_distance: float, margin: float, tolerance: float, timeout_s: float,
                max_tries: int = 10000, region_center: Sequence[float] | None = None,
                region_radius: float | None = None, name: str = "random") -> TaskPlan:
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
                              f"[{', '.join(f'{v:.3f}' for v in prev)}] in {max_tries} draws (the workspace and "
                              "task.region are smaller); lower task.min_distance or task.max_distance")
        goals.append(Goal(x, tolerance, timeout_s, label=f"target {i}"))
        prev = x
    return TaskPlan(name, np.asarray(start, float), goals)


class RandomTask(ReachingTask):
    name = "random"
    family = "random"
    schema = RandomTaskConfig

    def validate(self, t: Mapping[str, Any]) -> None:
        check_positive(t, "task", "n_targets", "max_distance")
        check_non_negative(t, "task", "min_distance")
        if not t["min_distance"] < t["max_distance"]:
            raise ConfigError("task.min_distance", t["min_distance"], "must be < task.max_distance")
        if not t["target_set"] >= 0:
            raise ConfigError("task.target_set", t["target_set"], "must be an integer >= 0")
        self.check_point(t["start"], "task.start")
        region = t.get("region") or {}
        if region.get("radius") is not None:
            if not region["radius"] > 0:
                raise ConfigError("task.region.radius", region["radius"], "must be > 0 m (or null: no region)")
            self.check_point(region.get("center"), "task.region.center")

    def check_point(self, value: Any, key: str) -> None:
        """A point of the task space (the start, the region's centre): two coordinates of the plane."""
        check_pair(value, key)

    def goal_count(self, t: Mapping[str, Any]) -> tuple[str, float]:
        return "task.n_targets", float(t["n_targets"])

    def plan(self, t: Mapping[str, Any], robot: PlanarArm, seed: int, margin: float) -> TaskPlan:
        start = np.asarray(list(t["start"]), float)
        check_in_workspace(robot, start, margin, "task.start", list(start), "the start point")
        region = t.get("region") or {}
        if region.get("radius") is not None:
            check_in_workspace(robot, np.asarray(list(region["center"]), float), margin, "task.region.center",
                               list(region["center"]), "the random targets' region centre")
        # target set 0 keeps the stream every earlier run used; set k > 0 is a fresh, held-out draw
        stream = "task.random.targets" if int(t["target_set"]) == 0 else f"task.random.targets/{int(t['target_set'])}"
        return random_plan(robot, named_rng(seed, stream), start, t["n_targets"],
                           t["min_distance"], t["max_distance"], margin, t["tolerance"], t["timeout_s"],
                           region_center=region.get("center"), region_radius=region.get("radius"), name=self.name)
