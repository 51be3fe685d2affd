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

import json
import os
from collections.abc import Callable, Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np
from matplotlib.axes import Axes
from matplotlib.figure import Figure
from matplotlib.ticker import MaxNLocator

from cerebellum_lab.analysis import figures as fg
from cerebellum_lab.errors import BadInputError, FileFormatError
from cerebellum_lab.recording import read_run
from cerebellum_lab.storage.file_checks import inside, read_npz
from cerebellum_lab.storage.run_dir import LOG, SUMMARY, read_summary
from cerebellum_lab.task_measures import dense_curve

#: DCN assemblies (neuron ranges within the 16 DCN neurons), in the order the experiment writes them.
DCN_ASSEMBLIES: dict[str, tuple[int, int]] = {"x+": (0, 4), "x−": (4, 8), "y+": (8, 12), "y−": (12, 16)}
DCN_COLORS = ("tab:blue", "tab:cyan", "tab:purple", "tab:pink")
COLOR_UNTRAINED_CB = "tab:blue"
COLOR_TRAINED_CB = "tab:purple"
#: The servo loop's default error filter, used only when a contour summary does not say its own.

RunPath = str | Path


class PaperRunError(BadInputError):
    """A folder is not a paper run, or misses a file a figure needs (message names both)."""


# --- reading ------------------------------------------------------------------------------------------

_LOG_CACHE: dict[tuple[str, int, int], dict[str, dict[str, np.ndarray]]] = {}
_LOG_CACHE_SIZE = 4


def paper_summary(run: RunPath) -> dict[str, Any]:
    """The run's top-level ``summary.json``, checked to be a paper run (``job: paper``)."""
    run = Path(run)
    if not (run / SUMMARY).is_file():
        raise PaperRunError(f"{run}: no {SUMMARY} (not a run folder, or the run did not finish)")
    try:
        summary = read_summary(run)
    except (ValueError, UnicodeDecodeError, RecursionError) as exc:  # JSONDecodeError, too deep
        raise PaperRunError(f"{run / SUMMARY}: not valid JSON ({str(exc)[:160]})") from None
    if not isinstance(summary, dict):
        raise PaperRunError(f"{run / SUMMARY}: not a JSON object")
    if summary.get("job") != "paper":
        raise PaperRunError(f"{run}: not a paper run folder ({SUMMARY} job is {summary.get('job')!r}, "
                            "expected 'paper'; make one with `cerebellum-lab experiment=paper/radial`)")
    return summary


#: Paper run folders, or folders to search for them, separated by ``os.pathsep`` (``:`` on Linux).
RUNS_ENV = "CEREBELLUM_LAB_RUNS"


def _is_paper_run(folder: Path) -> dict[str, Any] | None:
    """The folder's summary if it is a finished paper run, else None (never raises: a search skips)."""
    if not (folder / "without_cb").is_dir():  # cheap first: a paper run has phase folders
        return None
    try:
        summary = json.loads((folder / SUMMARY).read_text())
    except (OSError, ValueError, UnicodeDecodeError, RecursionError):
        return None
    if not isinstance(summary, dict) or summary.get("job") != "paper" or summary.get("interrupted"):
        return None
    return summary


def _newest_paper_runs(root: Path) -> list[Path]:
    """The newest finished paper run of each experiment under ``root`` (by summary.json's mtime),
    sorted by experiment."""
    newest: dict[str, tuple[float, Path]] = {}
    for path in root.rglob(SUMMARY):
        summary = _is_paper_run(path.parent)
        if summary is None or not isinstance(summary.get("experiment"), str):
            continue
        mtime = path.stat().st_mtime
        if summary["experiment"] not in newest or mtime > newest[summary["experiment"]][0]:
            newest[summary["experiment"]] = (mtime, path.parent)
    return [newest[k][1] for k in sorted(newest)]


