"""Babbling benchmark (not a test): wall time of the DM's 3000 motor-babbling iterations, one JSON line per figure.

Built exactly as ``controller=dm`` builds it when it has no trained map (``prepare_dm`` in
cerebellum_lab/control/dm_controller.py), from the composed config (``controller=dm``, the conjunctive
map; ``--controller dm_paper`` for the paper's): the DM
network and coding, the babbling settings, the babbling arm (plant + camera from ``robot.*``) and a
``BabblingTrainer`` (cerebellum_lab/control/dm_training.py). Nothing is written: the trainer runs
without a checkpoint path and is never saved, so runs/cache is untouched.

Figures (one thread, ``NUMBA_NUM_THREADS=1`` set before numba is imported; the kernels are compiled
by a warm-up trainer first; the median of ``--repeats`` full runs, each from a fresh trainer):

* ``babbling_wall_s`` for 3000 iterations (the paper's GPU: 30 s of wall time for its 240 s of network
  time; the target here is <= 10 s), s per iteration, simulated / wall, and the ratio to the paper's 30 s;
* baselines measured in the same process, each the same 3000 iterations:
  ``plant_camera`` — the babbling schedule + plant + camera alone (no network);
  ``dm_infer`` — the schedule + plant + camera with ``dm.infer`` in place of ``dm.train`` (the DM's
  inference-only run: output layer free, no STDP, no ``apply_stdp``).

Run from the repository root: ``python benchmarks/babbling.py [--repeats 3] [--iterations 3000]
[--controller dm|dm_paper]``.
"""

from __future__ import annotations

import os

os.environ["NUMBA_NUM_THREADS"] = "1"  # before numba is imported (through the engine)

import argparse  # noqa: E402
import sys  # noqa: E402
import time  # noqa: E402
from collections.abc import Callable  # noqa: E402

import numpy as np  # noqa: E402
from common import REPO, compose, emit, environment  # noqa: E402

from cerebellum_lab.control.base import ControllerContext  # noqa: E402
from cerebellum_lab.control.differential_map import DifferentialMap  # noqa: E402
from cerebellum_lab.control.dm_controller import build_babbling_arm, dm_setup  # noqa: E402
from cerebellum_lab.control.dm_training import BabblingTrainer  # noqa: E402
from cerebellum_lab.control.target_generator import TargetGenerator  # noqa: E402
from cerebellum_lab.robot.models import build_robot  # noqa: E402

PAPER_WALL_S = 30.0  # the paper's GPU: 30 s of wall time for 3000 iterations (240 s of network time)
PAPER_ITERATIONS = 3000
TARGET_WALL_S = 10.0  # for 3000 iterations (scaled when --iterations differs)


def setup(cfg: dict) -> tuple[Callable[[], BabblingTrainer], str]:
    """A factory of fresh trainers, each as ``prepare_dm`` would build it (same seed, same draws)."""
    r, c = cfg["robot"], cfg["controller"]
    seed = int(cfg["seed"])
    robot = build_robot(r)
    dt = float(r["control_period"])
    ctx = ControllerContext(dt=dt, camera_delay=int(r["camera"]["delay_periods"]),
                            encoder_delay=int(r["encoder"]["delay_periods"]),
                            target_generator=TargetGenerator(cfg["task"]["speed"]), seed=seed, robot=robot,
                            speed_limit=float(r["speed_limit"]), lag_time_constant=float(r["lag_time_constant"]),
                            robot_config=r)
    network, coding, settings, meta = dm_setup(c, ctx)  # the fingerprint of the map prepare_dm caches

    def fresh() -> BabblingTrainer:
        return BabblingTrainer(DifferentialMap(network, coding, seed), build_babbling_arm(ctx), settings, seed, meta)

    return fresh, meta["fingerprint"]


def loop_without_learning(trainer: BabblingTrainer, iterations: int, infer: bool) -> None:
    """The trainer's loop with ``dm.train`` replaced by ``dm.infer`` (``infer``) or by nothing."""
    for _ in range(iterations):
        theta_dot = trainer.schedule.command(trainer.arm.plant.theta, trainer.rng)
        theta, x_dot, _ = trainer.arm.move(theta_dot)
        if infer:
            trainer.dm.infer(x_dot, theta)


