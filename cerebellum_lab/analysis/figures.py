"""Paper-style figures, drawn from arrays or from a run folder on disk.

Every plot function takes positions in metres, draws in millimetres with equal aspect, accepts an
existing ``ax`` (to overlay conditions or build multi-panel figures) and an optional ``save_to``
path for a PNG (dpi 150); it returns the :class:`~matplotlib.figure.Figure`.

Figures are built with the object-oriented API (``matplotlib.figure.Figure``, rendered by Agg)
rather than ``pyplot``: no global backend switch, nothing kept alive in pyplot's figure registry
during long sweeps, and the same code works headless, in the CLI report and in notebooks.

Layout of this module: small private helpers (axes, saving, unit conversion) → one public
function per figure kind → :func:`plot_run`, which dispatches on a run's task. A new figure is a
new function plus, if a run should produce it, one line in :data:`_RUN_PLOTTERS`.
"""

from __future__ import annotations

import json
from collections.abc import Callable, Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np
from matplotlib.axes import Axes
from matplotlib.figure import Figure
from matplotlib.transforms import Bbox, blended_transform_factory
from numpy.typing import ArrayLike

from cerebellum_lab.errors import FileFormatError
from cerebellum_lab.recording import read_run
from cerebellum_lab.storage.run_dir import CONFIG
from cerebellum_lab.task_measures import (
    contour_error,
    contour_error_3d,
    dense_curve,
    dense_curve_3d,
    first_order_filter,
    offsets_from_segment,
)

#: The paper's colours: red without, green with the cerebellum.
COLOR_WITHOUT_CB = "tab:red"
COLOR_WITH_CB = "tab:green"
COLOR_UNTRAINED_CB = "tab:blue"   # the held-out conditions of a paper run: a cerebellum that never learnt
COLOR_TRAINED_CB = "tab:purple"   # … and the one training left, frozen
REFERENCE_STYLE: dict[str, Any] = {"color": "0.35", "linestyle": "--", "linewidth": 0.9}
DPI = 150

# --- helpers ---------------------------------------------------------------------------------------


def _axes(ax: Axes | None, figsize: tuple[float, float] = (5.0, 5.0)) -> tuple[Figure, Axes]:
    if ax is not None:
        return ax.figure, ax  # type: ignore[return-value]
    fig = Figure(figsize=figsize, layout="constrained")
    return fig, fig.add_subplot()


def _save(fig: Figure, save_to: str | Path | None) -> Figure:
    if save_to is not None:
        save_to = Path(save_to)
        save_to.parent.mkdir(parents=True, exist_ok=True)
        fig.savefig(save_to, dpi=DPI)
    return fig


def _mm(xy: ArrayLike) -> np.ndarray:
    """Metres → millimetres, keeping only x and y (positions may carry z)."""
    a = np.asarray(xy, dtype=float)
    return a[..., :2] * 1000.0


def _plane_axes(ax: Axes, title: str | None) -> None:
    ax.set_xlabel("x [mm]")
    ax.set_ylabel("y [mm]")
    shared = len(ax.get_shared_x_axes().get_siblings(ax)) > 1 and len(ax.get_shared_y_axes().get_siblings(ax)) > 1
    # 'datalim' keeps the box shape and widens limits; matplotlib forbids it on doubly shared axes
    ax.set_aspect("equal", adjustable="box" if shared else "datalim")
    if title:
        ax.set_title(title)


def share_plane_limits(axes: Sequence[Axes]) -> None:
    """Put x–y panels on one scale: each is given the union of what all of them show.

    Panels that compare conditions must share their scale, but not through ``sharex``/``sharey``:
    matplotlib allows equal aspect on doubly shared axes only by resizing the boxes
    (``adjustable="box"``), and constrained layout does not leave room for a box that the aspect
    then makes taller than its slot (the radial snapshots' x-labels fell off the page and the
    suptitle ran into the panel titles). Here every panel keeps ``adjustable="datalim"``, so its box
    fills its slot and the aspect widens its limits instead; panels of one row have equal slots and
    equal data limits, so they end with the same limits. Call it after everything is drawn, so that
    every panel's data counts."""
    boxes = [ax.dataLim for ax in axes if np.isfinite(ax.dataLim.extents).all()]
    if not boxes:
        return
    union = Bbox.union(boxes)
    for ax in axes:
        ax.update_datalim(union.get_points())
        ax.set_aspect("equal", adjustable="datalim")
        ax.autoscale_view()


