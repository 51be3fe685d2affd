"""The engine's serial kernels, with NeMo's exact semantics (NeMo 0.7.2 CPU backend, 1 ms steps).

One step, as in NeMo (see ``shared/reference/nemo.md``):

1. deliver: for every source neuron, ``history & delay_mask`` names the delay rows whose spikes
   arrive now (bit k of the history = fired k+1 steps before this step); each synapse adds its
   *current* Q11.20 weight to the target's excitatory (w > 0) or inhibitory sum, in int64;
2. update: each sum is saturated to int32 and converted to float32 (``float(sum) / 2**20``);
   ``I = I_exc + I_inh + I_ext`` in float32, where ``I_ext`` is the step's istim when given (not
   NaN), else the neuron's bias; four 0.25 ms Izhikevich sub-steps (v's right-hand side in double, u
   in float32) stop once ``v >= 30``; forced firing is OR-ed in; fired neurons reset ``v = c; u += d``;
   the history shifts in the step's firing bit. NeMo has only Izhikevich neurons; here the neurons are
   laid out in ranges of one dynamics (``NeuronArrays.dynamics``) and each range takes the same current
   through its own dynamics' range update (:mod:`.dynamics`: Izhikevich, LIF, or one registered there; the
   kernel of a network's set of dynamics is built on demand, :func:`run_kernel_for`); a network of
   Izhikevich neurons only is one range, and NeMo's step;
3. STDP bookkeeping: a postsynaptic spike P steps ago (history bit P) is evaluated now against the
   arrivals of each plastic incoming synapse (``history[pre] >> delay``), the nearest arrival in the
   potentiating and in the depressing group each contributing its table value to an int32
   accumulator;
4. report firings.

``apply_stdp(reward)`` adds ``(fix(reward) * acc) >> 20`` to each plastic weight, clamps it to the
bounds of its sign (a weight of exactly 0 stays 0), and clears the accumulators.

NeMo has one STDP function per network. Here each plastic synapse may have its own rule (a table of
its own: windows P, Q, values and bounds), as if each rule's synapses were in a NeMo network of their
own that sees the same spikes: step 3 and ``apply_stdp`` run once per rule, over that rule's synapses,
with that rule's P, tables and bounds. With one rule everything is NeMo's, bit for bit.

The one NeMo defect not copied: with a largest delay of exactly 64 NeMo delivers nothing
(``~(~0ULL << 64)`` is 0 on x86-64); here every delay 1 ... 64 delivers.

One body serves one thread and several (:func:`_make_run_kernel`, :func:`_make_apply_kernel`): its loops
over neuron blocks, (source, delay) pairs and STDP work items are ``prange`` loops, plain loops when it is
compiled for one thread; :mod:`.work_split` says how the work is split and why no split changes a bit.
One cache (:data:`RUN_KERNELS`) holds the kernel of each set of dynamics on one thread and on several.

A whole ``run`` is one call of a jitted kernel (no per-step Python). The kernels are compiled
without ``fastmath`` (which would allow FMA contraction and reassociation, breaking bit-exactness,
and assume away the NaN checks) and without ``cache=True`` (its on-disk cache races between
parallel sweep jobs). Every argument is normalised to one dtype and layout in Python so that each
kernel keeps exactly one compiled signature.
"""

from __future__ import annotations

from collections.abc import Iterable
from typing import Any, NamedTuple

import numba
import numpy as np
from numba.cpython.unsafe.numbers import leading_zeros, trailing_zeros

from cerebellum_lab.network.dynamics import (
    _F32_ZERO,
    _FIX_INV,
    _U64_ONE,
    _U64_ZERO,
    FRACTIONAL_BITS,
    IZHIKEVICH,
    _update_izhikevich_range,
    dispatch_for,
    dynamics_key,
)
from cerebellum_lab.network.work_split import STDP_CHUNK

__all__ = ["APPLY_KERNELS", "FRACTIONAL_BITS", "RUN_KERNELS", "NeuronState", "StdpState", "SynapseState", "from_fixed",
           "run_kernel_for", "to_fixed"]

