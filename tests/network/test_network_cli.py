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
