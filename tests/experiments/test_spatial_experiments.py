"""The system in 3-D (issue 27): the 3-D tasks' geometry, the direction sphere of the 3-D conjunctive map, the
cerebellum's 3-D draws, and the paper experiments on the spatial arm (experiment=paper3d/*), paired as the planar
ones are."""

from __future__ import annotations

import json

import numpy as np
import pytest

from cerebellum_lab.closed_loop.radial3d_task import radial3d_targets
from cerebellum_lab.control.cerebellum_babbling import draw_motor_commands
from cerebellum_lab.control.differential_map import ConjunctiveCode, ConjunctiveEncoder, preferred_directions
from cerebellum_lab.jobs.paper import run_paper_experiment
from cerebellum_lab.robot.ur3 import SpatialUR3
from cerebellum_lab.task_measures import contour_curve, contour_curve_3d, contour_error_3d, dense_curve_3d

WRIST = {"wrist_1_joint": -np.pi / 2, "wrist_2_joint": 0.0, "wrist_3_joint": 0.0}
LOWER, UPPER = np.radians([-30.0, -110.0, 60.0]), np.radians([30.0, -30.0, 150.0])
CENTRE = np.array([0.30, 0.19, 0.20])


@pytest.fixture(scope="module")
def arm() -> SpatialUR3:
    return SpatialUR3(WRIST, LOWER, UPPER)


# --- the tasks' geometry ------------------------------------------------------------------------------------


def test_the_held_out_3d_star_is_the_star_turned_about_the_vertical():
    star, turned = radial3d_targets(CENTRE, 0.05, True), radial3d_targets(CENTRE, 0.05, True, rotation_deg=90.0)
    np.testing.assert_allclose(turned[0], CENTRE + [0.0, 0.05, 0.0], atol=1e-12)  # +x turned 90° is +y
    np.testing.assert_allclose(turned[4:6], star[4:6], atol=1e-12)  # ±z lie on the axis of the turn
    np.testing.assert_allclose(np.linalg.norm(turned - CENTRE, axis=1), 0.05)
    np.testing.assert_allclose(turned[:, 2], star[:, 2])  # a turn about z keeps every height


def test_the_tilted_contour_is_the_papers_on_a_turned_plane():
    gamma = np.linspace(0.0, 2.0 * np.pi, 97)
    flat = contour_curve([0.0, 0.0], 0.05, gamma)
    upright = contour_curve_3d(CENTRE, 0.05, gamma, 0.0)
    np.testing.assert_allclose(upright[:, [0, 2]] - CENTRE[[0, 2]], flat, atol=1e-15)  # tilt 0: the x–z plane
    np.testing.assert_allclose(upright[:, 1], CENTRE[1])
    tilted = contour_curve_3d(CENTRE, 0.05, gamma, 30.0)
    normal = np.array([0.0, np.cos(np.radians(30.0)), -np.sin(np.radians(30.0))])  # x × (0, sin 30°, cos 30°)
    np.testing.assert_allclose((tilted - CENTRE) @ normal, 0.0, atol=1e-15)  # every point on the tilted plane
    assert np.ptp(tilted[:, 1]) == pytest.approx(2 * 0.05 * np.sin(np.radians(30.0)), rel=1e-3)  # leaves it in depth
    np.testing.assert_allclose(np.linalg.norm(tilted - CENTRE, axis=1), np.linalg.norm(flat, axis=1), atol=1e-15)
    assert contour_error_3d(tilted, CENTRE, 0.05, 30.0).max() < 1e-5  # on the curve: no error
    off = dense_curve_3d(CENTRE, 0.05, 30.0, 400)[:50] + 0.002 * normal
    np.testing.assert_allclose(contour_error_3d(off, CENTRE, 0.05, 30.0), 0.002, rtol=1e-3)


def test_random_3d_targets_are_reachable_world_points_at_the_asked_distances(make_cfg):
    from cerebellum_lab.jobs.preparation import prepared_run

    setup = prepared_run(make_cfg("robot=ur3_spatial", "task=random3d", "controller=jacobian", "task.n_targets=12"))
    goals = setup.plan.goals
    points = np.array([setup.plan.start, *(g.target for g in goals)])
    assert points.shape == (13, 3) and len({round(p[1], 4) for p in points}) > 6  # depth varies: not a plane
    steps = np.linalg.norm(np.diff(points, axis=0), axis=1)
    assert np.all((steps >= 0.03 - 1e-12) & (steps <= 0.10 + 1e-12))
    margin = setup.margin
    for p in points[1:]:
        assert setup.robot.in_workspace(p, margin)


