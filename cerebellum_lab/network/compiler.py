"""Compile a validated :class:`NetworkSpec` and a seed into flat, immutable arrays.

The builder walks the spec once, in a fixed order (populations as declared, then projections as
declared), and normalises every dtype, so that the same spec and seed give bit-identical arrays. Each
projection's random wiring comes from a generator derived from the seed and the projection's name
(:func:`named_rng`): adding a projection does not rewire the others. Each plastic projection's rule
is sampled into its own STDP table; a plastic synapse carries the index of its rule's table (rules are
numbered in order of first use), so one rule — NeMo's case — gives the arrays NeMo's model has.
"""

from __future__ import annotations

from dataclasses import dataclass
from types import MappingProxyType
from typing import Any

import numpy as np

from cerebellum_lab.network.arrays import NeuronArrays, StdpTable, SynapseArrays
from cerebellum_lab.network.csr import CsrSynapses, build_csr
from cerebellum_lab.network.dynamics import PARAMETER_ROWS, dynamics_id, registered_dynamics
from cerebellum_lab.network.plasticity import sample_stdp_table
from cerebellum_lab.network.spec import NetworkSpec, PopulationSpec, ProjectionSpec, validate_network_spec
from cerebellum_lab.rng import named_rng


@dataclass(frozen=True)
class Slice:
    """A half-open index range [start, stop) into the network's neurons or synapses."""

    start: int
    stop: int

    @property
    def size(self) -> int:
        return self.stop - self.start

    def indices(self) -> np.ndarray:
        return np.arange(self.start, self.stop, dtype=np.int32)

    def as_slice(self) -> slice:
        return slice(self.start, self.stop)


@dataclass(frozen=True)
class CompiledNetwork:
    """Everything the engine needs, plus the names that let the layers above address it.

    ``populations`` maps a population to its neuron range, ``assemblies[pop][assembly]`` to an
    assembly's range, ``projections`` to the projection's range of synapses in input order.
    ``plastic_synapses`` (int32) lists the input-order indices of the plastic synapses. ``stdp`` holds
    one table per plasticity rule in use, in the order ``stdp_rules`` names them (a plastic synapse's
    ``synapses.rule`` indexes it); ``plasticity`` maps each projection to its rule's name (None: static).
    """

    name: str
    seed: int
    neurons: NeuronArrays
    synapses: SynapseArrays
    csr: CsrSynapses
    stdp: tuple[StdpTable, ...]
    stdp_rules: tuple[str, ...]
    plastic_synapses: np.ndarray
    populations: MappingProxyType
    assemblies: MappingProxyType
    projections: MappingProxyType
    plasticity: MappingProxyType

    @property
    def n_neurons(self) -> int:
        return self.neurons.n

    @property
    def n_synapses(self) -> int:
        return self.synapses.n

    @property
    def labels(self) -> tuple[tuple[str, int, int], ...]:
        """(population, start, stop) triples, as the engine takes them for its error messages."""
        return tuple((name, s.start, s.stop) for name, s in self.populations.items())

    @property
    def nbytes(self) -> int:
        return (
            self.neurons.nbytes
            + self.synapses.nbytes
            + self.csr.nbytes
            + self._stdp_nbytes
            + self.plastic_synapses.nbytes
        )

    @property
    def _stdp_nbytes(self) -> int:
        return sum(t.prefire.nbytes + t.postfire.nbytes + t.bounds.nbytes for t in self.stdp)

    def stdp_table(self, projection: str) -> StdpTable | None:
        """The STDP table of ``projection``'s rule, or None for a static projection."""
        rule = self.plasticity[projection]
        return None if rule is None else self.stdp[self.stdp_rules.index(rule)]

    def memory_report(self) -> dict[str, Any]:
        """Sizes in bytes of each part, for logs and the README."""
        return {
            "neurons": self.neurons.nbytes,
            "synapses_input_order": self.synapses.nbytes,
            "csr": self.csr.nbytes,
            "stdp_tables": self._stdp_nbytes,
            "plastic_index": self.plastic_synapses.nbytes,
            "total": self.nbytes,
        }

    def summary(self) -> dict[str, Any]:
        """Sizes of populations and projections (and the weights), e.g. to check against a table."""
        return {
            "name": self.name,
            "seed": self.seed,
            "neurons": self.n_neurons,
            "synapses": self.n_synapses,
            "plastic_synapses": int(self.plastic_synapses.size),
            "populations": {name: s.size for name, s in self.populations.items()},
            "projections": {name: s.size for name, s in self.projections.items()},
            "bytes": self.nbytes,
        }

    def assembly(self, population: str, assembly: str) -> Slice:
        try:
            return self.assemblies[population][assembly]
        except KeyError:
            known = {p: list(a) for p, a in self.assemblies.items()}
            raise KeyError(f"no assembly {population}.{assembly}; the network has {known}") from None