_FIX_SCALE = np.float32(2.0**FRACTIONAL_BITS)
#: the window start of NeMo's rule: always open (a start this far back never excludes a spike)
_ALWAYS_OPEN = np.int64(-(2**62))


class NeuronState(NamedTuple):
    """The neurons as the run kernel sees them (float32 [N] unless said): each neuron's parameters
    ``params`` (float32 [6, N], rows in its dynamics' order), the ranges of one dynamics ``dynamics``
    (int64 [M, 3]: id, start, stop), the constant ``bias``, the state ``v``, ``u``, the 64-step firing
    history (uint64), and the step's input ``current`` and ``fired`` flags (bool) as scratch."""

    params: np.ndarray
    dynamics: np.ndarray
    bias: np.ndarray
    v: np.ndarray
    u: np.ndarray
    hist: np.ndarray
    current: np.ndarray
    fired: np.ndarray


class SynapseState(NamedTuple):
    """The synapses in CSR order: ``delay_mask`` (uint64 [N]), ``row_ptr`` (int64 [64 N + 1]), each
    synapse's delivery ``slot`` (int32 [S]: target, or N + target if inhibitory) and fixed-point weight
    ``wfix`` (int32 [S]), and the excitatory | inhibitory input sums ``isum`` (int64 [2 N]) as scratch."""

    delay_mask: np.ndarray
    row_ptr: np.ndarray
    slot: np.ndarray
    wfix: np.ndarray
    isum: np.ndarray


class StdpState(NamedTuple):
    """NeMo's STDP bookkeeping for R rules (R = 1: NeMo's one function), everything grouped by rule:
    the plastic synapses by (rule, target) (``plastic_targets`` with ``target_ptr`` [R+1],
    ``plastic_ptr`` [R·N+1], ``plastic_pair``), their distinct (rule, source, delay) pairs
    (``pair_source``, ``pair_shift``, ``pair_window``, scratch ``pair_dw``, ``pair_ptr`` [R+1]), the
    accumulators ``stdp_acc`` (int32 [Sp]), the lookup tables ``stdp_lut`` (int32 [R·65²], rule r's
    at r·65²), and per rule (arrays [R]) the potentiating / depressing window bits, the prefire /
    postfire window masks and the table lengths P, Q."""

    plastic_targets: np.ndarray
    target_ptr: np.ndarray
    plastic_ptr: np.ndarray
    plastic_pair: np.ndarray
    pair_source: np.ndarray
    pair_shift: np.ndarray
    pair_window: np.ndarray
    pair_dw: np.ndarray
    pair_ptr: np.ndarray
    stdp_acc: np.ndarray
    stdp_lut: np.ndarray
    pot_bits: np.ndarray
    dep_bits: np.ndarray
    pre_post_bits: np.ndarray
    post_pre_bits: np.ndarray
    n_post: np.ndarray
    n_pre: np.ndarray


def to_fixed(values: np.ndarray | float) -> np.ndarray:
    """NeMo's ``fx_toFix``: ``int32(trunc(float32(x) * 2**20))`` (float32 product, exact scaling)."""
    x = np.asarray(values, dtype=np.float32) * _FIX_SCALE
    return np.trunc(x).astype(np.int32)


def from_fixed(values: np.ndarray) -> np.ndarray:
    """NeMo's ``fx_toFloat``: ``float32(x) / 2**20`` (the int32 → float32 conversion rounds)."""
    return np.asarray(values, dtype=np.int32).astype(np.float32) * _FIX_INV


# --------------------------------------------------------------------------------------------------
# Kernels
# --------------------------------------------------------------------------------------------------


@numba.njit(nogil=True)
def _window_masks(n_pre, n_post):
    """NeMo's STDP window masks: bits n_post … n_post+n_pre−1 are prefire arrivals, 0 … n_post−1 postfire."""
    pre_post_bits = _U64_ZERO
    for k in range(n_pre):
        pre_post_bits |= _U64_ONE << np.uint64(n_post + k)
    post_pre_bits = _U64_ZERO
    for k in range(n_post):
        post_pre_bits |= _U64_ONE << np.uint64(k)
    return pre_post_bits, post_pre_bits


