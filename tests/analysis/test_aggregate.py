"""Statistics over seeds: the t-interval against its textbook values, grouping and paired differences."""

from __future__ import annotations

import json

import numpy as np
import pytest

from cerebellum_lab.analysis.aggregate import (
    aggregate,
    aggregate_sweep,
    describe,
    flatten,
    seed_table,
    study_table,
    t_quantile,
)


def test_t_quantiles_are_students() -> None:
    # two-sided 95 % critical values of Student's t (any statistics table)
    assert t_quantile(1) == pytest.approx(12.706, abs=1e-3)
    assert t_quantile(4) == pytest.approx(2.776, abs=1e-3)
    assert t_quantile(10) == pytest.approx(2.228, abs=1e-3)
    assert t_quantile(30) == pytest.approx(2.042, abs=1e-3)
    assert t_quantile(40) == pytest.approx(2.021, abs=1e-3)
    assert t_quantile(120) == pytest.approx(1.980, abs=1e-3)
    assert t_quantile(1000) == pytest.approx(1.962, abs=1e-3)


def test_describe_gives_the_mean_sd_and_t_interval() -> None:
    stats = describe([1.0, 2.0, 3.0, 4.0, 5.0])
    assert stats["n"] == 5 and stats["mean"] == 3.0
    assert stats["sd"] == pytest.approx(np.sqrt(2.5))
    half = 2.776 * np.sqrt(2.5) / np.sqrt(5)
    assert stats["ci95"] == pytest.approx([3.0 - half, 3.0 + half], abs=1e-3)
    assert describe([7.0]) == {"n": 1, "mean": 7.0, "sd": None, "ci95": None}
    assert describe([None, float("nan")])["n"] == 0


def test_flatten_names_every_number_and_the_axes() -> None:
    flat = flatten({"with_cb": {"max_error_mm": 2.5, "skipped_points": 3},
                    "forward_model": {"trained": {"r2": [0.8, 0.9], "note": "text"}}})
    assert flat == {"with_cb.max_error_mm": 2.5, "with_cb.skipped_points": 3.0,
                    "forward_model.trained.r2.x": 0.8, "forward_model.trained.r2.y": 0.9}


def _summary(untrained: float, trained: float) -> dict:
    return {"without_cb": {"max_error_mm": 8.0}, "with_cb": {"max_error_mm": 3.0},
            "untrained_cb": {"max_error_mm": untrained}, "trained_cb": {"max_error_mm": trained},
            "phases": {"with_cb": {"wall_s": 1.0}}}


def test_groups_ignore_the_seed_and_pair_conditions_within_a_seed() -> None:
    records = [({"robot.camera.delay_periods": "4", "seed": str(s)}, _summary(10.0 + s, 5.0 + s)) for s in range(3)]
    records += [({"robot.camera.delay_periods": "0", "seed": "0"}, _summary(4.0, 4.0))]
    result = aggregate(records)
    assert [g["overrides"] for g in result["groups"]] == [{"robot.camera.delay_periods": "0"},
                                                          {"robot.camera.delay_periods": "4"}]
    delayed = result["groups"][1]
    assert delayed["n"] == 3 and delayed["seeds"] == ["0", "1", "2"]
    assert delayed["metrics"]["trained_cb.max_error_mm"]["mean"] == 6.0
    paired = delayed["paired"]["trained_cb - untrained_cb.max_error_mm"]
    # the seeds' spread cancels in the pairs: every difference is −5
    assert paired["mean"] == -5.0 and paired["sd"] == 0.0 and paired["ci95"] == [-5.0, -5.0]
    assert "phases.with_cb.wall_s" not in delayed["metrics"]  # bookkeeping is not a metric
    assert "trained − untrained (paired) | −5.00 [−5.00, −5.00]" in seed_table(result)
    rows = study_table(result, "robot.camera.delay_periods").splitlines()
    assert rows[0].startswith("| robot.camera.delay_periods | seeds | DM alone |")
    assert rows[2].startswith("| 0 | 1 | 8.0 | 4.0 | 4.0 | 3.0 |")  # D = 0 first, one seed: no interval
    assert rows[3].startswith("| 4 | 3 | 8.0") and "6.0 [" in rows[3]


