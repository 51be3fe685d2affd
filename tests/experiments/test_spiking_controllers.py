"""controller=dm and controller=dm_cb end to end: training or loading the map, and what the CB adds."""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from cerebellum_lab.control import load_plugins
from cerebellum_lab.jobs.runner import run_experiment

load_plugins()

EXE = shutil.which("cerebellum-lab", path=str(Path(sys.executable).parent)) or "cerebellum-lab"
SMALL_DM = ["controller.babbling.iterations=3000", "controller.babbling.checkpoint_every=1000"]
RADIAL = ["task=radial", "task.n_targets=2", "task.repetitions=2", "figures=false", "progress=false"]
DELAYED = [*RADIAL, "robot.camera.delay_periods=2"]


def cli(args: list[str], cwd: Path) -> subprocess.CompletedProcess:
    env = {k: v for k, v in os.environ.items() if k != "HYDRA_FULL_ERROR"}
    return subprocess.run([EXE, *args], cwd=cwd, capture_output=True, text=True, timeout=300, env=env)


@pytest.fixture(scope="module")
def dm_runs(tmp_path_factory) -> dict:
    """One DM trained through the CLI, then reused from the cache and from an explicit checkpoint."""
    cwd = tmp_path_factory.mktemp("dm")
    first = cli(["controller=dm", *SMALL_DM, *RADIAL], cwd)
    second = cli(["controller=dm", *SMALL_DM, *RADIAL], cwd)
    cached = sorted(cwd.glob("runs/cache/dm/dm_*.npz"))
    third = cli(["controller=dm", *SMALL_DM, *RADIAL, f"controller.checkpoint={cached[0]}"], cwd) if cached else None
    summaries = [json.loads(p.read_text()) for p in sorted(cwd.glob("runs/radial/dm/*/summary.json"))]
    return {"cwd": cwd, "runs": (first, second, third), "cached": cached, "summaries": summaries}


def test_dm_trains_caches_and_says_which_file(dm_runs) -> None:
    first, second, third = dm_runs["runs"]
    assert first.returncode == 0, first.stderr[-2000:]
    assert "babbling 3000 iterations" in first.stderr and "cached at" in first.stderr
    assert len(dm_runs["cached"]) == 1
    assert second.returncode == 0 and "weights from cache" in second.stderr
    assert third is not None and third.returncode == 0 and "weights from checkpoint" in third.stderr
    assert not list(dm_runs["cwd"].glob("runs/cache/dm/*.partial.npz"))  # a finished run leaves no partial


def test_dm_reaches_and_reuse_is_exact(dm_runs) -> None:
    summaries = dm_runs["summaries"]
    assert len(summaries) == 3
    assert summaries[0]["success_rate"] == 1.0
    for other in summaries[1:]:  # trained, cached, checkpoint: the same commands bit for bit
        assert other["mean_max_deviation_mm"] == summaries[0]["mean_max_deviation_mm"]
        assert other["iterations"] == summaries[0]["iterations"]


def test_each_run_folder_holds_its_dm_and_is_re_made_from_it(dm_runs) -> None:
    """The folder keeps the checkpoint (hard link or copy) with its SHA-256; the cache can go and the
    run is re-made bit for bit from ``controller.checkpoint=<run>/dm_checkpoint.npz``."""
    import hashlib

    cwd, (cached,) = dm_runs["cwd"], dm_runs["cached"]
    digest = hashlib.sha256(cached.read_bytes()).hexdigest()
    folders = sorted(cwd.glob("runs/radial/dm/*/"))
    for folder, summary in zip(folders, dm_runs["summaries"], strict=True):
        kept = summary["inputs"]["dm_checkpoint.npz"]
        assert kept["sha256"] == digest == hashlib.sha256((folder / "dm_checkpoint.npz").read_bytes()).hexdigest()
        assert kept["bytes"] == cached.stat().st_size
    first = folders[0] / "dm_checkpoint.npz"
    moved = cached.with_suffix(".moved")
    cached.rename(moved)  # the cache is gone: only the run folder has the map
    try:
        again = cli(["controller=dm", *SMALL_DM, *RADIAL, f"controller.checkpoint={first}"], cwd)
    finally:
        moved.rename(cached)
    assert again.returncode == 0, again.stderr[-2000:]
    newest = max(cwd.glob("runs/radial/dm/*/summary.json"), key=lambda p: p.parent.name)
    remade = json.loads(newest.read_text())
    assert remade["mean_max_deviation_mm"] == dm_runs["summaries"][0]["mean_max_deviation_mm"]
    assert remade["iterations"] == dm_runs["summaries"][0]["iterations"]


def test_cli_log_holds_the_lines_the_console_showed(dm_runs) -> None:
    """Hydra's job logging: the results (stdout) and the status lines (stderr) are also in cli.log, and a
    status line written while the babbling bar runs is a line of its own, not text inside the bar."""
    first = dm_runs["runs"][0]
    folder = sorted(dm_runs["cwd"].glob("runs/radial/dm/*/"))[0]
    logged = (folder / "cli.log").read_text()
    shown = [line for line in first.stdout.splitlines() if line.strip()]
    status = [line for line in first.stderr.replace("\r", "\n").splitlines() if line.startswith("DM: ")]
    assert shown and len(status) == 2  # "no trained map … babbling", "trained map cached at …"
    for line in [*shown, *status]:
        assert line in logged, line
    assert "babbling 3000 iterations" in status[0] and "cached at" in status[1]