@numba.njit(nogil=True)
def _stdp_group(arrivals, n_post, pre_post_bits, post_pre_bits, pre_fix, post_fix):
    """NeMo's ``updateRegion``: the table value of the arrival nearest the postsynaptic spike.

    ``arrivals`` bit k = an arrival k steps ago (the postsynaptic spike is at bit ``n_post``). The
    nearest prefire arrival is the lowest set bit at or above ``n_post`` (count of trailing zeros),
    the nearest postfire arrival the highest set bit below it (count of leading zeros); a tie between
    the two sides contributes nothing, as in NeMo.
    """
    no_app = 1 << 30
    pre_side = arrivals & pre_post_bits
    post_side = arrivals & post_pre_bits
    dt_pre = no_app
    dt_post = no_app
    if pre_side != _U64_ZERO:
        dt_pre = np.int64(trailing_zeros(pre_side)) - n_post
    if post_side != _U64_ZERO:
        # highest set bit h < n_post is an arrival n_post - h steps after the post spike
        dt_post = n_post - 1 - (63 - np.int64(leading_zeros(post_side)))
    if dt_pre < dt_post:
        return pre_fix[dt_pre]
    if dt_post < dt_pre:
        return post_fix[dt_post]
    return np.int32(0)


#: row length of the STDP lookup table: a count of leading zeros of a uint64 is 0 ... 64
_LUT_STRIDE = 65


@numba.njit(nogil=True)
def _stdp_lut_kernel(lut, n_post, n_pre, pre_fix, post_fix):
    """Tabulate ``_stdp_group`` by bit counts: ``lut[a * 65 + b]`` is the value of a sign group whose
    nearest prefire arrival (lowest set bit of ``group & pre_post_bits``, isolated) has ``a`` leading
    zeros and whose postfire arrivals (``group & post_pre_bits``) have ``b`` leading zeros (64: no
    arrival on that side).

    ``_stdp_group`` reads a group only through its lowest prefire and highest postfire bit, so the
    group made of just those two bits gives the value of every group with the same counts. Entries
    for counts that cannot occur stay 0 (never read).
    """
    pre_post_bits, post_pre_bits = _window_masks(n_pre, n_post)
    for i in range(n_pre + 1):  # prefire arrival at bit n_post + i, or none (i = n_pre)
        pre_arrival = (_U64_ONE << np.uint64(n_post + i)) if i < n_pre else _U64_ZERO
        for j in range(n_post + 1):  # postfire arrival at bit j, or none (j = n_post)
            post_arrival = (_U64_ONE << np.uint64(j)) if j < n_post else _U64_ZERO
            key = np.int64(leading_zeros(pre_arrival)) * _LUT_STRIDE + np.int64(leading_zeros(post_arrival))
            lut[key] = _stdp_group(pre_arrival | post_arrival, n_post, pre_post_bits, post_pre_bits, pre_fix, post_fix)


@numba.njit(nogil=True)
def _bits_since(age):
    """Bits 0 … ``age`` set (all 64 when ``age`` ≥ 63): arrivals bit k = an arrival k steps ago, so
    these are the arrivals no older than ``age`` steps."""
    if age >= 63:
        return ~_U64_ZERO
    if age < 0:
        return _U64_ZERO
    return (_U64_ONE << np.uint64(age + 1)) - _U64_ONE


