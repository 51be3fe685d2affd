"""summary.json of a run: the task's metrics from the true path, plus what is needed to re-plot it.

Units: SI everywhere except fields ending in ``_mm``.  Fields consumed by
``cerebellum_lab.analysis.figures.plot_run``: ``task``, ``reaches`` (start, target, t_start, t_end,
max_deviation_mm, reach_time_s, reached) and ``contour_points``.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from cerebellum_lab.closed_loop import metrics
from cerebellum_lab.closed_loop.loop import LoopResult
from cerebellum_lab.closed_loop.tasks import ReachRecord, contour_curve
from cerebellum_lab.signal_filters import first_order_filter

_MM = 1000.0


def _reach_path(result: LoopResult, rec: ReachRecord) -> np.ndarray:
    """True positions from the start of the goal to its end (the end taken before any repositioning)."""
    path = result.x_true[rec.k_start:rec.k_end]
    if rec.x_end is not None:
        path = np.vstack([path, rec.x_end[None, :]])
    return path


def reach_entries(result: LoopResult, sequence: list[tuple[int, int]] | None = None) -> list[dict[str, Any]]:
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
            "max_deviation_mm": metrics.max_deviation(_reach_path(result, rec), rec.start, rec.target) * _MM,
            "reach_time_s": float(rec.t_end - rec.t_start),
            "reached": bool(rec.reached),
            "final_error_mm": float(np.linalg.norm(rec.x_end - rec.target)) * _MM,
        }
        if sequence is not None:
            e["target_index"], e["repetition"] = sequence[n]
        out.append(e)
    return out


def _mean(xs: list[float]) -> float | None:
    return float(np.mean(xs)) if xs else None


def reaching_metrics(result: LoopResult, sequence: list[tuple[int, int]] | None = None) -> dict[str, Any]:
    reaches = reach_entries(result, sequence)
    out: dict[str, Any] = {
        "reaches": reaches,
        "mean_max_deviation_mm": _mean([r["max_deviation_mm"] for r in reaches]),
        "std_max_deviation_mm": float(np.std([r["max_deviation_mm"] for r in reaches])) if reaches else None,
        "mean_reach_time_s": _mean([r["reach_time_s"] for r in reaches]),
        "success_rate": _mean([float(r["reached"]) for r in reaches]),
    }
    if sequence is not None:  # radial: learning curve over repetitions
        reps = sorted({r["repetition"] for r in reaches})
        out["per_repetition"] = [
            {"repetition": p,
             "mean_max_deviation_mm": _mean([r["max_deviation_mm"] for r in reaches if r["repetition"] == p]),
             "mean_reach_time_s": _mean([r["reach_time_s"] for r in reaches if r["repetition"] == p])}
            for p in reps
        ]
    return out


def contour_metrics(result: LoopResult, center: list[float], radius: float, filter_tau: float,
                    contour_pts: np.ndarray, dense: int = 4000) -> dict[str, Any]:
    curve = contour_curve(center, radius, np.linspace(0.0, 2.0 * np.pi, dense + 1))
    err = metrics.distance_to_polyline(result.x_true, curve)
    filt = first_order_filter(err, filter_tau, dt=result.dt)
    skipped = [i + 1 for i, r in enumerate(result.records) if not r.reached]
    last = result.records[-1] if result.records else None
    return {
        "max_error_mm": float(np.max(filt)) * _MM if len(filt) else None,
        "max_error_raw_mm": float(np.max(err)) * _MM if len(err) else None,
        "mean_error_mm": float(np.mean(err)) * _MM if len(err) else None,
        "completion_time_s": float(last.t_end) if last is not None and last.t_end is not None else None,
        "skipped_points": len(skipped),
        "skipped_indices": skipped,
        "filter_time_constant_s": float(filter_tau),
        "contour_points": contour_pts.tolist(),
        "point_times_s": [float(r.t_end - r.t_start) for r in result.records],
    }


def lesion_label(lesion: Any) -> str:
    """``none``, ``io``, …, ``gc_fraction=0.5``: the lesion as a summary records it."""
    if not lesion or lesion.get("kind", "none") == "none":
        return "none"
    return f"gc_fraction={float(lesion['fraction']):g}" if lesion["kind"] == "gc_fraction" else str(lesion["kind"])


def build_summary(cfg: Any, result: LoopResult, plan_meta: dict[str, Any], contour_pts: np.ndarray | None,
                  run_dir: str) -> dict[str, Any]:
    task = cfg["task"]
    s: dict[str, Any] = {
        "job": "servo",
        "task": task["name"],
        "controller": cfg["controller"]["name"],
        "cerebellum": cfg["controller"]["name"] == "dm_cb",  # figures draw with-CB paths green, as the paper
        "seed": int(cfg["seed"]),
        "lesion": lesion_label(cfg.get("lesion")),
        "camera_delay": int(cfg["robot"]["camera"]["delay_periods"]),
        "encoder_delay": int(cfg["robot"]["encoder"]["delay_periods"]),
        "control_period_s": float(cfg["robot"]["control_period"]),
        "speed_m_s": float(task["speed"]),
        "iterations": int(result.extra.get("iterations", len(result.t))),
        "simulated_time_s": float(result.extra.get("iterations", len(result.t)) * result.dt),
        "wall_time_s": float(result.wall_s),
        "marker_lost_periods": int(result.extra.get("marker_lost", 0)),
        "run_dir": run_dir,
    }
    if task["name"] == "contour":
        s.update(contour_metrics(result, list(task["center"]), float(task["radius"]),
                                 float(task["filter_time_constant"]), contour_pts))
    else:
        s.update(reaching_metrics(result, plan_meta.get("sequence")))
    return s


def describe(summary: dict[str, Any]) -> str:
    """The one-paragraph text printed at the end of a run."""
    head = (f"{summary['task']} task with {summary['controller']} (seed {summary['seed']}, camera delay "
            f"{summary['camera_delay']} x {summary['control_period_s'] * 1000:g} ms): ")
    if summary["task"] == "contour":
        body = (f"max filtered contour error {summary['max_error_mm']:.2f} mm (raw {summary['max_error_raw_mm']:.2f}"
                f" mm), completed in {summary['completion_time_s']:.1f} s with {summary['skipped_points']} of "
                f"{len(summary['contour_points'])} points skipped")
    else:
        n = len(summary["reaches"])
        body = (f"{n} reaches, mean max deviation {summary['mean_max_deviation_mm']:.2f} mm, mean reach time "
                f"{summary['mean_reach_time_s']:.1f} s, success rate {100 * summary['success_rate']:.0f} %")
    return (head + body + f"; {summary['simulated_time_s']:.1f} s simulated in {summary['wall_time_s']:.1f} s. "
            f"Run folder: {summary['run_dir']}")
