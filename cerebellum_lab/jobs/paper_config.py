"""A paper experiment's configs: ``paper.*`` checked, and each phase's config made from the experiment's
(the DM alone, the held-out test, the baselines)."""

from __future__ import annotations

import copy
from typing import Any

import numpy as np

from cerebellum_lab.closed_loop.task_registry import task_family
from cerebellum_lab.errors import ConfigError

EXPERIMENTS = ("random_reach", "radial", "contour")
#: The task of each experiment: the paper's, in the plane, or its 3-D form (experiment=paper3d/*, issue 27).
EXPERIMENT_TASKS = {"random_reach": ("random", "random3d"), "radial": ("radial", "radial3d"),
                    "contour": ("contour", "contour3d")}


def dm_only(plain: dict[str, Any]) -> dict[str, Any]:
    """The same run with the DM alone (the DM part of the dm_cb controller, same weights)."""
    config = copy.deepcopy(plain)
    config["controller"] = copy.deepcopy(plain["controller"]["dm"])
    return config


def with_task(plain: dict[str, Any], **task: Any) -> dict[str, Any]:
    config = copy.deepcopy(plain)
    config["task"].update(task)
    return config


def held_out_run(plain: dict[str, Any], paper: dict[str, Any], learning: bool) -> dict[str, Any]:
    """The held-out test: ``paper.held_out`` applied to the task (radial: one reach per target)."""
    config = with_task(plain, **dict(paper["held_out"]))
    if task_family(plain["task"]["name"]) == "radial":
        config["task"]["repetitions"] = 1
    config["controller"]["smith"]["learning"] = learning
    return config


def held_out_config(plain: dict[str, Any], paper: dict[str, Any]) -> dict[str, Any]:
    """The held-out test's config (frozen CB) of ``plain``."""
    return held_out_run(plain, paper, learning=False)


#: Baselines a paper experiment can add on the held-out targets (``paper.baselines``): the ideal inverse
#: Jacobian without a predictor, the Smith predictor on the true model with the ideal Jacobian (the upper
#: bound of control), and ``exact_cb``: the experiment's DM and Smith loop with an exact forward model in the
#: cerebellum's place (control.cb_controller.ExactForwardModel), what a perfect cerebellum would give (the
#: ceiling of learning).
BASELINES = ("jacobian", "smith", "exact_cb")


def baseline_config(plain: dict[str, Any], paper: dict[str, Any], name: str) -> dict[str, Any]:
    config = held_out_run(plain, paper, learning=False)
    if name == "exact_cb":  # the dm_cb controller as held out; its cerebellum is replaced when it is built
        config["controller"]["cb"]["babbling"]["iterations"] = 0
        return config
    config["controller"] = {"name": name}
    if name == "smith":
        config["controller"]["delay_periods"] = int(plain["robot"]["camera"]["delay_periods"])
    return config


def _same_kind(key: str, value: Any, like: Any) -> None:
    """ConfigError unless ``value`` is of the kind of ``like`` (bool, integer, or finite number)."""
    if isinstance(like, bool):
        ok, kind = isinstance(value, bool), "true or false"
    elif isinstance(like, int):
        ok, kind = isinstance(value, int) and not isinstance(value, bool), "an integer"
    elif isinstance(like, float):
        ok = isinstance(value, (int, float)) and not isinstance(value, bool) and np.isfinite(value)
        kind = "a finite number"
    else:
        ok, kind = type(value) is type(like), f"of the kind of the task's value {like!r}"
    if not ok:
        raise ConfigError(key, value, f"must be {kind}")


def _targets_in_dm_region(plain: dict[str, Any], paper: dict[str, Any]) -> None:
    """``paper.targets_in_dm_region``: the random task's ``region`` becomes the DM's ``reliable_region``
    (in ``plain``, so every check and phase sees the region the targets are drawn in)."""
    wanted = paper.get("targets_in_dm_region", False)
    if not isinstance(wanted, bool):
        raise ConfigError("paper.targets_in_dm_region", wanted, "must be true or false")
    if not wanted:
        return
    region = plain["task"].get("region") or {}
    reliable = plain["controller"]["dm"]["reliable_region"]
    if region == reliable:  # resolved already (the job's checks run before the job, on the same config)
        return
    if any(value is not None for value in region.values()):
        raise ConfigError("task.region", region, "is set from controller.dm.reliable_region while "
                          "paper.targets_in_dm_region=true: give the region there, or set the flag false")
    plain["task"]["region"] = copy.deepcopy(reliable)


