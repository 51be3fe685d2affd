"""An Optuna study run through Hydra's launcher: ask a batch, launch its jobs, tell, report, repeat.

Each batch is ``n_jobs`` trials; each trial is one job per repeat of ``average_over`` (e.g. one per
tuning seed), and its value is the mean of its jobs' objectives. All the batch's jobs go to
``launcher.launch`` at once, as Hydra's own sweepers hand them over, so the basic, joblib, submitit and
SLURM launchers all run them. A job that raises (or refuses its config, exit 2) fails its trial; the
study goes on. After each batch one line per trial (value, each job's wall time) and a progress line
(trials done of ``n_trials``, time, the best so far) are printed and appended to ``optuna.log`` in the
sweep folder. The study stops after ``n_trials`` trials, or at the first batch boundary after
``max_wall_s`` seconds (no new batch starts after it; a running one finishes).

Resuming: the study lives in ``storage`` (SQLite) under ``study_name``; a second sweep with the same
name adds ``n_trials`` more trials to it. The sampler's seed for a sweep is derived from
``sampler.seed`` and the number of trials already in the study, so a resumed sweep neither repeats
the first sweep's draws nor loses reproducibility: the same seed and the same sequence of sweeps give
the same trials. A study remembers its search space, task, repeats, objective and direction; a
sweep that differs in any of them is refused rather than mixed into it.
"""

from __future__ import annotations

import logging
import math
import time
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from cerebellum_lab.errors import BAD_INPUT_EXIT_CODE, ConfigError
from cerebellum_lab.tuning.space import SearchSpace, Settings, preset_file

log = logging.getLogger(__name__)

#: The study's user attribute that holds its fingerprint (SearchSpace.fingerprint).
FINGERPRINT = "cerebellum_lab.fingerprint"
RESULTS = "optimization_results.yaml"
LOG_FILE = "optuna.log"


class JobRefusedError(RuntimeError):
    """A trial's job refused its config (bad input: its one-line reason was printed by the job)."""


@dataclass(frozen=True)
class TimedReturn:
    """A job's return value and the wall time it took, measured in the job's own process."""

    value: Any
    wall_s: float


class TimedTask:
    """The task function as the launcher runs it: timed, and a refusal (exit 2) turned into an exception
    so that it fails its trial instead of ending the sweep. An interrupt (exit 130/143) still ends it."""

    def __init__(self, task_function: Callable[[Any], Any]) -> None:
        self.task_function = task_function

    def __call__(self, cfg: Any) -> TimedReturn:
        started = time.perf_counter()
        try:
            value = self.task_function(cfg)
        except SystemExit as stop:
            if stop.code == BAD_INPUT_EXIT_CODE:
                raise JobRefusedError("the job refused its config (its reason is the line above)") from None
            raise
        return TimedReturn(value, time.perf_counter() - started)


class MissingObjectiveError(ValueError):
    """A job's return value has no ``hydra.sweeper.objective``: a misspelled key, not a failed job."""

    def __init__(self, objective: str, keys: str):
        super().__init__(f"the job's return value has no {objective!r} (it has: {keys})")
        self.objective, self.keys = objective, keys

    def __reduce__(self):  # rebuilt from its arguments, so it survives a trip through a process pool
        return (type(self), (self.objective, self.keys))


def objective_value(value: Any, objective: str | None) -> float:
    """The number a job returned (``objective``: its key in a returned mapping, dots for nested keys)."""
    if isinstance(value, TimedReturn):
        value = value.value
    if objective is not None:
        for part in objective.split("."):
            if not isinstance(value, Mapping) or part not in value:
                keys = ", ".join(map(str, value)) if isinstance(value, Mapping) else type(value).__name__
                raise MissingObjectiveError(objective, keys)
            value = value[part]
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(float(value)):
        raise ValueError(f"the objective {objective or 'return value'} is {value!r}, not a finite number")
    return float(value)


def sqlite_url(path: Path, read_only: bool = False) -> str:
    path = path.absolute()
    return f"sqlite:///file:{path}?mode=ro&uri=true" if read_only else f"sqlite:///{path}"


