"""The paper's first-order filter, in one place for the metric and the figure that shows it."""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike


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
