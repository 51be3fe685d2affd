"""Fault tests: kills, interrupts and simultaneous starts never cost the data already made.

- SIGKILL mid-run: the MCAP log written so far is readable (the recorder flushes every second).
- SIGINT during babbling: the run stops at the next iteration, writes its checkpoint, says where in
  one line and exits 130; resuming from that checkpoint ends with the same checkpoint, bit for bit,
  as a run that was never interrupted.
- SIGTERM during a closed-loop run: exit 143, a summary marked ``interrupted``, a finished MCAP.
- Two runs started at once get two folders; many processes claiming one name get distinct folders; two
  runs into one explicit folder at once: one runs, the other is refused before Hydra writes there.
- A killed joblib sweep: its workers stop their jobs at the next safe point and exit.
"""

from __future__ import annotations

import json
import multiprocessing
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

from cerebellum_lab.recording import read_run
from cerebellum_lab.recording.mcap_reader import is_complete
from cerebellum_lab.runtime.run_folder import claim_run_folder

BIN = Path(sys.executable).parent
QUIET = {**os.environ, "HYDRA_FULL_ERROR": "1", "PYTHONWARNINGS": "ignore"}


def _start(args: list[str], cwd: Path) -> subprocess.Popen:
    return subprocess.Popen([str(BIN / "cerebellum-lab"), *args], cwd=cwd, stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True, env=QUIET)


def _wait_for(pattern: str, cwd: Path, process: subprocess.Popen, timeout: float = 120.0,
              min_size: int = 1) -> Path:
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        found = [p for p in cwd.glob(pattern) if p.stat().st_size >= min_size]
        if found:
            return found[0]
        assert process.poll() is None, process.communicate()
        time.sleep(0.05)
    process.kill()
    raise AssertionError(f"{pattern} never appeared")


def test_sigkill_mid_run_leaves_a_readable_mcap(tmp_path):
    run = _start(["task.repetitions=4", "progress=false", "figures=false"], tmp_path)
    log = _wait_for("runs/radial/jacobian/*/log.mcap", tmp_path, run, min_size=20_000)
    time.sleep(1.5)  # at least one more flush
    run.send_signal(signal.SIGKILL)
    run.wait(timeout=30)
    assert run.returncode == -signal.SIGKILL
    assert not is_complete(log)
    topics = read_run(log)
    t = topics["/ee/true"]["t"]
    assert t.size > 10 and np.all(np.diff(t) > 0)
    assert topics["/ee/true"]["xyz"].shape == (t.size, 3)


def test_sigterm_keeps_a_summary_marked_interrupted_and_a_finished_log(tmp_path):
    run = _start(["task.repetitions=4", "progress=false", "figures=false"], tmp_path)
    log = _wait_for("runs/radial/jacobian/*/log.mcap", tmp_path, run, min_size=20_000)
    run.send_signal(signal.SIGTERM)
    _, err = run.communicate(timeout=60)
    assert run.returncode == 143, err
    lines = [line for line in err.splitlines() if line.strip()]
    assert lines[-1].startswith("cerebellum-lab: interrupted by SIGTERM") and str(log.parent) in lines[-1]
    summary = json.loads((log.parent / "summary.json").read_text())
    assert summary["interrupted"] == "SIGTERM"
    assert 0 < summary["iterations"] < 8 * 4 * 260
    assert is_complete(log)


BABBLING = ["experiment=dm_babbling", "controller.babbling.iterations=6000", "controller.babbling.checkpoint_every=500",
            "babbling_job.grade_at=[]", "progress=false", "controller.cache_dir=cache"]


def _checkpoint_arrays(path: Path) -> dict[str, np.ndarray]:
    with np.load(path, allow_pickle=False) as data:
        return {k: data[k] for k in data.files}


