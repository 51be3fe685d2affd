"""The cerebellar forward model learns ẋ = J(θ)·θ̇ from the IO's sign rule, with the sign wired right."""

from __future__ import annotations

import numpy as np
import pytest
from cerebellum_factory import LOWER, POSTURE, UPPER
from cerebellum_factory import forward_model as yaml_forward_model

from cerebellum_lab.control.cerebellum import CerebellarForwardModel
from cerebellum_lab.robot import PlanarUR3


def forward_model(overrides: list[str], teaching: str = "push_pull", seed: int = 0) -> CerebellarForwardModel:
    """The controller's cerebellum from configs/controller/dm_cb.yaml, network overrides below cb.network."""
    return yaml_forward_model(*(f"cb.network.{o}" for o in overrides), f"cb.coding.teaching={teaching}", seed=seed)


#: The claims below are statistical (a learning rule on a random network and random trajectories): each
#: holds on every one of these seeds, which set both the network's wiring and the trajectories.
SEEDS = (0, 1, 2)


def learn(cb: CerebellarForwardModel, iterations: int, seed: int = 0) -> np.ndarray:
    """Reach-like trajectories (units of the speed): |e_pred| per iteration, predict → teach."""
    robot = PlanarUR3(POSTURE, LOWER, UPPER)
    rng = np.random.default_rng(seed)
    theta, angle = 0.5 * (LOWER + UPPER), 0.0
    errors = []
    for _ in range(iterations):
        angle += rng.normal(0.0, 0.1)
        x_dot_ref = np.array([np.cos(angle), np.sin(angle)])
        J = robot.jacobian(theta)
        rotation = np.array([[np.cos(0.5), -np.sin(0.5)], [np.sin(0.5), np.cos(0.5)]])  # a DM 29° off
        theta_dot = np.linalg.solve(J, rotation @ x_dot_ref)
        x_dot_true = J @ theta_dot
        predicted, _ = cb.predict(theta, theta_dot, x_dot_ref)
        e_pred = x_dot_true - predicted
        errors.append(np.abs(e_pred).sum())
        cb.teach(theta, theta_dot, x_dot_ref, e_pred)
        theta = np.clip(theta + theta_dot * 0.005 * 0.08, LOWER + 0.05, UPPER - 0.05)
    return np.array(errors)


@pytest.fixture(scope="module", params=SEEDS, ids=[f"seed{s}" for s in SEEDS])
def seed(request) -> int:
    return request.param


@pytest.fixture(scope="module")
def crossed_errors(seed) -> np.ndarray:
    return learn(forward_model([], seed=seed), 300, seed)


def test_prediction_error_falls_with_learning(crossed_errors) -> None:
    first, last = crossed_errors[:30].mean(), crossed_errors[-100:].mean()
    # At the start the prediction is ~0, so |e_pred| (x + y, in units of the speed) ≈ |ẋ| ≈ 1.2.
    assert first > 0.9
    assert last < 0.6 * first, (first, last)


def test_uncrossed_pc_to_dcn_wiring_does_not_learn(crossed_errors, seed) -> None:
    # The PC taught by the positive IO inhibiting the POSITIVE DCN pushes the prediction the wrong way.
    errors = learn(forward_model(["projections.PC_DCN.connector.assembly_map=null"], seed=seed), 300, seed)
    assert errors[-100:].mean() > 1.5 * crossed_errors[-100:].mean()


def test_push_pull_learns_better_than_gating_alone(crossed_errors, seed) -> None:
    gated = learn(forward_model([], teaching="gate", seed=seed), 300, seed)
    assert gated[-100:].mean() > crossed_errors[-100:].mean()


def test_io_rule_imposes_the_rate_on_the_signed_assembly() -> None:
    cb = forward_model([])
    assert cb.io_signal(np.array([0.3, -0.2])) == [(50.0, 0.0), (0.0, 50.0)]
    assert cb.io_signal(np.array([0.0, 0.0])) == [(0.0, 0.0), (0.0, 0.0)]


def test_pc_silent_until_its_io_drives_it_and_dcn_fire() -> None:
    cb = forward_model([])
    network = cb.network
    pc = network.populations["PC"]
    # MF driven, IO silent, initial PF weights: the constant inhibition keeps every PC at rest
    _, dcn_rates = cb.predict(np.array([-1.2, 1.8]), np.array([1.0, -2.0]), np.array([0.6, 0.8]))
    spikes = cb.simulation.run(80, cb.window_currents, None, learn=False)
    assert spikes.counts[pc.as_slice()].sum() == 0
    assert np.all(dcn_rates > 10.0)  # the pacemaking DCN fire without PC input
    # the positive x IO assembly at α_IO_max makes its PC fire (each climbing-fibre spike evokes one)
    fstim = np.zeros((80, network.n_neurons), np.bool_)
    io_x_pos = network.assembly("IO", "x_pos")
    fstim[::20, io_x_pos.as_slice()] = True
    spikes = cb.simulation.run(80, cb.window_currents, fstim, learn=False)
    assert spikes.counts[network.assembly("PC", "x_pos").as_slice()].min() >= 4
    assert spikes.counts[network.assembly("PC", "y_pos").as_slice()].sum() == 0


def test_the_yaml_is_the_only_source_of_the_cerebellum_and_smith_numbers() -> None:
    """The runtime settings have no defaults of their own that could contradict configs/controller/dm_cb.yaml."""
    import dataclasses

    from cerebellum_lab.control.cb_controller import SmithSettings
    from cerebellum_lab.control.cerebellum import CBCoding

    for settings in (CBCoding, SmithSettings):
        defaults = [f.name for f in dataclasses.fields(settings)
                    if f.default is not dataclasses.MISSING or f.default_factory is not dataclasses.MISSING]
        assert defaults == [], (settings.__name__, defaults)
    cb = forward_model([])
    assert (cb.coding.mf_amplitude, cb.coding.io_rate_hz) == (40.0, 50.0)  # dm_cb.yaml's, not 20 / 10