def _has_label(ax: Axes, label: str) -> bool:
    return any(h.get_label() == label for h in [*ax.lines, *ax.collections])


def _legend(ax: Axes) -> None:
    handles, labels = ax.get_legend_handles_labels()
    if handles:
        ax.legend(handles, labels, fontsize="small", loc="best")


def _reference_and_targets(ax: Axes, starts_mm: np.ndarray, targets_mm: np.ndarray, straight: bool = True) -> None:
    """Dashed straight start→target lines and target/start markers, labelled once per axes."""
    if straight:
        for s, g in zip(starts_mm, targets_mm, strict=True):
            lab = "straight path" if not _has_label(ax, "straight path") else "_nolegend_"
            ax.plot([s[0], g[0]], [s[1], g[1]], label=lab, zorder=1, **REFERENCE_STYLE)
    uniq_t = np.unique(np.round(targets_mm, 9), axis=0)
    uniq_s = np.unique(np.round(starts_mm, 9), axis=0)
    ax.scatter(
        uniq_t[:, 0],
        uniq_t[:, 1],
        marker="x",
        s=36,
        color="k",
        zorder=3,
        label="target" if not _has_label(ax, "target") else "_nolegend_",
    )
    ax.scatter(
        uniq_s[:, 0],
        uniq_s[:, 1],
        marker="o",
        s=18,
        facecolors="none",
        edgecolors="k",
        zorder=3,
        label="start" if not _has_label(ax, "start") else "_nolegend_",
    )


def _paths(ax: Axes, paths: Sequence[ArrayLike], label: str, color: str | None) -> None:
    for i, p in enumerate(paths):
        q = _mm(p)
        ax.plot(
            q[:, 0], q[:, 1], color=color, linewidth=1.2, zorder=2, label=label if (i == 0 and label) else "_nolegend_"
        )


# --- reaching ---------------------------------------------------------------------------------------


def plot_reaches(
    paths: Sequence[ArrayLike],
    starts: ArrayLike,
    targets: ArrayLike,
    ax: Axes | None = None,
    label: str = "",
    color: str | None = COLOR_WITHOUT_CB,
    show_reference: bool = True,
    title: str | None = "Random target reaching",
    save_to: str | Path | None = None,
) -> Figure:
    """Straight-line reaches (the paper's random-reaching figure).

    ``paths[i]`` [K_i, 2(+)] in m is drawn against the dashed straight line ``starts[i] → targets[i]``
    with target (x) and start (o) markers. Overlay a second condition by passing the same ``ax``
    (e.g. ``color=COLOR_WITH_CB``, ``show_reference=False`` so the references are not drawn twice).
    """
    starts_mm, targets_mm = _mm(starts).reshape(-1, 2), _mm(targets).reshape(-1, 2)
    if not len(paths) == len(starts_mm) == len(targets_mm):
        raise ValueError(f"{len(paths)} paths, {len(starts_mm)} starts, {len(targets_mm)} targets")
    fig, ax = _axes(ax)
    if show_reference:
        _reference_and_targets(ax, starts_mm, targets_mm)
    _paths(ax, paths, label, color)
    _plane_axes(ax, title)
    _legend(ax)
    return _save(fig, save_to)