@numba.njit(nogil=True, inline="always")  # inlined: with lift = 0 the shift folds away
def _pair_values(hist, pair_source, pair_shift, pair_window, pair_dw, lut, lift, in_window, pot_bits, dep_bits,
                 pre_post_bits, post_pre_bits):
    """The STDP value of each (source, delay) pair of a slice of one rule's pairs (``lut``: the rule's
    table; slices, so the loop runs from 0): its arrivals ``(history[source] >> delay) << lift``, masked to
    the rule's window and ``in_window``; the nearest arrival on each side of the post spike in each sign
    group is a bit count, and the group's value a lookup (``stdp_lut``, built by ``_stdp_group``)."""
    for p in range(pair_source.shape[0]):
        arrivals = ((hist[pair_source[p]] >> pair_shift[p]) << lift) & pair_window[p] & in_window
        pot = arrivals & pot_bits
        dep = arrivals & dep_bits
        pot_pre = pot & pre_post_bits
        dep_pre = dep & pre_post_bits
        i_pot = np.int64(leading_zeros(pot_pre & (_U64_ZERO - pot_pre))) * _LUT_STRIDE + np.int64(
            leading_zeros(pot & post_pre_bits))
        i_dep = np.int64(leading_zeros(dep_pre & (_U64_ZERO - dep_pre))) * _LUT_STRIDE + np.int64(
            leading_zeros(dep & post_pre_bits))
        pair_dw[p] = lut[i_pot] + lut[i_dep]


@numba.njit(nogil=True, inline="always")
def _accumulate(stdp_acc, plastic_pair, pair_dw):
    """Add each synapse's pair value into its accumulator (``stdp_acc``, ``plastic_pair``: the slices of one
    target's synapses, or of a threaded work item; ``pair_dw``: every pair's, by global pair index). Over
    slices so that the loop runs from 0 (measured: 0.28 ns per synapse, against 0.62 for the same loop over
    ``range(lo, hi)`` of the whole arrays with the rule's pair offset subtracted)."""
    for s in range(stdp_acc.shape[0]):
        stdp_acc[s] += pair_dw[plastic_pair[s]]


@numba.njit(nogil=True, inline="always")
def _any_target_fired(hist, targets, fired_bit):
    """Whether some plastic target of a rule (``targets``) fired ``fired_bit`` steps ago: most steps of a sparse
    network have none, and then the rule has nothing to evaluate."""
    any_post = _U64_ZERO
    for j in range(targets.shape[0]):
        any_post |= hist[targets[j]] >> fired_bit
    return (any_post & _U64_ONE) != _U64_ZERO


@numba.njit(nogil=True, inline="always")
def _work_items(hist, targets, plastic_ptr, fired_bit, item_lo, item_hi):
    """The accumulations to do: the plastic synapses of every target that fired ``fired_bit`` steps ago
    (``plastic_ptr``: the rule's row of :class:`StdpState`'s ``plastic_ptr``, indexed by neuron), in work items
    of at most :data:`~.work_split.STDP_CHUNK` synapses (``item_lo`` … ``item_hi``); returns their count. Each
    synapse is in exactly one item, so the items may run in any order, on any thread."""
    n_items = 0
    for j in range(targets.shape[0]):
        post = targets[j]
        if (hist[post] >> fired_bit) & _U64_ONE:
            s = plastic_ptr[post]
            end = plastic_ptr[post + 1]
            while s < end:
                item_lo[n_items] = s
                item_hi[n_items] = min(s + STDP_CHUNK, end)
                n_items += 1
                s += STDP_CHUNK
    return n_items


@numba.njit(nogil=True)
def _evaluate_post_spikes(hist, r, fired_bit, lift, in_window, stdp, item_lo, item_hi):
    """Add the STDP change of every plastic synapse of rule ``r`` whose target fired ``fired_bit`` steps ago, with
    arrivals ``(history[source] >> delay) << lift`` masked to the rule's window and to ``in_window``: the run
    kernel's step 3 on one thread, from the same parts (:func:`_any_target_fired`, :func:`_pair_values`,
    :func:`_work_items`, :func:`_accumulate`), for a closed window's end (``lift`` = P − age)."""
    lut_size = _LUT_STRIDE * _LUT_STRIDE
    targets = stdp.plastic_targets[stdp.target_ptr[r] : stdp.target_ptr[r + 1]]
    if not _any_target_fired(hist, targets, fired_bit):
        return
    pairs = slice(stdp.pair_ptr[r], stdp.pair_ptr[r + 1])
    _pair_values(hist, stdp.pair_source[pairs], stdp.pair_shift[pairs], stdp.pair_window[pairs], stdp.pair_dw[pairs],
                 stdp.stdp_lut[r * lut_size : (r + 1) * lut_size], lift, in_window, stdp.pot_bits[r],
                 stdp.dep_bits[r], stdp.pre_post_bits[r], stdp.post_pre_bits[r])
    n_items = _work_items(hist, targets, stdp.plastic_ptr[r * hist.shape[0] :], fired_bit, item_lo, item_hi)
    for item in range(n_items):
        lo, hi = item_lo[item], item_hi[item]
        _accumulate(stdp.stdp_acc[lo:hi], stdp.plastic_pair[lo:hi], stdp.pair_dw)


