"""The DM and the cerebellum are laid out for the robot's joints (``network.dimensions``, assembly names
holding ``{joints}``): a toy 3-joint planar arm (``configs/robot/planar3.yaml``) babbles the paper's DM,
which is graded against the arm's exact Jacobian, and runs the whole Smith loop with the cerebellum.

The outside numbers: the arm's closed-form Jacobian (checked against finite differences in
``tests/robot/test_planar_arm.py``); a map of random directions errs by 90° on average, a silent one by 180°.
"""

from __future__ import annotations

import numpy as np
import pytest

from cerebellum_lab.control.cb_controller import build_cerebellum
from cerebellum_lab.control.dm_controller import dm_setup, prepare_dm
from cerebellum_lab.jobs.dm_babbling import babbling_context
from cerebellum_lab.jobs.dm_grading import grade_weights
from cerebellum_lab.jobs.runner import run_experiment
from tests.experiments.conftest import make

PLANAR3 = ["robot=planar3", "task.center=[0.27,0.0]", "task.radius=0.04", "task.repetitions=1"]
#: Babbling iterations: a third of the paper's, enough for a map far better than chance (measured on seed 0 on a
#: 4 × 4 × 4 grid: 46° mean direction error after 1000, 45° after 1500, 180° untrained).
ITERATIONS = 1000
SEEDS = (0, 1)


@pytest.fixture(scope="module")
def cache(tmp_path_factory) -> str:
    return str(tmp_path_factory.mktemp("dm_cache"))


def paper_dm(cache: str, seed: int, iterations: int = ITERATIONS) -> dict:
    return make(*PLANAR3, "controller=dm_paper", f"controller.cache_dir={cache}",
                f"controller.babbling.iterations={iterations}", f"seed={seed}", "log_mcap=false")


def test_the_paper_dm_is_laid_out_for_three_joints(cache):
    plain = paper_dm(cache, 0)
    network, coding, _, meta = dm_setup(plain["controller"], babbling_context(plain))
    assert list(network.assemblies["input"]) == ["x_dot_1", "x_dot_2", "theta_1", "theta_2", "theta_3"]
    assert list(network.assemblies["output"]) == ["theta_dot_1", "theta_dot_2", "theta_dot_3"]
    assert len(coding.theta_lower) == 3 and meta["n_joints"] == 3
    # the checkpoint's meta rebuilds the same network without the robot's count (grading, export)
    laid_out = meta["controller"]["network"]
    assert "dimensions" not in laid_out
    assert laid_out["populations"]["input"]["assemblies"] == list(network.assemblies["input"])


@pytest.mark.parametrize("seed", SEEDS)
def test_a_babbled_three_joint_dm_commands_the_directions_the_arm_needs(cache, seed):
    """Graded in task space (J(θ)·θ̇_DM against ẋ) on a 3 × 3 × 3 grid over the whole joint box, 8 directions."""
    plain = paper_dm(cache, seed)
    ctx = babbling_context(plain)
    trained = prepare_dm(plain["controller"], ctx, progress=False)
    assert trained.source == "trained" and trained.weights.size == trained.network.n_synapses
    grade = grade_weights(trained.network, trained.coding, trained.weights, ctx.robot, seed, grid_n=3).summary()
    untrained = prepare_dm(paper_dm(cache, seed, iterations=0)["controller"], ctx, progress=False)
    silent = grade_weights(untrained.network, untrained.coding, untrained.weights, ctx.robot, seed,
                           grid_n=3).summary()
    # measured: mean 48° / 54°, median 39° / 40° on seeds 0 / 1; a map of random directions errs by 90°
    assert grade["direction_error_mean_deg"] < 65.0 and grade["direction_error_median_deg"] < 50.0, grade
    assert grade["silent_fraction"] < 0.1  # an output assembly silent for a few probes decodes to 0
    assert silent["silent_fraction"] > 0.95 and silent["direction_error_mean_deg"] > 170.0, silent


def test_the_smith_loop_with_the_cerebellum_runs_a_three_joint_arm(cache, tmp_path):
    """dm_cb on planar3 behind a 2-period camera delay: the cerebellum's mossy fibres carry 3 joint angles,
    3 joint velocities and 2 task velocities, it learns online, and the arm moves toward each target."""
    plain = make(*PLANAR3, "controller=dm_cb", f"controller.dm.cache_dir={cache}",
                 f"controller.dm.babbling.iterations={ITERATIONS}", "robot.camera.delay_periods=2", "task.n_targets=2",
                 "task.timeout_s=12", "seed=0", "log_mcap=false")
    cerebellum = build_cerebellum(plain["controller"]["cb"], babbling_context(plain))
    assert list(cerebellum.network.assemblies["MF"]) == ["JS_theta_1", "JS_theta_2", "JS_theta_3", "JS_theta_dot_1",
                                                         "JS_theta_dot_2", "JS_theta_dot_3", "TS_x_dot_ref_1",
                                                         "TS_x_dot_ref_2"]
    assert len(cerebellum.encoders) == 8
    summary = run_experiment(plain, tmp_path / "run")
    assert summary["cerebellum"] is True
    radius_mm = 40.0
    for reach in summary["reaches"]:
        assert reach["final_error_mm"] < 0.8 * radius_mm, reach  # the arm moved toward the target
    assert np.isfinite(summary["mean_max_deviation_mm"])
