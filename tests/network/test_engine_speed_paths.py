"""The engine's fast STDP path (lookup table, per-pair caching) against an independent reference.

The reference below is NeMo's rule written out per synapse in plain Python integers (no kernel, no
lookup table, no pair caching): a postsynaptic spike P steps ago is evaluated against the arrivals
``(history[source] >> delay)`` of each plastic incoming synapse; in each sign group the nearest
prefire and postfire arrival are found by scanning bits, a tie contributes nothing, and the int32
accumulator wraps. ``apply_stdp`` is checked against ``w += (fix(reward) * acc) >> 20``, clamped per
sign. The engine is stepped one step per ``run`` call so its state can be read between steps; a
single long ``run`` must then give the same spikes and state.
"""

from __future__ import annotations

import numpy as np
import pytest

from cerebellum_lab.network.arrays import NeuronArrays, StdpTable, SynapseArrays
from cerebellum_lab.network.compiler import compile_network
from cerebellum_lab.network.engine import KERNELS, Simulation, to_fixed
from cerebellum_lab.network.loading import load_network_spec

MASK32 = (1 << 32) - 1


def _wrap32(x: int) -> int:
    x &= MASK32
    return x - (1 << 32) if x >= 1 << 31 else x


class _Rule:
    """One STDP table as NeMo's rule reads it, in Python integers."""

    def __init__(self, stdp: StdpTable) -> None:
        pre = np.asarray(stdp.prefire, np.float32)
        post = np.asarray(stdp.postfire, np.float32)
        self.n_pre, self.n_post = int(pre.size), int(post.size)
        self.pre_fix = [int(x) for x in to_fixed(pre)]
        self.post_fix = [int(x) for x in to_fixed(post)]
        # groups by the sign of the float value: bit k < P is postfire[P-1-k], bit P+j is prefire[j]
        window = list(post[::-1]) + list(pre)
        self.groups = [
            sum(1 << k for k, x in enumerate(window) if x > 0),
            sum(1 << k for k, x in enumerate(window) if x < 0),
        ]
        self.window = (1 << (self.n_pre + self.n_post)) - 1
        self.bounds = [int(x) for x in to_fixed(np.asarray(stdp.bounds, np.float32))]

    def group_value(self, g: int) -> int:
        p = self.n_post
        dt_pre = next((j for j in range(self.n_pre) if g >> (p + j) & 1), None)
        dt_post = next((j for j in range(p) if g >> (p - 1 - j) & 1), None)
        if dt_pre is not None and (dt_post is None or dt_pre < dt_post):
            return self.pre_fix[dt_pre]
        if dt_post is not None and (dt_pre is None or dt_post < dt_pre):
            return self.post_fix[dt_post]
        return 0


class ReferenceStdp:
    """NeMo's STDP accumulation and apply rule, per synapse, in Python integers (input order); each plastic
    synapse reads the table of its rule (``SynapseArrays.rule``): one table is NeMo's one function."""

    def __init__(self, synapses: SynapseArrays, stdp: StdpTable | tuple[StdpTable, ...]) -> None:
        self.source = [int(x) for x in synapses.source]
        self.target = [int(x) for x in synapses.target]
        self.delay = [int(x) for x in synapses.delay]
        self.rule = [int(x) for x in synapses.rule]
        self.plastic = np.flatnonzero(np.asarray(synapses.plastic)).tolist()
        self.rules = [_Rule(t) for t in ((stdp,) if isinstance(stdp, StdpTable) else stdp)]

    def accumulate(self, history: np.ndarray, acc: list[int]) -> None:
        """One step's evaluation, from the firing history right after the step."""
        hist = [int(h) for h in history]
        for i in self.plastic:
            rule = self.rules[self.rule[i]]
            if not hist[self.target[i]] >> rule.n_post & 1:
                continue
            d = self.delay[i]
            arrivals = (hist[self.source[i]] >> d) & rule.window if d < 64 else 0
            dw = sum(rule.group_value(arrivals & g) for g in rule.groups)
            acc[i] = _wrap32(acc[i] + dw)

    def apply(self, wfix: list[int], acc: list[int], reward: np.ndarray) -> None:
        fx = [int(x) for x in to_fixed(reward)]
        for i in self.plastic:
            min_e, max_e, min_i, max_i = self.rules[self.rule[i]].bounds
            w_old = wfix[i]
            w_sum = _wrap32(w_old + _wrap32((fx[self.target[i]] * acc[i]) >> 20))
            if w_old > 0:
                wfix[i] = min(max_e, max(w_sum, min_e))
            elif w_old < 0:
                wfix[i] = min(min_i, max(w_sum, max_i))
            acc[i] = 0


