"""``job: dm_babbling`` (``cerebellum-lab experiment=dm_babbling``): train a DM by motor babbling and grade it.

The run folder gets ``dm_checkpoint.npz`` (written every ``controller.babbling.checkpoint_every``
iterations, so an interrupted run resumes with ``babbling_job.resume=<run>/dm_checkpoint.npz``),
``summary.json`` (map quality at each ``babbling_job.grade_at`` iteration, final grade, timing,
joint-space coverage) and ``dm_grade.png`` (the workspace heat map of the final map) and
``dm_learning.png`` (direction error against iterations). The trained map is also put in the DM
cache, so a later ``controller=dm`` with the same config and seed uses it.

Grading part-way uses a copy of the DM (its weights in a fresh network), so grading does not
change the training run: the final weights equal those of an ungraded run.
"""

from __future__ import annotations

import logging
import shutil
import time
from pathlib import Path
from typing import Any

from omegaconf import OmegaConf

from cerebellum_lab.config.validate import require_planar, thread_policy, validate_robot
from cerebellum_lab.control import ControllerContext, TargetGenerator
from cerebellum_lab.control.differential_map import DifferentialMap
from cerebellum_lab.control.dm_controller import build_babbling_arm, cache_path, dm_setup
from cerebellum_lab.control.dm_training import BabblingTrainer, check_checkpoint_file, compile_kernels
from cerebellum_lab.errors import ConfigError
from cerebellum_lab.jobs.dm_grading import grade_weights, plot_grade
from cerebellum_lab.robot.models import build_robot, robot_model
from cerebellum_lab.robot.servo import servo_settings
from cerebellum_lab.runtime.interrupt import STOP, RunInterruptedError
from cerebellum_lab.storage import run_dir as rd

log = logging.getLogger(__name__)


def babbling_context(plain: dict[str, Any]) -> ControllerContext:
    """A controller context for babbling outside a closed-loop run (no task: the robot config is all)."""
    r = plain["robot"]
    validate_robot(r)
    robot = build_robot(r)
    return ControllerContext(dt=float(r["control_period"]), camera_delay=int(r["camera"]["delay_periods"]),
                             encoder_delay=int(r["encoder"]["delay_periods"]), target_generator=TargetGenerator(1.0),
                             seed=int(plain["seed"]), robot=robot, speed_limit=float(r["speed_limit"]),
                             lag_time_constant=float(r["lag_time_constant"]), servo=servo_settings(r),
                             robot_config=r,
                             threads=thread_policy(plain.get("engine")))


def _whole(value: Any, key: str, minimum: int) -> int:
    if isinstance(value, bool) or not isinstance(value, int) or value < minimum:
        raise ConfigError(key, value, f"must be an integer ≥ {minimum}")
    return value


def check_babbling_job(plain: dict[str, Any]) -> int:
    """Check ``babbling_job.*`` and the DM's babbling settings; returns the number of iterations."""
    if plain["controller"]["name"] != "dm":
        raise ConfigError("controller", plain["controller"]["name"], "job=dm_babbling trains controller=dm")
    validate_robot(plain["robot"])
    require_planar(build_robot(plain["robot"]), "robot.name", plain["robot"].get("name"),
                   "job=dm_babbling (its grades of the map)", "babble a spatial arm's map in its first run "
                   "(cerebellum-lab robot=ur3_spatial task=radial3d controller=dm_paper3d)")
    job = plain.get("babbling_job")
    if not isinstance(job, dict):
        raise ConfigError("babbling_job", job, "must be a mapping (see configs/experiment/dm_babbling.yaml)")
    iterations = _whole(plain["controller"]["babbling"]["iterations"], "controller.babbling.iterations", 1)
    if not isinstance(job.get("grade_at"), list):
        raise ConfigError("babbling_job.grade_at", job.get("grade_at"), "must be a list of iteration numbers")
    for k, value in enumerate(job["grade_at"]):
        if _whole(value, f"babbling_job.grade_at.{k}", 1) > iterations:
            raise ConfigError(f"babbling_job.grade_at.{k}", value, f"must be ≤ controller.babbling.iterations "
                              f"({iterations}): a grade after the end is never made")
    if _whole(job.get("grid"), "babbling_job.grid", 2) > 100:
        raise ConfigError("babbling_job.grid", job["grid"], "must be an integer in 2 … 100 (grid points per joint)")
    if _whole(job.get("directions"), "babbling_job.directions", 1) > 360:
        raise ConfigError("babbling_job.directions", job["directions"], "must be an integer in 1 … 360")
    margin = job.get("margin_deg", 0.0)
    if isinstance(margin, bool) or not isinstance(margin, (int, float)) or not 0 <= margin < 40:
        raise ConfigError("babbling_job.margin_deg", margin, "must be in [0, 40) degrees inside the joint limits")
    speed = job.get("grade_speed")
    if isinstance(speed, bool) or not isinstance(speed, (int, float)) or not 0 < speed < 10:
        raise ConfigError("babbling_job.grade_speed", speed, "must be a speed in (0, 10) m/s")
    resume = job.get("resume")
    if resume is not None and not (isinstance(resume, str) and Path(resume).is_file()):
        raise ConfigError("babbling_job.resume", resume, "must be the path of a DM checkpoint (.npz) or null")
    if resume is not None:
        check_checkpoint_file("babbling_job.resume", resume)
    return iterations


