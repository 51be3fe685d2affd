"""Task metrics from the true end-effector path (never the delayed, noisy camera).

Reaching: per reach, the maximum distance of the path from the straight *segment* start→target (a
path that overshoots past the target is off the desired path too, so the segment, not the infinite
line, is the reference) and the reach time (start until the supervisor saw the target reached).
Contour: the distance to the closest point of the continuous ∞ curve at every control period, its
maximum after the paper's first-order filter, the completion time and the skipped points.
"""

from __future__ import annotations

import numpy as np


def distance_to_segment(points: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Euclidean distance of each row of ``points`` (K, 2) from the segment a–b."""
    p = np.atleast_2d(np.asarray(points, float))
    a = np.asarray(a, float)
    ab = np.asarray(b, float) - a
    L2 = float(ab @ ab)
    s = np.zeros(len(p)) if L2 == 0 else np.clip((p - a) @ ab / L2, 0.0, 1.0)
    return np.linalg.norm(p - (a + s[:, None] * ab), axis=1)


def max_deviation(path: np.ndarray, start: np.ndarray, target: np.ndarray) -> float:
    return float(np.max(distance_to_segment(path, start, target))) if len(path) else 0.0


def distance_to_polyline(points: np.ndarray, vertices: np.ndarray, chunk: int = 512) -> np.ndarray:
    """Distance of each point from a polyline (a densely sampled curve), in chunks to bound memory."""
    p = np.atleast_2d(np.asarray(points, float))
    a = vertices[:-1]
    ab = vertices[1:] - a
    L2 = np.maximum(np.einsum("ij,ij->i", ab, ab), 1e-300)
    out = np.empty(len(p))
    for i in range(0, len(p), chunk):
        q = p[i:i + chunk, None, :]  # (c, 1, 2)
        s = np.clip(np.einsum("cij,ij->ci", q - a, ab) / L2, 0.0, 1.0)
        d = q - (a + s[..., None] * ab)
        out[i:i + chunk] = np.sqrt(np.min(np.einsum("cij,cij->ci", d, d), axis=1))
    return out
