"""The joint servos of ``robot.servo`` (issue 27): the ideal lag, and the UR controller's ``speedj``.

The outside references: ur_rtde's ``speedJ`` ("accelerate linearly in joint space", acceleration "of leading
axis", default 0.5 rad/s²), the kinematics of constant acceleration (θ = θ₀ + v₀t + ½at²), and, for the
closed loop, the joint velocities the run's MCAP log holds.
"""

from __future__ import annotations

import json
import shutil
import subprocess

import numpy as np
import pytest

from cerebellum_lab.recording.mcap_reader import read_run
from cerebellum_lab.robot import VelocityJointPlant
from cerebellum_lab.robot.servo import (
    UR_SPEEDJ_ACCELERATION,
    ServoSettings,
    SpeedjJointPlant,
    make_plant,
    servo_settings,
)

LOWER = np.radians([-110.0, 60.0])
UPPER = np.radians([-30.0, 150.0])
MID = 0.5 * (LOWER + UPPER)
DT = 0.08


def test_speedj_ramps_the_leading_axis_at_its_acceleration_the_others_in_proportion():
    plant = SpeedjJointPlant(LOWER, UPPER, 1.0, acceleration=0.5, latency_periods=0, theta0=MID)
    u = np.array([0.2, -0.1])  # the leading axis needs 0.2 / 0.5 = 0.4 s = 5 periods
    velocities = []
    for _ in range(7):
        plant.step(u, DT)
        velocities.append(plant.theta_dot.copy())
    v = np.array(velocities)
    np.testing.assert_allclose(v[:5, 0], 0.5 * DT * np.arange(1, 6), rtol=1e-12)  # a·t on the leading axis
    np.testing.assert_allclose(v[:, 1] / v[:, 0], -0.5, rtol=1e-12)  # a straight line in joint space
    np.testing.assert_allclose(v[4:], np.tile(u, (3, 1)), rtol=1e-12)  # reached, then held


def test_speedj_positions_are_those_of_constant_acceleration_then_constant_speed():
    a, u = 0.5, np.array([0.03, 0.01])  # reached after 0.06 s, within the first period
    plant = SpeedjJointPlant(LOWER, UPPER, 1.0, a, 0, MID)
    plant.step(u, DT)
    ramp = 0.03 / a
    expected = MID + 0.5 * (u / ramp) * ramp**2 + u * (DT - ramp)
    np.testing.assert_allclose(plant.theta, expected, rtol=0, atol=1e-15)
    plant = SpeedjJointPlant(LOWER, UPPER, 1.0, a, 0, MID)
    plant.step(np.array([0.3, 0.0]), DT)  # still ramping at the period's end
    np.testing.assert_allclose(plant.theta, MID + [0.5 * a * DT**2, 0.0], rtol=0, atol=1e-15)


def test_speedj_latency_holds_each_command_back_that_many_periods():
    plant = SpeedjJointPlant(LOWER, UPPER, 1.0, 100.0, latency_periods=2, theta0=MID)  # a fast ramp
    commands = [np.array([0.01 * k, 0.0]) for k in range(1, 6)]
    seen = []
    for c in commands:
        plant.step(c, DT)
        seen.append(plant.theta_dot[0])
    np.testing.assert_allclose(seen, [0.0, 0.0, 0.01, 0.02, 0.03], atol=1e-15)
    plant.reset(MID)  # a reset forgets the commands not yet acted on
    plant.step(np.array([0.05, 0.0]), DT)
    assert plant.theta_dot[0] == 0.0


def test_the_ideal_servo_is_the_first_order_lag_bit_for_bit():
    rng = np.random.default_rng(3)
    ideal = make_plant(ServoSettings(), LOWER, UPPER, 1.0, 0.04, MID)
    reference = VelocityJointPlant(LOWER, UPPER, 1.0, 0.04, MID)
    assert type(ideal) is VelocityJointPlant
    for _ in range(200):
        u = rng.normal(scale=0.05, size=2)
        ideal.step(u, DT)
        reference.step(u, DT)
        assert np.array_equal(ideal.theta, reference.theta) and np.array_equal(ideal.theta_dot, reference.theta_dot)


def test_no_joint_acceleration_of_a_speedj_servo_exceeds_its_limit_under_any_command():
    plant = SpeedjJointPlant(LOWER, UPPER, 1.0, 0.5, 0, MID)
    rng = np.random.default_rng(0)
    peak = 0.0
    for _ in range(500):
        before = plant.theta_dot.copy()
        plant.step(rng.normal(scale=0.3, size=2), DT)
        hit = (plant.theta <= LOWER) | (plant.theta >= UPPER)
        change = np.abs(plant.theta_dot - before)[~hit] / DT  # a joint stop halts the joint at once
        peak = max(peak, float(change.max(initial=0.0)))
        assert np.all(plant.theta >= LOWER) and np.all(plant.theta <= UPPER)
    assert 0.5 - 1e-9 < peak <= 0.5 + 1e-12  # the limit is reached, never exceeded


