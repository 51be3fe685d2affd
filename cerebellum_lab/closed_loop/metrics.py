"""Task metrics from the true end-effector path (never the delayed, noisy camera).

Reaching: per reach, the maximum distance of the path from the straight *segment* start→target (a
path that overshoots past the target is off the desired path too, so the segment, not the infinite
line, is the reference) and the reach time (start until the supervisor saw the target reached); every
reaching task (random, radial, or a new one) reports them with :func:`reaching_metrics`.
Contour: the distance to the closest point of the continuous ∞ curve (``cerebellum_lab.task_measures``, the
one home of that measure), its maximum after the paper's first-order filter, the completion time and
the skipped points (``closed_loop.contour_task``).
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np

from cerebellum_lab.closed_loop.plan import ReachRecord
from cerebellum_lab.task_measures import distance_to_polyline, offsets_from_segment

if TYPE_CHECKING:
    from cerebellum_lab.closed_loop.results import LoopResult

_MM = 1000.0


def distance_to_segment(points: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Euclidean distance of each row of ``points`` (K, m) from the segment a–b."""
    return np.linalg.norm(offsets_from_segment(points, a, b), axis=1)


def max_deviation(path: np.ndarray, start: np.ndarray, target: np.ndarray) -> float:
    return float(np.max(distance_to_segment(path, start, target))) if len(path) else 0.0


def reach_path(result: LoopResult, rec: ReachRecord) -> np.ndarray:
    """True positions from the start of the goal to its end (the end taken before any repositioning)."""
    path = result.x_true[rec.k_start:rec.k_end]
    if rec.x_end is not None:
        path = np.vstack([path, rec.x_end[None, :]])
    return path


def reach_entries(result: LoopResult, sequence: list[tuple[int, int]] | None = None) -> list[dict[str, Any]]:
    """One summary entry per measured reach; ``sequence`` (radial) adds each one's target and repetition."""
    out = []
    measured = [r for r in result.records if r.measured]
    for n, rec in enumerate(measured):
        e: dict[str, Any] = {
            "index": n,
            "label": rec.label,
            "start": rec.start.tolist(),
            "target": rec.target.tolist(),
            "t_start": rec.t_start,
            "t_end": rec.t_end,
            "max_deviation_mm": max_deviation(reach_path(result, rec), rec.start, rec.target) * _MM,
            "reach_time_s": float(rec.t_end - rec.t_start),
            "reached": bool(rec.reached),
            "final_error_mm": float(np.linalg.norm(rec.x_end - rec.target)) * _MM,
        }
        if sequence is not None:
            e["target_index"], e["repetition"] = sequence[n]
        out.append(e)
    return out


def mean_or_none(xs: list[float]) -> float | None:
    return float(np.mean(xs)) if xs else None


def reaching_metrics(result: LoopResult, sequence: list[tuple[int, int]] | None = None) -> dict[str, Any]:
    """The reaches and their means; with a radial ``sequence``, the learning curve over repetitions."""
    reaches = reach_entries(result, sequence)
    out: dict[str, Any] = {
        "reaches": reaches,
        "mean_max_deviation_mm": mean_or_none([r["max_deviation_mm"] for r in reaches]),
        "std_max_deviation_mm": float(np.std([r["max_deviation_mm"] for r in reaches])) if reaches else None,
        "mean_reach_time_s": mean_or_none([r["reach_time_s"] for r in reaches]),
        "success_rate": mean_or_none([float(r["reached"]) for r in reaches]),
    }
    if sequence is not None:  # radial: learning curve over repetitions
        reps = sorted({r["repetition"] for r in reaches})
        out["per_repetition"] = [
            {"repetition": p,
             "mean_max_deviation_mm": mean_or_none([r["max_deviation_mm"] for r in reaches if r["repetition"] == p]),
             "mean_reach_time_s": mean_or_none([r["reach_time_s"] for r in reaches if r["repetition"] == p])}
            for p in reps
        ]
    return out


__all__ = ["distance_to_polyline", "distance_to_segment", "max_deviation", "mean_or_none", "reach_entries",
           "reach_path", "reaching_metrics"]
