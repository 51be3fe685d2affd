"""Paper-style figures from synthetic data and from a synthetic run folder."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
from matplotlib.figure import Figure

from cerebellum_lab.analysis import figures as fg
from cerebellum_lab.errors import FileFormatError
from cerebellum_lab.recording import McapRecorder
from cerebellum_lab.task_measures import contour_error, distance_to_polyline, first_order_filter

MIN_PNG_BYTES = 8_000  # a blank 5x5 in, 150 dpi PNG is ~3 KB; drawn content makes it larger


def _reach(start: np.ndarray, target: np.ndarray, n: int = 40, bow: float = 0.01) -> np.ndarray:
    """A bowed path from start to target (m)."""
    s = np.linspace(0.0, 1.0, n)[:, None]
    d = target - start
    normal = np.array([-d[1], d[0]]) / max(np.linalg.norm(d), 1e-12)
    return start + s * d + bow * np.sin(np.pi * s) * normal


def _star_targets(centre: np.ndarray, r: float = 0.10) -> np.ndarray:
    ang = np.deg2rad(np.arange(8) * 45.0)
    return centre + r * np.c_[np.cos(ang), np.sin(ang)]


def _infinity(n: int = 80, r: float = 0.07, centre: tuple[float, float] = (0.3, 0.1)) -> np.ndarray:
    g = np.linspace(0.0, 2 * np.pi, n, endpoint=False)
    return np.c_[0.5 * r * np.sin(2 * g), r * np.cos(g)] + np.asarray(centre)


def _png_ok(path: Path) -> None:
    assert path.is_file()
    assert path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert path.stat().st_size > MIN_PNG_BYTES


def test_plot_reaches_draws_paths_references_and_overlays(tmp_path: Path) -> None:
    rng = np.random.default_rng(1)
    starts = rng.uniform(0.2, 0.4, size=(5, 2))
    targets = rng.uniform(0.2, 0.4, size=(5, 2))
    without = [_reach(s, g, bow=0.02) for s, g in zip(starts, targets, strict=True)]
    with_cb = [_reach(s, g, bow=0.005) for s, g in zip(starts, targets, strict=True)]
    fig = fg.plot_reaches(without, starts, targets, label="without cerebellum")
    ax = fig.axes[0]
    assert len(ax.lines) == 5 + 5  # 5 dashed references + 5 paths
    fg.plot_reaches(
        with_cb,
        starts,
        targets,
        ax=ax,
        label="with cerebellum",
        color=fg.COLOR_WITH_CB,
        show_reference=False,
        save_to=tmp_path / "reaches.png",
    )
    assert len(ax.lines) == 15
    assert [ln.get_linestyle() for ln in ax.lines].count("--") == 5
    # paths are drawn in mm
    np.testing.assert_allclose(ax.lines[5].get_xydata(), without[0] * 1000.0)
    assert ax.get_xlabel() == "x [mm]" and ax.get_ylabel() == "y [mm]"
    assert ax.get_aspect() == 1.0
    legend = [t.get_text() for t in ax.get_legend().get_texts()]
    assert {"without cerebellum", "with cerebellum", "straight path", "target"} <= set(legend)
    assert len(legend) == len(set(legend))  # each entry once, even after overlaying
    colors = {ln.get_color() for ln in ax.lines[5:10]}, {ln.get_color() for ln in ax.lines[10:]}
    assert colors == ({fg.COLOR_WITHOUT_CB}, {fg.COLOR_WITH_CB})
    _png_ok(tmp_path / "reaches.png")


def test_compare_reaches_and_mismatched_inputs(tmp_path: Path) -> None:
    starts = np.zeros((3, 2))
    targets = np.array([[0.1, 0.0], [0.0, 0.1], [-0.1, 0.0]])
    paths = [_reach(s, g) for s, g in zip(starts, targets, strict=True)]
    fig = fg.compare_reaches({"without": paths, "with": paths}, starts, targets, save_to=tmp_path / "c.png")
    assert len(fig.axes[0].lines) == 3 + 2 * 3
    _png_ok(tmp_path / "c.png")
    with pytest.raises(ValueError):
        fg.plot_reaches(paths[:2], starts, targets)


def test_plot_star_and_series(tmp_path: Path) -> None:
    centre = np.array([0.3, 0.1])
    targets = _star_targets(centre)
    paths = [_reach(centre, g) for g in targets]
    fig = fg.plot_star(paths, centre, targets, save_to=tmp_path / "star.png")
    ax = fig.axes[0]
    assert len(ax.lines) == 16
    # 8 reference lines, all from the centre (in mm)
    for ln in ax.lines[:8]:
        np.testing.assert_allclose(ln.get_xydata()[0], centre * 1000.0)
    _png_ok(tmp_path / "star.png")
    fig = fg.plot_star_series(
        {"0 repetitions": paths, "4": paths, "8": paths}, centre, targets, save_to=tmp_path / "series.png"
    )
    assert len(fig.axes) == 3 and all(len(a.lines) == 16 for a in fig.axes)
    _png_ok(tmp_path / "series.png")


def test_plot_contour_and_error_over_time(tmp_path: Path) -> None:
    contour = _infinity()
    t = np.linspace(0, 2 * np.pi, 400)
    path = np.c_[0.5 * 0.072 * np.sin(2 * t), 0.072 * np.cos(t)] + [0.3, 0.1]
    fig = fg.plot_contour(path, contour, save_to=tmp_path / "contour.png")
    ax = fig.axes[0]
    assert len(ax.lines) == 2  # closed contour + path
    ref = ax.lines[0].get_xydata()
    assert len(ref) == 81 and np.allclose(ref[0], ref[-1])  # closed
    _png_ok(tmp_path / "contour.png")

    err = contour_error(path, [0.3, 0.1], 0.07) * 1000.0
    assert err.min() >= 0.0 and err.max() < 3.0  # the path runs 2 mm outside at most
    fig = fg.plot_error_over_time(np.linspace(0, 46, 400), err, label="without cerebellum", color=fg.COLOR_WITHOUT_CB)
    fg.plot_error_over_time(
        np.linspace(0, 33, 400),
        err / 3,
        label="with cerebellum",
        ax=fig.axes[0],
        color=fg.COLOR_WITH_CB,
        smooth_tau_s=1.0,
        save_to=tmp_path / "err.png",
    )
    ax = fig.axes[0]
    assert len(ax.lines) == 2
    assert ax.get_ylabel() == "error e [mm]" and ax.get_xlabel() == "time [s]"
    assert [t.get_text() for t in ax.get_legend().get_texts()] == ["without cerebellum", "with cerebellum"]
    _png_ok(tmp_path / "err.png")


def test_distance_and_filter_are_right() -> None:
    square = np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0], [0.0, 0.0]])  # closed
    d = distance_to_polyline(np.array([[0.5, 0.5], [0.5, -1.0], [-0.5, 0.5], [2.0, 2.0]]), square)
    np.testing.assert_allclose(d, [0.5, 1.0, 0.5, np.sqrt(2.0)])
    t = np.arange(0, 10, 0.01)
    y = first_order_filter(np.ones_like(t) * (t > 0), 1.0, t=t)
    assert abs(y[np.searchsorted(t, 1.0)] - (1 - np.exp(-1.0))) < 0.01


def test_plot_raster_with_groups(tmp_path: Path) -> None:
    rng = np.random.default_rng(2)
    steps = rng.integers(0, 80, 600)
    neurons = rng.integers(0, 200, 600)
    groups = {"DCN x+": (0, 50), "DCN x-": (50, 100), "DCN y+": (100, 150), "DCN y-": (150, 200)}
    fig = fg.plot_raster(steps, neurons, groups=groups, save_to=tmp_path / "raster.png")
    ax = fig.axes[0]
    spikes = ax.lines[0]
    np.testing.assert_array_equal(spikes.get_xdata(), steps.astype(float))
    np.testing.assert_array_equal(spikes.get_ydata(), neurons)
    assert len(ax.lines) == 1 + 2 * len(groups)  # spikes + group boundaries
    assert [t.get_text() for t in ax.texts] == list(groups)
    assert ax.get_xlabel() == "time [ms]"
    _png_ok(tmp_path / "raster.png")


def test_spike_times_from_a_run_topic() -> None:
    spikes = {
        "t": np.array([0.0, 0.08]),
        "steps": np.array([1, 79, 0]),
        "neurons": np.array([3, 4, 5]),
        "message": np.array([0, 0, 1]),
    }
    t_ms, n = fg.spike_times_ms(spikes)
    np.testing.assert_allclose(t_ms, [1.0, 79.0, 80.0])
    np.testing.assert_array_equal(n, [3, 4, 5])


# --- plot_run on synthetic run folders --------------------------------------------------------------


def _write_reaching_run(
    run_dir: Path, task: str, starts: np.ndarray, targets: np.ndarray, extra: dict | None = None
) -> list[np.ndarray]:
    run_dir.mkdir(parents=True)
    reaches, paths, t = [], [], 0.0
    with McapRecorder(run_dir / "log.mcap") as rec:
        for i, (s, g) in enumerate(zip(starts, targets, strict=True)):
            p = _reach(s, g, n=30)
            t_start = t
            for xy in p:
                rec.point("/ee/true", t, xy)
                rec.point("/target", t, g)
                t += 0.08
            reaches.append(
                {
                    "start": s.tolist(),
                    "target": g.tolist(),
                    "t_start": t_start,
                    "t_end": t - 0.08,
                    **({"repetition": i // 8} if task == "radial" else {}),
                }
            )
            paths.append(p)
            rec.event(t, f"reach {i} end")
            t += 0.4  # a pause between reaches (positions logged nowhere)
    summary = {"task": task, "reaches": reaches, "cerebellum": True, **(extra or {})}
    (run_dir / "summary.json").write_text(json.dumps(summary))
    return paths


def test_plot_run_random(tmp_path: Path) -> None:
    rng = np.random.default_rng(3)
    starts, targets = rng.uniform(0.2, 0.4, (4, 2)), rng.uniform(0.2, 0.4, (4, 2))
    _write_reaching_run(tmp_path / "run", "random", starts, targets)
    out = fg.plot_run(tmp_path / "run")
    assert out == tmp_path / "run" / "random.png"
    _png_ok(out)


def test_plot_run_selects_each_reach_by_time(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    rng = np.random.default_rng(4)
    starts, targets = rng.uniform(0.2, 0.4, (3, 2)), rng.uniform(0.2, 0.4, (3, 2))
    paths = _write_reaching_run(tmp_path / "run", "random", starts, targets)
    captured: dict = {}

    def fake(paths_, starts_, targets_, **kw):  # noqa: ANN001, ANN003
        captured.update(paths=paths_, starts=starts_, targets=targets_)
        return Figure()

    monkeypatch.setattr(fg, "plot_reaches", fake)
    fg.plot_run(tmp_path / "run")
    assert len(captured["paths"]) == 3
    for got, want in zip(captured["paths"], paths, strict=True):
        np.testing.assert_allclose(got, want)
    np.testing.assert_allclose(captured["targets"], targets)


def test_plot_run_radial_with_repetitions(tmp_path: Path) -> None:
    centre = np.array([0.3, 0.1])
    targets = np.tile(_star_targets(centre), (3, 1))  # 3 repetitions of the 8 targets
    starts = np.repeat(centre[None], len(targets), axis=0)
    _write_reaching_run(tmp_path / "run", "radial", starts, targets)
    out = fg.plot_run(tmp_path / "run")
    assert out.name == "radial.png"
    _png_ok(out)
    # summary.json counts repetitions from 0; the panels count from 1, as the paper figures do
    fig = fg.run_figure(tmp_path / "run")
    assert [ax.get_title() for ax in fig.axes] == ["repetition 1 of 3", "repetition 2 of 3", "repetition 3 of 3"]


def test_share_plane_limits_gives_panels_one_scale() -> None:
    fig = Figure(figsize=(8.0, 4.0), layout="constrained")
    small, large = fig.subplots(1, 2)
    fg.plot_star([np.array([[0.30, 0.10], [0.31, 0.10]])], [0.30, 0.10], [[0.31, 0.10]], ax=small)
    fg.plot_star([np.array([[0.30, 0.10], [0.40, 0.20]])], [0.30, 0.10], [[0.40, 0.20]], ax=large)
    fg.share_plane_limits([small, large])
    fig.canvas.draw()  # the equal aspect is applied when drawn
    np.testing.assert_allclose(small.get_xlim(), large.get_xlim())
    np.testing.assert_allclose(small.get_ylim(), large.get_ylim())
    assert small.get_xlim()[1] > 400.0 and small.get_ylim()[1] > 200.0  # the larger panel's data, in mm
    assert all(ax.get_aspect() == 1.0 for ax in (small, large))


def test_overlaid_error_curves_all_stay_in_view() -> None:
    """A second curve that runs longer and higher than the first must not be cut at the first's limits."""
    fig = fg.plot_error_over_time(np.linspace(0, 10, 50), np.full(50, 1.0), label="short, low")
    fg.plot_error_over_time(np.linspace(0, 30, 50), np.full(50, 5.0), label="long, high", ax=fig.axes[0])
    ax = fig.axes[0]
    assert ax.get_xlim()[0] == 0.0 and ax.get_xlim()[1] >= 30.0
    assert ax.get_ylim()[0] == 0.0 and ax.get_ylim()[1] >= 5.0