def _check_against_reference(sim: Simulation, ref: ReferenceStdp, stimuli, rewards) -> tuple[list, dict]:
    """Step ``sim`` one step per call; compare accumulators every step and weights after each apply."""
    state = sim.get_state()
    wfix = [int(x) for x in state["weight_fixed"]]
    acc = [int(x) for x in state["stdp_accumulator"]]
    spikes = []
    for (istim, fstim), reward in zip(stimuli, rewards, strict=True):
        for t in range(istim.shape[0]):
            spikes.append(sim.run(1, istim[t : t + 1], fstim[t : t + 1]).as_array())
            state = sim.get_state()
            ref.accumulate(state["history"], acc)
            assert state["stdp_accumulator"].tolist() == acc, f"accumulators differ at step {sim.step - 1}"
        sim.apply_stdp(reward)
        ref.apply(wfix, acc, np.broadcast_to(np.asarray(reward, np.float32), (sim.n_neurons,)))
        state = sim.get_state()
        assert state["weight_fixed"].tolist() == wfix, f"weights differ after apply at step {sim.step}"
        assert not state["stdp_accumulator"].any()
    return spikes, state


def _single_calls_equal_one_run(make_sim, stimuli, rewards, spikes, state) -> None:
    sim = make_sim()
    long_spikes = []
    for (istim, fstim), reward in zip(stimuli, rewards, strict=True):
        long_spikes.append(sim.run(istim.shape[0], istim, fstim).as_array())
        sim.apply_stdp(reward)
    assert np.array_equal(np.concatenate(long_spikes), np.concatenate(spikes))
    for key, value in sim.get_state().items():
        assert np.array_equal(value, state[key]), key


def test_small_network_mixed_delays_signs_and_windows() -> None:
    """Delays 1 ... 64 (64: nothing arrives in the window), multapses, inhibitory plastic synapses,
    asymmetric windows with zero and mixed-sign table entries, scalar and per-neuron rewards."""
    rng = np.random.default_rng(7)
    n = 40
    neurons = NeuronArrays.create(
        [0.02] * n, [0.2] * n, [-65.0] * n, [8.0] * n, [-65.0] * n, [-13.0] * n, bias=[0.0] * n
    )
    s = 900
    source = rng.integers(0, n, s)
    target = rng.integers(0, n, s)
    target[:30] = target[30:60]  # multapses: same (source, delay, target) several times
    source[:30] = source[30:60]
    delay = rng.choice([1, 1, 2, 3, 5, 17, 40, 63, 64], s)
    delay[:30] = delay[30:60]
    weight = rng.uniform(0.5, 6.0, s) * np.where(rng.random(s) < 0.2, -1.0, 1.0)
    weight[:5] = 0.0
    plastic = rng.random(s) < 0.8
    synapses = SynapseArrays.create(source, target, delay, weight, plastic)
    stdp = StdpTable.create([0.3, -0.1, 0.0, 0.25, 0.125], [-0.2, 0.05, 0.0], [0.0, 8.0, 0.0, -8.0])
    stimuli = [(rng.normal(6.0, 4.0, (60, n)).astype(np.float32), rng.random((60, n)) < 0.03) for _ in range(5)]
    rewards = [1.0, rng.normal(0.0, 1.0, n).astype(np.float32), -0.5, np.zeros(n, np.float32), 2.0]

    def make() -> Simulation:
        return Simulation(neurons, synapses, stdp)

    spikes, state = _check_against_reference(make(), ReferenceStdp(synapses, stdp), stimuli, rewards)
    assert sum(len(x) for x in spikes) > 100
    _single_calls_equal_one_run(make, stimuli, rewards, spikes, state)
    for name, kernel in KERNELS.items():
        # the closed-window kernel runs only for closed windows (tests/network/test_stdp_window.py), the
        # threaded ones only on more than one thread (tests/network/test_threads.py), those of another set of
        # dynamics (``run[izhikevich+lif]``, ...) only for such networks (tests/network/test_neuron_models.py)
        if name in ("close_window", "threaded_run", "threaded_apply_stdp") or "[" in name:
            assert len(kernel.signatures) <= 1, name
        else:
            assert len(kernel.signatures) == 1, name


