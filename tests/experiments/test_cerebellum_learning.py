"""The deciding comparison on a small delayed task: a cerebellum trained and then frozen against one that
never learned, both tested on held-out targets (the ∞ traversed the other way round), over seeds."""

from __future__ import annotations

import numpy as np
import pytest

from cerebellum_lab.jobs.paper import CONDITIONS, run_paper_experiment

SEEDS = (0, 1, 2)


@pytest.fixture(scope="module")
def contour_runs(make_cfg, tmp_path_factory) -> list[dict]:
    cache = tmp_path_factory.mktemp("dm_cache")
    out = tmp_path_factory.mktemp("contour")
    summaries = []
    for seed in SEEDS:
        cfg = make_cfg("experiment=paper/contour", "robot.camera.delay_periods=4", "task.n_points=40",
                       "paper.training_laps=2", "paper.probe.n_states=20", "log_mcap=false", f"seed={seed}",
                       f"controller.dm.cache_dir={cache}")
        summaries.append(run_paper_experiment(cfg, out / f"seed_{seed}"))
    return summaries


def test_every_condition_has_the_flat_metric_keys(contour_runs) -> None:
    for summary in contour_runs:
        for condition in CONDITIONS:
            assert {"max_error_mm", "completion_time_s", "skipped_points"} <= set(summary[condition])
        assert summary["held_out"] == {"mirror": True}
        assert set(summary["forward_model"]) >= {"untrained", "trained", "reference_only"}


@pytest.mark.xfail(strict=True, reason="issue 23: with the paired comparison (the same random streams, only the "
                   "weights differ) the trained CB does not beat the untrained one here: 1.29, 1.00, 1.04 on seeds "
                   "0-2 (2026-12-24). Unpaired, the streams' difference made it look so. Strict: it fails the day "
                   "learning helps, so that this mark is removed then.")
def test_a_trained_cerebellum_beats_an_untrained_one_under_delay(contour_runs) -> None:
    ratios = np.array([s["learning_effect"]["max_error_ratio"] for s in contour_runs])
    print("trained / untrained max contour error per seed:", ratios)
    assert ratios.mean() < 0.95, ratios
    assert (ratios < 1.0).sum() >= 2, ratios


def test_training_makes_the_cerebellum_predict_the_motion(contour_runs) -> None:
    for summary in contour_runs:
        fm = summary["forward_model"]
        assert max(abs(s) for s in fm["untrained"]["slope"]) < 0.05  # neutral before learning
        # two short laps of one contour: the motion it predicts on held-out commands, on average over axes
        assert np.mean(fm["trained"]["r2"]) > np.mean(fm["untrained"]["r2"]) + 0.05, fm
