"""Factories build; jobs prepare (issue 26): what takes time before a spiking controller exists (babbling its DM,
loading and checking a checkpoint, the cerebellum's babbling phase) is the preparer's, and a factory only builds
from what was prepared. One preparation builds any number of controllers, each the same bit for bit."""

from __future__ import annotations

import numpy as np
import pytest

import cerebellum_lab.control.cb_controller as cb_controller
import cerebellum_lab.control.dm_controller as dm_controller
from cerebellum_lab.closed_loop.build import build_parts, build_run
from cerebellum_lab.closed_loop.loop import run_loop
from cerebellum_lab.control.base import (
    ControllerNotPreparedError,
    build_controller,
    needs_preparation,
    prepare_controller,
)
from cerebellum_lab.jobs.preparation import prepared_run
from tests.experiments.conftest import make

SHORT = ["task=radial", "task.repetitions=1", "task.n_targets=2", "robot.camera.delay_periods=2", "log_mcap=false"]


def _babbled_cb(cache) -> dict:
    return make("controller=dm_cb", "controller/cb=lms", "controller.cb.babbling.iterations=80",
                "controller.dm.babbling.iterations=300", f"controller.dm.cache_dir={cache}", *SHORT)


def test_a_spiking_controller_needs_a_preparation_and_a_classical_one_does_not(tmp_path):
    plain = make("controller=dm", f"controller.cache_dir={tmp_path}", "controller.babbling.iterations=50", *SHORT)
    parts = build_parts(plain)
    assert needs_preparation(plain["controller"]) and not needs_preparation({"name": "jacobian"})
    with pytest.raises(ControllerNotPreparedError, match="prepare_controller"):
        build_controller(plain["controller"], parts.context)
    assert not list(tmp_path.iterdir())  # nothing was trained on the way to the refusal
    assert build_run(make("controller=jacobian", *SHORT)).controller.name == "jacobian"


def test_building_from_a_preparation_trains_and_reads_nothing(tmp_path, monkeypatch):
    """After the preparation, babbling, checkpoint loading and the cerebellum's babbling phase are all cut off:
    the factory still builds, as it needs none of them."""
    plain = _babbled_cb(tmp_path)
    parts = build_parts(plain)
    prepared = prepare_controller(plain["controller"], parts.context, progress=False)
    assert prepared.babbled is not None and prepared.dm.source == "trained"

    def refuse(*args, **kwargs):
        raise AssertionError("a factory prepared something")

    monkeypatch.setattr(dm_controller, "prepare_dm", refuse)
    monkeypatch.setattr(dm_controller, "load_checkpoint", refuse)
    monkeypatch.setattr(cb_controller, "babble", refuse)
    for path in tmp_path.iterdir():
        path.unlink()
    controller = build_controller(plain["controller"], parts.context, prepared)
    assert np.array_equal(controller.cb.weight_state(), controller.cb.babbled_weights)
    assert not np.array_equal(controller.cb.babbled_weights, controller.cb.initial_weights)


def test_one_preparation_builds_controllers_that_run_the_same_bit_for_bit(tmp_path):
    """Two controllers from one preparation (a babbled cerebellum, learning online) give the same path as a run
    that prepares for itself: the babbled state is restored whole (engine, generators, last window)."""
    plain = _babbled_cb(tmp_path)
    parts = build_parts(plain)
    prepared = prepare_controller(plain["controller"], parts.context, progress=False)
    paths = [run_loop(build_parts(plain).with_controller(build_controller(plain["controller"], parts.context,
                                                                          prepared))).x_true for _ in range(2)]
    fresh = run_loop(prepared_run(plain)).x_true
    assert np.array_equal(paths[0], paths[1]) and np.array_equal(paths[0], fresh)


def test_a_bad_smith_setting_is_refused_before_the_dm_babbles(tmp_path):
    from cerebellum_lab.errors import ConfigError

    plain = make("controller=dm_cb", "controller.smith.gain=3", f"controller.dm.cache_dir={tmp_path}", *SHORT)
    with pytest.raises(ConfigError, match="controller.smith.gain"):
        prepared_run(plain)
    assert not list(tmp_path.iterdir())


def test_a_dm_trusted_everywhere_babbles_its_cerebellum_over_the_joint_ranges(tmp_path):
    """``controller=dm`` has no reliable region (both null): the cerebellum babbles over the whole joint range,
    each state inside the limits shrunk by the workspace margin."""
    from cerebellum_lab.control.cerebellum_babbling import draw_motor_commands
    from cerebellum_lab.rng import named_rng

    plain = make("controller=dm_cb", "paper_dm=best", "controller.cb.babbling.iterations=40",
                 "controller.dm.babbling.iterations=100", f"controller.dm.cache_dir={tmp_path}", *SHORT)
    assert cb_controller.babbling_region(plain["controller"]["dm"]) is None
    robot, margin = build_parts(plain).robot, np.radians(5.0)
    drawn = draw_motor_commands(robot, lambda x, th: np.zeros(2), None, None, 0.02, 50, 2, 0.0,
                                named_rng(0, "test"), margin)
    assert np.all(drawn.theta >= robot.lower + margin) and np.all(drawn.theta <= robot.upper - margin)
    spread = (drawn.theta.max(axis=0) - drawn.theta.min(axis=0)) / (robot.upper - robot.lower - 2 * margin)
    assert np.all(spread > 0.8)  # uniform over the range, not a disc around one posture
    prepared = prepare_controller(plain["controller"], build_parts(plain).context, progress=False)
    assert prepared.babbled is not None
