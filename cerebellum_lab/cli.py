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

import os
import sys
from contextlib import suppress
from pathlib import Path
from typing import Any

import hydra
from hydra.core.hydra_config import HydraConfig
from omegaconf import DictConfig, open_dict

from cerebellum_lab.closed_loop.task_registry import load_task_plugins
from cerebellum_lab.config.help import group_options, register_helps
from cerebellum_lab.config.renamed_keys import renamed_overrides
from cerebellum_lab.config.schema import register_schemas
from cerebellum_lab.config.sweep_cores import share_cores_in_sweeps
from cerebellum_lab.console import report
from cerebellum_lab.control import load_plugins
from cerebellum_lab.errors import BAD_INPUT_EXIT_CODE
from cerebellum_lab.guards.interrupt import (
    exit_if_the_sweep_is_gone,
    mark_sweep_process,
    stop_at_safe_points,
    stop_when_the_sweep_is_gone,
)
from cerebellum_lab.guards.one_line import bad_input_exits, run_with_clear_errors
from cerebellum_lab.guards.preflight import preflight, run_in_claimed_folder, split_argv
from cerebellum_lab.jobs.job_checks import OPEN_MAPPINGS, check_job
from cerebellum_lab.jobs.runner import run_experiment
from cerebellum_lab.paths import CONFIG_DIR, CONFIG_SEARCH_PATH
from cerebellum_lab.plugins import PluginConflictError
from cerebellum_lab.storage.provenance import print_version_if_asked, record_command
from cerebellum_lab.sweep_console import in_a_worker, result_lines

CHECKED_GROUPS = ("task", "controller", "robot", "experiment", "lesion", "paper_dm")
PROG = "cerebellum-lab"


def load_all_plugins() -> None:
    """The installed packages' controllers and tasks (and the tasks' schemas), before any config is composed."""
    load_plugins()
    load_task_plugins()


register_schemas()
# At import too, for the launcher's workers, which import this module to run _app and never run main().
# Two packages that register one name are refused by main() (it loads them again inside its one-line
# guard; a failed load is not cached), not here, where it would be a traceback from inside an import; a
# worker meets the conflict, in its job's guard, when it looks the name up.
with suppress(PluginConflictError):
    load_all_plugins()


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
    if summary.get("job") == "paper":
        from cerebellum_lab.jobs.paper_measures import learning_gain

        # learning_gain: 1 − trained_cb/untrained_cb of the headline metric, the Optuna sweeper's objective
        conditions = ("without_cb", "with_cb", "untrained_cb", "trained_cb", "without_cb_held_out", "reduction",
                      "learning_effect")
        return {**{k: summary[k] for k in conditions}, "learning_gain": learning_gain(summary)}
    if summary.get("job") == "dm_babbling":
        return summary["final_grade"]
    keys = ("mean_max_deviation_mm", "mean_reach_time_s", "success_rate", "max_error_mm", "completion_time_s",
            "skipped_points")
    return {k: summary[k] for k in keys if k in summary}


def main() -> None:
    """Console-script entry point (``cerebellum_lab.cli:main``)."""
    os.environ.setdefault("HYDRA_FULL_ERROR", "1")
    print_version_if_asked(PROG, sys.argv[1:])
    with bad_input_exits(PROG):  # every job checked and its folder claimed before Hydra writes anything
        load_all_plugins()  # a name two installed packages register: its one line, exit 2
        user_dir = split_argv(sys.argv[1:]).config_dir
        if user_dir and Path(user_dir).is_dir():
            register_helps((Path(user_dir),))  # --help lists the entries of the user's folder too
        err = check_group_overrides(sys.argv[1:])
        if err is not None:
            print(err, file=sys.stderr)
            sys.exit(BAD_INPUT_EXIT_CODE)
        argv = preflight(renamed_overrides(sys.argv[1:]), CONFIG_DIR, "config", check_job, job_name="cli",
                         open_mappings=OPEN_MAPPINGS)
    record_command(list(sys.argv))
    mark_sweep_process()
    sys.argv = [sys.argv[0], *argv]
    run_in_claimed_folder(lambda: run_with_clear_errors(_app, prog=PROG), argv)


if __name__ == "__main__":
    main()
