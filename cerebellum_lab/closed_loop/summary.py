"""summary.json of a run: the task's metrics from the true path, plus what is needed to re-plot it.

Units: SI everywhere except fields ending in ``_mm``.  The fields every run has are here; the task's own
(its metrics) come from its class in the registry (``task_registry``: ``Task.metrics``).  Fields consumed
by ``cerebellum_lab.analysis.figures.plot_run``: ``task``, ``reaches`` (start, target, t_start, t_end,
max_deviation_mm, reach_time_s, reached), and for the contour ``contour_points``, ``contour_center``,
``contour_radius`` and ``filter_time_constant_s``.
"""

from __future__ import annotations

from typing import Any

from cerebellum_lab.closed_loop.plan import TaskPlan
from cerebellum_lab.closed_loop.results import LoopResult
from cerebellum_lab.closed_loop.task_registry import get_task


def lesion_label(lesion: Any) -> str:
    """``none``, ``io``, …, ``gc_fraction=0.5``: the lesion as a summary records it."""
    if not lesion or lesion.get("kind", "none") == "none":
        return "none"
    return f"gc_fraction={float(lesion['fraction']):g}" if lesion["kind"] == "gc_fraction" else str(lesion["kind"])


def _dm_network(controller: Any) -> str | None:
    """The DM's network name (``differential_map``: the paper's; ``dm_conjunctive``: the better map), or
    None for a controller without a DM."""
    dm = {"dm_cb": controller.get("dm"), "dm": controller}.get(controller.get("name"))
    network = (dm or {}).get("network") or {}
    return str(network["name"]) if "name" in network else None


def build_summary(cfg: Any, result: LoopResult, plan: TaskPlan, run_dir: str) -> dict[str, Any]:
    task = cfg["task"]
    s: dict[str, Any] = {
        "job": "servo",
        "task": task["name"],
        "controller": cfg["controller"]["name"],
        "cerebellum": cfg["controller"]["name"] == "dm_cb",  # figures draw with-CB paths green, as the paper
        # which map a DM controller is (controller=dm and dm_paper share the name dm): its network's name
        "dm_network": _dm_network(cfg["controller"]),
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
    s.update(get_task(task["name"]).metrics(task, result, plan))
    return s


def describe(summary: dict[str, Any]) -> str:
    """The one-paragraph text printed at the end of a run."""
    head = (f"{summary['task']} task with {summary['controller']} (seed {summary['seed']}, camera delay "
            f"{summary['camera_delay']} x {summary['control_period_s'] * 1000:g} ms): ")
    body = get_task(summary["task"]).describe(summary)
    return (head + body + f"; {summary['simulated_time_s']:.1f} s simulated in {summary['wall_time_s']:.1f} s. "
            f"Run folder: {summary['run_dir']}")