def test_the_study_table_gives_each_swept_key_a_column_and_the_shared_ones_a_line() -> None:
    """A paper sweep's table had an empty seed column and every override in one column."""
    records = [({"task": "radial", "lesion": lesion, "robot.camera.delay_periods": delay, "seed": str(s)},
                _summary(10.0, 5.0 + s)) for lesion in ("none", "io") for delay in ("4", "8") for s in range(2)]
    lines = study_table(aggregate(records)).splitlines()
    assert lines[0] == "every row: task=radial"
    assert lines[2].startswith("| lesion | robot.camera.delay_periods | seeds | DM alone |")
    # the control first (lesion=none), then the lesions alphabetically; the delays by value within them
    assert [line.split(" | ")[:2] for line in lines[4:]] == [["| none", "4"], ["| none", "8"], ["| io", "4"],
                                                             ["| io", "8"]]
    assert all(" | 2 | " in line for line in lines[4:])  # the seeds are counted, not a column


def test_the_study_table_puts_the_trained_cerebellum_beside_a_perfect_one_where_the_sweep_ran_it() -> None:
    def with_exact(trained: float, exact: float) -> dict:
        summary = _summary(10.0, trained)
        summary["baselines"] = {"exact_cb": {"max_error_mm": exact}}
        summary["learning_effect"] = {"max_error_ratio": trained / 10.0, "max_error_over_exact": trained / exact}
        return summary

    records = [({"robot.camera.delay_periods": "4", "seed": str(s)}, with_exact(6.0, 4.0 + s)) for s in range(2)]
    head, _, row = study_table(aggregate(records)).splitlines()[-3:]
    cells = dict(zip(head.strip("| ").split(" | "), row.strip("| ").split(" | "), strict=True))
    assert cells["exact forward model"].startswith("4.5 [")  # the baseline's own column
    assert cells["trained / exact"].startswith(f"{(6 / 4 + 6 / 5) / 2:.2f}")  # the mean of the seeds' ratios
    assert cells["trained / untrained"].startswith("0.60")
    assert "trained / exact" not in study_table(aggregate([({"seed": "0"}, _summary(9.0, 6.0))]))


def test_a_sweep_folder_is_aggregated_and_re_aggregated(tmp_path) -> None:
    for job, seed in enumerate((0, 1)):
        folder = tmp_path / f"{job}_radial"
        (folder / ".hydra").mkdir(parents=True)
        (folder / ".hydra" / "overrides.yaml").write_text(f"- robot.camera.delay_periods=2\n- seed={seed}\n")
        (folder / "summary.json").write_text(json.dumps(_summary(9.0, 6.0 + seed)))
    (tmp_path / "2_unfinished" / ".hydra").mkdir(parents=True)  # a job without a summary is left out
    path = aggregate_sweep(tmp_path, figure_x="robot.camera.delay_periods")
    result = json.loads(path.read_text())
    assert result["groups"][0]["n"] == 2
    assert result["groups"][0]["metrics"]["trained_cb.max_error_mm"]["mean"] == 6.5
    assert (tmp_path / "aggregate_robot_camera_delay_periods.png").stat().st_size > 10_000
    (tmp_path / "0_radial" / "summary.json").write_text(json.dumps(_summary(9.0, 1.0)))
    again = json.loads(aggregate_sweep(tmp_path).read_text())  # derived data: replaced, not appended
    assert again["groups"][0]["metrics"]["trained_cb.max_error_mm"]["mean"] == 4.0


