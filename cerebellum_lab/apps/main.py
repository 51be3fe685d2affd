"""``cerebellum-lab``: run one experiment (or a Hydra sweep) from configs/ and leave a run folder.

    cerebellum-lab task=radial controller=jacobian robot.camera.delay_periods=3 seed=1
    cerebellum-lab -m seed=0,1 hydra/launcher=joblib
    cerebellum-lab -m experiment=classical_table

The app's return value (what a sweeper reads): for a paper experiment its four conditions' metrics,
the reductions, ``learning_effect`` and ``learning_gain`` (1 − trained_cb/untrained_cb of the task's
headline metric on held-out targets: > 0 when the cerebellum's learning helps; the objective of
``experiment=study/tune_cb``); for a servo run its task metrics; for DM babbling its final grade.

Bad input ends with one line on stderr naming the key and what is allowed, and a non-zero exit:
unknown group choices are caught before Hydra starts (Hydra's own message lists its search path),
range errors (``ConfigError``) inside the job.
"""

from __future__ import annotations

import sys
from pathlib import Path
from typing import Any

import hydra
from hydra.core.hydra_config import HydraConfig
from omegaconf import DictConfig, open_dict

from cerebellum_lab.apps.hydra_start import load_plugins_at_import, start_hydra_app
from cerebellum_lab.apps.sweep_console import in_a_worker, result_lines
from cerebellum_lab.config.help import group_options, register_helps
from cerebellum_lab.config.renamed_keys import renamed_overrides
from cerebellum_lab.config.sweep_cores import share_cores_in_sweeps
from cerebellum_lab.console import report
from cerebellum_lab.errors import BAD_INPUT_EXIT_CODE
from cerebellum_lab.guards.one_line import bad_input_exits
from cerebellum_lab.guards.preflight import split_argv
from cerebellum_lab.jobs.job_checks import OPEN_MAPPINGS
from cerebellum_lab.jobs.kinds import job_kind
from cerebellum_lab.jobs.runner import check_job, run_experiment
from cerebellum_lab.paths import CONFIG_DIR, CONFIG_SEARCH_PATH  # noqa: F401 - CONFIG_DIR: the tests' import
from cerebellum_lab.runtime.interrupt import (
    exit_if_the_sweep_is_gone,
    mark_sweep_process,
    stop_at_safe_points,
    stop_when_the_sweep_is_gone,
)

CHECKED_GROUPS = ("task", "controller", "robot", "experiment", "lesion", "paper_dm")
PROG = "cerebellum-lab"


load_plugins_at_import()  # for the launcher's workers too, which import this module and never run main()


def check_group_overrides(argv: list[str]) -> str | None:
    """The one-line error for an override that picks an unknown group entry, or None."""
    user_dir = split_argv(argv).config_dir
    extra = (Path(user_dir),) if user_dir else ()
    for arg in argv:
        if arg.startswith("-") or "=" not in arg:
            continue
        key, value = arg.split("=", 1)
        key = key.lstrip("+~")
        if key.startswith("override "):
            key = key[len("override "):].strip()
        key = key.lstrip("/")
        if key not in CHECKED_GROUPS or "(" in value:
            continue
        options = group_options(key, extra)
        for v in value.split(","):
            v = v.strip()
            if key == "experiment" and v in ("null", ""):
                continue
            if v not in options:
                return f"{PROG}: error: {key}={v}: unknown {key}; choose one of: {', '.join(options)}"
    return None


@hydra.main(config_path=CONFIG_SEARCH_PATH, config_name="config", version_base="1.3")
def _app(cfg: DictConfig) -> Any:
    run_dir = Path(HydraConfig.get().runtime.output_dir)
    share_cores_in_sweeps(cfg)
    stop_when_the_sweep_is_gone()  # a joblib worker whose sweep was killed stops at its next safe point
    if in_a_worker():  # a progress bar in a console that other jobs share is noise (sweep_console)
        with open_dict(cfg):
            cfg.progress = False
    try:
        with bad_input_exits(PROG, run_folder=run_dir), stop_at_safe_points():
            summary = run_experiment(cfg, run_dir)
    except SystemExit:  # the one line of a refusal or an interrupt is printed: leave as an orphan would
        exit_if_the_sweep_is_gone()
        raise
    exit_if_the_sweep_is_gone()  # after the job's files; an unexpected error keeps its traceback
    report(*result_lines(summary, run_dir))
    return job_kind(summary).result(summary)


def _own_checks(argv: list[str]) -> list[str]:
    """Before the preflight (the plugins are loaded): the user's --help entries, unknown group choices, and the
    renamed keys."""
    user_dir = split_argv(argv).config_dir
    if user_dir and Path(user_dir).is_dir():
        register_helps((Path(user_dir),))  # --help lists the entries of the user's folder too
    err = check_group_overrides(argv)
    if err is not None:
        print(err, file=sys.stderr)
        sys.exit(BAD_INPUT_EXIT_CODE)
    return renamed_overrides(argv)


def main() -> None:
    """Console-script entry point (``cerebellum_lab.apps.main:main``)."""
    # job_name "cli": the Hydra log's name (<run>/cli.log), as before the apps had a package of their own
    start_hydra_app(PROG, _app, "config", check_job, "cli", before=_own_checks, open_mappings=OPEN_MAPPINGS,
                    after_checks=mark_sweep_process)


if __name__ == "__main__":
    main()
