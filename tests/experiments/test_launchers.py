"""The same sweep gives the same spikes and metrics, bit for bit, under Hydra's basic, joblib (2 parallel
workers), submitit_local and ray (a local Ray instance the launcher starts itself) launchers.

Each job seeds every generator from (seed, object name), and the engine's kernels are compiled per
process without Numba's on-disk cache (``cache=True`` races between parallel jobs writing the same
index), so a launcher can change where and when a job runs, never what it computes."""

from __future__ import annotations

import json
import os
import shutil
import signal
import subprocess
import sys
import tempfile
import time
from collections.abc import Iterator
from contextlib import contextmanager, suppress
from pathlib import Path

import numpy as np
import pytest

LAUNCHERS = {"basic": [], "joblib": ["hydra/launcher=joblib", "hydra.launcher.n_jobs=2"],
             "submitit_local": ["hydra/launcher=submitit_local"], "ray": ["hydra/launcher=ray"]}


def _sweep(tmp_path: Path, launcher: list[str]) -> dict[int, dict]:
    env = {k: v for k, v in os.environ.items() if k != "HYDRA_FULL_ERROR"}
    exe = str(Path(sys.executable).parent / "cerebellum-lab-network")
    p = subprocess.run([exe, "-m", "seed=0,1", "iterations=4", "progress=false", *launcher], cwd=tmp_path,
                       capture_output=True, text=True, timeout=300, env=env)
    assert p.returncode == 0, p.stderr[-2000:]
    jobs = {}
    for summary_path in tmp_path.glob("runs/**/summary.json"):
        summary = json.loads(summary_path.read_text())
        with np.load(summary_path.parent / "spikes.npz", allow_pickle=False) as spikes:
            jobs[summary["seed"]] = {"rates": summary["rates_hz"], "weights": summary["weights"],
                                     "steps": spikes["steps"].copy(), "neurons": spikes["neurons"].copy()}
    assert sorted(jobs) == [0, 1]
    return jobs


@pytest.fixture(scope="module")
def sweeps(tmp_path_factory: pytest.TempPathFactory) -> dict[str, dict[int, dict]]:
    return {name: _sweep(tmp_path_factory.mktemp(name), args) for name, args in LAUNCHERS.items()}


@pytest.mark.parametrize("launcher", ["joblib", "submitit_local", "ray"])
def test_a_launcher_changes_nothing_a_job_computes(sweeps: dict[str, dict[int, dict]], launcher: str) -> None:
    for seed in (0, 1):
        ours, basic = sweeps[launcher][seed], sweeps["basic"][seed]
        assert np.array_equal(ours["steps"], basic["steps"]) and np.array_equal(ours["neurons"], basic["neurons"])
        assert ours["rates"] == basic["rates"] and ours["weights"] == basic["weights"]
    assert not np.array_equal(sweeps["basic"][0]["neurons"], sweeps["basic"][1]["neurons"])  # seeds differ


def _free_port() -> int:
    import socket

    with socket.socket() as sock:
        sock.bind(("127.0.0.1", 0))
        return sock.getsockname()[1]


@contextmanager
def _own_ray_head(port: int) -> Iterator[None]:
    """A Ray head node of this test's own, stopped without touching any other Ray on the machine.

    ``ray stop`` would end every Ray process of the user (a cluster someone else started included), so the
    head runs as ``ray start --block`` in a session of its own, with its own temporary folder: that command
    stays in the foreground as the parent of the head's processes, and on SIGTERM it ends exactly those.
    Whatever outlives it (nothing, normally) is found by its session (process group) or by its
    temporary folder, which only this head's processes name on their command lines, and killed."""
    import psutil

    temp_dir = Path(tempfile.mkdtemp(prefix="ray_", dir="/tmp"))  # short: Ray's socket paths have a length limit
    log = (temp_dir.parent / f"{temp_dir.name}.log").open("w")
    head = subprocess.Popen([str(Path(sys.executable).parent / "ray"), "start", "--head", "--block",
                             f"--port={port}", "--num-cpus=2", "--include-dashboard=false", "--disable-usage-stats",
                             f"--temp-dir={temp_dir}"], stdout=log, stderr=subprocess.STDOUT, start_new_session=True)
    try:
        deadline = time.monotonic() + 180
        while not (temp_dir / "ray_current_cluster").is_file():  # written once the head node is up
            assert head.poll() is None, Path(log.name).read_text()[-2000:]
            assert time.monotonic() < deadline, "ray start --head did not come up in 180 s"
            time.sleep(0.5)
        yield
    finally:
        if head.poll() is None:
            head.send_signal(signal.SIGTERM)
            try:
                head.wait(timeout=60)
            except subprocess.TimeoutExpired:
                os.killpg(head.pid, signal.SIGKILL)
                head.wait(timeout=30)
        left = []
        for process in psutil.process_iter(["pid", "cmdline"]):
            try:
                if os.getpgid(process.pid) == head.pid or str(temp_dir) in " ".join(process.info["cmdline"] or ()):
                    left.append(process)
            except (ProcessLookupError, psutil.Error):
                continue
        for process in left:
            with suppress(psutil.Error):
                process.kill()
        log.close()
        shutil.rmtree(temp_dir, ignore_errors=True)
        Path(log.name).unlink(missing_ok=True)