def test_the_aggregate_command_groups_a_sweep_by_its_overrides_less_seed(tmp_path, capsys):
    import json

    from cerebellum_lab.apps.aggregate import main

    for job, (delay, seed, value) in enumerate([(0, 0, 1.0), (0, 1, 3.0), (2, 0, 5.0), (2, 1, 7.0)]):
        folder = tmp_path / f"{job}_radial_jacobian_seed{seed}"
        (folder / ".hydra").mkdir(parents=True)
        (folder / ".hydra" / "overrides.yaml").write_text(f"- robot.camera.delay_periods={delay}\n- seed={seed}\n")
        (folder / "summary.json").write_text(json.dumps({"seed": seed, "mean_max_deviation_mm": value}))
    assert main([str(tmp_path), "--x", "robot.camera.delay_periods"]) == 0
    result = json.loads((tmp_path / "aggregate.json").read_text())
    means = {g["overrides"]["robot.camera.delay_periods"]: g["metrics"]["mean_max_deviation_mm"]["mean"]
             for g in result["groups"]}
    assert means == {"0": 2.0, "2": 6.0} and all(g["n"] == 2 for g in result["groups"])
    assert (tmp_path / "aggregate_robot_camera_delay_periods.png").is_file()
    assert "robot.camera.delay_periods=2 | 2 | 6.00" in capsys.readouterr().out
    first = (tmp_path / "aggregate.json").read_text()
    assert main([str(tmp_path)]) == 0 and json.loads((tmp_path / "aggregate.json").read_text())["groups"] == json.loads(
        first)["groups"]  # derived data: a second run replaces it with the same


def test_the_aggregate_names_the_planned_jobs_that_have_no_summary(tmp_path, capsys) -> None:
    """A killed or failed job leaves no summary: the statistics are over fewer seeds, and the command says which
    jobs are missing, from the sweep's plan (multirun.yaml: the sweeper's params under the command line's)."""
    from cerebellum_lab.apps.aggregate import main

    (tmp_path / "multirun.yaml").write_text(
        "hydra:\n  sweeper:\n    _target_: hydra._internal.core_plugins.basic_sweeper.BasicSweeper\n"
        "    params: {seed: '0,1,2', robot.camera.delay_periods: '0,8'}\n"
        "  overrides:\n    task:\n    - robot.camera.delay_periods=2,4\n")
    for job, (delay, seed) in enumerate([(2, 0), (2, 1), (2, 2), (4, 0)]):  # (4, 1) and (4, 2) never finished
        folder = tmp_path / f"{job}_radial"
        (folder / ".hydra").mkdir(parents=True)
        (folder / ".hydra" / "overrides.yaml").write_text(f"- robot.camera.delay_periods={delay}\n- seed={seed}\n")
        (folder / "summary.json").write_text(json.dumps({"seed": seed, "mean_max_deviation_mm": 1.0 + seed}))
    assert main([str(tmp_path)]) == 0
    result = json.loads((tmp_path / "aggregate.json").read_text())
    assert result["planned_jobs"] == 6
    missing = {frozenset(job.split(", ")) for job in result["missing_jobs"]}
    assert missing == {frozenset({"robot.camera.delay_periods=4", f"seed={s}"}) for s in (1, 2)}
    err = capsys.readouterr().err
    assert "2 of 6 planned jobs have no summary.json" in err and "seed=2" in err
    (tmp_path / "4_radial" / ".hydra").mkdir(parents=True)
    assert main([str(tmp_path)]) == 0  # an unfinished job's folder changes nothing
    assert "2 of 6" in capsys.readouterr().err


def test_a_categorical_sweep_is_drawn_as_categories_with_the_control_first() -> None:
    """``--x lesion``: points with their intervals per category, ``none`` first, no line through the categories."""
    from cerebellum_lab.analysis.aggregate_figure import plot_conditions_against

    records = [({"lesion": lesion, "seed": str(s)}, _summary(10.0 + s, 5.0 + s + k))
               for k, lesion in enumerate(("pc", "io", "none")) for s in range(3)]
    fig = plot_conditions_against(aggregate(records), "lesion")
    ax = fig.axes[0]
    assert [t.get_text() for t in ax.get_xticklabels()] == ["none", "io", "pc"]
    assert not [line for line in ax.get_lines() if len(line.get_xdata()) > 1 and line.get_linestyle() != "None"]
    assert len(ax.containers) == 4  # DM alone, untrained, trained, online: one errorbar set each
