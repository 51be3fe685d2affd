"""The DM's learning curves: direction error against babbling iterations, per network form and schedule.

``cerebellum-lab-grade-dm --curve OUT`` babbles one map for every (form, babbling schedule, seed),
grades it (:func:`cerebellum_lab.jobs.dm_grading.grade_weights`, over the whole joint range) at each
of ``--at`` iterations, and writes into ``OUT``:

- ``curve.json`` — every run's grades and babbling wall time, and per (form, schedule, iteration) the
  mean, sd and 95 % t-interval over the seeds of the direction error's mean, median and 90th
  percentile, the magnitude ratio and the silent fraction;
- ``dm_learning_curve.png`` — the mean and the 90th percentile against iterations, one line per
  (form, schedule) with its 95 % band.

A *form* is a controller config (``controller=<form>``): ``dm_paper`` is the paper's two-layer network,
``dm`` the conjunctive map. A *schedule* overrides the babbling of the form's config:

- ``random`` — the paper's independent random commands; ``coverage`` — legs to least-visited cells;
- ``even`` — random directions pulled toward least-visited cells (``control/babbling.py``);
- ``even_novelty`` — ``even`` with novelty-weighted learning;
- ``even_novelty_error`` — ``even_novelty`` whose waypoints revisit the cells of largest probed error
  (``revisit=largest_error``, drawn ∝ error); ``even_novelty_error_per_visit`` — the cell of largest
  error per sample it has had (``revisit=largest_error_per_visit``, ``error_exponent=inf``). Their
  probing (:data:`ERROR_DRIVEN`) is this study's: the package's babbling does not revisit by error.

``even``'s drift and the novelty weighting's bins and cap are those of ``controller=dm``'s YAML (the
package's chosen babbling), so the YAML stays the one source of the numbers. The grading in a run uses a
copy of the map: grading does not change the training. Each run's babbling wall time excludes the
grading and is measured after the engine's kernels are compiled (a fresh process pays that once);
its CPU time beside it is the same without the waits of a shared machine (the engine is single-threaded).
"""

from __future__ import annotations

import json
import logging
import time
from collections.abc import Mapping, Sequence
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from cerebellum_lab.jobs.dm_grading import DIRECTIONS, GRID, MARGIN_DEG, SPEED, grade_weights

log = logging.getLogger(__name__)

FORMS = ("dm_paper", "dm")
SCHEDULES = ("random", "coverage", "even", "even_novelty", "even_novelty_error", "even_novelty_error_per_visit")
#: The probing of the error-driven schedules: every 2nd iteration (the map changes within a leg of a few
#: iterations), each probe a fifth of its cell's running estimate (~ the last 5 probes, ~40 per cell in
#: 3000 iterations). Chosen on seeds 0–4 (README, "Error-driven revisiting"), not tuned further: neither
#: schedule beat even_novelty there.
ERROR_DRIVEN = {"even_novelty_error": {"revisit": "largest_error", "error_exponent": 1.0},
                "even_novelty_error_per_visit": {"revisit": "largest_error_per_visit", "error_exponent": "inf"}}
PROBING = {"probe_every": 2, "error_smoothing": 0.2}
#: What ``--curve`` runs unless ``--babbling`` says otherwise: the schedules of the README's main table.
DEFAULT_SCHEDULES = ("random", "coverage", "even", "even_novelty")
AT = (0, 250, 500, 1000, 2000, 3000)
SEEDS = (0, 1, 2, 3, 4)
#: The statistics of a grade that the curve aggregates over seeds.
METRICS = ("direction_error_mean_deg", "direction_error_median_deg", "direction_error_p90_deg",
           "magnitude_ratio_median", "silent_fraction")
#: The most runs (forms × schedules × seeds) one command makes; each babbles for seconds to minutes.
MAX_RUNS = 1000
#: The keys that the curve's own options set for every run (and everything under them, but for the
#: controller's own keys); a ``--set`` of one would be overwritten or would contradict them, so it is refused.
OWNED_KEYS: dict[str, str | None] = {
    "seed": "--seeds", "controller.babbling.iterations": "--at", "controller.babbling.strategy": "--babbling",
    "controller": "--forms", "hydra": None}
#: A grade's probe costs about 1 ms (a lower bound: the time check refuses only what is surely too long).
SECONDS_PER_PROBE = 1e-3