def test_sigint_during_babbling_then_resume_equals_an_uninterrupted_run(tmp_path):
    whole = subprocess.run([str(BIN / "cerebellum-lab"), *BABBLING, "hydra.run.dir=whole"], cwd=tmp_path,
                           capture_output=True, text=True, env=QUIET, timeout=600)
    assert whole.returncode == 0, whole.stderr[-2000:]

    cut = _start([*BABBLING, "hydra.run.dir=cut"], tmp_path)
    _wait_for("cut/dm_checkpoint.npz", tmp_path, cut)  # the first periodic checkpoint: babbling is under way
    cut.send_signal(signal.SIGINT)
    _, err = cut.communicate(timeout=120)
    assert cut.returncode == 130, err[-2000:]
    line = [x for x in err.splitlines() if x.strip()][-1]
    assert line.startswith("cerebellum-lab: interrupted by SIGINT") and "babbling_job.resume=" in line
    assert "Traceback" not in err
    summary = json.loads((tmp_path / "cut" / "summary.json").read_text())
    stopped_at = summary["iterations"]
    assert summary["interrupted"] == "SIGINT" and 500 <= stopped_at < 6000
    assert int(_checkpoint_arrays(tmp_path / "cut" / "dm_checkpoint.npz")["iteration"]) == stopped_at

    resumed = subprocess.run([str(BIN / "cerebellum-lab"), *BABBLING, "hydra.run.dir=resumed",
                              f"babbling_job.resume={tmp_path / 'cut' / 'dm_checkpoint.npz'}"],
                             cwd=tmp_path, capture_output=True, text=True, env=QUIET, timeout=600)
    assert resumed.returncode == 0, resumed.stderr[-2000:]
    a = _checkpoint_arrays(tmp_path / "whole" / "dm_checkpoint.npz")
    b = _checkpoint_arrays(tmp_path / "resumed" / "dm_checkpoint.npz")
    assert sorted(a) == sorted(b)
    for key in a:
        assert a[key].dtype == b[key].dtype and a[key].tobytes() == b[key].tobytes(), key


def test_two_runs_started_at_once_get_two_folders(tmp_path):
    runs = [subprocess.Popen([str(BIN / "cerebellum-lab-network"), "iterations=2", "progress=false", f"seed={s}"],
                             cwd=tmp_path, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=QUIET)
            for s in (0, 1)]
    for run in runs:
        _, err = run.communicate(timeout=300)
        assert run.returncode == 0, err[-2000:]
    summaries = sorted(tmp_path.glob("runs/network/cerebellum/*/summary.json"))
    assert len(summaries) == 2
    assert sorted(json.loads(p.read_text())["seed"] for p in summaries) == [0, 1]


def _claim(args: tuple[str, int]) -> str:
    path, _ = args
    return str(claim_run_folder(path))


def test_many_processes_claiming_one_name_get_distinct_folders(tmp_path):
    name = str(tmp_path / "runs" / "same-instant")
    with multiprocessing.get_context("spawn").Pool(4) as pool:
        folders = pool.map(_claim, [(name, k) for k in range(16)])
    assert len(set(folders)) == 16
    assert all(Path(f).is_dir() and not any(Path(f).iterdir()) for f in folders)


def test_an_explicit_run_folder_is_used_as_given_and_never_reused(tmp_path):
    first = subprocess.run([str(BIN / "cerebellum-lab-network"), "iterations=1", "progress=false",
                            "hydra.run.dir=mine/run"], cwd=tmp_path, capture_output=True, text=True, env=QUIET,
                           timeout=300)
    assert first.returncode == 0, first.stderr[-2000:]
    summary = tmp_path / "mine" / "run" / "summary.json"
    before = summary.read_bytes()
    again = subprocess.run([str(BIN / "cerebellum-lab-network"), "iterations=3", "progress=false",
                            "hydra.run.dir=mine/run"], cwd=tmp_path, capture_output=True, text=True, env=QUIET,
                           timeout=300)
    assert again.returncode == 2 and "hydra.run.dir" in again.stderr
    assert summary.read_bytes() == before


def _claim_explicit(path: str) -> str:
    from cerebellum_lab.errors import ConfigError

    try:
        return str(claim_run_folder(path, explicit=True))
    except ConfigError as refused:
        return f"refused: {refused}"


def test_many_processes_claiming_one_explicit_folder_at_once_leave_it_to_one(tmp_path):
    """Two runs into the same (empty or new) hydra.run.dir at once both passed the "new or empty" check, and
    the winner's folder ended up with the loser's .hydra/config.yaml. Now one claims it, the rest are refused."""
    for folder in (tmp_path / "made_by_the_user", tmp_path / "new" / "run"):
        if folder.name == "made_by_the_user":
            folder.mkdir()
        with multiprocessing.get_context("spawn").Pool(4) as pool:
            results = pool.map(_claim_explicit, [str(folder)] * 12)
        assert results.count(str(folder)) == 1, results
        refused = [r for r in results if r != str(folder)]
        assert len(refused) == 11 and all("hydra.run.dir" in r and ("taken" in r or "already holds" in r)
                                          for r in refused), refused


