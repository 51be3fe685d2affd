"""The differential map: babbling lowers its direction error; checkpoints round-trip and resume exactly."""

from __future__ import annotations

import numpy as np
import pytest

from cerebellum_lab.apps.grade_dm import grade_map, joint_grid
from cerebellum_lab.control.base import named_rng
from cerebellum_lab.control.differential_map import DifferentialMap, DMCoding
from cerebellum_lab.control.dm_training import (
    BabblingArm,
    BabblingSettings,
    BabblingTrainer,
    CheckpointError,
    load_checkpoint,
)
from cerebellum_lab.errors import FileFormatError
from cerebellum_lab.network.compiler import compile_network
from cerebellum_lab.network.loading import load_network_spec
from cerebellum_lab.robot import PinholeCamera, PlanarUR3, VelocityJointPlant

LOWER, UPPER = np.radians([-110.0, 60.0]), np.radians([-30.0, 150.0])
POSTURE = {"shoulder_pan_joint": 0.0, "wrist_1_joint": -np.pi / 2, "wrist_2_joint": 0.0, "wrist_3_joint": 0.0}
DT = 0.08


@pytest.fixture(scope="module")
def robot() -> PlanarUR3:
    return PlanarUR3(POSTURE, LOWER, UPPER)


def small_dm(seed: int = 0, size: int = 20) -> DifferentialMap:
    spec = load_network_spec(
        "differential_map",
        [f"populations.input.assembly_size={size}", f"populations.output.assembly_size={size}"],
    )
    coding = DMCoding(x_dot_max=0.15, theta_lower=tuple(LOWER), theta_upper=tuple(UPPER), theta_dot_max=0.3,
                      input_amplitude=40.0, output_amplitude=40.0, width=1.0, noise_std=1.0, steps_per_iteration=80,
                      reference_speed=0.05, input_code=None, task_dim=2)
    return DifferentialMap(compile_network(spec, seed), coding, seed)


def arm(robot: PlanarUR3, seed: int = 0) -> BabblingArm:
    camera = PinholeCamera(1280, 1024, 1300.0, 0.9, [0.266, 0.293], robot.plane_y, 0.2, 0.1,
                           named_rng(seed, "camera"))
    plant = VelocityJointPlant(LOWER, UPPER, 1.0, 0.04, 0.5 * (LOWER + UPPER))
    return BabblingArm(plant, robot.fk, camera, DT)


def trainer(robot, iterations: int, seed: int = 0, strategy: str = "random", size: int = 20) -> BabblingTrainer:
    settings = BabblingSettings(strategy=strategy, iterations=iterations, theta_dot_max=0.3, checkpoint_every=0, grid=6,
                                teach_velocity="measured", drift=0.5 if strategy == "even" else None,
                                novelty_directions=None, novelty_cap=None,
                                revisit="least_visited", probe_every=None, error_exponent=None,
                                error_smoothing=None, servo_acceleration=None)
    dm = small_dm(seed, size)
    meta = {"fingerprint": f"test-{seed}-{strategy}-{size}", "n_neurons": dm.network.n_neurons,
            "n_synapses": dm.network.n_synapses,
            "projections": {k: s.size for k, s in dm.network.projections.items()}}
    return BabblingTrainer(dm, arm(robot, seed), settings, seed, meta)


def grade(dm: DifferentialMap, robot: PlanarUR3) -> dict:
    grid = joint_grid(LOWER, UPPER, 4, np.radians(8))
    result = grade_map(lambda x_dot, theta: dm.infer(x_dot, theta)[0], robot.jacobian, robot.fk, grid, 8, 0.05)
    return result.summary()


@pytest.mark.parametrize("seed", [0, 1, 2])  # a claim about a random network and random babbling: each seed
def test_babbling_lowers_direction_error(robot, seed) -> None:
    untrained = trainer(robot, 0, seed=seed)
    before = grade(untrained.dm, robot)
    trained = trainer(robot, 800, seed=seed, strategy="coverage")
    trained.run(progress=False)
    after = grade(trained.dm, robot)
    # An untrained DM (exc 0.5 cancelled by inh −0.5) commands nothing: every answer is silent (180°).
    assert before["silent_fraction"] > 0.9
    # A random direction would err by 90° on average; the trained map must be far better than chance
    # and than the untrained one.
    assert after["direction_error_mean_deg"] < 75.0
    assert after["direction_error_mean_deg"] < before["direction_error_mean_deg"] - 60.0
    assert after["silent_fraction"] < 0.1


