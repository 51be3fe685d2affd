"""A plasticity rule per projection: two plastic projections with their own windows, amplitudes and bounds.

NeMo has one STDP function per network. Each rule here behaves as if its synapses were in a NeMo
network of their own that sees the same spikes: checked by hand on forced spikes (the nearest arrival
on each side of a postsynaptic spike, each within its own rule's window), and against two single-rule
networks (each with the other projection static) driven by the same forced spikes, open and closed windows.
"""

from __future__ import annotations

import numpy as np
import pytest

from cerebellum_lab.network.compiler import compile_network
from cerebellum_lab.network.engine import Simulation, to_fixed
from cerebellum_lab.network.loading import load_network_spec

TWO_RULES_YAML = """
name: two_rules
populations:
  a: {neuron: {a: 0.02, b: 0.2, c: -65.0, d: 8.0}, assembly_size: 12, v0: -65.0, bias: 0.0}
  b: {neuron: {a: 0.02, b: 0.2, c: -65.0, d: 8.0}, assembly_size: 12, v0: -65.0, bias: 0.0}
  c: {neuron: {a: 0.02, b: 0.2, c: -65.0, d: 8.0}, assembly_size: 6, v0: -65.0, bias: 0.0}
projections:
  a_c: {pre: a, post: c, connector: {type: A2A}, weight: 1.0, weight_profile: constant, delay: 1, plasticity: short}
  b_c: {pre: b, post: c, connector: {type: A2A}, weight: 1.0, weight_profile: constant, delay: 2, plasticity: long}
  c_b: {pre: c, post: b, connector: {type: A2A}, weight: -1.0, weight_profile: constant, delay: 1, plasticity: long}
plasticity:
  short: {rule: antisymmetric, S_a: 0.3, S_b: 0.5, tau_a: 3.0, tau_b: 3.0, pre_window: 5, post_window: 5,
          w_min_exc: 0.0, w_max_exc: 8.0, w_min_inh: 0.0, w_max_inh: -8.0}
  long: {rule: antisymmetric, S_a: 0.05, S_b: 0.08, tau_a: 15.0, tau_b: 12.0, pre_window: 30, post_window: 30,
         w_min_exc: 0.0, w_max_exc: 1.2, w_min_inh: 0.0, w_max_inh: -1.1}
"""


@pytest.fixture
def yaml_path(tmp_path):
    path = tmp_path / "two_rules.yaml"
    path.write_text(TWO_RULES_YAML)
    return path


def _forced(network, spikes: dict[str, list[int]], n_steps: int) -> tuple[np.ndarray, np.ndarray]:
    """A current that keeps every neuron from firing on its own (synaptic input cannot lift it either) and
    forced spikes of neuron 0 of each population at the given steps: the spikes do not depend on weights."""
    istim = np.full((n_steps, network.n_neurons), -50.0, np.float32)
    fstim = np.zeros((n_steps, network.n_neurons), bool)
    for population, steps in spikes.items():
        fstim[steps, network.populations[population].start] = True
    return istim, fstim


