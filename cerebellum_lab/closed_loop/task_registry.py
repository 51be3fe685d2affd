"""Tasks by name: each task is one class that holds everything about it, registered under ``task.name``.

A task used to be spread over six files (its plan, the build's dispatch, its metrics, its ranges, its
schema, its goal count for the memory estimate), each with an ``if name == ...`` chain.  Now each is a
:class:`Task` subclass, registered by name, and the build, the summary, the checks and the memory
estimate ask the registry (as Nengo's ``Builder.register`` does for its objects)::

    @register_task
    class LineTask(ReachingTask):
        name = "line"
        schema = LineTaskConfig          # a dataclass extending config.schema.TaskConfig
        def validate(self, t): ...       # the task's own ranges (ConfigError naming the key)
        def goal_count(self, t): ...     # ("task.n_points", 10.0): the key that sets the goal count
        def plan(self, t, robot, seed, margin): ...   # a TaskPlan; ConfigError if it leaves the workspace

A new task is that module and its YAML (``configs/task/<name>.yaml`` or a user's ``--config-dir``,
starting with ``defaults: [/schema/task/<name>@_here_, _self_]``).  Registering a task stores its schema
in Hydra's ConfigStore.  The shipped tasks (``random_task``, ``radial_task``, ``contour_task``) register
when ``cerebellum_lab.closed_loop`` is imported; an installed package adds its own through the entry
point group ``cerebellum_lab.tasks`` (each entry a Task class, or a module that registers one).  Tasks
are never built from a user-supplied ``_target_``: a YAML file cannot make the program import code.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from collections.abc import Mapping
from dataclasses import fields
from typing import TYPE_CHECKING, Any, ClassVar, TypeVar

from cerebellum_lab.closed_loop.metrics import reaching_metrics
from cerebellum_lab.closed_loop.plan import TaskPlan
from cerebellum_lab.config.schema import store_schema
from cerebellum_lab.config.validate import check_positive
from cerebellum_lab.errors import ConfigError
from cerebellum_lab.plugins import Registry, provider_of

if TYPE_CHECKING:
    from cerebellum_lab.closed_loop.results import LoopResult
    from cerebellum_lab.robot.planar_arm import PlanarArm

#: The entry point group of tasks from installed packages.
ENTRY_POINT_GROUP = "cerebellum_lab.tasks"


class Task(ABC):
    """One task: its config's schema and ranges, its goals, their count, and its summary metrics.

    Methods take the task's plain config node ``t`` (``cfg["task"]``); none keeps state between runs.
    """

    #: ``task.name`` in the YAML, the summary's ``task`` and the figure's file name.
    name: ClassVar[str]
    #: The typed schema (a dataclass extending ``config.schema.TaskConfig``), stored as ``schema/task/<name>``.
    schema: ClassVar[type]
    #: The task space it plans in: 2 (the plane of a planar arm) or 3 (a spatial arm's world x, y, z).
    task_dim: ClassVar[int] = 2
    #: Which of the paper's tasks it is a form of (``random``, ``radial``, ``contour``: the paper experiments'
    #: schedules and measures; a 3-D task inherits its planar form's), or None for another task.
    family: ClassVar[str | None] = None

    def validate(self, t: Mapping[str, Any]) -> None:  # noqa: B027 - a task without own keys checks nothing
        """Range checks of the task's own keys (``speed``, ``tolerance``, ``timeout_s`` are checked before)."""

    @abstractmethod
    def goal_count(self, t: Mapping[str, Any]) -> tuple[str, float]:
        """The key that sets the number of goals (named when a run would be too big) and that number."""

    @abstractmethod
    def plan(self, t: Mapping[str, Any], robot: PlanarArm, seed: int, margin: float) -> TaskPlan:
        """The goals; ConfigError when a target or its path leaves the workspace (``margin`` in rad).
        Random draws come from ``control.named_rng(seed, <name>)``."""

    @abstractmethod
    def metrics(self, t: Mapping[str, Any], result: LoopResult, plan: TaskPlan) -> dict[str, Any]:
        """The task's part of summary.json, from the true path (``result.x_true``) and the goal records."""

    @abstractmethod
    def describe(self, summary: Mapping[str, Any]) -> str:
        """The task's part of the paragraph printed at the end of a run."""


