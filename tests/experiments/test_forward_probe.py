"""The forward-model probe, and what it shows: the cerebellum learns the arm's motion from its climbing
fibres, and the probe measures it without changing the run."""

from __future__ import annotations

import numpy as np
import pytest

from cerebellum_lab.jobs.forward_probe import (
    ProbeSettings,
    draw_probe,
    fit,
    probe_cerebellum,
    probe_reference_only,
    probe_region,
)
from cerebellum_lab.jobs.preparation import prepared_run

SETTINGS = ProbeSettings(n_states=30, n_directions=8, perturbation=0.3)


def test_fit_against_numpy_least_squares() -> None:
    rng = np.random.default_rng(3)
    truth = rng.normal(size=(400, 2))
    prediction = np.c_[0.5 * truth[:, 0] + 0.1, 2.0 * truth[:, 1] + rng.normal(0.0, 0.5, 400)]
    result = fit(prediction, truth)
    for j in range(2):
        slope = np.polyfit(truth[:, j], prediction[:, j], 1)[0]
        r = np.corrcoef(truth[:, j], prediction[:, j])[0, 1]
        assert result["slope"][j] == pytest.approx(slope, rel=1e-9)
        assert result["r2"][j] == pytest.approx(r * r, rel=1e-9)
    assert result["r2"][0] == pytest.approx(1.0)  # a scaled, shifted copy follows the truth exactly
    assert result["r2_identity"][0] < 0.8  # … but taken as it is, it is wrong by half
    assert fit(truth, truth) == {"slope": [1.0, 1.0], "r2": [1.0, 1.0], "r2_identity": [1.0, 1.0],
                                 "rmse_mm_s": [0.0, 0.0]}


@pytest.fixture(scope="module")
def setup(make_cfg, tmp_path_factory):
    cache = tmp_path_factory.mktemp("dm_cache")
    cfg = make_cfg("task=radial", "controller=dm_cb",
                   f"controller.dm.cache_dir={cache}")
    run = prepared_run(cfg)
    return cfg, run


def _probe(cfg, run, seed: int, settings: ProbeSettings = SETTINGS):
    centre, radius = probe_region(cfg["task"])
    return draw_probe(run.robot, run.controller.dm, centre, radius, float(cfg["task"]["speed"]), settings, seed,
                      run.margin)


#: teaching samples, drawn like the probe (another seed): 1000 iterations
TRAINING = ProbeSettings(n_states=125, n_directions=8, perturbation=0.3)


def test_the_true_model_scores_one_and_the_reference_less(setup) -> None:
    cfg, run = setup
    probe = _probe(cfg, run, 0)
    truth_again = np.array([run.robot.jacobian(q) @ qd for q, qd in zip(probe.theta, probe.theta_dot, strict=True)])
    assert fit(truth_again, probe.x_dot_true)["r2"] == [1.0, 1.0]
    reference = probe_reference_only(probe)
    # the perturbed commands and the DM's own errors: the reference is not the motion
    assert max(reference["r2"]) < 0.95
    assert len(probe.theta) == SETTINGS.n_states * SETTINGS.n_directions
    assert all(run.robot.within_limits(q) for q in probe.theta)


def test_the_probe_leaves_the_networks_as_they_were(make_cfg, setup) -> None:
    cfg, _ = setup
    outputs = []
    for with_probe in (False, True):
        run = prepared_run(cfg)
        if with_probe:
            probe = _probe(cfg, run, 1)
            probe_cerebellum(run.controller.cb, probe)
        theta = np.radians([-70.0, 100.0])
        x_dot, _ = run.controller.dm.infer(np.array([0.005, 0.0]), theta)
        run.controller.cb.teach(theta, x_dot / 0.005, np.array([1.0, 0.0]), np.array([0.3, -0.2]))
        prediction, dcn = run.controller.cb.predict(theta, x_dot / 0.005, np.array([1.0, 0.0]))
        outputs.append((x_dot, prediction, dcn, run.controller.cb.pf_weights()))
    for a, b in zip(*outputs, strict=True):
        assert np.array_equal(a, b)


def _teach(run, probe, iterations: int) -> None:
    cb, v = run.controller.cb, probe.speed
    for k in range(iterations):
        theta, theta_dot, x_dot_ref = probe.theta[k], probe.theta_dot[k] / v, probe.x_dot_ref[k] / v
        predicted, _ = cb.predict(theta, theta_dot, x_dot_ref)
        cb.teach(theta, theta_dot, x_dot_ref, probe.x_dot_true[k] / v - predicted)


@pytest.fixture(scope="module")
def learning_over_seeds(setup):
    """(probe before, probe after, dead fraction) of 1000 offline teaching iterations, for seeds 0, 1, 2."""
    cfg, _ = setup
    results = []
    for seed in (0, 1, 2):
        run = prepared_run({**cfg, "seed": seed})
        test, train = _probe(cfg, run, 100 + seed), _probe(cfg, run, 200 + seed, TRAINING)
        before = probe_cerebellum(run.controller.cb, test)
        _teach(run, train, len(train.theta))
        results.append((before, probe_cerebellum(run.controller.cb, test), run.controller.cb.pf_report()))
    return results


def test_the_probe_r2_rises_with_training(learning_over_seeds) -> None:
    before = np.array([b["r2"] for b, _, _ in learning_over_seeds])
    after = np.array([a["r2"] for _, a, _ in learning_over_seeds])
    slope = np.array([a["slope"] for _, a, _ in learning_over_seeds])
    assert before.max() < 0.05  # untrained: neutral, its predictions unrelated to the motion
    assert after.mean() > 0.35, after  # trained: it follows the motion, on average over seeds and axes
    assert after.min() > 0.1, after  # on every seed and axis
    assert slope.mean() > 0.3, slope
    assert all(report["dead_fraction"] == 0.0 for _, _, report in learning_over_seeds)


def test_with_its_climbing_fibres_cut_the_cerebellum_does_not_learn(make_cfg, setup) -> None:
    cfg, _ = setup
    cut = make_cfg("task=radial", "controller=dm_cb",
                   f"controller.dm.cache_dir={cfg['controller']['dm']['cache_dir']}",
                   "controller.cb.network.projections.IO_PC.weight=0.0")
    run = prepared_run(cut)
    test, train = _probe(cfg, run, 100), _probe(cfg, run, 200, TRAINING)
    _teach(run, train, len(train.theta))
    after = probe_cerebellum(run.controller.cb, test)
    assert max(after["r2"]) < 0.05, after
