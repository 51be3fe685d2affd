"""The log records, each period, the spikes of the windows that made the period's decision: the DM's window
of the command issued (not the provisional one the Smith predictor tried first) and the cerebellum's final
prediction; a period in which a network did not run logs no spikes of it, not the previous period's."""

from __future__ import annotations

import numpy as np
import pytest

from cerebellum_lab.control import Observation
from cerebellum_lab.jobs.preparation import prepared_run
from tests.experiments.conftest import make

SMALL_DM = ("controller.dm.babbling.iterations=300", "controller.dm.babbling.checkpoint_every=100")


@pytest.fixture(scope="module")
def cache(tmp_path_factory):
    return tmp_path_factory.mktemp("dm_cache")


def _setup(cache, controller: str = "dm_cb"):
    """A run of ``controller`` built (not run), its DM babbled briefly; for dm the keys sit one level up."""
    dm = "controller.dm" if controller == "dm_cb" else "controller"
    return prepared_run(make(f"controller={controller}", "task=radial", "robot.camera.delay_periods=2",
                          f"{dm}.cache_dir={cache}", *(o.replace("controller.dm", dm) for o in SMALL_DM)))


def _observation(setup, k: int, x_dot_ref: np.ndarray) -> Observation:
    """The arm at the task's start; its target 10 cm away, or (no reference velocity) where the arm is."""
    theta = setup.robot.ik_or_raise(np.asarray(setup.plan.start, float), "the start")
    x = setup.robot.fk(theta)
    target = x + (0.1 * np.array([1.0, 0.0]) if np.any(x_dot_ref) else 0.0)
    return Observation(t=0.08 * k, k=k, x_s=x, xdot_s=np.zeros(2), theta=theta, theta_dot=np.zeros(2),
                       x_d=target, xdot_ref=x_dot_ref, episode_start=k == 0)


def test_the_smith_controller_logs_the_issued_commands_and_the_final_predictions_windows(cache) -> None:
    setup = _setup(cache)
    ctrl = setup.controller
    assert ctrl.settings.predict == "issued"  # a provisional command and prediction run first, every period
    for k in range(3):
        obs = _observation(setup, k, np.array([0.005, 0.0]))
        if k == 0:
            ctrl.reset(obs)
        ctrl.step(obs)
        rasters = ctrl.spike_rasters("all")
        dm, cb = ctrl.dm, ctrl.cb
        # the last window of each network ended at its present step: the command's, the final prediction's
        dm_window = dm.simulation.step - dm.coding.steps_per_iteration
        cb_window = cb.simulation.step - cb.coding.steps_per_iteration
        assert {r.first_step for t, r in rasters.items() if t.startswith("/differential_map/")} == {dm_window}
        assert {r.first_step for t, r in rasters.items() if t.startswith("/cerebellum/")} == {cb_window}
        assert rasters["/differential_map/input_spikes"].steps.size > 0
        assert rasters["/cerebellum/gc_spikes"].steps.size > 0
        for raster in rasters.values():  # steps within the window, neurons within the population
            assert raster.steps.size == 0 or 0 <= raster.steps.min() <= raster.steps.max() < 100


def test_a_period_without_a_dm_command_logs_no_dm_spikes(cache) -> None:
    setup = _setup(cache)
    ctrl = setup.controller
    obs = _observation(setup, 0, np.array([0.005, 0.0]))
    ctrl.reset(obs)
    ctrl.step(obs)
    assert ctrl.spike_rasters("all")["/differential_map/input_spikes"].steps.size > 0
    rest = _observation(setup, 1, np.zeros(2))
    ctrl.reset(rest)  # a new episode at its target: no prediction to add, so the DM is asked for nothing
    ctrl.step(rest)
    rasters = ctrl.spike_rasters("all")
    dm_topics = [t for t in rasters if t.startswith("/differential_map/")]
    assert dm_topics and all(rasters[t].steps.size == 0 for t in dm_topics)
    assert {rasters[t].first_step for t in dm_topics} == {ctrl.dm.simulation.step}  # the log's step never goes back


def test_the_dm_alone_at_rest_logs_nothing_and_otherwise_its_decoded_spikes(cache) -> None:
    setup = _setup(cache, "dm")
    ctrl = setup.controller
    obs = _observation(setup, 0, np.array([0.005, 0.0]))
    ctrl.reset(obs)
    command = ctrl.step(obs)
    topic = f"/{ctrl.dm.network.name}/output_spikes"
    output = ctrl.spike_rasters()[topic]
    assert output.steps.size == int(command.internals["dm_output_spikes"])  # what the decoder counted
    assert set(ctrl.spike_rasters()) == {topic}  # outputs: the output layer alone
    ctrl.step(_observation(setup, 1, np.zeros(2)))
    assert all(r.steps.size == 0 for r in ctrl.spike_rasters("all").values())
