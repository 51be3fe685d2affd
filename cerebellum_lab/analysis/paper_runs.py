"""Reading a paper run folder (``cerebellum-lab experiment=paper/...`` or ``paper3d/...``) for its figures: the
top-level and phase summaries, the phases' logs (cached), the reaches' paths, where the newest runs are, and how a
figure is saved and labelled. Files only, never live controller objects, so that a figure can be redrawn from an
archived run; the planar figures (:mod:`~cerebellum_lab.analysis.paper_figures`) and the 3-D ones
(:mod:`~cerebellum_lab.analysis.paper_figures_3d`) share it.
"""

from __future__ import annotations

import json
import os
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np
from matplotlib.figure import Figure

from cerebellum_lab.analysis import figures as fg
from cerebellum_lab.errors import BadInputError
from cerebellum_lab.recording import read_run
from cerebellum_lab.storage.run_dir import LOG, SUMMARY, read_summary

RunPath = str | Path


class PaperRunError(BadInputError):
    """A folder is not a paper run, or misses a file a figure needs (message names both)."""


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
    """The newest finished paper run of each experiment under ``root`` (by summary.json's mtime), a planar and a
    3-D one apart (``experiment=paper3d/*``), sorted by experiment, the planar first."""
    newest: dict[tuple[str, int], tuple[float, Path]] = {}
    for path in root.rglob(SUMMARY):
        summary = _is_paper_run(path.parent)
        if summary is None or not isinstance(summary.get("experiment"), str):
            continue
        key = (summary["experiment"], 3 if summary.get("task_dim") == 3 else 2)
        mtime = path.stat().st_mtime
        if key not in newest or mtime > newest[key][0]:
            newest[key] = (mtime, path.parent)
    return [newest[k][1] for k in sorted(newest, key=lambda k: (k[1], k[0]))]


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


def is_contour(summary: Mapping[str, Any]) -> bool:
    """Whether a summary is a contour run's (``task=contour`` or its 3-D form ``contour3d``): its experiment, or
    for a phase's summary its metric."""
    return summary.get("experiment") == "contour" or "max_error_mm" in summary or summary.get("task") == "contour"


def comparison_reaches(run: RunPath, summary: Mapping[str, Any]) -> dict[str, list[Mapping[str, Any]]]:
    """The reaches each condition is judged on: radial uses the first DM-alone repetition and the
    last CB round (what ``summary.with_cb`` reports); random reaching uses every reach."""
    without = phase_summary(run, "without_cb")["reaches"]
    with_cb = phase_summary(run, "with_cb")["reaches"]
    if summary.get("experiment") == "radial":
        reps = [r.get("repetition") for r in with_cb if r.get("repetition") is not None]
        without = select_repetition(without, 0)
        with_cb = select_repetition(with_cb, max(reps) if reps else None)
    return {"without_cb": without, "with_cb": with_cb}


def reach_paths(log: Mapping[str, Mapping[str, np.ndarray]], reaches: Sequence[Mapping[str, Any]]) -> list[np.ndarray]:
    """True end-effector xy [K, 2] (m) between each reach's ``t_start`` and ``t_end``."""
    if "/ee/true" not in log:
        raise PaperRunError("the run log has no /ee/true topic")
    t, xy = log["/ee/true"]["t"], log["/ee/true"]["xy"]
    return [xy[(t >= float(r["t_start"]) - 1e-9) & (t <= float(r["t_end"]) + 1e-9)] for r in reaches]


def select_repetition(reaches: Sequence[Mapping[str, Any]], repetition: int | None) -> list[Mapping[str, Any]]:
    """The reaches of one repetition (radial), or all when reaches carry no repetition."""
    if repetition is None or not any("repetition" in r for r in reaches):
        return list(reaches)
    return [r for r in reaches if r.get("repetition") == repetition]


def starts_targets(reaches: Sequence[Mapping[str, Any]]) -> tuple[np.ndarray, np.ndarray]:
    return (np.array([r["start"] for r in reaches], dtype=float).reshape(-1, 2),
            np.array([r["target"] for r in reaches], dtype=float).reshape(-1, 2))


def save_figure(fig: Figure, save_to: RunPath | None) -> Figure:
    if save_to is not None:
        save_to = Path(save_to)
        save_to.parent.mkdir(parents=True, exist_ok=True)
        fig.savefig(save_to, dpi=fg.DPI)
    return fig


def run_label(run: RunPath, summary: Mapping[str, Any]) -> str:
    return f"{summary.get('experiment')} · seed {summary.get('seed')} · camera delay {summary.get('camera_delay')}"


__all__ = ["PaperRunError", "RUNS_ENV", "RunPath", "comparison_reaches", "find_runs", "is_contour", "paper_summary",
           "phase_log", "phase_summary", "reach_paths", "run_label", "save_figure", "select_repetition",
           "starts_targets"]
