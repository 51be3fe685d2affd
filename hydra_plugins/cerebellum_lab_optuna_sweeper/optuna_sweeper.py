"""The Hydra ``Sweeper``: Optuna asks, Hydra's launcher runs the jobs (``self.launcher.launch``), Optuna is told.

``setup`` builds the launcher the config names (basic, joblib, submitit, SLURM), handing it the task
function wrapped in :class:`~cerebellum_lab.tuning.study.TimedTask` (each job's wall time, measured where
it runs); ``sweep`` runs :class:`~cerebellum_lab.tuning.study.Study`.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from hydra.core.override_parser.overrides_parser import OverridesParser
from hydra.core.plugins import Plugins
from hydra.plugins.sweeper import Sweeper
from hydra.types import HydraContext, TaskFunction
from omegaconf import DictConfig, OmegaConf


class OptunaSweeper(Sweeper):
    """``hydra/sweeper=optuna``. Its settings (config.OptunaSweeperConf) are read from the composed
    ``hydra.sweeper`` when the sweep starts, checked by ``cerebellum_lab.tuning.space.check_settings``."""

    def __init__(self, **settings: Any) -> None:  # the settings are read again, resolved, in sweep()
        self.config: DictConfig | None = None
        self.hydra_context: HydraContext | None = None
        self.launcher: Any = None

    def setup(self, *, hydra_context: HydraContext, task_function: TaskFunction, config: DictConfig) -> None:
        from cerebellum_lab.tuning.study import TimedTask

        self.config = config
        self.hydra_context = hydra_context
        self.launcher = Plugins.instance().instantiate_launcher(
            hydra_context=hydra_context, task_function=TimedTask(task_function), config=config)

    def sweep(self, arguments: list[str]) -> Any:
        from cerebellum_lab.tuning.space import check_settings, search_space
        from cerebellum_lab.tuning.study import Study

        assert self.config is not None and self.hydra_context is not None and self.launcher is not None
        node = OmegaConf.to_container(self.config.hydra.sweeper, resolve=True)
        assert isinstance(node, dict)
        settings = check_settings(node)
        params = [f"{k}={v}" for k, v in (node.get("params") or {}).items()]
        parser = OverridesParser.create(config_loader=self.hydra_context.config_loader)
        space = search_space([*params, *arguments], settings, parser)
        sweep_dir = Path(str(self.config.hydra.sweep.dir))
        sweep_dir.mkdir(parents=True, exist_ok=True)
        OmegaConf.save(self.config, sweep_dir / "multirun.yaml")  # as the basic sweeper: a sweep folder's mark
        job_config = OmegaConf.to_container(self.config, resolve=False)
        assert isinstance(job_config, dict)
        return Study(settings, space, self.launcher, sweep_dir, job_config).run()