def _storage_url(settings: Settings, read_only: bool = False) -> str | None:
    file = settings.sqlite_file
    return sqlite_url(file, read_only) if file is not None else settings.storage


def _quiet_optuna() -> None:
    import optuna

    optuna.logging.set_verbosity(optuna.logging.WARNING)  # this module reports the trials itself


def existing_trials(settings: Settings, fingerprint: str) -> int:
    """How many trials the study already holds (0: none yet); ConfigError if it was made for another
    search space, task or objective, or the storage is not a study database. Opens SQLite read-only."""
    import optuna
    from sqlalchemy.exc import SQLAlchemyError

    _quiet_optuna()
    file = settings.sqlite_file
    if settings.storage is None or (file is not None and not file.exists()):
        return 0
    url = _storage_url(settings, read_only=True)
    why = None
    try:
        if settings.study_name not in optuna.get_all_study_names(storage=url):
            return 0
        study = optuna.load_study(study_name=settings.study_name, storage=url)
        made_for = study.user_attrs.get(FINGERPRINT)
        count = len(study.get_trials(deepcopy=False))
    except (SQLAlchemyError, ValueError, RuntimeError) as error:
        why = str(getattr(error, "orig", None) or error).splitlines()[0][:160]
    if why is not None:  # raised here, not in the except clause: the one line is not joined to the library's
        raise ConfigError("hydra.sweeper.storage", settings.storage, f"cannot be read as an Optuna study ({why})")
    if made_for != fingerprint:
        raise ConfigError("hydra.sweeper.study_name", settings.study_name,
                          f"the study in {settings.storage} was made with another search space, task, objective or "
                          f"direction ({_difference(made_for, fingerprint)}); choose another study_name or storage")
    return count


def _difference(old: str | None, new: str) -> str:
    import json

    if old is None:
        return "it was not made by this sweeper"
    a, b = json.loads(old), json.loads(new)
    changed = [k for k in sorted(set(a) | set(b)) if a.get(k) != b.get(k)]
    return "differs in " + ", ".join(changed)


def sweep_seed(seed: int, n_existing: int) -> int:
    """The sampler's seed for a sweep that starts after ``n_existing`` trials: ``seed`` itself for a new
    study, else a value derived from both (a resumed sweep must not redraw the first sweep's values)."""
    if n_existing == 0:
        return int(seed)
    import numpy as np

    return int(np.random.SeedSequence([int(seed), int(n_existing)]).generate_state(1)[0])


def make_sampler(settings: Settings, n_existing: int) -> Any:
    from hydra.utils import instantiate

    seed = sweep_seed(int(settings.sampler["seed"]), n_existing)
    return instantiate({**settings.sampler, "seed": seed})


def _clock(seconds: float) -> str:
    seconds = int(round(seconds))
    if seconds < 60:
        return f"{seconds} s"
    minutes, seconds = divmod(seconds, 60)
    if minutes < 60:
        return f"{minutes} min {seconds:02d} s"
    hours, minutes = divmod(minutes, 60)
    return f"{hours} h {minutes:02d} min"


def _number(value: float) -> str:
    return f"{value:.4g}"


