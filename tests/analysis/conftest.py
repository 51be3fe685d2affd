"""Small real paper runs shared by the report, notebook and figure tests (one of each experiment per test
session, made in seconds rather than minutes).

Each is a real run, every file a paper run has (phase logs, DCN rasters, snapshots), made small: a
300-iteration DM (shared by the three through one cache), few targets or contour points, short reach
timeouts (the untrained DM rarely reaches anyway, so a reach costs its timeout) and a small probe.
"""

from __future__ import annotations

from pathlib import Path

import pytest

#: Overrides that make every paper experiment small; each run adds its own below.
SMALL = ["controller.dm.babbling.iterations=300", "paper.probe.n_states=10", "figures=false", "progress=false"]


def _paper_run(experiment: str, overrides: list[str], cache: Path, out: Path) -> Path:
    """Run ``experiment=paper/<experiment>`` with ``overrides`` into ``out``, as the CLI composes it."""
    from hydra import compose, initialize_config_dir
    from omegaconf import OmegaConf

    from cerebellum_lab.config.schema import register_schemas
    from cerebellum_lab.control import load_plugins
    from cerebellum_lab.jobs.runner import run_experiment
    from cerebellum_lab.paths import CONFIG_DIR

    register_schemas()
    load_plugins()
    with initialize_config_dir(str(CONFIG_DIR), version_base="1.3"):
        cfg = compose("config", [f"experiment=paper/{experiment}", *overrides, *SMALL,
                                 f"controller.dm.cache_dir={cache}"])
    run_experiment(OmegaConf.to_container(cfg, resolve=True), out)
    return out


@pytest.fixture(scope="session")
def dm_cache(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """One DM cache for the session: the three experiments share robot, DM and seed, so one babbling."""
    return tmp_path_factory.mktemp("dm_cache")


@pytest.fixture(scope="session")
def small_paper_run(tmp_path_factory: pytest.TempPathFactory, dm_cache: Path) -> Path:
    """A radial paper run: the full 8-target star (its figures' layout depends on the star's shape:
    two targets on a line draw a flat strip that hides what a real star shows), 2 rounds with
    snapshots after each, 3-s reaches."""
    return _paper_run("radial", ["paper.rounds=2", "paper.snapshots=[1,2]", "task.timeout_s=3"], dm_cache,
                      tmp_path_factory.mktemp("paper_run") / "run")


@pytest.fixture(scope="session")
def small_random_reach_run(tmp_path_factory: pytest.TempPathFactory, dm_cache: Path) -> Path:
    """A random-reaching paper run: 2 targets, one training epoch, 3-s reaches."""
    return _paper_run("random_reach", ["task.n_targets=2", "paper.training_iterations=1", "task.timeout_s=3"],
                      dm_cache, tmp_path_factory.mktemp("random_reach_run") / "run")


@pytest.fixture(scope="session")
def small_contour_run(tmp_path_factory: pytest.TempPathFactory, dm_cache: Path) -> Path:
    """A contour paper run: a 16-point ∞, one training lap, 0.5 s per point."""
    return _paper_run("contour", ["task.n_points=16", "paper.training_laps=1", "task.timeout_s=0.5"], dm_cache,
                      tmp_path_factory.mktemp("contour_run") / "run")


@pytest.fixture(scope="session")
def small_paper_run_best_dm(tmp_path_factory: pytest.TempPathFactory, dm_cache: Path) -> Path:
    """The radial run of ``small_paper_run`` with the better map (``paper_dm=best``)."""
    return _paper_run("radial", ["paper_dm=best", "paper.rounds=2", "paper.snapshots=[1,2]", "task.timeout_s=3"],
                      dm_cache, tmp_path_factory.mktemp("paper_run_best_dm") / "run")