def find_runs(root: RunPath | Sequence[RunPath] | None = None) -> list[Path]:
    """Paper run folders to draw: the newest of each experiment, found where the commands write them.

    Where it looks, first that names anything:

    1. ``root`` (a folder or several), if given;
    2. the folders in the environment variable ``CEREBELLUM_LAB_RUNS`` (``os.pathsep``-separated);
    3. the nearest ``runs/`` folder holding a paper run, from the working directory up.

    A folder named in 1 or 2 that holds a ``summary.json`` is used as it is (what reads it says what
    is wrong with one that is not a paper run); any other is searched for the newest finished paper
    run of each experiment. Why the working directory and not the package: every command
    writes under ``runs/`` relative to where it was started (``hydra.run.dir`` is ``runs/...``,
    ``cerebellum-lab-paper`` writes ``runs/paper/<time>/``), which is the repository only if it was
    started there; and why upwards: Jupyter starts a notebook's kernel in the notebook's own folder
    (``notebooks/``), one below the ``runs/`` that commands run from the repository root write."""
    if root is not None:
        given = [Path(root)] if isinstance(root, (str, os.PathLike)) else [Path(r) for r in root]
    else:
        given = [Path(p) for p in os.environ.get(RUNS_ENV, "").split(os.pathsep) if p]
    if given:
        found: list[Path] = []
        for folder in given:
            found += [folder] if (folder / SUMMARY).is_file() else _newest_paper_runs(folder)
        return found
    here = Path.cwd()
    for folder in (here, *here.parents):
        if (folder / "runs").is_dir() and (found := _newest_paper_runs(folder / "runs")):
            return found
    return []


def phase_summary(run: RunPath, phase: str) -> dict[str, Any]:
    """The servo summary of one phase (``without_cb``, ``with_cb``, ``untrained_cb``, ``trained_cb``,
    ``training/...``)."""
    path = Path(run) / phase / SUMMARY
    if not path.is_file():
        raise PaperRunError(f"{run}: missing {phase}/{SUMMARY}")
    return read_summary(path.parent)


def phase_log(run: RunPath, phase: str) -> dict[str, dict[str, np.ndarray]]:
    """``read_run`` of a phase's ``log.mcap``, its topics the figures draw (``figures.RUN_TOPICS``), cached
    by (path, mtime, size).

    The radial figures read the same with_cb log twice (comparison and star); a long run's log takes
    seconds to parse, so the last few are kept. Only the drawn topics are decoded: the joints, link
    frames and DCN rasters are most of a log (the suite's report of one seed: 9.9 → 3.6 s, the same files)."""
    path = Path(run) / phase / LOG
    if not path.is_file():
        raise PaperRunError(f"{run}: missing {phase}/{LOG} (was the run made with log_mcap=false?)")
    stat = path.stat()
    key = (str(path.resolve()), stat.st_mtime_ns, stat.st_size)
    if key not in _LOG_CACHE:
        if len(_LOG_CACHE) >= _LOG_CACHE_SIZE:
            _LOG_CACHE.pop(next(iter(_LOG_CACHE)))
        try:
            log = read_run(path, topics=fg.RUN_TOPICS)
        except Exception as error:  # noqa: BLE001 - whatever a foreign or damaged file makes the reader raise
            raise PaperRunError(f"{path}: not a readable MCAP log ({type(error).__name__}: {error})") from None
        if not log:
            raise PaperRunError(f"{path}: not an MCAP log of a run (no complete message of {', '.join(fg.RUN_TOPICS)} "
                                "in it)")
        _LOG_CACHE[key] = log
    return _LOG_CACHE[key]


def reach_paths(log: Mapping[str, Mapping[str, np.ndarray]], reaches: Sequence[Mapping[str, Any]]) -> list[np.ndarray]:
    """True end-effector xy [K, 2] (m) between each reach's ``t_start`` and ``t_end``."""
    if "/ee/true" not in log:
        raise PaperRunError("the run log has no /ee/true topic")
    t, xy = log["/ee/true"]["t"], log["/ee/true"]["xy"]
    return [xy[(t >= float(r["t_start"]) - 1e-9) & (t <= float(r["t_end"]) + 1e-9)] for r in reaches]


