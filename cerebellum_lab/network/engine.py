"""Spiking engine with NeMo's exact semantics (NeMo 0.7.2 CPU backend, 1 ms steps).

One step, as in NeMo (see ``shared/reference/nemo.md``):

1. deliver: for every source neuron, ``history & delay_mask`` names the delay rows whose spikes
   arrive now (bit k of the history = fired k+1 steps before this step); each synapse adds its
   *current* Q11.20 weight to the target's excitatory (w > 0) or inhibitory sum, in int64;
2. update: each sum is saturated to int32 and converted to float32 (``float(sum) / 2**20``);
   ``I = I_exc + I_inh + I_ext`` in float32, where ``I_ext`` is the step's istim when given (not
   NaN), else the neuron's bias; four 0.25 ms Izhikevich sub-steps (v's right-hand side in double, u
   in float32) stop once ``v >= 30``; forced firing is OR-ed in; fired neurons reset ``v = c; u += d``;
   the history shifts in the step's firing bit;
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

A whole ``run`` is one call of a jitted kernel (no per-step Python). The kernels are compiled
without ``fastmath`` (which would allow FMA contraction and reassociation, breaking bit-exactness,
and assume away the NaN checks) and without ``cache=True`` (its on-disk cache races between
parallel sweep jobs). Every argument is normalised to one dtype and layout in Python so that each
kernel keeps exactly one compiled signature.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any, NamedTuple

import numba
import numpy as np
from numba.cpython.unsafe.numbers import leading_zeros, trailing_zeros

from cerebellum_lab.network.arrays import (
    MAX_ABS_WEIGHT,
    MAX_STDP_WINDOW,
    NeuronArrays,
    StdpTable,
    SynapseArrays,
)
from cerebellum_lab.network.csr import CsrSynapses, build_csr

__all__ = ["NonFiniteStateError", "Simulation", "SpikeTrain", "to_fixed", "from_fixed", "FRACTIONAL_BITS"]

#: NeMo's CPU backend keeps weights (and STDP values) in Q11.20 fixed point.
FRACTIONAL_BITS = 20
_FIX_SCALE = np.float32(2.0**FRACTIONAL_BITS)
_FIX_INV = np.float32(2.0**-FRACTIONAL_BITS)
_INT32_MIN = np.int64(-(2**31))
_INT32_MAX = np.int64(2**31 - 1)
_F32_QUARTER = np.float32(0.25)
_F32_THIRTY = np.float32(30.0)
_F32_ZERO = np.float32(0.0)
_U64_ZERO = np.uint64(0)
_U64_ONE = np.uint64(1)
#: the window start of NeMo's rule: always open (a start this far back never excludes a spike)
_ALWAYS_OPEN = np.int64(-(2**62))


class NeuronState(NamedTuple):
    """The neurons as the run kernel sees them (float32 [N] unless said): Izhikevich parameters, the
    constant ``bias``, the state ``v``, ``u``, the 64-step firing history (uint64), and the step's
    input ``current`` and ``fired`` flags (bool) as scratch."""

    a: np.ndarray
    b: np.ndarray
    c: np.ndarray
    d: np.ndarray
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


class NonFiniteStateError(FloatingPointError):
    """A neuron's v or u became NaN or infinite; the message names its population and the step."""


def to_fixed(values: np.ndarray | float) -> np.ndarray:
    """NeMo's ``fx_toFix``: ``int32(trunc(float32(x) * 2**20))`` (float32 product, exact scaling)."""
    x = np.asarray(values, dtype=np.float32) * _FIX_SCALE
    return np.trunc(x).astype(np.int32)


def from_fixed(values: np.ndarray) -> np.ndarray:
    """NeMo's ``fx_toFloat``: ``float32(x) / 2**20`` (the int32 → float32 conversion rounds)."""
    return np.asarray(values, dtype=np.int32).astype(np.float32) * _FIX_INV


