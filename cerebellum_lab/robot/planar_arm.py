"""What every arm of the project offers the loop: n joints moving a marker in a plane (or, for a spatial arm,
``task_dim`` 3, in the world: ``robot.ur3.SpatialUR3``, whose ``fk`` is the marker's world x, y, z).

The loop, the tasks, the camera and the classical controllers need only this interface: joint names
and range (``lower``, ``upper``, rad), the marker's plane position ``fk(θ)`` (m) and its 2 × n
Jacobian, inverse kinematics, and the joint-limited workspace. :class:`PlanarArm` implements
everything from ``fk_jacobian``; a robot supplies that one method (the UR3 through Pinocchio,
:class:`LinkChainArm` in closed form). With more joints than the plane's two dimensions the arm is
redundant: inverse kinematics then takes the minimum-norm Newton step.

For the run log's 3-D view an arm also says where its plane lies in the world (``plane_frame``:
plane y is world z, at world y = ``plane_y``, for every arm here), its link frames at θ
(``link_frames``, plain tuples: the robot knows nothing of the recorder) and its URDF, if it has one.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

#: One link frame: (parent frame, child frame, translation [m] (3,), rotation quaternion (x, y, z, w) (4,)).
LinkFrame = tuple[str, str, np.ndarray, np.ndarray]


class PlanarArm:
    """Base of the planar arms: joint range, inverse kinematics and workspace from ``fk_jacobian``."""

    joint_names: tuple[str, ...]
    lower: np.ndarray
    upper: np.ndarray
    #: the plane's offset along the camera's axis (m): where the camera is focused
    plane_y: float = 0.0
    #: the task space's dimension: 2 (the plane's x, y) here, 3 (world x, y, z) for a spatial arm
    task_dim: int = 2

    @property
    def n_joints(self) -> int:
        return int(self.lower.shape[0])

    def _set_range(self, lower: Sequence[float], upper: Sequence[float], n: int) -> None:
        self.lower = np.asarray(lower, dtype=float).copy()
        self.upper = np.asarray(upper, dtype=float).copy()
        if self.lower.shape != (n,) or self.upper.shape != (n,) or np.any(self.lower >= self.upper):
            raise ValueError(f"joint limits must be {n} (lower < upper) pairs")

    def fk_jacobian(self, theta: np.ndarray) -> tuple[np.ndarray, np.ndarray]:  # pragma: no cover - abstract
        """Plane position (2,) and its Jacobian (2, n) at ``theta``."""
        raise NotImplementedError

    def fk(self, theta: np.ndarray) -> np.ndarray:
        return self.fk_jacobian(theta)[0]

    # --- the world around the plane ------------------------------------------------------------------
    def plane_frame(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(origin, u, v) in the world frame: plane point (x, y) is ``origin + x·u + y·v``.

        The plane is vertical: x along world x, y along world z (up), at world y = ``plane_y`` (the
        camera looks along world y)."""
        return np.array([0.0, self.plane_y, 0.0]), np.array([1.0, 0.0, 0.0]), np.array([0.0, 0.0, 1.0])

    def task_to_world(self, x: np.ndarray) -> np.ndarray:
        """The world point (m) of the task-space point ``x`` (a plane point here)."""
        return self.plane_to_world(x)

    def plane_to_world(self, xy: np.ndarray) -> np.ndarray:
        """The world point (m) of plane point ``xy``."""
        origin, u, v = self.plane_frame()
        xy = np.asarray(xy, dtype=float)
        return origin + xy[0] * u + xy[1] * v

    def link_frames(self, theta: np.ndarray) -> list[LinkFrame]:
        """Each link's frame in its parent's at ``theta``, root ``world`` (none: an arm without links)."""
        return []

    def urdf_text(self) -> str | None:
        """The arm's URDF (XML), for viewers that draw it; None when it has none."""
        return None

    def jacobian(self, theta: np.ndarray) -> np.ndarray:
        return self.fk_jacobian(theta)[1]

    def within_limits(self, theta: np.ndarray, margin: float = 0.0) -> bool:
        theta = np.asarray(theta, dtype=float)
        return bool(np.all(theta >= self.lower + margin) and np.all(theta <= self.upper - margin))

    def ik_or_raise(self, xy: np.ndarray, what: str) -> np.ndarray:
        """``ik(xy)``, or a ValueError naming ``what`` (a point that has no joint angles in the range)."""
        q = self.ik(xy)
        if q is None:
            where = ", ".join(f"{float(c):.3f}" for c in np.asarray(xy, dtype=float))
            raise ValueError(f"{what} ({where}) m has no joint angles inside the range")
        return q

    def _ik_starts(self, theta0: np.ndarray | None) -> list[np.ndarray]:
        """Newton's starting points: ``theta0``, the middle of the range, and two alternating offsets."""
        starts = [] if theta0 is None else [np.asarray(theta0, dtype=float)]
        mid = 0.5 * (self.lower + self.upper)
        half = 0.5 * (self.upper - self.lower)
        signs = np.array([1.0 if k % 2 == 0 else -1.0 for k in range(self.n_joints)])
        return starts + [mid, mid + 0.5 * half * signs, mid + 0.5 * half * -signs]

    def ik(self, xy: np.ndarray, theta0: np.ndarray | None = None, tol: float = 1e-10,
           max_iter: int = 50) -> np.ndarray | None:
        """Joint angles that put the marker at ``xy``, or None when none inside the range is found.

        Newton steps: the exact solve for a square Jacobian; for a redundant arm the minimum-norm step
        plus a pull towards the middle of the range in the Jacobian's null space (it does not move the
        marker, and keeps the solution inside the limits where there is one). Starts from ``theta0``
        (when given), then the middle of the range and two offsets from it.
        """
        xy = np.asarray(xy, dtype=float)
        mid = 0.5 * (self.lower + self.upper)
        for q in self._ik_starts(theta0):
            q = q.copy()
            for _ in range(max_iter):
                p, J = self.fk_jacobian(q)
                err = xy - p
                if float(err @ err) < tol * tol:
                    return q if self.within_limits(q, -1e-9) else None
                try:
                    if J.shape[0] == J.shape[1]:
                        step = np.linalg.solve(J, err)
                    else:  # redundant: the minimum-norm step, plus a pull to mid-range in the null space
                        J_pinv = np.linalg.pinv(J)
                        step = J_pinv @ err + (np.eye(J.shape[1]) - J_pinv @ J) @ (0.5 * (mid - q))
                except np.linalg.LinAlgError:
                    break
                q = np.clip(q + step, self.lower - 1.0, self.upper + 1.0)
        return None

    def in_workspace(self, xy: np.ndarray, margin: float = 0.0) -> bool:
        """True when ``xy`` is reachable with every joint at least ``margin`` rad inside its range."""
        q = self.ik(xy)
        return q is not None and self.within_limits(q, margin)

    def segment_in_workspace(self, a: np.ndarray, b: np.ndarray, margin: float = 0.0,
                             step: float = 0.005) -> bool:
        """True when every point of the straight segment a→b (sampled every ``step`` m) is in the workspace.

        The joint-limited workspace is not convex, so two reachable points do not make a reachable line.
        """
        a = np.asarray(a, dtype=float)
        b = np.asarray(b, dtype=float)
        n = max(2, int(np.ceil(np.linalg.norm(b - a) / step)) + 1)
        return all(self.in_workspace(a + s * (b - a), margin) for s in np.linspace(0.0, 1.0, n))


