"""How good is a differential map? Grade it against Pinocchio's exact inverse on a grid.

The measure itself; the commands that use it are ``cerebellum-lab-grade-dm``
(:mod:`cerebellum_lab.apps.grade_dm`: one checkpoint, or ``--curve``: the learning curves of
:mod:`cerebellum_lab.jobs.dm_curve`) and ``job: dm_babbling``.

For every joint configuration θ of a grid over the joint range and every direction of a fan of unit
directions u, the DM is asked for θ̇_DM = DM(v·u, θ). The task-space velocity that command really
produces, ẋ_DM = J(θ)·θ̇_DM, is compared with the requested v·u (equivalently θ̇_DM with the exact
J⁻¹(θ)·v·u):

- direction error: the angle between ẋ_DM and u, in degrees (180° when the DM commands nothing);
- magnitude ratio: ‖ẋ_DM‖ / v.

The summary gives the mean, median and 90th percentile over the grid, the magnitude ratio (median,
interquartile range, mean), the fraction of silent answers, and per grid point the mean direction error,
drawn as a heat map over the workspace (x, y) — the paper notes that some regions of its DM are worse
than others.

By default the grid spans the robot's whole joint range, limits included (for the UR3 the paper's
shoulder [−110°, −30°] and elbow [60°, 150°]): ``margin_deg`` > 0 keeps it that far inside. A grade
is over any ``command(ẋ, θ) → θ̇`` callable, so the exact inverse (error 0) and deliberately wrong
maps grade with the same code as the spiking DM (``tests/control/test_dm_grade.py``).
"""

from __future__ import annotations

import itertools
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from cerebellum_lab.control.differential_map import DifferentialMap


@dataclass(frozen=True)
class GradeResult:
    theta: np.ndarray  # [G, n] grid of joint configurations
    position: np.ndarray  # [G, 2] marker position at each (m)
    direction_error_deg: np.ndarray  # [G, D]
    magnitude_ratio: np.ndarray  # [G, D]
    settings: Mapping[str, Any] = field(default_factory=dict)  # how it was graded (grid, range, speed)

    def summary(self) -> dict[str, Any]:
        errors = self.direction_error_deg
        answered = self.magnitude_ratio > 0
        ratios = self.magnitude_ratio[answered]
        summary = {
            "grid_points": int(errors.shape[0]),
            "directions": int(errors.shape[1]),
            "direction_error_mean_deg": float(errors.mean()),
            "direction_error_median_deg": float(np.median(errors)),
            "direction_error_p90_deg": float(np.percentile(errors, 90)),
            "magnitude_ratio_median": float(np.median(ratios)) if answered.any() else 0.0,
            "magnitude_ratio_iqr": [float(np.percentile(ratios, q)) for q in (25, 75)]
            if answered.any() else [0.0, 0.0],
            "magnitude_ratio_mean": float(ratios.mean()) if answered.any() else 0.0,
            "silent_fraction": float(1.0 - answered.mean()),
        }
        if self.settings:
            summary["settings"] = dict(self.settings)
        return summary

    def per_point(self) -> dict[str, list]:
        """Per grid point: joint angles (°), marker position (m), mean direction error, median ratio."""
        return {
            "theta_deg": np.round(np.degrees(self.theta), 6).tolist(),
            "position_m": np.round(self.position, 6).tolist(),
            "direction_error_mean_deg": np.round(self.direction_error_deg.mean(axis=1), 4).tolist(),
            "magnitude_ratio_median": np.round(np.median(self.magnitude_ratio, axis=1), 4).tolist(),
        }


def joint_grid(lower: np.ndarray, upper: np.ndarray, n: int, margin: float) -> np.ndarray:
    """An n × … × n grid over the joint box (one axis per joint, the last varying fastest), ``margin`` rad
    inside its limits (0: the limits included)."""
    axes = [np.linspace(lo + margin, hi - margin, n) for lo, hi in zip(lower, upper, strict=True)]
    return np.array(list(itertools.product(*axes)))


#: The grade's defaults, shared by ``cerebellum-lab-grade-dm``, ``--curve`` and ``job: dm_babbling``
#: (configs/experiment/dm_babbling.yaml): 9 × 9 postures over the whole joint range (10° apart on the
#: UR3's shoulder, 11.25° on its elbow) × 8 directions at the DM's reference speed.
GRID = 9
DIRECTIONS = 8
SPEED = 0.05
MARGIN_DEG = 0.0


def grade_map(
    command: Callable[[np.ndarray, np.ndarray], np.ndarray],
    jacobian: Callable[[np.ndarray], np.ndarray],
    fk: Callable[[np.ndarray], np.ndarray],
    theta_grid: np.ndarray,
    n_directions: int = 8,
    speed: float = 0.05,
) -> GradeResult:
    """Grade ``command(ẋ, θ) → θ̇`` against the exact Jacobian at every grid point and direction."""
    angles = 2.0 * np.pi * np.arange(n_directions) / n_directions
    directions = np.stack([np.cos(angles), np.sin(angles)], axis=1)
    errors = np.empty((len(theta_grid), n_directions))
    ratios = np.empty((len(theta_grid), n_directions))
    positions = np.empty((len(theta_grid), 2))
    for g, theta in enumerate(theta_grid):
        J = jacobian(theta)
        positions[g] = fk(theta)
        for k, u in enumerate(directions):
            produced = J @ np.asarray(command(speed * u, theta), dtype=np.float64)
            norm = float(np.linalg.norm(produced))
            ratios[g, k] = norm / speed
            if norm == 0.0:
                errors[g, k] = 180.0
            else:
                errors[g, k] = float(np.degrees(np.arccos(np.clip(produced @ u / norm, -1.0, 1.0))))
    return GradeResult(np.asarray(theta_grid, float), positions, errors, ratios)