# --- the DM's direction sphere and the cerebellum's draws -----------------------------------------------------


def test_the_sphere_of_directions_is_even_and_the_ring_is_the_planes():
    ring = preferred_directions(20, 2)
    np.testing.assert_allclose(ring[5], [np.cos(np.pi / 2), np.sin(np.pi / 2)])
    sphere = preferred_directions(32, 3)
    np.testing.assert_allclose(np.linalg.norm(sphere, axis=1), 1.0)
    np.testing.assert_allclose(sphere.mean(axis=0), 0.0, atol=0.05)  # no side favoured
    angles = np.arccos(np.clip(sphere @ sphere.T, -1, 1)) + 10 * np.eye(32)
    nearest = angles.min(axis=1)
    spacing = np.sqrt(4 * np.pi / 32)
    assert 0.6 * spacing < nearest.min() and nearest.max() < 1.2 * spacing  # every point has a neighbour ~36° away
    # every direction is within one spacing of a preferred one
    probe = np.random.default_rng(0).standard_normal((500, 3))
    probe /= np.linalg.norm(probe, axis=1, keepdims=True)
    assert np.arccos(np.clip(probe @ sphere.T, -1, 1)).min(axis=1).max() < spacing


def test_the_3d_conjunctive_code_fires_the_neuron_of_the_posture_and_the_direction():
    code = ConjunctiveCode(theta_grid=(3, 4, 3), directions=26, theta_width=0.6, direction_width=0.6,
                           normalise="max", min_speed=0.0)
    encoder = ConjunctiveEncoder(code, tuple(LOWER), tuple(UPPER), 40.0, task_dim=3)
    cell, d = (2, 1, 0), 17
    theta = np.array([axis[i] for axis, i in zip(encoder.axes, cell, strict=True)])
    direction = preferred_directions(26, 3)[d]
    alpha = encoder.activation(0.004 * direction, theta)
    index = (cell[0] * 4 * 3 + cell[1] * 3 + cell[2]) * 26 + d  # row-major over the grid, then the direction
    assert alpha.shape == (code.size,) and int(np.argmax(alpha)) == index and alpha[index] == 1.0
    opposite = encoder.activation(-0.004 * direction, theta)
    assert opposite[index] < 1e-3  # the opposite direction leaves it silent


def test_the_cerebellum_babbles_and_is_probed_in_a_ball_with_directions_on_the_sphere(arm):
    drawn = draw_motor_commands(arm, lambda x, theta: np.linalg.solve(arm.jacobian(theta), x), CENTRE, 0.05, 0.005,
                                40, 4, 0.0, np.random.default_rng(3))
    points = np.array([arm.fk(t) for t in drawn.theta])
    assert drawn.x_dot_ref.shape == (160, 3) and np.linalg.norm(points - CENTRE, axis=1).max() <= 0.05 + 1e-9
    assert np.ptp(points[:, 1]) > 0.04  # the ball's depth, not a disc
    np.testing.assert_allclose(np.linalg.norm(drawn.x_dot_ref, axis=1), 0.005)
    assert np.abs(drawn.x_dot_ref[:, 2]).max() > 0.004  # references point up and down too
    np.testing.assert_allclose(drawn.x_dot_true, drawn.x_dot_ref, atol=1e-12)  # unperturbed J⁻¹: the motion asked


# --- the paper experiments in 3-D ------------------------------------------------------------------------------

SMALL_3D = ("experiment=paper3d/radial", "task.diagonals=false", "paper.rounds=1", "paper.snapshots=[1]",
            "task.timeout_s=3", "paper.probe.n_states=4", "controller.dm.babbling.iterations=300",
            "robot.camera.delay_periods=2")


@pytest.fixture(scope="module")
def dm_cache(tmp_path_factory):
    return tmp_path_factory.mktemp("dm_cache_3d")


@pytest.fixture(scope="module")
def radial3d_run(tmp_path_factory, dm_cache):
    from tests.experiments.conftest import make

    folder = tmp_path_factory.mktemp("radial3d") / "run"
    run_paper_experiment(make(*SMALL_3D, f"controller.dm.cache_dir={dm_cache}"), folder)
    return folder


