"""The jobs a run can be (``job:`` in the config), one registered kind each: the job's own checks, the job, its
result lines and what the app hands a sweeper. The runner, the checks, the app and the sweep console ask the
registry (:data:`JOBS`) instead of each testing the ``job`` string; an installed package adds a kind through the
entry point group ``cerebellum_lab.jobs`` (a module that calls :func:`register_job`).

The shipped kinds import their modules only when they run: a servo run never imports the paper experiment.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from cerebellum_lab.errors import ConfigError
from cerebellum_lab.plugins import Registry, provider_of
from cerebellum_lab.runtime.resources import Footprint, Limits


@dataclass(frozen=True)
class JobKind:
    """One kind of job.

    Attributes:
        check: ``check(plain, limits, footprint)``: refuse (BadInputError naming the key) what the job would
            fail on, and add its time and memory to the footprint, which it checks against the limits.
        run: ``run(plain, run_dir) -> summary``: the job, its files into ``run_dir``.
        describe: ``describe(summary, run_dir) -> lines``: what a finished job prints.
        result: ``result(summary)``: the app's return value (what a sweeper reads).
    """

    check: Callable[[Mapping[str, Any], Limits, Footprint], None]
    run: Callable[[dict[str, Any], Path], dict[str, Any]]
    describe: Callable[[dict[str, Any], Path], list[str]]
    result: Callable[[dict[str, Any]], Any]


#: The entry point group of jobs from installed packages: modules that call :func:`register_job` on import.
ENTRY_POINT_GROUP = "cerebellum_lab.jobs"
JOBS: Registry[JobKind] = Registry("job", ENTRY_POINT_GROUP)


def register_job(name: str, kind: JobKind, *, replace: bool = False) -> None:
    """Make ``job: name`` run ``kind``."""
    JOBS.add(name, kind, replace=replace, provider=provider_of(kind.run))


def job_kind(plain: Mapping[str, Any]) -> JobKind:
    """The kind of ``plain``'s ``job`` (default ``servo``); ConfigError naming the choices."""
    name = plain.get("job", "servo")
    kind = JOBS.get(name) if isinstance(name, str) else None
    if kind is None:
        raise ConfigError("job", name, f"choose one of {', '.join(JOBS.names())}")
    return kind


# --- the shipped kinds --------------------------------------------------------------------------------------

#: The task metrics a servo run hands a sweeper.
SERVO_RESULT_KEYS = ("mean_max_deviation_mm", "mean_reach_time_s", "success_rate", "max_error_mm",
                     "completion_time_s", "skipped_points")
#: What a paper experiment hands a sweeper, besides its learning_gain (the Optuna sweeper's objective).
PAPER_RESULT_KEYS = ("without_cb", "with_cb", "untrained_cb", "trained_cb", "without_cb_held_out", "reduction",
                     "learning_effect")


def _check_servo(plain: Mapping[str, Any], limits: Limits, fp: Footprint) -> None:
    from cerebellum_lab.jobs.job_checks import check_servo_job

    check_servo_job(plain, limits, fp)


def _run_servo(plain: dict[str, Any], run_dir: Path) -> dict[str, Any]:
    from cerebellum_lab.closed_loop.phase import run_phase
    from cerebellum_lab.jobs.preparation import prepared_run
    from cerebellum_lab.jobs.run_figure import draw_run_figure

    summary, result, setup = run_phase(plain, run_dir, setup=prepared_run(plain))
    setup.controller.close()
    draw_run_figure(plain, run_dir, result)
    return summary


def _describe_servo(summary: dict[str, Any], run_dir: Path) -> list[str]:
    from cerebellum_lab.closed_loop.summary import describe

    return [describe({**summary, "run_dir": str(run_dir)})]


def _check_babbling(plain: Mapping[str, Any], limits: Limits, fp: Footprint) -> None:
    from cerebellum_lab.jobs.job_checks import check_babbling_job_size

    check_babbling_job_size(plain, limits, fp)


def _run_babbling(plain: dict[str, Any], run_dir: Path) -> dict[str, Any]:
    from cerebellum_lab.jobs.dm_babbling import run_dm_babbling

    return run_dm_babbling(plain, run_dir)


def _describe_babbling(summary: dict[str, Any], run_dir: Path) -> list[str]:
    from cerebellum_lab.jobs.dm_babbling import describe_babbling

    return [describe_babbling(summary), f"Run folder: {run_dir}"]


def _check_paper(plain: Mapping[str, Any], limits: Limits, fp: Footprint) -> None:
    from cerebellum_lab.jobs.job_checks import check_paper_job

    check_paper_job(plain, limits, fp)


def _run_paper(plain: dict[str, Any], run_dir: Path) -> dict[str, Any]:
    from cerebellum_lab.jobs.paper import run_paper_experiment

    return run_paper_experiment(plain, run_dir)


def _describe_paper(summary: dict[str, Any], run_dir: Path) -> list[str]:
    from cerebellum_lab.jobs.paper import describe_paper

    return [describe_paper(summary), f"Run folder: {run_dir}"]


def _paper_result(summary: dict[str, Any]) -> dict[str, Any]:
    from cerebellum_lab.jobs.paper_measures import learning_gain

    # learning_gain: 1 − trained_cb/untrained_cb of the headline metric, the Optuna sweeper's objective
    return {**{k: summary[k] for k in PAPER_RESULT_KEYS}, "learning_gain": learning_gain(summary)}


register_job("servo", JobKind(_check_servo, _run_servo, _describe_servo,
                              lambda summary: {k: summary[k] for k in SERVO_RESULT_KEYS if k in summary}))
register_job("dm_babbling", JobKind(_check_babbling, _run_babbling, _describe_babbling,
                                    lambda summary: summary["final_grade"]))
register_job("paper", JobKind(_check_paper, _run_paper, _describe_paper, _paper_result))
