"""The paper's figures for a run of the spatial arm (``experiment=paper3d/*``, issue 27), drawn from its folder.

The planar figures (:mod:`~cerebellum_lab.analysis.paper_figures`) draw paths in the camera's plane; here the paths
are the world's x, y, z. Each figure pairs the 3-D paths without and with the cerebellum with the deviation per
axis of every condition, so that where a reach strays (the stereo rig's depth y, or the vertical) can be read off.
The learning figures (prediction error per cycle, DCN rasters) are the planar ones, which take any task dimension.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np
from matplotlib.figure import Figure

from cerebellum_lab.analysis import figures as fg
from cerebellum_lab.analysis.paper_runs import (
    PaperRunError,
    RunPath,
    comparison_reaches,
    paper_summary,
    phase_log,
    phase_summary,
    run_label,
    save_figure,
)
from cerebellum_lab.storage.run_dir import LOG
from cerebellum_lab.task_measures import contour_error_3d, dense_curve_3d

#: The conditions whose per-axis deviation a figure compares, with their legend and colour.
CONDITIONS = (("without_cb", "without CB", fg.COLOR_WITHOUT_CB), ("with_cb", "with CB", fg.COLOR_WITH_CB),
              ("untrained_cb", "untrained CB, held-out", fg.COLOR_UNTRAINED_CB),
              ("trained_cb", "trained CB, held-out", fg.COLOR_TRAINED_CB),
              ("without_cb_held_out", "without CB, held-out", "0.5"))
AXES = ("x", "y (depth)", "z")


def world_paths(log: Mapping[str, Mapping[str, np.ndarray]], reaches: Sequence[Mapping[str, Any]]) -> list[np.ndarray]:
    """The true end-effector's world x, y, z [K, 3] (m) between each reach's ``t_start`` and ``t_end``."""
    if "xyz" not in log.get("/ee/true", {}):
        raise PaperRunError("the run log has no /ee/true path")
    t, xyz = log["/ee/true"]["t"], log["/ee/true"]["xyz"]
    return [xyz[(t >= float(r["t_start"]) - 1e-9) & (t <= float(r["t_end"]) + 1e-9)] for r in reaches]


def mean_deviation_per_axis(paths: Sequence[np.ndarray], reaches: Sequence[Mapping[str, Any]]) -> np.ndarray:
    """The mean over reaches of each reach's largest deviation from its straight segment, per axis (mm)."""
    rows = [fg.deviation_per_axis(p, np.asarray(r["start"], float), np.asarray(r["target"], float))
            for p, r in zip(paths, reaches, strict=True)]
    return np.mean(rows, axis=0) * 1000.0 if rows else np.zeros(3)


def _held_out_phases(run: RunPath, summary: Mapping[str, Any]) -> list[tuple[str, str, str]]:
    """The conditions of :data:`CONDITIONS` the run has a log of."""
    return [c for c in CONDITIONS if summary.get(c[0]) and (Path(run) / c[0] / LOG).is_file()]


def _axis_bars(ax: Any, values: dict[str, tuple[np.ndarray, str]], ylabel: str, title: str) -> None:
    """Grouped bars: one group per task axis, one bar per condition."""
    width = 0.8 / max(1, len(values))
    for k, (label, (per_axis, color)) in enumerate(values.items()):
        ax.bar(np.arange(3) + (k - (len(values) - 1) / 2) * width, per_axis, width=width, color=color, label=label)
    ax.set_xticks(np.arange(3), AXES)
    ax.set(ylabel=ylabel, title=title)
    ax.legend(fontsize="small")
    ax.grid(True, axis="y", alpha=0.3)


def reach_comparison_3d(run: RunPath, save_to: RunPath | None = None) -> Figure:
    """(a) the reaches without and (b) with the cerebellum in 3-D against their straight segments, and (c) the
    mean largest deviation per axis of every condition (the held-out ones on their own targets). Radial runs
    are judged on the DM alone's first repetition and the CB's last round, as ``summary.with_cb`` is."""
    summary = paper_summary(run)
    if summary.get("task") not in ("random3d", "radial3d"):
        raise PaperRunError(f"{run}: reach_comparison_3d needs a 3-D reaching run, not {summary.get('task')!r}")
    fig = Figure(figsize=(15.0, 4.8), layout="constrained")
    selected = comparison_reaches(run, summary)
    for n, (phase, label, color) in enumerate(CONDITIONS[:2]):
        reaches = selected[phase]
        dev = (summary.get(phase) or {}).get("mean_max_deviation_mm")
        title = f"({chr(ord('a') + n)}) {label}" + ("" if dev is None else f": mean max dev. {dev:.1f} mm")
        fg.draw_reaches_3d(fig.add_subplot(1, 3, n + 1, projection="3d"), world_paths(phase_log(run, phase), reaches),
                           [r["start"] for r in reaches], [r["target"] for r in reaches], label, color, title)
    bars: dict[str, tuple[np.ndarray, str]] = {}
    for phase, label, color in _held_out_phases(run, summary):
        reaches = selected.get(phase) or phase_summary(run, phase)["reaches"]
        bars[label] = (mean_deviation_per_axis(world_paths(phase_log(run, phase), reaches), reaches), color)
    _axis_bars(fig.add_subplot(1, 3, 3), bars, "mean max deviation per axis [mm]", "(c) where the reaches stray")
    kind = "Random target reaching" if summary.get("task") == "random3d" else "Radial reaching (last round)"
    fig.suptitle(f"{kind} in 3-D — {run_label(run, summary)}")
    return save_figure(fig, save_to)


def contour_comparison_3d(run: RunPath, save_to: RunPath | None = None) -> Figure:
    """The tilted ∞ (a) without and (b) with the cerebellum in 3-D, and (c) the contour error over time of every
    condition, filtered with the run's own first-order filter (the paper's Fig. 7, off the plane)."""
    summary = paper_summary(run)
    if summary.get("task") != "contour3d":
        raise PaperRunError(f"{run}: contour_comparison_3d needs a contour3d run, not {summary.get('task')!r}")
    fig = Figure(figsize=(15.0, 4.8), layout="constrained")
    error_ax = fig.add_subplot(1, 3, 3)
    for n, (phase, label, color) in enumerate(_held_out_phases(run, summary)):
        s, log = phase_summary(run, phase), phase_log(run, phase)
        t, xyz = log["/ee/true"]["t"], log["/ee/true"]["xyz"]
        center, radius, tilt = s["contour_center"], float(s["contour_radius"]), float(s["contour_tilt_deg"])
        if n < 2:
            fg.plot_contour_3d(xyz, s["contour_points"], dense_curve_3d(center, radius, tilt), label=label,
                               color=color, ax=fig.add_subplot(1, 3, n + 1, projection="3d"),
                               title=f"({chr(ord('a') + n)}) {label}: {s.get('skipped_points', '?')} points skipped")
        m = summary.get(phase) or {}
        text = label + ("" if m.get("max_error_mm") is None else f" (max {m['max_error_mm']:.1f} mm)")
        fg.plot_error_over_time(t - (t[0] if t.size else 0.0), contour_error_3d(xyz, center, radius, tilt) * 1000.0,
                                label=text, ax=error_ax, color=color, smooth_tau_s=float(s["filter_time_constant_s"]),
                                title="(c) contour error in 3-D")
    fig.suptitle(f"Contour following off the plane — {run_label(run, summary)}")
    return save_figure(fig, save_to)


__all__ = ["contour_comparison_3d", "mean_deviation_per_axis", "reach_comparison_3d", "world_paths"]