class LinkChainArm(PlanarArm):
    """n revolute joints in series in the plane, links of given lengths: a toy arm, in closed form.

    Joint i turns link i by θ_i relative to link i − 1 (link 0 relative to the x axis):
    x = base + Σ_i l_i (cos φ_i, sin φ_i) with φ_i = θ_0 + … + θ_i.
    """

    def __init__(self, link_lengths: Sequence[float], joint_names: Sequence[str], lower: Sequence[float],
                 upper: Sequence[float], base: Sequence[float] = (0.0, 0.0)):
        self.lengths = np.asarray(link_lengths, dtype=float).copy()
        n = self.lengths.shape[0]
        if n < 1 or np.any(~np.isfinite(self.lengths)) or np.any(self.lengths <= 0):
            raise ValueError("link lengths must be one or more finite numbers > 0")
        self.joint_names = tuple(str(j) for j in joint_names)
        if len(self.joint_names) != n or len(set(self.joint_names)) != n:
            raise ValueError(f"need {n} distinct joint names, one per link")
        self._set_range(lower, upper, n)
        self.base = np.asarray(base, dtype=float).copy()

    def link_frames(self, theta: np.ndarray) -> list[LinkFrame]:
        """world → ``<joint>_link`` (one per joint, at the joint, x along its link) → ``ee`` (the marker).

        Each joint turns about world −y (the plane normal: plane x → world x, plane y → world z), so
        a plane angle φ is the quaternion (0, −sin φ/2, 0, cos φ/2)."""
        theta = np.asarray(theta, dtype=float)
        origin, u, v = self.plane_frame()
        parents = ["world", *(f"{j}_link" for j in self.joint_names)]
        children = [*parents[1:], "ee"]
        frames: list[LinkFrame] = []
        for i, (parent, child) in enumerate(zip(parents, children, strict=True)):
            if i == 0:
                translation = origin + self.base[0] * u + self.base[1] * v
            else:
                translation = np.array([self.lengths[i - 1], 0.0, 0.0])
            angle = float(theta[i]) if i < theta.shape[0] else 0.0
            rotation = np.array([0.0, -np.sin(angle / 2), 0.0, np.cos(angle / 2)])
            frames.append((parent, child, translation, rotation))
        return frames

    def fk_jacobian(self, theta: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        phi = np.cumsum(np.asarray(theta, dtype=float))
        dx, dy = self.lengths * np.cos(phi), self.lengths * np.sin(phi)
        p = self.base + np.array([dx.sum(), dy.sum()])
        # ∂p/∂θ_j sums the links j … n − 1 (every link at or after joint j turns with it)
        J = np.vstack([-np.cumsum(dy[::-1])[::-1], np.cumsum(dx[::-1])[::-1]])
        return p, J