class ReachingTask(Task):
    """A task of reaches from a start to a target (random, radial): per-reach deviation and time."""

    def metrics(self, t: Mapping[str, Any], result: LoopResult, plan: TaskPlan) -> dict[str, Any]:
        return reaching_metrics(result, plan.meta.get("sequence"))

    def describe(self, summary: Mapping[str, Any]) -> str:
        n = len(summary["reaches"])
        return (f"{n} reaches, mean max deviation {summary['mean_max_deviation_mm']:.2f} mm, mean reach time "
                f"{summary['mean_reach_time_s']:.1f} s, success rate {100 * summary['success_rate']:.0f} %")


T = TypeVar("T", bound=type[Task])


def _adopt_task(name: str, loaded: Any) -> None:
    """An entry point's object that is not a module: a Task class, registered under its own name."""
    if not (isinstance(loaded, type) and issubclass(loaded, Task)):
        raise TypeError(f"entry point {ENTRY_POINT_GROUP}:{name} gives {loaded!r}: a task entry is a module that "
                        "registers its Task on import, or a Task class")
    register_task(loaded)


#: The tasks by ``task.name``, each an instance of its class (:class:`~cerebellum_lab.plugins.Registry`).
TASKS: Registry[Task] = Registry("task", ENTRY_POINT_GROUP, adopt=_adopt_task)


def register_task(cls: T, *, replace: bool = False) -> T:
    """Make ``task.name == cls.name`` use ``cls`` and store its schema (usable as a class decorator)."""
    if not isinstance(getattr(cls, "name", None), str) or not isinstance(getattr(cls, "schema", None), type):
        raise TypeError(f"{cls.__name__} needs a name (task.name) and a schema (a TaskConfig dataclass) to register")
    held = TASKS.held(cls.name)
    if type(held) is cls and not replace:
        return cls  # a module imported twice, or its entry point naming the class it registered
    # which of two packages' tasks a config runs must not depend on import order: one line naming both
    TASKS.add(cls.name, cls(), replace=replace, provider=provider_of(cls))
    store_schema("task", cls.name, cls.schema)
    return cls


def load_task_plugins() -> None:
    """Register the tasks of installed packages (entry point group ``cerebellum_lab.tasks``), once; a
    conflict is raised again at the next call."""
    TASKS.load()


def available_tasks() -> list[str]:
    """The registered names, in registration order (the shipped ones first: random, radial, contour)."""
    return TASKS.names()


def get_task(name: str) -> Task:
    """The task registered as ``name``; ConfigError on ``task.name`` (naming the choices) when unknown."""
    task = TASKS.get(name)
    if task is None:
        raise ConfigError("task.name", name, f"unknown task; choose one of {available_tasks()}")
    return task


def task_family(name: str) -> str | None:
    """The paper's task that ``name`` is a form of (:attr:`Task.family`): ``radial3d`` is ``radial``."""
    task = TASKS.get(name)
    return None if task is None else task.family


#: The largest goal tolerance a task takes (m): larger ends every reach before it starts.
MAX_TOLERANCE_M = 0.1


def validate_task_values(t: Mapping[str, Any]) -> None:
    """Checks of ``task.*`` that need no robot: the name, what every task has, then the task's own."""
    task = get_task(t["name"])
    missing = [f.name for f in fields(task.schema) if f.name not in t]
    if missing:  # e.g. task=contour task.name=radial: the contour's keys under the radial task's name
        raise ConfigError("task.name", t["name"], f"lacks the {t['name']} task's keys {missing}; choose a task "
                          f"with task={t['name']}, not by renaming another")
    check_positive(t, "task", "speed", "tolerance", "timeout_s")
    if float(t["tolerance"]) > MAX_TOLERANCE_M:  # a reach that ends where it starts measures nothing
        raise ConfigError("task.tolerance", t["tolerance"], f"must be at most {MAX_TOLERANCE_M} m (the UR3's "
                          "reach is 0.5 m; the tasks use 1–2 mm)")
    task.validate(t)
