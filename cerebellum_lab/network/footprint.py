"""How big a network spec is before it is built: neurons, synapses, bytes and cost per simulated step.

The compiler allocates everything at once, so a spec with a GC assembly of 10⁹ neurons — or a
``Prob`` projection whose random matrix is pre × post doubles — would die of MemoryError minutes
later. The estimate lets a caller refuse such a spec up front; each connector counts its own synapses
and the transient memory of building them (``Connector.count``, ``Connector.build_bytes``). The byte
figures are upper bounds measured on the compiler and engine of this package (``benchmarks/footprint.py``
checks them against the peak resident memory of real builds); the cost per step is a rough figure for a
time estimate, not a benchmark.
"""

from __future__ import annotations

from dataclasses import dataclass

from cerebellum_lab.network.spec import NetworkSpec, ProjectionSpec

#: Bytes per neuron: parameters, state, history, current and the per-step stimulus buffers of a run.
BYTES_PER_NEURON = 200
#: Peak bytes per synapse while compiling (int64 index pairs and their sort order, CSR arrays, STDP
#: state): the largest of the build and the running simulation's needs. Measured 218–232 B with
#: `python benchmarks/footprint.py` (GC 10⁵ and 3·10⁵, peak RSS less the same process without it).
BYTES_PER_SYNAPSE = 250
#: Seconds per neuron and simulated step (4 Izhikevich sub-steps, delivery, STDP), one thread.
SECONDS_PER_NEURON_STEP = 5e-8
#: Seconds per synapse and simulated step (spike delivery and STDP, amortised at typical rates).
SECONDS_PER_SYNAPSE_STEP = 2e-10


def projection_synapses(spec: NetworkSpec, projection: ProjectionSpec) -> int:
    """The number of synapses a projection makes, as its connector counts them (the expected number for
    a random count such as ``Prob``'s)."""
    return projection.connector.count(spec.ends(projection))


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
        transient = max(transient, projection.connector.build_bytes(spec.ends(projection)))
    peak = neurons * BYTES_PER_NEURON + synapses * BYTES_PER_SYNAPSE + transient
    return NetworkFootprint(neurons, synapses, peak,
                            neurons * SECONDS_PER_NEURON_STEP + synapses * SECONDS_PER_SYNAPSE_STEP)