def test_a_running_ray_cluster_given_by_address_runs_the_same_jobs(sweeps, tmp_path: Path) -> None:
    """``hydra/launcher=ray_cluster`` joins a cluster that was started before (``ray start --head``), as on
    a real cluster's head node, and its jobs compute what the basic launcher's compute. The test stops
    only the head it started (_own_ray_head), never another Ray of the machine."""
    port = _free_port()
    with _own_ray_head(port):
        jobs = _sweep(tmp_path, ["hydra/launcher=ray_cluster", f"hydra.launcher.ray.init.address=127.0.0.1:{port}"])
    for seed in (0, 1):
        assert np.array_equal(jobs[seed]["neurons"], sweeps["basic"][seed]["neurons"])
        assert jobs[seed]["weights"] == sweeps["basic"][seed]["weights"]


def test_the_slurm_preset_composes_onto_submitits_slurm_launcher(tmp_path: Path) -> None:
    """No cluster here: the preset must compose to submitit's SlurmLauncher with one CPU per job, and a
    user's sbatch options must reach it."""
    exe = str(Path(sys.executable).parent / "cerebellum-lab")
    p = subprocess.run([exe, "hydra/launcher=slurm", "hydra.launcher.partition=cpu", "--cfg", "hydra"], cwd=tmp_path,
                       capture_output=True, text=True, timeout=120)
    assert p.returncode == 0, p.stderr
    import yaml

    launcher = yaml.safe_load(p.stdout)["hydra"]["launcher"]
    assert launcher["_target_"] == "hydra_plugins.hydra_submitit_launcher.submitit_launcher.SlurmLauncher"
    assert (launcher["cpus_per_task"], launcher["partition"], launcher["max_num_timeout"]) == (1, "cpu", 0)


@pytest.mark.parametrize("launcher", ["submitit_local", "ray"])
def test_every_job_of_a_sweep_outside_the_process_shows_one_result_line(tmp_path: Path, launcher: str) -> None:
    """submitit's jobs printed into .submitit/ files, and Ray de-duplicated lines that differ only in their
    numbers (two seeds' result lines), coloured them and relayed the workers' progress bars."""
    env = {k: v for k, v in os.environ.items() if k not in ("HYDRA_FULL_ERROR", "RAY_DEDUP_LOGS", "RAY_COLOR_PREFIX")}
    exe = str(Path(sys.executable).parent / "cerebellum-lab")
    p = subprocess.run([exe, "-m", "controller=jacobian", "task.n_targets=2", "task.repetitions=1", "seed=0,1,2",
                        "hydra.sweep.dir=sweep", *LAUNCHERS[launcher]], cwd=tmp_path, capture_output=True, text=True,
                       timeout=300, env=env)
    assert p.returncode == 0, p.stderr[-2000:]
    results = [line for line in p.stdout.splitlines() if "radial task with jacobian" in line]
    assert sorted(line.split("(seed ")[1][0] for line in results) == ["0", "1", "2"], p.stdout
    assert all(f"Run folder: {tmp_path / 'sweep'}" in line for line in results)
    assert "\x1b[" not in p.stdout  # no colour codes in a pipe
    assert "goal/s" not in p.stderr + p.stdout  # no worker's progress bar
    if launcher == "ray":
        assert "ray: a local Ray instance keeps its session and logs in /tmp/ray/session_latest" in p.stdout