class Study:
    """One sweep of a study: the loop of :class:`~hydra_plugins.cerebellum_lab_optuna_sweeper.OptunaSweeper`."""

    def __init__(self, settings: Settings, space: SearchSpace, launcher: Any, sweep_dir: Path,
                 job_config: Mapping[str, Any]) -> None:
        self.settings, self.space, self.launcher = settings, space, launcher
        self.job_config = job_config  # the sweep's composed config (less hydra): the study's task
        self.sweep_dir = Path(sweep_dir)
        self.job_idx = 0
        self.n_existing = 0

    def say(self, line: str) -> None:
        """A progress line: stdout, and ``optuna.log`` in the sweep folder."""
        print(line, flush=True)
        with open(self.sweep_dir / LOG_FILE, "a", encoding="utf-8") as handle:
            handle.write(f"[{time.strftime('%Y-%m-%d %H:%M:%S')}] {line}\n")

    def open(self) -> Any:
        import optuna

        settings = self.settings
        fingerprint = self.space.fingerprint(settings, self.job_config)
        n_existing = existing_trials(settings, fingerprint)
        sampler = make_sampler(settings, n_existing)  # before anything is written: a sampler may refuse its settings
        file = settings.sqlite_file
        if file is not None:
            file.absolute().parent.mkdir(parents=True, exist_ok=True)
        study = optuna.create_study(study_name=settings.study_name, storage=_storage_url(settings),
                                    sampler=sampler, direction=settings.direction, load_if_exists=True)
        if n_existing == 0:
            study.set_user_attr(FINGERPRINT, fingerprint)
        self._fail_stale_trials(study)
        self.n_existing = n_existing
        return study

    @staticmethod
    def _fail_stale_trials(study: Any) -> None:
        """Mark trials left RUNNING by a sweep that was killed (SIGKILL, out of memory, a cluster's time limit)
        as failed: this sweeper is the study's only writer, so none is really running, and a sampler would
        otherwise count them as in flight forever."""
        from optuna.trial import TrialState

        for trial in study.get_trials(deepcopy=False, states=(TrialState.RUNNING,)):
            study.tell(trial.number, state=TrialState.FAIL)
            log.info(f"trial {trial.number}: left running by an earlier sweep that was stopped; marked failed")

    def run(self) -> list[Sequence[Any]]:
        """The sweep: batches until ``n_trials`` or ``max_wall_s``; the launcher's returns, batch by batch."""
        from optuna.trial import TrialState

        settings, space = self.settings, self.space
        self.sweep_dir.mkdir(parents=True, exist_ok=True)
        study = self.open()
        where = settings.storage or "memory (nothing to resume)"
        self.say(f"optuna: study {settings.study_name} in {where}: {self.n_existing} trials before this sweep; "
                 f"{settings.n_trials} more, {settings.n_jobs} per batch × {len(space.repeats)} job(s) each; "
                 f"{settings.direction} {settings.objective or 'the return value'}"
                 + (f"; wall-time budget {_clock(settings.max_wall_s)}" if settings.max_wall_s else ""))
        started = time.perf_counter()
        done, returns, stopped = 0, [], "n_trials"
        while done < settings.n_trials:
            elapsed = time.perf_counter() - started
            if settings.max_wall_s is not None and elapsed >= settings.max_wall_s:
                stopped = "max_wall_s"
                self.say(f"optuna: stopped by the wall-time budget (hydra.sweeper.max_wall_s={settings.max_wall_s:g}"
                         f" s) after {_clock(elapsed)}: {done} of {settings.n_trials} trials run, no new batch "
                         "started")
                break
            size = min(settings.n_jobs, settings.n_trials - done)
            trials: list[Any] = []
            batch_started = time.perf_counter()
            try:
                for _ in range(size):
                    trials.append(study.ask(dict(space.distributions)))
                jobs = [job for trial in trials for job in space.trial_jobs(trial.params)]
                results = self.launcher.launch(jobs, initial_job_idx=self.job_idx)
            except BaseException:  # an interrupt, or a launcher's own failure: the batch's trials failed
                for trial in trials:  # none is left RUNNING in the storage
                    trial.set_user_attr("interrupted", True)
                    study.tell(trial, state=TrialState.FAIL)
                raise
            batch_wall = time.perf_counter() - batch_started
            self.job_idx += len(jobs)
            returns.append(results)
            k = len(space.repeats)
            for i, trial in enumerate(trials):
                self._tell(study, trial, results[i * k:(i + 1) * k])
            done += size
            self._progress(study, done, time.perf_counter() - started, batch_wall)
        self._finish(study, done, stopped, time.perf_counter() - started)
        return returns

    def _tell(self, study: Any, trial: Any, results: Sequence[Any]) -> None:
        """Tell the trial's value (the mean over its jobs) or its failure, and print its line."""
        from hydra.core.utils import JobStatus
        from optuna.trial import TrialState

        values: list[float | None] = []
        walls: list[float | None] = []
        errors: list[BaseException] = []
        for result in results:
            if result.status != JobStatus.COMPLETED:
                errors.append(result._return_value)  # not .return_value: that prints Hydra's multi-line report
                values.append(None)
                walls.append(None)
                continue
            raw = result.return_value
            walls.append(raw.wall_s if isinstance(raw, TimedReturn) else None)
            try:
                values.append(objective_value(raw, self.settings.objective))
            except ValueError as failure:
                errors.append(failure)
                values.append(None)
        known = [w for w in walls if w is not None]
        trial.set_user_attr("job_folders", [_job_folder(r) for r in results])
        trial.set_user_attr("job_wall_s", walls)
        trial.set_user_attr("job_values", values)
        trial.set_user_attr("wall_s", sum(known) if known else None)
        parts = []
        for repeat, value, wall in zip(self.space.repeats, values, walls, strict=True):
            shown = _number(value) if value is not None else "failed"
            parts.append(f"{' '.join(repeat) or 'job'}: {shown}" + (f", {wall:.1f} s" if wall is not None else ""))
        jobs = f" ({'; '.join(parts)})" if len(parts) > 1 else ""
        cost = f"{sum(known):.1f} s" if known else "? s"
        params = ", ".join(f"{k}={_number(v) if isinstance(v, float) else v}" for k, v in trial.params.items())
        if errors:
            study.tell(trial, state=TrialState.FAIL)
            first = errors[0]
            if len(errors) == len(results) and all(isinstance(e, MissingObjectiveError) for e in errors):
                # every job ran and none returned the objective: the key is wrong, and every trial would fail
                raise ConfigError("hydra.sweeper.objective", first.objective, f"no job returns it; they return "
                                  f"{first.keys} (the study stops after its first trial, whose jobs are in "
                                  f"{_job_folder(results[0])})")
            why = f"{type(first).__name__}: {str(first).splitlines()[0] if str(first) else ''}"
            self.say(f"optuna: trial {trial.number} failed after {cost}{jobs}: {why[:200]}; {params}")
            return
        value = sum(v for v in values if v is not None) / len(values)
        study.tell(trial, value)
        self.say(f"optuna: trial {trial.number}: {self.settings.objective or 'value'} {_number(value)} in "
                 f"{cost}{jobs}; {params}")

    def _progress(self, study: Any, done: int, elapsed: float, batch_wall: float) -> None:
        from optuna.trial import TrialState

        trials = study.get_trials(deepcopy=False)
        complete = [t for t in trials if t.state == TrialState.COMPLETE]
        failed = sum(t.state == TrialState.FAIL for t in trials)
        best = ""
        if complete:
            b = study.best_trial
            best = f"; best {self.settings.objective or 'value'} {_number(b.value)} (trial {b.number})"
        self.say(f"optuna: {done}/{self.settings.n_trials} trials done in {_clock(elapsed)} (last batch "
                 f"{_clock(batch_wall)}){best}; study: {len(trials)} trials, {len(complete)} complete, {failed} failed")

    def _finish(self, study: Any, done: int, stopped: str, elapsed: float) -> None:
        from omegaconf import OmegaConf
        from optuna.trial import TrialState

        trials = study.get_trials(deepcopy=False)
        complete = [t for t in trials if t.state == TrialState.COMPLETE]
        results: dict[str, Any] = {
            "name": "optuna", "study_name": self.settings.study_name, "storage": self.settings.storage,
            "direction": self.settings.direction, "objective": self.settings.objective,
            "average_over": self.settings.average_over or None,
            "trials_this_sweep": done, "stopped_by": stopped, "wall_s": round(elapsed, 3),
            "study_trials": len(trials), "study_complete": len(complete),
            "study_failed": sum(t.state == TrialState.FAIL for t in trials),
            "best_trial": None, "best_value": None, "best_params": None,
        }
        if complete:
            best = study.best_trial
            results.update(best_trial=best.number, best_value=best.value, best_params=dict(best.params),
                           best_job_folders=best.user_attrs.get("job_folders"))
        path = self.sweep_dir / RESULTS
        from cerebellum_lab.storage.atomic_files import write_text_atomic

        write_text_atomic(path, OmegaConf.to_yaml(OmegaConf.create(results)))
        self._draw(trials, done)
        if not complete:
            self.say(f"optuna: no trial of the study has completed; {path} holds no best parameters")
            return
        self.say(f"optuna: best {self.settings.objective or 'value'} {_number(results['best_value'])} at trial "
                 f"{results['best_trial']} of {len(trials)}: {path}")
        if self.settings.preset_path is not None:
            task = [line for line in self.space.fixed if not line.lstrip("+~").startswith("hydra")]
            target = write_preset(self.settings, results, self.sweep_dir, task)
            self.say(f"optuna: the best parameters as a preset: {target}")


    def _draw(self, trials: Sequence[Any], done: int) -> None:
        """``optimization_history.png`` in the sweep folder: every trial of the study, the best so far."""
        from optuna.trial import TrialState

        from cerebellum_lab.tuning.history_figure import STUDY_FIGURE, plot_study

        values = [t.value if t.state == TrialState.COMPLETE else None for t in trials]
        plot_study(values, self.settings.objective or "value", self.settings.direction,
                   self.sweep_dir / STUDY_FIGURE, first_of_this_sweep=max(0, len(trials) - done))
        self.say(f"optuna: the study's history: {self.sweep_dir / STUDY_FIGURE}")