def _select_repetition(reaches: Sequence[Mapping[str, Any]], repetition: int | None) -> list[Mapping[str, Any]]:
    """The reaches of one repetition (radial), or all when reaches carry no repetition."""
    if repetition is None or not any("repetition" in r for r in reaches):
        return list(reaches)
    return [r for r in reaches if r.get("repetition") == repetition]


def _starts_targets(reaches: Sequence[Mapping[str, Any]]) -> tuple[np.ndarray, np.ndarray]:
    return (np.array([r["start"] for r in reaches], dtype=float).reshape(-1, 2),
            np.array([r["target"] for r in reaches], dtype=float).reshape(-1, 2))


def _save(fig: Figure, save_to: RunPath | None) -> Figure:
    if save_to is not None:
        save_to = Path(save_to)
        save_to.parent.mkdir(parents=True, exist_ok=True)
        fig.savefig(save_to, dpi=fg.DPI)
    return fig


def _run_label(run: RunPath, summary: Mapping[str, Any]) -> str:
    return f"{summary.get('experiment')} · seed {summary.get('seed')} · camera delay {summary.get('camera_delay')}"


# --- reaching -------------------------------------------------------------------------------------------


def _comparison_reaches(run: RunPath, summary: Mapping[str, Any]) -> dict[str, list[Mapping[str, Any]]]:
    """The reaches each condition is judged on: radial uses the first DM-alone repetition and the
    last CB round (what ``summary.with_cb`` reports); random reaching uses every reach."""
    without = phase_summary(run, "without_cb")["reaches"]
    with_cb = phase_summary(run, "with_cb")["reaches"]
    if summary.get("experiment") == "radial":
        reps = [r.get("repetition") for r in with_cb if r.get("repetition") is not None]
        without = _select_repetition(without, 0)
        with_cb = _select_repetition(with_cb, max(reps) if reps else None)
    return {"without_cb": without, "with_cb": with_cb}


