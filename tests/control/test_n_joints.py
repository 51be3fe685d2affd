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


# --- what the layout for n joints must also hold (review) ----------------------------------------------------


def test_the_forward_probe_of_a_silent_dm_on_a_redundant_arm_sizes_its_perturbation_by_the_min_norm_command():
    """The paper job's probe: where the DM answers nothing its perturbation is sized by the true command, which
    for the 3-joint arm's 2 × 3 Jacobian is the minimum-norm J⁺ẋ (np.linalg.solve refuses a non-square J)."""
    from types import SimpleNamespace

    from cerebellum_lab.jobs.forward_probe import ProbeSettings, draw_probe
    from cerebellum_lab.robot.models import build_robot

    robot = build_robot(make(*PLANAR3)["robot"])
    simulation = SimpleNamespace(get_state=lambda: None, set_state=lambda state: None)
    silent = SimpleNamespace(simulation=simulation, noise_rng=np.random.default_rng(0),
                             infer=lambda x_dot, theta: (np.zeros(robot.n_joints), 0))
    probe = draw_probe(robot, silent, np.array([0.27, 0.0]), 0.04, 0.02, ProbeSettings(3, 2, 0.3), seed=0)
    assert probe.theta.shape == probe.theta_dot.shape == (6, 3) and probe.x_dot_true.shape == (6, 2)
    assert np.all(np.isfinite(probe.theta_dot)) and np.all(np.linalg.norm(probe.theta_dot, axis=1) > 0)


@pytest.mark.parametrize(("override", "key"), [
    ("controller.network.populations.output.assemblies=[theta_dot_1,theta_dot_2]",
     "controller.network.populations.output.assemblies"),
    ('controller.network.populations.input.assemblies=["x_dot_{joints}","theta_{joints}"]',
     "controller.network.populations.input.assemblies"),
    ("controller.babbling.grid=22", "controller.babbling.grid"),  # 22³ > the 100² cells of the UR3's largest grid
])
def test_a_dm_not_laid_out_for_the_robots_joints_is_refused_before_the_run(override, key):
    """Assemblies written for 2 joints, or ẋ written per joint, on the 3-joint arm: one line naming the key (the
    map itself would fail at its first iteration with a traceback)."""
    from cerebellum_lab.errors import ConfigError
    from cerebellum_lab.jobs.runner import check_job

    for job in ([], ["experiment=dm_babbling", "babbling_job.grade_at=[10]", "controller.babbling.iterations=10"]):
        plain = make(*PLANAR3, "controller=dm_paper", *job, override, "log_mcap=false")
        with pytest.raises(ConfigError) as error:
            check_job(plain)
        assert error.value.key == key, str(error.value)


def test_the_joint_grids_keep_the_ur3s_bounds_and_give_more_joints_fewer_cells_each():
    from cerebellum_lab.errors import ConfigError
    from cerebellum_lab.jobs.job_checks import check_joint_cells
    from cerebellum_lab.jobs.runner import check_job

    check_joint_cells("k", 100, 2)  # the UR3's largest grid stays allowed
    check_joint_cells("k", 21, 3)
    with pytest.raises(ConfigError, match="at most 10000 in all"):
        check_joint_cells("k", 22, 3)
    check_job(make("controller=dm_paper", "controller.babbling.grid=100", "log_mcap=false"))
    with pytest.raises(ConfigError) as error:
        check_job(make(*PLANAR3, "experiment=dm_babbling", "controller=dm_paper", "babbling_job.grid=22",
                       "log_mcap=false"))
    assert error.value.key == "babbling_job.grid"


def test_the_learning_curves_refuse_a_dm_or_a_grade_too_big_for_the_set_robot_before_any_babbling():
    from cerebellum_lab.errors import ConfigError
    from cerebellum_lab.jobs.dm_curve import CurveSettings, check_curve

    run = {"schedules": ("random",), "seeds": (0,), "at": (2,), "overrides": ("robot=planar3",)}
    with pytest.raises(ConfigError) as error:  # the conjunctive code's grid is written for 2 joints
        check_curve(CurveSettings(forms=("dm_paper", "dm"), **run))
    assert error.value.key == "controller.coding.input_code.theta_grid"
    with pytest.raises(ConfigError) as error:  # 60³ × 8 postures and directions: hours of grading
        check_curve(CurveSettings(forms=("dm_paper",), grid=60, **run))
    assert error.value.key == "--grid"
    check_curve(CurveSettings(forms=("dm_paper",), grid=9, **run))


def test_a_checkpoint_of_another_arm_is_refused_naming_the_joints(tmp_path):
    """A map babbled on the 3-joint arm, loaded for the UR3 (and back): one line that says why."""
    from cerebellum_lab.control.dm_training import CheckpointError

    contexts = {}
    for name, robot in (("planar3", PLANAR3), ("ur3", ["robot=ur3"])):
        plain = make(*robot, "controller=dm_paper", f"controller.cache_dir={tmp_path / name}",
                     "controller.babbling.iterations=0", "log_mcap=false")
        contexts[name] = (plain, babbling_context(plain))
    made = {name: prepare_dm(plain["controller"], ctx, progress=False).path for name, (plain, ctx) in contexts.items()}
    for checkpoint, robot, joints in ((made["planar3"], "ur3", (3, 2)), (made["ur3"], "planar3", (2, 3))):
        plain, ctx = contexts[robot]
        with pytest.raises(CheckpointError, match=f"an arm of {joints[0]} joints, but this robot has {joints[1]}"):
            prepare_dm({**plain["controller"], "checkpoint": str(checkpoint)}, ctx, progress=False)


def test_the_smith_loop_asks_every_joint_to_stop_when_no_motion_is_wanted(tmp_path):
    """At the target (ẋ_ref = 0) the dm_cb controller commands θ̇ = 0 for each of the arm's 3 joints."""
    from cerebellum_lab.control.base import Observation, build_controller, prepare_controller

    plain = make(*PLANAR3, "controller=dm_cb", f"controller.dm.cache_dir={tmp_path}",
                 "controller.dm.babbling.iterations=0", "log_mcap=false")
    ctx = babbling_context(plain)
    prepared = prepare_controller(plain["controller"], ctx, progress=False)
    controller = build_controller(plain["controller"], ctx, prepared)
    theta = 0.5 * (ctx.robot.lower + ctx.robot.upper)
    x = ctx.robot.fk(theta)
    obs = Observation(0.0, 0, x, np.zeros(2), theta, np.zeros(3), x.copy(), np.zeros(2), True)
    controller.reset(obs)
    command = controller.step(obs)
    assert np.asarray(command.theta_dot).shape == (3,) and not np.any(command.theta_dot)


def test_mossy_fibres_laid_out_per_joint_for_the_task_velocity_are_refused_before_the_dm_babbles():
    """ẋ_ref is the camera plane's 2 components, not one per joint: refused in the preflight, not after babbling."""
    from cerebellum_lab.errors import ConfigError
    from cerebellum_lab.jobs.runner import check_job

    check_job(make(*PLANAR3, "controller=dm_cb", "log_mcap=false"))
    plain = make(*PLANAR3, "controller=dm_cb", "log_mcap=false",
                 'controller.cb.network.populations.MF.assemblies=["JS_theta_{joints}","JS_theta_dot_{joints}",'
                 '"TS_x_dot_ref_{joints}"]')
    with pytest.raises(ConfigError) as error:
        check_job(plain)
    assert error.value.key == "controller.cb.network.populations.MF.assemblies"
    assert "3 theta, 3 theta_dot, 2 x_dot_ref" in str(error.value)
