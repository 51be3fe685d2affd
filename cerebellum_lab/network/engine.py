"""Spiking engine with NeMo's exact semantics: the Python front end of the kernels.

``Simulation`` owns a network's state as flat arrays and advances it one ``run`` call (one jitted
kernel call) at a time. The step's rules are in :mod:`cerebellum_lab.network.kernels` (one body for one
thread and for several, bit for bit the same; :mod:`cerebellum_lab.network.work_split` splits the work).
"""

from __future__ import annotations

import math
from collections.abc import Iterator, Mapping, Sequence
from contextlib import contextmanager
from dataclasses import dataclass
from typing import Any

import numba
import numpy as np

from cerebellum_lab.network.arrays import (
    MAX_ABS_WEIGHT,
    MAX_STDP_WINDOW,
    NeuronArrays,
    StdpTable,
    SynapseArrays,
)
from cerebellum_lab.network.csr import CsrSynapses, build_csr
from cerebellum_lab.network.dynamics import IZHIKEVICH, dynamics_name, registered_ids
from cerebellum_lab.network.kernels import (
    _ALWAYS_OPEN,
    _LUT_STRIDE,
    APPLY_KERNELS,
    FRACTIONAL_BITS,
    RUN_KERNELS,
    NeuronState,
    StdpState,
    SynapseState,
    _close_window_kernel,
    _stdp_group,
    _stdp_lut_kernel,
    _window_masks,
    from_fixed,
    run_kernel_for,
    to_fixed,
)
from cerebellum_lab.network.work_split import dynamics_blocks, stdp_work_capacity

__all__ = ["NonFiniteStateError", "Simulation", "SpikeTrain", "to_fixed", "from_fixed", "FRACTIONAL_BITS"]


class NonFiniteStateError(FloatingPointError):
    """A neuron's v or u became NaN or infinite; the message names its population and the step."""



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
# Python front end
# --------------------------------------------------------------------------------------------------


def available_threads() -> int:
    """The most threads a simulation may use: Numba's pool (``NUMBA_NUM_THREADS``, all cores unless set)."""
    return int(numba.config.NUMBA_NUM_THREADS)