def _population_arrays(population: PopulationSpec) -> dict[str, np.ndarray]:
    """The population's rows of ``NeuronArrays``: its model's kernel parameters, v0, u0 and bias."""
    n = population.size
    neuron = population.neuron
    u0 = population.u0 if population.u0 is not None else neuron.initial_u(population.v0)
    rows = np.asarray(neuron.kernel_parameters(), np.float32)
    readable = registered_dynamics(neuron.dynamics).parameter_rows
    if rows.size > readable:
        raise ValueError(f"neuron model {neuron.name!r} gives {rows.size} kernel parameters; its dynamics "
                         f"{neuron.dynamics!r} reads {readable}")
    params = np.zeros((PARAMETER_ROWS, n), np.float32)
    params[: rows.size] = rows[:, None]
    return {
        "params": params,
        "v0": np.full(n, population.v0, np.float32),
        "u0": np.full(n, u0, np.float32),
        "bias": np.full(n, population.bias, np.float32),
    }


def _dynamics_ranges(spec: NetworkSpec, populations: dict[str, Slice]) -> list[tuple[int, int, int]]:
    """(dynamics, start, stop) of each run of consecutive populations with one dynamics: the kernel updates
    a range with one function over slices, so an Izhikevich-only network is one range (the loops of the
    engine before there were other models)."""
    ranges: list[list[int]] = []
    for name, population in spec.populations.items():
        kind, piece = dynamics_id(population.neuron.dynamics), populations[name]
        if ranges and ranges[-1][0] == kind:
            ranges[-1][2] = piece.stop
        else:
            ranges.append([kind, piece.start, piece.stop])
    return [(k, lo, hi) for k, lo, hi in ranges]


def _projection_weights(
    projection: ProjectionSpec, pre: PopulationSpec, pre_local: np.ndarray, post_local: np.ndarray
) -> np.ndarray:
    weight = np.full(pre_local.shape, projection.weight, np.float64)
    if projection.weight_profile == "assembly_distance":
        size = pre.assembly_size
        distance = np.abs(pre_local % size - post_local % size)
        weight = weight * distance / max(size - 1, 1)
    return weight.astype(np.float32)


def compile_network(spec: NetworkSpec, seed: int) -> CompiledNetwork:
    """Build ``spec`` with random draws derived from ``seed``; validates first."""
    validate_network_spec(spec)
    populations: dict[str, Slice] = {}
    assemblies: dict[str, MappingProxyType] = {}
    parts: dict[str, list[np.ndarray]] = {k: [] for k in ("params", "v0", "u0", "bias")}
    start = 0
    for name, population in spec.populations.items():
        populations[name] = Slice(start, start + population.size)
        assemblies[name] = MappingProxyType(
            {
                assembly: Slice(start + k * population.assembly_size, start + (k + 1) * population.assembly_size)
                for k, assembly in enumerate(population.assembly_names)
            }
        )
        for key, values in _population_arrays(population).items():
            parts[key].append(values)
        start += population.size
    neurons = NeuronArrays.from_params(np.concatenate(parts["params"], axis=1), _dynamics_ranges(spec, populations),
                                       *(np.concatenate(parts[k]) for k in ("v0", "u0", "bias")))

    rule_names = spec.rule_names()
    rule_index = {rule: k for k, rule in enumerate(rule_names)}
    sources, targets, delays, weights, plastic, rules = [], [], [], [], [], []
    projections: dict[str, Slice] = {}
    n_synapses = 0
    for name, projection in spec.projections.items():
        ends = spec.ends(projection)
        pre_local, post_local = projection.connector.build(ends, named_rng(seed, f"projection/{name}"))
        sources.append(pre_local + populations[projection.pre].start)
        targets.append(post_local + populations[projection.post].start)
        delays.append(np.full(pre_local.size, projection.delay, np.int32))
        weights.append(_projection_weights(projection, ends.pre, pre_local, post_local))
        plastic.append(np.full(pre_local.size, projection.plasticity is not None, np.bool_))
        rules.append(np.full(pre_local.size, rule_index.get(projection.plasticity, -1), np.int32))
        projections[name] = Slice(n_synapses, n_synapses + pre_local.size)
        n_synapses += pre_local.size

    def joined(chunks: list[np.ndarray], dtype) -> np.ndarray:
        return np.concatenate(chunks).astype(dtype) if chunks else np.zeros(0, dtype)

    synapses = SynapseArrays.create(
        joined(sources, np.int32), joined(targets, np.int32), joined(delays, np.int32),
        joined(weights, np.float32), joined(plastic, np.bool_), joined(rules, np.int32),
    )
    plastic_synapses = np.flatnonzero(synapses.plastic).astype(np.int32)
    plastic_synapses.setflags(write=False)
    return CompiledNetwork(
        name=spec.name,
        seed=int(seed),
        neurons=neurons,
        synapses=synapses,
        csr=build_csr(synapses, neurons.n),
        stdp=tuple(sample_stdp_table(spec.plasticity[rule]) for rule in rule_names),
        stdp_rules=tuple(rule_names),
        plastic_synapses=plastic_synapses,
        populations=MappingProxyType(populations),
        assemblies=MappingProxyType(assemblies),
        projections=MappingProxyType(projections),
        plasticity=MappingProxyType({name: p.plasticity for name, p in spec.projections.items()}),
    )
