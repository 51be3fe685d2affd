"""The cerebellum-lab console script end to end (subprocess), its error lines, and sweeps with both launchers."""

import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

EXE = shutil.which("cerebellum-lab", path=str(Path(sys.executable).parent)) or "cerebellum-lab"
TINY = ["task=radial", "task.repetitions=1", "task.n_targets=2", "figures=false", "progress=false"]


def cli(args, cwd, timeout=120):
    env = {k: v for k, v in os.environ.items() if k != "HYDRA_FULL_ERROR"}
    return subprocess.run([EXE, *args], cwd=cwd, capture_output=True, text=True, timeout=timeout, env=env)


def test_single_run_writes_one_run_folder(tmp_path):
    p = cli([*TINY, "controller=jacobian", "robot.camera.delay_periods=3", "seed=1"], tmp_path)
    assert p.returncode == 0, p.stderr
    runs = list((tmp_path / "runs" / "radial" / "jacobian").iterdir())
    assert len(runs) == 1
    run = runs[0]
    assert {"config.yaml", "summary.json", "log.mcap"} <= {f.name for f in run.iterdir()}
    s = json.loads((run / "summary.json").read_text())
    assert (s["task"], s["controller"], s["seed"], s["camera_delay"]) == ("radial", "jacobian", 1, 3)
    for key in ("reaches", "mean_max_deviation_mm", "mean_reach_time_s", "success_rate"):
        assert key in s
    needed = {"max_deviation_mm", "reach_time_s", "reached", "start", "target", "t_start", "t_end"}
    assert needed <= set(s["reaches"][0])
    assert "Run folder" in p.stdout and str(run.name) in p.stdout
    from cerebellum_lab.recording import read_run

    log = read_run(run / "log.mcap")
    for topic in ("/joint_states", "/ee/true", "/ee/camera", "/target", "/velocity/reference", "/velocity/command",
                  "/controller/internals"):
        assert topic in log, topic
    assert log["/ee/true"]["t"][-1] == pytest.approx(s["reaches"][-1]["t_end"] - 0.08, abs=0.09)


@pytest.mark.parametrize(
    ("args", "needle"),
    [
        (["task=foo"], "task=foo"),
        (["robot.camera.delay_periods=-1"], "robot.camera.delay_periods"),
        (["task.center=[0.9,0.9]"], "task.center"),
        (["task.repetitons=2"], "task.repetitons"),
        (["controller=nope"], "controller=nope"),
        (["seed=1.5"], "seed=1.5: must be an integer"),  # not silently seed 1
        (["seed=abc"], "seed=abc: must be an integer"),
        (["task.speed=inf"], "task.speed=inf: must be a finite number"),
        (["task=contour", "task.timeout_s=nan"], "task.timeout_s=nan"),
    ],
)
def test_bad_config_fails_with_one_clear_line(tmp_path, args, needle):
    p = cli([*args, "figures=false", "progress=false"], tmp_path)
    assert p.returncode != 0
    lines = [ln for ln in p.stderr.splitlines() if ln.strip()]
    assert len(lines) == 1, p.stderr
    assert needle in lines[0] and "Traceback" not in p.stderr
    assert not list(tmp_path.glob("runs/**/summary.json"))


def _sweep(tmp_path, launcher_args):
    p = cli(["-m", "seed=0,1", *launcher_args, *TINY], tmp_path, timeout=180)
    assert p.returncode == 0, p.stderr[-2000:]
    summaries = sorted(tmp_path.glob("runs/multirun/*/*/summary.json"))
    assert len(summaries) == 2
    seeds = sorted(json.loads(f.read_text())["seed"] for f in summaries)
    assert seeds == [0, 1]
    assert len({f.parent for f in summaries}) == 2


def test_sweep_with_joblib(tmp_path):
    _sweep(tmp_path, ["hydra/launcher=joblib", "hydra.launcher.n_jobs=2"])


def test_sweep_with_submitit_local(tmp_path):
    _sweep(tmp_path, ["hydra/launcher=submitit_local"])


def test_figure_is_rendered_into_the_run_folder(tmp_path):
    pytest.importorskip("cerebellum_lab.analysis.figures")
    p = cli(["task=contour", "task.n_points=8", "figures=true", "progress=false"], tmp_path)
    assert p.returncode == 0, p.stderr
    assert len(list(tmp_path.glob("runs/contour/jacobian/*/contour.png"))) == 1


def test_python_dash_m_is_the_command(tmp_path):
    import subprocess
    import sys

    done = subprocess.run([sys.executable, "-m", "cerebellum_lab", "seed=abc"], cwd=tmp_path, capture_output=True,
                          text=True, timeout=120)
    assert done.returncode == 2
    assert done.stderr.strip() == "cerebellum-lab: error: seed=abc: must be an integer ≥ 0"
    assert not any(tmp_path.iterdir())