@dataclass(frozen=True)
class CurveSettings:
    """What ``--curve`` runs; checked by :func:`check_curve` before any babbling."""

    forms: tuple[str, ...] = FORMS
    schedules: tuple[str, ...] = DEFAULT_SCHEDULES
    seeds: tuple[int, ...] = SEEDS
    at: tuple[int, ...] = AT
    overrides: tuple[str, ...] = ()  # Hydra overrides for every run
    grid: int = GRID
    directions: int = DIRECTIONS
    speed: float = SPEED
    margin_deg: float = MARGIN_DEG

    @property
    def iterations(self) -> int:
        return max(self.at)


def compose_config(overrides: Sequence[str]) -> dict[str, Any]:
    """The resolved top-level config with ``overrides``, as ``cerebellum-lab`` composes it."""
    from hydra import compose, initialize_config_dir
    from hydra.errors import HydraException
    from omegaconf import OmegaConf
    from omegaconf.errors import OmegaConfBaseException

    from cerebellum_lab.config.added_keys import check_added_keys
    from cerebellum_lab.config.schema import register_schemas
    from cerebellum_lab.control import load_plugins
    from cerebellum_lab.errors import ConfigError
    from cerebellum_lab.jobs.job_checks import OPEN_MAPPINGS
    from cerebellum_lab.paths import CONFIG_DIR

    register_schemas()
    load_plugins()
    overrides = ["progress=false", *overrides]
    try:
        with initialize_config_dir(str(CONFIG_DIR), version_base="1.3"):
            check_added_keys("config", overrides, open_mappings=OPEN_MAPPINGS)
            config = compose("config", overrides)
        return OmegaConf.to_container(config, resolve=True)  # type: ignore[return-value]
    except (HydraException, OmegaConfBaseException) as error:  # a misspelled --set key or value
        first = str(error).strip().splitlines()[0] if str(error).strip() else type(error).__name__
        raise ConfigError("--set", first) from None


def schedule_overrides(schedule: str, chosen: Mapping[str, Any]) -> list[str]:
    """Hydra overrides that make the babbling ``schedule``; ``chosen`` is controller=dm's babbling node."""
    key = "controller.babbling"
    off = [f"{key}.novelty_directions=null", f"{key}.novelty_cap=null"]
    if schedule in ("random", "coverage"):
        return [f"{key}.strategy={schedule}", f"{key}.drift=null", *off]
    even = [f"{key}.strategy=even", f"{key}.drift={chosen['drift']}"]
    if schedule == "even":
        return [*even, *off]
    novelty = [f"{key}.novelty_directions={chosen['novelty_directions']}", f"{key}.novelty_cap={chosen['novelty_cap']}"]
    if schedule == "even_novelty":
        return [*even, *novelty]
    if schedule in ERROR_DRIVEN:
        return [*even, *novelty, *(f"{key}.{k}={v}" for k, v in {**ERROR_DRIVEN[schedule], **PROBING}.items())]
    raise ValueError(f"unknown babbling schedule {schedule!r}; choose from {list(SCHEDULES)}")


def run_overrides(settings: CurveSettings, form: str, schedule: str, seed: int,
                  chosen: Mapping[str, Any]) -> list[str]:
    return [f"controller={form}", *schedule_overrides(schedule, chosen),
            f"controller.babbling.iterations={settings.iterations}", "controller.babbling.checkpoint_every=0",
            f"seed={seed}", *settings.overrides]