def compare_reaches(
    conditions: Mapping[str, Sequence[ArrayLike]],
    starts: ArrayLike,
    targets: ArrayLike,
    colors: Sequence[str] = (COLOR_WITHOUT_CB, COLOR_WITH_CB, "tab:blue", "tab:orange"),
    ax: Axes | None = None,
    title: str | None = "Random target reaching",
    save_to: str | Path | None = None,
) -> Figure:
    """Several conditions (e.g. ``{"without cerebellum": ..., "with cerebellum": ...}``) of the
    same reaches on one axes; references drawn once."""
    fig, ax = _axes(ax)
    for i, (name, paths) in enumerate(conditions.items()):
        plot_reaches(
            paths,
            starts,
            targets,
            ax=ax,
            label=name,
            color=colors[i % len(colors)],
            show_reference=(i == 0),
            title=title,
        )
    return _save(fig, save_to)


def plot_star(
    paths: Sequence[ArrayLike],
    centre: ArrayLike,
    targets: ArrayLike,
    ax: Axes | None = None,
    label: str = "",
    color: str | None = COLOR_WITHOUT_CB,
    show_reference: bool = True,
    title: str | None = "Radial reaching",
    save_to: str | Path | None = None,
) -> Figure:
    """The 8-point radial star: every path starts at ``centre``; ``targets`` [8, 2] in m.

    ``paths`` may hold any number of reaches (one per target, or several repetitions)."""
    c = np.asarray(centre, dtype=float).reshape(-1)[:2]
    targets_mm = _mm(targets).reshape(-1, 2)
    fig, ax = _axes(ax)
    if show_reference:
        _reference_and_targets(ax, np.repeat(_mm(c)[None], len(targets_mm), axis=0), targets_mm)
    _paths(ax, paths, label, color)
    _plane_axes(ax, title)
    _legend(ax)
    return _save(fig, save_to)


def plot_star_series(
    panels: Mapping[str, Sequence[ArrayLike]],
    centre: ArrayLike,
    targets: ArrayLike,
    color: str | None = COLOR_WITH_CB,
    save_to: str | Path | None = None,
) -> Figure:
    """Stars side by side, one per panel title (e.g. repetitions 1, 5 and 8 of 8), on one scale
    (:func:`share_plane_limits`)."""
    n = max(len(panels), 1)
    fig = Figure(figsize=(4.0 * n, 4.2), layout="constrained")
    axes = fig.subplots(1, n, squeeze=False)[0]
    for ax, (name, paths) in zip(axes, panels.items(), strict=False):
        plot_star(paths, centre, targets, ax=ax, color=color, title=name)
    for ax in axes[1:]:  # one legend is enough for identical panels
        if ax.get_legend() is not None:
            ax.get_legend().remove()
    share_plane_limits(axes[: len(panels)])
    return _save(fig, save_to)


# --- contour ------------------------------------------------------------------------------------


def contour_reference(summary: Mapping[str, Any], run_dir: str | Path) -> tuple[list[float], float]:
    """The ∞ curve (centre [m], R [m]) a contour run's error was measured to: the summary records it
    (``contour_center``, ``contour_radius``); a summary written before it did is read with the run's
    own ``config.yaml`` (``task.center``, ``task.radius``), which every run folder keeps."""
    if "contour_center" in summary and "contour_radius" in summary:
        return [float(x) for x in summary["contour_center"]], float(summary["contour_radius"])
    import yaml

    config = Path(run_dir) / CONFIG
    if not config.is_file():
        raise FileFormatError(config, "missing; the summary has no contour_center and contour_radius, so only the "
                              "run's config.yaml says which ∞ its contour error was measured to")
    task = yaml.safe_load(config.read_text(encoding="utf-8"))["task"]
    return [float(x) for x in task["center"]], float(task["radius"])


def contour_error_mm(path: ArrayLike, summary: Mapping[str, Any], run_dir: str | Path) -> np.ndarray:
    """The contour error [mm] of ``path`` [K, 2] (m), measured as the run's summary measured it.

    The one measure (:func:`cerebellum_lab.task_measures.contour_error`: the distance to the continuous curve,
    not to the chords between the target points), so that an error panel and the summary's
    ``max_error_mm`` never disagree."""
    center, radius = contour_reference(summary, run_dir)
    return contour_error(np.asarray(path, dtype=float)[:, :2], center, radius) * 1000.0


