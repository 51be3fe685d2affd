"""Per-neuron rewards (a third factor beyond NeMo's global reward) on the DM NeMo case."""

from __future__ import annotations

import numpy as np

from cerebellum_lab.network.arrays import NeuronArrays, StdpTable, SynapseArrays
from cerebellum_lab.network.engine import Simulation


def _case(nemo_case_dir):
    case = np.load(nemo_case_dir / "dm_symmetric.npz")
    neurons = NeuronArrays.create(case["a"], case["b"], case["c"], case["d"], case["v0"], case["u0"])
    synapses = SynapseArrays.create(case["syn_source"], case["syn_target"], case["syn_delay"], case["syn_weight"],
                                    case["syn_plastic"])
    stdp = StdpTable.create(case["stdp_prefire"], case["stdp_postfire"], case["stdp_bounds"])
    return case, neurons, synapses, stdp


def _run(nemo_case_dir, reward):
    case, neurons, synapses, stdp = _case(nemo_case_dir)
    sim = Simulation(neurons, synapses, stdp)
    sim.run(400, case["istim"][:400])
    sim.apply_stdp(reward)
    return case, sim.weights


def test_uniform_reward_array_equals_global_reward(nemo_case_dir) -> None:
    _, scalar = _run(nemo_case_dir, 1.0)
    _, array = _run(nemo_case_dir, np.ones(300, np.float32))
    assert np.array_equal(scalar, array)


def test_reward_per_postsynaptic_neuron(nemo_case_dir) -> None:
    reward = np.ones(300, np.float32)
    reward[200:250] = 0.0  # the first output assembly learns nothing
    reward[250:300] = -1.0  # the second unlearns
    case, weights = _run(nemo_case_dir, reward)
    _, plus = _run(nemo_case_dir, 1.0)
    initial = case["syn_weight"]
    plastic = case["syn_plastic"]
    first = plastic & (case["syn_target"] >= 200) & (case["syn_target"] < 250)
    second = plastic & (case["syn_target"] >= 250)
    assert np.array_equal(weights[first], initial[first])  # unchanged (0.5 and -0.5 are exact in Q11.20)
    changed = second & (plus != initial)
    assert changed.any()
    # reversed: the change has the opposite sign (floor rounding may differ by one unit of 2^-20)
    assert np.all(np.sign(weights[changed] - initial[changed]) == -np.sign(plus[changed] - initial[changed]))


def test_a_reward_that_rounds_to_zero_in_fixed_point_is_refused(nemo_case_dir) -> None:
    """A nonzero reward below NeMo's resolution (2^-20) would only clear the accumulators: refused."""
    import pytest

    case, neurons, synapses, stdp = _case(nemo_case_dir)
    sim = Simulation(neurons, synapses, stdp)
    sim.run(200, case["istim"][:200])
    before = sim.weights.copy()
    with pytest.raises(ValueError, match="rounds to 0"):
        sim.apply_stdp(1e-7)
    assert np.array_equal(sim.weights, before)
    sim.apply_stdp(0.0)  # zero stays NeMo's "clear the accumulators"
    assert np.array_equal(sim.weights, before)
