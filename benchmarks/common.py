"""Helpers shared by the benchmark scripts (not a benchmark itself).

Import this module FIRST in a benchmark: it sets ``NUMBA_NUM_THREADS=1`` before anything imports
numba (the engine), so every figure is measured on one thread.
"""

from __future__ import annotations

import os

os.environ["NUMBA_NUM_THREADS"] = "1"  # before numba is imported (through the engine)

import json  # noqa: E402
import platform  # noqa: E402
import sys  # noqa: E402
import time  # noqa: E402
from collections.abc import Callable, Sequence  # noqa: E402
from pathlib import Path  # noqa: E402
from typing import Any  # noqa: E402

import numpy as np  # noqa: E402

REPO = Path(__file__).resolve().parents[1]
if str(REPO) not in sys.path:  # run as `python benchmarks/NAME.py` from a checkout without an install
    sys.path.insert(0, str(REPO))


def emit(record: dict) -> None:
    """One figure = one JSON line on stdout."""
    print(json.dumps(record), flush=True)


def median_time(fn: Callable[[], object], repeats: int) -> float:
    """Median wall seconds of ``repeats`` calls of ``fn`` (warm it up before)."""
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return float(np.median(times))


def environment() -> dict[str, Any]:
    import numba

    return {
        "figure": "environment",
        "python": platform.python_version(),
        "numpy": np.__version__,
        "numba": numba.__version__,
        "numba_num_threads": int(os.environ["NUMBA_NUM_THREADS"]),
        "cpu_count": os.cpu_count(),
        "machine": platform.processor() or platform.machine(),
        "date": time.strftime("%Y-%m-%d"),
    }


def compose(overrides: Sequence[str] = ()) -> dict[str, Any]:
    """The run config as the ``cerebellum-lab`` app composes it (resolved to plain containers)."""
    from hydra import compose as hydra_compose
    from hydra import initialize_config_dir
    from omegaconf import OmegaConf

    import cerebellum_lab.paths
    from cerebellum_lab.config.schema import register_schemas

    register_schemas()
    with initialize_config_dir(str(cerebellum_lab.paths.CONFIG_DIR), version_base="1.3"):
        cfg = hydra_compose("config", list(overrides))
    return OmegaConf.to_container(cfg, resolve=True)
