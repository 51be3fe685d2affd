"""The launcher of a ``-m`` sweep, checked before its first job: what fails later fails in a worker, as a
40–60-line traceback after the jobs were queued (joblib's ``n_jobs == 0``, submitit's negative time limit, Slurm
without ``sbatch``, a Ray address that does not resolve).

Each check names the launcher key and what is allowed (``hydra.launcher.n_jobs=0: …``). Only what can be known
without starting the launcher is checked: a Ray cluster's health is Ray's to report.
"""

from __future__ import annotations

import os
import shutil
import socket
from collections.abc import Mapping
from typing import Any

from cerebellum_lab.errors import ConfigError

#: joblib's backends (``hydra.launcher.backend``; null: joblib's default, loky).
JOBLIB_BACKENDS = ("loky", "threading", "multiprocessing")
#: submitit's numeric settings that must be whole numbers ≥ 1 (or null, where submitit allows it).
SUBMITIT_COUNTS = ("cpus_per_task", "gpus_per_node", "tasks_per_node", "nodes")


def _whole(value: Any) -> bool:
    return isinstance(value, int) and not isinstance(value, bool)


def _check_joblib(launcher: Mapping[str, Any]) -> None:
    n_jobs, cores = launcher.get("n_jobs"), os.cpu_count() or 1
    if not _whole(n_jobs) or n_jobs == 0 or n_jobs < -cores or n_jobs > 64 * cores:
        raise ConfigError("hydra.launcher.n_jobs", n_jobs, f"must be a whole number of parallel jobs, 1 … "
                          f"{64 * cores}, or −1 … −{cores} (all cores, all but one, …)")
    backend = launcher.get("backend")
    if backend is not None and backend not in JOBLIB_BACKENDS:
        raise ConfigError("hydra.launcher.backend", backend, f"choose one of {list(JOBLIB_BACKENDS)} or null (loky)")


def _check_submitit(launcher: Mapping[str, Any], slurm: bool) -> None:
    timeout = launcher.get("timeout_min")
    if isinstance(timeout, bool) or not isinstance(timeout, (int, float)) or not timeout > 0:
        raise ConfigError("hydra.launcher.timeout_min", timeout, "must be a time limit > 0 (minutes)")
    for key in SUBMITIT_COUNTS:
        value = launcher.get(key)
        if value is not None and (not _whole(value) or value < (0 if key == "gpus_per_node" else 1)):
            raise ConfigError(f"hydra.launcher.{key}", value, "must be a whole number ≥ "
                              f"{0 if key == 'gpus_per_node' else 1}, or null")
    mem = launcher.get("mem_gb")
    if mem is not None and (isinstance(mem, bool) or not isinstance(mem, (int, float)) or not mem > 0):
        raise ConfigError("hydra.launcher.mem_gb", mem, "must be a memory > 0 (GB), or null")
    if slurm:
        missing = [tool for tool in ("sbatch", "squeue") if shutil.which(tool) is None]
        if missing:
            raise ConfigError("hydra/launcher", "slurm", f"needs Slurm's {' and '.join(missing)} on PATH, and this "
                              "machine has none; use hydra/launcher=joblib here, or run on the cluster's login node")


def _check_ray(launcher: Mapping[str, Any]) -> None:
    init = ((launcher.get("ray") or {}).get("init")) or {}
    address = init.get("address")
    if address in (None, "", "local", "auto"):  # a local Ray, or the one the environment names: Ray checks it
        return
    if not isinstance(address, str):
        raise ConfigError("hydra.launcher.ray.init.address", address, "must be host:port, auto, or null")
    host_port = address.split("://", 1)[-1]
    host, _, port = host_port.rpartition(":")
    if not host or not port.isdigit() or not 0 < int(port) < 65536:
        raise ConfigError("hydra.launcher.ray.init.address", address, "must be host:port (e.g. 10.0.0.5:6379), "
                          "auto, or null")
    try:
        socket.getaddrinfo(host, int(port))
    except OSError:
        raise ConfigError("hydra.launcher.ray.init.address", address, f"the host {host!r} does not resolve from "
                          "this machine") from None


def check_launcher(hydra: Mapping[str, Any]) -> None:
    """Check ``hydra.launcher`` (the resolved ``hydra`` node of a ``-m`` sweep) by the launcher it names."""
    launcher = hydra.get("launcher") or {}
    target = str(launcher.get("_target_", ""))
    if target.endswith("JoblibLauncher"):
        _check_joblib(launcher)
    elif target.endswith(("submitit_launcher.LocalLauncher", "submitit_launcher.SlurmLauncher")):
        _check_submitit(launcher, slurm=target.endswith("SlurmLauncher"))
    elif target.endswith("RayLauncher"):
        _check_ray(launcher)
