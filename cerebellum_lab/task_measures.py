"""What the tasks measure, in one place for the summaries and the figures: the ∞ contour of the contour task
(paper Fig. 7) and the one measure of how far a path is from it, and the paper's first-order filter.

x = c_x ± 0.5·R·sin 2γ, y = c_y + R·cos γ.  The contour error is the distance of each true position from
the *continuous* curve, sampled densely (:data:`DENSE_SAMPLES` segments, within 0.05 µm of it): the
default task's 80 target points are 5.3 mm apart on average (7.8 mm at most), and the chords between them
pass up to 0.11 mm from the curve, a tenth of a good run's error.

The measures live here, in a module that imports nothing of the project, because both sides need them:
the run's summary (``closed_loop.contour_task``: ``max_error_mm`` and the rest) and the figures that
draw the error over time (``analysis.figures``, ``analysis.paper_figures``), which may not import the
closed loop.  One function each, so that a figure never shows an error the summary did not measure.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from numpy.typing import ArrayLike

#: Segments of the polyline that stands for the continuous curve (the summary's measure since the start).
DENSE_SAMPLES = 4000


def contour_curve(center: Sequence[float], radius: float, gamma: np.ndarray, mirror: bool = False) -> np.ndarray:
    """x = cx ± 0.5 R sin 2γ, y = cy + R cos γ. The mirror image (x ↦ 2cx − x, the minus sign) is the same
    curve traversed the other way round: every segment is followed in the opposite direction, so a
    controller trained on one is tested on motions it never made, over the same path."""
    c = np.asarray(center, float)
    sign = -1.0 if mirror else 1.0
    return np.stack([c[0] + sign * 0.5 * radius * np.sin(2.0 * gamma), c[1] + radius * np.cos(gamma)], axis=1)


def contour_points(center: Sequence[float], radius: float, n_points: int, include_start: bool = False,
                   mirror: bool = False) -> np.ndarray:
    """Points of the ∞ contour at γ_k = 2πk/n (k = 1..n, or 0..n with the start)."""
    k = np.arange(0 if include_start else 1, n_points + 1)
    return contour_curve(center, radius, 2.0 * np.pi * k / n_points, mirror)


def offsets_from_segment(points: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Each row of ``points`` (K, m) less its closest point of the segment a–b: the reach metrics take its norm,
    the 3-D figure its components per axis."""
    p = np.atleast_2d(np.asarray(points, float))
    a = np.asarray(a, float)
    ab = np.asarray(b, float) - a
    L2 = float(ab @ ab)
    s = np.zeros(len(p)) if L2 == 0 else np.clip((p - a) @ ab / L2, 0.0, 1.0)
    return p - (a + s[:, None] * ab)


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


def dense_curve(center: Sequence[float], radius: float, samples: int = DENSE_SAMPLES) -> np.ndarray:
    """The closed polyline [samples + 1, 2] that stands for the continuous curve (what a figure draws too)."""
    return contour_curve(center, radius, np.linspace(0.0, 2.0 * np.pi, samples + 1))


def contour_curve_3d(center: Sequence[float], radius: float, gamma: np.ndarray, tilt_deg: float,
                     mirror: bool = False) -> np.ndarray:
    """The ∞ of :func:`contour_curve` on a tilted plane of the world (``task=contour3d``): its first coordinate
    along world x, its second along v = (0, sin t, cos t), the vertical turned by t = ``tilt_deg`` toward the
    camera's depth y. At t = 0 it is the paper's ∞ in the planar arm's x–z plane; tilted, every point but the
    crossing leaves that plane by up to R·sin t in depth."""
    c = np.asarray(center, float)
    planar = contour_curve((0.0, 0.0), radius, gamma, mirror)
    t = np.radians(float(tilt_deg))
    u, v = np.array([1.0, 0.0, 0.0]), np.array([0.0, np.sin(t), np.cos(t)])
    return c + planar[:, :1] * u + planar[:, 1:2] * v


def contour_points_3d(center: Sequence[float], radius: float, n_points: int, tilt_deg: float,
                      include_start: bool = False, mirror: bool = False) -> np.ndarray:
    """Points of the tilted ∞ at γ_k = 2πk/n (k = 1..n, or 0..n with the start), as :func:`contour_points`."""
    k = np.arange(0 if include_start else 1, n_points + 1)
    return contour_curve_3d(center, radius, 2.0 * np.pi * k / n_points, tilt_deg, mirror)


def dense_curve_3d(center: Sequence[float], radius: float, tilt_deg: float,
                   samples: int = DENSE_SAMPLES) -> np.ndarray:
    """The closed polyline [samples + 1, 3] that stands for the tilted ∞ (:func:`dense_curve` in 3-D)."""
    return contour_curve_3d(center, radius, np.linspace(0.0, 2.0 * np.pi, samples + 1), tilt_deg)


def contour_error_3d(points: np.ndarray, center: Sequence[float], radius: float, tilt_deg: float,
                     samples: int = DENSE_SAMPLES) -> np.ndarray:
    """The contour error [m] in 3-D: the distance of each point [K, 3] from the tilted ∞ (as :func:`contour_error`)."""
    return distance_to_polyline(points, dense_curve_3d(center, radius, tilt_deg, samples))


def contour_error(points: np.ndarray, center: Sequence[float], radius: float,
                  samples: int = DENSE_SAMPLES) -> np.ndarray:
    """The contour error [m]: distance of each point [K, 2] from the ∞ curve of ``center`` and ``radius``.

    No ``mirror``: the mirror image is the same set of points (γ ↦ −γ), so the distance is the same."""
    return distance_to_polyline(points, dense_curve(center, radius, samples))


def first_order_filter(x: ArrayLike, tau: float, dt: float | None = None, t: ArrayLike | None = None) -> np.ndarray:
    """y' = (x − y)/τ, sampled exactly for a piecewise-constant input: y_k = y_{k−1} + α_k (x_k − y_{k−1}).

    α_k = 1 − exp(−Δt_k/τ) with Δt_k = ``dt`` (even sampling, the metric) or ``t[k] − t[k−1]`` (uneven
    sampling, a log's time stamps); y_0 = x_0. τ ≤ 0 returns x. The paper shows the contour error
    "after filtering by a first order filter".
    """
    x = np.asarray(x, float)
    if tau <= 0 or len(x) == 0:
        return x.copy()
    if (dt is None) == (t is None):
        raise TypeError("give the sampling as dt (even) or t (the time stamps), not both")
    if dt is not None:
        alpha = np.full(max(len(x) - 1, 0), 1.0 - np.exp(-dt / tau))
    else:
        alpha = 1.0 - np.exp(-np.diff(np.asarray(t, float)) / tau)
    y = np.empty_like(x)
    y[0] = x[0]
    for k in range(1, len(x)):
        y[k] = y[k - 1] + alpha[k - 1] * (x[k] - y[k - 1])
    return y
