"""Servoing benchmark (not a test): seconds per control iteration of a closed-loop run, one JSON line per figure.

For each controller — ``jacobian`` (the baseline), ``dm`` and ``dm_cb`` (the DM and the cerebellum both
running, the cerebellum learning online) — the radial task with camera delay 3, shortened to
``task.repetitions=1 task.n_targets=2`` (``figures=false progress=false log_mcap=false``), through
``cerebellum_lab.jobs.runner.run_experiment(cfg, tmpdir)`` exactly as the ``cerebellum-lab`` app
runs it. Each controller is run once untimed first: that compiles the engine's kernels, loads the URDF
and, for dm/dm_cb, finds (or the first time trains and caches) the DM in ``runs/cache/dm/`` — the only
thing written outside the temporary run folders. Then ``--repeats`` timed runs, each in a fresh
temporary folder (deleted afterwards); the runs are deterministic, so every repeat has the same
iterations.

Figures per controller (median over the repeats; one thread, ``NUMBA_NUM_THREADS=1``):
``s_per_iteration`` = the control loop's wall time (``summary["wall_time_s"]``, measured by the loop
around its iterations: sensors, controller, plant, supervisor) / ``summary["iterations"]``, and its
ratio to ``jacobian``'s in the same process; also the whole ``run_experiment`` call per iteration
(adds building the run: config checks, the networks, loading the cached DM, summary.json).

Run from the repository root: ``python benchmarks/servo.py [--repeats 5] [--delay 3]``.
"""

from __future__ import annotations

import os

os.environ["NUMBA_NUM_THREADS"] = "1"  # before numba is imported (through the engine)

import argparse  # noqa: E402
import contextlib  # noqa: E402
import io  # noqa: E402
import sys  # noqa: E402
import tempfile  # noqa: E402
import time  # noqa: E402
from pathlib import Path  # noqa: E402
from typing import Any  # noqa: E402

import numpy as np  # noqa: E402
from common import REPO, compose, emit, environment  # noqa: E402

from cerebellum_lab.control.base import load_plugins  # noqa: E402
from cerebellum_lab.jobs.runner import run_experiment  # noqa: E402

CONTROLLERS = ("jacobian", "dm", "dm_cb")


def overrides(controller: str, delay: int) -> list[str]:
    return [f"controller={controller}", "task=radial", f"robot.camera.delay_periods={delay}", "task.repetitions=1",
            "task.n_targets=2", "figures=false", "progress=false", "log_mcap=false"]


def run_once(cfg: dict[str, Any]) -> tuple[dict[str, Any], float, str]:
    """One run in a fresh temporary folder; returns (summary, wall s of the whole call, its stderr)."""
    with tempfile.TemporaryDirectory(prefix="servo_bench_") as tmp:
        err = io.StringIO()
        t0 = time.perf_counter()
        with contextlib.redirect_stderr(err):
            summary = run_experiment(cfg, Path(tmp) / "run")
        return summary, time.perf_counter() - t0, err.getvalue()


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=5, help="timed runs per controller (median; >= 1)")
    parser.add_argument("--delay", type=int, default=3, help="robot.camera.delay_periods (control periods)")
    parser.add_argument("--controllers", nargs="+", default=list(CONTROLLERS), choices=CONTROLLERS)
    args = parser.parse_args(argv)
    load_plugins()  # registers dm and dm_cb, as the cerebellum-lab CLI does
    os.chdir(REPO)  # controller.cache_dir (runs/cache/dm) is relative to the repository root
    emit(environment())
    if "jacobian" not in args.controllers:
        args.controllers.insert(0, "jacobian")  # the baseline is always measured
    results: dict[str, dict[str, Any]] = {}
    for name in args.controllers:
        cfg = compose(overrides(name, args.delay))
        _, warm_s, warm_log = run_once(cfg)  # warm-up: compile, URDF, DM from the cache (or trained into it)
        per_it, per_call, iterations, summary = [], [], None, None
        for _ in range(max(1, args.repeats)):
            summary, call_s, _ = run_once(cfg)
            iterations = int(summary["iterations"])
            per_it.append(float(summary["wall_time_s"]) / iterations)
            per_call.append(call_s / iterations)
        dm_source = next((line for line in warm_log.splitlines() if line.startswith("DM: ")), None)
        results[name] = {
            "s_per_iteration": float(np.median(per_it)),
            "run_experiment_s_per_iteration": float(np.median(per_call)),
            "iterations": iterations,
            "simulated_s": float(summary["simulated_time_s"]),
            "loop_wall_s": float(np.median(per_it)) * iterations,
            "warm_up_s": warm_s,
            "dm_in_warm_up": dm_source,
            "success_rate": summary.get("success_rate"),
            "mean_max_deviation_mm": summary.get("mean_max_deviation_mm"),
            "repeats": len(per_it),
        }
    base = results["jacobian"]["s_per_iteration"]
    base_call = results["jacobian"]["run_experiment_s_per_iteration"]
    for name, r in results.items():
        record = {
            "figure": f"servo_{name}_s_per_iteration",
            "value": round(r["s_per_iteration"], 7),
            "baseline": "jacobian, same task and process",
            "ratio_vs_jacobian": round(r["s_per_iteration"] / base, 2),
            "run_experiment_s_per_iteration": round(r["run_experiment_s_per_iteration"], 7),
            "run_experiment_ratio_vs_jacobian": round(r["run_experiment_s_per_iteration"] / base_call, 2),
            "iterations": r["iterations"],
            "simulated_s": round(r["simulated_s"], 2),
            "loop_wall_s": round(r["loop_wall_s"], 4),
            "simulated_over_wall": round(r["simulated_s"] / r["loop_wall_s"], 1),
            "real_time_budget_s_per_iteration": 0.08,
            "warm_up_run_s": round(r["warm_up_s"], 3),
            "success_rate": r["success_rate"],
            "mean_max_deviation_mm": None if r["mean_max_deviation_mm"] is None
            else round(r["mean_max_deviation_mm"], 3),
            "task": f"radial, camera delay {args.delay}, repetitions 1, n_targets 2",
            "repeats": r["repeats"],
            "threads": 1,
        }
        if r["dm_in_warm_up"]:
            record["dm_in_warm_up"] = r["dm_in_warm_up"]
        emit(record)
    return 0


if __name__ == "__main__":
    sys.exit(main())
