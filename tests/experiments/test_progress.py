"""The progress bar counts goals, whose number is known: its total never drifts, it never runs past it, it
ends full when every goal ended and stays where it stopped when the run is interrupted."""

from __future__ import annotations

import re
import signal

from cerebellum_lab.jobs.runner import run_experiment
from cerebellum_lab.runtime.interrupt import STOP


def _shown(err: str) -> list[tuple[int, int]]:
    return [(int(a), int(b)) for a, b in re.findall(r"(\d+)/(\d+) \[", err)]


def test_the_bar_counts_the_goals_and_ends_full(make_cfg, tmp_path, capsys) -> None:
    # a DM-free controller that takes longer than a straight line: a camera delay makes each reach overshoot
    cfg = make_cfg("task=radial", "task.n_targets=2", "task.repetitions=2", "controller=jacobian",
                   "robot.camera.delay_periods=4", "figures=false", "log_mcap=false", "progress=true")
    summary = run_experiment(cfg, tmp_path / "run")
    err = capsys.readouterr().err
    shown = _shown(err)
    assert shown, "no progress bar was drawn"
    assert shown[-1] == (4, 4) == (len(summary["reaches"]), len(summary["reaches"]))
    assert {total for _, total in shown} == {4}  # the total never drifts
    assert all(done <= total for done, total in shown)  # never past it
    assert f"{summary['iterations']} periods" in err or summary["iterations"] < 25


def test_an_interrupted_run_does_not_show_a_full_bar(make_cfg, tmp_path, capsys, monkeypatch) -> None:
    from cerebellum_lab.runtime.interrupt import RunInterruptedError

    cfg = make_cfg("task=radial", "task.n_targets=2", "task.repetitions=2", "controller=jacobian",
                   "figures=false", "log_mcap=false", "progress=true")
    calls = {"n": 0}

    def stop_after_some_periods() -> bool:
        calls["n"] += 1
        if calls["n"] > 150:  # as SIGINT's handler does, part-way through the run
            STOP.signum = signal.SIGINT
        return STOP.signum is not None

    monkeypatch.setattr(type(STOP), "__call__", lambda self: stop_after_some_periods())
    try:
        run_experiment(cfg, tmp_path / "run")
    except RunInterruptedError:
        pass
    finally:
        STOP.signum = None
    shown = _shown(capsys.readouterr().err)
    assert shown and shown[-1][0] < shown[-1][1] == 4