def timed(fn: Callable[[], object]) -> float:
    t0 = time.perf_counter()
    fn()
    return time.perf_counter() - t0


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=3, help="full babbling runs timed (median)")
    parser.add_argument("--iterations", type=int, default=None, help="default: controller.babbling.iterations")
    parser.add_argument("--controller", default="dm", choices=("dm", "dm_paper"),
                        help="dm: the conjunctive map (default); dm_paper: the paper's")
    args = parser.parse_args(argv)
    emit(environment())
    cfg = compose([f"controller={args.controller}"])
    fresh, fp = setup(cfg)
    iterations = int(args.iterations or cfg["controller"]["babbling"]["iterations"])
    dt = float(cfg["robot"]["control_period"])

    warm = fresh()  # compile the kernels (first call) and touch every code path
    warm.run(until=20, progress=False)
    loop_without_learning(fresh(), 20, infer=True)

    trainers: list[BabblingTrainer] = []

    def babble() -> None:
        trainer = fresh()
        trainer.run(until=iterations, progress=False)
        trainers.append(trainer)

    runs = [timed(babble) for _ in range(max(1, args.repeats))]
    wall = float(np.median(runs))
    t_plant = float(np.median([timed(lambda: loop_without_learning(fresh(), iterations, infer=False))
                               for _ in range(max(1, args.repeats))]))
    t_infer = float(np.median([timed(lambda: loop_without_learning(fresh(), iterations, infer=True))
                               for _ in range(max(1, args.repeats))]))
    identical = all(np.array_equal(t.dm.simulation.weights, trainers[0].dm.simulation.weights) for t in trainers)
    simulated = iterations * dt
    cached = REPO / str(cfg["controller"]["cache_dir"]) / f"dm_{fp}.npz"  # read only, if controller=dm made it
    same_as_cache = None
    if cached.is_file() and iterations == int(cfg["controller"]["babbling"]["iterations"]):
        with np.load(cached, allow_pickle=False) as data:
            same_as_cache = bool(np.array_equal(data["weights"], trainers[0].dm.simulation.weights))
    scale = iterations / PAPER_ITERATIONS  # the paper's figures and the target are for 3000 iterations
    emit({
        "figure": "babbling_wall_s",
        "value": round(wall, 3),
        "target": round(TARGET_WALL_S * scale, 3),
        "met": bool(wall <= TARGET_WALL_S * scale),
        "iterations": iterations,
        "s_per_iteration": round(wall / iterations, 6),
        "simulated_s": round(simulated, 3),
        "simulated_over_wall": round(simulated / wall, 2),
        "paper_wall_s": round(PAPER_WALL_S * scale, 3),
        "ratio_vs_paper": round(wall / (PAPER_WALL_S * scale), 4),
        "paper_simulated_over_wall": round(240.0 / PAPER_WALL_S, 2),
        "runs_s": [round(x, 3) for x in runs],
        "repeats": len(runs),
        "same_weights_every_run": bool(identical),
        "same_weights_as_cached_controller_dm": same_as_cache,
        "fingerprint": fp,
        "config": f"controller={args.controller}, BabblingTrainer as prepare_dm builds it, no checkpoint written",
        "threads": 1,
    })
    emit({
        "figure": "babbling_baseline_plant_camera_wall_s",
        "value": round(t_plant, 3),
        "baseline": "babbling schedule + plant + camera alone (no network), same iterations, same process",
        "s_per_iteration": round(t_plant / iterations, 7),
        "babbling_ratio_vs_baseline": round(wall / t_plant, 2),
        "share_of_babbling": round(t_plant / wall, 4),
    })
    emit({
        "figure": "babbling_baseline_dm_infer_wall_s",
        "value": round(t_infer, 3),
        "baseline": "same loop with dm.infer instead of dm.train (inference only, no STDP), same process",
        "s_per_iteration": round(t_infer / iterations, 6),
        "babbling_ratio_vs_baseline": round(wall / t_infer, 3),
    })
    return 0


if __name__ == "__main__":
    sys.exit(main())