def plot_contour(
    path: ArrayLike,
    contour_points: ArrayLike,
    ax: Axes | None = None,
    label: str = "end-effector",
    color: str | None = COLOR_WITHOUT_CB,
    show_reference: bool = True,
    title: str | None = "Contour following",
    save_to: str | Path | None = None,
    curve: ArrayLike | None = None,
) -> Figure:
    """The ∞ contour (dashed, closed, its target points as dots) against the path [K, 2] in m.

    ``curve`` [M, 2] (m): the continuous contour the error is measured to
    (:func:`cerebellum_lab.task_measures.dense_curve`), drawn as the dashed line; without it the line joins
    the points. (The save location is ``save_to`` in every function here, because ``path`` is this argument.)"""
    c = _mm(contour_points).reshape(-1, 2)
    fig, ax = _axes(ax)
    if show_reference:
        closed = np.vstack([c, c[:1]]) if curve is None else _mm(curve).reshape(-1, 2)
        ax.plot(closed[:, 0], closed[:, 1], label="contour", zorder=1, **REFERENCE_STYLE)
        ax.scatter(c[:, 0], c[:, 1], s=6, color="k", zorder=3, label="contour points")
    _paths(ax, [path], label, color)
    _plane_axes(ax, title)
    _legend(ax)
    return _save(fig, save_to)


def plot_error_over_time(
    t: ArrayLike,
    error_mm: ArrayLike,
    label: str = "",
    ax: Axes | None = None,
    color: str | None = None,
    smooth_tau_s: float | None = None,
    title: str | None = "Contour error",
    save_to: str | Path | None = None,
) -> Figure:
    """Error [mm] over time [s]; call again with the same ``ax`` to overlay conditions.

    ``smooth_tau_s`` applies :func:`first_order_filter` as in the paper's error plot."""
    t = np.asarray(t, dtype=float)
    e = np.asarray(error_mm, dtype=float)
    if smooth_tau_s:
        e = first_order_filter(e, smooth_tau_s, t=t)
    fig, ax = _axes(ax, figsize=(6.0, 3.0))
    # pinning the lower limits below turns autoscaling off; on again, so that an overlaid curve that
    # runs longer or higher than the first is not cut off at the first one's limits
    ax.set_autoscale_on(True)
    ax.plot(t, e, color=color, linewidth=1.2, label=label or "_nolegend_")
    ax.relim()
    ax.autoscale_view()
    ax.set_xlabel("time [s]")
    ax.set_ylabel("error e [mm]")
    if all(np.nanmin(line.get_xdata()) >= 0 for line in ax.lines if len(line.get_xdata())):
        ax.set_xlim(left=0.0)
    ax.set_ylim(bottom=0.0)
    ax.grid(True, alpha=0.3)
    if title:
        ax.set_title(title)
    _legend(ax)
    return _save(fig, save_to)


# --- spikes ---------------------------------------------------------------------------------------


def spike_times_ms(spikes: Mapping[str, np.ndarray], dt_ms: float = 1.0) -> tuple[np.ndarray, np.ndarray]:
    """Absolute spike times [ms] and neurons from a ``read_run`` spike topic.

    Each message is one network iteration starting at its ``t``; ``steps`` count from there in
    steps of ``dt_ms``."""
    t_ms = np.asarray(spikes["t"])[spikes["message"]] * 1000.0 + np.asarray(spikes["steps"]) * dt_ms
    return t_ms, np.asarray(spikes["neurons"])