def test_the_3d_radial_experiment_writes_the_planar_keys_and_task_dim_3_with_its_figures(radial3d_run, tmp_path):
    from cerebellum_lab.analysis.paper_figures import draw_all
    from cerebellum_lab.jobs.paper import CONDITIONS

    summary = json.loads((radial3d_run / "summary.json").read_text())
    assert summary["task_dim"] == 3 and summary["task"] == "radial3d"
    keys = {"mean_max_deviation_mm", "mean_reach_time_s", "success_rate", "n_reaches"}
    for condition in CONDITIONS:
        assert keys <= set(summary[condition]), condition
    assert len(summary["forward_model"]["trained"]["r2"]) == 3  # the probe per world axis
    assert len(summary["e_pred_per_cycle"][0]["e_pred_mm_s"]) == 3
    trained = json.loads((radial3d_run / "trained_cb" / "summary.json").read_text())["reaches"]
    taught = json.loads((radial3d_run / "with_cb" / "summary.json").read_text())["reaches"]
    held_out = {tuple(np.round(r["target"], 6)) for r in trained}
    seen = {tuple(np.round(r["target"], 6)) for r in taught}
    assert len(held_out - seen) == 4 and len(held_out & seen) == 2  # the turned star: only ±z are the same
    figures = {p.name for p in draw_all(radial3d_run, tmp_path / "figures")}
    assert {"reach_comparison_3d.png", "e_pred_over_cycles.png", "dcn_rasters.png"} <= figures


def test_in_3d_a_lesioned_olive_makes_trained_and_untrained_one_run(make_cfg, tmp_path, dm_cache):
    summary = run_paper_experiment(make_cfg(*SMALL_3D, f"controller.dm.cache_dir={dm_cache}", "lesion=io",
                                            "log_mcap=false"), tmp_path / "io")
    assert summary["trained_cb"] == summary["untrained_cb"]


def test_the_3d_suite_composes_the_three_experiments_on_the_spatial_arm():
    from cerebellum_lab.jobs.paper_suite import compose_experiment

    tasks = {name: compose_experiment(name, [], "3d") for name in ("random_reach", "radial", "contour")}
    assert {n: c["task"]["name"] for n, c in tasks.items()} == {"random_reach": "random3d", "radial": "radial3d",
                                                                "contour": "contour3d"}
    for config in tasks.values():
        assert config["robot"]["name"] == "ur3_spatial" and config["robot"]["camera"]["kind"] == "stereo"
        assert config["controller"]["cb"]["network"]["name"] == "cerebellum3d"


@pytest.mark.parametrize(("experiment", "overrides", "figure"), [
    ("contour", ("task.n_points=16", "paper.training_laps=1", "task.timeout_s=0.5"), "contour_comparison_3d.png"),
    ("random_reach", ("task.n_targets=2", "paper.training_iterations=1", "task.timeout_s=3"),
     "reach_comparison_3d.png")])
def test_the_3d_contour_and_random_experiments_run_and_draw_in_3d(make_cfg, tmp_path, dm_cache, experiment,
                                                                 overrides, figure):
    from cerebellum_lab.analysis.paper_figures import draw_all

    config = make_cfg(f"experiment=paper3d/{experiment}", *overrides, "paper.probe.n_states=4",
                      "controller.dm.babbling.iterations=300", f"controller.dm.cache_dir={dm_cache}")
    summary = run_paper_experiment(config, tmp_path / experiment)
    assert summary["task_dim"] == 3 and summary["task"] == f"{'contour' if experiment == 'contour' else 'random'}3d"
    key = "max_error_mm" if experiment == "contour" else "mean_max_deviation_mm"
    assert all(summary[c][key] is not None for c in ("without_cb", "with_cb", "untrained_cb", "trained_cb"))
    assert figure in {p.name for p in draw_all(tmp_path / experiment, tmp_path / "figures")}


def test_the_notebook_draws_a_3d_run(radial3d_run, tmp_path, monkeypatch):
    """notebooks/paper_figures.ipynb on a run of the spatial arm: every cell runs and the 3-D figures are drawn."""
    import nbformat
    from nbclient import NotebookClient

    from tests.analysis.test_notebook import NOTEBOOK, use_this_python_as_the_kernel

    use_this_python_as_the_kernel(radial3d_run, tmp_path, monkeypatch)
    nb = nbformat.read(NOTEBOOK, as_version=4)
    NotebookClient(nb, kernel_name="python3", timeout=180,
                   resources={"metadata": {"path": str(NOTEBOOK.parent)}}).execute()
    outputs = [o for c in nb.cells if c.cell_type == "code" for o in c.outputs]
    assert not [o for o in outputs if o.output_type == "error"]
    pngs = [o for o in outputs if o.output_type == "display_data" and "image/png" in o.get("data", {})]
    assert len(pngs) >= 4  # the 3-D reach comparison, e_pred per cycle, the DCN rasters, the raw e_pred
    text = "".join(o.get("text", "") for o in outputs if o.output_type == "stream")
    assert "'z+'" in text  # the DCN's six assemblies


