"""The Smith loop compares each camera velocity with the prediction made for the motion it measures.

With a perfect forward model and an exact inverse in place of the networks, no camera noise and no
joint lag, e_pred must vanish for every camera delay; pairing the reading with the prediction of a
neighbouring period must not.
"""

from __future__ import annotations

import numpy as np
import pytest

from cerebellum_lab.closed_loop.loop import run_loop
from cerebellum_lab.control.base import ControllerContext
from cerebellum_lab.control.cb_controller import CerebellarSmithController, smith_settings
from cerebellum_lab.jobs.preparation import prepared_run


class ExactInverse:
    """Stands in for the DM: θ̇ = J⁻¹(θ)·ẋ."""

    def __init__(self, robot):
        self.robot = robot

    def infer(self, x_dot, theta):
        return np.linalg.solve(self.robot.jacobian(theta), x_dot), None


class PerfectForwardModel:
    """Stands in for the cerebellum: ẋ = J(θ)·θ̇ (in units of the speed, as the CB works)."""

    def __init__(self, robot):
        self.robot = robot
        self.last_dcn_spikes = (np.zeros(0, np.int32), np.zeros(0, np.int32))

    def predict(self, theta, theta_dot, x_dot_ref):
        return self.robot.jacobian(theta) @ theta_dot, None

    def teach(self, *args):
        pass


def e_pred_max(make_cfg, delay: int, shift: int = 0, predict: str = "issued") -> float:
    # the contour: its direction turns all the time, so a reading paired with a neighbouring period's
    # prediction differs from it (on a straight reach at constant speed consecutive periods are alike)
    cfg = make_cfg("task=contour", "controller=jacobian", f"robot.camera.delay_periods={delay}",
                   "robot.camera.noise_px=0", "robot.camera.quantization_px=0", "robot.lag_time_constant=0",
                   "task.n_points=20")
    setup = prepared_run(cfg)
    ctx = ControllerContext(dt=setup.dt, camera_delay=delay + shift, encoder_delay=0,
                            target_generator=setup.target_generator, seed=0, robot=setup.robot)
    smith = {**make_cfg("controller=dm_cb")["controller"]["smith"], "position_prediction": False, "predict": predict}
    controller = CerebellarSmithController(ExactInverse(setup.robot), PerfectForwardModel(setup.robot),
                                           smith_settings(smith), ctx)
    controller.spike_rasters = lambda *_: {}
    setup.controller = controller
    e = run_loop(setup).signals["e_pred"]  # the controller's declared signal, over this run
    assert len(e) > 100
    return float(np.abs(e[:, 1:]).max())


@pytest.mark.parametrize("predict", ["issued", "previous"])
@pytest.mark.parametrize("delay", [0, 2])
def test_e_pred_vanishes_with_a_perfect_model(make_cfg, delay: int, predict: str) -> None:
    assert e_pred_max(make_cfg, delay, predict=predict) < 1e-4  # m/s, 1 % of the contour speed (J·θ̇ vs the chord)


def test_a_pairing_off_by_one_period_is_caught(make_cfg) -> None:
    # the controller believes the delay is one period longer than it is: the pairing is shifted
    assert e_pred_max(make_cfg, 1, shift=1) > 1e-3
    assert e_pred_max(make_cfg, 2, shift=-1) > 1e-3


class RecordingBiasedModel(PerfectForwardModel):
    """A forward model that is off by a constant and records the error each teaching window is given."""

    def __init__(self, robot, online_rate: float):
        super().__init__(robot)
        self.coding = type("Coding", (), {"online_rate": online_rate})()
        self.taught: list[np.ndarray] = []

    def predict(self, theta, theta_dot, x_dot_ref):
        return self.robot.jacobian(theta) @ theta_dot + 0.3, None

    def teach(self, theta, theta_dot, x_dot_ref, e_pred, trace=None):
        self.taught.append(np.array(e_pred, float))


def _taught(make_cfg, online_rate: float) -> np.ndarray:
    cfg = make_cfg("task=contour", "controller=jacobian", "robot.camera.delay_periods=2", "task.n_points=10")
    setup = prepared_run(cfg)
    ctx = ControllerContext(dt=setup.dt, camera_delay=2, encoder_delay=0, target_generator=setup.target_generator,
                            seed=0, robot=setup.robot)
    smith = make_cfg("controller=dm_cb")["controller"]["smith"]
    model = RecordingBiasedModel(setup.robot, online_rate)
    controller = CerebellarSmithController(ExactInverse(setup.robot), model, smith_settings(smith), ctx)
    controller.spike_rasters = lambda *_: {}
    setup.controller = controller
    run_loop(setup)
    return np.array(model.taught)


def test_the_tasks_teaching_error_is_scaled_by_the_online_rate(make_cfg) -> None:
    """coding.online_rate scales the error the loop teaches with (the tonic olive's change is ∝ it), and
    nothing else: the model here does not learn, so both loops run the same periods."""
    full, quarter = _taught(make_cfg, 1.0), _taught(make_cfg, 0.25)
    assert full.shape == quarter.shape and len(full) > 10 and np.abs(full).max() > 0.1
    assert np.allclose(quarter, 0.25 * full, rtol=0, atol=1e-12)