def plot_raster(
    steps: ArrayLike,
    neurons: ArrayLike,
    ax: Axes | None = None,
    groups: Mapping[str, tuple[int, int]] | None = None,
    dt_ms: float = 1.0,
    t0_ms: float = 0.0,
    color: str = "k",
    title: str | None = "Spike raster",
    save_to: str | Path | None = None,
) -> Figure:
    """Spike raster: neuron index against time ``t0_ms + steps * dt_ms``.

    ``groups`` maps a name to its neuron range ``[start, stop)`` (e.g. DCN assemblies); each is
    marked by a boundary line and its name at the right edge."""
    x = t0_ms + np.asarray(steps, dtype=float) * dt_ms
    y = np.asarray(neurons)
    fig, ax = _axes(ax, figsize=(6.0, 4.0))
    ax.plot(x, y, linestyle="none", marker="|", markersize=3, color=color, label="_nolegend_")
    if groups:
        trans = blended_transform_factory(ax.transAxes, ax.transData)
        for name, (start, stop) in groups.items():
            ax.axhline(start - 0.5, color="0.6", linewidth=0.6)
            ax.axhline(stop - 0.5, color="0.6", linewidth=0.6)
            ax.text(1.01, (start + stop - 1) / 2.0, name, transform=trans, va="center", ha="left", fontsize="small")
        lo = min(s for s, _ in groups.values())
        hi = max(e for _, e in groups.values())
        ax.set_ylim(lo - 0.5, hi - 0.5)
    ax.set_xlabel("time [ms]")
    ax.set_ylabel("neuron index")
    if title:
        ax.set_title(title)
    return _save(fig, save_to)


# --- run folders ------------------------------------------------------------------------------------


def _ee_xy(run: Mapping[str, Mapping[str, np.ndarray]]) -> tuple[np.ndarray, np.ndarray]:
    if "/ee/true" not in run:
        raise KeyError("the run log has no /ee/true topic (true end-effector positions)")
    ee = run["/ee/true"]
    return ee["t"], ee["xy"]  # plane coordinates (the log holds world points)


def _reach_paths(run: Mapping[str, Mapping[str, np.ndarray]], reaches: Sequence[Mapping[str, Any]]) -> list:
    t, xy = _ee_xy(run)
    out = []
    for r in reaches:
        sel = (t >= float(r["t_start"]) - 1e-9) & (t <= float(r["t_end"]) + 1e-9)
        out.append(xy[sel])
    return out


def _plot_random(run: Any, summary: Mapping[str, Any], run_dir: Path) -> Figure:
    reaches = summary["reaches"]
    paths = _reach_paths(run, reaches)
    starts = np.array([r["start"] for r in reaches], dtype=float)
    targets = np.array([r["target"] for r in reaches], dtype=float)
    label = str(summary.get("label", summary.get("controller", "")))
    return plot_reaches(
        paths,
        starts,
        targets,
        label=label,
        color=_run_color(summary),
        title=_run_title(summary, _REACH_TITLES.get(str(summary.get("task")), f"{summary.get('task')} reaching")),
    )


def deviation_per_axis(path: np.ndarray, start: np.ndarray, target: np.ndarray) -> np.ndarray:
    """The largest |component| of the path's offset from the straight segment start→target, per axis (m): where a
    3-D reach strays, in x, y (the stereo rig's depth) or z."""
    if not len(path):
        return np.zeros(np.asarray(start).shape)
    return np.abs(offsets_from_segment(path, start, target)).max(axis=0)


def draw_reaches_3d(ax: Any, paths: Sequence[ArrayLike], starts: ArrayLike, targets: ArrayLike, label: str = "",
                    color: str | None = COLOR_WITHOUT_CB, title: str | None = "3-D reaching") -> None:
    """The reaches' paths, straight segments and targets on a 3-D axes (world x, y, z in mm)."""
    starts_mm, targets_mm = np.asarray(starts, float) * 1e3, np.asarray(targets, float) * 1e3
    for i, (p, a, b) in enumerate(zip(paths, starts_mm, targets_mm, strict=True)):
        q = np.asarray(p, float) * 1e3
        ax.plot(*np.stack([a, b], axis=1), **REFERENCE_STYLE, label="straight path" if i == 0 else "_nolegend_")
        if len(q):
            ax.plot(q[:, 0], q[:, 1], q[:, 2], color=color, linewidth=1.2, label=label if i == 0 else "_nolegend_")
    ax.scatter(*targets_mm.T, marker="x", color="k", label="target")
    ax.set(xlabel="x [mm]", ylabel="y [mm] (depth)", title=title)
    ax.set_zlabel("z [mm]", labelpad=2)
    ax.legend(loc="upper left", fontsize="small")


