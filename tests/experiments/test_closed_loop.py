"""Closed-loop behaviour of the classical controllers on short versions of the tasks."""

import json

import numpy as np
import pytest

from cerebellum_lab.closed_loop import metrics
from cerebellum_lab.jobs.runner import run_experiment
from cerebellum_lab.task_measures import contour_points, first_order_filter

SHORT_RADIAL = ("task=radial", "task.repetitions=1")


def run(make_cfg, tmp_path, *overrides):
    cfg = make_cfg(*overrides, "log_mcap=false")
    return run_experiment(cfg, tmp_path / "run")


@pytest.fixture(scope="module")
def radial_results(tmp_path_factory, make_cfg):
    """jacobian D=0, jacobian D=5 and smith D=5 on the 8 radial targets, once for the module."""
    out = {}
    for name, ov in {"jac0": ["controller=jacobian", "robot.camera.delay_periods=0"],
                     "jac5": ["controller=jacobian", "robot.camera.delay_periods=5"],
                     "smith5": ["controller=smith", "robot.camera.delay_periods=5"]}.items():
        cfg = make_cfg("log_mcap=false", *SHORT_RADIAL, *ov)
        out[name] = run_experiment(cfg, tmp_path_factory.mktemp(name))
    return out


def test_ideal_controller_reaches_every_radial_target_without_delay(radial_results):
    s = radial_results["jac0"]
    assert len(s["reaches"]) == 8 and s["success_rate"] == 1.0
    for r in s["reaches"]:
        assert r["reached"] and r["max_deviation_mm"] < 0.5
        assert r["reach_time_s"] == pytest.approx(0.1 / 0.005, rel=0.1)
        assert np.linalg.norm(np.subtract(r["target"], r["start"])) == pytest.approx(0.1)


def test_delay_degrades_the_plain_map_and_the_smith_predictor_restores_it(radial_results):
    d0 = radial_results["jac0"]["mean_max_deviation_mm"]
    d5 = radial_results["jac5"]["mean_max_deviation_mm"]
    s5 = radial_results["smith5"]["mean_max_deviation_mm"]
    assert d5 > 4 * d0
    assert s5 < 0.5 * d5
    assert radial_results["smith5"]["success_rate"] == 1.0


def test_same_config_and_seed_give_the_same_metrics_bit_for_bit(make_cfg, tmp_path):
    a = run(make_cfg, tmp_path / "a", "task=random", "task.n_targets=2", "controller=coarse", "seed=3")
    b = run(make_cfg, tmp_path / "b", "task=random", "task.n_targets=2", "controller=coarse", "seed=3")
    c = run(make_cfg, tmp_path / "c", "task=random", "task.n_targets=2", "controller=coarse", "seed=4")
    strip = lambda s: json.dumps({k: v for k, v in s.items() if k not in ("wall_time_s", "run_dir")})  # noqa: E731
    assert strip(a) == strip(b)
    assert strip(a) != strip(c)


def test_random_targets_are_far_enough_apart_and_reached(make_cfg, tmp_path):
    s = run(make_cfg, tmp_path, "task=random", "task.n_targets=3")
    assert s["success_rate"] == 1.0
    for r in s["reaches"]:
        assert 0.05 - 0.002 <= np.linalg.norm(np.subtract(r["target"], r["start"])) <= 0.2 + 0.002


def test_contour_is_followed_closed_and_within_a_millimetre(make_cfg, tmp_path):
    s = run(make_cfg, tmp_path, "task=contour", "controller=jacobian")
    assert s["skipped_points"] == 0 and len(s["contour_points"]) == 80
    assert s["max_error_mm"] < 1.0 and s["max_error_raw_mm"] >= s["max_error_mm"]
    assert 35.0 < s["completion_time_s"] < 60.0
    assert np.allclose(s["contour_points"][-1], contour_points([0.315, 0.175], 0.07, 80, include_start=True)[0])


def test_contour_points_are_skipped_after_the_timeout(make_cfg, tmp_path):
    s = run(make_cfg, tmp_path, "task=contour", "task.speed=0.002", "task.n_points=10")
    assert s["skipped_points"] > 0
    assert all(t <= 1.0 + 0.08 + 1e-9 for t in s["point_times_s"])  # abandoned at the first period >= 1 s


def test_radial_servo_return_is_not_measured(make_cfg, tmp_path):
    s = run(make_cfg, tmp_path, *SHORT_RADIAL, "task.n_targets=2", "task.return_mode=servo")
    assert len(s["reaches"]) == 2 and s["success_rate"] == 1.0


def test_segment_distance_and_filter():
    d = metrics.distance_to_segment(np.array([[0.5, 1.0], [2.0, 0.0], [-1.0, 0.0]]), np.zeros(2), np.array([1.0, 0]))
    assert np.allclose(d, [1.0, 1.0, 1.0])
    y = first_order_filter(np.r_[0.0, np.ones(100)], 0.4, dt=0.08)
    assert y[0] == 0 and y[-1] == pytest.approx(1.0) and np.all(np.diff(y) >= 0)
    assert y[5] == pytest.approx(1 - np.exp(-5 * 0.08 / 0.4))
    curve = np.stack([np.linspace(0, 1, 11), np.zeros(11)], axis=1)
    assert np.allclose(metrics.distance_to_polyline(np.array([[0.55, 0.2]]), curve), 0.2)
