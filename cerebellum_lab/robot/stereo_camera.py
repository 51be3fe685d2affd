"""A rectified stereo rig: two pinhole cameras side by side, the marker triangulated from its two pixels.

Geometry: the rig stands where the mono camera stands (``robot/camera.py``: ``distance`` from the marker plane,
the optical axes along −y_world through ``view_center``), its two cameras ``baseline`` apart along the image's
x axis, with parallel optical axes and the same intrinsics (a rectified pair, as a factory-calibrated rig such as
Stereolabs' ZED 2, baseline 120 mm, delivers). Camera k's projection is ``P_k = K [R | −R C_k]``.

Triangulation is the linear DLT (Hartley & Zisserman, *Multiple View Geometry*, §12.2): each view gives two rows
``u·p₃ − p₁`` and ``v·p₃ − p₂`` of ``A X = 0``, and X is A's right singular vector of the smallest singular value.
It is what OpenCV's ``triangulatePoints`` computes. With noise it errs most along the viewing direction: for a
rectified pair the depth is Z = f·B/d (d the disparity, u_left − u_right), so a pixel error σ on each view gives a
depth error σ_Z ≈ Z²/(f·B)·√2·σ, growing with the square of the depth, and errors across the view of σ·Z/(f·√2)
(the mean of the two views').
``benchmarks/stereo_depth.py`` measures both against these formulas.

Unlike the mono camera, the rig does not use the plane: :meth:`to_world` is the 3-D point. Its task coordinates
(``task_dim``) are that point's plane coordinates (x, z) for a planar arm, so a planar task sees the rig's own
error, and the point itself for a spatial arm (``robot=ur3_spatial``), whose task space is the world's x, y, z.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from cerebellum_lab.robot.camera import R_CW, tracked


class StereoCamera:
    """Two cameras of one rig; a measurement is the pixel pair ``(u_left, v_left, u_right, v_right)``.

    The same interface as :class:`~cerebellum_lab.robot.camera.PinholeCamera` (``project``, ``measure``,
    ``in_view``, ``to_task``), so the loop, babbling and the camera check take either; ``to_world`` and
    ``project_world`` are the 3-D ones. ``project`` and ``measure`` take task coordinates: a plane point
    (``task_dim`` 2) or a world point (3). Each view's centroid gets its own Gaussian noise and quantisation."""

    def __init__(self, width: int, height: int, focal_px: float, distance: float, view_center: Sequence[float],
                 plane_y: float, baseline: float, noise_px: float, quantization_px: float, rng: np.random.Generator,
                 task_dim: int = 2):
        if width <= 0 or height <= 0 or focal_px <= 0 or distance <= 0:
            raise ValueError("camera width, height, focal_px and distance must be > 0")
        if not (np.isfinite(baseline) and baseline > 0):
            raise ValueError("a stereo rig's baseline must be a finite distance > 0 m")
        if noise_px < 0 or quantization_px < 0:
            raise ValueError("camera noise_px and quantization_px must be >= 0")
        self.width, self.height, self.f = int(width), int(height), float(focal_px)
        self.c = np.array([self.width / 2.0, self.height / 2.0])
        self.plane_y, self.baseline = float(plane_y), float(baseline)
        vc = np.asarray(view_center, dtype=float)
        self.center_world = np.array([vc[0], self.plane_y + float(distance), vc[1]])  # the rig's middle
        half = 0.5 * self.baseline * R_CW[0]  # the image's x axis in the world
        self.centres = (self.center_world - half, self.center_world + half)  # left, right
        self.K = np.array([[self.f, 0.0, self.c[0]], [0.0, self.f, self.c[1]], [0.0, 0.0, 1.0]])
        self.projections = tuple(self.K @ np.hstack([R_CW, (-R_CW @ c)[:, None]]) for c in self.centres)
        self.noise_px, self.quantization_px = float(noise_px), float(quantization_px)
        self.rng = rng
        if task_dim not in (2, 3):
            raise ValueError(f"task_dim must be 2 (a plane) or 3 (the world), got {task_dim!r}")
        self.task_dim = int(task_dim)

    #: The views' names, left then right (the frames and topics of the run log: ``/camera/<view>/…``).
    VIEWS = ("left", "right")

    def calibrations(self) -> list[tuple[str, np.ndarray, np.ndarray]]:
        """Each view's (name, K 3 × 3, P 3 × 4) as a rectified pair's calibration gives them: P = K [I | t] in the
        left camera's frame, t = (−B, 0, 0) for the right one, so P[0, 3] = −f·B (ROS's CameraInfo convention)."""
        return [(name, self.K.copy(), np.hstack([self.K, self.K @ np.array([[shift], [0.0], [0.0]])]))
                for name, shift in zip(self.VIEWS, (0.0, -self.baseline), strict=True)]

    @property
    def metres_per_pixel(self) -> float:
        """Footprint of one pixel on the marker plane (either view)."""
        return (self.center_world[1] - self.plane_y) / self.f

    def project_world(self, point: np.ndarray) -> np.ndarray:
        """Exact pixels (u_l, v_l, u_r, v_r) of the world point ``point``."""
        homogeneous = np.append(np.asarray(point, dtype=float), 1.0)
        out = []
        for P in self.projections:
            x = P @ homogeneous
            out.extend(x[:2] / x[2])
        return np.array(out)

    def _world(self, x: np.ndarray) -> np.ndarray:
        """The world point of task coordinates ``x``."""
        return np.asarray(x, dtype=float) if self.task_dim == 3 else np.array([x[0], self.plane_y, x[1]])

    def project(self, x: np.ndarray) -> np.ndarray:
        """Exact pixels of the task point ``x`` (a plane point: world x, z on the marker plane; or a world point)."""
        return self.project_world(self._world(x))

    def in_view(self, uv: np.ndarray) -> bool:
        """Both views see the marker."""
        u, v = uv[0::2], uv[1::2]
        return bool(np.all((u >= 0.0) & (u <= self.width - 1) & (v >= 0.0) & (v <= self.height - 1)))

    def measure_world(self, point: np.ndarray) -> np.ndarray:
        """What the two trackers report: each projection plus its own Gaussian pixel noise, quantised."""
        return tracked(self.project_world(point), self.noise_px, self.quantization_px, self.rng)

    def measure(self, x: np.ndarray) -> np.ndarray:
        return self.measure_world(self._world(x))

    def to_world(self, uv: np.ndarray) -> np.ndarray:
        """The world point of a pixel pair, triangulated by the linear DLT (see the module docstring)."""
        return triangulate_dlt(self.projections, np.asarray(uv, dtype=float).reshape(2, 2))

    def to_plane(self, uv: np.ndarray) -> np.ndarray:
        """The triangulated point's plane coordinates (world x, z)."""
        p = self.to_world(uv)
        return np.array([p[0], p[2]])

    def to_task(self, uv: np.ndarray) -> np.ndarray:
        """The triangulated point in task coordinates (``task_dim``)."""
        return self.to_world(uv) if self.task_dim == 3 else self.to_plane(uv)

    def depth_error_std(self, depth: float) -> float:
        """The depth error a rectified pair's disparity noise gives at ``depth`` (m), to first order:
        Z²/(f·B)·√2·σ_px (quantisation left out)."""
        return depth**2 / (self.f * self.baseline) * np.sqrt(2.0) * self.noise_px


def triangulate_dlt(projections: Sequence[np.ndarray], pixels: np.ndarray) -> np.ndarray:
    """The point X minimising ‖A X‖ with ‖X‖ = 1 over the views' rows ``u·p₃ − p₁``, ``v·p₃ − p₂`` (linear DLT),
    the rows as they come, as OpenCV's ``triangulatePoints`` takes them (tested against it): the two views of a
    rectified rig share their intrinsics and their depth, so their rows are of one scale."""
    rows = []
    for P, (u, v) in zip(projections, pixels, strict=True):
        rows.append(u * P[2] - P[0])
        rows.append(v * P[2] - P[1])
    X = np.linalg.svd(np.array(rows))[2][-1]
    return X[:3] / X[3]
