"""Random target reaching in 3-D (``task=random3d``, issue 27): ``task=random`` for the spatial arm. Targets are the
forward kinematics of joint angles drawn inside the pan, shoulder and elbow ranges shrunk by the margin, so every
one is reachable, each redrawn until it lies ``min_distance`` … ``max_distance`` from the previous one with the
straight segment inside the workspace (:func:`~cerebellum_lab.closed_loop.random_task.random_plan`, which plans in
any task dimension); with ``region``, within a ball around its centre.
"""

from __future__ import annotations

from typing import Any

from cerebellum_lab.closed_loop.random_task import RandomTask
from cerebellum_lab.config.schema import Random3dTaskConfig
from cerebellum_lab.config.validate import check_vector


class Random3dTask(RandomTask):
    name = "random3d"
    schema = Random3dTaskConfig
    task_dim = 3

    def check_point(self, value: Any, key: str) -> None:
        """A point of the world: x, y, z."""
        check_vector(value, key, 3)
