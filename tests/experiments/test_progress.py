"""The progress bar's total follows the run: re-estimated at each goal, equal to the periods run at the end."""

from __future__ import annotations

import re

from cerebellum_lab.jobs.runner import run_experiment


def test_the_bar_ends_at_the_number_of_periods_it_ran(make_cfg, tmp_path, capsys) -> None:
    # a DM-free controller that takes longer than a straight line: a camera delay makes each reach overshoot
    cfg = make_cfg("task=radial", "task.n_targets=2", "task.repetitions=2", "controller=jacobian",
                   "robot.camera.delay_periods=4", "figures=false", "log_mcap=false", "progress=true")
    summary = run_experiment(cfg, tmp_path / "run")
    shown = [(int(a), int(b)) for a, b in re.findall(r"(\d+)/(\d+) \[", capsys.readouterr().err)]
    assert shown, "no progress bar was drawn"
    done, total = shown[-1]
    assert done == total == summary["iterations"]
    assert all(a <= b for a, b in shown)  # never past its total
    assert len({b for _, b in shown}) > 1  # the total was re-estimated along the way
