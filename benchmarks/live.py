"""The live view's cost (not a test): a run with ``live.enabled=true`` and no viewer connected, against the same
run without it, in one process; one JSON line per controller.

Each controller runs the radial task shortened to ``task.repetitions=2 task.n_targets=4`` with its log written
(``log_mcap=true``: the live view mirrors what the recorder writes, so without a log there is nothing to
cost), ``figures=false progress=false``, through ``run_experiment`` as the app runs it. One untimed run of
each form warms up (compilation, the URDF, the DM cache, the live server's start); then ``--repeats`` timed
pairs, the two forms alternating so that a change of the machine's load meets both. Figures: the median of
``summary["wall_time_s"]`` (the control loop, which logs every period) per form, and ``ratio`` = live / off
(the issue's bound: ≤ 1.05).

Run from the repository root: ``python benchmarks/live.py [--repeats 7] [--controllers jacobian dm_cb]``.
"""

from __future__ import annotations

import os

os.environ["NUMBA_NUM_THREADS"] = "1"  # before numba is imported (through the engine)

import argparse  # noqa: E402
import contextlib  # noqa: E402
import io  # noqa: E402
import tempfile  # noqa: E402
from pathlib import Path  # noqa: E402
from typing import Any  # noqa: E402

import numpy as np  # noqa: E402
from common import REPO, compose, emit, environment  # noqa: E402

from cerebellum_lab.control.base import load_plugins  # noqa: E402
from cerebellum_lab.jobs.runner import run_experiment  # noqa: E402


def overrides(controller: str, live: bool) -> list[str]:
    return [f"controller={controller}", "task=radial", "task.repetitions=2", "task.n_targets=4", "figures=false",
            "progress=false", "log_mcap=true", f"live.enabled={str(live).lower()}", "live.port=0"]


def loop_seconds(cfg: dict[str, Any]) -> tuple[float, int]:
    with tempfile.TemporaryDirectory(prefix="live_bench_") as tmp, contextlib.redirect_stderr(io.StringIO()):
        summary = run_experiment(cfg, Path(tmp) / "run")
    return float(summary["wall_time_s"]), int(summary["iterations"])


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=7, help="timed pairs per controller (median; >= 1)")
    parser.add_argument("--controllers", nargs="+", default=["jacobian", "dm_cb"])
    args = parser.parse_args(argv)
    load_plugins()
    os.chdir(REPO)  # the DM cache (runs/cache/dm) is relative to the repository root
    emit(environment())
    for name in args.controllers:
        configs = {form: compose(overrides(name, form == "live")) for form in ("off", "live")}
        for cfg in configs.values():
            loop_seconds(cfg)  # warm-up
        times: dict[str, list[float]] = {"off": [], "live": []}
        iterations = 0
        for _ in range(max(1, args.repeats)):
            for form, cfg in configs.items():
                seconds, iterations = loop_seconds(cfg)
                times[form].append(seconds)
        off, live = (float(np.median(times[form])) for form in ("off", "live"))
        emit({"figure": "live_view_cost", "controller": name, "iterations": iterations, "loop_s_off": off,
              "loop_s_live": live, "ratio": live / off, "repeats": args.repeats})
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
