"""The two DMs by name: controller=dm_paper is the paper's map bit for bit, controller=dm the conjunctive one
that beats it on seeds nobody tuned on; the new babbling resumes exactly."""

from __future__ import annotations

import hashlib

import numpy as np
import pytest

from cerebellum_lab.control.differential_map import DifferentialMap
from cerebellum_lab.control.dm_controller import build_babbling_arm, dm_setup
from cerebellum_lab.control.dm_training import BabblingSettings, BabblingTrainer
from cerebellum_lab.jobs.dm_babbling import babbling_context
from cerebellum_lab.jobs.dm_curve import CurveSettings, compose_config, run_one
from cerebellum_lab.robot import PlanarUR3
from tests.control.test_dm import LOWER, POSTURE, UPPER, arm, small_dm

#: What controller=dm_paper (the paper's network and random babbling) hashes to for seed 0 and the default
#: robot: the name of its cached map, runs/cache/dm/dm_<this>.npz. It was 209b82c8fb1dd4d2 until 2026-12-18,
#: when Hydra's connector schema became the connector registry's (the composed network's connector keys
#: changed; the trained weights did not: PAPER_WEIGHTS_40 below, and the paper suite's metrics, bit for bit).
PAPER_FINGERPRINT_SEED_0 = "6a53d76399c154b4"
#: SHA-256 (first 16 hex) of the weights after 40 iterations of the small paper DM of test_dm.py
#: (θ̇_max 0.45), computed on the tree before the conjunctive code and the new babbling existed.
PAPER_WEIGHTS_40 = {"random": "8d0758e8e5b55d83", "coverage": "c49892a38482f630"}


def fingerprint_of(overrides: list[str]) -> tuple[str, dict]:
    plain = compose_config(overrides)
    dm = plain["controller"] if plain["controller"]["name"] == "dm" else plain["controller"]["dm"]
    return dm_setup(dm, babbling_context(plain))[3]["fingerprint"], dm


def test_an_installed_rules_null_parameters_leave_the_fingerprint_as_it_was(monkeypatch) -> None:
    """Hydra's plasticity schema holds every registered rule's parameters, null unless given: a package's rule
    (here its parameters ``rate`` and ``tau``) must not rename every cached map."""
    from dataclasses import dataclass

    from cerebellum_lab.jobs.dm_babbling import babbling_context
    from cerebellum_lab.network.plasticity import PLASTICITY_RULES, PlasticityRule, register_plasticity_rule
    from tests.registries import isolate

    isolate(monkeypatch, PLASTICITY_RULES)

    @register_plasticity_rule("hebb_for_the_test")
    @dataclass(frozen=True, kw_only=True)
    class Hebb(PlasticityRule):
        rate: float
        tau: float

    plain = compose_config(["controller=dm_paper"])
    dm = plain["controller"]
    for rule in dm["network"]["plasticity"].values():
        rule.update(rate=None, tau=None)
    assert dm_setup(dm, babbling_context(plain))[3]["fingerprint"] == PAPER_FINGERPRINT_SEED_0


def test_dm_paper_is_the_map_cached_before_and_the_paper_experiments_use_it() -> None:
    assert fingerprint_of(["controller=dm_paper"])[0] == PAPER_FINGERPRINT_SEED_0
    for experiment in ("radial", "random_reach", "contour"):
        fp, dm = fingerprint_of([f"experiment=paper/{experiment}"])
        assert fp == PAPER_FINGERPRINT_SEED_0 and dm["network"]["name"] == "differential_map"
        assert dm["babbling"]["strategy"] == "random" and dm["coding"]["input_code"] is None
    # one override puts the better map into the paper's full system
    fp, dm = fingerprint_of(["experiment=paper/radial", "controller@controller.dm=dm"])
    assert fp == fingerprint_of(["controller=dm"])[0] != PAPER_FINGERPRINT_SEED_0
    assert dm["network"]["name"] == "dm_conjunctive"


