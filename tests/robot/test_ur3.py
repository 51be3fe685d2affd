"""The Pinocchio UR3 against the UR3's published DH parameters; the reduced planar model's Jacobian and IK."""

import numpy as np
import pinocchio as pin
import pytest

from cerebellum_lab.robot import FREE_JOINTS, PlanarUR3, load_full_model, ur3_urdf_path

DH_D = [0.1519, 0.0, 0.0, 0.11235, 0.08535, 0.0819]
DH_A = [0.0, -0.24365, -0.21325, 0.0, 0.0, 0.0]
DH_ALPHA = [np.pi / 2, 0.0, 0.0, np.pi / 2, -np.pi / 2, 0.0]


def dh_fk(q: np.ndarray) -> np.ndarray:
    T = np.eye(4)
    for th, d, a, al in zip(q, DH_D, DH_A, DH_ALPHA, strict=True):
        ct, st, ca, sa = np.cos(th), np.sin(th), np.cos(al), np.sin(al)
        T = T @ np.array([[ct, -st * ca, st * sa, a * ct], [st, ct * ca, -ct * sa, a * st], [0, sa, ca, d],
                          [0, 0, 0, 1]])
    return T


POSTURE = {"shoulder_pan_joint": 0.0, "wrist_1_joint": -np.pi / 2, "wrist_2_joint": 0.0, "wrist_3_joint": 0.0}
LOWER = np.radians([-110.0, 60.0])
UPPER = np.radians([-30.0, 150.0])


@pytest.fixture(scope="module")
def robot() -> PlanarUR3:
    return PlanarUR3(POSTURE, LOWER, UPPER)


def test_urdf_is_the_ur3_from_the_wheel():
    path = ur3_urdf_path()
    assert path.name == "ur3_robot.urdf" and "ur_description" in str(path)


def test_full_model_matches_published_dh_parameters():
    model = load_full_model()
    data = model.createData()
    base, tool = model.getFrameId("base"), model.getFrameId("tool0")
    rng = np.random.default_rng(0)
    for _ in range(50):
        q = rng.uniform(-np.pi, np.pi, size=6)
        pin.framesForwardKinematics(model, data, q)
        T_pin = (data.oMf[base].inverse() * data.oMf[tool]).homogeneous
        T_dh = dh_fk(q)
        assert np.max(np.abs(T_pin[:3, 3] - T_dh[:3, 3])) < 1e-9
        assert np.max(np.abs(T_pin[:3, :3] - T_dh[:3, :3])) < 1e-9


def test_base_link_is_base_turned_about_z():
    model = load_full_model()
    data = model.createData()
    pin.framesForwardKinematics(model, data, pin.neutral(model))
    R = data.oMf[model.getFrameId("base")].rotation
    assert np.allclose(R, np.diag([-1.0, -1.0, 1.0]), atol=1e-9)


def test_reduced_model_has_the_two_free_joints_and_a_fixed_plane(robot):
    assert robot.joint_names == FREE_JOINTS
    rng = np.random.default_rng(1)
    ys = [robot.position_3d(rng.uniform(LOWER, UPPER))[1] for _ in range(20)]
    assert np.ptp(ys) < 1e-12
    assert robot.plane_y == pytest.approx(0.11235 + 0.0819, abs=1e-9)


def test_reduced_jacobian_matches_finite_differences(robot):
    rng = np.random.default_rng(2)
    h = 1e-6
    for _ in range(20):
        q = rng.uniform(LOWER, UPPER)
        J = robot.jacobian(q)
        Jfd = np.stack([(robot.fk(q + h * e) - robot.fk(q - h * e)) / (2 * h) for e in np.eye(2)], axis=1)
        assert np.max(np.abs(J - Jfd)) < 1e-8


def test_ik_round_trip_and_workspace(robot):
    rng = np.random.default_rng(3)
    for _ in range(20):
        q = rng.uniform(LOWER, UPPER)
        q_ik = robot.ik(robot.fk(q))
        assert q_ik is not None and np.allclose(q_ik, q, atol=1e-8)
    assert robot.in_workspace(np.array([0.315, 0.175]), np.radians(5))
    assert not robot.in_workspace(np.array([0.9, 0.9]))


def test_ik_or_raise_names_a_point_without_joint_angles(robot):
    inside = robot.fk(0.5 * (robot.lower + robot.upper))
    assert np.allclose(robot.fk(robot.ik_or_raise(inside, "target")), inside, atol=1e-8)
    with pytest.raises(ValueError, match="the target .* has no joint angles"):
        robot.ik_or_raise(np.array([5.0, 5.0]), "the target")