def test_each_projection_learns_with_its_own_rule_by_hand(yaml_path) -> None:
    network = compile_network(load_network_spec(yaml_path), 0)
    assert network.stdp_rules == ("short", "long")
    # a and b fire 6 steps before c's spike at 40 (arrivals: a at 34, b at 35) and again 4 steps after it
    istim, fstim = _forced(network, {"a": [33, 43], "b": [32, 42], "c": [40]}, 100)
    sim = Simulation.from_network(network)
    spikes = sim.run(100, istim, fstim)
    assert sorted(zip(spikes.steps.tolist(), spikes.neurons.tolist(), strict=True)) == sorted(
        [(33, 0), (43, 0), (32, 12), (42, 12), (40, 24)])
    before = sim.get_state()["weight_fixed"]
    sim.apply_stdp(1.0)  # fix(1.0) · acc >> 20 = acc: the change is the accumulated table values
    change = sim.get_state()["weight_fixed"] - before

    def value(rule: str, dt: float) -> int:  # the rule at Δt = t_post − t_arrival, as float32, in Q11.20
        p = {"short": (0.3, 0.5, 3.0, 3.0), "long": (0.05, 0.08, 15.0, 12.0)}[rule]
        v = p[1] * np.exp(-dt / p[3]) if dt > 0 else -p[0] * np.exp(-abs(dt) / p[2])
        return int(to_fixed(np.float32(v)))

    a_c, b_c = (network.projections[name].as_slice() for name in ("a_c", "b_c"))
    from_a0 = network.synapses.source[a_c] == network.populations["a"].start
    from_b0 = network.synapses.source[b_c] == network.populations["b"].start
    to_c0 = network.synapses.target == network.populations["c"].start
    # short (windows 5): a's arrival 6 steps before is outside the prefire window; 4 after → postfire
    assert change[a_c][from_a0 & to_c0[a_c]].tolist() == [value("short", -4)]
    # long (windows 30): b's arrivals (delay 2: at 34 and 44) 6 before and 4 after: potentiation and
    # depression add
    assert change[b_c][from_b0 & to_c0[b_c]].tolist() == [value("long", 6) + value("long", -4)]
    # every other synapse of a_c, b_c saw no pair (their pre or post neuron never fired)
    assert not change[a_c][~(from_a0 & to_c0[a_c])].any() and not change[b_c][~(from_b0 & to_c0[b_c])].any()
    # c → b (rule long, inhibitory): b's spikes at 32 and 42 each paired with c's arrival at 41
    c_b = network.projections["c_b"].as_slice()
    into_b0 = (network.synapses.target[c_b] == network.populations["b"].start) & (
        network.synapses.source[c_b] == network.populations["c"].start)
    assert change[c_b][into_b0].tolist() == [value("long", 1) + value("long", -9)]
    assert np.count_nonzero(change) == 3


@pytest.mark.parametrize("closed_window", [False, True])
def test_two_rules_equal_two_single_rule_networks(yaml_path, closed_window: bool) -> None:
    """The network with both rules, and each rule alone (the other projections static), on the same forced
    spikes and per-neuron rewards: each projection ends with the same weights, bit for bit."""
    both = compile_network(load_network_spec(yaml_path), 0)
    alone = {
        "short": compile_network(load_network_spec(yaml_path, ["projections.b_c.plasticity=null",
                                                                "projections.c_b.plasticity=null"]), 0),
        "long": compile_network(load_network_spec(yaml_path, ["projections.a_c.plasticity=null"]), 0),
    }
    rng = np.random.default_rng(5)
    iterations = []
    for _ in range(6):
        istim = np.full((80, both.n_neurons), -50.0, np.float32)
        fstim = rng.random((80, both.n_neurons)) < 0.06
        iterations.append((istim, fstim, rng.choice([-1.0, 0.5, 1.0, 2.0], both.n_neurons).astype(np.float32)))

    def run(network) -> tuple[np.ndarray, np.ndarray]:
        sim = Simulation.from_network(network)
        spikes = []
        for istim, fstim, reward in iterations:
            spikes.append(sim.run(80, istim, fstim, closed_window=closed_window).as_array())
            sim.apply_stdp(reward)
        return np.concatenate(spikes), sim.weights

    spikes, weights = run(both)
    assert spikes.shape[0] > 100
    for rule, network in alone.items():
        alone_spikes, alone_weights = run(network)
        assert np.array_equal(spikes, alone_spikes)  # forced: the same spikes whatever the weights
        for name, projection_rule in both.plasticity.items():
            part = both.projections[name].as_slice()
            if projection_rule == rule:
                assert np.array_equal(weights[part], alone_weights[part]), (rule, name)
                assert not np.array_equal(weights[part], both.synapses.weight[part]), (rule, name)
    # the two rules' bounds hold: long keeps b → c in [0, 1.2] and c → b in [-1.1, 0]
    assert weights[both.projections["b_c"].as_slice()].max() <= 1.2
    assert weights[both.projections["c_b"].as_slice()].min() >= np.float32(-1.1)
