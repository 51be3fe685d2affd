"""One experiment from a composed config to a finished run folder.

Order matters for robustness: everything is checked (:func:`check_job`,
the same checks the command line's preflight makes) and built *before* the first file is written.
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path
from typing import Any

from cerebellum_lab import mappings
from cerebellum_lab.jobs.job_checks import check_common
from cerebellum_lab.jobs.kinds import job_kind
from cerebellum_lab.runtime.resources import Footprint


def check_job(plain: Mapping[str, Any]) -> None:
    """Refuse (BadInputError naming the key) anything in ``plain`` that the job would fail on: what every job
    has (:func:`~cerebellum_lab.jobs.job_checks.check_common`), then its kind's own checks
    (:mod:`cerebellum_lab.jobs.kinds`). The command line's preflight runs it on every job before any starts."""
    limits = check_common(plain)
    job_kind(plain).check(plain, limits, Footprint())


def run_experiment(cfg: Any, run_dir: str | Path) -> dict[str, Any]:
    """Run the configured job and leave its files in ``run_dir``; the config becomes plain here, once.

    ``job: servo`` (the default) runs the task with the controller; ``dm_babbling`` trains a
    differential map and grades it; ``paper`` runs one of the paper's experiments with and without the
    cerebellum (:mod:`cerebellum_lab.jobs.kinds`). Raises ``ConfigError`` (before writing anything) when a
    value is out of range.
    """
    plain = mappings.plain(cfg)
    check_job(plain)
    return job_kind(plain).run(plain, Path(run_dir))