@pytest.mark.parametrize("strategy", ["random", "coverage"])
def test_the_paper_babbling_is_bit_for_bit_what_it_was(strategy) -> None:
    robot = PlanarUR3(POSTURE, LOWER, UPPER)
    settings = BabblingSettings(strategy=strategy, iterations=40, theta_dot_max=0.45, checkpoint_every=0, grid=6,
                                teach_velocity="measured", drift=None, novelty_directions=None, novelty_cap=None,
                                revisit="least_visited", probe_every=None, error_exponent=None,
                                error_smoothing=None, servo_acceleration=None)
    t = BabblingTrainer(small_dm(0, 20), arm(robot, 0), settings, 0, {"fingerprint": "paper"})
    t.run(progress=False)
    assert hashlib.sha256(t.dm.simulation.weights.tobytes()).hexdigest()[:16] == PAPER_WEIGHTS_40[strategy]


def small_conjunctive(seed: int, iterations: int) -> BabblingTrainer:
    """controller=dm as shipped, with a 3 × 3 × 6 input code (54 neurons) and 10-neuron output assemblies."""
    plain = compose_config(["controller=dm", f"seed={seed}", f"controller.babbling.iterations={iterations}",
                            "controller.babbling.checkpoint_every=0", "controller.coding.input_code.theta_grid=[3,3]",
                            "controller.coding.input_code.directions=6",
                            "controller.network.populations.input.assembly_size=54",
                            "controller.network.populations.output.assembly_size=10"])
    ctx = babbling_context(plain)
    network, coding, settings, meta = dm_setup(plain["controller"], ctx)
    return BabblingTrainer(DifferentialMap(network, coding, seed), build_babbling_arm(ctx), settings, seed, meta)


def test_the_conjunctive_dm_with_novelty_resumes_bit_for_bit(tmp_path) -> None:
    whole = small_conjunctive(3, 60)
    assert whole.settings.strategy == "even" and whole.settings.novelty_directions is not None
    whole.run(progress=False)
    first = small_conjunctive(3, 60)
    first.run(until=25, progress=False)
    first.save(tmp_path / "partial.npz")
    second = small_conjunctive(3, 60)
    second.resume(tmp_path / "partial.npz")
    second.run(progress=False)
    assert np.array_equal(second.dm.simulation.weights, whole.dm.simulation.weights)
    assert np.array_equal(second.schedule.direction_visits, whole.schedule.direction_visits)
    assert whole.schedule.direction_visits.sum() == 60 - whole.skipped


def test_the_conjunctive_dm_beats_the_papers_on_held_out_seeds() -> None:
    """Each as its YAML ships it (the conjunctive form with its even, novelty-weighted babbling, the paper's
    with random babbling), half the paper's babbling budget (1500 iterations), graded over the whole joint
    range, on seeds 20–22 (tuning used 0–4). The conjunctive code is smaller here (5 × 5 cells × 12
    directions, 300 neurons), so that it learns within the shorter babbling. Measured (grid 5 × 5 × 8):
    paper 50.0 / 49.2 / 41.8° (90th percentile 93 / 98 / 81°), conjunctive 21.7 / 19.3 / 20.7° (44 / 37 /
    39°); the test asks for 15° better on every seed."""
    small = ("controller.coding.input_code.theta_grid=[5,5]", "controller.coding.input_code.directions=12",
             "controller.network.populations.input.assembly_size=300")
    paper_settings = CurveSettings(at=(1500,), grid=5, directions=8)
    conjunctive_settings = CurveSettings(at=(1500,), grid=5, directions=8, overrides=small)
    chosen = compose_config(["controller=dm"])["controller"]["babbling"]
    for seed in (20, 21, 22):
        paper = run_one(paper_settings, "dm_paper", "random", seed, chosen)["grades"][-1]
        conjunctive = run_one(conjunctive_settings, "dm", "even_novelty", seed, chosen)["grades"][-1]
        assert conjunctive["direction_error_mean_deg"] < paper["direction_error_mean_deg"] - 15.0, (seed, paper,
                                                                                                   conjunctive)
        assert conjunctive["direction_error_p90_deg"] < paper["direction_error_p90_deg"]