def reach_comparison(run: RunPath, save_to: RunPath | None = None) -> Figure:
    """Reach paths without (red) and with (green) the cerebellum against the straight lines.

    Left: every reach (the paper's Fig. 3, random target reaching); right: the reach the DM alone
    deviated most on, both conditions (the paper's Fig. 4, "an example of the reaching process").
    Radial runs are drawn the same way with the last CB round. Legends carry the mean max deviation
    from ``summary.json`` so the picture and the report's numbers can be matched at a glance."""
    summary = paper_summary(run)
    if summary.get("task") not in ("random", "radial"):
        raise PaperRunError(f"{run}: reach_comparison needs a reaching experiment, not {summary.get('experiment')!r}")
    sel = _comparison_reaches(run, summary)
    paths = {name: reach_paths(phase_log(run, name), reaches) for name, reaches in sel.items()}
    fig = Figure(figsize=(11.0, 5.0), layout="constrained")
    ax_all, ax_one = fig.subplots(1, 2)
    styles = {"without_cb": ("without CB", fg.COLOR_WITHOUT_CB), "with_cb": ("with CB", fg.COLOR_WITH_CB)}
    for i, (name, reaches) in enumerate(sel.items()):
        label, color = styles[name]
        dev = summary.get(name, {}).get("mean_max_deviation_mm")
        if dev is not None:
            label += f" (mean max dev. {dev:.1f} mm)"
        starts, targets = _starts_targets(reaches)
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
        starts, targets = _starts_targets([r])
        text = f"{label.split(' (')[0]}: max dev. {r['max_deviation_mm']:.1f} mm, {r['reach_time_s']:.1f} s"
        fg.plot_reaches([p], starts, targets, ax=ax_one, color=color, show_reference=(i == 0), label=text,
                        title="Example reach")
    title = "Random target reaching" if summary.get("task") == "random" else "Radial reaching (last round)"
    fig.suptitle(f"{title} — {_run_label(run, summary)}")
    return _save(fig, save_to)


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
    without = _select_repetition(phase_summary(run, "without_cb")["reaches"], 0)
    with_cb = phase_summary(run, "with_cb")["reaches"]
    rounds = 1 + max((int(r["repetition"]) for r in with_cb if r.get("repetition") is not None), default=0)
    panels: list[tuple[int, str, list[np.ndarray], list[Mapping[str, Any]], str]] = [
        (0, "DM alone, before training", reach_paths(phase_log(run, "without_cb"), without), without,
         fg.COLOR_WITHOUT_CB)]
    for key in sorted(k for k in snapshots if k > 0):
        reaches = _select_repetition(with_cb, key - 1)  # the reaches count their repetition from 0
        panels.append((key, f"with CB, repetition {key} of {rounds}",
                       reach_paths(phase_log(run, "with_cb"), reaches), reaches, fg.COLOR_WITH_CB))
    centre = np.asarray((with_cb or without)[0]["start"], dtype=float)
    fig = Figure(figsize=(4.0 * len(panels), 4.4), layout="constrained")
    axes = fig.subplots(1, len(panels), squeeze=False)[0]
    for n, (ax, (key, name, paths, reaches, color)) in enumerate(zip(axes, panels, strict=True)):
        metrics = snapshots.get(key, {})
        dev = metrics.get("mean_max_deviation_mm")
        title = f"({chr(ord('a') + n)}) {name}" + (f"\nmean max dev. {dev:.1f} mm" if dev is not None else "")
        _, targets = _starts_targets(reaches)
        fg.plot_star(paths, centre, targets, ax=ax, color=color, title=title)
        if n and ax.get_legend() is not None:
            ax.get_legend().remove()
    fg.share_plane_limits(axes)
    fig.suptitle(f"Radial reaching — {_run_label(run, summary)}")
    return _save(fig, save_to)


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
    fig.suptitle(f"Contour following — {_run_label(run, summary)}")
    return _save(fig, save_to)


# --- learning ---------------------------------------------------------------------------------------------


