"""The Optuna sweeper (hydra/sweeper=optuna) end to end, through the cerebellum-lab command.

The sweeps are tiny: a jacobian controller on two radial reaches (each job ~0.1 s), the search space over
the task's speed, tolerance and order, chosen by an experiment file in a --config-dir that selects the
sweeper itself (so the test also shows Hydra honours a sweeper chosen inside an experiment file). The
study lives in SQLite; a second sweep resumes it. The bad search-space values are in
tests/bad_input/cases.yaml (one line, exit 2, nothing on disk); here the ones that need a study first.
"""

from __future__ import annotations

import contextlib
import hashlib
import os
import subprocess
import sys
import tempfile
from pathlib import Path

import pytest
import yaml

EXE = str(Path(sys.executable).parent / "cerebellum-lab")
TINY = """# @package _global_
defaults:
  - override /hydra/sweeper: optuna
  - override /task: radial
  - override /controller: jacobian
task: {repetitions: 1, n_targets: 2}
figures: false
progress: false
log_mcap: false
hydra:
  sweeper:
    study_name: tiny
    direction: minimize
    objective: mean_reach_time_s
    n_trials: 3
    sampler: {n_startup_trials: 2}   # trials from the third on are TPE's, not its random start
    preset: {path: preset/tuned.yaml, package: task}
    params:
      task.speed: interval(0.005, 0.02)
      task.tolerance: tag(log, interval(0.0005, 0.002))
      task.order: choice(by_target, by_round)
"""


def _folder(tmp_path_factory: pytest.TempPathFactory, name: str) -> Path:
    folder = tmp_path_factory.mktemp(name)
    (folder / "cfg" / "experiment").mkdir(parents=True)
    (folder / "cfg" / "experiment" / "tiny_optuna.yaml").write_text(TINY, encoding="utf-8")
    return folder


def sweep(cwd: Path, *args: str, timeout: int = 120) -> subprocess.CompletedProcess:
    env = {k: v for k, v in os.environ.items() if k != "HYDRA_FULL_ERROR"}
    return subprocess.run([EXE, "-m", "--config-dir", "cfg", "experiment=tiny_optuna", *args], cwd=cwd,
                          capture_output=True, text=True, timeout=timeout, env=env)


def trials(cwd: Path, name: str = "tiny") -> list:
    import optuna

    optuna.logging.set_verbosity(optuna.logging.WARNING)
    storage = f"sqlite:///{cwd / 'runs' / 'optuna' / f'{name}.db'}"
    return optuna.load_study(study_name=name, storage=storage).get_trials()


def sweep_folders(cwd: Path) -> list[Path]:
    return sorted((cwd / "runs" / "multirun").iterdir()) if (cwd / "runs" / "multirun").is_dir() else []


@pytest.fixture(scope="module")
def resumed(tmp_path_factory: pytest.TempPathFactory) -> dict:
    """A study of 3 trials, then the same command again with 2 more."""
    cwd = _folder(tmp_path_factory, "optuna_resume")
    first = sweep(cwd)
    assert first.returncode == 0, first.stderr[-3000:]
    after_first = [dict(t.params) for t in trials(cwd)]
    second = sweep(cwd, "hydra.sweeper.n_trials=2")
    assert second.returncode == 0, second.stderr[-3000:]
    return {"cwd": cwd, "first": first, "second": second, "after_first": after_first, "trials": trials(cwd)}


