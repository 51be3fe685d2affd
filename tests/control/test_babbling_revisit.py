"""Error-driven revisiting in babbling (``controller.babbling.revisit=largest_error``): the schedule draws
its waypoints' cells in proportion to the probed error, never-probed cells first; the trainer probes on
the iterations it says and resumes bit for bit; ``least_visited`` is what the babbling did before."""

from __future__ import annotations

import numpy as np
import pytest

from cerebellum_lab.control.babbling import BabblingSchedule
from cerebellum_lab.control.differential_map import DifferentialMap
from cerebellum_lab.control.dm_controller import build_babbling_arm, dm_setup
from cerebellum_lab.control.dm_training import BabblingTrainer
from cerebellum_lab.jobs.dm_babbling import babbling_context
from cerebellum_lab.jobs.dm_curve import compose_config

LOWER, UPPER = np.radians([-110.0, 60.0]), np.radians([-30.0, 150.0])
REVISIT = ["controller.babbling.revisit=largest_error", "controller.babbling.probe_every=3",
           "controller.babbling.error_exponent=1", "controller.babbling.error_smoothing=0.25"]


def schedule(exponent: float, smoothing: float = 0.5) -> BabblingSchedule:
    return BabblingSchedule("even", LOWER, UPPER, 0.45, 0.08, grid=6, drift=0.5, revisit="largest_error",
                            error_exponent=exponent, error_smoothing=smoothing)


@pytest.mark.parametrize("seed", [0, 1, 2, 3, 4])
@pytest.mark.parametrize("exponent", [0.0, 1.0, 2.0])
def test_waypoint_cells_are_drawn_in_proportion_to_their_error(seed, exponent) -> None:
    """One cell at error 1, the 35 others at 0.1: its share of the draws is 1 / (1 + 35 · 0.1^α)."""
    s = schedule(exponent)
    s.cell_error[:] = 0.1
    s.cell_error[4, 1] = 1.0
    rng = np.random.default_rng(seed)
    draws = [tuple(s._waypoint_cell(rng)) for _ in range(3000)]
    share = sum(d == (4, 1) for d in draws) / len(draws)
    expected = 1.0 / (1.0 + 35 * 0.1**exponent)
    assert abs(share - expected) < 4 * np.sqrt(expected * (1 - expected) / len(draws)) + 1e-3, (share, expected)
    assert len(set(draws)) == 36  # every cell stays reachable


def test_never_probed_cells_come_first() -> None:
    s = schedule(1.0)
    s.cell_error[:] = 1.0
    s.cell_error[0, 5] = s.cell_error[3, 2] = np.nan
    rng = np.random.default_rng(0)
    assert {tuple(s._waypoint_cell(rng)) for _ in range(200)} == {(0, 5), (3, 2)}


def test_a_cells_error_is_a_running_estimate_of_its_probes() -> None:
    s = schedule(1.0, smoothing=0.25)
    theta = np.radians([-100.0, 70.0])  # cell (0, 0)
    s.record_error(theta, 1.0)
    assert s.cell_error[0, 0] == 1.0  # the first probe is the estimate
    s.record_error(theta, 0.2)
    assert s.cell_error[0, 0] == pytest.approx(1.0 + 0.25 * (0.2 - 1.0))
    assert np.isnan(s.cell_error[1:, :]).all() and np.isnan(s.cell_error[0, 1:]).all()


def small_trainer(seed: int, iterations: int, extra: list[str]) -> BabblingTrainer:
    """controller=dm as shipped with a 3 × 3 × 6 input code (54 neurons), 10-neuron output assemblies."""
    plain = compose_config(["controller=dm", f"seed={seed}", f"controller.babbling.iterations={iterations}",
                            "controller.babbling.checkpoint_every=0", "controller.coding.input_code.theta_grid=[3,3]",
                            "controller.coding.input_code.directions=6",
                            "controller.network.populations.input.assembly_size=54",
                            "controller.network.populations.output.assembly_size=10", *extra])
    ctx = babbling_context(plain)
    network, coding, settings, meta = dm_setup(plain["controller"], ctx)
    return BabblingTrainer(DifferentialMap(network, coding, seed), build_babbling_arm(ctx), settings, seed, meta)


def test_the_trainer_probes_every_third_iteration_and_resumes_bit_for_bit(tmp_path) -> None:
    whole = small_trainer(2, 90, REVISIT)
    presented: list[int] = []
    skipped = [0]

    def note(iteration: int) -> None:  # iterations whose sample was presented (not skipped as too slow)
        if whole.skipped == skipped[0]:
            presented.append(iteration - 1)
        skipped[0] = whole.skipped

    whole.run(progress=False, on_iteration=note)
    assert whole.probed == sum(1 for k in presented if k % 3 == 0) > 0
    assert np.isfinite(whole.schedule.cell_error).sum() > 3
    first = small_trainer(2, 90, REVISIT)
    first.run(until=40, progress=False)
    first.save(tmp_path / "partial.npz")
    second = small_trainer(2, 90, REVISIT)
    second.resume(tmp_path / "partial.npz")
    second.run(progress=False)
    assert np.array_equal(second.dm.simulation.weights, whole.dm.simulation.weights)
    assert np.array_equal(second.schedule.cell_error, whole.schedule.cell_error, equal_nan=True)


def test_revisiting_by_error_changes_the_babbling_and_least_visited_is_the_default() -> None:
    default = small_trainer(1, 60, [])
    explicit = small_trainer(1, 60, ["controller.babbling.revisit=least_visited"])
    revisit = small_trainer(1, 60, REVISIT)
    assert default.meta["fingerprint"] == explicit.meta["fingerprint"] != revisit.meta["fingerprint"]
    for trainer in (default, explicit, revisit):
        trainer.run(progress=False)
    assert np.array_equal(default.dm.simulation.weights, explicit.dm.simulation.weights)
    assert default.probed == 0 and revisit.probed > 0
    assert not np.array_equal(default.dm.simulation.weights, revisit.dm.simulation.weights)


def test_per_visit_and_the_infinite_exponent_pick_the_worst_error_per_sample() -> None:
    """``largest_error_per_visit`` with α = ∞: the cell of the largest error per visit, ties at random."""
    s = BabblingSchedule("even", LOWER, UPPER, 0.45, 0.08, grid=6, drift=0.5, revisit="largest_error_per_visit",
                         error_exponent=float("inf"), error_smoothing=0.5)
    s.cell_error[:] = 0.5
    s.visits[:] = 100
    s.cell_error[2, 2] = 0.9  # the largest error, but visited most
    s.visits[2, 2] = 400
    s.visits[5, 0] = s.visits[0, 5] = 20  # an ordinary error, seldom visited: 0.025 per visit
    rng = np.random.default_rng(0)
    assert {tuple(s._waypoint_cell(rng)) for _ in range(100)} == {(5, 0), (0, 5)}