@numba.njit(nogil=True)
def _close_window_kernel(hist, stdp, t_last, stdp_t_start, item_lo, item_hi):
    """Evaluate now the postsynaptic spikes of a closed window's last ``n_post`` steps.

    NeMo evaluates a postsynaptic spike ``n_post`` steps after it (each rule its own P); at the end of
    a closed window those of its last ``n_post`` steps are still pending. Each is evaluated here with the arrivals
    the window holds: the prefire side complete, the postfire side up to the window's last step
    ``t_last`` (the arrivals after it belong to the next window). Spikes before ``stdp_t_start`` and
    arrivals before it are left out, as in the run.
    """
    for r in range(stdp.n_post.shape[0]):
        n_post = stdp.n_post[r]
        for age in range(n_post):  # the postsynaptic spike fired ``age`` steps before t_last
            s_post = t_last - age
            if s_post < stdp_t_start:
                break
            # in the run's frame the post spike is at bit n_post; here the newest arrival (t_last) is
            # at bit n_post − age, so arrivals shift up by that much and bits below it stay empty
            _evaluate_post_spikes(hist, r, np.uint64(age), np.uint64(n_post - age),
                                  _bits_since(s_post + n_post - stdp_t_start), stdp, item_lo, item_hi)


@numba.njit(nogil=True)
def _deliver(hist, delay_mask, row_ptr, slot, wfix, isum):
    """Step 1: every spike that arrives now adds its synapse's current Q11.20 weight to ``isum``: ``history &
    delay_mask`` names a source's delay rows that deliver (bit k: fired k + 1 steps ago), ``slot`` is the
    target in the excitatory (slot < N) or the inhibitory (slot ≥ N) half. Serial in every kernel: integer
    sums, so no order could change them, and a sparse network delivers little next to the neuron update."""
    for src in range(hist.shape[0]):
        f = hist[src] & delay_mask[src]
        while f != _U64_ZERO:
            row = src * 64 + np.int64(trailing_zeros(f))
            f &= f - _U64_ONE
            for k in range(row_ptr[row], row_ptr[row + 1]):
                isum[slot[k]] += wfix[k]


@numba.njit(nogil=True, inline="always")
def _count_non_finite(v, u):
    """How many of a block's neurons (slices, so that the loop runs from 0 and vectorises) have a v or u
    that is NaN or infinite."""
    bad = 0
    for i in range(v.shape[0]):
        bad += 1 if (v[i] - v[i] != _F32_ZERO) | (u[i] - u[i] != _F32_ZERO) else 0
    return bad


@numba.njit(nogil=True)
def _first_non_finite(v, u):
    """The first neuron whose v or u is NaN or infinite, or −1 (the kernel stops right after that step)."""
    for i in range(v.shape[0]):
        if v[i] - v[i] != _F32_ZERO or u[i] - u[i] != _F32_ZERO:
            return i
    return -1


