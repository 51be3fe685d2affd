"""A run kept without its log (``log_mcap=false``) still draws its figure, from the path the loop kept.

The figure reads one topic, ``/ee/true``; the loop keeps the same samples it logs there, so the path a
run passes to the figure is the path its log would hold (checked against a logged run of the same config).
"""

import numpy as np

from cerebellum_lab.analysis.figures import plot_run
from cerebellum_lab.closed_loop.phase import run_phase
from cerebellum_lab.jobs.run_figure import logged_path
from cerebellum_lab.jobs.runner import run_experiment
from cerebellum_lab.recording import read_run

SHORT = ("controller=jacobian", "task=radial", "task.n_targets=2", "task.repetitions=1", "robot.camera.delay_periods=2")


def test_the_kept_path_is_the_logged_one(make_cfg, tmp_path):
    _, result, _ = run_phase(make_cfg(*SHORT), tmp_path / "run")
    logged = read_run(tmp_path / "run" / "log.mcap", topics=("/ee/true",))["/ee/true"]
    kept = logged_path(result)["/ee/true"]
    assert len(kept["t"]) == len(logged["t"]) > 100
    assert np.allclose(kept["t"], logged["t"], rtol=0, atol=1e-9)  # the log stores nanoseconds
    assert np.allclose(kept["xy"], logged["xy"], rtol=0, atol=1e-12)  # world points mapped back to the plane
    # and the figure drawn from either is the same, byte for byte
    run = tmp_path / "run"
    from_memory = plot_run(run, logged_path(result)).read_bytes()
    assert plot_run(run).read_bytes() == from_memory


def test_figures_without_a_log(make_cfg, tmp_path):
    summary = run_experiment(make_cfg(*SHORT, "log_mcap=false", "figures=true"), tmp_path / "run")
    assert len(summary["reaches"]) == 2 and summary["success_rate"] == 1.0
    assert not (tmp_path / "run" / "log.mcap").exists()
    png = (tmp_path / "run" / "radial.png").read_bytes()
    assert png.startswith(b"\x89PNG") and len(png) > 10_000