def check_thread_count(threads: int) -> int:
    """``threads`` as an int in 1 … :func:`available_threads`, or ValueError naming what is allowed."""
    whole = isinstance(threads, (int, np.integer)) and not isinstance(threads, bool)
    if not whole or not 1 <= threads <= available_threads():
        raise ValueError(f"threads must be an integer from 1 to {available_threads()} (NUMBA_NUM_THREADS), "
                         f"got {threads!r}")
    return int(threads)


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
    """A network of Izhikevich (and leaky integrate-and-fire) neurons with NeMo's exact update, delivery and
    STDP rules (the Izhikevich update is NeMo's; LIF, or any dynamics registered in :mod:`.dynamics`, takes the
    same input current through its own update).

    ``labels`` are ``(population, start, stop)`` ranges used only to name a neuron in error messages.
    ``threads`` > 1 runs the kernels compiled for threads (:mod:`.kernels`): the same spikes, weights and
    accumulators as one thread, bit for bit, whatever the count (at most Numba's ``NUMBA_NUM_THREADS``).
    """

    @classmethod
    def from_network(cls, network: Any, threads: int = 1) -> Simulation:
        """A fresh engine for a compiled network (its initial state and weights, reusing its CSR layout).

        ``network`` is anything with ``neurons``, ``synapses``, ``stdp``, ``labels`` and ``csr`` (a
        :class:`~cerebellum_lab.network.compiler.CompiledNetwork`): the compiler knows no backend.
        """
        return cls(network.neurons, network.synapses, network.stdp, labels=network.labels, csr=network.csr,
                   threads=threads)

    def __init__(
        self,
        neurons: NeuronArrays,
        synapses: SynapseArrays,
        stdp: StdpTable | Sequence[StdpTable] | None = None,
        labels: Sequence[tuple[str, int, int]] = (),
        csr: CsrSynapses | None = None,
        threads: int = 1,
    ) -> None:
        self._threads = check_thread_count(threads)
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

        self._params = _owned(neurons.params, np.float32)
        self._dynamics = _owned(neurons.dynamics, np.int64)
        # the kernel of this network's set of dynamics, the one it runs on (built on first use, then shared by
        # every network of the same set); NeMo's network (Izhikevich neurons only) runs the kernel that
        # knows no other dynamics
        kinds = self._dynamics[:, 0].tolist()
        self._run_kernel = run_kernel_for(kinds, threaded=self._threads > 1)
        self._apply_kernel = APPLY_KERNELS[self._threads > 1]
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

        window_bits = self._set_stdp_tables(_stdp_tables(stdp, cs.n_rules))
        self._set_plastic_synapses(cs, window_bits)
        self._set_kernel_arguments()

    def _set_stdp_tables(self, tables: list[tuple[np.ndarray, np.ndarray, np.ndarray]]) -> np.ndarray:
        """Each rule's tables in fixed point, NeMo's sign groups and window masks, its bounds and its lookup
        table; returns each rule's window bits (for the pairs' windows)."""
        self._stdp_enabled = any(prefire.size + postfire.size > 0 for prefire, postfire, _ in tables)
        n_rules = len(tables)
        self._n_pre = np.array([prefire.size for prefire, _, _ in tables], np.int64)
        self._n_post = np.array([postfire.size for _, postfire, _ in tables], np.int64)
        self._open_from = _ALWAYS_OPEN  # NeMo's rule until a closed window is run
        self._probing = False  # inside probe(): no learning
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

        return window_bits

    def _set_plastic_synapses(self, cs: CsrSynapses, window_bits: np.ndarray) -> None:
        """The plastic synapses' CSR views, and each (source, delay) pair's arrival shift and window."""
        n_rules = len(window_bits)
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

    def _set_kernel_arguments(self) -> None:
        """The kernels' arguments grouped by name, the empty stimuli, and the run kernel's scratch."""
        n = self._n
        # read instead of a stimulus when none is given: "no current" (NaN) and "not forced"
        self._empty_istim = np.full((1, n), np.nan, np.float32)
        self._empty_fstim = np.zeros((1, n), np.bool_)
        # the kernels' arguments, grouped by name (the arrays are the ones above, changed in place)
        self._neuron_state = NeuronState(self._params, self._dynamics, self._bias, self._v, self._u,
                                         self._hist, self._current, self._fired)
        self._synapse_state = SynapseState(self._delay_mask, self._row_ptr, self._slot, self._wfix, self._isum)
        self._stdp_state = StdpState(self._plastic_targets, self._target_ptr, self._plastic_ptr, self._plastic_pair,
                                     self._pair_source, self._pair_shift, self._pair_window, self._pair_dw,
                                     self._pair_ptr, self._stdp_acc, self._stdp_lut, self._pot_bits, self._dep_bits,
                                     self._pre_post_bits, self._post_pre_bits, self._n_post, self._n_pre)
        # the run kernel's scratch: fixed neuron blocks (one per range of one dynamics on one thread; 4 per
        # thread on several, so a slow thread is not the step's tail; none straddles two dynamics) and the STDP
        # work items; the results do not depend on either
        self._blocks, self._block_dynamics = dynamics_blocks(self._dynamics,
                                                             4 * self._threads if self._threads > 1 else 1)
        self._block_count = np.zeros(self._blocks.size - 1, np.int64)
        capacity = stdp_work_capacity(self._target_ptr, self._plastic_ptr)
        self._item_lo = np.zeros(capacity, np.int64)
        self._item_hi = np.zeros(capacity, np.int64)

    def _update_slots(self) -> None:
        """Where each synapse delivers: its target in the excitatory (w >= 0) or inhibitory half.

        The sign of a weight is fixed between ``set_weights``/``set_state`` calls (STDP never flips
        it; a weight of 0 delivers nothing to either sum), so the half is chosen once here.
        """
        target = self._csr.target.astype(np.int64)
        self._slot[:] = target + self._n * (self._wfix < 0)

    # ---- properties --------------------------------------------------------------------------------

    @property
    def threads(self) -> int:
        """The threads this simulation's kernels run on."""
        return self._threads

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

    def add_to_weights(self, synapses: np.ndarray, delta: np.ndarray, lower: float, upper: float) -> None:
        """Add ``delta`` to the weights of excitatory ``synapses`` (input order) in NeMo's fixed point, each
        kept in [``lower``, ``upper``]: a plasticity rule that is not NeMo's STDP (applied between runs, as
        ``apply_stdp``). The change is rounded to Q11.20 as NeMo rounds a weight it is given."""
        if self._probing:
            raise RuntimeError("add_to_weights inside probe(): a probe must leave the weights as they are")
        if not 0.0 <= lower <= upper < MAX_ABS_WEIGHT:
            raise ValueError(f"bounds [{lower}, {upper}] must satisfy 0 ≤ lower ≤ upper < {MAX_ABS_WEIGHT:g}")
        delta = np.asarray(delta, dtype=np.float64)
        if not np.all(np.isfinite(delta)):
            raise ValueError("delta must be finite")
        position = self._csr.position[np.asarray(synapses, dtype=np.int64)]
        if np.any(self._wfix[position] < 0):
            raise ValueError("add_to_weights changes excitatory synapses only")
        bounds = to_fixed(np.array([lower, upper], np.float32)).astype(np.int64)
        changed = self._wfix[position].astype(np.int64) + to_fixed(np.clip(delta, -upper, upper)).astype(np.int64)
        self._wfix[position] = np.clip(changed, bounds[0], bounds[1]).astype(np.int32)

    # ---- running -----------------------------------------------------------------------------------

    def run(
        self,
        n_steps: int,
        istim: np.ndarray | None = None,
        fstim: np.ndarray | None = None,
        learn: bool = True,
        closed_window: bool = False,
        window_from: int = 0,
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
        the previous call's to this one. ``window_from`` (with ``closed_window``) opens that window
        so many steps into the call: its earlier steps count for no pair, exactly as a ``learn=False``
        call of them before a closed window of the rest would (the same spikes and weights, bit for
        bit), in one kernel call instead of two — a network settling on a new input before it is taught.
        Raises NonFiniteStateError right after the step in which a v or u became NaN or infinite.
        """
        n_steps = int(n_steps)
        if n_steps < 0:
            raise ValueError(f"n_steps must be >= 0, got {n_steps}")
        n = self._n
        istim_k, has_istim, fstim_k, has_fstim = self._stimuli(n_steps, istim, fstim)
        stdp_on = bool(learn) and self._stdp_enabled and self._stdp_acc.size > 0
        window_from = int(window_from)
        if window_from and not (closed_window and 0 <= window_from < n_steps):
            raise ValueError(f"window_from={window_from} needs closed_window=True and 0 ≤ window_from < n_steps "
                             f"({n_steps})")
        if stdp_on and self._probing:
            raise RuntimeError("a run inside probe() must not learn (learn=False)")

        cap = max(n, min(n_steps * n, 1 << 16))
        spk_step = np.empty(cap, np.int32)
        spk_neuron = np.empty(cap, np.int32)
        t, n_spk, bad = 0, 0, -1
        # an open run after a closed window starts where that window ended: the window has already
        # evaluated its last P steps' postsynaptic spikes, which would otherwise be counted twice
        stdp_t_start = np.int64(self._step + window_from) if closed_window else self._open_from
        if self._threads > 1:
            numba.set_num_threads(self._threads)
        while True:
            t, n_spk, bad = self._run_kernel(
                self._neuron_state, self._synapse_state, self._stdp_state, stdp_on, istim_k, has_istim, fstim_k,
                has_fstim, t, n_steps, spk_step, spk_neuron, n_spk, self._step, stdp_t_start, self._blocks,
                self._block_dynamics, self._block_count, self._item_lo, self._item_hi)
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
            _close_window_kernel(self._hist, self._stdp_state, np.int64(self._step - 1), stdp_t_start, self._item_lo,
                                 self._item_hi)
        steps = spk_step[:n_spk].copy()
        neurons = spk_neuron[:n_spk].copy()
        if bad >= 0:
            raise NonFiniteStateError(self._non_finite_message(int(bad), start + int(t) - 1))
        counts = np.bincount(neurons, minlength=n).astype(np.int32)
        return SpikeTrain(steps=steps, neurons=neurons, counts=counts, n_steps=int(t))

    def _stimuli(self, n_steps: int, istim: np.ndarray | None, fstim: np.ndarray | None
                 ) -> tuple[np.ndarray, bool, np.ndarray, bool]:
        """The kernels' stimulus arrays (checked, C-ordered) and whether each was given."""
        if istim is None:
            istim_k, has_istim = self._empty_istim, False
        else:
            istim_k, has_istim = _as_kernel_array(istim, np.float32, (n_steps, self._n), "istim"), True
        if fstim is None:
            fstim_k, has_fstim = self._empty_fstim, False
        else:
            fstim_k, has_fstim = _as_kernel_array(fstim, np.bool_, (n_steps, self._n), "fstim"), True
        return istim_k, has_istim, fstim_k, has_fstim

    @contextmanager
    def probe(self) -> Iterator[None]:
        """Runs inside leave the network as they found it: membrane state, firing history (and with it
        every spike still in flight and every STDP evaluation still pending), the step count and the STDP
        window are restored on leaving. For asking a network what it would do without that question
        changing what it does next (babbling's probes of the map's prediction): a probe run right before
        a teaching run otherwise leaves its own answer in the history, and the teaching run pairs with it.
        Inside, runs must not learn and ``apply_stdp`` is refused: weights and accumulators cannot change."""
        saved = (self._v.copy(), self._u.copy(), self._hist.copy(), self._step, self._open_from)
        self._probing = True
        try:
            yield
        finally:
            self._probing = False
            v, u, hist, self._step, self._open_from = saved
            self._v[:], self._u[:], self._hist[:] = v, u, hist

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
        if self._probing:
            raise RuntimeError("apply_stdp inside probe(): a probe must leave the weights as they are")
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
        if self._threads > 1:
            numba.set_num_threads(self._threads)
        self._apply_kernel(self._wfix, self._plastic_index, self._plastic_ptr, self._stdp_acc, fx_reward,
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


class _KernelTable(Mapping[str, Any]):
    """The kernels by name, for benchmarks and signature checks: the fixed ones (``run`` and ``threaded_run``
    are the Izhikevich-only kernels), and each run kernel built so far for another set of dynamics, named by
    the set (``run[izhikevich+lif]``, ``threaded_run[izhikevich+lif]``). Live: a kernel built after this
    table was read is in it the next time, so a signature check covers every kernel a process compiled."""

    def __init__(self, fixed: dict[str, Any]) -> None:
        self._fixed = fixed

    def _all(self) -> dict[str, Any]:
        built = {f"{'threaded_run' if threaded else 'run'}[{'+'.join(_dynamics_label(k) for k in key)}]": kernel
                 for (key, threaded), kernel in RUN_KERNELS.items() if key != (IZHIKEVICH,)}
        return {**self._fixed, **built}

    def __getitem__(self, name: str) -> Any:
        return self._all()[name]

    def __iter__(self) -> Iterator[str]:
        return iter(self._all())

    def __len__(self) -> int:
        return len(self._all())


def _dynamics_label(kind: int) -> str:
    """A dynamics' name in a kernel's label; ``name#id`` once unregistered (its kernel stays built, and a
    dynamics registered later under the same name has another id, so two kernels must not share a label)."""
    name = dynamics_name(kind)
    return name if kind in registered_ids() else f"{name}#{kind}"


#: The kernels, for benchmarks and signature checks (:class:`_KernelTable`).
KERNELS: Mapping[str, Any] = _KernelTable({
    "run": RUN_KERNELS[(IZHIKEVICH,), False], "apply_stdp": APPLY_KERNELS[False],
    "threaded_run": RUN_KERNELS[(IZHIKEVICH,), True], "threaded_apply_stdp": APPLY_KERNELS[True],
    "close_window": _close_window_kernel, "stdp_group": _stdp_group,
    "stdp_lut": _stdp_lut_kernel, "window_masks": _window_masks})
