"""Synapse layout for the engine: compressed sparse rows by source neuron.

The engine delivers a spike the way NeMo's CPU backend does: each source neuron keeps one row per
delay, and a 64-bit firing history selects which of those rows deliver in a step. The layout here is
therefore sorted by source, then delay, then input order (input order is kept inside a row so the
layout is deterministic; the delivered sums do not depend on it because NeMo accumulates them in
exact integer arithmetic).

``build_csr`` is a pure function of the arrays, so the compiler can store its result in a compiled
network and the engine can rebuild it identically from the same arrays.
"""

from __future__ import annotations

from dataclasses import dataclass, fields

import numpy as np

from cerebellum_lab.network.arrays import MAX_DELAY, SynapseArrays


@dataclass(frozen=True)
class CsrSynapses:
    """S synapses of an N-neuron network in CSR order (source, delay, input order).

    Arrays indexed by CSR position ``k`` (``[S]``): ``source``, ``target`` (int32), ``delay`` (int32),
    ``weight`` (float32, as given), ``plastic`` (bool).

    ``order`` (int64 [S]): input index of the synapse at CSR position k (``csr = input[order]``);
    ``position`` (int64 [S]): CSR position of input synapse i (the inverse permutation).

    ``offsets`` (int64 [N+1]): the synapses of source n are ``offsets[n]:offsets[n+1]``.
    ``row_ptr`` (int64 [N*64+1]): the synapses of source n with delay d (1 ... 64) are
    ``row_ptr[n*64+d-1] : row_ptr[n*64+d]``; ``delay_mask`` (uint64 [N]) has bit d-1 set when that
    row is non-empty, so ``history & delay_mask`` names the rows that deliver in a step.

    The plastic synapses are grouped by STDP rule first (``n_rules`` R ≥ 1 tables; one, NeMo's case,
    makes every ``[R…]`` array below the one-rule layout): ``plastic_index`` (int64 [Sp]): CSR positions
    of the plastic synapses grouped by rule, then target, then CSR position; ``plastic_ptr`` (int64
    [R·N+1]): the plastic synapses of rule r onto neuron n are
    ``plastic_index[plastic_ptr[r·N+n]:plastic_ptr[r·N+n+1]]``; ``plastic_targets`` (int32): for each
    rule, the neurons with at least one plastic incoming synapse of that rule, ascending, rule r's being
    ``plastic_targets[target_ptr[r]:target_ptr[r+1]]``.

    ``pair_source``, ``pair_delay`` (int32 [Np]): the distinct (rule, source, delay) triples of the
    plastic synapses, rule r's being ``pair_ptr[r]:pair_ptr[r+1]``, and ``plastic_pair`` (int32 [Sp])
    the pair of each plastic synapse. An STDP evaluation at a given step depends only on the arrival
    history of a synapse, i.e. on its (source, delay), and on its rule's table, so when several
    postsynaptic spikes are evaluated in one step the engine computes each pair once.
    """

    n_neurons: int
    source: np.ndarray
    target: np.ndarray
    delay: np.ndarray
    weight: np.ndarray
    plastic: np.ndarray
    order: np.ndarray
    position: np.ndarray
    offsets: np.ndarray
    row_ptr: np.ndarray
    delay_mask: np.ndarray
    n_rules: int
    plastic_index: np.ndarray
    plastic_ptr: np.ndarray
    plastic_targets: np.ndarray
    target_ptr: np.ndarray
    plastic_pair: np.ndarray
    pair_source: np.ndarray
    pair_delay: np.ndarray
    pair_ptr: np.ndarray

    @property
    def n_synapses(self) -> int:
        return int(self.source.shape[0])

    @property
    def n_plastic(self) -> int:
        return int(self.plastic_index.shape[0])

    @property
    def nbytes(self) -> int:
        """Bytes held by all arrays of the layout."""
        values = (getattr(self, f.name) for f in fields(self))
        return sum(value.nbytes for value in values if isinstance(value, np.ndarray))


def _frozen(array: np.ndarray, dtype) -> np.ndarray:
    out = np.ascontiguousarray(array, dtype=dtype).copy()
    out.setflags(write=False)
    return out


