"""The run and apply kernels over several threads, bit for bit the serial ones of :mod:`.kernels`.

Why the results cannot depend on the thread count or the schedule:

* every neuron's update (input current, the four Izhikevich sub-steps or LIF's one step, forced firing,
  reset, history) reads and writes only that neuron's state, with the same operations in the same order
  as the serial kernel; the neurons are split into fixed blocks (``prange`` over blocks, a plain loop
  inside, so the inner loop vectorises as the serial one does), none straddling two dynamics;
* spike delivery adds integer (Q11.20) weights into int64 sums: integer addition is associative, so
  any order gives the same sums. It stays serial (a sparse network delivers few spikes per step, and
  the scan over sources is cheap next to the neuron update);
* STDP writes one value per (source, delay) pair, then adds it into the accumulator of each synapse
  of a target that fired: every synapse's accumulator is written by exactly one work item, in the same
  order of steps as the serial kernel;
* the spikes of a step are reported in ascending neuron order: each block counts its spikes, a serial
  prefix sum gives each block its offset, and the blocks write their spikes there;
* ``apply_stdp`` changes each plastic weight from its own accumulator only.

``tests/network/test_threads.py`` checks spikes, weights and accumulators against the serial kernel
on 1, 2 and 3 threads, on the NeMo cases and on the cerebellum.
"""

from __future__ import annotations

from collections.abc import Iterable
from typing import Any

import numba
import numpy as np

from cerebellum_lab.network.dynamics import (
    _F32_ZERO,
    _U64_ONE,
    _U64_ZERO,
    IZHIKEVICH,
    _update_izhikevich_range,
    dispatch_for,
    dynamics_key,
)
from cerebellum_lab.network.kernels import (
    _LUT_STRIDE,
    _accumulate,
    _bits_since,
    _deliver,
    _first_non_finite,
    _pair_values,
)

__all__ = ["THREADED_RUN_KERNELS", "block_bounds", "dynamics_blocks", "stdp_work_capacity", "threaded_apply_kernel",
           "threaded_run_kernel", "threaded_run_kernel_for"]

#: Plastic synapses of one fired target are split into work items of at most this many synapses.
_STDP_CHUNK = 4096


def block_bounds(n: int, n_blocks: int) -> np.ndarray:
    """int64 [n_blocks + 1] bounds of ``n_blocks`` contiguous neuron blocks of near-equal size."""
    n_blocks = max(1, min(int(n_blocks), max(1, n)))
    return np.linspace(0, n, n_blocks + 1).round().astype(np.int64)


