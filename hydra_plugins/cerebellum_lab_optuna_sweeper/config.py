"""The sweeper's settings in Hydra's ConfigStore: ``hydra/sweeper=optuna``, ``hydra/sweeper/sampler=tpe|random``.

Importing this module needs neither Optuna nor numpy: Hydra imports every plugin module at start-up
(without ``from __future__ import annotations``: Hydra's scan runs the module outside sys.modules, where
dataclasses cannot resolve string annotations).
"""

from dataclasses import dataclass, field
from typing import Any

from hydra.core.config_store import ConfigStore
from omegaconf import MISSING


@dataclass
class TPESamplerConf:
    """optuna.samplers.TPESampler; ``seed`` makes the study reproducible."""

    _target_: str = "optuna.samplers.TPESampler"
    seed: int = 0
    n_startup_trials: int = 10      # random draws before TPE models the results
    multivariate: bool | None = None   # null: Optuna's default (multivariate TPE since Optuna 5)
    constant_liar: bool = True     # trials of one batch avoid each other's neighbourhood (Optuna 5's default)


@dataclass
class RandomSamplerConf:
    """optuna.samplers.RandomSampler."""

    _target_: str = "optuna.samplers.RandomSampler"
    seed: int = 0


@dataclass
class PresetConf:
    """Where the best parameters are written as a config preset when the sweep ends (null: not written).

    ``path``: a .yaml file; ``user://<group>/<name>.yaml`` in the user's presets folder
    (``$XDG_CONFIG_HOME/cerebellum-lab``, by default ``~/.config/cerebellum-lab``), which the config search
    path holds, so ``user://controller/cb/tuned.yaml`` is selected with ``controller/cb=tuned``; or
    ``pkg://<package>/<file>`` inside an installed package's folder (read-only in a site-packages,
    replaced by a reinstall).
    ``package``: the config key the preset is merged at; its keys are the search-space keys less it
    (every search-space key must lie below it)."""

    path: str | None = None
    package: str = ""


@dataclass
class OptunaSweeperConf:
    _target_: str = "hydra_plugins.cerebellum_lab_optuna_sweeper.optuna_sweeper.OptunaSweeper"
    _recursive_: bool = False       # the sampler is built by the sweeper, with the seed of the sweep
    defaults: list[Any] = field(default_factory=lambda: [{"sampler": "tpe"}])
    sampler: Any = MISSING
    direction: str = "minimize"     # minimize | maximize
    objective: str | None = None    # null: the job returns a number; else its key in a returned mapping (a.b)
    study_name: str = "study"
    # The study's database. The default is a fixed file per study name (relative to the working directory,
    # as runs/ is), so running the same command again resumes the study; null keeps it in memory.
    storage: str | None = "sqlite:///runs/optuna/${.study_name}.db"
    n_trials: int = 20              # trials this sweep adds to the study
    n_jobs: int = 1                 # trials per batch (each trial is one job per average_over combination)
    max_wall_s: float | None = None   # no new batch starts after this many seconds; null: no limit
    # e.g. {seed: [100, 101]}: each trial runs one job per value (per combination) and its value is their mean
    average_over: Any = None      # a mapping of keys to lists (Any: an override replaces it whole)
    preset: PresetConf = field(default_factory=PresetConf)
    params: dict[str, str] | None = None   # the search space, in Hydra's override grammar


cs = ConfigStore.instance()
cs.store(group="hydra/sweeper", name="optuna", node=OptunaSweeperConf, provider="cerebellum_lab_optuna_sweeper")
cs.store(group="hydra/sweeper/sampler", name="tpe", node=TPESamplerConf, provider="cerebellum_lab_optuna_sweeper")
cs.store(group="hydra/sweeper/sampler", name="random", node=RandomSamplerConf,
         provider="cerebellum_lab_optuna_sweeper")
