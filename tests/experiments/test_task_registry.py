"""A new task costs two files: its class (here, registered by this test) and its YAML (here, written into
a user's config folder). Nothing in the package names it, yet the real entry point plans it, checks it,
sizes it, runs it with the Jacobian controller, writes its metrics and draws its figure."""

from __future__ import annotations

import json
from collections.abc import Iterator, Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from omegaconf import MISSING

from cerebellum_lab.closed_loop import task_registry
from cerebellum_lab.closed_loop.metrics import distance_to_segment
from cerebellum_lab.closed_loop.plan import Goal, TaskPlan
from cerebellum_lab.closed_loop.task_registry import ReachingTask, available_tasks, get_task, register_task
from cerebellum_lab.config.schema import TaskConfig
from cerebellum_lab.config.validate import check_in_workspace, check_pair, check_positive
from cerebellum_lab.errors import BadInputError, ConfigError
from cerebellum_lab.jobs.runner import check_job, run_experiment
from cerebellum_lab.paths import USER_CONFIG_DIR_ENV
from cerebellum_lab.storage.summary_schema import summary_problems
from tests.registries import isolate

# --- file 1: the task's module ------------------------------------------------------------------------


@dataclass
class LineTaskConfig(TaskConfig):
    start: list[float] = MISSING
    end: list[float] = MISSING
    n_points: int = MISSING


class LineTask(ReachingTask):
    """``n_points`` equally spaced goals along the segment start→end, each reached from the previous one;
    besides the reaches, how far the whole path strays from the line."""

    name = "line"
    schema = LineTaskConfig

    def validate(self, t: Mapping[str, Any]) -> None:
        check_positive(t, "task", "n_points")
        check_pair(t["start"], "task.start")
        check_pair(t["end"], "task.end")

    def goal_count(self, t: Mapping[str, Any]) -> tuple[str, float]:
        return "task.n_points", float(t["n_points"])

    def plan(self, t: Mapping[str, Any], robot: Any, seed: int, margin: float) -> TaskPlan:
        a, b = np.asarray(list(t["start"]), float), np.asarray(list(t["end"]), float)
        check_in_workspace(robot, a, margin, "task.start", list(a), "the line's start")
        check_in_workspace(robot, b, margin, "task.end", list(b), "the line", segments_from=a)
        n = int(t["n_points"])
        goals = [Goal(a + (b - a) * k / n, t["tolerance"], t["timeout_s"], label=f"point {k}") for k in range(1, n + 1)]
        return TaskPlan("line", a, goals)

    def metrics(self, t: Mapping[str, Any], result: Any, plan: TaskPlan) -> dict[str, Any]:
        out = super().metrics(t, result, plan)
        a, b = np.asarray(list(t["start"]), float), np.asarray(list(t["end"]), float)
        out["line_max_deviation_mm"] = float(np.max(distance_to_segment(result.x_true, a, b))) * 1000.0
        return out


# --- file 2: its YAML, in a user's config folder --------------------------------------------------------

LINE_YAML = """\
# A straight line: n_points equally spaced goals from start to end.
defaults:
  - /schema/task/line@_here_
  - _self_

name: line
start: [0.28, 0.15]
end: [0.35, 0.20]
n_points: 4
speed: 0.01
tolerance: 0.001
timeout_s: 30.0
"""


@pytest.fixture
def line_task(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> Iterator[type[LineTask]]:
    """LineTask registered (only for this test: the registry is restored after) and its YAML in a user's
    config folder, put first in the search path as ``--config-dir`` does."""
    isolate(monkeypatch, task_registry.TASKS)
    register_task(LineTask)
    folder = tmp_path / "user_configs"
    (folder / "task").mkdir(parents=True)
    (folder / "task" / "line.yaml").write_text(LINE_YAML, encoding="utf-8")
    monkeypatch.setenv(USER_CONFIG_DIR_ENV, str(folder))
    yield LineTask


def test_a_task_from_outside_the_package_runs_end_to_end(line_task, make_cfg, tmp_path) -> None:
    cfg = make_cfg("task=line", "controller=jacobian", "figures=true")
    summary = run_experiment(cfg, tmp_path / "run")

    written = json.loads((tmp_path / "run" / "summary.json").read_text(encoding="utf-8"))
    assert written["task"] == summary["task"] == "line"
    assert len(written["reaches"]) == 4 and written["success_rate"] == 1.0
    assert all(r["reached"] and r["final_error_mm"] < 2.0 for r in written["reaches"])
    ends = np.array([r["target"] for r in written["reaches"]])
    np.testing.assert_allclose(ends[-1], [0.35, 0.20])
    np.testing.assert_allclose(np.diff(ends, axis=0), np.tile([[0.0175, 0.0125]], (3, 1)), atol=1e-12)
    assert 0.0 <= written["line_max_deviation_mm"] < 1.0  # the task's own metric, beside the reaching ones
    assert summary_problems(written) == []
    assert (tmp_path / "run" / "line.png").is_file()  # the reaching figure, for a task the figures do not know


def test_the_new_tasks_checks_and_size_come_from_its_class(line_task, make_cfg) -> None:
    with pytest.raises(ConfigError, match=r"^task\.n_points=0: must be > 0$"):
        check_job(make_cfg("task=line", "task.n_points=0"))
    with pytest.raises(ConfigError, match=r"^task\.end=\[5, 5\]: the line leaves the joint-limited workspace"):
        check_job(make_cfg("task=line", "task.end=[5,5]"))
    with pytest.raises(BadInputError, match=r"^task\.n_points=1000000000: needs about"):
        check_job(make_cfg("task=line", "task.n_points=1000000000"))
    shipped = ["random", "radial", "contour", "radial3d", "random3d", "contour3d"]
    assert available_tasks() == [*shipped, "line"]
    choices = ", ".join(f"'{n}'" for n in [*shipped, "line"])
    with pytest.raises(ConfigError, match=r"choose one of \[" + choices + r"\]"):
        get_task("sideways")


def test_registering_a_second_task_under_a_taken_name_is_refused(line_task) -> None:
    class Other(LineTask):
        pass

    with pytest.raises(ValueError, match="'line' is already registered"):
        register_task(Other)
    register_task(LineTask)  # the same class again: nothing happens


def test_an_installed_package_adds_its_task_through_the_entry_point_group(monkeypatch) -> None:
    class FakeEntryPoint:
        def load(self) -> type[LineTask]:
            return LineTask

    import importlib.metadata

    isolate(monkeypatch, task_registry.TASKS, reload=True)
    seen: list[str] = []

    def entry_points(group: str) -> list[FakeEntryPoint]:
        seen.append(group)
        return [FakeEntryPoint()]

    monkeypatch.setattr(importlib.metadata, "entry_points", entry_points)
    assert available_tasks()[-1] == "line" and seen == ["cerebellum_lab.tasks"]
    assert isinstance(get_task("line"), LineTask)


def test_the_shipped_tasks_are_registered_in_the_order_their_refusal_lists_them() -> None:
    assert available_tasks()[:3] == ["random", "radial", "contour"]
    with pytest.raises(ConfigError, match=r"^task\.name=sideways: unknown task; choose one of \['random', 'radial', "
                       r"'contour'"):
        get_task("sideways")
