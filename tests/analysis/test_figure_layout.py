"""Every figure the project draws keeps its text inside the figure and its titles and labels apart.

Each figure is drawn from the small real runs of ``conftest.py`` (each experiment; every paper figure,
every phase folder's own figure, the aggregate figure) and saved at its own size and dpi into memory,
and what that save draws is checked: a label that falls off the page or a suptitle written over a
panel title is invisible to every other test, which looks at artists, not at where they land.
"""

from __future__ import annotations

import io
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

import pytest
from matplotlib.backend_bases import RendererBase
from matplotlib.figure import Figure
from matplotlib.text import Text
from matplotlib.transforms import Bbox

from cerebellum_lab.analysis import aggregate_figure as af
from cerebellum_lab.analysis import figures as fg
from cerebellum_lab.analysis import paper_figures as pf
from cerebellum_lab.analysis.aggregate import aggregate
from cerebellum_lab.storage.run_dir import read_summary

RUNS = ("small_random_reach_run", "small_paper_run", "small_contour_run")
#: Slack for antialiasing and rounding, in pixels.
TOLERANCE_PX = 1.0


@contextmanager
def _recording_texts() -> Iterator[dict[int, tuple[Text, Bbox, Bbox]]]:
    """Every text drawn while active: id → (artist, its window extent, the figure's bbox), both taken
    in the draw itself (at the dpi being saved) and the last draw's when a save draws twice.

    Only drawn texts count: a tick label outside the view or an empty title exists but is never drawn."""
    drawn: dict[int, tuple[Text, Bbox, Bbox]] = {}
    original = Text.draw

    def draw(self: Text, renderer: RendererBase) -> None:
        original(self, renderer)
        if self.get_visible() and self.get_text().strip():
            drawn[id(self)] = (self, self.get_window_extent(renderer).frozen(), self.figure.bbox.frozen())

    Text.draw = draw  # type: ignore[method-assign]
    try:
        yield drawn
    finally:
        Text.draw = original  # type: ignore[method-assign]


def layout_problems(fig: Figure, dpi: float) -> list[str]:
    """What is wrong with ``fig`` saved at ``dpi``: texts outside the figure, and titles, suptitle or
    axis labels of different axes that overlap."""
    with _recording_texts() as drawn:
        fig.savefig(io.BytesIO(), format="png", dpi=dpi)
    problems = []
    for text, box, page in drawn.values():
        if (box.x0 < page.x0 - TOLERANCE_PX or box.y0 < page.y0 - TOLERANCE_PX
                or box.x1 > page.x1 + TOLERANCE_PX or box.y1 > page.y1 + TOLERANCE_PX):
            problems.append(f"{text.get_text()!r} at {[round(v) for v in box.extents]} lies outside the figure "
                            f"{[round(v) for v in page.extents]}")
    owner: dict[int, int] = {}  # title or label → the index of its axes (−1: the figure's own)
    for i, ax in enumerate(fig.axes):
        for label in (ax.title, ax._left_title, ax._right_title, ax.xaxis.label, ax.yaxis.label):
            owner[id(label)] = i
    for label in (fig._suptitle, fig._supxlabel, fig._supylabel):
        if label is not None:
            owner[id(label)] = -1
    labels = [(text, box) for key, (text, box, _) in drawn.items() if key in owner]
    for i, (a, box_a) in enumerate(labels):
        for b, box_b in labels[i + 1:]:
            if owner[id(a)] != owner[id(b)] and box_a.overlaps(box_b):
                problems.append(f"{a.get_text()!r} overlaps {b.get_text()!r}")
    return problems


def test_the_check_sees_text_off_the_page_and_colliding_titles() -> None:
    fig = Figure(figsize=(3.0, 2.0))  # no layout engine: nothing moves out of the way
    ax = fig.add_subplot()
    ax.set_title("a panel title")
    ax.set_xlabel("an x label far too long to fit under so narrow a figure, on either side")
    fig.suptitle("a suptitle", y=0.98)  # drawn at the height of the panel title
    problems = layout_problems(fig, fg.DPI)
    assert any("lies outside" in p and "x label" in p for p in problems)
    assert any("overlaps" in p and "suptitle" in p for p in problems)
    fine = Figure(figsize=(3.0, 2.0), layout="constrained")
    ax = fine.add_subplot()
    ax.set(title="a panel title", xlabel="x [mm]")
    fine.suptitle("a suptitle")
    assert layout_problems(fine, fg.DPI) == []


@pytest.mark.parametrize("run_fixture", RUNS)
def test_every_paper_figure_fits(run_fixture: str, request: pytest.FixtureRequest) -> None:
    run: Path = request.getfixturevalue(run_fixture)
    figures = pf.FIGURES[read_summary(run)["experiment"]]
    problems = {name: layout_problems(draw(run), fg.DPI) for name, draw in figures.items()}
    assert not {k: v for k, v in problems.items() if v}, problems


@pytest.mark.parametrize("run_fixture", RUNS)
def test_every_run_figure_fits(run_fixture: str, request: pytest.FixtureRequest) -> None:
    run: Path = request.getfixturevalue(run_fixture)
    phases = sorted(log.parent for log in run.rglob("log.mcap"))
    assert len(phases) >= 4  # without_cb, with_cb, trained_cb, untrained_cb (and any training phases)
    problems = {str(p.relative_to(run)): layout_problems(fg.run_figure(p), fg.DPI) for p in phases}
    assert not {k: v for k, v in problems.items() if v}, problems


def test_the_aggregate_figure_fits(small_random_reach_run: Path, small_paper_run: Path,
                                   small_contour_run: Path) -> None:
    records = []
    for run in (small_random_reach_run, small_paper_run, small_contour_run):
        summary = read_summary(run)
        overrides = {"task": summary["task"], "robot.camera.delay_periods": str(summary["camera_delay"]), "seed": "0"}
        records.append((overrides, summary))
    fig = af.plot_conditions_against(aggregate(records), "robot.camera.delay_periods")
    assert len([ax for ax in fig.axes if ax.get_visible()]) == 3  # one panel per task
    assert layout_problems(fig, af.DPI) == []


def test_the_dm_grade_and_learning_figures_fit() -> None:
    """The figures of dm_babbling and cerebellum-lab-grade-dm: a grade of the ideal map (the true
    inverse Jacobian, so no network is needed) and a learning curve."""
    import numpy as np

    from cerebellum_lab.apps.grade_dm import grade_map, joint_grid, plot_grade
    from cerebellum_lab.jobs.dm_babbling import plot_learning
    from cerebellum_lab.robot.models import build_robot
    from tests.experiments.conftest import make

    robot = build_robot(make()["robot"])
    grid = joint_grid(robot.lower, robot.upper, 5, np.radians(5.0))
    result = grade_map(lambda x_dot, theta: np.linalg.solve(robot.jacobian(theta), x_dot), robot.jacobian, robot.fk,
                       grid, 8, 0.05)
    assert layout_problems(plot_grade(result, "DM after 3000 babbling iterations (random)"), 150) == []
    grades = [{"iteration": k, "direction_error_mean_deg": 90.0 / k, "direction_error_median_deg": 80.0 / k}
              for k in (1, 2, 3)]
    assert layout_problems(plot_learning(grades, "coverage"), 150) == []