# --- the plane, as it was ----------------------------------------------------------------------------------------


def _old_planar_draws(robot, command, centre, radius, speed, n_states, n_directions, perturbation, rng):
    """``draw_motor_commands`` for a planar arm as it was written before the 3-D draws (commit 20291af)."""
    thetas, commands, references, truths = [], [], [], []
    while len(thetas) < n_states * n_directions:
        r, phi = radius * np.sqrt(rng.random()), 2.0 * np.pi * rng.random()
        point = np.asarray(centre, float) + r * np.array([np.cos(phi), np.sin(phi)])
        if not robot.in_workspace(point, 0.0):
            continue
        theta = robot.ik(point)
        J = robot.jacobian(theta)
        for angle in 2.0 * np.pi * rng.random(n_directions):
            x_dot_ref = speed * np.array([np.cos(angle), np.sin(angle)])
            theta_dot = np.asarray(command(x_dot_ref, theta), float)
            size = float(np.linalg.norm(theta_dot))
            theta_dot = theta_dot + perturbation * size * rng.normal(size=theta_dot.shape)
            thetas.append(theta)
            commands.append(theta_dot)
            references.append(x_dot_ref)
            truths.append(J @ theta_dot)
    return np.array(thetas), np.array(commands), np.array(references), np.array(truths)


def test_the_planar_draws_and_the_planar_gain_field_are_the_old_ones_bit_for_bit():
    """The 3-D generalisations leave the plane's numbers as they were: the cerebellum's babbling and probe draws, and
    the gain field's activations for ring sizes whose σ = w·2π/n rounds differently from w·(2π/n) (n = 6, 12)."""
    from cerebellum_lab.robot import PlanarUR3
    from tests.control.test_dm import LOWER as PLANAR_LOWER
    from tests.control.test_dm import POSTURE
    from tests.control.test_dm import UPPER as PLANAR_UPPER

    arm = PlanarUR3(POSTURE, PLANAR_LOWER, PLANAR_UPPER)
    command = lambda x, theta: np.linalg.solve(arm.jacobian(theta), x)  # noqa: E731
    new = draw_motor_commands(arm, command, np.array([0.315, 0.2]), 0.1, 0.005, 30, 8, 0.3, np.random.default_rng(5))
    old = _old_planar_draws(arm, command, np.array([0.315, 0.2]), 0.1, 0.005, 30, 8, 0.3, np.random.default_rng(5))
    for a, b in zip((new.theta, new.theta_dot, new.x_dot_ref, new.x_dot_true), old, strict=True):
        np.testing.assert_array_equal(a, b)
    rng = np.random.default_rng(0)
    for n in (6, 12, 20):
        code = ConjunctiveCode(theta_grid=(4, 3), directions=n, theta_width=0.6, direction_width=0.6,
                               normalise="max", min_speed=0.0)
        encoder = ConjunctiveEncoder(code, tuple(PLANAR_LOWER), tuple(PLANAR_UPPER), 40.0)
        sigma = 0.6 * 2.0 * np.pi / n
        preferred = 2.0 * np.pi * np.arange(n) / n
        for _ in range(50):
            x_dot, theta = rng.normal(size=2), rng.uniform(PLANAR_LOWER, PLANAR_UPPER)
            posture = np.ones(1)
            for value, axis, s in zip(theta, encoder.axes, encoder.sigmas, strict=True):
                posture = np.outer(posture, np.exp(-((value - axis) ** 2) / (2.0 * s**2))).ravel()
            offset = np.angle(np.exp(1j * (np.arctan2(x_dot[1], x_dot[0]) - preferred)))
            alpha = np.outer(posture, np.exp(-(offset**2) / (2.0 * sigma**2))).ravel()
            np.testing.assert_array_equal(encoder.activation(x_dot, theta), alpha / alpha.max())
