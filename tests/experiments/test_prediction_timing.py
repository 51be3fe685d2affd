"""The Smith predictor's model acts on the command being issued, so at D = 0 learning changes the run."""

from __future__ import annotations

import numpy as np

from cerebellum_lab.closed_loop.loop import run_loop
from cerebellum_lab.jobs.preparation import prepared_run


def _path(make_cfg, cache, *overrides: str) -> np.ndarray:
    cfg = make_cfg("task=radial", "controller=dm_cb", "task.n_targets=2", "task.repetitions=2",
                   "robot.camera.delay_periods=0", f"controller.dm.cache_dir={cache}", *overrides)
    return run_loop(prepared_run(cfg)).x_true


def test_at_zero_delay_learning_changes_the_motion_only_with_the_issued_prediction(make_cfg, tmp_path) -> None:
    issued = [_path(make_cfg, tmp_path, f"controller.smith.learning={on}") for on in ("true", "false")]
    previous = [_path(make_cfg, tmp_path, "controller.smith.predict=previous", f"controller.smith.learning={on}")
                for on in ("true", "false")]
    def gap(a: np.ndarray, b: np.ndarray) -> float:
        n = min(len(a), len(b))
        return float(np.abs(a[:n] - b[:n]).max())

    # the first wave's reading: ẋ_pred = ẋ_cereb(k − 1) + ẋ_s − ẋ_cereb(k − 1) = ẋ_s at D = 0, so the
    # cerebellum, learnt or not, never reaches the command (what differs is the rounding of a + (b − a))
    assert previous[0].shape == previous[1].shape and gap(*previous) < 1e-6
    # predicting the command being issued puts the learnt model into the command: the paths part
    assert gap(*issued) > 1e-3