def _job_folder(result: Any) -> str | None:
    try:
        return str(result.hydra_cfg.hydra.runtime.output_dir)
    except Exception:  # noqa: BLE001 - a launcher that returns no Hydra config: the folder is unknown
        return None


def preset_text(settings: Settings, results: Mapping[str, Any], sweep_dir: Path, task: Sequence[str] = ()) -> str:
    """The best parameters as a YAML preset: the keys below ``preset.package``, nested, with a header
    that says where they come from and on what they were tuned."""
    import yaml

    prefix = f"{settings.preset_package}." if settings.preset_package else ""
    tree: dict[str, Any] = {}
    for key, value in sorted(results["best_params"].items()):
        parts = key.lstrip("+")[len(prefix):].split(".")
        node = tree
        for part in parts[:-1]:
            node = node.setdefault(part, {})
        node[parts[-1]] = value
    repeats = ", ".join(f"{k} in {list(v)}" for k, v in settings.average_over.items())
    header = [
        "# Written by the Optuna sweeper (cerebellum_lab/tuning) when a sweep ended: the best trial of the study",
        f"# {settings.study_name} ({settings.storage}), trial {results['best_trial']} of {results['study_trials']},",
        f"# {settings.objective or 'value'} = {results['best_value']:.6g} ({settings.direction}),"
        + (f" the mean over {repeats}." if repeats else ""),
        f"# Tuned on: {' '.join(task) or 'the default config'}.",
        f"# Sweep folder: {sweep_dir}",
        "# Compare it on seeds never used in tuning (README, 'Self-tuning the cerebellum'). Every key not",
        "# here keeps its hand-chosen value." + (f" Merged at {settings.preset_package}." if prefix else ""),
    ]
    return "\n".join(header) + "\n" + yaml.safe_dump(tree, sort_keys=True, default_flow_style=False)


def write_preset(settings: Settings, results: Mapping[str, Any], sweep_dir: Path, task: Sequence[str] = ()) -> Path:
    """Write the preset to ``preset.path`` (replacing an earlier one: a resumed study's best is over all its
    trials) and a copy into the sweep folder."""
    from cerebellum_lab.storage.atomic_files import write_text_atomic

    assert settings.preset_path is not None
    target = preset_file(settings.preset_path)
    text = preset_text(settings, results, sweep_dir, task)
    write_text_atomic(target, text)
    write_text_atomic(Path(sweep_dir) / target.name, text)  # the sweep folder keeps its own copy
    return target