def dynamics_blocks(dynamics: np.ndarray, n_blocks: int) -> tuple[np.ndarray, np.ndarray]:
    """About ``n_blocks`` neuron blocks that never straddle two dynamics: (bounds int64 [B + 1], each
    block's dynamics id int64 [B]).

    A block is updated by one call of its dynamics' range update (``dynamics.dispatch_for``), so it must lie
    in one range of ``NeuronArrays.dynamics``. Each range gets blocks in proportion to its size, at least one;
    a network of one dynamics gets exactly :func:`block_bounds` (the blocks, and so the speed, of the
    Izhikevich-only engine)."""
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
    return int(np.sum((sizes + _STDP_CHUNK - 1) // _STDP_CHUNK)) + 1


def _make_threaded_run_kernel(update_block):
    """The threaded run kernel with ``update_block`` as each block's step 2 (a block lies in one range of one
    dynamics): ``dynamics._update_izhikevich_range`` for networks of Izhikevich neurons only, which never
    compiles another dynamics, or the dispatch over a network's set (:func:`threaded_run_kernel_for`, as
    ``kernels._make_run_kernel``)."""

    @numba.njit(nogil=True, parallel=True)
    def threaded_run_kernel(neurons, synapses, stdp, stdp_on, istim, has_istim, fstim, has_fstim, t0, t1, spk_step,
                            spk_neuron, n_spk, step_base, stdp_t_start, blocks, block_dynamics, block_count, item_lo,
                            item_hi):
        """``kernels._run_kernel`` over threads: the same arguments, plus the neuron ``blocks`` (int64
        [B + 1]) and each block's dynamics (``block_dynamics``, int64 [B]: :func:`dynamics_blocks`, a block
        never straddles two dynamics), a per-block spike count scratch ``block_count`` (int64 [B]) and the STDP
        work-item scratch ``item_lo``, ``item_hi`` (int64, :func:`stdp_work_capacity`). Same return value."""
        params, _, bias, v, u, hist, current, fired = neurons
        delay_mask, row_ptr, slot, wfix, isum = synapses
        n_post = stdp.n_post
        n_rules = n_post.shape[0]
        n = v.shape[0]
        n_blocks = blocks.shape[0] - 1
        cap = spk_step.shape[0]
        lut_size = _LUT_STRIDE * _LUT_STRIDE
        # the STDP arrays as locals: Numba's parallel loops read and write plain arrays, not tuple fields
        plastic_targets, target_ptr, plastic_ptr, plastic_pair = (stdp.plastic_targets, stdp.target_ptr,
                                                                  stdp.plastic_ptr, stdp.plastic_pair)
        pair_source, pair_shift = stdp.pair_source, stdp.pair_shift
        pair_window, pair_dw = stdp.pair_window, stdp.pair_dw
        pair_ptr, stdp_acc, stdp_lut = stdp.pair_ptr, stdp.stdp_acc, stdp.stdp_lut

        for t in range(t0, t1):
            if n_spk + n > cap:
                return t, n_spk, -1

            # 1. deliver (serial; integer sums, so the order never matters)
            _deliver(hist, delay_mask, row_ptr, slot, wfix, isum)

            # 2. every neuron of a block: input current, its dynamics' update, forced firing, reset, history
            xs = istim[t] if has_istim else istim[0]
            fs = fstim[t] if has_fstim else fstim[0]
            for blk in numba.prange(n_blocks):
                block_count[blk] = update_block(block_dynamics[blk], params, blocks[blk], blocks[blk + 1], bias, v,
                                                u, hist, current, fired, isum, xs, fs)

            # 3. STDP, rule by rule: one value per (source, delay) pair, then the fired targets' synapses
            if stdp_on:
                t_abs = np.int64(step_base + t)
                for r in range(n_rules):
                    if t_abs - n_post[r] < stdp_t_start:
                        continue
                    fired_bit = np.uint64(n_post[r])
                    in_window = _bits_since(t_abs - stdp_t_start)
                    any_post = _U64_ZERO
                    for j in range(target_ptr[r], target_ptr[r + 1]):
                        any_post |= hist[plastic_targets[j]] >> fired_bit
                    if not any_post & _U64_ONE:
                        continue
                    pot_bits, dep_bits = stdp.pot_bits[r], stdp.dep_bits[r]
                    pre_post_bits, post_pre_bits = stdp.pre_post_bits[r], stdp.post_pre_bits[r]
                    lut_base = r * lut_size
                    p_lo = pair_ptr[r]
                    n_pairs = pair_ptr[r + 1] - p_lo
                    n_pair_blocks = min(n_blocks, n_pairs // 256 + 1)
                    lut = stdp_lut[lut_base:lut_base + lut_size]
                    for pblk in numba.prange(n_pair_blocks):
                        lo = p_lo + (n_pairs * pblk) // n_pair_blocks
                        hi = p_lo + (n_pairs * (pblk + 1)) // n_pair_blocks
                        _pair_values(hist, pair_source[lo:hi], pair_shift[lo:hi], pair_window[lo:hi], pair_dw[lo:hi],
                                     lut, _U64_ZERO, in_window, pot_bits, dep_bits, pre_post_bits, post_pre_bits)
                    row = r * n
                    n_items = 0
                    for j in range(target_ptr[r], target_ptr[r + 1]):
                        post = plastic_targets[j]
                        if (hist[post] >> fired_bit) & _U64_ONE:
                            s = plastic_ptr[row + post]
                            end = plastic_ptr[row + post + 1]
                            while s < end:
                                item_lo[n_items] = s
                                item_hi[n_items] = min(s + _STDP_CHUNK, end)
                                n_items += 1
                                s += _STDP_CHUNK
                    for item in numba.prange(n_items):
                        lo, hi = item_lo[item], item_hi[item]
                        _accumulate(stdp_acc[lo:hi], plastic_pair[lo:hi], pair_dw)

            # 4. report firings in ascending neuron order: each block writes at its offset
            step_abs = np.int32(step_base + t)
            offset = n_spk
            for blk in range(n_blocks):
                count = block_count[blk]
                block_count[blk] = offset
                offset += count
            for blk in numba.prange(n_blocks):
                k = block_count[blk]
                for i in range(blocks[blk], blocks[blk + 1]):
                    if fired[i]:
                        spk_step[k] = step_abs
                        spk_neuron[k] = i
                        k += 1
            n_spk = offset

            bad = 0
            for blk in numba.prange(n_blocks):
                for i in range(blocks[blk], blocks[blk + 1]):
                    bad += 1 if (v[i] - v[i] != _F32_ZERO) | (u[i] - u[i] != _F32_ZERO) else 0
            if bad:
                return t + 1, n_spk, _first_non_finite(v, u)
        return t1, n_spk, -1

    return threaded_run_kernel


threaded_run_kernel = _make_threaded_run_kernel(_update_izhikevich_range)
#: the threaded run kernel of each set of dynamics a network has used, built on first use (as ``kernels.RUN_KERNELS``)
THREADED_RUN_KERNELS: dict[tuple[int, ...], Any] = {(IZHIKEVICH,): threaded_run_kernel}


def threaded_run_kernel_for(kinds: Iterable[int]) -> Any:
    """:data:`threaded_run_kernel` for Izhikevich alone, else the threaded kernel of that set of dynamics, built
    on ``dynamics.dispatch_for`` and cached by the set (``kernels.run_kernel_for``'s rule)."""
    key = dynamics_key(kinds)
    kernel = THREADED_RUN_KERNELS.get(key)
    if kernel is None:
        kernel = THREADED_RUN_KERNELS[key] = _make_threaded_run_kernel(dispatch_for(key))
    return kernel


@numba.njit(nogil=True, parallel=True)
def threaded_apply_kernel(wfix, plastic_index, plastic_ptr, stdp_acc, fx_reward, bounds):
    """``kernels._apply_kernel`` over threads (each synapse's weight from its own accumulator)."""
    n = fx_reward.shape[0]
    for r in range(bounds.shape[0]):
        min_e, max_e, min_i, max_i = bounds[r, 0], bounds[r, 1], bounds[r, 2], bounds[r, 3]
        row = r * n
        for post in numba.prange(n):
            fx = np.int64(fx_reward[post])
            for s in range(plastic_ptr[row + post], plastic_ptr[row + post + 1]):
                pos = plastic_index[s]
                w_old = wfix[pos]
                w_diff = np.int32((fx * np.int64(stdp_acc[s])) >> 20)
                w_sum = np.int32(np.int64(w_old) + np.int64(w_diff))
                w_new = np.int32(0)
                if w_old > 0:
                    w_new = np.int32(min(max_e, max(np.int64(w_sum), min_e)))
                elif w_old < 0:
                    w_new = np.int32(min(min_i, max(np.int64(w_sum), max_i)))
                wfix[pos] = w_new
                stdp_acc[s] = 0