def test_the_settings_come_from_the_config_and_refuse_a_servo_without_an_acceleration():
    assert servo_settings(None) == ServoSettings() == servo_settings({"camera": {}})
    speedj = servo_settings({"servo": {"kind": "speedj", "acceleration": 0.5, "latency_periods": 1}})
    assert (speedj.kind, speedj.acceleration, speedj.latency_periods) == ("speedj", 0.5, 1)
    assert UR_SPEEDJ_ACCELERATION == 0.5
    for bad in ({"kind": "speedj", "acceleration": 0.0}, {"kind": "speedj", "acceleration": None},
                {"kind": "trapezoid"}):
        with pytest.raises(ValueError):
            ServoSettings(**bad)


def _radial(tmp_path, name, *overrides):
    """The command line's run of the Jacobian controller on 4 radial reaches (its run folder)."""
    folder = tmp_path / name
    done = subprocess.run([shutil.which("cerebellum-lab") or "cerebellum-lab", "controller=jacobian", "task=radial",
                           "task.n_targets=4", "task.repetitions=1", f"hydra.run.dir={folder}", *overrides],
                          cwd=tmp_path, capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr[-2000:]
    return folder


def test_in_the_loop_no_logged_joint_acceleration_exceeds_the_speedj_limit(tmp_path):
    # the controller drives the arm back between reaches (reposition would place it, at rest: no servo motion)
    folder = _radial(tmp_path, "speedj", "robot/servo=speedj", "robot.servo.acceleration=0.05",
                     "task.return_mode=servo")
    states = read_run(folder / "log.mcap", ["/joint_states"])["/joint_states"]
    acceleration = np.abs(np.diff(states["velocity"], axis=0)) / np.diff(states["t"])[:, None]
    assert acceleration.max() <= 0.05 * (1 + 1e-9)
    assert acceleration.max() > 0.049  # the limit binds in this run: the test would see a servo that ignores it
    config = (folder / "config.yaml").read_text()
    assert "kind: speedj" in config and "acceleration: 0.05" in config
    summary = json.loads((folder / "summary.json").read_text())
    assert summary["success_rate"] == 1.0


def test_a_smith_predictor_told_the_runs_servo_predicts_the_arm_and_one_told_another_does_not():
    """x_fb(k) = x_s(k) + x_model(k) − x_model(k − D) is the arm's position now when the model is the arm's servo
    (the module docstring of control/classical.py); a model of the ideal lag misses speedj's slower ramp."""
    from cerebellum_lab.control import Observation
    from cerebellum_lab.control.classical import SmithPredictor
    from cerebellum_lab.robot import PlanarUR3

    robot = PlanarUR3({"shoulder_pan_joint": 0.0, "wrist_1_joint": -np.pi / 2, "wrist_2_joint": 0.0,
                       "wrist_3_joint": 0.0}, LOWER, UPPER)
    servo, delay = ServoSettings("speedj", 0.05, 1), 3
    commands = [0.03 * np.array([np.cos(0.3 * k), np.sin(0.2 * k)]) for k in range(40)]
    worst = {}
    for name, assumed in (("told", servo), ("ideal", ServoSettings())):
        plant = make_plant(servo, LOWER, UPPER, 1.0, 0.04, MID)
        predictor = SmithPredictor(robot, delay, DT, 1.0, 0.04, 0, assumed)
        zero = np.zeros(2)
        predictor.reset(Observation(0.0, 0, robot.fk(MID), zero, MID.copy(), zero, zero, zero))
        seen = [robot.fk(plant.theta)] * (delay + 1)
        errors = []
        for k, u in enumerate(commands):
            x_s = seen[-delay - 1]  # the camera shows where the marker was D periods ago
            x_fb, _ = predictor.feedback(Observation(k * DT, k, x_s, zero, plant.theta, plant.theta_dot, zero, zero))
            errors.append(float(np.linalg.norm(x_fb - robot.fk(plant.theta))))
            plant.step(u, DT)
            predictor.advance(u)
            seen.append(robot.fk(plant.theta))
        worst[name] = max(errors)
    assert worst["told"] < 1e-12
    assert worst["ideal"] > 1e-4  # 0.1 mm: the wrong servo model is seen


def _composed(*overrides: str) -> dict:
    from hydra import compose, initialize_config_dir
    from omegaconf import OmegaConf

    from cerebellum_lab.apps.main import CONFIG_DIR

    with initialize_config_dir(config_dir=str(CONFIG_DIR), version_base="1.3"):
        return OmegaConf.to_container(compose(config_name="config", overrides=list(overrides)), resolve=True)


def test_babbling_under_speedj_sends_its_commands_with_its_own_acceleration_and_says_so_in_the_fingerprint():
    from cerebellum_lab.control.dm_controller import _fingerprinted, babbling_settings, build_babbling_arm
    from cerebellum_lab.jobs.dm_babbling import babbling_context

    speedj = _composed("controller=dm_paper", "robot/servo=speedj")
    settings = babbling_settings(speedj["controller"])
    assert settings.servo_acceleration == 6.0
    plant = build_babbling_arm(babbling_context(speedj), settings).plant
    assert isinstance(plant, SpeedjJointPlant) and plant.acceleration == 6.0  # the run's loop keeps 0.5
    assert _fingerprinted(speedj["controller"], "babbling", speedj["robot"])["servo_acceleration"] == 6.0
    ideal = _composed("controller=dm_paper")
    assert "servo_acceleration" not in _fingerprinted(ideal["controller"], "babbling", ideal["robot"])
    assert type(build_babbling_arm(babbling_context(ideal), settings).plant) is VelocityJointPlant