def validate_paper_config(plain: dict[str, Any]) -> dict[str, Any]:
    """Check ``paper.*`` and every phase's config before the experiment builds or writes anything (and
    resolve ``paper.targets_in_dm_region`` into ``plain``'s task)."""
    from cerebellum_lab.config.validate import validate_seed

    validate_seed(plain.get("seed"))
    paper = plain.get("paper") or {}
    if paper.get("experiment") not in EXPERIMENTS:
        raise ConfigError("paper.experiment", paper.get("experiment"), f"choose one of {list(EXPERIMENTS)}")
    if plain["controller"]["name"] != "dm_cb":
        raise ConfigError("controller", plain["controller"]["name"], "the paper's experiments need controller=dm_cb")
    tasks = EXPERIMENT_TASKS[paper["experiment"]]
    if plain["task"]["name"] not in tasks:
        raise ConfigError("task", plain["task"]["name"], f"paper.experiment={paper['experiment']} needs "
                          f"task={tasks[0]} (or task={tasks[1]} on robot=ur3_spatial)")
    if task_family(plain["task"]["name"]) == "random":
        _targets_in_dm_region(plain, paper)
    needs = {"random_reach": ("training_iterations",), "radial": ("rounds", "snapshots"),
             "contour": ("training_laps",)}[paper["experiment"]]
    for key in needs:
        if key not in paper:
            raise ConfigError(f"paper.{key}", f"is missing (paper.experiment={paper['experiment']} needs it)")
    for key, low in (("training_iterations", 0), ("training_laps", 0), ("rounds", 1)):
        if key in paper and (isinstance(paper[key], bool) or not isinstance(paper[key], int) or paper[key] < low):
            raise ConfigError(f"paper.{key}", paper[key], f"must be an integer ≥ {low}")
    if "snapshots" in paper:
        snapshots = paper["snapshots"]
        rounds = paper.get("rounds", 1)
        if not isinstance(snapshots, list) or not all(isinstance(k, int) and not isinstance(k, bool)
                                                      and 1 <= k <= rounds for k in snapshots):
            raise ConfigError("paper.snapshots", snapshots, f"must be a list of rounds in 1 … {rounds} (paper.rounds)")
    held_out = paper.get("held_out")
    if not isinstance(held_out, dict):
        raise ConfigError("paper.held_out", held_out, "a mapping of task keys for the held-out test "
                          "(e.g. {rotation_deg: 22.5})")
    unknown = sorted(set(held_out) - set(plain["task"]))
    if unknown:
        raise ConfigError(f"paper.held_out.{unknown[0]}", held_out[unknown[0]],
                          f"not a key of task={plain['task']['name']}; choose from {sorted(plain['task'])}")
    for key, value in held_out.items():  # paper.* is not typed by a schema: the task's own value is the type
        _same_kind(f"paper.held_out.{key}", value, plain["task"][key])
    for name in paper.get("baselines") or []:
        if name not in BASELINES:
            raise ConfigError("paper.baselines", name, f"choose from {list(BASELINES)}")
    probe = paper.get("probe") or {}
    for key in ("n_states", "n_directions"):
        value = probe.get(key)
        if isinstance(value, bool) or not isinstance(value, int) or value < 1:
            raise ConfigError(f"paper.probe.{key}", value, "must be an integer ≥ 1")
    value = probe.get("perturbation")
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not 0.0 <= value <= 2.0:
        raise ConfigError("paper.probe.perturbation", value, "must be a number in [0, 2]")
    from cerebellum_lab.closed_loop.task_registry import validate_task_values
    from cerebellum_lab.config.validate import validate_controller, validate_robot

    validate_robot(plain["robot"])
    for config in (plain, dm_only(plain), held_out_run(plain, paper, learning=False)):
        validate_task_values(config["task"])
        validate_controller(config["controller"])
    return paper