def test_mismatched_checkpoint_is_refused_in_one_line(dm_runs) -> None:
    p = cli(["controller=dm", *RADIAL, "controller.coding.input_code.directions=10",
             "controller.network.populations.input.assembly_size=420",
             f"controller.checkpoint={dm_runs['cached'][0]}"], dm_runs["cwd"])
    lines = [line for line in p.stderr.splitlines() if line.strip()]
    assert p.returncode == 2
    assert len(lines) == 1 and "controller.checkpoint" in lines[0] and "n_neurons" in lines[0], p.stderr


def test_the_smith_loop_lowers_the_deviation_under_camera_delay(make_cfg, dm_runs, tmp_path) -> None:
    """DM + CB against the DM alone. This is the Smith loop's doing (its integral feedback on e_pred): it
    would pass with a cerebellum that never learns. What the learning adds is tested against an
    untrained cerebellum on held-out targets (test_cerebellum_learning.py)."""
    cache = dm_runs["cwd"] / "runs" / "cache" / "dm"
    common = [*DELAYED, "controller.smith.learning=true"]
    dm_part = [f"controller.dm.{o.split('.', 1)[1]}" for o in SMALL_DM] + [f"controller.dm.cache_dir={cache}"]
    # the DM alone is the one inside dm_cb: the paper's (controller=dm_paper)
    alone = run_experiment(make_cfg("controller=dm_paper", *DELAYED, *SMALL_DM, f"controller.cache_dir={cache}"),
                           tmp_path / "alone")
    with_cb = run_experiment(make_cfg("controller=dm_cb", *common, *dm_part), tmp_path / "with_cb")
    # the summaries say which map ran (dm and dm_paper share the controller name dm)
    assert alone["dm_network"] == with_cb["dm_network"] == "differential_map"
    assert dm_runs["summaries"][0]["dm_network"] == "dm_conjunctive" and with_cb["engine_threads"] == {"dm": 1, "cb": 1}
    assert with_cb["success_rate"] == 1.0
    assert with_cb["mean_max_deviation_mm"] < 0.5 * alone["mean_max_deviation_mm"], (alone, with_cb)
    assert with_cb["mean_reach_time_s"] < alone["mean_reach_time_s"]


def test_dm_babbling_job_grades_and_saves(make_cfg, tmp_path) -> None:
    summary = run_experiment(
        make_cfg("experiment=dm_babbling", "controller.babbling.iterations=400",
                 "controller.babbling.checkpoint_every=200",
                 "babbling_job.grade_at=[200,400]", "babbling_job.grid=3", "babbling_job.directions=4",
                 f"controller.cache_dir={tmp_path / 'cache'}"),
        tmp_path / "babble",
    )
    assert [g["iteration"] for g in summary["grades"]] == [200, 400]
    assert summary["final_grade"]["direction_error_mean_deg"] == summary["grades"][-1]["direction_error_mean_deg"]
    for name in ("dm_checkpoint.npz", "summary.json", "dm_grade.png", "dm_learning.png", "config.yaml"):
        assert (tmp_path / "babble" / name).is_file(), name
    with np.load(tmp_path / "babble" / "dm_checkpoint.npz", allow_pickle=False) as data:
        assert int(data["iteration"]) == 400
    assert Path(summary["cache"]).is_file()


def test_sweep_of_a_spiking_controller_with_joblib(dm_runs) -> None:
    # joblib workers never import the CLI's plugin list: the registry must load the spiking controllers itself
    p = cli(["-m", "controller=dm", *SMALL_DM, *RADIAL, "task.n_targets=1", "task.repetitions=1",
             "robot.camera.delay_periods=0,1", "hydra/launcher=joblib"], dm_runs["cwd"])
    assert p.returncode == 0, p.stderr[-2000:]
    summaries = [json.loads(f.read_text()) for f in dm_runs["cwd"].glob("runs/multirun/*/*/summary.json")]
    assert sorted(s["camera_delay"] for s in summaries) == [0, 1]
    assert all(s["controller"] == "dm" for s in summaries)


def test_dm_cb_is_reproducible_bit_for_bit(make_cfg, dm_runs, tmp_path) -> None:
    cache = dm_runs["cwd"] / "runs" / "cache" / "dm"
    dm_part = [f"controller.dm.{o.split('.', 1)[1]}" for o in SMALL_DM] + [f"controller.dm.cache_dir={cache}"]
    config = make_cfg("controller=dm_cb", *DELAYED, "task.n_targets=1", *dm_part)
    first = run_experiment(config, tmp_path / "a")
    second = run_experiment(config, tmp_path / "b")
    for key in ("iterations", "mean_max_deviation_mm", "mean_reach_time_s"):
        assert first[key] == second[key], key
    from cerebellum_lab.recording import read_run

    a, b = (read_run(tmp_path / n / "log.mcap") for n in ("a", "b"))
    assert np.array_equal(a["/cerebellum/dcn_spikes"]["neurons"], b["/cerebellum/dcn_spikes"]["neurons"])
    assert np.array_equal(a["/controller/internals"]["x_dot_cereb"], b["/controller/internals"]["x_dot_cereb"])