def test_checkpoint_round_trips_exactly(robot, tmp_path) -> None:
    t = trainer(robot, 30)
    t.run(progress=False)
    path = t.save(tmp_path / "dm.npz")
    arrays = load_checkpoint(path, t.meta)
    assert np.array_equal(arrays["weights"], t.dm.simulation.weights)
    fresh = small_dm()
    fresh.simulation.set_weights(arrays["weights"])
    assert np.array_equal(fresh.simulation.weights, t.dm.simulation.weights)
    with np.load(path, allow_pickle=False) as data:  # plain arrays, no pickle
        assert all(data[k].dtype != object for k in data.files)


def test_resume_gives_the_weights_of_an_uninterrupted_run(robot, tmp_path) -> None:
    whole = trainer(robot, 60)
    whole.run(progress=False)
    first = trainer(robot, 60)
    first.run(until=25, progress=False)
    first.save(tmp_path / "partial.npz")
    second = trainer(robot, 60)  # a new process would build everything afresh
    second.resume(tmp_path / "partial.npz")
    assert second.iteration == 25
    second.run(progress=False)
    assert np.array_equal(second.dm.simulation.weights, whole.dm.simulation.weights)
    assert np.array_equal(second.dm.simulation.v, whole.dm.simulation.v)
    assert np.array_equal(second.arm.plant.theta, whole.arm.plant.theta)


def test_mismatched_checkpoint_is_refused(robot, tmp_path) -> None:
    t = trainer(robot, 5, size=20)
    t.run(progress=False)
    path = t.save(tmp_path / "dm20.npz")
    other = trainer(robot, 5, size=15)
    with pytest.raises(CheckpointError, match="n_neurons = 120, but this config builds 90"):
        load_checkpoint(path, other.meta)
    with pytest.raises(CheckpointError, match="cannot resume"):
        trainer(robot, 5, seed=1).resume(path)
    (tmp_path / "junk.npz").write_bytes(b"not a checkpoint")
    with pytest.raises(FileFormatError, match="not an .npz archive"):
        load_checkpoint(tmp_path / "junk.npz", t.meta)


def test_coverage_babbling_visits_joint_space_more_evenly(robot) -> None:
    random = trainer(robot, 600, strategy="random")
    coverage = trainer(robot, 600, strategy="coverage")
    for t in (random, coverage):
        for _ in range(600):
            t.arm.plant.step(t.schedule.command(t.arm.plant.theta, t.rng), DT)
    assert coverage.schedule.coverage() > random.schedule.coverage() + 0.2
    assert np.all(coverage.arm.plant.theta >= LOWER) and np.all(coverage.arm.plant.theta <= UPPER)


def test_the_yaml_is_the_only_source_of_the_dm_settings() -> None:
    """DMCoding and BabblingSettings have no default of their own (they used to contradict the YAML)."""
    import dataclasses

    for cls in (DMCoding, BabblingSettings):
        for f in dataclasses.fields(cls):
            assert f.default is dataclasses.MISSING and f.default_factory is dataclasses.MISSING, (cls, f.name)


@pytest.mark.parametrize("noise_std", [-1.0, float("nan"), float("inf")])
def test_a_negative_or_non_finite_noise_is_refused(noise_std) -> None:
    with pytest.raises(ValueError, match=r"DMCoding\.noise_std=.*: must be (≥ 0|at most 1000)"):
        DMCoding(x_dot_max=0.15, theta_lower=tuple(LOWER), theta_upper=tuple(UPPER), theta_dot_max=0.3,
                 input_amplitude=40.0, output_amplitude=40.0, width=1.0, noise_std=noise_std, steps_per_iteration=80,
                 reference_speed=0.05, input_code=None, task_dim=2)


def test_a_speedj_servo_with_latency_resumes_bit_for_bit(robot, tmp_path) -> None:
    """The servo's commands not yet acted on (latency) travel in the checkpoint: a resumed run under speedj with
    a latency of 2 periods ends as the uninterrupted one (without them it would act on the reset's velocity)."""
    from cerebellum_lab.robot.servo import SpeedjJointPlant

    def speedj_trainer() -> BabblingTrainer:
        t = trainer(robot, 40)
        t.arm.plant = SpeedjJointPlant(LOWER, UPPER, 1.0, 2.0, 2, 0.5 * (LOWER + UPPER))
        return t

    whole = speedj_trainer()
    whole.run(progress=False)
    first = speedj_trainer()
    first.run(until=17, progress=False)
    first.save(tmp_path / "partial.npz")
    assert load_checkpoint(tmp_path / "partial.npz", first.meta)["plant_pending"].shape == (2, 2)
    second = speedj_trainer()
    second.resume(tmp_path / "partial.npz")
    second.run(progress=False)
    assert np.array_equal(second.dm.simulation.weights, whole.dm.simulation.weights)
    assert np.array_equal(second.arm.plant.theta, whole.arm.plant.theta)