def check_curve(settings: CurveSettings) -> dict[str, Any]:
    """Compose every run's config and build its DM settings (errors name the key); returns controller=dm's
    babbling node, which the ``even`` schedules take their numbers from."""
    from cerebellum_lab.config.validate import require_planar
    from cerebellum_lab.control.dm_controller import babbling_settings, dm_coding
    from cerebellum_lab.errors import ConfigError
    from cerebellum_lab.jobs.dm_babbling import babbling_context
    from cerebellum_lab.jobs.dm_grading import MAX_PROBES
    from cerebellum_lab.jobs.job_checks import check_common, check_dm_for_robot
    from cerebellum_lab.paths import CONFIG_DIR

    controllers = sorted(p.stem for p in (CONFIG_DIR / "controller").glob("*.yaml"))
    for form in settings.forms:
        if form not in controllers:
            raise ConfigError("--forms", form, f"no such controller config; the DMs are dm and dm_paper (configs: "
                              f"{', '.join(controllers)})")
    for name, values, known in (("--forms", settings.forms, None), ("--babbling", settings.schedules, SCHEDULES)):
        if not values or len(set(values)) != len(values):
            raise ConfigError(name, list(values), "must name at least one, each once")
        if known is not None and not set(values) <= set(known):
            raise ConfigError(name, list(values), f"choose from {list(known)}")
    runs = len(settings.forms) * len(settings.schedules) * len(settings.seeds)
    if not settings.seeds or len(set(settings.seeds)) != len(settings.seeds) or runs > MAX_RUNS:
        raise ConfigError("--seeds", list(settings.seeds), f"must be distinct, with at most {MAX_RUNS} runs in all")
    if not settings.at or len(set(settings.at)) != len(settings.at) or settings.iterations < 1:
        raise ConfigError("--at", list(settings.at), "must be distinct iteration counts, the largest ≥ 1")
    for override in settings.overrides:
        key = override.split("=", 1)[0].lstrip("+~")
        for owned, option in OWNED_KEYS.items():
            if key == owned or (key.startswith(f"{owned}.") and owned != "controller"):
                raise ConfigError("--set", override, f"{owned} is set by {option}; give it there" if option else
                                  "the curve runs no Hydra app (OUT is its folder); hydra.* does not apply")
    chosen = compose_config(["controller=dm", *settings.overrides])["controller"]["babbling"]
    for form in settings.forms:
        if compose_config([f"controller={form}", *settings.overrides])["controller"]["name"] != "dm":
            raise ConfigError("--forms", form, "is not a DM controller config (the DMs are dm and dm_paper)")
        for schedule in settings.schedules:
            plain = compose_config(run_overrides(settings, form, schedule, settings.seeds[0], chosen))
            check_common(plain)  # what any job's values must be (a --set task.speed=inf ran for minutes)
            ctx = babbling_context(plain)
            dm_coding(plain["controller"], ctx.robot.lower, ctx.robot.upper, ctx.dt, task_dim=ctx.robot.task_dim)
            babbling_settings(plain["controller"])
            check_dm_for_robot(plain["controller"], "controller", ctx.robot)  # laid out for --set robot=…
            require_planar(ctx.robot, "--set", "robot=…", "the DM's learning curve (its grades of the map)",
                           "curves are drawn for the planar arms")
            n = ctx.robot.n_joints
            probes = settings.grid**n * settings.directions
            if probes > MAX_PROBES:  # the grade's grid has one axis per joint
                raise ConfigError("--grid", settings.grid, f"{settings.grid}^{n} postures × {settings.directions} "
                                  f"directions for the {n}-joint arm; at most {MAX_PROBES} probes (about 1 ms each)")
            check_curve_time(settings, plain, probes)
    return dict(chosen)


def check_curve_time(settings: CurveSettings, plain: Mapping[str, Any], probes: int) -> None:
    """The whole command's babbling and grading time, held against the config's ``limits.max_hours``
    before any babbling: ``--at 0 1000000000`` is refused at once, not after days."""
    from cerebellum_lab.jobs.job_checks import SECONDS_PER_PERIOD
    from cerebellum_lab.runtime.resources import Footprint, limits_from_config

    runs = len(settings.forms) * len(settings.schedules) * len(settings.seeds)
    footprint = Footprint()
    footprint.add_time("--at", settings.iterations, runs * settings.iterations * SECONDS_PER_PERIOD,
                       f"{runs} maps babbled to the largest --at")
    footprint.add_time("--at", settings.at, runs * len(settings.at) * probes * SECONDS_PER_PROBE,
                       f"{runs} × {len(settings.at)} grades of {probes} probes")
    footprint.check(limits_from_config(plain.get("limits")))


def run_one(settings: CurveSettings, form: str, schedule: str, seed: int, chosen: Mapping[str, Any]) -> dict[str, Any]:
    """Babble one map, grading it at ``settings.at``; returns its grades and its babbling wall time."""
    from cerebellum_lab.control.differential_map import DifferentialMap
    from cerebellum_lab.control.dm_controller import build_babbling_arm, dm_setup
    from cerebellum_lab.control.dm_training import BabblingTrainer, compile_kernels
    from cerebellum_lab.jobs.dm_babbling import babbling_context

    plain = compose_config(run_overrides(settings, form, schedule, seed, chosen))
    ctx = babbling_context(plain)
    network, coding, babbling, meta = dm_setup(plain["controller"], ctx)
    compile_kernels(network, coding, seed)
    trainer = BabblingTrainer(DifferentialMap(network, coding, seed), build_babbling_arm(ctx, babbling), babbling,
                              seed, meta)
    grades: list[dict[str, Any]] = []
    grading, grading_cpu = 0.0, 0.0

    def grade(iteration: int) -> None:
        nonlocal grading, grading_cpu
        started, started_cpu = time.perf_counter(), time.process_time()
        result = grade_weights(network, coding, trainer.dm.simulation.weights, ctx.robot, seed, settings.grid,
                               settings.directions, settings.speed, settings.margin_deg)
        grades.append({"iteration": iteration, **{k: v for k, v in result.summary().items() if k != "settings"}})
        grading += time.perf_counter() - started
        grading_cpu += time.process_time() - started_cpu

    started, started_cpu = time.perf_counter(), time.process_time()  # before the grade at 0, which is subtracted
    if 0 in settings.at:
        grade(0)
    trainer.run(progress=False, on_iteration=lambda k: grade(k) if k in settings.at else None)
    wall = time.perf_counter() - started - grading
    cpu = time.process_time() - started_cpu - grading_cpu
    return {"form": form, "network": plain["controller"]["network"]["name"], "schedule": schedule, "seed": seed,
            "strategy": babbling.strategy, "iterations": trainer.iteration,
            "presented": trainer.iteration - trainer.skipped, "probed": trainer.probed,
            "babbling_wall_s": wall, "babbling_cpu_s": cpu, "joint_space_coverage": trainer.schedule.coverage(),
            "grades": grades,
            "fingerprint": meta["fingerprint"]}


