"""cerebellum-lab-network: the paper's cerebellum from YAML, its firing rates, and bad input in one line."""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

EXE = shutil.which("cerebellum-lab-network", path=str(Path(sys.executable).parent)) or "cerebellum-lab-network"


def run(args: list[str], cwd: Path) -> subprocess.CompletedProcess:
    env = {k: v for k, v in os.environ.items() if k != "HYDRA_FULL_ERROR"}
    return subprocess.run([EXE, *args], cwd=cwd, capture_output=True, text=True, timeout=180, env=env)


def test_prints_rates_per_population_and_writes_the_run(tmp_path) -> None:
    p = run(["iterations=5", "progress=false"], tmp_path)
    assert p.returncode == 0, p.stderr
    for population in ("MF", "GC", "PC", "IO", "DCN"):
        assert any(line.split()[:1] == [population] for line in p.stdout.splitlines()), p.stdout
    (folder,) = tmp_path.glob("runs/network/cerebellum/*")
    summary = json.loads((folder / "summary.json").read_text())
    assert summary["network"]["populations"] == {"MF": 120, "GC": 1000, "PC": 32, "IO": 32, "DCN": 16}
    assert summary["rates_hz"]["MF"] > 0 and summary["rates_hz"]["DCN"] > 0  # driven MF; pacemaking DCN
    assert (folder / "config.yaml").is_file() and (folder / "spikes.npz").is_file()


def test_same_seed_same_spikes(tmp_path) -> None:
    import numpy as np

    for name in ("a", "b"):
        (tmp_path / name).mkdir()
        assert run(["iterations=3", "progress=false", "seed=4"], tmp_path / name).returncode == 0
    spikes = [np.load(next((tmp_path / n).glob("runs/network/cerebellum/*/spikes.npz"))) for n in ("a", "b")]
    assert np.array_equal(spikes[0]["steps"], spikes[1]["steps"])
    assert np.array_equal(spikes[0]["neurons"], spikes[1]["neurons"])


def test_bad_input_is_one_line_and_exit_2(tmp_path) -> None:
    cases = {
        "network.projections.GC_PC.connector.p=1.5": "network.projections.GC_PC.connector.p",
        "network.projections.MF_GC.pre=XX": "unknown population",
        "network.populations.MF.sise=3": "sise",
        "network=cerebelum": "cerebelum",
        "stimulus.forced_rate.IO.p_active=2": "stimulus.forced_rate.IO.p_active",
    }
    for override, needle in cases.items():
        p = run([override, "iterations=2", "progress=false"], tmp_path)
        lines = [line for line in p.stderr.splitlines() if line.strip()]
        assert p.returncode == 2, (override, p.stderr)
        assert len(lines) == 1 and needle in lines[0] and "Traceback" not in p.stderr, (override, p.stderr)
    assert not list(tmp_path.glob("runs/**/summary.json"))


def test_threads_are_chosen_recorded_and_shared_in_sweeps(tmp_path) -> None:
    """A run records its thread count; ``engine.threads=2`` gives the spikes of 1 thread; a sweep job
    gets ``engine.cores: 1`` (its jobs share the machine) in the config it writes."""
    import numpy as np
    from omegaconf import OmegaConf

    spikes = {}
    for threads in ("1", str(min(2, os.cpu_count() or 1))):
        folder = tmp_path / f"t{threads}"
        folder.mkdir()
        p = run(["iterations=3", "progress=false", f"engine.threads={threads}"], folder)
        assert p.returncode == 0, p.stderr
        (run_dir,) = folder.glob("runs/network/cerebellum/*")
        summary = json.loads((run_dir / "summary.json").read_text())
        assert summary["engine_threads"] == int(threads)
        assert f"on {threads} thread(s)" in p.stdout
        assert summary["wall_s_per_simulated_s"] > 0 and summary["wall_s_after_first_iteration"] < summary["wall_s"]
        spikes[threads] = np.load(run_dir / "spikes.npz")["neurons"]
    assert all(np.array_equal(spikes["1"], s) for s in spikes.values()) and spikes["1"].size > 0
    # auto_min_neurons=1: auto would thread this network, so its 1 thread comes from the sweep's cores
    p = run(["-m", "seed=0", "iterations=2", "progress=false", "engine.auto_min_neurons=1"], tmp_path / "t1")
    assert p.returncode == 0, p.stderr
    (config,) = (tmp_path / "t1").glob("runs/multirun/network/*/0/config.yaml")
    assert OmegaConf.load(config).engine.cores == 1
    (summary,) = (tmp_path / "t1").glob("runs/multirun/network/*/0/summary.json")
    assert json.loads(summary.read_text())["engine_threads"] == 1  # auto, 1 core: one thread