@pytest.mark.parametrize(
    "overrides", [(), ("projections.MF_GC.connector.type=RandPerAssembly", "projections.MF_GC.connector.n=1")]
)
def test_paper_cerebellum_against_reference(overrides) -> None:
    """The real YAML cerebellum (GC→PC plastic, windows 20 + 20), per-neuron push-pull rewards."""
    net = compile_network(load_network_spec("cerebellum", list(overrides)), 0)
    rng = np.random.default_rng(3)
    n = net.n_neurons
    mf, io, pc = (net.populations[name].as_slice() for name in ("MF", "IO", "PC"))
    stimuli, rewards = [], []
    for _ in range(3):
        istim = np.full((80, n), np.nan, np.float32)
        istim[:, mf] = rng.uniform(0.0, 40.0, (1, mf.stop - mf.start)).astype(np.float32)
        fstim = np.zeros((80, n), bool)
        fstim[:, io] = rng.random((80, io.stop - io.start)) < 0.05
        reward = np.zeros(n, np.float32)
        reward[pc] = rng.choice([-1.0, 0.0, 1.0], pc.stop - pc.start).astype(np.float32)
        stimuli.append((istim, fstim))
        rewards.append(reward)
    ref = ReferenceStdp(net.synapses, net.stdp)
    spikes, state = _check_against_reference(Simulation.from_network(net), ref, stimuli, rewards)
    fired = np.concatenate(spikes)[:, 1]
    assert np.isin(fired, np.arange(pc.start, pc.stop)).sum() > 20  # PC spikes were evaluated
    assert not np.array_equal(state["weight_fixed"], Simulation.from_network(net).get_state()["weight_fixed"])
    _single_calls_equal_one_run(lambda: Simulation.from_network(net), stimuli, rewards, spikes, state)


def test_several_rules_each_with_its_own_windows_tables_and_bounds() -> None:
    """Three rules with different P and Q (one without a postfire side), values and bounds, on synapses that
    share sources, delays and targets across rules: every step's accumulators and every apply's weights
    equal the per-synapse reference in which each synapse reads its own rule's table."""
    rng = np.random.default_rng(11)
    n = 36
    neurons = NeuronArrays.create(
        [0.02] * n, [0.2] * n, [-65.0] * n, [8.0] * n, [-65.0] * n, [-13.0] * n, bias=[0.0] * n
    )
    s = 800
    source, target = rng.integers(0, n, s), rng.integers(0, n, s)
    delay = rng.choice([1, 1, 2, 4, 9, 30, 64], s)
    source[:40], target[:40], delay[:40] = source[40:80], target[40:80], delay[40:80]  # same pairs, other rules
    weight = rng.uniform(0.5, 6.0, s) * np.where(rng.random(s) < 0.25, -1.0, 1.0)
    plastic = rng.random(s) < 0.85
    rule = np.where(plastic, rng.integers(0, 3, s), -1)
    synapses = SynapseArrays.create(source, target, delay, weight, plastic, rule)
    tables = (
        StdpTable.create([0.3, -0.1, 0.0, 0.25, 0.125], [-0.2, 0.05, 0.0], [0.0, 8.0, 0.0, -8.0]),
        StdpTable.create(0.05 * np.exp(-np.arange(30) / 10.0), -0.04 * np.exp(-np.arange(1, 12) / 5.0),
                         [0.5, 3.0, -0.25, -5.0]),
        StdpTable.create([-0.15, 0.2, 0.2], [], [0.0, 6.5, 0.0, -6.5]),
    )
    stimuli = [(rng.normal(6.0, 4.0, (50, n)).astype(np.float32), rng.random((50, n)) < 0.03) for _ in range(4)]
    rewards = [1.0, rng.normal(0.0, 1.0, n).astype(np.float32), -0.5, 2.0]

    def make() -> Simulation:
        return Simulation(neurons, synapses, tables)

    spikes, state = _check_against_reference(make(), ReferenceStdp(synapses, tables), stimuli, rewards)
    assert sum(len(x) for x in spikes) > 100
    changed = state["weight_fixed"] != make().get_state()["weight_fixed"]
    assert all(changed[rule == r].any() for r in range(3))  # every rule learnt something
    _single_calls_equal_one_run(make, stimuli, rewards, spikes, state)
    for name, kernel in KERNELS.items():
        assert len(kernel.signatures) <= 1, name
