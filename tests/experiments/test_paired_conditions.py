"""The held-out conditions are paired: untrained_cb, trained_cb and without_cb_held_out are built afresh from
the seed (the same DM noise, camera noise, target order, network states), and trained_cb differs from
untrained_cb in the cerebellum's weights alone. Where no weight can change, the two are one run."""

from __future__ import annotations

import json

import pytest

from cerebellum_lab.jobs.paper import run_paper_experiment

SMALL = ("experiment=paper/radial", "task.n_targets=2", "task.repetitions=1", "paper.rounds=1",
         "paper.snapshots=[1]", "task.timeout_s=3", "paper.probe.n_states=4", "log_mcap=false",
         "robot.camera.delay_periods=3", "controller.dm.babbling.iterations=300")


@pytest.fixture(scope="module")
def dm_cache(tmp_path_factory):
    return tmp_path_factory.mktemp("dm_cache")


def _run(make_cfg, out, cache, *overrides: str) -> dict:
    cfg = make_cfg(*SMALL, f"controller.dm.cache_dir={cache}", *overrides)
    return run_paper_experiment(cfg, out)


def _reaches(folder) -> list[dict]:
    return json.loads((folder / "summary.json").read_text())["reaches"]


@pytest.mark.parametrize("lesion", ["io", "pf_plasticity"])
def test_without_a_weight_change_trained_and_untrained_are_the_same_run(make_cfg, tmp_path, dm_cache, lesion) -> None:
    summary = _run(make_cfg, tmp_path / lesion, dm_cache, f"lesion={lesion}")
    assert summary["trained_cb"] == summary["untrained_cb"]
    trained, untrained = _reaches(tmp_path / lesion / "trained_cb"), _reaches(tmp_path / lesion / "untrained_cb")
    for a, b in zip(trained, untrained, strict=True):  # every reach to the last digit, times included
        assert a == b
    assert summary["learning_effect"]["mean_max_deviation_ratio"] == 1.0
    from cerebellum_lab.jobs.paper import describe_paper

    assert f", lesion {lesion})" in describe_paper(summary)  # a lesion study's result lines differ by their lesion


def test_with_learning_only_the_weights_differ_and_every_condition_has_the_metric_keys(make_cfg, tmp_path,
                                                                                      dm_cache) -> None:
    summary = _run(make_cfg, tmp_path / "intact", dm_cache)
    keys = {"mean_max_deviation_mm", "mean_reach_time_s", "success_rate", "n_reaches"}
    for condition in ("without_cb", "with_cb", "untrained_cb", "trained_cb", "without_cb_held_out"):
        assert keys <= set(summary[condition]), condition
    assert summary["trained_cb"] != summary["untrained_cb"]  # the cerebellum learnt, and it shows
    from cerebellum_lab.jobs.paper import describe_paper

    assert "lesion" not in describe_paper(summary)
    # the three held-out conditions reach the same targets in the same order
    targets = [[r["target"] for r in _reaches(tmp_path / "intact" / c)]
               for c in ("untrained_cb", "trained_cb", "without_cb_held_out")]
    assert targets[0] == targets[1] == targets[2]


def test_a_babbled_run_probes_the_untrained_the_babbled_and_the_trained_forward_model(make_cfg, tmp_path,
                                                                                     dm_cache) -> None:
    summary = _run(make_cfg, tmp_path / "babbled", dm_cache, "controller/cb=lms",
                   "controller.cb.babbling.iterations=2000")  # a 300-iteration DM: babbling needs more to show
    probe = summary["forward_model"]
    assert {"untrained", "babbled", "trained"} <= set(probe)
    untrained, babbled = (sum(probe[k]["r2"]) / 2 for k in ("untrained", "babbled"))
    assert untrained < 0.2 < babbled, (untrained, babbled)  # the weights before any learning predict ~nothing
    assert summary["babbled_cb"] is not None
    without = _run(make_cfg, tmp_path / "plain", dm_cache)
    assert "babbled" not in without["forward_model"] and without["babbled_cb"] is None


def test_an_exact_forward_model_takes_the_delay_out_of_the_loop(make_cfg, tmp_path, dm_cache) -> None:
    """The exact_cb baseline (the arm's J(θ)·θ̇ in the cerebellum's place): a Smith predictor with an exact
    model sees the arm where it is, so its reaches at D = 4 are those at D = 0 up to the second-order
    difference between dt·J(θ)·θ̇ and the arm's motion over a period (Smith 1957); the untrained cerebellum,
    which predicts no motion, is left with the delay."""
    quiet = ("robot.camera.noise_px=0", "robot.camera.quantization_px=0", "robot.lag_time_constant=0",
             "paper.baselines=[exact_cb]")  # an ideal servo: J(θ)·θ̇ is then the arm's exact motion
    runs = {delay: _run(make_cfg, tmp_path / f"d{delay}", dm_cache, *quiet, f"robot.camera.delay_periods={delay}")
            for delay in (0, 4)}
    exact = {delay: s["baselines"]["exact_cb"]["mean_max_deviation_mm"] for delay, s in runs.items()}
    assert exact[4] == pytest.approx(exact[0], rel=0.03), exact
    untrained = runs[4]["untrained_cb"]["mean_max_deviation_mm"]
    assert untrained > 1.5 * exact[4], (untrained, exact)
    trained = runs[4]["trained_cb"]["mean_max_deviation_mm"]  # trained / exact: 1 is a perfect cerebellum's
    assert runs[4]["learning_effect"]["mean_max_deviation_over_exact"] == pytest.approx(trained / exact[4])
    assert not (tmp_path / "d4" / "baselines" / "exact_cb" / "cerebellum_weights.npz").exists()  # no network ran