def plot_reaches_3d(paths: Sequence[ArrayLike], starts: ArrayLike, targets: ArrayLike, label: str = "",
                    color: str | None = COLOR_WITHOUT_CB, title: str | None = "3-D reaching") -> Figure:
    """A spatial arm's reaches: the paths and targets in 3-D (world x, y, z, mm), and each reach's largest
    deviation from its straight segment per axis."""
    fig = Figure(figsize=(11.0, 4.8), layout="constrained")
    draw_reaches_3d(fig.add_subplot(1, 2, 1, projection="3d"), paths, starts, targets, label, color, title)
    bars = fig.add_subplot(1, 2, 2)
    deviations = np.array([deviation_per_axis(p, a, b) for p, a, b in
                           zip(paths, np.asarray(starts, float), np.asarray(targets, float), strict=True)]) * 1e3
    index = np.arange(len(deviations))
    for k, (axis, shade) in enumerate(zip("xyz", ("tab:blue", "tab:orange", "tab:purple"), strict=True)):
        bars.bar(index + (k - 1) * 0.27, deviations[:, k], width=0.27, color=shade, label=axis)
    bars.set(xlabel="reach", ylabel="max deviation per axis [mm]", title="deviation from the straight path")
    bars.legend(title="axis")
    return fig


def _plot_reaches_3d(run: Any, summary: Mapping[str, Any], run_dir: Path) -> Figure:
    reaches = summary["reaches"]
    t, xyz = run["/ee/true"]["t"], run["/ee/true"]["xyz"]
    paths = [xyz[(t >= float(r["t_start"]) - 1e-9) & (t <= float(r["t_end"]) + 1e-9)] for r in reaches]
    return plot_reaches_3d(paths, [r["start"] for r in reaches], [r["target"] for r in reaches],
                           label=str(summary.get("label", summary.get("controller", ""))), color=_run_color(summary),
                           title=_run_title(summary, f"{summary.get('task')} reaching"))


