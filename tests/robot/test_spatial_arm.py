"""The spatial UR3 (``robot=ur3_spatial``, issue 27) against the UR3's published DH table, its Jacobian against
finite differences, and the 3-D radial task through the command line."""

from __future__ import annotations

import json
import shutil
import subprocess

import numpy as np
import pytest

from cerebellum_lab.closed_loop.radial3d_task import radial3d_directions
from cerebellum_lab.robot.ur3 import SPATIAL_FREE_JOINTS, SpatialUR3
from tests.robot.test_ur3 import dh_fk

WRIST = {"wrist_1_joint": -np.pi / 2, "wrist_2_joint": 0.0, "wrist_3_joint": 0.0}
LOWER, UPPER = np.radians([-30.0, -110.0, 60.0]), np.radians([30.0, -30.0, 150.0])
BASE_LINK_FROM_BASE = np.diag([-1.0, -1.0, 1.0])  # the URDF's base_link is the DH base turned 180° about z


@pytest.fixture(scope="module")
def arm() -> SpatialUR3:
    return SpatialUR3(WRIST, LOWER, UPPER)


def test_the_free_joints_are_pan_lift_and_elbow_and_the_position_is_the_dh_tables(arm):
    assert arm.joint_names == SPATIAL_FREE_JOINTS and arm.task_dim == 3
    rng = np.random.default_rng(0)
    for _ in range(50):
        theta = rng.uniform(LOWER, UPPER)
        q = np.array([*theta, WRIST["wrist_1_joint"], WRIST["wrist_2_joint"], WRIST["wrist_3_joint"]])
        expected = BASE_LINK_FROM_BASE @ dh_fk(q)[:3, 3]
        np.testing.assert_allclose(arm.fk(theta), expected, rtol=0, atol=1e-9)


def test_the_jacobian_is_the_derivative_of_the_position(arm):
    theta = 0.5 * (LOWER + UPPER) + np.array([0.1, -0.05, 0.2])
    J = arm.jacobian(theta)
    h = 1e-7
    numeric = np.column_stack([(arm.fk(theta + h * e) - arm.fk(theta - h * e)) / (2 * h) for e in np.eye(3)])
    np.testing.assert_allclose(J, numeric, rtol=0, atol=1e-7)


def test_inverse_kinematics_finds_a_3d_point_and_refuses_one_out_of_reach(arm):
    goal = arm.fk(0.5 * (LOWER + UPPER)) + np.array([0.03, -0.04, 0.02])
    theta = arm.ik(goal)
    assert theta is not None and arm.within_limits(theta)
    np.testing.assert_allclose(arm.fk(theta), goal, atol=1e-9)
    with pytest.raises(ValueError, match=r"\(1\.000, 0\.000, 0\.000\) m has no joint angles"):
        arm.ik_or_raise(np.array([1.0, 0.0, 0.0]), "the goal")


def test_the_3d_star_has_the_six_axes_and_the_eight_diagonals_all_unit_length():
    directions = radial3d_directions(True)
    assert directions.shape == (14, 3)
    np.testing.assert_allclose(np.linalg.norm(directions, axis=1), 1.0)
    assert {tuple(d) for d in directions[:6]} == {tuple(s * e) for e in np.eye(3) for s in (1.0, -1.0)}
    assert len({tuple(np.sign(d)) for d in directions[6:]}) == 8


def test_the_jacobian_controller_reaches_every_3d_target_through_the_stereo_rig(tmp_path):
    folder = tmp_path / "spatial"
    done = subprocess.run([shutil.which("cerebellum-lab") or "cerebellum-lab", "robot=ur3_spatial", "task=radial3d",
                           "controller=jacobian", "progress=false", f"hydra.run.dir={folder}"],
                          cwd=tmp_path, capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr[-2000:]
    summary = json.loads((folder / "summary.json").read_text())
    assert summary["success_rate"] == 1.0 and len(summary["reaches"]) == 14
    assert all(len(r["target"]) == 3 for r in summary["reaches"])
    # within the rig's noise: its depth error at 1.0-1.46 m is 2-4 mm (benchmarks/stereo_depth.py)
    assert max(r["final_error_mm"] for r in summary["reaches"]) < 10.0
    assert (folder / "radial3d.png").stat().st_size > 10_000


def test_the_papers_map_babbles_and_reaches_in_3d(tmp_path):
    """controller=dm_paper3d: one ẋ assembly per world axis; the paper's 3000 babbling iterations (cached under
    the test's folder) and the 3-D star with 20-s timeouts: every reach gets at least 5 mm closer to its target
    (an untrained map moves nowhere). The pipeline in 3-D, not the map's quality (the README: 5 of 14 reached)."""
    folder = tmp_path / "dm3d"
    done = subprocess.run([shutil.which("cerebellum-lab") or "cerebellum-lab", "robot=ur3_spatial", "task=radial3d",
                           "controller=dm_paper3d", "task.timeout_s=20",
                           f"controller.cache_dir={tmp_path / 'cache'}", "progress=false", "figures=false",
                           f"hydra.run.dir={folder}"], cwd=tmp_path, capture_output=True, text=True, timeout=600)
    assert done.returncode == 0, done.stderr[-2000:]
    summary = json.loads((folder / "summary.json").read_text())
    assert len(summary["reaches"]) == 14
    assert max(r["final_error_mm"] for r in summary["reaches"]) < 45.0  # the targets are 50 mm away


def test_a_maps_fingerprint_holds_the_spatial_arms_pan_range_and_the_servo():
    """A map babbled for one pan range (or servo) is never reused for another: they enter the robot part of the
    DM's fingerprint (the planar UR3's part is pinned by PAPER_FINGERPRINT_SEED_0 elsewhere)."""
    from hydra import compose, initialize_config_dir
    from omegaconf import OmegaConf

    from cerebellum_lab.apps.main import CONFIG_DIR
    from cerebellum_lab.control.dm_controller import _robot_part

    def robot_config(*overrides: str) -> dict:
        with initialize_config_dir(config_dir=str(CONFIG_DIR), version_base="1.3"):
            cfg = compose(config_name="config", overrides=list(overrides))
        return OmegaConf.to_container(cfg.robot, resolve=True)

    wide = _robot_part(robot_config("robot=ur3_spatial"))
    narrow = _robot_part(robot_config("robot=ur3_spatial", "robot.pan_range_deg=[-10,10]"))
    assert wide != narrow and wide["pan_range_deg"] == [-30.0, 30.0]
    planar = _robot_part(robot_config())
    assert "servo" not in planar and "pan_range_deg" not in planar and "kind" not in planar["camera"]
    assert _robot_part(robot_config("robot/servo=speedj"))["servo"]["kind"] == "speedj"
