"""What a ``-m`` sweep shows on the console when its jobs run outside the command's process.

The basic and joblib launchers' jobs print their result lines where the user sees them. Others do not:

* **Ray** prints a worker's output prefixed with ``(_run_job pid=…)``, in colour, de-duplicated (two jobs
  whose lines are the same, such as a lesion study's ``lesion=none`` and ``lesion=io`` at one seed, show
  one), and with every piece of a progress bar. The sweep turns the de-duplication off, the colour off
  when the console is not a terminal, and says where Ray keeps its session (its own folder, not the
  sweep's: a session's Unix sockets need a short path).
* **submitit** writes a job's output into ``.submitit/`` files that nobody reads.

So, for submitit (and any other launcher whose jobs' output does not reach the console), the sweep prints
each job's result line itself when the sweep ends, read from the job's ``summary.json``, in the jobs' order;
Ray's own lines, one per job once de-duplication is off, are kept (a second copy would repeat them). A job's
progress bar is off whenever the job runs in another process (:func:`in_a_worker`): in a shared console it
is noise.
"""

from __future__ import annotations

import json
import os
import sys
from pathlib import Path
from typing import Any

from cerebellum_lab.runtime.interrupt import sweep_pid

#: Launchers whose jobs' output reaches the console as it is printed.
PRINTING_LAUNCHERS = ("BasicLauncher", "JoblibLauncher", "RayLauncher")
#: Where a local Ray instance keeps its session (logs, sockets) unless ``ray.init(_temp_dir=…)`` says otherwise.
RAY_SESSION = "/tmp/ray/session_latest"

try:  # the callback needs Hydra; the helpers below do not
    from hydra.experimental.callback import Callback as _HydraCallback
except ImportError:  # pragma: no cover
    _HydraCallback = object  # type: ignore[assignment,misc]


def in_a_worker() -> bool:
    """Whether this job runs in a process other than the command's (a joblib, Ray or submitit worker)."""
    sweep = sweep_pid()
    return sweep is not None and sweep != os.getpid()


def launcher_name(config: Any) -> str:
    return str(config.hydra.launcher.get("_target_", "")).rsplit(".", 1)[-1]


def result_lines(summary: dict[str, Any], run_dir: Path) -> list[str]:
    """What a finished job prints: its summary's text and its folder (the app's lines; a sweep on submitit
    prints them again from the job's ``summary.json``)."""
    from cerebellum_lab.jobs.kinds import job_kind

    return job_kind(summary).describe(summary, run_dir)


def result_line(job_folder: Path) -> str:
    """A job's result lines, as the job printed them, joined, from its ``summary.json``; or why there are none."""
    try:
        summary = json.loads((job_folder / "summary.json").read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return f"{job_folder.name}: no summary.json (the job failed or was stopped; see its folder)"
    try:
        return " ".join(result_lines(summary, job_folder))
    except (KeyError, TypeError, ValueError):  # an interrupted job's summary lacks the metrics
        state = f"interrupted by {summary['interrupted']}" if summary.get("interrupted") else "incomplete"
        return f"{job_folder.name}: {state} (see {job_folder / 'summary.json'})"


def job_folders(sweep_dir: Path) -> list[Path]:
    """The sweep's job folders in the jobs' order (their names start with the job's number)."""
    numbered = [p for p in sweep_dir.iterdir() if p.is_dir() and p.name.split("_", 1)[0].isdigit()]
    return sorted(numbered, key=lambda p: int(p.name.split("_", 1)[0]))


class SweepConsole(_HydraCallback):  # type: ignore[misc,valid-type]
    """``hydra.callbacks.console`` (``configs/config.yaml``): the console of a sweep whose jobs do not print
    where the user sees them (module doc)."""

    def on_multirun_start(self, config: Any, **kwargs: Any) -> None:
        if launcher_name(config) != "RayLauncher":
            return
        os.environ["RAY_DEDUP_LOGS"] = "0"  # one line per job, even where two jobs' lines are the same
        if not sys.stdout.isatty():
            os.environ.setdefault("RAY_COLOR_PREFIX", "0")  # no escape codes in a file or a pipe
        init = config.hydra.launcher.get("ray", {}).get("init", {}) or {}
        where = init.get("_temp_dir") or RAY_SESSION
        if not init.get("address"):
            print(f"ray: a local Ray instance keeps its session and logs in {where} "
                  "(hydra.launcher.ray.init._temp_dir moves it); the jobs' folders are in the sweep's", flush=True)

    def on_multirun_end(self, config: Any, **kwargs: Any) -> None:
        if launcher_name(config) in PRINTING_LAUNCHERS:
            return
        sweep_dir = Path(str(config.hydra.sweep.dir))
        if not sweep_dir.is_dir():
            return
        for folder in job_folders(sweep_dir):
            print(result_line(folder), flush=True)


__all__ = ["SweepConsole", "in_a_worker", "job_folders", "result_line", "result_lines"]
