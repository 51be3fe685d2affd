"""The paper figures on the small real runs of ``conftest.py``: what each panel says agrees with what
it draws (counts, scales, times), and the runs are found where the commands write them."""

from __future__ import annotations

import json
import os
import re
from pathlib import Path

import numpy as np
import pytest

from cerebellum_lab.analysis import paper_figures as pf


def test_star_snapshots_count_repetitions_from_1_on_one_scale(small_paper_run: Path) -> None:
    fig = pf.star_snapshots(small_paper_run)
    titles = [ax.get_title().splitlines()[0] for ax in fig.axes]
    # the fixture: 2 rounds, snapshots after each; summary.json stores them as repetitions 0 and 1
    assert titles == ["(a) DM alone, before training", "(b) with CB, repetition 1 of 2",
                      "(c) with CB, repetition 2 of 2"]
    fig.canvas.draw()
    for ax in fig.axes[1:]:
        np.testing.assert_allclose(ax.get_xlim(), fig.axes[0].get_xlim())
        np.testing.assert_allclose(ax.get_ylim(), fig.axes[0].get_ylim())


def test_contour_panels_share_limits_when_one_path_strays(
    small_contour_run: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """(a) and (b) compare paths: a DM-alone path 5 cm off to the side widens both panels alike."""
    read = pf.phase_log

    def strayed(run: Path, phase: str) -> dict:
        log = read(run, phase)
        if phase != "without_cb":
            return log
        ee = dict(log["/ee/true"])
        ee["xy"] = ee["xy"] + [0.05, 0.0]
        return {**log, "/ee/true": ee}

    monkeypatch.setattr(pf, "phase_log", strayed)
    fig = pf.contour_comparison(small_contour_run)
    fig.canvas.draw()
    ax_a, ax_b = fig.axes[:2]
    assert ax_a.get_title().startswith("(a)") and ax_b.get_title().startswith("(b)")
    np.testing.assert_allclose(ax_a.get_xlim(), ax_b.get_xlim())
    np.testing.assert_allclose(ax_a.get_ylim(), ax_b.get_ylim())
    strayed_x_mm = 1000.0 * strayed(small_contour_run, "without_cb")["/ee/true"]["xy"][:, 0].max()
    assert ax_b.get_xlim()[1] >= strayed_x_mm  # (b) shows as far as (a)'s path goes


def test_dcn_raster_titles_and_axes_give_the_same_times(small_paper_run: Path) -> None:
    fig = pf.dcn_rasters(small_paper_run)
    assert "prediction window" in fig.get_suptitle()  # which of a period's network windows is drawn
    for ax in fig.axes:
        assert ax.get_xlabel() == "simulated time [s]"
        match = re.search(r"t = ([\d.]+)–([\d.]+) s", ax.get_title())
        assert match, ax.get_title()
        start, end = map(float, match.groups())
        np.testing.assert_allclose(ax.get_xlim(), (start, end), atol=0.005)  # the title's times, 2 decimals
        spikes = np.concatenate([line.get_xdata() for line in ax.lines if line.get_marker() == "|"])
        assert spikes.size and start - 0.005 <= spikes.min() and spikes.max() <= end + 0.005
    begin, end = (ax.get_xlim() for ax in fig.axes)
    assert begin[0] < end[0]  # the end of training comes later in simulated time


def test_raster_times_place_each_window_in_its_control_period() -> None:
    t_s = np.array([0.0, 0.0, 0.0, 0.08, 0.08])
    steps = np.array([120, 125, 199, 320, 399])  # the network's own counter: windows 200 steps apart
    np.testing.assert_allclose(pf.raster_times_s(t_s, steps), [0.0, 0.005, 0.079, 0.08, 0.159])


def test_e_pred_cycles_count_from_1(small_paper_run: Path) -> None:
    fig = pf.e_pred_over_cycles(small_paper_run)
    ax = fig.axes[0]
    assert ax.lines[0].get_xdata()[0] == 1.0
    assert "from 1" in ax.get_xlabel()


# --- finding runs ---------------------------------------------------------------------------------------


def _fake_paper_run(folder: Path, experiment: str, mtime: float, **extra: object) -> Path:
    """A folder that looks like a finished paper run to the finder (summary.json, a phase folder)."""
    (folder / "without_cb").mkdir(parents=True)
    summary = folder / "summary.json"
    summary.write_text(json.dumps({"job": "paper", "experiment": experiment, **extra}))
    os.utime(summary, (mtime, mtime))
    return folder


@pytest.fixture
def repo(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> Path:
    """A folder laid out as the commands leave it: runs/ beside notebooks/, several paper runs."""
    monkeypatch.delenv(pf.RUNS_ENV, raising=False)
    _fake_paper_run(tmp_path / "runs" / "paper" / "t1" / "radial", "radial", 1_000)
    _fake_paper_run(tmp_path / "runs" / "paper" / "t2" / "radial", "radial", 2_000)
    _fake_paper_run(tmp_path / "runs" / "paper" / "t2" / "contour", "contour", 2_000)
    _fake_paper_run(tmp_path / "runs" / "paper" / "t3" / "radial", "radial", 3_000, interrupted="SIGINT")
    servo = tmp_path / "runs" / "radial" / "dm" / "t4"
    servo.mkdir(parents=True)
    (servo / "summary.json").write_text(json.dumps({"job": "servo", "task": "radial"}))
    (tmp_path / "notebooks").mkdir()
    return tmp_path


def test_find_runs_looks_in_runs_from_the_working_directory_up(repo: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    newest = [repo / "runs" / "paper" / "t2" / "contour", repo / "runs" / "paper" / "t2" / "radial"]
    monkeypatch.chdir(repo)  # where the commands were started
    assert pf.find_runs() == newest  # the newest finished run of each experiment, by experiment
    monkeypatch.chdir(repo / "notebooks")  # where Jupyter starts the notebook's kernel
    assert pf.find_runs() == newest
    monkeypatch.chdir(repo / "runs" / "radial")  # runs/ below here holds no paper run: look higher
    assert pf.find_runs() == newest


def test_find_runs_takes_the_environment_or_a_given_folder_first(
    repo: Path, tmp_path_factory: pytest.TempPathFactory, monkeypatch: pytest.MonkeyPatch
) -> None:
    elsewhere = tmp_path_factory.mktemp("elsewhere")
    other = _fake_paper_run(elsewhere / "archive" / "radial", "radial", 5_000)
    one = repo / "runs" / "paper" / "t1" / "radial"
    monkeypatch.chdir(repo)
    monkeypatch.setenv(pf.RUNS_ENV, os.pathsep.join([str(one), str(elsewhere)]))
    assert pf.find_runs() == [one, other]  # a run folder as it is, any other folder searched
    assert pf.find_runs(repo / "runs" / "paper" / "t1") == [one]  # an argument before the environment
    monkeypatch.chdir(elsewhere)
    monkeypatch.delenv(pf.RUNS_ENV)
    if not any((folder / "runs").is_dir() for folder in (elsewhere, *elsewhere.parents)):
        assert pf.find_runs() == []  # nothing named, no runs/ here or above: nothing found