def test_plot_run_contour(tmp_path: Path) -> None:
    run_dir = tmp_path / "run"
    run_dir.mkdir()
    contour = _infinity()
    with McapRecorder(run_dir / "log.mcap") as rec:
        for k, g in enumerate(np.linspace(0, 2 * np.pi, 300)):
            xy = np.array([0.5 * 0.071 * np.sin(2 * g), 0.071 * np.cos(g)]) + [0.3, 0.1]
            rec.point("/ee/true", k * 0.08, xy)
    (run_dir / "summary.json").write_text(
        json.dumps({"task": "contour", "contour_points": contour.tolist(), "cerebellum": False,
                    "filter_time_constant_s": 0.5, "contour_center": [0.3, 0.1], "contour_radius": 0.07})
    )
    out = fg.plot_run(run_dir)
    assert out == run_dir / "contour.png"
    _png_ok(out)


def test_an_older_contour_summary_is_measured_to_its_configs_curve(tmp_path: Path) -> None:
    """Summaries written before they recorded the curve: the run folder's config.yaml says which it was."""
    summary = {"task": "contour", "contour_points": _infinity().tolist()}
    (tmp_path / "config.yaml").write_text("task:\n  name: contour\n  center: [0.3, 0.1]\n  radius: 0.07\n")
    assert fg.contour_reference(summary, tmp_path) == ([0.3, 0.1], 0.07)
    path = np.array([[0.3, 0.1 + 0.07], [0.3, 0.1 + 0.08]])
    np.testing.assert_allclose(fg.contour_error_mm(path, summary, tmp_path), [0.0, 10.0], atol=1e-9)
    with pytest.raises(FileFormatError, match="config.yaml: missing; the summary has no contour_center"):
        fg.contour_reference(summary, tmp_path / "elsewhere")


