"""Plasticity taught by another projection: the parallel fibres (GC → PC) taught by the climbing fibres (IO → PC).

The paper's rule (antisymmetric STDP on the PC's own spikes, gated per PC group by a reward) pairs the parallel
fibres with *every* PC spike, those its climbing fibre evokes and those its parallel fibres drive. Its
potentiation then grows with the CF-evoked spikes c and its depression with the PF-driven ones f, and the
weights settle where p·(c + f) = κ·(1 − p)·f (p the share of positive errors in a state, κ the opposite
assembly's reward): a fixed point of the rule, not of the error (measured: one round of a task, then no more
learning; see README, "What the cerebellum adds").

:class:`TaughtRule` is the rule cerebellar models outside the paper use (Marr–Albus–Ito, as in EDLUT's models):
a synapse changes by its parallel fibre's activity *paired with the teacher's spikes* onto its target,
plus a non-associative term per presynaptic spike of the opposite sign::

    Δw_ij = teacher_gain · c_j · n_i − spike_gain · n_i

with n_i the presynaptic spikes of the window and c_j the teacher's spikes onto j in the same window (the
window is the eligibility: the teaching iteration replays the state that caused the error, so the pairing
needs no finer timing). With the paper's sign rule one of the two IO assemblies of a degree of freedom fires
c_max spikes in each teaching window; ``spike_gain = teacher_gain · c_max / 2`` then moves the pair of PC
assemblies in opposite directions by the same amount, whatever their rates: the common mode never drifts and
the fixed point is a zero median error in every state a fibre codes. Weights stay in the projection's bounds.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from cerebellum_lab.network.compiler import CompiledNetwork


@dataclass(frozen=True)
class TaughtRuleSettings:
    """``teacher_gain``: change per (presynaptic spike, teacher spike) pair; ``spike_gain``: change per
    presynaptic spike, of the opposite sign (both in NeMo's weight units; ``teacher_gain`` > 0 potentiates
    where the teacher fires); ``lower``/``upper``: the weights' bounds."""

    teacher_gain: float
    spike_gain: float
    lower: float
    upper: float

    def __post_init__(self) -> None:
        if not 0.0 <= self.lower <= self.upper:
            raise ValueError(f"bounds [{self.lower}, {self.upper}] must satisfy 0 ≤ lower ≤ upper")


class TaughtRule:
    """The rule on one projection (``learner``), taught by the spikes another (``teacher``) delivers to the
    same postsynaptic neurons. Built once per network; :meth:`update` applies one window's change."""

    def __init__(self, network: CompiledNetwork, learner: str, teacher: str, settings: TaughtRuleSettings):
        for name in (learner, teacher):
            if name not in network.projections:
                raise ValueError(f"no projection {name!r}; the network has {sorted(network.projections)}")
        synapses = network.synapses
        learnt = network.projections[learner].as_slice()
        taught = network.projections[teacher].as_slice()
        self.settings = settings
        self.synapses = np.arange(learnt.start, learnt.stop, dtype=np.int64)
        self._pre = synapses.source[learnt].astype(np.int64)
        self._post = synapses.target[learnt].astype(np.int64)
        self._teacher_pre = synapses.source[taught].astype(np.int64)
        self._teacher_post = synapses.target[taught].astype(np.int64)
        self._n = network.n_neurons

    def update(self, simulation: Any, neurons: np.ndarray) -> None:
        """Apply to ``simulation`` the change of one window whose spikes fired ``neurons`` (one entry a spike)."""
        self.update_counts(simulation, np.bincount(neurons, minlength=self._n))

    def update_counts(self, simulation: Any, counts: np.ndarray) -> None:
        """Apply the change of a window whose spike count per neuron was ``counts`` (length: the network's
        neurons): the same change as :meth:`update` of those spikes, for a caller that kept the counts (an
        eligibility trace of the presynaptic activity) instead of running the window again."""
        counts = np.asarray(counts, np.float64)
        if counts.shape != (self._n,):
            raise ValueError(f"counts of {counts.shape} for a network of {self._n} neurons")
        teacher_spikes = np.bincount(self._teacher_post, weights=counts[self._teacher_pre], minlength=self._n)
        n_pre = counts[self._pre]
        s = self.settings
        delta = n_pre * (s.teacher_gain * teacher_spikes[self._post] - s.spike_gain)
        simulation.add_to_weights(self.synapses, delta, s.lower, s.upper)