def build_csr(synapses: SynapseArrays, n_neurons: int) -> CsrSynapses:
    """Lay out ``synapses`` by source, delay and input order for an ``n_neurons`` network.

    Raises ValueError for a source or target outside ``0 ... n_neurons-1`` or a delay outside
    ``1 ... 64`` (NeMo's CPU backend limits), since the row index would be wrong for those.
    """
    n = int(n_neurons)
    if n < 0:
        raise ValueError(f"n_neurons must be >= 0, got {n}")
    source = np.asarray(synapses.source, dtype=np.int64)
    target = np.asarray(synapses.target, dtype=np.int64)
    delay = np.asarray(synapses.delay, dtype=np.int64)
    s = source.shape[0]
    for name, values, low, high in (
        ("source", source, 0, n - 1),
        ("target", target, 0, n - 1),
        ("delay", delay, 1, MAX_DELAY),
    ):
        if s and (values.min() < low or values.max() > high):
            bad = int(np.flatnonzero((values < low) | (values > high))[0])
            raise ValueError(
                f"synapse {name} must be in {low} ... {high}; synapse {bad} has {name} {int(values[bad])}"
            )

    order = np.lexsort((np.arange(s), delay, source)).astype(np.int64)
    position = np.empty(s, np.int64)
    position[order] = np.arange(s, dtype=np.int64)
    src_c = source[order]
    tgt_c = target[order]
    del_c = delay[order]
    plastic_c = np.asarray(synapses.plastic, dtype=np.bool_)[order]

    offsets = np.zeros(n + 1, np.int64)
    np.cumsum(np.bincount(src_c, minlength=n), out=offsets[1:])
    row_counts = np.bincount(src_c * MAX_DELAY + (del_c - 1), minlength=n * MAX_DELAY)
    row_ptr = np.zeros(n * MAX_DELAY + 1, np.int64)
    np.cumsum(row_counts, out=row_ptr[1:])
    bits = np.left_shift(np.uint64(1), np.arange(MAX_DELAY, dtype=np.uint64))
    nonempty = row_counts.reshape(n, MAX_DELAY) > 0
    delay_mask = np.bitwise_or.reduce(np.where(nonempty, bits, np.uint64(0)), axis=1).astype(np.uint64)

    pl = np.flatnonzero(plastic_c).astype(np.int64)
    rule_c = np.asarray(synapses.rule, dtype=np.int64)[order][pl]
    n_rules = int(rule_c.max()) + 1 if pl.size else 1
    pl_order = np.lexsort((pl, tgt_c[pl], rule_c))
    pl, rule_c = pl[pl_order], rule_c[pl_order]
    group = rule_c * n + tgt_c[pl]  # (rule, target): row of plastic_ptr
    plastic_ptr = np.zeros(n_rules * n + 1, np.int64)
    np.cumsum(np.bincount(group, minlength=n_rules * n), out=plastic_ptr[1:])
    has_plastic = (np.diff(plastic_ptr) > 0).reshape(n_rules, n)
    plastic_targets = np.concatenate([np.flatnonzero(row) for row in has_plastic])
    target_ptr = np.concatenate([[0], np.cumsum(has_plastic.sum(axis=1))])
    pair_key = (rule_c * n + src_c[pl]) * MAX_DELAY + (del_c[pl] - 1)
    pair_keys, plastic_pair = np.unique(pair_key, return_inverse=True)
    pair_rule = pair_keys // (n * MAX_DELAY) if n else pair_keys
    pair_ptr = np.searchsorted(pair_rule, np.arange(n_rules + 1))

    return CsrSynapses(
        n_neurons=n,
        source=_frozen(src_c, np.int32),
        target=_frozen(tgt_c, np.int32),
        delay=_frozen(del_c, np.int32),
        weight=_frozen(np.asarray(synapses.weight, dtype=np.float32)[order], np.float32),
        plastic=_frozen(plastic_c, np.bool_),
        order=_frozen(order, np.int64),
        position=_frozen(position, np.int64),
        offsets=_frozen(offsets, np.int64),
        row_ptr=_frozen(row_ptr, np.int64),
        delay_mask=_frozen(delay_mask, np.uint64),
        n_rules=n_rules,
        plastic_index=_frozen(pl, np.int64),
        plastic_ptr=_frozen(plastic_ptr, np.int64),
        plastic_targets=_frozen(plastic_targets, np.int32),
        target_ptr=_frozen(target_ptr, np.int64),
        plastic_pair=_frozen(plastic_pair.reshape(-1), np.int32),
        pair_source=_frozen(pair_keys // MAX_DELAY % max(n, 1), np.int32),
        pair_delay=_frozen(pair_keys % MAX_DELAY + 1, np.int32),
        pair_ptr=_frozen(pair_ptr, np.int64),
    )