@dataclass(frozen=True)
class SpikeTrain:
    """Spikes of one ``Simulation.run`` call, sorted by step, then neuron.

    ``steps`` are absolute step indices (``Simulation.step`` at the call plus the offset inside it);
    ``counts`` holds the spikes per neuron in this call; ``n_steps`` the steps this call ran.
    """

    steps: np.ndarray
    neurons: np.ndarray
    counts: np.ndarray
    n_steps: int

    def as_array(self) -> np.ndarray:
        """int32 [K, 2] rows (step, neuron), the layout of the NeMo reference cases."""
        out = np.empty((self.steps.shape[0], 2), np.int32)
        out[:, 0] = self.steps
        out[:, 1] = self.neurons
        return out

    def __len__(self) -> int:
        return int(self.steps.shape[0])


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


@numba.njit(nogil=True, inline="always")  # inlined: in the run kernel ``lift`` = 0 folds away
def _evaluate_post_spikes(hist, r, fired_bit, lift, in_window, stdp):
    """Add the STDP change of every plastic synapse of rule ``r`` whose target fired ``fired_bit`` steps ago.

    Arrivals of pair p are ``(history[source] >> delay) << lift``, masked to the rule's STDP window and to
    ``in_window``; the run evaluates a spike P steps after it (``fired_bit`` = P, ``lift`` = 0), a closed
    window's end evaluates its last P steps' spikes early (``lift`` = P − age). Nothing to do unless some
    plastic target of the rule fired then (most steps of a sparse network).
    """
    # rule r's slices, indexed from 0: a loop index known to be ≥ 0 needs no negative-index wraparound, so
    # the loops stay as tight (and vectorisable) as with one rule
    lut_size = _LUT_STRIDE * _LUT_STRIDE
    targets = stdp.plastic_targets[stdp.target_ptr[r] : stdp.target_ptr[r + 1]]
    pairs = slice(stdp.pair_ptr[r], stdp.pair_ptr[r + 1])
    pair_source, pair_shift, pair_window = stdp.pair_source[pairs], stdp.pair_shift[pairs], stdp.pair_window[pairs]
    pair_dw = stdp.pair_dw[pairs]
    stdp_lut = stdp.stdp_lut[r * lut_size : (r + 1) * lut_size]
    plastic_ptr = stdp.plastic_ptr[r * hist.shape[0] :]
    plastic_pair, stdp_acc, pair_offset = stdp.plastic_pair, stdp.stdp_acc, stdp.pair_ptr[r]
    pot_bits, dep_bits = stdp.pot_bits[r], stdp.dep_bits[r]
    pre_post_bits, post_pre_bits = stdp.pre_post_bits[r], stdp.post_pre_bits[r]
    any_post = _U64_ZERO
    for j in range(targets.shape[0]):
        any_post |= hist[targets[j]] >> fired_bit
    if not any_post & _U64_ONE:
        return
    # the change of a synapse depends only on its (source, delay) arrivals: one per pair,
    # branch-free: the nearest arrival on each side of the post spike in each sign group
    # is a bit count, and the group's value a lookup (``stdp_lut``, built by _stdp_group)
    for p in range(pair_source.shape[0]):
        arrivals = ((hist[pair_source[p]] >> pair_shift[p]) << lift) & pair_window[p] & in_window
        pot = arrivals & pot_bits
        dep = arrivals & dep_bits
        pot_pre = pot & pre_post_bits
        dep_pre = dep & pre_post_bits
        i_pot = np.int64(leading_zeros(pot_pre & (_U64_ZERO - pot_pre))) * _LUT_STRIDE + np.int64(
            leading_zeros(pot & post_pre_bits)
        )
        i_dep = np.int64(leading_zeros(dep_pre & (_U64_ZERO - dep_pre))) * _LUT_STRIDE + np.int64(
            leading_zeros(dep & post_pre_bits)
        )
        pair_dw[p] = stdp_lut[i_pot] + stdp_lut[i_dep]
    for j in range(targets.shape[0]):
        post = targets[j]
        if (hist[post] >> fired_bit) & _U64_ONE:
            for s in range(plastic_ptr[post], plastic_ptr[post + 1]):
                stdp_acc[s] += pair_dw[plastic_pair[s] - pair_offset]


@numba.njit(nogil=True)
def _close_window_kernel(hist, stdp, t_last, stdp_t_start):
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
                                  _bits_since(s_post + n_post - stdp_t_start), stdp)


