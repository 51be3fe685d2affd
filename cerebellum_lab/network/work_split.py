"""How the run kernel's work is split over threads: neuron blocks and STDP work items.

Why no split can change a result (``tests/network/test_threads.py`` checks spikes, weights and accumulators
on 1, 2 and 3 threads, on the NeMo cases and on the cerebellum):

* every neuron's update (input current, the four Izhikevich sub-steps or LIF's one step, forced firing,
  reset, history) reads and writes only that neuron's state, with the same operations in the same order
  on any thread; the neurons are split into fixed blocks (``prange`` over blocks, a plain loop inside, so
  the inner loop vectorises), none straddling two dynamics;
* spike delivery adds integer (Q11.20) weights into int64 sums: integer addition is associative, so any
  order gives the same sums (it stays serial: a sparse network delivers few spikes per step);
* STDP writes one value per (source, delay) pair, then adds it into the accumulator of each synapse of a
  target that fired: every synapse's accumulator is written by exactly one work item, in the same order
  of steps on any thread count;
* the spikes of a step are reported in ascending neuron order: each block counts its spikes, a serial
  prefix sum gives each block its offset, and the blocks write their spikes there;
* ``apply_stdp`` changes each plastic weight from its own accumulator only.
"""

from __future__ import annotations

import numpy as np

__all__ = ["STDP_CHUNK", "block_bounds", "dynamics_blocks", "stdp_work_capacity"]

#: Plastic synapses of one fired target are split into work items of at most this many synapses.
STDP_CHUNK = 4096


def block_bounds(n: int, n_blocks: int) -> np.ndarray:
    """int64 [n_blocks + 1] bounds of ``n_blocks`` contiguous neuron blocks of near-equal size."""
    n_blocks = max(1, min(int(n_blocks), max(1, n)))
    return np.linspace(0, n, n_blocks + 1).round().astype(np.int64)


def dynamics_blocks(dynamics: np.ndarray, n_blocks: int) -> tuple[np.ndarray, np.ndarray]:
    """About ``n_blocks`` neuron blocks that never straddle two dynamics: (bounds int64 [B + 1], each
    block's dynamics id int64 [B]).

    A block is updated by one call of its dynamics' range update (``dynamics.dispatch_for``), so it must lie
    in one range of ``NeuronArrays.dynamics``. Each range gets blocks in proportion to its size, at least one
    (``n_blocks`` = 1: one block per range, the serial kernel's split); a network of one dynamics gets exactly
    :func:`block_bounds`."""
    ranges = np.asarray(dynamics, np.int64).reshape(-1, 3)
    n = int(ranges[-1, 2]) if ranges.shape[0] else 0
    if ranges.shape[0] <= 1:
        kind = int(ranges[0, 0]) if ranges.shape[0] else 0
        bounds = block_bounds(n, n_blocks)
        return bounds, np.full(bounds.size - 1, kind, np.int64)
    bounds, kinds = [np.zeros(1, np.int64)], []
    for kind, start, stop in ranges.tolist():
        if stop == start:
            continue
        share = block_bounds(stop - start, max(1, round(n_blocks * (stop - start) / max(n, 1))))
        bounds.append(share[1:] + start)
        kinds.append(np.full(share.size - 1, kind, np.int64))
    if not kinds:
        return np.zeros(2, np.int64), np.zeros(1, np.int64)
    return np.concatenate(bounds), np.concatenate(kinds)


def stdp_work_capacity(target_ptr: np.ndarray, plastic_ptr: np.ndarray) -> int:
    """The most STDP work items a step can have: every plastic target's synapses, in chunks."""
    sizes = np.diff(np.asarray(plastic_ptr, np.int64))
    return int(np.sum((sizes + STDP_CHUNK - 1) // STDP_CHUNK)) + 1