def _plot_radial(run: Any, summary: Mapping[str, Any], run_dir: Path) -> Figure:
    reaches = summary["reaches"]
    paths = _reach_paths(run, reaches)
    centre = np.asarray(summary.get("centre", reaches[0]["start"]), dtype=float)
    targets = np.unique(np.array([r["target"] for r in reaches], dtype=float), axis=0)
    reps = [r.get("repetition") for r in reaches]
    if all(rep is not None for rep in reps) and len(set(reps)) > 1:
        levels = sorted(set(reps))
        shown = sorted({levels[0], levels[len(levels) // 2], levels[-1]})
        # summary.json counts repetitions from 0; people (and the paper figures' panels) from 1
        panels = {f"repetition {lv + 1} of {levels[-1] + 1}": [p for p, rep in zip(paths, reps, strict=True)
                                                               if rep == lv] for lv in shown}
        return plot_star_series(panels, centre, targets, color=_run_color(summary))
    return plot_star(
        paths,
        centre,
        targets,
        label=str(summary.get("label", "")),
        color=_run_color(summary),
        title=_run_title(summary, "Radial reaching"),
    )


def _plot_contour(run: Any, summary: Mapping[str, Any], run_dir: Path) -> Figure:
    contour = np.asarray(summary["contour_points"], dtype=float)
    t, xy = _ee_xy(run)
    if "t_start" in summary and "t_end" in summary:
        sel = (t >= float(summary["t_start"]) - 1e-9) & (t <= float(summary["t_end"]) + 1e-9)
        t, xy = t[sel], xy[sel]
    fig = Figure(figsize=(10.0, 4.5), layout="constrained")
    ax_path, ax_err = fig.subplots(1, 2, width_ratios=[1.0, 1.3])
    color = _run_color(summary)
    plot_contour(xy, contour, ax=ax_path, color=color, title=_run_title(summary, "Contour following"),
                 curve=dense_curve(*contour_reference(summary, run_dir)))
    err_mm = contour_error_mm(xy, summary, run_dir)  # the summary's own measure
    plot_error_over_time(
        t - (t[0] if t.size else 0.0),
        err_mm,
        label=str(summary.get("label", "")),
        ax=ax_err,
        color=color,
        smooth_tau_s=float(summary["filter_time_constant_s"]),  # the filter the metric used
    )
    return fig


def plot_contour_3d(path: ArrayLike, contour_points: ArrayLike, curve: ArrayLike, label: str = "end-effector",
                    color: str | None = COLOR_WITHOUT_CB, title: str | None = "Contour following in 3-D",
                    ax: Axes | None = None) -> Figure:
    """The tilted ∞ (dashed, its target points as dots) against the path [K, 3] in m, in world x, y, z (mm)."""
    if ax is None:
        fig = Figure(figsize=(6.0, 5.0), layout="constrained")
        ax = fig.add_subplot(1, 1, 1, projection="3d")
    reference, points, q = (np.asarray(a, float).reshape(-1, 3) * 1000.0 for a in (curve, contour_points, path))
    ax.plot(*reference.T, label="contour", **REFERENCE_STYLE)
    ax.scatter(*points.T, s=6, color="k", label="contour points")
    if len(q):
        ax.plot(q[:, 0], q[:, 1], q[:, 2], color=color, linewidth=1.2, label=label)
    ax.set(xlabel="x [mm]", ylabel="y [mm] (depth)", title=title)
    ax.set_zlabel("z [mm]", labelpad=2)
    ax.legend(loc="upper left", fontsize="small")
    return ax.figure


def _plot_contour_3d(run: Any, summary: Mapping[str, Any], run_dir: Path) -> Figure:
    t, xyz = run["/ee/true"]["t"], run["/ee/true"]["xyz"]
    if "t_start" in summary and "t_end" in summary:
        sel = (t >= float(summary["t_start"]) - 1e-9) & (t <= float(summary["t_end"]) + 1e-9)
        t, xyz = t[sel], xyz[sel]
    center, radius = summary["contour_center"], float(summary["contour_radius"])
    tilt = float(summary["contour_tilt_deg"])
    fig = Figure(figsize=(11.0, 4.8), layout="constrained")
    color = _run_color(summary)
    plot_contour_3d(xyz, summary["contour_points"], dense_curve_3d(center, radius, tilt),
                    label=str(summary.get("label", summary.get("controller", ""))), color=color,
                    title=_run_title(summary, "Contour following in 3-D"), ax=fig.add_subplot(1, 2, 1, projection="3d"))
    plot_error_over_time(t - (t[0] if t.size else 0.0), contour_error_3d(xyz, center, radius, tilt) * 1000.0,
                         label=str(summary.get("label", "")), ax=fig.add_subplot(1, 2, 2), color=color,
                         smooth_tau_s=float(summary["filter_time_constant_s"]))
    return fig


def _run_color(summary: Mapping[str, Any]) -> str:
    cb = summary.get("cerebellum")
    return COLOR_WITH_CB if cb is True else COLOR_WITHOUT_CB


def _run_title(summary: Mapping[str, Any], default: str) -> str:
    cb = summary.get("cerebellum")
    suffix = "" if cb is None else (" (with cerebellum)" if cb else " (without cerebellum)")
    return default + suffix


#: task name in summary.json → figure drawer (the log, the summary, the run folder). A task without a
#: line here whose summary has ``reaches`` gets the reaching figure (:func:`plot_reaches`).
_RUN_PLOTTERS: dict[str, Callable[[Any, Mapping[str, Any], Path], Figure]] = {
    "random": _plot_random,
    "radial": _plot_radial,
    "contour": _plot_contour,
    "contour3d": _plot_contour_3d,
}
#: The log topics the run plotters and the paper's figures read (the rest of log.mcap is not decoded for
#: them): the true path.
RUN_TOPICS = ("/ee/true",)
#: The reaching figure's title per task (others: "<task> reaching").
_REACH_TITLES = {"random": "Random target reaching"}


def run_figure(run_dir: str | Path, run: Mapping[str, Mapping[str, np.ndarray]] | None = None) -> Figure:
    """The task figure of a run folder, drawn but not saved (what :func:`plot_run` writes).

    Separate from :func:`plot_run` so that a notebook or a test can look at the figure without
    writing into the run folder. Reads ``run_dir/summary.json``, and ``run_dir/log.mcap`` (via
    :func:`cerebellum_lab.recording.read_run`, its :data:`RUN_TOPICS`) unless ``run`` gives those topics
    (the closed loop passes the path it kept). Expected from the loop:

    * log topic ``/ee/true``: true end-effector positions (``McapRecorder.point``, metres);
    * summary ``task``: ``"random"``, ``"radial"`` or ``"contour"``, or another task whose summary has
      ``reaches`` (drawn as the random task's reaches);
    * reaching tasks: ``reaches``: ``[{"start": [x, y], "target": [x, y], "t_start": s, "t_end": s,
      ...}, ...]`` (m, simulated s); each path is ``/ee/true`` over ``[t_start, t_end]``. Optional per
      reach ``repetition`` (radial, counted from 0: then the first, middle and last repetitions are
      drawn side by side, titled from 1, "repetition 8 of 8", like the paper's panels); optional
      summary ``centre`` (radial, else the first start);
    * contour: ``contour_points``: ``[[x, y], ...]`` (m); ``contour_center`` and ``contour_radius`` (m),
      the curve the error is measured to (:func:`contour_error_mm`; else the run's ``config.yaml``);
      optional ``t_start``/``t_end`` to clip the path, ``filter_time_constant_s`` (the metric's own)
      for the error panel's first-order filter;
    * optional everywhere: ``cerebellum`` (bool: green if true, red if false, as in the paper) and
      ``label`` (legend text).
    """
    run_dir = Path(run_dir)
    summary = json.loads((run_dir / "summary.json").read_text())
    task = summary.get("task")
    reaches = summary.get("reaches")
    spatial = isinstance(reaches, list) and bool(reaches) and len(reaches[0].get("target", ())) == 3
    plotter = _plot_reaches_3d if spatial else (
        _RUN_PLOTTERS.get(task) or (_plot_random if isinstance(reaches, list) else None))
    if plotter is None:
        raise ValueError(f"summary.json task {task!r} has no figure; known: {sorted(_RUN_PLOTTERS)} and any task "
                         "with reaches")
    # only the topics the run figures draw are decoded (a plotter that reads another adds it to RUN_TOPICS)
    return plotter(read_run(run_dir / "log.mcap", topics=RUN_TOPICS) if run is None else run, summary, run_dir)


def plot_run(run_dir: str | Path, run: Mapping[str, Mapping[str, np.ndarray]] | None = None) -> Path:
    """Draw the task figure of a run folder (:func:`run_figure`) and write it to ``run_dir/<task>.png``.
    ``run``: its logged topics (``/ee/true``), read from ``log.mcap`` when not given (a run kept without a
    log passes the path it kept, ``closed_loop.phase.logged_path``)."""
    run_dir = Path(run_dir)
    fig = run_figure(run_dir, run)
    out = run_dir / f"{json.loads((run_dir / 'summary.json').read_text())['task']}.png"
    _save(fig, out)
    return out


__all__ = [
    "COLOR_WITHOUT_CB",
    "COLOR_WITH_CB",
    "RUN_TOPICS",
    "compare_reaches",
    "deviation_per_axis",
    "draw_reaches_3d",
    "contour_error_mm",
    "contour_reference",
    "plot_contour",
    "plot_contour_3d",
    "plot_error_over_time",
    "plot_raster",
    "plot_reaches",
    "plot_reaches_3d",
    "plot_run",
    "plot_star",
    "plot_star_series",
    "run_figure",
    "share_plane_limits",
    "spike_times_ms",
]