@numba.njit(nogil=True)
def _run_kernel(neurons, synapses, stdp, stdp_on, istim, has_istim, fstim, has_fstim, t0, t1, spk_step, spk_neuron,
                n_spk, step_base, stdp_t_start):
    """Run steps ``t0 ... t1-1`` of a call; return (steps done, spikes stored, bad neuron or -1).

    ``stdp_t_start`` (absolute step) opens a closed STDP window: a postsynaptic spike before it is
    not evaluated and an arrival before it is not paired. NeMo's rule is the window that is always
    open (``stdp_t_start`` far in the past), and then the kernel is NeMo's, bit for bit.

    Stops early, at a step boundary, when the spike buffer might overflow (the caller grows it and
    calls again) or right after the step in which some neuron's v or u became non-finite.
    """
    a, b, c, d, bias, v, u, hist, current, fired = neurons
    delay_mask, row_ptr, slot, wfix, isum = synapses
    n_post = stdp.n_post
    n_rules = n_post.shape[0]
    n = v.shape[0]
    cap = spk_step.shape[0]

    for t in range(t0, t1):
        if n_spk + n > cap:
            return t, n_spk, -1

        # 1. deliver the spikes that arrive in this step (weights as they are now): ``slot`` is the
        #    target in the excitatory (slot < n) or inhibitory (slot >= n) half of ``isum``
        for src in range(n):
            f = hist[src] & delay_mask[src]
            while f != _U64_ZERO:
                row = src * 64 + np.int64(trailing_zeros(f))
                f &= f - _U64_ONE
                for k in range(row_ptr[row], row_ptr[row + 1]):
                    isum[slot[k]] += wfix[k]

        # 2a. input current: saturated fixed-point sums + external current (istim replaces bias;
        #     without istim the kernel reads a row of NaN, so this loop has no branch and vectorises)
        xs = istim[t] if has_istim else istim[0]
        for i in range(n):
            e = np.int32(min(max(isum[i], _INT32_MIN), _INT32_MAX))
            h = np.int32(min(max(isum[n + i], _INT32_MIN), _INT32_MAX))
            isum[i] = 0
            isum[n + i] = 0
            x = xs[i]
            current[i] = (np.float32(e) * _FIX_INV + np.float32(h) * _FIX_INV) + (x if x == x else bias[i])

        # 2b. Izhikevich sub-steps: pure arithmetic with selects (no branches), vectorised
        for i in range(n):
            I = np.float64(current[i])
            vi = v[i]
            ui = u[i]
            ai = a[i]
            bi = b[i]
            fi = False
            for _ in range(4):
                vd = np.float64(vi)
                vn = np.float32(vd + 0.25 * ((0.04 * vd + 5.0) * vd + 140.0 - np.float64(ui) + I))
                un = ui + _F32_QUARTER * (ai * (bi * vn - ui))
                vi = vi if fi else vn
                ui = ui if fi else un
                fi = fi | (vn >= _F32_THIRTY)
            v[i] = vi
            u[i] = ui
            fired[i] = fi

        # 2c. forced firing, reset, firing history, non-finite check (fstim: a row of False if none)
        fs = fstim[t] if has_fstim else fstim[0]
        bad = np.uint8(0)
        for i in range(n):
            fi = fired[i] | fs[i]
            fired[i] = fi
            hist[i] = (hist[i] << _U64_ONE) | (_U64_ONE if fi else _U64_ZERO)
            vi = c[i] if fi else v[i]
            ui = (u[i] + d[i]) if fi else u[i]
            v[i] = vi
            u[i] = ui
            bad |= np.uint8((vi - vi != _F32_ZERO) | (ui - ui != _F32_ZERO))

        # 3. STDP: evaluate each postsynaptic spike n_post steps after it (per rule: its own P). Nothing
        #    to do unless some plastic target has its spike-P-steps-ago bit set (most steps of a sparse network).
        if stdp_on:
            t_abs = np.int64(step_base + t)
            for r in range(n_rules):
                if t_abs - n_post[r] >= stdp_t_start:
                    _evaluate_post_spikes(hist, r, np.uint64(n_post[r]), _U64_ZERO, _bits_since(t_abs - stdp_t_start),
                                          stdp)

        # 4. report firings (ascending neuron index), branch-free compaction
        step_abs = np.int32(step_base + t)
        for i in range(n):
            spk_step[n_spk] = step_abs
            spk_neuron[n_spk] = i
            n_spk += 1 if fired[i] else 0

        if bad:
            for i in range(n):
                if v[i] - v[i] != _F32_ZERO or u[i] - u[i] != _F32_ZERO:
                    return t + 1, n_spk, i
    return t1, n_spk, -1


