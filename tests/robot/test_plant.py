import numpy as np

from cerebellum_lab.robot import VelocityJointPlant

LOWER = np.radians([-110.0, 60.0])
UPPER = np.radians([-30.0, 150.0])


def test_saturating_commands_never_leave_the_joint_range():
    plant = VelocityJointPlant(LOWER, UPPER, speed_limit=1.0, lag_time_constant=0.04, theta0=0.5 * (LOWER + UPPER))
    rng = np.random.default_rng(0)
    for k in range(2000):
        cmd = rng.choice([-1e3, 1e3], size=2) if k % 300 < 150 else np.array([1e6, -1e6])
        plant.step(cmd, 0.08)
        assert np.all(plant.theta >= LOWER) and np.all(plant.theta <= UPPER)
        assert np.all(np.abs(plant.theta_dot) <= 1.0 + 1e-12)


def test_speed_limit_keeps_the_command_direction():
    plant = VelocityJointPlant(LOWER, UPPER, speed_limit=0.5, lag_time_constant=0.0, theta0=0.5 * (LOWER + UPPER))
    u = plant.saturate(np.array([2.0, -1.0]))
    assert np.allclose(u, [0.5, -0.25])


def test_first_order_lag_is_exact():
    tau, dt, u = 0.04, 0.08, np.array([0.1, -0.2])
    plant = VelocityJointPlant(LOWER, UPPER, 1.0, tau, 0.5 * (LOWER + UPPER))
    th0 = plant.theta.copy()
    plant.step(u, dt)
    assert np.allclose(plant.theta_dot, u * (1 - np.exp(-dt / tau)))
    assert np.allclose(plant.theta - th0, u * dt - u * tau * (1 - np.exp(-dt / tau)))


def test_a_non_finite_command_fails_loudly_instead_of_standing_still():
    import pytest

    plant = VelocityJointPlant(LOWER, UPPER, speed_limit=1.0, lag_time_constant=0.04, theta0=0.5 * (LOWER + UPPER))
    for bad in ([np.nan, 0.0], [0.0, np.inf]):
        with pytest.raises(FloatingPointError, match="not finite"):
            plant.step(np.array(bad), 0.08)