def test_two_runs_into_one_explicit_folder_at_once_one_runs_and_one_is_refused(tmp_path):
    runs = [subprocess.Popen([str(BIN / "cerebellum-lab-network"), "iterations=2", "progress=false", f"seed={s}",
                              "hydra.run.dir=shared"], cwd=tmp_path, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                             text=True, env=QUIET) for s in (0, 1)]
    outcomes = [(run.wait(timeout=300), run.communicate()[1]) for run in runs]
    assert sorted(code for code, _ in outcomes) == [0, 2], outcomes
    winner = next(k for k, (code, _) in enumerate(outcomes) if code == 0)
    loser_err = outcomes[1 - winner][1].strip().splitlines()
    assert len(loser_err) == 1 and "hydra.run.dir" in loser_err[0]
    overrides = (tmp_path / "shared" / ".hydra" / "overrides.yaml").read_text()
    assert f"seed={winner}" in overrides and f"seed={1 - winner}" not in overrides
    assert json.loads((tmp_path / "shared" / "summary.json").read_text())["seed"] == winner


def _children(pid: int) -> list[int]:
    """The processes whose parent is ``pid`` (from /proc)."""
    found = []
    for stat in Path("/proc").glob("[0-9]*/stat"):
        try:
            fields = stat.read_text().rsplit(")", 1)[1].split()
        except OSError:
            continue
        if int(fields[1]) == pid:
            found.append(int(stat.parent.name))
    return found


def _alive(pid: int) -> bool:
    try:
        state = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0]
    except OSError:
        return False
    return state != "Z"


def test_killing_a_joblib_sweep_stops_its_workers_and_keeps_their_jobs(tmp_path):
    """The workers of a killed sweep used to run their jobs to the end, unwatched. Now each stops at its next
    safe point (its summary says interrupted) and its process ends."""
    sweep = _start(["-m", "hydra/launcher=joblib", "hydra.launcher.n_jobs=2", "controller=jacobian",
                    "task.repetitions=200", "seed=0,1", "hydra.sweep.dir=sweep", "progress=false", "figures=false"],
                   tmp_path)
    for job in ("0_radial_jacobian_seed0", "1_radial_jacobian_seed1"):
        _wait_for(f"sweep/{job}/log.mcap", tmp_path, sweep, min_size=20_000)
    workers = [pid for pid in _children(sweep.pid) if "LokyProcess" in Path(f"/proc/{pid}/cmdline").read_text()]
    assert workers
    sweep.kill()
    sweep.communicate(timeout=30)
    deadline = time.monotonic() + 60
    while any(_alive(pid) for pid in workers) and time.monotonic() < deadline:
        time.sleep(0.2)
    assert not any(_alive(pid) for pid in workers)
    for summary in sorted(tmp_path.glob("sweep/*/summary.json")):
        assert json.loads(summary.read_text())["interrupted"] == "SIGTERM", summary
    assert len(list(tmp_path.glob("sweep/*/summary.json"))) == 2


def test_files_get_the_users_umask(tmp_path):
    done = subprocess.run([str(BIN / "cerebellum-lab-network"), "iterations=1", "progress=false",
                           "hydra.run.dir=run"], cwd=tmp_path, capture_output=True, text=True, env=QUIET, timeout=300,
                          preexec_fn=lambda: os.umask(0o027))
    assert done.returncode == 0, done.stderr[-2000:]
    for name in ("summary.json", "config.yaml", "spikes.npz"):
        assert (tmp_path / "run" / name).stat().st_mode & 0o777 == 0o640, name
    provenance = json.loads((tmp_path / "run" / "summary.json").read_text())["provenance"]
    assert set(provenance) == {"version", "git_commit", "dirty", "python", "packages", "machine", "command", "started"}
    assert provenance["command"] == "cerebellum-lab-network iterations=1 progress=false hydra.run.dir=run"
    assert set(provenance["packages"]) == {"numpy", "numba", "pin", "hydra-core", "mcap"}