def run_dm_babbling(plain: dict[str, Any], out: Path) -> dict[str, Any]:
    check_babbling_job(plain)
    job = plain["babbling_job"]
    grade_at = sorted(int(k) for k in job["grade_at"])
    grid_n, directions, margin = int(job["grid"]), int(job["directions"]), float(job.get("margin_deg", 0.0))
    ctx = babbling_context(plain)
    network, coding, settings, meta = dm_setup(plain["controller"], ctx)
    dm = DifferentialMap(network, coding, ctx.seed, threads=ctx.threads.for_network(network.n_neurons))
    trainer = BabblingTrainer(dm, build_babbling_arm(ctx, settings), settings, ctx.seed, meta)
    resume = job.get("resume")
    if resume:
        trainer.resume(Path(resume))  # refuses a checkpoint of another config (CheckpointError)
    out.mkdir(parents=True, exist_ok=True)
    rd.claim(out)
    rd.write_text_atomic(out / rd.CONFIG, OmegaConf.to_yaml(OmegaConf.create(plain)))
    checkpoint = out / "dm_checkpoint.npz"
    speed = float(job["grade_speed"])
    grades: list[dict[str, Any]] = []
    grading, grading_cpu = 0.0, 0.0

    def on_iteration(iteration: int) -> None:
        nonlocal grading, grading_cpu
        if iteration in grade_at:
            began, began_cpu = time.perf_counter(), time.process_time()
            result = grade_weights(network, coding, trainer.dm.simulation.weights, ctx.robot, ctx.seed, grid_n,
                                   directions, speed, margin)
            grades.append({"iteration": iteration, **result.summary()})
            log.info(f"DM after {iteration} iterations: mean direction error "
                     f"{grades[-1]['direction_error_mean_deg']:.1f}°")
            grading += time.perf_counter() - began
            grading_cpu += time.process_time() - began_cpu

    began = time.perf_counter()
    compile_kernels(network, coding, ctx.seed)  # once per process; not babbling
    compile_s = time.perf_counter() - began
    started, started_cpu = time.perf_counter(), time.process_time()
    finished = trainer.run(checkpoint_path=checkpoint, progress=bool(plain.get("progress", True)),
                           on_iteration=on_iteration, should_stop=STOP)
    wall = time.perf_counter() - started - grading  # the babbling's own time: the grades part-way are not
    cpu = time.process_time() - started_cpu - grading_cpu  # the same in CPU seconds (a shared machine's waits not)
    if not finished:  # SIGINT / SIGTERM: the checkpoint is written; say how to go on
        rd.write_summary(out, {"job": "dm_babbling", "interrupted": STOP.signal_name, "iterations": trainer.iteration,
                               "checkpoint": str(checkpoint), "grades": grades, "seed": ctx.seed,
                               "fingerprint": meta["fingerprint"], "wall_time_s": wall})
        raise RunInterruptedError(STOP.signum or 2, f"checkpoint after {trainer.iteration} iterations in {checkpoint};"
                                  f" go on with babbling_job.resume={checkpoint}")
    cache = cache_path(plain["controller"], meta)
    cache.parent.mkdir(parents=True, exist_ok=True)
    shutil.copyfile(checkpoint, cache)
    final = grade_weights(network, coding, trainer.dm.simulation.weights, ctx.robot, ctx.seed, grid_n, directions,
                          speed, margin)
    plot_grade(final, f"DM {network.name} on {robot_model(plain['robot'])}, seed {ctx.seed}: after {trainer.iteration} "
               f"babbling iterations ({settings.strategy})", out / "dm_grade.png")
    if grades:
        plot_learning(grades, settings.strategy, out / "dm_learning.png")
    summary = {
        "job": "dm_babbling",
        "strategy": settings.strategy,
        "iterations": trainer.iteration,
        "skipped": trainer.skipped,   # iterations whose sample the input code did not present (this run)
        "resumed_from": str(resume) if resume else None,
        "wall_time_s": wall,
        "cpu_time_s": cpu,
        "grading_wall_s": grading,
        "compile_s": compile_s,
        "simulated_time_s": trainer.iteration * ctx.dt,
        "joint_space_coverage": trainer.schedule.coverage(),
        "grades": grades,
        "final_grade": {"iteration": trainer.iteration, **final.summary()},
        "checkpoint": str(checkpoint),
        "cache": str(cache),
        "fingerprint": meta["fingerprint"],
        "seed": ctx.seed,
    }
    rd.write_summary(out, summary)
    return summary


def plot_learning(grades: list[dict[str, Any]], strategy: str, save_to: Path | None = None) -> Any:
    """The learning curve: direction error (mean, median) against babbling iterations."""
    from matplotlib.figure import Figure

    figure = Figure(figsize=(5, 3.5))
    ax = figure.subplots()
    its = [g["iteration"] for g in grades]
    ax.plot(its, [g["direction_error_mean_deg"] for g in grades], "o-", label="mean")
    ax.plot(its, [g["direction_error_median_deg"] for g in grades], "s--", label="median")
    ax.set(xlabel="babbling iterations", ylabel="direction error (°)", title=f"DM map quality ({strategy})",
           ylim=(0, 180))
    ax.legend()
    figure.tight_layout()
    if save_to is not None:
        figure.savefig(save_to, dpi=150)
    return figure


def describe_babbling(summary: dict[str, Any]) -> str:
    g = summary["final_grade"]
    return (f"DM babbling ({summary['strategy']}): {summary['iterations']} iterations "
            f"({summary['simulated_time_s']:.0f} s network time) in {summary['wall_time_s']:.1f} s (grades part-way "
            f"not counted); mean direction "
            f"error {g['direction_error_mean_deg']:.1f}° (median {g['direction_error_median_deg']:.1f}°), magnitude "
            f"ratio {g['magnitude_ratio_median']:.2f}; checkpoint {summary['checkpoint']} "
            f"(cached as {summary['cache']})")