def aggregate(runs: Sequence[Mapping[str, Any]]) -> list[dict[str, Any]]:
    """Per (form, schedule): the seeds' wall times, and per iteration each metric over the seeds."""
    from cerebellum_lab.analysis.aggregate import describe

    groups: dict[tuple[str, str], list[Mapping[str, Any]]] = {}
    for run in runs:
        groups.setdefault((run["form"], run["schedule"]), []).append(run)
    out = []
    for (form, schedule), members in groups.items():
        iterations = sorted({g["iteration"] for run in members for g in run["grades"]})
        points = []
        for iteration in iterations:
            at = [g for run in members for g in run["grades"] if g["iteration"] == iteration]
            points.append({"iteration": iteration, **{m: describe([float(g[m]) for g in at]) for m in METRICS}})
        out.append({"form": form, "network": members[0]["network"], "schedule": schedule,
                    "seeds": sorted(int(run["seed"]) for run in members),
                    "babbling_wall_s": describe([float(run["babbling_wall_s"]) for run in members]),
                    "babbling_cpu_s": describe([float(run["babbling_cpu_s"]) for run in members]),
                    "points": points})
    return out


def paired_differences(runs: Sequence[Mapping[str, Any]], schedules: Sequence[str]) -> list[dict[str, Any]]:
    """Per form, each schedule's last grade minus the first schedule's (the baseline), seed by seed: the
    mean and 95 % t-interval of the paired differences of the mean and the 90th-percentile error. Seeds
    pair the same network, robot and camera, so the pairing removes what the seed alone decides."""
    from cerebellum_lab.analysis.aggregate import describe

    last = {(run["form"], run["schedule"], run["seed"]): run["grades"][-1] for run in runs}
    out = []
    for form in dict.fromkeys(run["form"] for run in runs):
        for schedule in schedules[1:]:
            seeds = [seed for (f, sch, seed) in last if f == form and sch == schedule
                     and (form, schedules[0], seed) in last]
            if not seeds:
                continue
            base = {seed: last[(form, schedules[0], seed)] for seed in seeds}
            out.append({"form": form, "schedule": schedule, "baseline": schedules[0], "seeds": sorted(seeds),
                        **{metric: describe([last[(form, schedule, seed)][metric] - base[seed][metric]
                                             for seed in sorted(seeds)])
                           for metric in ("direction_error_mean_deg", "direction_error_p90_deg")}})
    return out


