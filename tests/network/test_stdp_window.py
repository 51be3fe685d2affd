"""Closed STDP windows: a teaching run counts exactly the pairings of its own steps.

NeMo evaluates a postsynaptic spike P steps after it. A teaching iteration of 80 steps followed by
``apply_stdp`` therefore misses the postsynaptic spikes of its last P steps and is credited with
those of the call before it. ``run(..., closed_window=True)`` fixes both; the expected changes below
are the table values of NeMo's rule, worked out by hand for each pairing.
"""

from __future__ import annotations

import numpy as np
import pytest

from cerebellum_lab.network.arrays import NeuronArrays, StdpTable, SynapseArrays
from cerebellum_lab.network.engine import Simulation

P = Q = 20
PREFIRE = 0.01 * (np.arange(Q) + 1.0)  # prefire[k] = 0.01 (k + 1): every Δt gives its own value
POSTFIRE = -0.001 * (np.arange(P) + 1.0)
W0 = 1.0
STEPS = 80


def _pair() -> Simulation:
    """Neuron 0 → neuron 1, one plastic synapse of delay 1; both silent unless forced."""
    neurons = NeuronArrays.create([0.02] * 2, [0.2] * 2, [-65.0] * 2, [8.0] * 2, [-65.0] * 2, [-13.0] * 2)
    synapses = SynapseArrays.create([0], [1], [1], [W0], [True])
    return Simulation(neurons, synapses, StdpTable.create(PREFIRE, POSTFIRE, [0.0, 8.0, 0.0, -8.0]))


def _forced(pre_step: int | None, post_step: int | None) -> np.ndarray:
    fstim = np.zeros((STEPS, 2), np.bool_)
    if pre_step is not None:
        fstim[pre_step, 0] = True
    if post_step is not None:
        fstim[post_step, 1] = True
    return fstim


def _change(sim: Simulation) -> float:
    sim.apply_stdp(1.0)
    return float(sim.weights[0]) - W0


@pytest.mark.parametrize("closed, expected", [(False, 0.0), (True, PREFIRE[75 - 71])])
def test_a_spike_in_the_last_P_steps_counts_in_a_closed_window(closed: bool, expected: float) -> None:
    """Pre fires at 70 (arrives at 71), post at 75: NeMo would evaluate it at 95, after the reward."""
    sim = _pair()
    sim.run(STEPS, fstim=_forced(70, 75), learn=True, closed_window=closed)
    assert _change(sim) == pytest.approx(expected, abs=1e-5)


def test_the_postfire_side_of_a_late_spike_is_cut_at_the_window_end() -> None:
    """Post at 70, pre at 74 (arrives at 75): a depression of postfire[75 − 70 − 1], inside the window."""
    sim = _pair()
    sim.run(STEPS, fstim=_forced(74, 70), learn=True, closed_window=True)
    assert _change(sim) == pytest.approx(POSTFIRE[4], abs=1e-5)


@pytest.mark.parametrize("closed, expected", [(False, PREFIRE[75 - 73]), (True, 0.0)])
def test_the_call_before_a_closed_window_is_not_credited_to_it(closed: bool, expected: float) -> None:
    """A prediction run (no learning) with a pairing in its last steps, then a silent teaching run."""
    sim = _pair()
    sim.run(STEPS, fstim=_forced(72, 75), learn=False)
    sim.run(STEPS, learn=True, closed_window=closed)
    assert _change(sim) == pytest.approx(expected, abs=1e-5)


@pytest.mark.parametrize("closed, expected", [(False, PREFIRE[83 - 79]), (True, 0.0)])
def test_an_arrival_before_a_closed_window_is_not_paired(closed: bool, expected: float) -> None:
    """Pre fires at step 78 of the call before (arrives at 79, before the window), post at 3 (83)."""
    sim = _pair()
    sim.run(STEPS, fstim=_forced(STEPS - 2, None), learn=False)
    sim.run(STEPS, fstim=_forced(None, 3), learn=True, closed_window=closed)
    # windows are counted by arrival, the step a spike acts on its target: an arrival at the window's
    # first step is inside it
    assert _change(sim) == pytest.approx(expected, abs=1e-5)


def test_closed_windows_in_a_row_each_count_their_own_pairings() -> None:
    """Two windows, one pairing each, both near the end: each reward applies exactly its own."""
    sim = _pair()
    sim.run(STEPS, fstim=_forced(70, 75), learn=True, closed_window=True)
    first = _change(sim)
    sim.run(STEPS, fstim=_forced(77, 79), learn=True, closed_window=True)
    sim.apply_stdp(1.0)
    second = float(sim.weights[0]) - W0 - first
    assert first == pytest.approx(PREFIRE[4], abs=1e-5)
    assert second == pytest.approx(PREFIRE[79 - 78], abs=1e-5)


def test_a_short_window_pairs_nothing_from_before_it_also_at_its_end() -> None:
    """A 10-step window whose post spike (step 8) falls in its last P steps: the close kernel must
    still leave out an arrival before the window (prefire) and keep one inside it."""
    sim = _pair()
    sim.run(STEPS, fstim=_forced(STEPS - 3, None), learn=False)  # arrives at 78, before the window (80)
    fstim = np.zeros((10, 2), np.bool_)
    fstim[8, 1] = True
    sim.run(10, fstim=fstim, learn=True, closed_window=True)
    assert _change(sim) == 0.0
    sim = _pair()
    fstim = np.zeros((10, 2), np.bool_)
    fstim[2, 0], fstim[8, 1] = True, True  # arrival at 3, post at 8: Δ = 5, inside
    sim.run(STEPS, learn=False)
    sim.run(10, fstim=fstim, learn=True, closed_window=True)
    assert _change(sim) == pytest.approx(PREFIRE[5], abs=1e-5)


def test_an_open_run_after_a_closed_window_does_not_count_its_spikes_twice() -> None:
    sim = _pair()
    sim.run(STEPS, fstim=_forced(70, 75), learn=True, closed_window=True)  # evaluated at the window's end
    sim.run(STEPS, learn=True)  # NeMo's rule would evaluate the post spike at 75 again, at step 95
    assert _change(sim) == pytest.approx(PREFIRE[4], abs=1e-5)


def test_a_postfire_window_of_64_steps_is_refused() -> None:
    neurons = NeuronArrays.create([0.02] * 2, [0.2] * 2, [-65.0] * 2, [8.0] * 2, [-65.0] * 2, [-13.0] * 2)
    synapses = SynapseArrays.create([0], [1], [1], [W0], [True])
    with pytest.raises(ValueError, match="shorter than 64"):
        Simulation(neurons, synapses, StdpTable.create([], -0.001 * np.ones(64), [0.0, 8.0, 0.0, -8.0]))