def _make_run_kernel(update_block, parallel):
    """The run kernel, one body for one thread and for several: ``update_block`` is step 2 of a block of neurons
    of one dynamics (Izhikevich's range update ``dynamics._update_izhikevich_range``, or the dispatch over a
    network's set of dynamics, ``dynamics.dispatch_for``, through :func:`run_kernel_for`); ``parallel``
    compiles the ``prange`` loops over threads (without it they are plain loops, and the kernel is the
    serial one). A network of Izhikevich neurons only (every shipped one, NeMo's) runs the kernel that knows
    no other dynamics, so a process that never builds another pays only its compilation (measured: the
    kernel dispatching to LIF too took 1.4 s more to compile on its first call); each keeps one signature.

    The one place the two differ is step 4: one thread compacts the fired neurons branch-free over the whole
    network; several write each block's spikes at its offset (a branch-free write past a block's last spike
    would land on the next block's first, which another thread writes). ``parallel`` is a constant of the
    compiled kernel, so each keeps only its own branch."""

    @numba.njit(nogil=True, parallel=parallel)
    def run_kernel(neurons, synapses, stdp, stdp_on, istim, has_istim, fstim, has_fstim, t0, t1, spk_step, spk_neuron,
                   n_spk, step_base, stdp_t_start, blocks, block_dynamics, block_count, item_lo, item_hi):
        """Run steps ``t0 ... t1-1`` of a call; return (steps done, spikes stored, bad neuron or -1).

        ``blocks`` (int64 [B + 1]) split the neurons into blocks that never straddle two dynamics, each of
        dynamics ``block_dynamics`` (:func:`~.work_split.dynamics_blocks`; one block per range on one thread);
        ``block_count`` (int64 [B]) and ``item_lo``, ``item_hi`` (int64, :func:`~.work_split.stdp_work_capacity`)
        are scratch. ``stdp_t_start`` (absolute step) opens a closed STDP window: a postsynaptic spike before
        it is not evaluated and an arrival before it is not paired. NeMo's rule is the window that is always
        open (``stdp_t_start`` far in the past), and then the kernel is NeMo's, bit for bit.

        Stops early, at a step boundary, when the spike buffer might overflow (the caller grows it and
        calls again) or right after the step in which some neuron's v or u became non-finite.
        """
        params, _, bias, v, u, hist, current, fired = neurons
        delay_mask, row_ptr, slot, wfix, isum = synapses
        n_post = stdp.n_post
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

            # 1. deliver the spikes that arrive in this step (weights as they are now)
            _deliver(hist, delay_mask, row_ptr, slot, wfix, isum)

            # 2. every block: input current, its dynamics' update (Izhikevich sub-steps, LIF, ...), forced
            #    firing, reset, history; each neuron's arithmetic is its own, so no split changes a bit
            xs = istim[t] if has_istim else istim[0]
            fs = fstim[t] if has_fstim else fstim[0]
            for blk in numba.prange(n_blocks):
                block_count[blk] = update_block(block_dynamics[blk], params, blocks[blk], blocks[blk + 1], bias, v,
                                                u, hist, current, fired, isum, xs, fs)

            # 3. STDP, rule by rule (each its own P): a postsynaptic spike P steps ago is evaluated now, one value
            #    per (source, delay) pair, then added into each synapse of a fired target (one work item each)
            if stdp_on:
                t_abs = np.int64(step_base + t)
                for r in range(n_post.shape[0]):
                    if t_abs - n_post[r] < stdp_t_start:
                        continue
                    fired_bit = np.uint64(n_post[r])
                    targets = plastic_targets[target_ptr[r] : target_ptr[r + 1]]
                    if not _any_target_fired(hist, targets, fired_bit):
                        continue
                    in_window = _bits_since(t_abs - stdp_t_start)
                    pot_bits, dep_bits = stdp.pot_bits[r], stdp.dep_bits[r]
                    pre_post_bits, post_pre_bits = stdp.pre_post_bits[r], stdp.post_pre_bits[r]
                    lut = stdp_lut[r * lut_size : (r + 1) * lut_size]
                    p_lo = pair_ptr[r]
                    n_pairs = pair_ptr[r + 1] - p_lo
                    n_pair_blocks = min(n_blocks, n_pairs // 256 + 1)
                    for pblk in numba.prange(n_pair_blocks):
                        lo = p_lo + (n_pairs * pblk) // n_pair_blocks
                        hi = p_lo + (n_pairs * (pblk + 1)) // n_pair_blocks
                        _pair_values(hist, pair_source[lo:hi], pair_shift[lo:hi], pair_window[lo:hi], pair_dw[lo:hi],
                                     lut, _U64_ZERO, in_window, pot_bits, dep_bits, pre_post_bits, post_pre_bits)
                    n_items = _work_items(hist, targets, plastic_ptr[r * n :], fired_bit, item_lo, item_hi)
                    for item in numba.prange(n_items):
                        lo, hi = item_lo[item], item_hi[item]
                        _accumulate(stdp_acc[lo:hi], plastic_pair[lo:hi], pair_dw)

            # 4. report firings in ascending neuron order
            step_abs = np.int32(step_base + t)
            if parallel:  # each block writes at its offset (a prefix sum of the blocks' counts)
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
            else:  # one pass, branch-free compaction
                for i in range(n):
                    spk_step[n_spk] = step_abs
                    spk_neuron[n_spk] = i
                    n_spk += 1 if fired[i] else 0

            # the non-finite check: the step is done, then the run stops and names the first such neuron
            bad = 0
            for blk in numba.prange(n_blocks):
                lo, hi = blocks[blk], blocks[blk + 1]
                bad += _count_non_finite(v[lo:hi], u[lo:hi])
            if bad:
                return t + 1, n_spk, _first_non_finite(v, u)
        return t1, n_spk, -1

    return run_kernel


#: The run kernel of each (set of dynamics, threaded) a process has used, built on first use: one cache for
#: both. NeMo's networks (Izhikevich neurons only) run the kernels that know no other dynamics.
RUN_KERNELS: dict[tuple[tuple[int, ...], bool], Any] = {
    ((IZHIKEVICH,), threaded): _make_run_kernel(_update_izhikevich_range, threaded) for threaded in (False, True)}


def run_kernel_for(kinds: Iterable[int], threaded: bool = False) -> Any:
    """The run kernel of a network whose ranges have the dynamics ``kinds``, on one thread or several: for
    Izhikevich alone the one that knows no other dynamics, else one built on ``dynamics.dispatch_for`` and cached
    by the set, so that a second network of the same mix reuses it (one compiled signature each, compiled on its
    first call)."""
    key = (dynamics_key(kinds), bool(threaded))
    kernel = RUN_KERNELS.get(key)
    if kernel is None:
        kernel = RUN_KERNELS[key] = _make_run_kernel(dispatch_for(key[0]), key[1])
    return kernel


def _make_apply_kernel(parallel):
    """``apply_stdp``'s kernel, one body for one thread and for several (``parallel``: the loop over
    postsynaptic neurons runs over threads; each weight changes from its own accumulator only)."""

    @numba.njit(nogil=True, parallel=parallel)
    def apply_kernel(wfix, plastic_index, plastic_ptr, stdp_acc, fx_reward, bounds):
        """NeMo's ``applyStdp``: ``w += (fix(reward) * acc) >> 20`` (arithmetic shift, i.e. floor),
        clamped per sign to the bounds of the synapse's rule; a weight of exactly 0 stays 0; accumulators
        cleared. A reward of 0 still re-clamps (NeMo 0.7.2 computes the update for every reward).

        ``fx_reward`` holds one fixed-point reward per postsynaptic neuron (all equal for NeMo's global
        reward); the plastic synapses of rule r onto neuron n are ``plastic_ptr[r·N + n] … plastic_ptr[r·N + n + 1]``,
        and ``bounds[r]`` (int64 [R, 4]) is rule r's minE, maxE, minI, maxI in fixed point."""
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
                    w_sum = np.int32(np.int64(w_old) + np.int64(w_diff))  # int32 arithmetic, as fix_t in NeMo
                    w_new = np.int32(0)
                    if w_old > 0:
                        w_new = np.int32(min(max_e, max(np.int64(w_sum), min_e)))
                    elif w_old < 0:
                        w_new = np.int32(min(min_i, max(np.int64(w_sum), max_i)))
                    wfix[pos] = w_new
                    stdp_acc[s] = 0

    return apply_kernel


#: ``apply_stdp``'s kernel on one thread (False) and on several (True).
APPLY_KERNELS: dict[bool, Any] = {threaded: _make_apply_kernel(threaded) for threaded in (False, True)}
