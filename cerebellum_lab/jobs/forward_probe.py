"""Is the cerebellum a forward model? Its prediction against the arm's true motion, on held-out states.

The cerebellum is meant to predict the motion a command causes, ẋ ≈ J(θ)·θ̇_cmd. The probe asks it
that question where it was not trained:

1. ``n_states`` joint states θ drawn over the task's workspace (points uniform in the task's disc,
   through the inverse kinematics), from a generator of their own;
2. at each, ``n_directions`` references ẋ_ref at the task speed in directions drawn uniformly (not
   the task's directions), the DM's command for each, θ̇ = DM(ẋ_ref, θ), and a random perturbation of
   relative size ``perturbation`` (Gaussian, per joint, scaled by |θ̇|), so that the command is not a
   function of ẋ_ref alone;
3. the truth ẋ = J(θ)·θ̇ from Pinocchio's Jacobian, the cerebellum's ẋ_cereb for (θ, θ̇, ẋ_ref), and
   the trivial predictor "ẋ = ẋ_ref".

Per task axis it reports the least-squares slope of the prediction on the truth (1 = the right
scale), the R² of that fit (the share of the truth's variance the prediction follows, whatever its
scale), and ``r2_identity`` = 1 − Σ(pred − true)²/Σ(true − mean)² (the prediction taken as it is).

The probe leaves the run untouched: the DM's and the cerebellum's network state and noise
generators are restored after it, so a run with a probe gives the same spikes as one without.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np

from cerebellum_lab.closed_loop.task_registry import task_family
from cerebellum_lab.control.cerebellum_babbling import draw_motor_commands, untouched
from cerebellum_lab.rng import named_rng


@dataclass(frozen=True)
class ProbeSettings:
    n_states: int
    n_directions: int
    perturbation: float  # relative size of the random change of the DM's command

    @classmethod
    def from_config(cls, c: Mapping[str, Any]) -> ProbeSettings:
        return cls(int(c["n_states"]), int(c["n_directions"]), float(c["perturbation"]))


@dataclass(frozen=True)
class ProbeSet:
    """The held-out questions and their true answers (SI units)."""

    theta: np.ndarray  # [K, m]
    theta_dot: np.ndarray  # [K, m] the perturbed DM commands
    x_dot_ref: np.ndarray  # [K, n]
    x_dot_true: np.ndarray  # [K, n] J(θ)·θ̇
    speed: float


def draw_probe(robot: Any, dm: Any, centre: np.ndarray, radius: float, speed: float, settings: ProbeSettings,
               seed: int, margin: float = 0.0) -> ProbeSet:
    """The probe's states, references, perturbed DM commands and true motions."""
    with untouched(dm.simulation, dm.noise_rng):
        drawn = draw_motor_commands(robot, lambda x, theta: dm.infer(x, theta)[0], centre, radius, speed,
                                    settings.n_states, settings.n_directions, settings.perturbation,
                                    named_rng(seed, "probe/forward_model"), margin)
    return ProbeSet(drawn.theta, drawn.theta_dot, drawn.x_dot_ref, drawn.x_dot_true, float(speed))


def fit(prediction: np.ndarray, truth: np.ndarray) -> dict[str, list[float]]:
    """Per axis: slope and R² of the least-squares line prediction ≈ a + b·truth, and r2_identity."""
    slopes, r2s, identity, rmse = [], [], [], []
    for j in range(truth.shape[1]):
        x, y = truth[:, j], prediction[:, j]
        sxx = float(np.sum((x - x.mean()) ** 2))
        syy = float(np.sum((y - y.mean()) ** 2))
        sxy = float(np.sum((x - x.mean()) * (y - y.mean())))
        slopes.append(sxy / sxx if sxx > 0 else 0.0)
        r2s.append(sxy * sxy / (sxx * syy) if sxx > 0 and syy > 0 else 0.0)
        identity.append(1.0 - float(np.sum((y - x) ** 2)) / sxx if sxx > 0 else 0.0)
        rmse.append(1000.0 * float(np.sqrt(np.mean((y - x) ** 2))))
    return {"slope": slopes, "r2": r2s, "r2_identity": identity, "rmse_mm_s": rmse}


def cerebellum_predictions(cb: Any, probe: ProbeSet) -> np.ndarray:
    """ẋ_cereb (m/s) for every probe question; the cerebellum's state is restored afterwards."""
    v = probe.speed
    out = np.empty_like(probe.x_dot_true)
    snapshot = cb.snapshot()
    try:
        for k in range(len(out)):
            out[k] = cb.predict(probe.theta[k], probe.theta_dot[k] / v, probe.x_dot_ref[k] / v)[0] * v
    finally:
        cb.restore(snapshot)
    return out


def probe_cerebellum(cb: Any, probe: ProbeSet) -> dict[str, list[float]]:
    return fit(cerebellum_predictions(cb, probe), probe.x_dot_true)


def probe_reference_only(probe: ProbeSet) -> dict[str, list[float]]:
    """The trivial predictor ẋ = ẋ_ref: what a cerebellum must beat to know more than the reference."""
    return fit(probe.x_dot_ref, probe.x_dot_true)


def probe_region(task: Mapping[str, Any]) -> tuple[np.ndarray, float]:
    """The disc (a ball in 3-D) of the task's workspace: the star's or the contour's centre and radius, or the
    random reaches' region (the start and 15 cm when the task sets none)."""
    if task_family(task["name"]) in ("radial", "contour"):
        return np.asarray(task["center"], float), float(task["radius"])
    region = task.get("region") or {}
    if region.get("center") is not None and region.get("radius") is not None:
        return np.asarray(region["center"], float), float(region["radius"])
    return np.asarray(task["start"], float), 0.15


__all__ = ["ProbeSet", "ProbeSettings", "draw_probe", "fit", "probe_cerebellum", "probe_reference_only",
           "probe_region", "cerebellum_predictions"]
