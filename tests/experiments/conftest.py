"""Compose configs exactly as the CLI does (same config dir, same schemas), without a subprocess."""

from collections.abc import Callable

import pytest
from hydra import compose, initialize_config_dir
from omegaconf import DictConfig, OmegaConf

from cerebellum_lab.apps.main import CONFIG_DIR  # registers the schemas


def _compose(overrides: list[str]) -> DictConfig:
    with initialize_config_dir(config_dir=str(CONFIG_DIR), version_base="1.3"):
        cfg = compose(config_name="config", overrides=overrides)
    return cfg


def make(*overrides: str) -> dict:
    """A plain-dict config, as the CLI would compose it, with figures and progress off."""
    cfg = _compose(["figures=false", "progress=false", *overrides])
    return OmegaConf.to_container(cfg, resolve=True)


@pytest.fixture(scope="session")
def make_cfg() -> Callable[..., dict]:
    return make