def plot_curve(groups: Sequence[Mapping[str, Any]], save_to: Path | None = None) -> Any:
    """Mean and 90th-percentile direction error against iterations, 95 % bands over the seeds."""
    from matplotlib.figure import Figure

    figure = Figure(figsize=(11, 5.4))
    axes = figure.subplots(1, 2, sharey=True)
    styles = {"dm_paper": "--", "dm": "-"}
    for metric, ax, title in zip(("direction_error_mean_deg", "direction_error_p90_deg"), axes,
                                 ("mean direction error", "90th percentile"), strict=True):
        for group in groups:
            its = np.array([p["iteration"] for p in group["points"]], float)
            mean = np.array([p[metric]["mean"] for p in group["points"]], float)
            ci = [p[metric]["ci95"] or [m, m] for p, m in zip(group["points"], mean, strict=True)]
            label = f"{group['form']} ({group['network']}), {group['schedule']}"
            (line,) = ax.plot(its, mean, styles.get(group["form"], "-."), marker="o", ms=3, label=label)
            ax.fill_between(its, [c[0] for c in ci], [c[1] for c in ci], color=line.get_color(), alpha=0.15)
        ax.set(xlabel="babbling iterations", title=f"{title} (95 % t-interval over seeds)", ylim=(0, 180))
        ax.axhline(90.0, color="0.7", lw=0.8)
    axes[0].set_ylabel("direction error (°)")
    handles, labels = axes[0].get_legend_handles_labels()
    # as many columns as the longest label lets fit across the figure (~150 characters at this size)
    columns = max(1, min(4, len(labels), 150 // max(1, max((len(label) for label in labels), default=1))))
    figure.legend(handles, labels, loc="lower center", ncol=columns, fontsize=7, frameon=False)
    rows = -(-len(labels) // columns)
    figure.tight_layout(rect=(0, 0.04 + 0.045 * rows, 1, 1))
    if save_to is not None:
        figure.savefig(save_to, dpi=150)
    return figure


def run_curve(settings: CurveSettings, out: Path, jobs: int = 1) -> dict[str, Any]:
    """All runs (``jobs`` at a time, each in its own process when > 1), then ``curve.json`` and the figure."""
    from cerebellum_lab.console import log_to_queue, logs_from_workers
    from cerebellum_lab.storage.atomic_files import write_text_atomic

    chosen = check_curve(settings)
    todo = [(form, schedule, seed) for form in settings.forms for schedule in settings.schedules
            for seed in settings.seeds]
    runs: list[dict[str, Any]] = []
    if jobs <= 1:
        for form, schedule, seed in todo:
            runs.append(run_one(settings, form, schedule, seed, chosen))
            _log_run(runs[-1], len(runs), len(todo))
    else:
        with logs_from_workers() as worker_logs, ProcessPoolExecutor(
                max_workers=jobs, initializer=log_to_queue, initargs=(worker_logs,)) as pool:
            futures = [pool.submit(run_one, settings, form, schedule, seed, chosen) for form, schedule, seed in todo]
            for future in futures:
                runs.append(future.result())
                _log_run(runs[-1], len(runs), len(todo))
    groups = aggregate(runs)
    result = {"settings": {"forms": list(settings.forms), "schedules": list(settings.schedules),
                           "seeds": list(settings.seeds), "at": sorted(settings.at),
                           "overrides": list(settings.overrides), "grid": settings.grid,
                           "directions": settings.directions, "speed_m_s": settings.speed,
                           "margin_deg": settings.margin_deg, "even_babbling": dict(chosen)},
              "groups": groups, "paired": paired_differences(runs, settings.schedules), "runs": runs}
    out.mkdir(parents=True, exist_ok=True)
    write_text_atomic(out / "curve.json", json.dumps(result, indent=1) + "\n")
    plot_curve(groups, out / "dm_learning_curve.png")
    return result


def _log_run(run: Mapping[str, Any], done: int, total: int) -> None:
    last = run["grades"][-1]
    log.info(f"[{done}/{total}] {run['form']} {run['schedule']} seed {run['seed']}: mean direction error "
             f"{last['direction_error_mean_deg']:.1f}° after {last['iteration']} iterations "
             f"(babbling {run['babbling_wall_s']:.1f} s)")


def curve_table(result: Mapping[str, Any]) -> str:
    """Markdown: per (form, schedule) the last grade's metrics, mean [95 % CI] over the seeds."""
    from cerebellum_lab.analysis.aggregate import _fmt

    head = ("| form | network | babbling | seeds | iterations | mean error (°) | median (°) | p90 (°) | "
            "magnitude ratio | babbling wall (s) | babbling CPU (s) |")
    rows = [head, "|" + "---|" * 11]
    for group in result["groups"]:
        last = group["points"][-1]
        rows.append(f"| {group['form']} | {group['network']} | {group['schedule']} | {len(group['seeds'])} | "
                    f"{last['iteration']} | {_fmt(last['direction_error_mean_deg'])} | "
                    f"{_fmt(last['direction_error_median_deg'])} | {_fmt(last['direction_error_p90_deg'])} | "
                    f"{_fmt(last['magnitude_ratio_median'])} | {_fmt(group['babbling_wall_s'])} | "
                    f"{_fmt(group['babbling_cpu_s'])} |")
    paired = result.get("paired") or []
    if paired:
        rows += ["", f"paired against {paired[0]['baseline']} (the same seeds), last grade:", "",
                 "| form | babbling | seeds | Δ mean error (°) | Δ p90 (°) |", "|---|---|---|---|---|"]
        rows += [f"| {d['form']} | {d['schedule']} | {len(d['seeds'])} | {_fmt(d['direction_error_mean_deg'])} | "
                 f"{_fmt(d['direction_error_p90_deg'])} |" for d in paired]
    return "\n".join(rows)
