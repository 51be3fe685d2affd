"""A toy n-joint planar arm: closed-form kinematics checked by hand and by finite differences, and a
closed-loop reach with the Jacobian controller on a 3-joint arm declared in YAML (configs/robot/planar3.yaml)."""

from __future__ import annotations

import numpy as np
import pytest

from cerebellum_lab.robot.planar_arm import LinkChainArm

LOWER, UPPER = np.radians([10.0, -120.0, -90.0]), np.radians([80.0, -20.0, 0.0])


def arm() -> LinkChainArm:
    return LinkChainArm([0.2, 0.15, 0.1], ["j1", "j2", "j3"], LOWER, UPPER)


def test_forward_kinematics_by_hand():
    a = arm()
    assert np.allclose(a.fk(np.zeros(3)), [0.45, 0.0])
    assert np.allclose(a.fk(np.array([np.pi / 2, 0.0, 0.0])), [0.0, 0.45])
    assert np.allclose(a.fk(np.array([0.0, np.pi / 2, -np.pi / 2])), [0.3, 0.15])


def test_jacobian_equals_finite_differences():
    a, rng = arm(), np.random.default_rng(1)
    for _ in range(20):
        q = rng.uniform(LOWER, UPPER)
        J = a.jacobian(q)
        h = 1e-7
        numeric = np.column_stack([(a.fk(q + h * e) - a.fk(q - h * e)) / (2 * h) for e in np.eye(3)])
        assert J.shape == (2, 3) and np.allclose(J, numeric, atol=1e-7)


def test_redundant_inverse_kinematics_round_trip_inside_the_limits():
    a, rng = arm(), np.random.default_rng(2)
    found = 0
    for _ in range(50):
        target = a.fk(rng.uniform(LOWER + 0.3, UPPER - 0.3))
        q = a.ik(target)
        if q is not None:
            found += 1
            assert a.within_limits(q, -1e-9) and np.allclose(a.fk(q), target, atol=1e-9)
    assert found >= 45


def test_bad_arms_are_refused():
    with pytest.raises(ValueError, match="link lengths"):
        LinkChainArm([0.2, -0.1], ["a", "b"], LOWER[:2], UPPER[:2])
    with pytest.raises(ValueError, match="distinct joint names"):
        LinkChainArm([0.2, 0.1], ["a", "a"], LOWER[:2], UPPER[:2])


def test_a_three_joint_arm_from_yaml_reaches_every_radial_target_with_the_jacobian_controller(tmp_path):
    from hydra import compose, initialize_config_dir
    from omegaconf import OmegaConf

    import cerebellum_lab.apps.main  # noqa: F401 - registers the schemas
    from cerebellum_lab.jobs.runner import run_experiment
    from cerebellum_lab.paths import CONFIG_DIR

    overrides = ["robot=planar3", "controller=jacobian", "task.center=[0.27,0.0]", "task.radius=0.04",
                 "task.repetitions=1", "progress=false", "figures=false"]
    with initialize_config_dir(str(CONFIG_DIR), version_base="1.3"):
        plain = OmegaConf.to_container(compose("config", overrides), resolve=True)
    summary = run_experiment(plain, tmp_path / "run")
    assert summary["success_rate"] == 1.0
    assert summary["mean_max_deviation_mm"] < 1.0
    from cerebellum_lab.recording import read_run

    joints = read_run(tmp_path / "run" / "log.mcap")["/joint_states"]
    assert joints["position"].shape[1] == 3 and list(joints["name"][0]) == ["joint_1", "joint_2", "joint_3"]


def test_another_robots_runs_land_in_their_own_folder():
    """robot=planar3 runs used to land in runs/radial/jacobian/, where the UR3's do."""
    from hydra import compose, initialize_config_dir

    import cerebellum_lab.apps.main  # noqa: F401 - registers the schemas
    from cerebellum_lab.paths import CONFIG_DIR

    with initialize_config_dir(str(CONFIG_DIR), version_base="1.3"):
        folders = {robot: compose("config", [f"robot={robot}", "controller=jacobian"], return_hydra_config=True)
                   .hydra.run.dir for robot in ("ur3", "planar3")}
    assert folders["ur3"].startswith("runs/radial/jacobian/")
    assert folders["planar3"].startswith("runs/planar3/radial/jacobian/")
