"""The paper's figures, drawn from a paper run folder on disk (``cerebellum-lab experiment=paper/...``).

Everything here reads files only — ``summary.json``, the phase folders' ``summary.json`` and
``log.mcap`` (via :func:`cerebellum_lab.recording.read_run`) and ``dcn_rasters.npz`` — never live
controller objects, so a figure can be redrawn from an archived run, in the CLI report
(:mod:`cerebellum_lab.analysis.report`) and in ``notebooks/paper_figures.ipynb`` alike.

=========================  ==============================================  =========================
function                    what                                            paper
=========================  ==============================================  =========================
:func:`reach_comparison`    reach paths without (red) / with (green) CB     Figs. 3 and 4
:func:`star_snapshots`      the radial star at 0 and after k repetitions    Fig. 6 a/b/c
:func:`contour_comparison`  ∞ contour without / with CB, filtered error     Fig. 7 a/b/c
:func:`e_pred_over_cycles`  mean |e_pred| in x and y per training cycle     Fig. 5a
:func:`dcn_rasters`         DCN spikes, beginning vs end of training        Fig. 5b
=========================  ==============================================  =========================

Each takes the run folder and an optional ``save_to`` PNG path and returns the matplotlib
:class:`~matplotlib.figure.Figure`; :func:`draw_all` draws the ones that belong to the run's
experiment, and :func:`find_runs` finds the newest paper runs where the commands write them (the
notebook's ``RUN_DIRS``). A folder that is not a paper run, or lacks a file a figure needs, raises
:class:`PaperRunError` naming the folder and the file, so callers can report it in one line.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from pathlib import Path
from typing import Any

import numpy as np
from matplotlib.axes import Axes
from matplotlib.figure import Figure
from matplotlib.ticker import MaxNLocator

from cerebellum_lab.analysis import figures as fg
from cerebellum_lab.analysis.paper_figures_3d import contour_comparison_3d, reach_comparison_3d
from cerebellum_lab.analysis.paper_runs import (
    RUNS_ENV,
    PaperRunError,
    RunPath,
    comparison_reaches,
    find_runs,
    is_contour,
    paper_summary,
    phase_log,
    phase_summary,
    reach_paths,
    run_label,
    save_figure,
    select_repetition,
    starts_targets,
)
from cerebellum_lab.errors import FileFormatError
from cerebellum_lab.storage.file_checks import inside, read_npz
from cerebellum_lab.storage.run_dir import LOG, SUMMARY
from cerebellum_lab.task_measures import dense_curve

DCN_COLORS = ("tab:blue", "tab:cyan", "tab:purple", "tab:pink", "tab:olive", "tab:green")


def dcn_assemblies(task_dim: int, per_assembly: int = 4) -> dict[str, tuple[int, int]]:
    """The DCN's push-pull assemblies (x+, x−, y+, y−, and z+, z− in 3-D), ``per_assembly`` neurons each, as
    neuron ranges in the order the experiment writes them (:data:`DCN_ASSEMBLIES` for the plane)."""
    names = [f"{axis}{sign}" for axis in "xyz"[:task_dim] for sign in ("+", "−")]
    return {name: (k * per_assembly, (k + 1) * per_assembly) for k, name in enumerate(names)}


#: DCN assemblies (neuron ranges within the 16 DCN neurons of the plane), in the order the experiment writes them.
DCN_ASSEMBLIES: dict[str, tuple[int, int]] = dcn_assemblies(2)
COLOR_UNTRAINED_CB, COLOR_TRAINED_CB = fg.COLOR_UNTRAINED_CB, fg.COLOR_TRAINED_CB
#: The servo loop's default error filter, used only when a contour summary does not say its own.

# --- reaching -------------------------------------------------------------------------------------------


def reach_comparison(run: RunPath, save_to: RunPath | None = None) -> Figure:
    """Reach paths without (red) and with (green) the cerebellum against the straight lines.

    Left: every reach (the paper's Fig. 3, random target reaching); right: the reach the DM alone
    deviated most on, both conditions (the paper's Fig. 4, "an example of the reaching process").
    Radial runs are drawn the same way with the last CB round. Legends carry the mean max deviation
    from ``summary.json`` so the picture and the report's numbers can be matched at a glance."""
    summary = paper_summary(run)
    if summary.get("task") not in ("random", "radial"):
        raise PaperRunError(f"{run}: reach_comparison needs a reaching experiment, not {summary.get('experiment')!r}")
    sel = comparison_reaches(run, summary)
    paths = {name: reach_paths(phase_log(run, name), reaches) for name, reaches in sel.items()}
    fig = Figure(figsize=(11.0, 5.0), layout="constrained")
    ax_all, ax_one = fig.subplots(1, 2)
    styles = {"without_cb": ("without CB", fg.COLOR_WITHOUT_CB), "with_cb": ("with CB", fg.COLOR_WITH_CB)}
    for i, (name, reaches) in enumerate(sel.items()):
        label, color = styles[name]
        dev = summary.get(name, {}).get("mean_max_deviation_mm")
        if dev is not None:
            label += f" (mean max dev. {dev:.1f} mm)"
        starts, targets = starts_targets(reaches)
        fg.plot_reaches(paths[name], starts, targets, ax=ax_all, label=label, color=color, show_reference=(i == 0),
                        title="All reaches")
    # the example: the target the DM alone deviated most on, matched by target position
    worst = max(sel["without_cb"], key=lambda r: r["max_deviation_mm"])
    key = tuple(np.round(worst["target"], 6))
    for i, (name, reaches) in enumerate(sel.items()):
        label, color = styles[name]
        match = [(r, p) for r, p in zip(reaches, paths[name], strict=True) if tuple(np.round(r["target"], 6)) == key]
        if not match:
            continue
        r, p = match[0]
        starts, targets = starts_targets([r])
        text = f"{label.split(' (')[0]}: max dev. {r['max_deviation_mm']:.1f} mm, {r['reach_time_s']:.1f} s"
        fg.plot_reaches([p], starts, targets, ax=ax_one, color=color, show_reference=(i == 0), label=text,
                        title="Example reach")
    title = "Random target reaching" if summary.get("task") == "random" else "Radial reaching (last round)"
    fig.suptitle(f"{title} — {run_label(run, summary)}")
    return save_figure(fig, save_to)


def star_snapshots(run: RunPath, save_to: RunPath | None = None) -> Figure:
    """The radial star before training (the DM alone, red) and at each snapshot repetition with the
    cerebellum (green): the paper's Fig. 6 a/b/c (after 0, 4 and 8 repetitions).

    The snapshots come from ``summary.json["snapshots"]["repetitions"]`` (``rounds_with_cb``: 0 for the
    DM alone, k for the k-th round with the CB); the paths are ``with_cb/log.mcap`` between ``t_start``
    and ``t_end`` of that round's reaches (whose own ``repetition`` counts from 0: round k is k − 1).
    Panels say "repetition 4 of 8", counted from 1, as the per-run figure does. The panels share one scale
    (:func:`~cerebellum_lab.analysis.figures.share_plane_limits`)."""
    summary = paper_summary(run)
    if summary.get("experiment") != "radial":
        raise PaperRunError(f"{run}: star_snapshots needs a radial run, not {summary.get('experiment')!r}")
    snapshots = {int(s["rounds_with_cb"]): s for s in (summary.get("snapshots") or {}).get("repetitions", [])}
    without = select_repetition(phase_summary(run, "without_cb")["reaches"], 0)
    with_cb = phase_summary(run, "with_cb")["reaches"]
    rounds = 1 + max((int(r["repetition"]) for r in with_cb if r.get("repetition") is not None), default=0)
    panels: list[tuple[int, str, list[np.ndarray], list[Mapping[str, Any]], str]] = [
        (0, "DM alone, before training", reach_paths(phase_log(run, "without_cb"), without), without,
         fg.COLOR_WITHOUT_CB)]
    for key in sorted(k for k in snapshots if k > 0):
        reaches = select_repetition(with_cb, key - 1)  # the reaches count their repetition from 0
        panels.append((key, f"with CB, repetition {key} of {rounds}",
                       reach_paths(phase_log(run, "with_cb"), reaches), reaches, fg.COLOR_WITH_CB))
    centre = np.asarray((with_cb or without)[0]["start"], dtype=float)
    fig = Figure(figsize=(4.0 * len(panels), 4.4), layout="constrained")
    axes = fig.subplots(1, len(panels), squeeze=False)[0]
    for n, (ax, (key, name, paths, reaches, color)) in enumerate(zip(axes, panels, strict=True)):
        metrics = snapshots.get(key, {})
        dev = metrics.get("mean_max_deviation_mm")
        title = f"({chr(ord('a') + n)}) {name}" + (f"\nmean max dev. {dev:.1f} mm" if dev is not None else "")
        _, targets = starts_targets(reaches)
        fg.plot_star(paths, centre, targets, ax=ax, color=color, title=title)
        if n and ax.get_legend() is not None:
            ax.get_legend().remove()
    fg.share_plane_limits(axes)
    fig.suptitle(f"Radial reaching — {run_label(run, summary)}")
    return save_figure(fig, save_to)


# --- contour ---------------------------------------------------------------------------------------------


def contour_error(run: RunPath, phase: str) -> tuple[np.ndarray, np.ndarray, float]:
    """(t from the phase start [s], distance of /ee/true to the ∞ curve [mm], the phase's filter time
    constant [s]) — the paper's contour error before its first-order filter, measured as the phase's
    summary measured it (:func:`~cerebellum_lab.analysis.figures.contour_error_mm`)."""
    s = phase_summary(run, phase)
    log = phase_log(run, phase)
    if "filter_time_constant_s" not in s:
        raise PaperRunError(f"{run}: {phase}/{SUMMARY} has no filter_time_constant_s (not a contour run?)")
    t, xy = log["/ee/true"]["t"], log["/ee/true"]["xy"]
    err = fg.contour_error_mm(xy, s, Path(run) / phase)
    tau = float(s["filter_time_constant_s"])  # the filter the run's metric used
    return t - (t[0] if t.size else 0.0), err, tau


def contour_comparison(run: RunPath, save_to: RunPath | None = None) -> Figure:
    """The ∞ contour (a) without and (b) with the cerebellum, and (c) the contour error over time
    for both, filtered with the run's own first-order filter constant (the paper's Fig. 7). (a) and (b)
    are drawn on one scale, however far either path strays, so that they compare at a glance.

    The held-out pair (the ∞ traversed the other way round: the same curve), untrained CB in blue and
    trained-then-frozen CB in purple, is added to (c) when the run has it. Legends quote the
    summary's max error and completion time, the numbers the report compares with the paper's."""
    summary = paper_summary(run)
    if summary.get("experiment") != "contour":
        raise PaperRunError(f"{run}: contour_comparison needs a contour run, not {summary.get('experiment')!r}")
    fig = Figure(figsize=(11.0, 8.0), layout="constrained")
    grid = fig.add_gridspec(2, 2, height_ratios=[1.2, 1.0])
    ax_a, ax_b = fig.add_subplot(grid[0, 0]), fig.add_subplot(grid[0, 1])
    ax_c = fig.add_subplot(grid[1, :])
    phases = [("without_cb", "without CB", fg.COLOR_WITHOUT_CB, ax_a), ("with_cb", "with CB", fg.COLOR_WITH_CB, ax_b)]
    for phase, label, color in (("untrained_cb", "untrained CB, held-out", COLOR_UNTRAINED_CB),
                                ("trained_cb", "trained CB, held-out", COLOR_TRAINED_CB)):
        if summary.get(phase) and (Path(run) / phase / LOG).is_file():
            phases.append((phase, label, color, None))
    for n, (phase, label, color, ax) in enumerate(phases):
        s = phase_summary(run, phase)
        log = phase_log(run, phase)
        if ax is not None:
            fg.plot_contour(log["/ee/true"]["xy"], s["contour_points"], ax=ax, label=label, color=color,
                            title=f"({chr(ord('a') + n)}) {label}: {s.get('skipped_points', '?')} points skipped",
                            curve=dense_curve(*fg.contour_reference(s, Path(run) / phase)))
        t, err, tau = contour_error(run, phase)
        m = summary.get(phase) or {}
        text = label
        if m.get("max_error_mm") is not None and m.get("completion_time_s") is not None:
            text += f" (max {m['max_error_mm']:.1f} mm, {m['completion_time_s']:.1f} s)"
        fg.plot_error_over_time(t, err, label=text, ax=ax_c, color=color, smooth_tau_s=tau,
                                title=f"(c) contour error, first-order filter τ = {tau:g} s")
    fg.share_plane_limits([ax_a, ax_b])  # (a) and (b) compare paths: one scale, whatever each path covers
    fig.suptitle(f"Contour following — {run_label(run, summary)}")
    return save_figure(fig, save_to)


# --- learning ---------------------------------------------------------------------------------------------


def e_pred_over_cycles(run: RunPath, save_to: RunPath | None = None) -> Figure:
    """Mean |e_pred| in x and y (and z on a spatial arm; mm/s) per training cycle, from
    ``summary.json["e_pred_per_cycle"]`` (the paper's Fig. 5a: the discrepancy between prediction and real motion
    falling with training).

    A cycle is one reach (random, radial) or one lap (contour), numbered from 1 as the figures number
    repetitions (``summary.json`` counts both from 0)."""
    summary = paper_summary(run)
    cycles = summary.get("e_pred_per_cycle") or []
    if not cycles:
        raise PaperRunError(f"{run}: {SUMMARY} has no e_pred_per_cycle entries")
    c = np.array([k["cycle"] for k in cycles], dtype=float) + 1.0  # summary counts from 0; people from 1
    axis_names = "xyz"[: len(cycles[0]["e_pred_mm_s"])]  # the task's axes: x, y (and z on a spatial arm)
    e = np.array([k["e_pred_mm_s"] for k in cycles], dtype=float).reshape(-1, len(axis_names))
    named = summary.get("learning_trace") or {}
    trace = np.column_stack([np.asarray(named.get(k) or [], dtype=float)
                             for k in ("t_s", *(f"e_{a}_mm_s" for a in axis_names if f"e_{a}_mm_s" in named))])
    fig = Figure(figsize=(11.0 if len(trace) else 7.0, 3.6), layout="constrained")
    axes = fig.subplots(1, 2 if len(trace) else 1, squeeze=False)[0]
    ax: Axes = axes[0]
    marker = "o" if len(c) <= 60 else None
    colors = dict(zip("xyz", ("tab:blue", "tab:orange", "tab:purple"), strict=True))
    for j, a in enumerate(axis_names):
        ax.plot(c, e[:, j], marker=marker, markersize=3, color=colors[a], label=rf"$|e^{{{a}}}_{{pred}}|$ (camera)")
    with_true = [k for k in cycles if "prediction_error_true_mm_s" in k]
    if with_true:
        ct = np.array([k["cycle"] for k in with_true], dtype=float) + 1.0
        et = np.array([k["prediction_error_true_mm_s"] for k in with_true], dtype=float).reshape(-1, len(axis_names))
        for j, a in enumerate(axis_names):
            ax.plot(ct, et[:, j], ls="--", color=colors[a], label=rf"$|\dot x_{{cereb}} - \dot x_{{true}}|$, {a}")
    ax.set_xlabel("training cycle (lap, from 1)" if is_contour(summary)
                  else "training cycle (reach, from 1)")
    ax.xaxis.set_major_locator(MaxNLocator(integer=True))
    ax.set_ylabel("mean error [mm/s]")
    ax.set_ylim(bottom=0.0)
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize="small")
    ax.set_title(f"Sensory prediction error per cycle — {run_label(run, summary)}", fontsize="medium")
    if len(trace):
        ax2: Axes = axes[1]
        for j, a in enumerate(axis_names[: trace.shape[1] - 1], start=1):
            ax2.plot(trace[:, 0], trace[:, j], color=colors[a], label=a)
        ax2.set(xlabel="simulated time from the start of training [s]",
                ylabel=r"$|\dot x_{cereb} - \dot x_{true}|$ [mm/s]", ylim=(0.0, None))
        ax2.grid(True, alpha=0.3)
        ax2.legend(fontsize="small")
        ax2.set_title("Prediction against the true motion, first periods (moving mean)", fontsize="medium")
    return save_figure(fig, save_to)


def load_dcn_rasters(run: RunPath) -> dict[str, np.ndarray]:
    """The arrays of ``dcn_rasters.npz`` (``start_*`` / ``end_*``: ``t_s``, ``step``, ``neuron``)."""
    summary = paper_summary(run)
    name = summary.get("dcn_rasters")
    if not name:
        raise PaperRunError(f"{run}: the run saved no DCN rasters (summary dcn_rasters is null; log_mcap=false?)")
    try:
        path = inside(run, name, "summary.json dcn_rasters")
        if not path.is_file():
            raise PaperRunError(f"{run}: missing {name}")
        return read_npz(path, {})
    except FileFormatError as error:
        raise PaperRunError(str(error)) from None


def raster_times_s(t_s: np.ndarray, steps: np.ndarray, dt_ms: float = 1.0) -> np.ndarray:
    """Simulated time [s] of each DCN spike of ``dcn_rasters.npz``: its control period's start ``t_s``
    plus its step within that period's recorded window.

    Why not the network's step counter: the log keeps one window per control period, the steps of
    the prediction the period's command was made with, while the counter also counts the steps run
    between two such windows and never recorded (settling, the provisional prediction, teaching:
    200–300 network ms per 80-ms period). Drawn on that counter, 4 s of training spread over 15 s of
    "network time" with gaps; drawn here, each window covers its own period. A window's first step
    is taken to be its earliest spike's (the DCN fire from a window's first milliseconds on)."""
    t_s = np.asarray(t_s, dtype=float)
    steps = np.asarray(steps, dtype=np.int64)
    if not t_s.size:
        return t_s.copy()
    periods, window = np.unique(t_s, return_inverse=True)
    first = np.full(len(periods), np.iinfo(np.int64).max)
    np.minimum.at(first, window, steps)
    return periods[window] + (steps - first[window]) * dt_ms / 1000.0


def dcn_rasters(run: RunPath, save_to: RunPath | None = None, periods: int = 10) -> Figure:
    """DCN spike rasters at the beginning and at the end of training, neurons grouped (and
    coloured) by the four assemblies x+, x−, y+, y− (the paper's Fig. 5b; six in 3-D, with z+, z−).

    Time is the simulated time of :func:`raster_times_s`: every control period shows the DCN spikes
    of its prediction window (the only window the log keeps), so a panel's title, its time range,
    and its axis are the same seconds; grey lines mark where each period's window starts. Each
    panel shows ``periods`` windows (the first ones of training, the last ones): the DCN fire at
    up to a few hundred Hz, and the 4 s that ``dcn_rasters.npz`` holds draw every neuron's spikes
    as one solid line."""
    summary = paper_summary(run)
    data = load_dcn_rasters(run)
    groups = dcn_assemblies(int(summary.get("task_dim", 2)))
    fig = Figure(figsize=(11.0, 4.0), layout="constrained")
    axes = fig.subplots(1, 2, sharey=True)
    period_ms = None
    for ax, (key, name) in zip(axes, (("start", "beginning"), ("end", "end")), strict=True):
        t_s = data[f"{key}_t_s"]
        starts = np.unique(t_s)
        if starts.size > 1:
            period_ms = round(1000.0 * float(np.min(np.diff(starts))))
        shown = starts[:periods] if key == "start" else starts[-periods:]
        keep = np.isin(t_s, shown)
        neurons, x = data[f"{key}_neuron"][keep], raster_times_s(t_s[keep], data[f"{key}_step"][keep])
        span = f": t = {x.min():.2f}–{x.max():.2f} s ({shown.size} periods)" if x.size else " (no spikes)"
        title = f"{name} of training{span}"
        for t0 in shown:
            ax.axvline(t0, color="0.85", linewidth=0.6, zorder=0)
        for (lo, hi), color in zip(groups.values(), DCN_COLORS, strict=False):
            sel = (neurons >= lo) & (neurons < hi)
            fg.plot_raster(x[sel], neurons[sel], ax=ax, color=color, title=title)  # x in s (dt_ms=1 keeps it)
        fg.plot_raster([], [], ax=ax, groups=groups, title=title)
        if x.size:
            ax.set_xlim(x.min(), x.max())
        ax.set_xlabel("simulated time [s]")
    window = f"each {period_ms}-ms control period's" if period_ms else "each control period's"
    fig.suptitle(f"DCN spikes of {window} prediction window (grey: period starts) — {run_label(run, summary)}")
    return save_figure(fig, save_to)


# --- all of a run -------------------------------------------------------------------------------------------

#: experiment → the figures that belong to it, in the paper's order (file stem → drawer).
FIGURES: dict[str, dict[str, Callable[..., Figure]]] = {
    "random_reach": {"reach_comparison": reach_comparison, "e_pred_over_cycles": e_pred_over_cycles,
                     "dcn_rasters": dcn_rasters},
    "radial": {"star_snapshots": star_snapshots, "reach_comparison": reach_comparison,
               "e_pred_over_cycles": e_pred_over_cycles, "dcn_rasters": dcn_rasters},
    "contour": {"contour_comparison": contour_comparison, "e_pred_over_cycles": e_pred_over_cycles,
                "dcn_rasters": dcn_rasters},
}

#: The same for a run of the spatial arm (``experiment=paper3d/*``, summary ``task_dim: 3``): paths in 3-D and the
#: deviation per axis (:mod:`~cerebellum_lab.analysis.paper_figures_3d`); the learning figures are the planar ones.
FIGURES_3D: dict[str, dict[str, Callable[..., Figure]]] = {
    "random_reach": {"reach_comparison_3d": reach_comparison_3d, "e_pred_over_cycles": e_pred_over_cycles,
                     "dcn_rasters": dcn_rasters},
    "radial": {"reach_comparison_3d": reach_comparison_3d, "e_pred_over_cycles": e_pred_over_cycles,
               "dcn_rasters": dcn_rasters},
    "contour": {"contour_comparison_3d": contour_comparison_3d, "e_pred_over_cycles": e_pred_over_cycles,
                "dcn_rasters": dcn_rasters},
}


def figures_for(summary: Mapping[str, Any]) -> dict[str, Callable[..., Figure]]:
    """The figures of a paper run's summary: its experiment's, in the plane (:data:`FIGURES`) or in 3-D
    (:data:`FIGURES_3D`, ``task_dim: 3``)."""
    experiment = summary.get("experiment")
    if experiment not in FIGURES:
        raise PaperRunError(f"unknown paper experiment {experiment!r}; known: {sorted(FIGURES)}")
    return (FIGURES_3D if summary.get("task_dim") == 3 else FIGURES)[experiment]


def draw_all(run: RunPath, out_dir: RunPath) -> list[Path]:
    """Draw every figure of the run's experiment into ``out_dir/<name>.png``; returns the paths.

    Figures are closed after saving (they are plain ``Figure`` objects, so dropping them frees them)."""
    summary = paper_summary(run)
    experiment = summary.get("experiment")
    if experiment not in FIGURES:
        raise PaperRunError(f"{run}: unknown paper experiment {experiment!r}; known: {sorted(FIGURES)}")
    out_dir = Path(out_dir)
    written = []
    for name, draw in figures_for(summary).items():
        if name == "dcn_rasters" and not summary.get("dcn_rasters"):
            continue  # the run did not record spikes: nothing to draw, not an error
        path = out_dir / f"{name}.png"
        draw(run, save_to=path)
        written.append(path)
    return written


__all__ = [
    "DCN_ASSEMBLIES",
    "dcn_assemblies",
    "FIGURES",
    "FIGURES_3D",
    "RUNS_ENV",
    "PaperRunError",
    "contour_comparison",
    "contour_error",
    "dcn_rasters",
    "draw_all",
    "e_pred_over_cycles",
    "figures_for",
    "find_runs",
    "load_dcn_rasters",
    "paper_summary",
    "phase_log",
    "phase_summary",
    "raster_times_s",
    "reach_comparison",
    "reach_paths",
    "star_snapshots",
]
