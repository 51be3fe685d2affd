"""How big a network spec is before it is built: neurons, synapses, bytes and cost per simulated step.

The compiler allocates everything at once, so a spec with a GC assembly of 10⁹ neurons — or a
``Prob`` projection whose random matrix is pre × post doubles — would die of MemoryError minutes
later. The estimate lets a caller refuse such a spec up front. The byte figures are upper bounds
measured on the compiler and engine of this package (``benchmarks/footprint.py`` checks them against
the peak resident memory of real builds); the cost per step is a rough figure for a time estimate,
not a benchmark.
"""

from __future__ import annotations

from dataclasses import dataclass

from cerebellum_lab.network.spec import CONNECTOR_ALIASES, NetworkSpec, PopulationSpec, ProjectionSpec

#: Bytes per neuron: parameters, state, history, current and the per-step stimulus buffers of a run.
BYTES_PER_NEURON = 200
#: Peak bytes per synapse while compiling (int64 index pairs and their sort order, CSR arrays, STDP
#: state): the largest of the build and the running simulation's needs. Measured 218–232 B with
#: `python benchmarks/footprint.py` (GC 10⁵ and 3·10⁵, peak RSS less the same process without it).
BYTES_PER_SYNAPSE = 250
#: A ``Prob`` connector draws one float64 per (pre, post) pair, plus its mask.
BYTES_PER_PROB_PAIR = 9
#: Seconds per neuron and simulated step (4 Izhikevich sub-steps, delivery, STDP), one thread.
SECONDS_PER_NEURON_STEP = 5e-8
#: Seconds per synapse and simulated step (spike delivery and STDP, amortised at typical rates).
SECONDS_PER_SYNAPSE_STEP = 2e-10


def projection_synapses(spec: NetworkSpec, projection: ProjectionSpec) -> int:
    """The number of synapses a projection makes (the expected number for ``Prob``)."""
    pre, post = spec.populations[projection.pre], spec.populations[projection.post]
    kind = CONNECTOR_ALIASES.get(projection.connector.type, projection.connector.type)
    same = projection.pre == projection.post and not projection.connector.allow_self
    if kind == "Rand":
        return int(projection.connector.n or 0) * post.size
    if kind == "RandPerAssembly":
        return int(projection.connector.n or 0) * pre.n_assemblies * post.size
    if kind == "Prob":
        return int(round(float(projection.connector.p or 0.0) * pre.size * post.size))
    if kind == "A2A":
        return pre.size * post.size - (min(pre.size, post.size) if same else 0)
    if kind == "O2O":
        return pre.size
    if kind == "GroupO2O":
        return _group_pairs(pre, post, projection.connector.assembly_map)
    return pre.size * post.size


def _group_pairs(pre: PopulationSpec, post: PopulationSpec, assembly_map: dict[str, str] | None) -> int:
    matched = len(assembly_map) if assembly_map is not None else min(pre.n_assemblies, post.n_assemblies)
    return matched * pre.assembly_size * post.assembly_size


@dataclass(frozen=True)
class NetworkFootprint:
    neurons: int
    synapses: int
    peak_bytes: int
    seconds_per_step: float


def footprint(spec: NetworkSpec) -> NetworkFootprint:
    """Neurons, synapses, peak bytes of building and running ``spec``, and its cost per step."""
    neurons = sum(p.size for p in spec.populations.values())
    synapses = 0
    transient = 0
    for projection in spec.projections.values():
        synapses += projection_synapses(spec, projection)
        if CONNECTOR_ALIASES.get(projection.connector.type) == "Prob":
            pre, post = spec.populations[projection.pre], spec.populations[projection.post]
            transient = max(transient, BYTES_PER_PROB_PAIR * pre.size * post.size)
    peak = neurons * BYTES_PER_NEURON + synapses * BYTES_PER_SYNAPSE + transient
    return NetworkFootprint(neurons, synapses, peak,
                            neurons * SECONDS_PER_NEURON_STEP + synapses * SECONDS_PER_SYNAPSE_STEP)
