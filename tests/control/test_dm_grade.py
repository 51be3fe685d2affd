"""The DM's grade: exact on maps whose errors are known, over the whole joint range; the curve command runs."""

from __future__ import annotations

import json

import numpy as np
import pytest

from cerebellum_lab.jobs.dm_grading import grade_range, plot_grade
from cerebellum_lab.robot import PlanarUR3

LOWER, UPPER = np.radians([-110.0, 60.0]), np.radians([-30.0, 150.0])
POSTURE = {"shoulder_pan_joint": 0.0, "wrist_1_joint": -np.pi / 2, "wrist_2_joint": 0.0, "wrist_3_joint": 0.0}


@pytest.fixture(scope="module")
def robot() -> PlanarUR3:
    return PlanarUR3(POSTURE, LOWER, UPPER)


def rotation(deg: float) -> np.ndarray:
    a = np.radians(deg)
    return np.array([[np.cos(a), -np.sin(a)], [np.sin(a), np.cos(a)]])


def test_the_exact_inverse_grades_zero_over_the_whole_joint_range(robot) -> None:
    result = grade_range(lambda x_dot, theta: np.linalg.solve(robot.jacobian(theta), x_dot), robot, 9, 8)
    summary = result.summary()
    assert summary["direction_error_mean_deg"] < 1e-5 and summary["direction_error_p90_deg"] < 1e-5
    assert summary["magnitude_ratio_median"] == pytest.approx(1.0, abs=1e-9)
    assert summary["silent_fraction"] == 0.0
    # the grid is the paper's whole range, limits included
    assert np.allclose(result.theta.min(axis=0), LOWER) and np.allclose(result.theta.max(axis=0), UPPER)
    assert summary["settings"]["joint_range_deg"] == [[-110.0, -30.0], [60.0, 150.0]]
    assert summary["settings"]["margin_deg"] == 0.0 and summary["grid_points"] == 81
    points = result.per_point()
    assert len(points["theta_deg"]) == 81 and max(points["direction_error_mean_deg"]) < 1e-5


def test_known_wrong_maps_grade_as_wrong_as_they_are(robot) -> None:
    def rotated(x_dot, theta):  # asks the exact inverse for ẋ turned by 40° and slowed by half
        return np.linalg.solve(robot.jacobian(theta), 0.5 * rotation(40.0) @ x_dot)

    summary = grade_range(rotated, robot, 5, 8).summary()
    for key in ("direction_error_mean_deg", "direction_error_median_deg", "direction_error_p90_deg"):
        assert summary[key] == pytest.approx(40.0, abs=1e-6)
    assert summary["magnitude_ratio_median"] == pytest.approx(0.5, abs=1e-9)
    silent = grade_range(lambda x_dot, theta: np.zeros(2), robot, 3, 4).summary()
    assert silent["direction_error_mean_deg"] == 180.0 and silent["silent_fraction"] == 1.0
    # the Jacobian's transpose moves the arm less than 90° off, by an amount that changes over the workspace
    transpose = grade_range(lambda x_dot, theta: robot.jacobian(theta).T @ x_dot, robot, 5, 8)
    errors = transpose.direction_error_deg
    assert 5.0 < errors.mean() < 90.0 and errors.max() < 90.0
    assert np.ptp(errors.mean(axis=1)) > 5.0  # some regions worse than others: the heat map has something to show
    with_margin = grade_range(lambda x_dot, theta: np.zeros(2), robot, 3, 4, margin_deg=5.0)
    assert np.allclose(with_margin.theta.min(axis=0), LOWER + np.radians(5.0))


def test_the_heat_maps_are_drawn_over_the_workspace(robot, tmp_path) -> None:
    result = grade_range(lambda x_dot, theta: robot.jacobian(theta).T @ x_dot, robot, 4, 4)
    figure = plot_grade(result, "J transpose", tmp_path / "grade.png")
    assert (tmp_path / "grade.png").stat().st_size > 10_000
    assert [ax.get_title() for ax in figure.axes[:3]] == ["direction error", "magnitude ratio",
                                                         "all grid points × directions"]


def test_the_learning_curve_command_writes_its_curves(tmp_path, capsys) -> None:
    from cerebellum_lab.apps.grade_dm import main

    out = tmp_path / "curve"
    main(["--curve", str(out), "--seeds", "0", "1", "--at", "0", "20", "--babbling", "random", "even_novelty",
          "--grid", "3", "--directions", "4"])
    result = json.loads((out / "curve.json").read_text())
    assert (out / "dm_learning_curve.png").is_file()
    assert len(result["runs"]) == 2 * 2 * 2 and len(result["groups"]) == 4
    assert {(g["form"], g["network"]) for g in result["groups"]} == {("dm_paper", "differential_map"),
                                                                     ("dm", "dm_conjunctive")}
    for group in result["groups"]:
        assert [p["iteration"] for p in group["points"]] == [0, 20]
        first = group["points"][0]["direction_error_mean_deg"]
        assert first["n"] == 2 and first["mean"] == 180.0  # an untrained map commands nothing
        assert group["babbling_wall_s"]["n"] == 2
    # a grade at iteration 0 is not babbling, and not subtracted from a time that never held it
    assert all(r["babbling_wall_s"] > 0 and r["babbling_cpu_s"] > 0 for r in result["runs"])
    assert result["settings"]["even_babbling"]["drift"] is not None
    assert {r["strategy"] for r in result["runs"]} == {"random", "even"}
    printed = capsys.readouterr().out
    assert "| dm | dm_conjunctive | even_novelty | 2 | 20 |" in printed
    # each schedule against the first, seed by seed
    by = {(r["form"], r["schedule"], r["seed"]): r["grades"][-1]["direction_error_mean_deg"] for r in result["runs"]}
    for paired in result["paired"]:
        assert paired["baseline"] == "random" and paired["schedule"] == "even_novelty" and paired["seeds"] == [0, 1]
        differences = [by[(paired["form"], "even_novelty", s)] - by[(paired["form"], "random", s)] for s in (0, 1)]
        assert paired["direction_error_mean_deg"]["mean"] == pytest.approx(np.mean(differences))
    assert [p["form"] for p in result["paired"]] == ["dm_paper", "dm"]
    assert "paired against random (the same seeds)" in printed
