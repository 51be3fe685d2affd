"""The controller interface, registry, target generator and classical baselines (open loop)."""

import numpy as np
import pytest

from cerebellum_lab.control import (
    Command,
    Controller,
    ControllerContext,
    Observation,
    TargetGenerator,
    available_controllers,
    build_controller,
    named_rng,
    register_controller,
)
from cerebellum_lab.control.classical import CoarseInverse
from cerebellum_lab.robot import PlanarUR3
from tests.registries import isolate

POSTURE = {"shoulder_pan_joint": 0.0, "wrist_1_joint": -np.pi / 2, "wrist_2_joint": 0.0, "wrist_3_joint": 0.0}


@pytest.fixture(scope="module")
def robot():
    return PlanarUR3(POSTURE, np.radians([-110.0, 60.0]), np.radians([-30.0, 150.0]))


def ctx(robot, delay=0, seed=0):
    return ControllerContext(dt=0.08, camera_delay=delay, encoder_delay=0, target_generator=TargetGenerator(0.005),
                             seed=seed, robot=robot, speed_limit=1.0, lag_time_constant=0.04)


def obs_at(robot, theta, k=0, target=(0.35, 0.2)):
    x = robot.fk(theta)
    xd = np.array(target)
    return Observation(k * 0.08, k, x, np.zeros(2), theta, np.zeros(2), xd, TargetGenerator(0.005).reference(xd, x))


def test_target_generator_is_unit_direction_times_speed():
    tg = TargetGenerator(0.01)
    v = tg.reference(np.array([1.0, 1.0]), np.array([0.0, 0.0]))
    assert np.allclose(v, 0.01 * np.array([1, 1]) / np.sqrt(2))
    assert np.all(tg.reference(np.ones(2), np.ones(2)) == 0)


def test_named_rng_depends_on_seed_and_name_only():
    assert named_rng(1, "a").random() == named_rng(1, "a").random()
    assert named_rng(1, "a").random() != named_rng(1, "b").random()
    assert named_rng(1, "a").random() != named_rng(2, "a").random()


def test_registry_builds_and_extends(robot):
    assert {"jacobian", "smith", "coarse", "coarse_smith"} <= set(available_controllers())

    class Still(Controller):
        name = "still"

        def step(self, obs):
            return Command(np.zeros(2), {"n": 1.0})

    register_controller("test_still", lambda cfg, c: Still())
    assert isinstance(build_controller({"name": "test_still"}, ctx(robot)), Still)
    with pytest.raises(ValueError):
        register_controller("test_still", lambda cfg, c: Still())
    with pytest.raises(KeyError, match="unknown controller"):
        build_controller({"name": "nope"}, ctx(robot))


def test_an_installed_package_adds_its_controller_through_the_entry_point_group(robot, monkeypatch):
    """A package declares ``[project.entry-points."cerebellum_lab.controllers"] hold = "pkg.mod:factory"``:
    looking a controller up finds it, with nothing in this package naming it."""
    import importlib.metadata

    from cerebellum_lab.control import base

    class Hold(Controller):
        name = "hold"

        def step(self, obs):
            return Command(np.zeros(2), {})

    class FakeEntryPoint:
        name = "hold_from_a_package"

        def load(self):
            return lambda cfg, c: Hold()

    groups: list[str] = []

    def entry_points(group: str):
        groups.append(group)
        return [FakeEntryPoint()] if group == base.ENTRY_POINT_GROUP else []

    isolate(monkeypatch, base.CONTROLLERS, reload=True)
    monkeypatch.setattr(importlib.metadata, "entry_points", entry_points)
    assert "hold_from_a_package" in available_controllers()
    assert groups == ["cerebellum_lab.controllers"]
    assert isinstance(build_controller({"name": "hold_from_a_package"}, ctx(robot)), Hold)


def test_jacobian_command_produces_the_reference_velocity(robot):
    c = build_controller({"name": "jacobian"}, ctx(robot))
    th = np.radians([-70.0, 105.0])
    o = obs_at(robot, th)
    c.reset(o)
    cmd = c.step(o)
    assert np.allclose(robot.jacobian(th) @ cmd.theta_dot, o.xdot_ref, atol=1e-12)
    assert isinstance(cmd.internals, dict)


def test_smith_with_zero_delay_equals_jacobian(robot):
    th = np.radians([-70.0, 105.0])
    j = build_controller({"name": "jacobian"}, ctx(robot))
    s = build_controller({"name": "smith", "delay": 0}, ctx(robot))
    o = obs_at(robot, th)
    j.reset(o)
    s.reset(o)
    for k in range(5):
        o = obs_at(robot, th + 0.01 * k, k)
        assert np.array_equal(j.step(o).theta_dot, s.step(o).theta_dot)


def test_smith_prediction_is_the_model_displacement_over_the_last_d_commands(robot):
    th = np.radians([-70.0, 105.0])
    s = build_controller({"name": "smith", "delay": 3}, ctx(robot, delay=3))
    o = obs_at(robot, th)
    s.reset(o)
    cmds = []
    for k in range(3):  # the camera is frozen (delayed); the prediction must accumulate the commands
        cmd = s.step(Observation(k * 0.08, k, o.x_s, np.zeros(2), th, np.zeros(2), o.x_d, o.xdot_ref))
        cmds.append(cmd)
    corr = np.array(cmds[-1].internals["smith_correction"])
    assert np.linalg.norm(corr) > 0
    # small-lag reading: the sum of J(θ) θ̇ Δt over the issued commands (here 2 of them before the 3rd step)
    approx = sum(robot.jacobian(th) @ c.theta_dot * 0.08 for c in cmds[:2])
    assert np.linalg.norm(corr - approx) < 0.5 * np.linalg.norm(approx)


def test_coarse_map_is_bounded_smooth_and_seeded(robot):
    a = CoarseInverse(robot, named_rng(0, "m"), np.radians(25), 0.3, 4, 2)
    b = CoarseInverse(robot, named_rng(0, "m"), np.radians(25), 0.3, 4, 2)
    c = CoarseInverse(robot, named_rng(1, "m"), np.radians(25), 0.3, 4, 2)
    rng = np.random.default_rng(0)
    qs = rng.uniform(robot.lower, robot.upper, size=(200, 2))
    da = np.array([a.distortion(q) for q in qs])
    assert np.array_equal(da, np.array([b.distortion(q) for q in qs]))
    assert not np.array_equal(da, np.array([c.distortion(q) for q in qs]))
    assert np.all(np.abs(da[:, 0]) <= np.radians(25) + 1e-12) and np.all(np.abs(da[:, 1] - 1) <= 0.3 + 1e-12)
    assert np.max(np.abs(da[:, 0])) > np.radians(5)  # it does perturb
    q = qs[0]
    step = np.array([1e-4, 0.0])
    assert abs(a.distortion(q + step)[0] - a.distortion(q)[0]) < 1e-2  # smooth