def test_the_error_panel_and_the_summary_measure_the_contour_error_one_way(tmp_path: Path) -> None:
    """A real contour run: the run figure's error panel peaks at the summary's max_error_mm, and the paper
    figures' error at its max_error_raw_mm. Measured to the chords between the target points instead
    (the figures' old measure), the peak is off by far more than the tolerance, so this test tells."""
    from hydra import compose, initialize_config_dir
    from omegaconf import OmegaConf

    from cerebellum_lab.analysis import paper_figures as pf
    from cerebellum_lab.apps.main import CONFIG_DIR
    from cerebellum_lab.jobs.runner import run_experiment

    with initialize_config_dir(str(CONFIG_DIR), version_base="1.3"):
        cfg = compose("config", ["task=contour", "task.n_points=20", "task.speed=0.02", "controller=jacobian",
                                 "robot.camera.delay=2", "figures=false", "progress=false"])
    phase = tmp_path / "run" / "with_cb"  # a phase folder, as a paper run has, for paper_figures too
    summary = run_experiment(OmegaConf.to_container(cfg, resolve=True), phase)

    shown = fg.run_figure(phase).axes[1].lines[0].get_ydata()  # filtered with the summary's filter
    assert shown.max() == pytest.approx(summary["max_error_mm"], rel=1e-9)
    _, raw, _ = pf.contour_error(tmp_path / "run", "with_cb")
    assert raw.max() == pytest.approx(summary["max_error_raw_mm"], rel=1e-9)

    xy = pf.phase_log(tmp_path / "run", "with_cb")["/ee/true"]["xy"]
    points = np.asarray(summary["contour_points"])
    chords = distance_to_polyline(xy, np.vstack([points[-1:], points])) * 1000.0  # the closed polyline
    assert abs(chords.max() - summary["max_error_raw_mm"]) > 1e-3 * summary["max_error_raw_mm"]


def test_plot_run_draws_the_reaches_of_a_task_it_does_not_know(tmp_path: Path) -> None:
    """A task registered outside the package whose summary has reaches gets the reaching figure."""
    rng = np.random.default_rng(5)
    starts, targets = rng.uniform(0.2, 0.4, (2, 2)), rng.uniform(0.2, 0.4, (2, 2))
    _write_reaching_run(tmp_path / "run", "line", starts, targets)
    out = fg.plot_run(tmp_path / "run")
    assert out == tmp_path / "run" / "line.png"
    _png_ok(out)
    assert fg.run_figure(tmp_path / "run").axes[0].get_title() == "line reaching (with cerebellum)"


def test_plot_run_unknown_task(tmp_path: Path) -> None:
    (tmp_path / "summary.json").write_text(json.dumps({"task": "juggling"}))
    with pytest.raises(ValueError, match="juggling"):
        fg.plot_run(tmp_path)

