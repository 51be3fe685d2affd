"""The climbing-fibre rule (``teaching: climbing_fibre``, network/taught_plasticity.py): the PF change is paired
with the CF spikes onto its PC, and the non-associative term balances it, so that under the paper's sign rule a
PC pair's common mode never moves; and it learns the forward model of the reaching test of test_cerebellum."""

from __future__ import annotations

import numpy as np
import pytest
from cerebellum_factory import forward_model
from test_cerebellum import SEEDS, learn


def test_one_window_moves_the_taught_pair_in_opposite_directions_by_the_same_amount() -> None:
    cb = forward_model("cb.coding.teaching=climbing_fibre", seed=0)
    net = cb.network
    gc_pc = net.projections["GC_PC"].as_slice()
    source, target = net.synapses.source[gc_pc], net.synapses.target[gc_pc]
    theta, theta_dot, x_dot_ref = np.radians([-70.0, 105.0]), np.array([1.0, -2.0]), np.array([0.6, 0.8])
    cb.drive(theta, theta_dot, x_dot_ref)
    before = cb.pf_weights().astype(np.float64)
    cb.teach(theta, theta_dot, x_dot_ref, np.array([0.5, -0.5]))  # x: IO+ fires; y: IO− fires
    change = cb.pf_weights().astype(np.float64) - before
    pc = {name: a for name, a in net.assemblies["PC"].items()}
    def of(name):
        a = pc[name]
        return (target >= a.start) & (target < a.stop)
    assert change[of("x_pos")].sum() > 0 > change[of("x_neg")].sum()  # the taught PC potentiates
    assert change[of("y_neg")].sum() > 0 > change[of("y_pos")].sum()
    # per granule cell, its fibres onto the taught and the opposite PC assembly change by opposite amounts
    for taught, opposite in (("x_pos", "x_neg"), ("y_neg", "y_pos")):
        unclipped = (before > 0.2) & (before + change > 0.011)
        for gc in np.unique(source[of(taught) & (change != 0)])[:20]:
            up = change[of(taught) & (source == gc) & unclipped]
            down = change[of(opposite) & (source == gc) & unclipped]
            if up.size and down.size:
                assert up[0] == pytest.approx(-down[0], abs=2e-6)  # the same count, Q11.20's rounding apart


def test_a_lesioned_olive_or_a_frozen_fibre_changes_no_weight() -> None:
    from cerebellum_lab.control.cerebellum import Lesion

    for kind in ("io", "pf_plasticity"):
        cb = forward_model("cb.coding.teaching=climbing_fibre", seed=1)
        cb.lesion = Lesion(kind, 0.0)
        before = cb.weight_state()
        for _ in range(5):
            cb.teach(np.radians([-70.0, 105.0]), np.array([1.0, -2.0]), np.array([0.6, 0.8]), np.array([0.5, 0.5]))
        assert np.array_equal(cb.weight_state(), before), kind


@pytest.mark.parametrize("seed", SEEDS)
def test_the_climbing_fibre_rule_learns_the_reaching_forward_model(seed) -> None:
    errors = learn(forward_model("cb.coding.teaching=climbing_fibre", seed=seed), 300, seed)
    first, last = errors[:5].mean(), errors[-100:].mean()
    assert first > 1.0  # ẋ ≈ 1.2 (x + y, units of the speed) against a prediction of ~0
    assert last < 0.45 * first, (first, last)