def e_pred_over_cycles(run: RunPath, save_to: RunPath | None = None) -> Figure:
    """Mean |e_pred| in x and y (mm/s) per training cycle, from ``summary.json["e_pred_per_cycle"]``
    (the paper's Fig. 5a: the discrepancy between prediction and real motion falling with training).

    A cycle is one reach (random, radial) or one lap (contour), numbered from 1 as the figures number
    repetitions (``summary.json`` counts both from 0)."""
    summary = paper_summary(run)
    cycles = summary.get("e_pred_per_cycle") or []
    if not cycles:
        raise PaperRunError(f"{run}: {SUMMARY} has no e_pred_per_cycle entries")
    c = np.array([k["cycle"] for k in cycles], dtype=float) + 1.0  # summary counts from 0; people from 1
    e = np.array([k["e_pred_mm_s"] for k in cycles], dtype=float).reshape(-1, 2)
    named = summary.get("learning_trace") or {}
    trace = np.column_stack([np.asarray(named.get(k) or [], dtype=float) for k in ("t_s", "e_x_mm_s", "e_y_mm_s")])
    fig = Figure(figsize=(11.0 if len(trace) else 7.0, 3.6), layout="constrained")
    axes = fig.subplots(1, 2 if len(trace) else 1, squeeze=False)[0]
    ax: Axes = axes[0]
    marker = "o" if len(c) <= 60 else None
    ax.plot(c, e[:, 0], marker=marker, markersize=3, color="tab:blue", label=r"$|e^{x}_{pred}|$ (camera)")
    ax.plot(c, e[:, 1], marker=marker, markersize=3, color="tab:orange", label=r"$|e^{y}_{pred}|$ (camera)")
    with_true = [k for k in cycles if "prediction_error_true_mm_s" in k]
    if with_true:
        ct = np.array([k["cycle"] for k in with_true], dtype=float) + 1.0
        et = np.array([k["prediction_error_true_mm_s"] for k in with_true], dtype=float).reshape(-1, 2)
        ax.plot(ct, et[:, 0], ls="--", color="tab:blue", label=r"$|\dot x_{cereb} - \dot x_{true}|$, x")
        ax.plot(ct, et[:, 1], ls="--", color="tab:orange", label=r"$|\dot x_{cereb} - \dot x_{true}|$, y")
    ax.set_xlabel("training cycle (lap, from 1)" if summary.get("task") == "contour"
                  else "training cycle (reach, from 1)")
    ax.xaxis.set_major_locator(MaxNLocator(integer=True))
    ax.set_ylabel("mean error [mm/s]")
    ax.set_ylim(bottom=0.0)
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize="small")
    ax.set_title(f"Sensory prediction error per cycle — {_run_label(run, summary)}", fontsize="medium")
    if len(trace):
        ax2: Axes = axes[1]
        ax2.plot(trace[:, 0], trace[:, 1], color="tab:blue", label="x")
        ax2.plot(trace[:, 0], trace[:, 2], color="tab:orange", label="y")
        ax2.set(xlabel="simulated time from the start of training [s]",
                ylabel=r"$|\dot x_{cereb} - \dot x_{true}|$ [mm/s]", ylim=(0.0, None))
        ax2.grid(True, alpha=0.3)
        ax2.legend(fontsize="small")
        ax2.set_title("Prediction against the true motion, first periods (moving mean)", fontsize="medium")
    return _save(fig, save_to)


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
    coloured) by the four assemblies x+, x−, y+, y− (the paper's Fig. 5b).

    Time is the simulated time of :func:`raster_times_s`: every control period shows the DCN spikes
    of its prediction window (the only window the log keeps), so a panel's title, its time range,
    and its axis are the same seconds; grey lines mark where each period's window starts. Each
    panel shows ``periods`` windows (the first ones of training, the last ones): the DCN fire at
    up to a few hundred Hz, and the 4 s that ``dcn_rasters.npz`` holds draw every neuron's spikes
    as one solid line."""
    summary = paper_summary(run)
    data = load_dcn_rasters(run)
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
        for (lo, hi), color in zip(DCN_ASSEMBLIES.values(), DCN_COLORS, strict=True):
            sel = (neurons >= lo) & (neurons < hi)
            fg.plot_raster(x[sel], neurons[sel], ax=ax, color=color, title=title)  # x in s (dt_ms=1 keeps it)
        fg.plot_raster([], [], ax=ax, groups=DCN_ASSEMBLIES, title=title)
        if x.size:
            ax.set_xlim(x.min(), x.max())
        ax.set_xlabel("simulated time [s]")
    window = f"each {period_ms}-ms control period's" if period_ms else "each control period's"
    fig.suptitle(f"DCN spikes of {window} prediction window (grey: period starts) — {_run_label(run, summary)}")
    return _save(fig, save_to)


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


def draw_all(run: RunPath, out_dir: RunPath) -> list[Path]:
    """Draw every figure of the run's experiment into ``out_dir/<name>.png``; returns the paths.

    Figures are closed after saving (they are plain ``Figure`` objects, so dropping them frees them)."""
    summary = paper_summary(run)
    experiment = summary.get("experiment")
    if experiment not in FIGURES:
        raise PaperRunError(f"{run}: unknown paper experiment {experiment!r}; known: {sorted(FIGURES)}")
    out_dir = Path(out_dir)
    written = []
    for name, draw in FIGURES[experiment].items():
        if name == "dcn_rasters" and not summary.get("dcn_rasters"):
            continue  # the run did not record spikes: nothing to draw, not an error
        path = out_dir / f"{name}.png"
        draw(run, save_to=path)
        written.append(path)
    return written


__all__ = [
    "DCN_ASSEMBLIES",
    "FIGURES",
    "PaperRunError",
    "contour_comparison",
    "contour_error",
    "dcn_rasters",
    "draw_all",
    "e_pred_over_cycles",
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