@numba.njit(nogil=True)
def _apply_kernel(wfix, plastic_index, plastic_ptr, stdp_acc, fx_reward, bounds):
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
        for post in range(n):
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


# --------------------------------------------------------------------------------------------------
# Python front end
# --------------------------------------------------------------------------------------------------


def _owned(values, dtype) -> np.ndarray:
    """A writable, C-contiguous copy with exactly ``dtype`` (one kernel signature; never a view)."""
    return np.array(values, dtype=dtype, copy=True, order="C")


def _as_kernel_array(values, dtype, shape: tuple[int, ...], name: str) -> np.ndarray:
    """``values`` as a writable C-contiguous ``dtype`` array of ``shape``, copied only when needed.

    Read-only, non-contiguous or broadcast (zero-stride) arrays would each be a new Numba type (a
    second compiled signature) or alias memory, so they are copied.
    """
    array = np.asarray(values)
    if array.shape != shape:
        raise ValueError(f"{name} must have shape {shape}, got {array.shape}")
    zero_stride = any(st == 0 and ln > 1 for st, ln in zip(array.strides, array.shape, strict=True))
    if array.dtype != dtype or not array.flags.c_contiguous or not array.flags.writeable or zero_stride:
        array = np.array(array, dtype=dtype, copy=True, order="C")
    return array


def _stdp_tables(stdp: StdpTable | Sequence[StdpTable] | None,
                 n_rules: int) -> list[tuple[np.ndarray, np.ndarray, np.ndarray]]:
    """(prefire, postfire, bounds) float32 of each of the ``n_rules`` rules the synapses use, checked.

    No table (``None``) is STDP off: every rule gets empty tables. One ``StdpTable`` is NeMo's one function
    per network; a sequence gives rule r its r-th table (a synapse's ``SynapseArrays.rule``).
    """
    if stdp is None or (not isinstance(stdp, StdpTable) and len(stdp) == 0):
        empty = np.zeros(0, np.float32)
        return [(empty, empty, np.zeros(4, np.float32))] * n_rules
    given = [stdp] if isinstance(stdp, StdpTable) else list(stdp)
    if len(given) < n_rules:
        raise ValueError(f"the plastic synapses use {n_rules} STDP rules, but {len(given)} tables were given")
    tables = []
    for r, table in enumerate(given[:n_rules]):
        prefire = np.asarray(table.prefire, np.float32)
        postfire = np.asarray(table.postfire, np.float32)
        if prefire.size + postfire.size > MAX_STDP_WINDOW:
            raise ValueError(f"STDP window prefire + postfire must be <= {MAX_STDP_WINDOW} (rule {r})")
        if postfire.size >= 64:
            raise ValueError(f"STDP postfire window must be shorter than 64 steps, got {postfire.size} (rule {r})")
        bounds = np.asarray(table.bounds, np.float32)
        if bounds.shape != (4,) or not np.all(np.isfinite(bounds)):
            raise ValueError(f"STDP bounds must be 4 finite values [minE, maxE, minI, maxI] (rule {r})")
        tables.append((prefire, postfire, bounds))
    return tables