def test_a_sweep_runs_its_trials_through_the_launcher_and_resumes_the_study(resumed):
    from optuna.trial import TrialState

    study = resumed["trials"]
    assert [t.number for t in study] == [0, 1, 2, 3, 4]  # 3 + 2: the second sweep added to the study
    assert all(t.state == TrialState.COMPLETE for t in study)
    params = [tuple(sorted(t.params.items())) for t in study]
    assert len(set(params)) == 5  # the resumed sweep repeats none of the first sweep's draws
    assert [dict(t.params) for t in study[:3]] == resumed["after_first"]  # and leaves those as they were
    first, second = resumed["first"].stdout, resumed["second"].stdout
    assert "0 trials before this sweep" in first and "3/3 trials done" in first
    assert "3 trials before this sweep" in second and "2/2 trials done" in second
    assert "study: 5 trials, 5 complete, 0 failed" in second
    for number in (3, 4):  # a line per trial with its value and its cost
        line = next(ln for ln in second.splitlines() if ln.startswith(f"optuna: trial {number}: "))
        assert "mean_reach_time_s" in line and " s; task.speed=" in line
    for t in study:  # every job's folder and wall time are kept with its trial
        (folder,) = t.user_attrs["job_folders"]
        assert (Path(folder) / "summary.json").is_file() and t.user_attrs["wall_s"] > 0
    folders = sweep_folders(resumed["cwd"])
    assert len(folders) == 2
    results = yaml.safe_load((folders[-1] / "optimization_results.yaml").read_text())
    best = min(study, key=lambda t: t.value)
    assert (results["best_trial"], results["best_value"], results["study_trials"]) == (best.number, best.value, 5)
    assert results["best_params"] == best.params and results["stopped_by"] == "n_trials"
    assert (folders[-1] / "multirun.yaml").is_file() and "2/2 trials done" in (folders[-1] / "optuna.log").read_text()
    for folder in folders:  # each sweep draws the study's history (the resumed one: all 5 trials)
        assert (folder / "optimization_history.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert "the study's history" in second
    preset = yaml.safe_load((resumed["cwd"] / "preset" / "tuned.yaml").read_text())
    assert preset == {k.split(".", 1)[1]: v for k, v in best.params.items()}  # the keys below task


def test_the_same_seed_gives_the_same_trials(resumed, tmp_path_factory):
    again = _folder(tmp_path_factory, "optuna_same_seed")
    p = sweep(again)
    assert p.returncode == 0, p.stderr[-3000:]
    assert [dict(t.params) for t in trials(again)] == resumed["after_first"]
    assert [t.value for t in trials(again)] == [t.value for t in resumed["trials"][:3]]


def test_the_wall_time_budget_stops_the_study_cleanly(resumed, tmp_path_factory):
    cwd = _folder(tmp_path_factory, "optuna_wall")
    p = sweep(cwd, "hydra.sweeper.n_trials=500", "hydra.sweeper.max_wall_s=1.5", "hydra.sweeper.sampler.seed=1")
    assert p.returncode == 0, p.stderr[-3000:]
    (line,) = [ln for ln in p.stdout.splitlines() if "wall-time budget (hydra.sweeper.max_wall_s=1.5 s)" in ln]
    done = len(trials(cwd))
    assert 1 <= done < 500 and f": {done} of 500 trials run, no new batch started" in line
    (folder,) = sweep_folders(cwd)
    results = yaml.safe_load((folder / "optimization_results.yaml").read_text())
    assert results["stopped_by"] == "max_wall_s" and results["trials_this_sweep"] == done
    assert results["best_params"] is not None
    assert dict(trials(cwd)[0].params) != resumed["after_first"][0]  # another sampler seed, other draws


def test_a_study_of_another_search_space_is_refused_and_left_as_it_was(resumed):
    cwd = resumed["cwd"]
    db = cwd / "runs" / "optuna" / "tiny.db"
    before, folders = hashlib.sha256(db.read_bytes()).hexdigest(), sweep_folders(cwd)
    p = sweep(cwd, "task.speed=interval(0.005,0.03)")
    lines = [ln for ln in p.stderr.splitlines() if ln.strip()]
    assert p.returncode == 2 and len(lines) == 1, p.stderr
    assert lines[0].startswith("cerebellum-lab: error: hydra.sweeper.study_name=tiny: ") and "distributions" in lines[0]
    assert hashlib.sha256(db.read_bytes()).hexdigest() == before and sweep_folders(cwd) == folders


def test_a_study_of_another_task_is_refused_whichever_way_it_is_given(resumed):
    """The study's task is its composed config: a changed value is another study (refused), however the
    experiment file or the command line says it."""
    cwd = resumed["cwd"]
    db = cwd / "runs" / "optuna" / "tiny.db"
    before = hashlib.sha256(db.read_bytes()).hexdigest()
    p = sweep(cwd, "task.timeout_s=31")
    lines = [ln for ln in p.stderr.splitlines() if ln.strip()]
    assert p.returncode == 2 and len(lines) == 1 and "task" in lines[0], p.stderr
    assert hashlib.sha256(db.read_bytes()).hexdigest() == before


def test_trials_run_in_parallel_on_joblib_with_each_job_timed(tmp_path_factory):
    cwd = _folder(tmp_path_factory, "optuna_joblib")
    p = sweep(cwd, "hydra/launcher=joblib", "hydra.launcher.n_jobs=2", "hydra.sweeper.n_jobs=2",
              "hydra.sweeper.n_trials=2", "hydra.sweeper.average_over={seed:[3,4]}", timeout=240)
    assert p.returncode == 0, p.stderr[-3000:]
    study = trials(cwd)
    assert len(study) == 2 and all(len(t.user_attrs["job_wall_s"]) == 2 for t in study)
    assert all(t.value == pytest.approx(sum(t.user_attrs["job_values"]) / 2) for t in study)
    assert "(seed=3: " in p.stdout and "; seed=4: " in p.stdout and "2/2 trials done" in p.stdout
    folders = {Path(f).name for t in study for f in t.user_attrs["job_folders"]}
    assert len(folders) == 4 and {f.rsplit("_", 1)[1] for f in folders} == {"seed3", "seed4"}


# --- in-process: the search-space grammar, the job wrapper, the tuning experiments ---------------------

def _space(*arguments: str, **settings):
    from hydra.core.override_parser.overrides_parser import OverridesParser

    from cerebellum_lab.tuning.space import check_settings, search_space

    node = {"n_trials": 2, "n_jobs": 1, "direction": "maximize", "study_name": "s", "storage": None,
            "sampler": {"_target_": "optuna.samplers.TPESampler", "seed": 0}, **settings}
    return search_space(list(arguments), check_settings(node), OverridesParser.create())


def _levels(space) -> dict:
    """Each parameter's levels, from its distribution: a range's two ends, a choice's values."""
    from optuna.distributions import CategoricalDistribution

    return {k: list(d.choices) if isinstance(d, CategoricalDistribution) else [d.low, d.high]
            for k, d in space.distributions.items()}


def _assert_every_pair_meets(rows: list[dict], levels: dict) -> None:
    """Every pair of parameters takes every pair of their levels together in some row of ``rows``."""
    keys = list(levels)
    assert len(keys) >= 2
    for i, a in enumerate(keys):
        for b in keys[i + 1:]:
            met = {(row[a], row[b]) for row in rows}
            missing = {(x, y) for x in levels[a] for y in levels[b]} - met
            assert not missing, (a, b, missing)


def test_the_search_space_reads_hydras_sweep_grammar():
    from optuna.distributions import CategoricalDistribution, FloatDistribution, IntDistribution

    space = _space("a=interval(1,2)", "b=tag(log,interval(0.001,1))", "c=range(1,5)", "d=choice(x,y)", "e=3,4",
                   "f=range(0.1,0.4,0.1)", "g=7", "a=interval(1,3)", average_over={"seed": [5, 6]})
    d = space.distributions
    assert d["a"] == FloatDistribution(1.0, 3.0)  # the last one given wins
    assert d["b"] == FloatDistribution(0.001, 1.0, log=True)
    assert d["c"] == IntDistribution(1, 4)  # as Hydra's basic sweeper reads range: the stop is excluded
    assert d["d"] == CategoricalDistribution(["x", "y"]) and d["e"] == CategoricalDistribution([3, 4])
    assert isinstance(d["f"], FloatDistribution) and d["f"].step == pytest.approx(0.1)
    assert space.fixed == ["g=7"] and space.repeats == [["seed=5"], ["seed=6"]]
    jobs = space.representatives()  # a pairwise covering of six ranges and choices of two, and the centre
    assert len(jobs) == 8 + 1 and all(job[0] == "g=7" for job in jobs)  # not 2^6 + 1
    corners = [values for what, values in space.preflight_points() if what == "corner"]
    assert len(corners) == 8 and len({tuple(c.values()) for c in corners}) == 8
    _assert_every_pair_meets(corners, _levels(space))
    assert "a=1.0" in jobs[0] and "c=1" in jobs[0] and "d=x" in jobs[0] and jobs[0][-1] == "seed=5"  # all low
    assert "a=3.0" in jobs[1] and "c=4" in jobs[1] and "d=y" in jobs[1] and jobs[1][-1] == "seed=6"  # all high
    assert "a=2.0" in jobs[-1] and "c=3" in jobs[-1] and "b=0.03162277660168379" in jobs[-1]  # the centre (log: b)
    from cerebellum_lab.errors import ConfigError

    with pytest.raises(ConfigError, match="search space is empty"):
        _space("a=interval(1,2)", "a=5")  # a fixed value after the range replaces it


def test_a_shuffled_space_and_a_sampler_outside_the_list_are_refused():
    from cerebellum_lab.errors import ConfigError

    for shuffled in ("a=shuffle(range(1,5))", "a=shuffle(x,y,z)"):
        with pytest.raises(ConfigError, match="shuffle"):
            _space(shuffled)
    with pytest.raises(ConfigError, match=r"sampler\._target_"):  # importable below optuna.samplers, not a sampler
        _space("a=interval(1,2)", sampler={"_target_": "optuna.samplers._tpe.sampler.np.load", "seed": 0})


def test_trials_a_killed_sweep_left_running_are_marked_failed_on_resume(tmp_path):
    import optuna
    from optuna.trial import TrialState

    from cerebellum_lab.tuning.study import Study

    study = optuna.create_study(study_name="s", storage=f"sqlite:///{tmp_path / 's.db'}")
    study.ask()  # a trial the killed sweep had started: RUNNING in the database for ever
    Study._fail_stale_trials(study)
    assert [t.state for t in study.get_trials()] == [TrialState.FAIL]


def test_a_refused_job_fails_its_trial_and_an_interrupt_still_ends_the_sweep():
    from cerebellum_lab.tuning.study import JobRefusedError, TimedReturn, TimedTask, objective_value

    def refuse(cfg):
        raise SystemExit(2)

    def interrupted(cfg):
        raise SystemExit(130)

    with pytest.raises(JobRefusedError):
        TimedTask(refuse)({})
    with pytest.raises(SystemExit) as stop:
        TimedTask(interrupted)({})
    assert stop.value.code == 130
    timed = TimedTask(lambda cfg: {"a": {"b": 0.25}})({})
    assert isinstance(timed, TimedReturn) and timed.wall_s >= 0
    assert objective_value(timed, "a.b") == 0.25
    with pytest.raises(ValueError, match="not a finite number"):
        objective_value({"learning_gain": None}, "learning_gain")


def test_an_objective_that_no_job_returns_stops_the_study_after_its_first_trial(tmp_path_factory):
    cwd = _folder(tmp_path_factory, "optuna_objective")
    p = sweep(cwd, "hydra.sweeper.objective=mean_reach_time")
    assert p.returncode == 2
    lines = [line for line in p.stderr.strip().splitlines() if line.strip()]
    assert lines[-1].startswith("cerebellum-lab: error: hydra.sweeper.objective=mean_reach_time: no job returns it; "
                                "they return mean_max_deviation_mm, mean_reach_time_s, success_rate")
    assert "Traceback" not in p.stderr
    assert len(trials(cwd)) == 1  # not three failed trials
    jobs = [f for f in sweep_folders(cwd)[0].iterdir() if f.is_dir() and f.name[0].isdigit()]
    assert len(jobs) == 1


def test_a_failed_trial_is_marked_failed_and_the_study_goes_on(tmp_path):
    """A Study driven by a launcher whose second job raises and whose third refuses its config: both
    trials fail, the others are told, the results name the best of those that completed."""
    from hydra.core.utils import JobReturn, JobStatus
    from optuna.trial import TrialState

    from cerebellum_lab.tuning.space import check_settings
    from cerebellum_lab.tuning.study import JobRefusedError, Study, TimedReturn

    class Launcher:
        def __init__(self):
            self.calls = 0

        def launch(self, jobs, initial_job_idx):
            self.calls += 1
            ret = JobReturn()
            if self.calls == 2:
                ret.status, ret.return_value = JobStatus.FAILED, RuntimeError("the job crashed")
            elif self.calls == 3:
                ret.status, ret.return_value = JobStatus.FAILED, JobRefusedError("refused")
            else:
                ret.status, ret.return_value = JobStatus.COMPLETED, TimedReturn({"m": float(self.calls)}, 0.5)
            return [ret]

    settings = check_settings({"n_trials": 4, "n_jobs": 1, "direction": "minimize", "objective": "m",
                               "study_name": "s", "storage": f"sqlite:///{tmp_path / 's.db'}",
                               "sampler": {"_target_": "optuna.samplers.RandomSampler", "seed": 0}})
    space = _space("a=interval(1,2)", **{k: getattr(settings, k) for k in ("direction", "objective", "study_name",
                                                                            "storage")})
    Study(settings, space, Launcher(), tmp_path, {"task": {"name": "radial"}}).run()
    import optuna

    study = optuna.load_study(study_name="s", storage=settings.storage)
    assert [t.state for t in study.trials] == [TrialState.COMPLETE, TrialState.FAIL, TrialState.FAIL,
                                               TrialState.COMPLETE]
    log = (tmp_path / "optuna.log").read_text()
    assert "trial 1 failed after ? s: RuntimeError: the job crashed" in log and "JobRefusedError: refused" in log
    assert "study: 4 trials, 2 complete, 2 failed" in log
    results = yaml.safe_load((tmp_path / "optimization_results.yaml").read_text())
    assert (results["best_trial"], results["best_value"], results["study_failed"]) == (0, 1.0, 2)


def _tune_cb_base(*overrides: str):
    """The composed base config (with hydra) and the preflight's jobs of `-m experiment=study/tune_cb …`."""
    from hydra import initialize_config_dir
    from hydra.core.global_hydra import GlobalHydra
    from hydra.core.override_parser.overrides_parser import OverridesParser

    import cerebellum_lab.apps.main  # noqa: F401 - registers the schemas
    from cerebellum_lab.guards import preflight as pf
    from cerebellum_lab.paths import CONFIG_DIR

    # the study's storage (runs/optuna/…) is relative to the working folder: an empty one, never the checkout's
    # own runs/, whose studies a user made with other versions of the configs
    GlobalHydra.instance().clear()
    try:
        with tempfile.TemporaryDirectory() as empty, contextlib.chdir(empty), \
                initialize_config_dir(str(CONFIG_DIR), version_base="1.3", job_name="cli"):
            parser = OverridesParser.create(config_loader=GlobalHydra.instance().config_loader())
            return pf._job_configs("config", pf.split_argv(["-m", "experiment=study/tune_cb", *overrides]), parser)
    finally:
        GlobalHydra.instance().clear()


def test_tune_cb_searches_keys_that_exist_and_every_pair_of_range_ends_passes_the_job_checks(tmp_path, monkeypatch):
    """The preflight of `cerebellum-lab -m experiment=study/tune_cb`: settings, space, and one job per
    corner of a pairwise covering of its ten ranges (every pair at every pair of ends) and one at the
    centre, each composed and checked as the command does."""
    import cerebellum_lab.apps.main  # noqa: F401 - registers the schemas
    from cerebellum_lab.guards.preflight import preflight
    from cerebellum_lab.jobs.job_checks import OPEN_MAPPINGS
    from cerebellum_lab.jobs.runner import check_job
    from cerebellum_lab.paths import CONFIG_DIR

    monkeypatch.chdir(tmp_path)  # the preflight claims the sweep folder (runs/multirun/…) when every job passes
    base, jobs, points = _tune_cb_base()
    sweeper = base.hydra.sweeper
    assert sweeper._target_.endswith("OptunaSweeper") and sweeper.objective == "learning_gain"
    assert len(sweeper.params) == 10  # ten ranges: 12 corners of a pairwise covering and the centre, not 2^10 + 1
    assert len(jobs) == 12 + 1 and {j[-1] for j in jobs} == {"seed=100", "seed=101"}  # both tuning seeds
    assert points[0].startswith("corner controller.cb.coding.io_rate_hz=10.0, ") and points[-1].startswith("centre")
    levels = _levels(_space(*(f"{k}={v}" for k, v in sweeper.params.items())))
    checked: list[dict] = []

    def check(plain: dict) -> None:
        check_job(plain)
        values = {}
        for key in levels:
            node = plain
            for part in key.split("."):
                node = node[part]
            values[key] = node
        checked.append({"cb": plain["controller"]["cb"], "seed": plain["seed"], "name": plain["controller"]["name"],
                        "delay": plain["robot"]["camera"]["delay_periods"], "values": values})

    preflight(["-m", "experiment=study/tune_cb"], CONFIG_DIR, "config", check, job_name="cli",
              open_mappings=OPEN_MAPPINGS)
    assert len(checked) == len(jobs) and all(c["name"] == "dm_cb" and c["delay"] == 8 for c in checked)
    rates = {(c["cb"]["coding"]["io_rate_hz"], c["cb"]["network"]["populations"]["PC"]["bias"]) for c in checked}
    assert {(10.0, -80.0), (10.0, -64.0), (200.0, -80.0), (200.0, -64.0)} <= rates  # the mixed corners too
    _assert_every_pair_meets([c["values"] for c in checked], levels)  # in the configs the job checks were given


def test_a_mix_of_range_ends_that_only_a_corner_refuses_is_refused_before_the_study(tmp_path, monkeypatch):
    """task.min_distance must be < task.max_distance: both ranges are valid at their low ends and at their
    high ends; only the corner (min high, max low) is not. The preflight refuses it in one line naming
    both values, before anything is written."""
    import cerebellum_lab.apps.main  # noqa: F401 - registers the schemas
    from cerebellum_lab.errors import BadInputError
    from cerebellum_lab.guards.preflight import preflight
    from cerebellum_lab.jobs.job_checks import OPEN_MAPPINGS
    from cerebellum_lab.jobs.runner import check_job
    from cerebellum_lab.paths import CONFIG_DIR

    monkeypatch.chdir(tmp_path)
    argv = ["-m", "hydra/sweeper=optuna", "task=random", "task.min_distance=interval(0.02,0.1)",
            "task.max_distance=interval(0.08,0.2)", "hydra.sweeper.storage=null"]
    seen: list[tuple[float, float]] = []

    def check(plain: dict) -> None:
        seen.append((plain["task"]["min_distance"], plain["task"]["max_distance"]))
        check_job(plain)

    with pytest.raises(BadInputError) as refused:
        preflight(argv, CONFIG_DIR, "config", check, job_name="cli", open_mappings=OPEN_MAPPINGS)
    line = str(refused.value)
    assert "\n" not in line and line.startswith("task.min_distance=0.1: must be < task.max_distance")
    assert "corner task.min_distance=0.1, task.max_distance=0.08" in line
    assert seen[:2] == [(0.02, 0.08), (0.1, 0.2)]  # the ends alone (all low, all high) pass: they did before
    assert seen[-1] == (0.1, 0.08) and list(tmp_path.iterdir()) == []  # refused at the mix; nothing written


def test_a_large_space_is_checked_by_a_pairwise_covering_of_its_ends():
    """A space with more corners than MAX_CORNERS (2^12 · 3) is checked at a pairwise covering: every pair
    of parameters at every pair of their ends (and choices), a few more corners than parameters, the same
    every time, the all-low and all-high corners first and the centre last."""
    from cerebellum_lab.tuning.space import MAX_CORNERS

    space = _space(*(f"p{i}=interval(0,1)" for i in range(12)), "q=choice(x,y,z)")
    assert MAX_CORNERS < 2**12 * 3
    points = space.preflight_points()
    assert points[-1][0] == "centre" and points == space.preflight_points()
    corners = [values for what, values in points if what == "corner"]
    assert len(corners) == len(points) - 1 <= 2 * 13 + 2  # not 2^12 · 3, nor a budget filled up
    assert corners[0] == {**{f"p{i}": 0.0 for i in range(12)}, "q": "x"}
    assert corners[1] == {**{f"p{i}": 1.0 for i in range(12)}, "q": "z"}
    _assert_every_pair_meets(corners, _levels(space))
    assert len({tuple(c.values()) for c in corners}) == len(corners)


def test_the_covering_stops_at_max_corners_and_a_lone_choice_has_every_value_checked():
    """Two choices of 20 values need 400 corners to meet every pair: MAX_CORNERS of them are checked. A
    space of one choice has no pairs: each of its values is a corner."""
    from cerebellum_lab.tuning.space import MAX_CORNERS

    many = ",".join(str(v) for v in range(20))
    points = _space(f"a=choice({many})", f"b=choice({many})").preflight_points()
    assert MAX_CORNERS < 20 * 20 and len([p for p in points if p[0] == "corner"]) == MAX_CORNERS
    alone = _space("a=choice(1,2,3,4,5)").preflight_points()
    assert sorted(values["a"] for _, values in alone) == [1, 2, 3, 4, 5]


def test_switching_to_the_random_sampler_drops_tpes_options():
    """`-m experiment=study/tune_cb hydra/sweeper/sampler=random`: the study file sets no TPE-only option,
    so the sweeper's settings compose, check and build a RandomSampler (the preflight's path, no trial run)."""
    from omegaconf import OmegaConf

    from cerebellum_lab.tuning.space import check_settings
    from cerebellum_lab.tuning.study import make_sampler

    for sampler, expected in (("random", "RandomSampler"), ("tpe", "TPESampler")):
        base, jobs, _ = _tune_cb_base(f"hydra/sweeper/sampler={sampler}")
        settings = check_settings(OmegaConf.to_container(base.hydra.sweeper, resolve=True))
        assert type(make_sampler(settings, 0)).__name__ == expected and len(jobs) == 12 + 1  # covering, centre
    assert settings.sampler["n_startup_trials"] == 10  # TPE's own default, from its node


def test_a_sampler_option_the_chosen_sampler_lacks_is_refused_naming_its_options():
    from cerebellum_lab.errors import ConfigError

    for given in ("hydra.sweeper.sampler.n_startup_trials=5", "+hydra.sweeper.sampler.n_startup_trials=5"):
        with pytest.raises(ConfigError) as refused:
            _tune_cb_base("hydra/sweeper/sampler=random", given)
        assert str(refused.value) == ("hydra.sweeper.sampler.n_startup_trials=5: RandomSampler (hydra/sweeper/"
                                      "sampler=random) takes only seed; n_startup_trials is TPESampler's "
                                      "(hydra/sweeper/sampler=tpe) option")


def test_the_tuned_preset_goes_to_the_users_presets_folder_where_controller_cb_finds_it(tmp_path, monkeypatch):
    """By default the study writes controller/cb/tuned.yaml into the user's presets folder
    ($XDG_CONFIG_HOME/cerebellum-lab), not into the installed package; the config search path holds that
    folder, so controller/cb=tuned selects the preset from any working directory, no --config-dir."""
    from hydra.core.global_hydra import GlobalHydra
    from omegaconf import OmegaConf

    from cerebellum_lab.paths import CONFIG_DIR
    from cerebellum_lab.tuning.space import check_settings, preset_file
    from cerebellum_lab.tuning.study import write_preset
    from tests.experiments.conftest import make

    monkeypatch.setenv("XDG_CONFIG_HOME", str(tmp_path / "xdg"))
    base, _, _ = _tune_cb_base()
    settings = check_settings(OmegaConf.to_container(base.hydra.sweeper, resolve=True))
    target = preset_file(settings.preset_path)
    assert target == tmp_path / "xdg" / "cerebellum-lab" / "controller" / "cb" / "tuned.yaml"
    assert CONFIG_DIR not in target.parents
    results = {"best_params": {"controller.cb.coding.io_rate_hz": 33.5}, "best_value": 0.4, "best_trial": 7,
               "study_trials": 9}
    assert write_preset(settings, results, tmp_path / "sweep", ["experiment=study/tune_cb"]) == target
    assert (tmp_path / "sweep" / "tuned.yaml").read_text() == target.read_text()  # the sweep folder's copy
    monkeypatch.chdir(tmp_path / "sweep")
    GlobalHydra.instance().clear()
    try:
        tuned = make("experiment=study/tuned_vs_hand", "controller/cb=tuned")
    finally:
        GlobalHydra.instance().clear()
    assert tuned["controller"]["cb"]["coding"]["io_rate_hz"] == 33.5


def test_the_comparison_runs_the_task_that_was_tuned():
    from tests.experiments.conftest import make

    def task(experiment: str) -> dict:
        plain = make(f"experiment=study/{experiment}")
        return {k: plain[k] for k in ("job", "task", "robot", "paper", "lesion")} | {"cb": plain["controller"]["cb"]}

    assert task("tune_cb") == task("tuned_vs_hand")


def test_a_preset_of_the_cb_group_is_selected_with_one_override(tmp_path, monkeypatch):
    """controller/cb=<preset> merges the preset the sweeper writes at controller.cb (here from a user's
    --config-dir, as configs/controller/cb/tuned.yaml would be); controller/cb=hand changes nothing."""
    from hydra.core.global_hydra import GlobalHydra

    from cerebellum_lab.paths import use_user_config_dir
    from cerebellum_lab.tuning.space import check_settings
    from cerebellum_lab.tuning.study import preset_text
    from tests.experiments.conftest import make

    settings = check_settings({"n_trials": 1, "n_jobs": 1, "direction": "maximize", "objective": "learning_gain",
                               "study_name": "tune_cb", "storage": None, "average_over": {"seed": [100, 101]},
                               "sampler": {"_target_": "optuna.samplers.TPESampler", "seed": 0},
                               "preset": {"path": "x.yaml", "package": "controller.cb"}})
    best = {"controller.cb.coding.io_rate_hz": 33.5, "controller.cb.network.plasticity.pf_stdp.S_b": 0.125}
    text = preset_text(settings, {"best_params": best, "best_value": 0.4, "best_trial": 7, "study_trials": 9},
                       tmp_path, ["experiment=study/tune_cb"])
    (tmp_path / "controller" / "cb").mkdir(parents=True)
    (tmp_path / "controller" / "cb" / "trial7.yaml").write_text(text, encoding="utf-8")
    monkeypatch.setenv("CEREBELLUM_LAB_CONFIG_DIR", str(tmp_path))
    GlobalHydra.instance().clear()
    try:
        tuned = make("experiment=study/tuned_vs_hand", "controller/cb=trial7")
        hand = make("experiment=study/tuned_vs_hand", "controller/cb=hand")
        default = make("experiment=study/tuned_vs_hand")
    finally:
        use_user_config_dir(None)
        GlobalHydra.instance().clear()
    assert tuned["controller"]["cb"]["coding"]["io_rate_hz"] == 33.5
    assert tuned["controller"]["cb"]["network"]["plasticity"]["pf_stdp"]["S_b"] == 0.125
    assert hand == default and hand["controller"]["cb"]["coding"]["io_rate_hz"] == 50.0
    assert "mean over seed in [100, 101]" in text


def test_learning_gain_is_one_less_the_headline_ratio_of_each_task():
    from cerebellum_lab.jobs.paper_measures import learning_gain

    reach = {"task": "radial", "learning_effect": {"mean_max_deviation_ratio": 0.61, "mean_reach_time_ratio": 2.0}}
    assert learning_gain(reach) == pytest.approx(0.39)
    assert learning_gain({"task": "contour", "learning_effect": {"max_error_ratio": 1.25}}) == pytest.approx(-0.25)
    assert learning_gain({"task": "random", "learning_effect": {"mean_max_deviation_ratio": None}}) is None


def test_study_figure_draws_every_trial_and_the_best_so_far(tmp_path) -> None:
    """optimization_history.png: one point per complete trial, a cross per failed one, the best-so-far
    line stepping where a trial improved on all before it."""
    from cerebellum_lab.tuning.history_figure import plot_study

    fig = plot_study([0.2, None, 0.5, 0.3, 0.6], "learning_gain", "maximize", tmp_path / "h.png", first_of_this_sweep=2)
    ax = fig.axes[0]
    lines = {line.get_label(): line for line in ax.get_lines()}
    assert list(lines["trial (an earlier sweep)"].get_xdata()) == [0]
    assert list(lines["trial"].get_xdata()) == [2, 3, 4]
    assert list(lines["failed"].get_xdata()) == [1]
    assert list(lines["best so far"].get_ydata()) == [0.2, 0.2, 0.5, 0.5, 0.6]
    assert (tmp_path / "h.png").read_bytes()[:4] == b"\x89PNG"
    low = plot_study([0.4, 0.1, 0.3], "mean_reach_time_s", "minimize").axes[0]
    assert list(next(l for l in low.get_lines() if l.get_label() == "best so far").get_ydata()) == [0.4, 0.1, 0.1]


def test_a_long_range_is_taken_from_its_ends_without_listing_its_values():
    """range(1, 1000000000) used to be expanded into 10⁹ Python ints before the study began."""
    import tracemalloc

    from optuna.distributions import FloatDistribution, IntDistribution

    tracemalloc.start()
    space = _space("a=range(1,1000000000)", "b=range(0,1,0.000000001)", "c=tag(log,range(1,100000000))",
                   "d=range(0,3000000,3)")
    peak = tracemalloc.get_traced_memory()[1]
    tracemalloc.stop()
    assert peak < 20e6
    d = space.distributions
    assert d["a"] == IntDistribution(1, 999_999_999)  # the stop is excluded, as for a short range
    assert isinstance(d["b"], FloatDistribution) and d["b"].step == pytest.approx(1e-9) and d["b"].high < 1.0
    assert d["c"] == IntDistribution(1, 99_999_999, log=True)
    assert d["d"] == IntDistribution(0, 2_999_997, step=3)
    # the same as Hydra's own expansion where that is short enough to compare
    assert _space("e=range(0,300000,3)").distributions["e"] == IntDistribution(0, 299_997, step=3)
    assert _space("e=range(0,30000,3)").distributions["e"] == IntDistribution(0, 29_997, step=3)


def test_an_average_over_grid_is_bounded_before_any_trial():
    from cerebellum_lab.errors import ConfigError

    with pytest.raises(ConfigError, match=r"hydra\.sweeper\.average_over=.*a grid of 10000 jobs per trial"):
        _space("a=interval(1,2)", average_over={"seed": list(range(100)), "task.speed": [0.01 + i for i in range(100)]})
