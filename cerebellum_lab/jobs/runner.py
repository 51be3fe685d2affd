"""One experiment from a composed config to a finished run folder.

Order matters for robustness: everything is checked (:func:`~cerebellum_lab.jobs.job_checks.check_job`,
the same checks the command line's preflight makes) and built *before* the first file is written.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from cerebellum_lab import mappings
from cerebellum_lab.closed_loop.phase import run_phase
from cerebellum_lab.jobs.job_checks import check_job
from cerebellum_lab.jobs.preparation import prepared_run
from cerebellum_lab.jobs.run_figure import draw_run_figure


def run_experiment(cfg: Any, run_dir: str | Path) -> dict[str, Any]:
    """Run the configured job and leave its files in ``run_dir``.

    ``job: servo`` (the default) runs the task with the controller; ``dm_babbling`` trains a
    differential map and grades it; ``paper`` runs one of the paper's experiments with and without the
    cerebellum. Raises ``ConfigError`` (before writing anything) when a value is out of range.
    """
    plain = mappings.plain(cfg)
    check_job(plain)
    job = plain.get("job", "servo")
    if job == "dm_babbling":
        from cerebellum_lab.jobs.dm_babbling import run_dm_babbling

        return run_dm_babbling(plain, Path(run_dir))
    if job == "paper":
        from cerebellum_lab.jobs.paper import run_paper_experiment

        return run_paper_experiment(plain, Path(run_dir))
    if job != "servo":
        from cerebellum_lab.errors import ConfigError

        raise ConfigError("job", job, "choose one of servo, dm_babbling, paper")
    summary, result, setup = run_phase(plain, Path(run_dir), setup=prepared_run(plain))
    setup.controller.close()
    draw_run_figure(plain, Path(run_dir), result)
    return summary
