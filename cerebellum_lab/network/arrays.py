"""Flat, fixed-dtype arrays that describe a network to the engine.

These are the contract between the compiler (which builds them from a validated spec), the NeMo
replay (which reads them from a reference case) and the engine (which runs them). Nothing here knows
of YAML or of robots. Every array is C-contiguous and has exactly the dtype given, so that each Numba
kernel is compiled for one signature only.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from cerebellum_lab.network.dynamics import IZHIKEVICH, PARAMETER_ROWS, registered_ids

#: NeMo's CPU backend supports delays of 1 ... 64 steps (1 ms each).
MAX_DELAY = 64
#: NeMo stores weights in fixed point Q11.20: |w| must stay below 2**11.
MAX_ABS_WEIGHT = 2048.0
#: NeMo's STDP window: prefire and postfire tables together hold at most 64 entries.
MAX_STDP_WINDOW = 64


def _frozen_array(values, dtype) -> np.ndarray:
    """A C-contiguous copy of ``values`` with the given dtype, made read-only."""
    array = np.ascontiguousarray(np.array(values, dtype=dtype, copy=True))
    array.setflags(write=False)
    return array


@dataclass(frozen=True)
class NeuronArrays:
    """Parameters and initial state of N neurons.

    ``params`` (float32 [``dynamics.PARAMETER_ROWS``, N]) holds each neuron's parameters, one row each, in
    its dynamics' order; ``dynamics`` (int64 [M, 3]) the contiguous ranges (dynamics id, start, stop) that
    cover 0 … N in order, one per run of neurons with the same dynamics (an id of :mod:`.dynamics`' registry):
    the kernel updates each range with its dynamics' function (the compiler lays the neurons out by
    population, so a range is one or more whole populations). ``v0``, ``u0`` (float32 [N]) are the initial
    state: v the membrane potential, u Izhikevich's recovery variable or LIF's refractory steps left (a
    dynamics' second variable). ``a``, ``b``, ``c``, ``d`` are rows 0 … 3, an Izhikevich neuron's parameters
    (NeMo's replay and the benchmarks read them by these names).

    ``bias`` is the constant external current a neuron receives in every step in which the caller
    gives it no other external current; a current given for a step replaces it for that step
    (NeMo's ``istim`` semantics). The paper's constant inhibition of the Purkinje cells is a bias.
    """

    params: np.ndarray
    dynamics: np.ndarray
    v0: np.ndarray
    u0: np.ndarray
    bias: np.ndarray

    @classmethod
    def create(cls, a, b, c, d, v0, u0, bias=None) -> NeuronArrays:
        """N Izhikevich neurons (NeMo's only model): one range of dynamics 0."""
        a = _frozen_array(a, np.float32)
        n = a.shape[0]
        params = np.stack([a, *(_checked(name, values, n) for name, values in (("b", b), ("c", c), ("d", d)))])
        return cls.from_params(params, [(IZHIKEVICH, 0, n)], v0, u0, bias)

    @classmethod
    def from_params(cls, params, dynamics, v0, u0, bias=None) -> NeuronArrays:
        """Neurons of any registered dynamics: ``params`` [≤ PARAMETER_ROWS, N] (missing rows are 0), ``dynamics``
        (id, start, stop) rows."""
        given = np.asarray(params, np.float32)
        if given.ndim != 2 or given.shape[0] > PARAMETER_ROWS:
            raise ValueError(f"neuron params must be [<= {PARAMETER_ROWS}, N], got shape {given.shape}")
        n = given.shape[1]
        full = np.zeros((PARAMETER_ROWS, n), np.float32)
        full[: given.shape[0]] = given
        ranges = np.array(dynamics, dtype=np.int64).reshape(-1, 3)
        bounds = [0, *ranges[:, 2].tolist()]
        known = registered_ids()
        if (ranges[:, 1].tolist() != bounds[:-1] or bounds[-1] != n or np.any(ranges[:, 2] < ranges[:, 1])
                or not np.all(np.isin(ranges[:, 0], list(known)))):
            raise ValueError(f"neuron dynamics ranges must be (id in {known}, start, stop) rows "
                             f"covering 0 ... {n} in order, got {ranges.tolist()}")
        bias = np.zeros(n, np.float32) if bias is None else bias
        return cls(params=_frozen_array(full, np.float32), dynamics=_frozen_array(ranges, np.int64),
                   v0=_checked("v0", v0, n), u0=_checked("u0", u0, n), bias=_checked("bias", bias, n))

    @property
    def a(self) -> np.ndarray:
        return self.params[0]

    @property
    def b(self) -> np.ndarray:
        return self.params[1]

    @property
    def c(self) -> np.ndarray:
        return self.params[2]

    @property
    def d(self) -> np.ndarray:
        return self.params[3]

    @property
    def n(self) -> int:
        return int(self.params.shape[1])

    @property
    def nbytes(self) -> int:
        return sum(getattr(self, f).nbytes for f in ("params", "dynamics", "v0", "u0", "bias"))


def _checked(name: str, values, n: int) -> np.ndarray:
    array = _frozen_array(values, np.float32)
    if array.shape != (n,):
        raise ValueError(f"neuron array {name!r} has shape {array.shape}, expected ({n},)")
    return array


@dataclass(frozen=True)
class SynapseArrays:
    """S synapses in input order; the position of a synapse is its identity.

    ``source``, ``target``: int32 [S]; ``delay``: int32 [S] in 1 ... 64 steps; ``weight``: float32 [S]
    in NeMo's units (as given, before fixed-point conversion); ``plastic``: bool [S]; ``rule``: int32 [S],
    the STDP table of a plastic synapse (an index into the network's tables; −1 for a static one).
    Without ``rule`` every plastic synapse has table 0: NeMo's one STDP function per network.
    """

    source: np.ndarray
    target: np.ndarray
    delay: np.ndarray
    weight: np.ndarray
    plastic: np.ndarray
    rule: np.ndarray

    @classmethod
    def create(cls, source, target, delay, weight, plastic, rule=None) -> SynapseArrays:
        plastic = _frozen_array(plastic, np.bool_)
        if rule is None:
            rule = np.where(plastic, 0, -1)
        arrays = {
            "source": _frozen_array(source, np.int32),
            "target": _frozen_array(target, np.int32),
            "delay": _frozen_array(delay, np.int32),
            "weight": _frozen_array(weight, np.float32),
            "plastic": plastic,
            "rule": _frozen_array(rule, np.int32),
        }
        shapes = {name: array.shape for name, array in arrays.items()}
        if len(set(shapes.values())) != 1 or arrays["source"].ndim != 1:
            raise ValueError(f"synapse arrays must all be 1-D of one length, got {shapes}")
        if np.any(arrays["rule"][plastic] < 0):
            raise ValueError("every plastic synapse needs an STDP rule index >= 0")
        return cls(**arrays)

    @property
    def n(self) -> int:
        return int(self.source.shape[0])

    @property
    def nbytes(self) -> int:
        return sum(getattr(self, f).nbytes for f in ("source", "target", "delay", "weight", "plastic", "rule"))


@dataclass(frozen=True)
class StdpTable:
    """One STDP rule sampled at 1 ms, as NeMo's one STDP function per network (a network here may have
    several: a plastic synapse's ``SynapseArrays.rule`` says which).

    ``prefire[k]`` (float32 [Q]) is the change for a spike that arrives k steps before (or, k = 0, in
    the same step as) the postsynaptic spike; ``postfire[k]`` (float32 [P]) for one that arrives
    k + 1 steps after it. ``bounds`` (float32 [4]) are NeMo's minE, maxE, minI, maxI: excitatory
    weights stay in [minE, maxE], inhibitory ones in [maxI, minI] (maxI is the most negative).
    """

    prefire: np.ndarray
    postfire: np.ndarray
    bounds: np.ndarray

    @classmethod
    def create(cls, prefire, postfire, bounds) -> StdpTable:
        table = cls(
            prefire=_frozen_array(prefire, np.float32),
            postfire=_frozen_array(postfire, np.float32),
            bounds=_frozen_array(bounds, np.float32),
        )
        if table.prefire.size + table.postfire.size > MAX_STDP_WINDOW:
            raise ValueError(
                f"STDP window prefire + postfire = {table.prefire.size + table.postfire.size} steps; "
                f"NeMo allows at most {MAX_STDP_WINDOW}"
            )
        if table.bounds.shape != (4,):
            raise ValueError(f"STDP bounds must be [minE, maxE, minI, maxI], got shape {table.bounds.shape}")
        return table

    @classmethod
    def empty(cls) -> StdpTable:
        return cls.create(np.zeros(0), np.zeros(0), np.zeros(4))

    @property
    def enabled(self) -> bool:
        return self.prefire.size + self.postfire.size > 0
