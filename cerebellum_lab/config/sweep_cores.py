"""``engine.cores: null`` in a sweep job: 1 core, because the sweep's jobs share the machine.

A thread that shares its core with another busy process makes every step of the threaded engine wait
for the scheduler (measured 30× slower on 2 threads with the other core busy:
``cerebellum_lab.network.thread_policy``). A launcher runs several jobs at once (joblib, Ray, submitit
on one node), so a job of a sweep (``-m``) counts one core unless ``engine.cores`` says otherwise.
"""

from __future__ import annotations

from hydra.core.hydra_config import HydraConfig
from hydra.types import RunMode
from omegaconf import DictConfig

__all__ = ["share_cores_in_sweeps"]


def share_cores_in_sweeps(cfg: DictConfig) -> None:
    """Set ``engine.cores`` to 1 in a sweep job where it is null (every core); a run (no ``-m``) keeps it."""
    engine = cfg.get("engine")
    if engine is None or engine.get("cores") is not None:
        return
    if HydraConfig.get().mode == RunMode.MULTIRUN:
        engine.cores = 1