class Simulation:
    """A network of Izhikevich neurons with NeMo's exact update, delivery and STDP rules.

    ``labels`` are ``(population, start, stop)`` ranges used only to name a neuron in error messages.
    """

    @classmethod
    def from_network(cls, network: Any) -> Simulation:
        """A fresh engine for a compiled network (its initial state and weights, reusing its CSR layout).

        ``network`` is anything with ``neurons``, ``synapses``, ``stdp``, ``labels`` and ``csr`` (a
        :class:`~cerebellum_lab.network.compiler.CompiledNetwork`): the compiler knows no backend.
        """
        return cls(network.neurons, network.synapses, network.stdp, labels=network.labels, csr=network.csr)

    def __init__(
        self,
        neurons: NeuronArrays,
        synapses: SynapseArrays,
        stdp: StdpTable | Sequence[StdpTable] | None = None,
        labels: Sequence[tuple[str, int, int]] = (),
        csr: CsrSynapses | None = None,
    ) -> None:
        n = neurons.n
        self._n = n
        self._labels = tuple((str(name), int(start), int(stop)) for name, start, stop in labels)
        weight = np.asarray(synapses.weight, dtype=np.float32)
        if weight.size and not np.all(np.abs(weight) < MAX_ABS_WEIGHT):
            bad = int(np.flatnonzero(~(np.abs(weight) < MAX_ABS_WEIGHT))[0])
            raise ValueError(
                f"synapse weight must be finite with |w| < {MAX_ABS_WEIGHT:g} (Q11.20); "
                f"synapse {bad} has {weight[bad]!r}"
            )
        self._csr = build_csr(synapses, n) if csr is None else csr
        if self._csr.n_neurons != n or self._csr.n_synapses != synapses.n:
            raise ValueError("csr does not match the neuron and synapse arrays")
        cs = self._csr

        self._a = _owned(neurons.a, np.float32)
        self._b = _owned(neurons.b, np.float32)
        self._c = _owned(neurons.c, np.float32)
        self._d = _owned(neurons.d, np.float32)
        self._bias = _owned(neurons.bias, np.float32)
        self._v = _owned(neurons.v0, np.float32)
        self._u = _owned(neurons.u0, np.float32)
        self._hist = np.zeros(n, np.uint64)
        self._delay_mask = _owned(cs.delay_mask, np.uint64)
        self._row_ptr = _owned(cs.row_ptr, np.int64)
        self._wfix = to_fixed(cs.weight)
        self._slot = np.zeros(cs.n_synapses, np.int32)
        self._update_slots()
        self._isum = np.zeros(2 * n, np.int64)
        self._current = np.zeros(n, np.float32)
        self._fired = np.zeros(n, np.bool_)
        self._step = 0

        tables = _stdp_tables(stdp, cs.n_rules)
        self._stdp_enabled = any(prefire.size + postfire.size > 0 for prefire, postfire, _ in tables)
        n_rules = len(tables)
        self._n_pre = np.array([prefire.size for prefire, _, _ in tables], np.int64)
        self._n_post = np.array([postfire.size for _, postfire, _ in tables], np.int64)
        self._open_from = _ALWAYS_OPEN  # NeMo's rule until a closed window is run
        self._pre_fix = np.zeros((n_rules, MAX_STDP_WINDOW), np.int32)
        self._post_fix = np.zeros((n_rules, MAX_STDP_WINDOW), np.int32)
        self._pot_bits = np.zeros(n_rules, np.uint64)
        self._dep_bits = np.zeros(n_rules, np.uint64)
        self._pre_post_bits = np.zeros(n_rules, np.uint64)
        self._post_pre_bits = np.zeros(n_rules, np.uint64)
        self._bounds_fix = np.zeros((n_rules, 4), np.int64)
        self._stdp_lut = np.zeros(n_rules * _LUT_STRIDE * _LUT_STRIDE, np.int32)
        window_bits = np.zeros(n_rules, np.uint64)
        for r, (prefire, postfire, bounds) in enumerate(tables):
            n_pre, n_post = int(prefire.size), int(postfire.size)
            self._pre_fix[r, :n_pre] = to_fixed(prefire)
            self._post_fix[r, :n_post] = to_fixed(postfire)
            # NeMo's sign groups, from the float values: bit k (k < P) is postfire[P-1-k], bit P+j prefire[j]
            window = np.concatenate([postfire[::-1], prefire])
            bit_values = [1 << k for k in range(window.size)]
            self._pot_bits[r] = sum(bv for bv, x in zip(bit_values, window, strict=True) if x > 0)
            self._dep_bits[r] = sum(bv for bv, x in zip(bit_values, window, strict=True) if x < 0)
            # bits n_post ... n_post+n_pre-1 are prefire arrivals, 0 ... n_post-1 postfire
            self._pre_post_bits[r], self._post_pre_bits[r] = _window_masks(n_pre, n_post)
            self._bounds_fix[r] = to_fixed(bounds)
            window_bits[r] = (1 << (n_pre + n_post)) - 1
            lut = self._stdp_lut[r * _LUT_STRIDE * _LUT_STRIDE : (r + 1) * _LUT_STRIDE * _LUT_STRIDE]
            _stdp_lut_kernel(lut, n_post, n_pre, self._pre_fix[r], self._post_fix[r])

        self._plastic_targets = _owned(cs.plastic_targets, np.int32)
        self._target_ptr = _owned(cs.target_ptr, np.int64)
        self._plastic_ptr = _owned(cs.plastic_ptr, np.int64)
        self._plastic_index = _owned(cs.plastic_index, np.int64)
        self._plastic_pair = _owned(cs.plastic_pair, np.int32)
        self._pair_source = _owned(cs.pair_source, np.int32)
        self._pair_delay = _owned(cs.pair_delay, np.int32)
        self._pair_ptr = _owned(cs.pair_ptr, np.int64)
        # arrivals of pair p = (history[source] >> shift) & window of its rule; a delay of 64 shifts
        # every arrival out of the 64-step history (as in NeMo), so its window is empty
        pair_rule = np.repeat(np.arange(n_rules), np.diff(self._pair_ptr))
        self._pair_shift = np.minimum(self._pair_delay, 63).astype(np.uint64)
        self._pair_window = np.where(self._pair_delay < 64, window_bits[pair_rule], np.uint64(0)).astype(np.uint64)
        self._pair_dw = np.zeros(cs.pair_source.shape[0], np.int32)
        self._stdp_acc = np.zeros(cs.n_plastic, np.int32)
        # read instead of a stimulus when none is given: "no current" (NaN) and "not forced"
        self._empty_istim = np.full((1, n), np.nan, np.float32)
        self._empty_fstim = np.zeros((1, n), np.bool_)
        # the kernels' arguments, grouped by name (the arrays are the ones above, changed in place)
        self._neuron_state = NeuronState(self._a, self._b, self._c, self._d, self._bias, self._v, self._u,
                                         self._hist, self._current, self._fired)
        self._synapse_state = SynapseState(self._delay_mask, self._row_ptr, self._slot, self._wfix, self._isum)
        self._stdp_state = StdpState(self._plastic_targets, self._target_ptr, self._plastic_ptr, self._plastic_pair,
                                     self._pair_source, self._pair_shift, self._pair_window, self._pair_dw,
                                     self._pair_ptr, self._stdp_acc, self._stdp_lut, self._pot_bits, self._dep_bits,
                                     self._pre_post_bits, self._post_pre_bits, self._n_post, self._n_pre)

    def _update_slots(self) -> None:
        """Where each synapse delivers: its target in the excitatory (w >= 0) or inhibitory half.

        The sign of a weight is fixed between ``set_weights``/``set_state`` calls (STDP never flips
        it; a weight of 0 delivers nothing to either sum), so the half is chosen once here.
        """
        target = self._csr.target.astype(np.int64)
        self._slot[:] = target + self._n * (self._wfix < 0)

    # ---- properties --------------------------------------------------------------------------------

    @property
    def n_neurons(self) -> int:
        return self._n

    @property
    def n_synapses(self) -> int:
        return self._csr.n_synapses

    @property
    def csr(self) -> CsrSynapses:
        return self._csr

    @property
    def step(self) -> int:
        """Absolute number of steps simulated so far."""
        return self._step

    @property
    def v(self) -> np.ndarray:
        return self._v.copy()

    @property
    def u(self) -> np.ndarray:
        return self._u.copy()

    @property
    def weights(self) -> np.ndarray:
        """Current weights in input order, as NeMo's ``getSynapseWeight`` reports them."""
        return from_fixed(self._wfix)[self._csr.position]

    def set_weights(self, weights: np.ndarray) -> None:
        """Replace all weights (input order), converted to Q11.20 as NeMo does when it adds a synapse."""
        w = np.asarray(weights, dtype=np.float32)
        if w.shape != (self._csr.n_synapses,):
            raise ValueError(f"weights must have shape ({self._csr.n_synapses},), got {w.shape}")
        if w.size and not np.all(np.abs(w) < MAX_ABS_WEIGHT):
            bad = int(np.flatnonzero(~(np.abs(w) < MAX_ABS_WEIGHT))[0])
            raise ValueError(
                f"weights must be finite with |w| < {MAX_ABS_WEIGHT:g}; synapse {bad} has {w[bad]!r}"
            )
        self._wfix[:] = to_fixed(w[self._csr.order])
        self._update_slots()

    # ---- running -----------------------------------------------------------------------------------

    def run(
        self,
        n_steps: int,
        istim: np.ndarray | None = None,
        fstim: np.ndarray | None = None,
        learn: bool = True,
        closed_window: bool = False,
    ) -> SpikeTrain:
        """Advance ``n_steps`` steps inside one kernel call and return their spikes.

        ``istim`` float32 [n_steps, N]: NaN = no current given that step (the bias applies), any
        other value replaces the external current for that step. ``fstim`` bool [n_steps, N]: forced
        firing. ``learn=False`` skips STDP bookkeeping (accumulators are left untouched).

        ``closed_window=True`` (with ``learn``) makes this call's steps one STDP window, for a
        teaching signal that belongs to exactly these steps: only pairs with both spikes inside it
        are counted, and the postsynaptic spikes of its last P steps are evaluated at its end, with
        the arrivals up to its last step. NeMo's rule (``False``, the default) evaluates a spike P
        steps after it, so a call's last P steps would be credited to the next ``apply_stdp`` and
        the previous call's to this one.
        Raises NonFiniteStateError right after the step in which a v or u became NaN or infinite.
        """
        n_steps = int(n_steps)
        if n_steps < 0:
            raise ValueError(f"n_steps must be >= 0, got {n_steps}")
        n = self._n
        if istim is None:
            istim_k, has_istim = self._empty_istim, False
        else:
            istim_k, has_istim = _as_kernel_array(istim, np.float32, (n_steps, n), "istim"), True
        if fstim is None:
            fstim_k, has_fstim = self._empty_fstim, False
        else:
            fstim_k, has_fstim = _as_kernel_array(fstim, np.bool_, (n_steps, n), "fstim"), True
        stdp_on = bool(learn) and self._stdp_enabled and self._stdp_acc.size > 0

        cap = max(n, min(n_steps * n, 1 << 16))
        spk_step = np.empty(cap, np.int32)
        spk_neuron = np.empty(cap, np.int32)
        t, n_spk, bad = 0, 0, -1
        # an open run after a closed window starts where that window ended: the window has already
        # evaluated its last P steps' postsynaptic spikes, which would otherwise be counted twice
        stdp_t_start = np.int64(self._step) if closed_window else self._open_from
        while True:
            t, n_spk, bad = _run_kernel(self._neuron_state, self._synapse_state, self._stdp_state, stdp_on, istim_k,
                                        has_istim, fstim_k, has_fstim, t, n_steps, spk_step, spk_neuron, n_spk,
                                        self._step, stdp_t_start)
            if bad >= 0 or t >= n_steps:
                break
            grown = 2 * spk_step.shape[0]
            spk_step = np.concatenate([spk_step[:n_spk], np.empty(grown - n_spk, np.int32)])
            spk_neuron = np.concatenate([spk_neuron[:n_spk], np.empty(grown - n_spk, np.int32)])
        start = self._step
        self._step += int(t)
        if stdp_on and closed_window:
            self._open_from = np.int64(self._step)
        if stdp_on and closed_window and bad < 0 and t > 0:
            _close_window_kernel(self._hist, self._stdp_state, np.int64(self._step - 1), stdp_t_start)
        steps = spk_step[:n_spk].copy()
        neurons = spk_neuron[:n_spk].copy()
        if bad >= 0:
            raise NonFiniteStateError(self._non_finite_message(int(bad), start + int(t) - 1))
        counts = np.bincount(neurons, minlength=n).astype(np.int32)
        return SpikeTrain(steps=steps, neurons=neurons, counts=counts, n_steps=int(t))

    def _non_finite_message(self, neuron: int, step: int) -> str:
        """``non-finite membrane state in population 'PC' (neuron 1101, v=nan) at step 123``."""
        values = (("v", float(self._v[neuron])), ("u", float(self._u[neuron])))
        state = ", ".join(f"{name}={value}" for name, value in values if not math.isfinite(value))
        for name, start, stop in self._labels:
            if start <= neuron < stop:
                where = f"population {name!r} (neuron {neuron}, {state})"
                return f"non-finite membrane state in {where} at step {step}"
        return f"non-finite membrane state in neuron {neuron} ({state}) at step {step}"

    def apply_stdp(self, reward: float | np.ndarray) -> None:
        """NeMo's ``applyStdp(reward)``: apply and clear the accumulated STDP changes.

        ``reward`` is NeMo's global reward, or a float32 [N] array of one reward per postsynaptic
        neuron — a third factor that NeMo lacks, used where a teaching signal gates plasticity per
        group of neurons (the cerebellum's climbing fibres). A uniform array equals the scalar form.
        """
        if not self._stdp_enabled:
            raise RuntimeError("apply_stdp called, but the simulation has no STDP function")
        rewards = np.asarray(reward, dtype=np.float32)
        if rewards.ndim == 0:
            rewards = np.full(self._n, rewards, np.float32)
        if rewards.shape != (self._n,):
            raise ValueError(f"reward must be a number or one value per neuron ({self._n}), got {rewards.shape}")
        if not np.all(np.isfinite(rewards)):
            raise ValueError(f"reward must be finite, got {reward!r}")
        fx_reward = to_fixed(rewards).astype(np.int64)
        lost = (rewards != 0) & (fx_reward == 0)
        if np.any(lost):  # it would only clear the accumulators: a caller's scaling bug, not a choice
            raise ValueError(f"reward {float(rewards[np.argmax(lost)])!r} rounds to 0 in NeMo's Q11.20 fixed point "
                             "(|reward| < 2^-21); give 0 to clear the accumulated changes, or a larger reward")
        _apply_kernel(self._wfix, self._plastic_index, self._plastic_ptr, self._stdp_acc, fx_reward,
                      self._bounds_fix)

    # ---- state -------------------------------------------------------------------------------------

    def get_state(self) -> dict[str, np.ndarray]:
        """Everything needed to resume bit-exactly, as plain arrays in input (not layout) order.

        Pending STDP evaluations are implied by ``history`` (a postsynaptic spike is evaluated P
        steps after it, from the firing history), so they need no array of their own.
        """
        acc = np.zeros(self._csr.n_synapses, np.int32)
        acc[self._csr.order[self._plastic_index]] = self._stdp_acc
        return {
            "v": self._v.copy(),
            "u": self._u.copy(),
            "history": self._hist.copy(),
            "weight_fixed": self._wfix[self._csr.position].copy(),
            "stdp_accumulator": acc,
            "step": np.array(self._step, np.int64),
        }

    def set_state(self, state: dict[str, np.ndarray]) -> None:
        """Restore a state produced by ``get_state`` (of a simulation of the same network)."""
        n, s = self._n, self._csr.n_synapses
        expected = {
            "v": ((n,), np.float32),
            "u": ((n,), np.float32),
            "history": ((n,), np.uint64),
            "weight_fixed": ((s,), np.int32),
            "stdp_accumulator": ((s,), np.int32),
            "step": ((), np.int64),
        }
        arrays = {}
        for key, (shape, dtype) in expected.items():
            if key not in state:
                raise KeyError(f"state has no {key!r}")
            array = np.asarray(state[key])
            if array.shape != shape:
                raise ValueError(f"state {key!r} must have shape {shape}, got {array.shape}")
            arrays[key] = array.astype(dtype, copy=False)
        self._v[:] = arrays["v"]
        self._u[:] = arrays["u"]
        self._hist[:] = arrays["history"]
        self._wfix[:] = arrays["weight_fixed"][self._csr.order]
        self._update_slots()
        self._stdp_acc[:] = arrays["stdp_accumulator"][self._csr.order[self._plastic_index]]
        self._step = int(arrays["step"])


#: The kernels, for benchmarks and signature checks.
KERNELS = {"run": _run_kernel, "apply_stdp": _apply_kernel, "close_window": _close_window_kernel,
           "stdp_group": _stdp_group, "stdp_lut": _stdp_lut_kernel,
           "window_masks": _window_masks}
