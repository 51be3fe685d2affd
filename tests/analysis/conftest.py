"""A small paper run shared by the report and notebook tests (one ~20 s run per test session)."""

from __future__ import annotations

from pathlib import Path

import pytest


@pytest.fixture(scope="session")
def small_paper_run(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A radial paper run with 2 targets × 2 rounds and a 300-iteration DM: every file a real run
    has (phase logs, DCN rasters, snapshots), made in seconds rather than minutes."""
    from hydra import compose, initialize_config_dir
    from omegaconf import OmegaConf

    from cerebellum_lab.config.schema import register_schemas
    from cerebellum_lab.control import load_plugins
    from cerebellum_lab.jobs.runner import run_experiment
    from cerebellum_lab.paths import CONFIG_DIR

    tmp_path = tmp_path_factory.mktemp("paper_run")
    register_schemas()
    load_plugins()
    with initialize_config_dir(str(CONFIG_DIR), version_base="1.3"):
        overrides = ["experiment=paper/radial", "task.n_targets=2", "paper.rounds=2", "paper.snapshots=[1,2]",
                     "controller.dm.babbling.iterations=300",
                     f"controller.dm.cache_dir={tmp_path / 'cache'}", "figures=false", "progress=false"]
        cfg = compose("config", overrides)
    run_experiment(OmegaConf.to_container(cfg, resolve=True), tmp_path / "run")
    return tmp_path / "run"
