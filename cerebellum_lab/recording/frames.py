"""The 3-D side of a run log: where the task plane lies in the world, and the arm's link frames.

Why here: the project's tasks live in a plane (x, y), but Foxglove's 3D panel draws in the robot's
world frame, where the UR3's plane is vertical (plane y = world z, at world y = ``plane_y``). The
recorder knows neither robot: the closed loop hands it a :class:`Plane` (origin and two world
axes, numbers only) and, every period, the link frames as plain tuples, so data flows robot → loop →
recorder and no package imports the other.
"""

from __future__ import annotations

import json
from collections.abc import Iterable, Sequence
from typing import Any, NamedTuple

import numpy as np
from numpy.typing import ArrayLike

#: One link frame: (parent frame, child frame, translation [m] (3,), rotation quaternion (x, y, z, w)).
LinkFrame = tuple[str, str, ArrayLike, ArrayLike]


class Plane(NamedTuple):
    """The task plane in the world: plane point (x, y) ↦ ``origin + x·u + y·v`` (metres).

    ``u`` and ``v`` must be orthonormal, so that :meth:`to_plane` (a projection) inverts :meth:`to_world`.
    """

    origin: tuple[float, float, float]
    u: tuple[float, float, float]
    v: tuple[float, float, float]

    @classmethod
    def of(cls, origin: ArrayLike, u: ArrayLike, v: ArrayLike) -> Plane:
        o, uu, vv = (np.asarray(a, dtype=float).reshape(3) for a in (origin, u, v))
        if not (np.all(np.isfinite(o)) and abs(uu @ uu - 1) < 1e-9 and abs(vv @ vv - 1) < 1e-9 and abs(uu @ vv) < 1e-9):
            raise ValueError(f"a plane needs a finite origin and orthonormal axes, got {o}, {uu}, {vv}")
        return cls(tuple(o.tolist()), tuple(uu.tolist()), tuple(vv.tolist()))  # type: ignore[arg-type]

    def to_world(self, xy: Sequence[float]) -> list[float]:
        return [o + xy[0] * a + xy[1] * b for o, a, b in zip(self.origin, self.u, self.v, strict=True)]

    def to_plane(self, xyz: np.ndarray) -> np.ndarray:
        """World points [K, 3] → plane coordinates [K, 2]."""
        d = np.asarray(xyz, dtype=float).reshape(-1, 3) - np.asarray(self.origin)
        return np.c_[d @ np.asarray(self.u), d @ np.asarray(self.v)]

    def metadata(self) -> str:
        """The channel-metadata value that lets a reader map the world points back to the plane."""
        return json.dumps({"origin": self.origin, "u": self.u, "v": self.v})

    @classmethod
    def from_metadata(cls, text: str) -> Plane:
        d = json.loads(text)
        return cls.of(d["origin"], d["u"], d["v"])


def _finite(values: ArrayLike, n: int, what: str) -> list[float]:
    a = np.asarray(values, dtype=float).ravel()
    if a.shape != (n,) or not np.all(np.isfinite(a)):
        raise ValueError(f"the {what} must be {n} finite numbers, got {a}")
    return a.tolist()


def _check_frame(parent: str, child: str, translation: ArrayLike, rotation: ArrayLike) -> None:
    """One frame's translation, rotation and unit norm, in that order: a ValueError naming the frame."""
    where = f"the frame {parent} → {child}"
    _finite(translation, 3, f"translation of {where}")
    q = _finite(rotation, 4, f"rotation of {where}")
    norm = float(np.sqrt(np.sum(np.square(q))))
    if abs(norm - 1.0) > 1e-6:
        raise ValueError(f"the rotation of {parent} → {child} is not a unit quaternion (norm {norm})")


def frame_transforms(stamp: dict[str, int], frames: Iterable[LinkFrame]) -> dict[str, Any]:
    """A ``foxglove.FrameTransforms`` message (JSON) of ``frames``, all at ``stamp``.

    Every period of a run logs its arm's frames, so they are checked as two arrays (translations [F, 3],
    rotations [F, 4]) rather than number by number (measured: a quarter of the log's writing time went to
    the per-frame checks). When the arrays fail, the frames are checked one by one, in order, and the first
    that fails is named."""
    frames = list(frames)
    try:
        t = np.array([f[2] for f in frames], dtype=float).reshape(len(frames), 3)
        q = np.array([f[3] for f in frames], dtype=float).reshape(len(frames), 4)
        ok = bool(np.isfinite(t).all() and np.isfinite(q).all()
                  and np.all(np.abs(np.sqrt(np.sum(q * q, axis=1)) - 1.0) <= 1e-6))
    except ValueError:  # ragged or wrongly sized
        ok = False
    if not ok:
        for parent, child, translation, rotation in frames:
            _check_frame(parent, child, translation, rotation)
        t = np.array([np.asarray(f[2], dtype=float).ravel() for f in frames], dtype=float).reshape(len(frames), 3)
        q = np.array([np.asarray(f[3], dtype=float).ravel() for f in frames], dtype=float).reshape(len(frames), 4)
    transforms = [{
        "timestamp": stamp,
        "parent_frame_id": str(parent),
        "child_frame_id": str(child),
        "translation": {"x": tk[0], "y": tk[1], "z": tk[2]},
        "rotation": {"x": qk[0], "y": qk[1], "z": qk[2], "w": qk[3]},
    } for (parent, child, _, _), tk, qk in zip(frames, t.tolist(), q.tolist(), strict=True)]
    return {"transforms": transforms}


__all__ = ["LinkFrame", "Plane", "frame_transforms"]