def grade_range(command: Callable[[np.ndarray, np.ndarray], np.ndarray], robot: Any, grid_n: int = GRID,
                directions: int = DIRECTIONS, speed: float = SPEED, margin_deg: float = MARGIN_DEG) -> GradeResult:
    """Grade ``command`` on a grid of ``grid_n`` points per joint over ``robot``'s joint range (``margin_deg``
    inside): ``grid_n``^joints postures."""
    grid = joint_grid(robot.lower, robot.upper, grid_n, np.radians(margin_deg))
    result = grade_map(command, robot.jacobian, robot.fk, grid, directions, speed)
    settings = {"grid": int(grid_n), "directions": int(directions), "speed_m_s": float(speed),
                "margin_deg": float(margin_deg),
                "joint_range_deg": [[round(float(np.degrees(lo)), 6), round(float(np.degrees(hi)), 6)]
                                    for lo, hi in zip(robot.lower, robot.upper, strict=True)]}
    return GradeResult(result.theta, result.position, result.direction_error_deg, result.magnitude_ratio, settings)


def _grid_shape(theta: np.ndarray) -> tuple[int, int] | None:
    """(n1, n2) when ``theta`` is a full product grid in :func:`joint_grid`'s order, else None."""
    n1, n2 = len(np.unique(theta[:, 0])), len(np.unique(theta[:, 1]))
    if n1 * n2 != len(theta) or n1 < 2 or n2 < 2:
        return None
    return n1, n2


def _corners(centres: np.ndarray) -> np.ndarray:
    """The (n1 + 1) × (n2 + 1) corners of the cells around an n1 × n2 grid of (curvilinear) centres: each
    the mean of the four centres around it, the grid extended by one row and column each side linearly."""
    padded = np.pad(centres, 1, mode="edge").astype(float)
    padded[0, :], padded[-1, :] = 2 * padded[1, :] - padded[2, :], 2 * padded[-2, :] - padded[-3, :]
    padded[:, 0], padded[:, -1] = 2 * padded[:, 1] - padded[:, 2], 2 * padded[:, -2] - padded[:, -3]
    return 0.25 * (padded[:-1, :-1] + padded[1:, :-1] + padded[:-1, 1:] + padded[1:, 1:])


def _workspace_map(figure: Any, ax: Any, result: GradeResult, values: np.ndarray, label: str, title: str,
                   cmap: str, vmin: float, vmax: float) -> None:
    """``values`` per grid point over the workspace: cells of the joint grid drawn where the arm puts them."""
    shape = _grid_shape(result.theta)
    x, y = result.position[:, 0] * 1e3, result.position[:, 1] * 1e3
    if shape is None:
        drawn = ax.scatter(x, y, c=values, cmap=cmap, s=90, marker="s", vmin=vmin, vmax=vmax)
    else:  # the joint grid's cells are quadrilaterals in the workspace: one colour each, none interpolated
        drawn = ax.pcolormesh(_corners(x.reshape(shape)), _corners(y.reshape(shape)), values.reshape(shape),
                              shading="flat", cmap=cmap, vmin=vmin, vmax=vmax)
        ax.plot(x, y, ".", color="0.3", ms=2)
    figure.colorbar(drawn, ax=ax, label=label)
    ax.set(xlabel="x (mm)", ylabel="y (mm)", title=title, aspect="equal")


def plot_grade(result: GradeResult, title: str, save_to: str | Path | None = None):
    """Heat maps of the mean direction error and the magnitude ratio over the workspace, and the errors'
    distribution."""
    from matplotlib.figure import Figure

    figure = Figure(figsize=(14, 4.6))
    ax_map, ax_ratio, ax_hist = figure.subplots(1, 3, gridspec_kw={"width_ratios": [1.2, 1.2, 1]})
    mean_error = result.direction_error_deg.mean(axis=1)
    # on the histogram's axis, 0–180°: a posture whose mean error is 150° must not look like one of 90°
    _workspace_map(figure, ax_map, result, mean_error, "mean direction error over the directions (°)",
                   "direction error", "viridis_r", 0.0, 180.0)
    ratio = np.median(result.magnitude_ratio, axis=1)
    _workspace_map(figure, ax_ratio, result, ratio, "median ‖ẋ_DM‖ / ‖ẋ_ref‖", "magnitude ratio", "coolwarm",
                   0.0, 2.0)
    ax_hist.hist(result.direction_error_deg.ravel(), bins=36, range=(0, 180), color="tab:blue")
    summary = result.summary()
    ax_hist.axvline(summary["direction_error_median_deg"], color="k", ls="--",
                    label=f"median {summary['direction_error_median_deg']:.1f}°")
    ax_hist.set(xlabel="direction error (°)", ylabel="count", title="all grid points × directions")
    ax_hist.legend()
    figure.suptitle(title)
    figure.tight_layout()
    if save_to is not None:
        figure.savefig(save_to, dpi=150)
    return figure


def grade_weights(network: Any, coding: Any, weights: np.ndarray, robot: Any, seed: int, grid_n: int = GRID,
                  directions: int = DIRECTIONS, speed: float = SPEED, margin_deg: float = MARGIN_DEG) -> GradeResult:
    """Grade the map with ``weights`` in a fresh DM (the training run is left untouched)."""
    dm = DifferentialMap(network, coding, seed)
    dm.simulation.set_weights(weights)
    return grade_range(lambda x_dot, theta: dm.infer(x_dot, theta)[0], robot, grid_n, directions, speed, margin_deg)


#: The most probes one grade makes (grid^joints × directions); the default 9² × 8 is 648 on the UR3, 9³ × 8 = 5832
#: on a 3-joint arm.
MAX_PROBES = 100_000
