"""The run's camera from ``robot.camera`` (``kind: mono`` or ``stereo``): one builder for the loop and babbling."""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np

from cerebellum_lab.robot.camera import PinholeCamera
from cerebellum_lab.robot.stereo_camera import StereoCamera

#: The cameras ``robot.camera.kind`` chooses from (``robot/camera=stereo``).
CAMERAS = ("mono", "stereo")


def camera_kind(cam: Mapping[str, Any]) -> str:
    """``robot.camera.kind``; a camera config without one (built by hand) is the mono camera."""
    return str(cam.get("kind") or "mono")


def make_camera(cam: Mapping[str, Any], plane_y: float, rng: np.random.Generator,
                task_dim: int = 2) -> PinholeCamera | StereoCamera:
    """The camera ``cam`` describes (checked by ``config.validate``), its noise drawn from ``rng``, reading task
    coordinates of ``task_dim`` (a spatial arm's 3 needs the stereo rig: the config check refuses mono)."""
    common = (cam["width"], cam["height"], cam["focal_px"], cam["distance"], list(cam["view_center"]), plane_y)
    if camera_kind(cam) == "stereo":
        return StereoCamera(*common, float(cam["baseline"]), cam["noise_px"], cam["quantization_px"], rng, task_dim)
    if task_dim != 2:
        raise ValueError("a mono camera sees a plane: a spatial arm needs the stereo rig")
    return PinholeCamera(*common, cam["noise_px"], cam["quantization_px"], rng)


def camera_fingerprint(cam: Mapping[str, Any]) -> dict[str, Any]:
    """What of the camera changes what babbling sees (not its delay: babbling ignores it). A mono camera's
    ``kind`` and null ``baseline`` are left out, so that every map trained before the stereo rig keeps its
    fingerprint and its cache."""
    out = {k: v for k, v in dict(cam).items() if k not in ("delay_periods", "delay")}
    if camera_kind(cam) == "mono":
        out.pop("kind", None)
        if out.get("baseline") is None:
            out.pop("baseline", None)
    return out
