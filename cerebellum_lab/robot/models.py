"""The robots by kinematic model: ``robot.model`` of a plain config → a :class:`PlanarArm`.

A new robot is one builder here (from its config's plain values: lengths in m, angles in degrees)
and a YAML in ``configs/robot/`` with its schema. Builds are cached: loading the UR3's URDF is the
slow part of a short run.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from typing import Any

import numpy as np

from cerebellum_lab.robot.planar_arm import LinkChainArm, PlanarArm
from cerebellum_lab.robot.ur3 import PlanarUR3, SpatialUR3

_ROBOT_CACHE: dict[tuple, PlanarArm] = {}


def _ur3_planar(r: Mapping[str, Any]) -> tuple[tuple, Callable[[], PlanarArm]]:
    posture = {k: float(np.radians(v)) for k, v in dict(r["locked_posture_deg"]).items()}
    lower = np.radians([r["shoulder_range_deg"][0], r["elbow_range_deg"][0]])
    upper = np.radians([r["shoulder_range_deg"][1], r["elbow_range_deg"][1]])
    return (tuple(sorted(posture.items())), tuple(lower), tuple(upper)), lambda: PlanarUR3(posture, lower, upper)


def _ur3_spatial(r: Mapping[str, Any]) -> tuple[tuple, Callable[[], PlanarArm]]:
    posture = {k: float(np.radians(v)) for k, v in dict(r["locked_posture_deg"]).items()}
    keys = ("pan_range_deg", "shoulder_range_deg", "elbow_range_deg")
    lower, upper = np.radians([r[k][0] for k in keys]), np.radians([r[k][1] for k in keys])
    return (tuple(sorted(posture.items())), tuple(lower), tuple(upper)), lambda: SpatialUR3(posture, lower, upper)


def _link_chain(r: Mapping[str, Any]) -> tuple[tuple, Callable[[], PlanarArm]]:
    ranges = np.radians(np.asarray(r["joint_range_deg"], dtype=float))
    lengths, names, base = tuple(r["link_lengths"]), tuple(r["joint_names"]), tuple(r["base"])
    return ((lengths, names, tuple(ranges.ravel()), base),
            lambda: LinkChainArm(lengths, names, ranges[:, 0], ranges[:, 1], base))


#: Kinematic models by ``robot.model``: a new robot is a function here and a YAML in configs/robot/.
ROBOT_MODELS: dict[str, Callable[[Mapping[str, Any]], tuple[tuple, Callable[[], PlanarArm]]]] = {
    "ur3_planar": _ur3_planar,
    "link_chain": _link_chain,
    "ur3_spatial": _ur3_spatial,
}


def robot_model(r: Mapping[str, Any]) -> str:
    """``robot.model``; a DM checkpoint's robot part made before the key existed is the UR3's."""
    if "model" in r:
        return str(r["model"])
    return "ur3_planar" if "locked_posture_deg" in r else ""


def build_robot(r: Mapping[str, Any]) -> PlanarArm:
    """The arm of ``robot.*`` (checked beforehand by ``config.validate.validate_robot``)."""
    model = robot_model(r)
    key, make = ROBOT_MODELS[model](r)
    if (model, key) not in _ROBOT_CACHE:
        _ROBOT_CACHE[(model, key)] = make()
    return _ROBOT_CACHE[(model, key)]
