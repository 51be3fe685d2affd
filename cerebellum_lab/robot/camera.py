"""A fixed pinhole camera facing the arm's plane: marker → pixels (noise, quantisation) → plane coordinates.

Geometry: the marker plane is ``y_world = plane_y`` and the marker (tool0, wrist_2 = 0) faces +y, so
the camera sits on the +y side at ``distance`` m from the plane, its optical axis along −y through the
plane point ``view_center`` (plane coordinates).  Camera axes in the world: x_cam = −x_world (the image's
right is the robot's −x, as seen when facing the robot), y_cam = −z_world (image down), z_cam = −y_world.
Pixel (u, v) has its origin at the image's top-left corner.

Calibration: ``to_plane`` intersects the pixel's viewing ray with the marker plane using the camera's
intrinsics and pose (a perfect calibration); the only measurement errors are pixel noise and
quantisation, which is what the experiments need to control.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np


def tracked(uv: np.ndarray, noise_px: float, quantization_px: float, rng: np.random.Generator) -> np.ndarray:
    """Exact pixels as a marker tracker reports them: plus Gaussian noise (one draw per coordinate), on its grid."""
    if noise_px > 0:
        uv = uv + rng.normal(0.0, noise_px, size=uv.shape[0])
    if quantization_px > 0:
        uv = np.round(uv / quantization_px) * quantization_px
    return uv


# world -> camera rotation (rows are the camera axes expressed in the world frame)
R_CW = np.array([[-1.0, 0.0, 0.0], [0.0, 0.0, -1.0], [0.0, -1.0, 0.0]])


class PinholeCamera:
    """The camera that reads the marker: world point → pixel (with noise and quantisation) → plane point.

    ``width``/``height`` (px) and ``focal_px`` (px) are the intrinsics, the principal point at the image
    centre; ``distance`` (m) from the marker plane ``y = plane_y``, the optical axis through
    ``view_center`` (plane coordinates, m). ``noise_px`` is the Gaussian std of the detected centroid and
    ``quantization_px`` the grid it is reported on; ``rng`` draws the noise (seeded by the run).
    """

    def __init__(self, width: int, height: int, focal_px: float, distance: float,
                 view_center: Sequence[float], plane_y: float, noise_px: float, quantization_px: float,
                 rng: np.random.Generator):
        if width <= 0 or height <= 0 or focal_px <= 0 or distance <= 0:
            raise ValueError("camera width, height, focal_px and distance must be > 0")
        if noise_px < 0 or quantization_px < 0:
            raise ValueError("camera noise_px and quantization_px must be >= 0")
        self.width = int(width)
        self.height = int(height)
        self.f = float(focal_px)
        self.c = np.array([self.width / 2.0, self.height / 2.0])  # principal point at the image centre
        self.plane_y = float(plane_y)
        vc = np.asarray(view_center, dtype=float)
        self.center_world = np.array([vc[0], self.plane_y + float(distance), vc[1]])
        self.noise_px = float(noise_px)
        self.quantization_px = float(quantization_px)
        self.rng = rng

    @property
    def metres_per_pixel(self) -> float:
        """Footprint of one pixel on the marker plane."""
        return (self.center_world[1] - self.plane_y) / self.f

    def project(self, xy: np.ndarray) -> np.ndarray:
        """Exact pixel coordinates (u, v) of the plane point ``xy``."""
        p = np.array([xy[0], self.plane_y, xy[1]]) - self.center_world
        pc = R_CW @ p
        return self.f * pc[:2] / pc[2] + self.c

    def in_view(self, uv: np.ndarray) -> bool:
        return bool(0.0 <= uv[0] <= self.width - 1 and 0.0 <= uv[1] <= self.height - 1)

    def measure(self, xy: np.ndarray) -> np.ndarray:
        """What the marker tracker reports: the projection plus Gaussian pixel noise, quantised."""
        return tracked(self.project(xy), self.noise_px, self.quantization_px, self.rng)

    def to_task(self, uv: np.ndarray) -> np.ndarray:
        """Task coordinates of a pixel: the plane's (the mono camera serves planar arms only)."""
        return self.to_plane(uv)

    def to_plane(self, uv: np.ndarray) -> np.ndarray:
        """Plane coordinates of a pixel through the calibration (ray ∩ marker plane)."""
        ray_c = np.array([(uv[0] - self.c[0]) / self.f, (uv[1] - self.c[1]) / self.f, 1.0])
        ray_w = R_CW.T @ ray_c
        s = (self.plane_y - self.center_world[1]) / ray_w[1]
        p = self.center_world + s * ray_w
        return np.array([p[0], p[2]])
