"""A network spec as a PyNN script (issue 28): ``cerebellum-lab-network network=<name> export.pynn=FILE.py``.

The script is written once from the *compiled* network, so it holds exactly the synapses this project's engine
runs (every connector's draw already made from the seed), not connectors that PyNN would draw again with other
random numbers: ``FILE.py`` beside ``FILE.npz`` (the neurons' parameters and each projection's connection list,
``allow_pickle=False``). It imports nothing of this package and runs on any PyNN back-end as PyNN's examples do,
``python FILE.py nest`` (the simulator's name as its first argument), optionally with spike trains for some
populations (``--inputs SPIKES.npz``: ``<population>/times_ms``, ``<population>/neurons``; those populations become
``SpikeSourceArray``s), for ``--duration`` ms, printing one JSON line of rates per population and saving every
spike with ``--save``.

**Units.** The engine works in NeMo's: an Izhikevich neuron's input current ``I`` (dimensionless, in mV/ms) enters
``dv/dt = 0.04v² + 5v + 140 − u + I`` over one 1-ms step integrated in four 0.25-ms sub-steps (NeMo), and a spike
of weight ``w`` adds ``w`` to the target's ``I`` for the step after its delay. Over that step it raises ``v`` by
``w`` · 1 ms to first order: a voltage step of ``w`` mV. PyNN's ``Izhikevich`` has voltage-step (Dirac delta)
synapses, weights in mV (pyNN.nest: NEST's ``izhikevich``, ``V_m += w``), so **w_PyNN [mV] = w_NeMo × 1 ms**,
numerically equal. A negative (inhibitory) weight goes onto the ``inhibitory`` receptor *with its sign*, as PyNN
takes a current-based synapse's inhibitory weights: pyNN.nest's Izhikevich has one voltage-step receptor and
steps v by the weight as given (measured: +5 on its inhibitory receptor raises v by 5 mV, −5 lowers it). The
constant current (``bias``, NeMo units, i.e. pA in NEST's ``izhikevich``, whose ``I_e`` enters the equation as is)
becomes ``i_offset`` = bias / 1000 nA. Delays are whole 1-ms steps.

**The time step and NEST's numerics** (measured with ``benchmarks/nest_crosscheck.py``). The script runs at NeMo's
1-ms step and NEST's default forward Euler of v and u (``--timestep``, ``--izhikevich-2003`` for NEST's
``consistent_integration`` off, Izhikevich's published half steps). With those, Izhikevich's four patterns fire
within 4 % of this engine's counts and the granule cells, whose inputs are small, within 1 % of its rate. Where a
neuron's input is large they part: NEST's ``izhikevich`` takes a spike as an instantaneous step of v, NeMo as a
current held for the 1-ms step, integrated in four 0.25-ms sub-steps, a neuron that crosses threshold held for the
rest of the step. The climbing fibre's weight 500 makes that the difference between one spike (NeMo) and a jump
to v ≈ 435 integrated on (NEST: the stiff PC, a = 1, then bursts), and the DCN, driven by 120 MF at once, fire
faster under the jumps. A finer step does not close it (0.25 ms: PC 119 Hz against 28.5; the published numerics
at 0.25 ms silence the GC). Built-in NEST models offer Izhikevich's dynamics only with voltage-step synapses; a
model with NeMo's current pulse would have to be written in NESTML.

**Plasticity.** Plastic synapses are exported at the weights they have (a frozen network, as a trained DM or
cerebellum loaded from a run folder runs): the paper's STDP is applied by NeMo's ``applyStdp(reward)`` once per
control iteration with a reward the controller computes, and the push-pull rule rewards each PC by its own
climbing fibre; PyNN's ``STDPMechanism`` updates weights continuously and has no reward, so no PyNN synapse type
says it. Each plastic projection is named in the script's ``PLASTIC`` list.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from cerebellum_lab.errors import ConfigError
from cerebellum_lab.network.compiler import CompiledNetwork
from cerebellum_lab.network.dynamics import IZHIKEVICH
from cerebellum_lab.storage.atomic_files import write_npz_atomic, write_text_atomic

#: The engine's time step (ms): NeMo's and the exported script's.
STEP_MS = 1.0
#: NeMo's current units × 1 ms → PyNN Izhikevich's voltage step [mV] (the module docstring says why).
WEIGHT_TO_MV = 1.0 * STEP_MS
#: NeMo's (NEST izhikevich's pA) constant current → PyNN's i_offset [nA].
BIAS_TO_NA = 1e-3


def check_pynn_target(path: Any, key: str = "export.pynn") -> Path:
    """The script's path, refused in one line (naming ``key``) when it or its data file exists or is not a .py file."""
    if not isinstance(path, str) or not path.endswith(".py"):
        raise ConfigError(key, path, "must be the path of a new Python file (FILE.py)")
    target = Path(path).expanduser()
    for existing in (target, target.with_suffix(".npz")):
        if existing.exists():
            raise ConfigError(key, path, f"{existing} exists already; give a new file (nothing is overwritten)")
    if not target.parent.is_dir():
        raise ConfigError(key, path, f"its folder {target.parent} does not exist")
    return target


def check_exportable(network: CompiledNetwork, key: str = "network") -> None:
    """Every population must be an Izhikevich one: the PyNN cell type the script uses (a ConfigError naming the
    population's neuron model otherwise)."""
    for kind, lo, hi in np.asarray(network.neurons.dynamics):
        if int(kind) == IZHIKEVICH:
            continue
        names = [name for name, r in network.populations.items() if r.start < hi and r.stop > lo]
        raise ConfigError(f"{key}.populations.{names[0]}.neuron.model", "not izhikevich",
                          "the PyNN export writes PyNN's Izhikevich cells; this population's model has no PyNN "
                          "cell type here (izhikevich only)")


def export_arrays(network: CompiledNetwork) -> dict[str, np.ndarray]:
    """The data file's arrays: per population its neurons' a, b, c, d, v0, u0 and i_offset (nA); per projection its
    local pre and post indices, signed weights (mV) and delays (ms), split by sign (receptor)."""
    neurons, synapses = network.neurons, network.synapses
    arrays: dict[str, np.ndarray] = {}
    for name, r in network.populations.items():
        for k, row in enumerate("abcd"):
            arrays[f"population/{name}/{row}"] = neurons.params[k, r.start:r.stop].astype(np.float64)
        arrays[f"population/{name}/v0"] = neurons.v0[r.start:r.stop].astype(np.float64)
        arrays[f"population/{name}/u0"] = neurons.u0[r.start:r.stop].astype(np.float64)
        arrays[f"population/{name}/i_offset"] = neurons.bias[r.start:r.stop].astype(np.float64) * BIAS_TO_NA
    for name, (pre, post) in projection_ends(network).items():
        r = network.projections[name]
        source = synapses.source[r.start:r.stop] - network.populations[pre].start
        target = synapses.target[r.start:r.stop] - network.populations[post].start
        weight = synapses.weight[r.start:r.stop].astype(np.float64) * WEIGHT_TO_MV
        for receptor, keep in (("excitatory", weight >= 0), ("inhibitory", weight < 0)):
            prefix = f"projection/{name}/{receptor}"
            arrays[f"{prefix}/pre"] = source[keep].astype(np.int64)
            arrays[f"{prefix}/post"] = target[keep].astype(np.int64)
            arrays[f"{prefix}/weight"] = weight[keep]  # signed: see the module docstring
            arrays[f"{prefix}/delay"] = synapses.delay[r.start:r.stop][keep].astype(np.float64) * STEP_MS
    return arrays


def _population_of(network: CompiledNetwork, neuron: int) -> str:
    return next(name for name, r in network.populations.items() if r.start <= neuron < r.stop)


def projection_ends(network: CompiledNetwork) -> dict[str, tuple[str, str]]:
    """{projection: (pre population, post population)} of the compiled synapses."""
    synapses = network.synapses
    return {name: (_population_of(network, int(synapses.source[r.start])),
                   _population_of(network, int(synapses.target[r.start])))
            for name, r in network.projections.items() if r.stop > r.start}


def write_pynn_script(network: CompiledNetwork, target: Path, source: str) -> tuple[Path, Path]:
    """Write ``target`` (the script) and its data file beside it; ``source`` says where the spec came from (the
    script's header). Returns both paths."""
    check_exportable(network)
    ends = projection_ends(network)
    plastic = sorted(name for name, rule in network.plasticity.items() if rule is not None and name in ends)
    data = target.with_suffix(".npz")
    write_npz_atomic(data, export_arrays(network))
    populations = {name: r.size for name, r in network.populations.items()}
    write_text_atomic(target, script_text(network.name, source, populations, ends, plastic, data.name))
    return target, data


def script_text(name: str, source: str, populations: dict[str, int], ends: dict[str, tuple[str, str]],
                plastic: list[str], data_file: str) -> str:
    """The standalone PyNN script (PyNN and numpy only)."""
    return _TEMPLATE.format(name=name, source=source, populations=populations, projections=ends, plastic=plastic,
                            data_file=data_file, weight=WEIGHT_TO_MV, bias=BIAS_TO_NA, step=STEP_MS)


_TEMPLATE = '''"""The network {name!r} as a PyNN script, written by cerebellum-lab from {source}.

Run it on a PyNN back-end:  python {{this file}} nest [--duration MS] [--inputs SPIKES.npz] [--save OUT.npz]
                                                    [--timestep MS]

Every synapse is the compiled network's own (connection lists in {data_file}, beside this file). Units:
weights are signed voltage steps in mV = NeMo's weight × {weight:g} ms (a spike of weight w adds w to the target's
input current for one 1-ms step of dv/dt = 0.04v² + 5v + 140 − u + I, raising v by w mV: PyNN's Izhikevich
Dirac-delta synapse); i_offset [nA] = NeMo's bias × {bias:g} (NEST's izhikevich: I_e in pA enters the equation
as is); delays and the time step {step:g} ms (NEST's forward Euler; NeMo holds each spike's current for the step,
NEST's izhikevich steps v by it at once: where the inputs are large, as the climbing fibre's 500, the two part).
Negative weights go onto the inhibitory receptor with their sign (pyNN.nest's Izhikevich does not negate them).
The plastic projections (PLASTIC) run frozen at their
exported weights: the paper's reward-gated STDP (NeMo's applyStdp(reward), once per control iteration) has no
PyNN synapse type.
"""

import argparse
import importlib
import json
import sys
from pathlib import Path

import numpy as np

POPULATIONS = {populations!r}
PROJECTIONS = {projections!r}
PLASTIC = {plastic!r}
DATA = Path(__file__).with_name({data_file!r})


def build(sim, data, inputs):
    """The populations (a SpikeSourceArray for each one in ``inputs``) and projections; returns the populations."""
    pops = {{}}
    for name, size in POPULATIONS.items():
        if name in inputs:
            times, neurons = inputs[name]
            trains = [sim.Sequence(np.sort(times[neurons == i]).tolist()) for i in range(size)]
            pops[name] = sim.Population(size, sim.SpikeSourceArray(spike_times=trains), label=name)
            continue
        key = "population/" + name + "/"
        cell = sim.Izhikevich(a=data[key + "a"], b=data[key + "b"], c=data[key + "c"], d=data[key + "d"],
                              i_offset=data[key + "i_offset"])
        pops[name] = sim.Population(size, cell, initial_values={{"v": data[key + "v0"], "u": data[key + "u0"]}},
                                    label=name)
    for projection, (pre, post) in PROJECTIONS.items():
        for receptor in ("excitatory", "inhibitory"):
            key = "projection/" + projection + "/" + receptor + "/"
            if not len(data[key + "pre"]):
                continue
            connections = np.column_stack([data[key + "pre"], data[key + "post"], data[key + "weight"],
                                           data[key + "delay"]])
            sim.Projection(pops[pre], pops[post], sim.FromListConnector(connections, column_names=["weight", "delay"]),
                           sim.StaticSynapse(), receptor_type=receptor, label=projection + "/" + receptor)
    return pops


def refuse(message):
    """One line on stderr, exit 2: bad input, nothing run."""
    print(f"{{Path(__file__).name}}: error: {{message}}", file=sys.stderr)
    raise SystemExit(2)


def read_inputs(path):
    """The spike trains of ``path`` per population, refused in one line (:func:`refuse`) when a key names no
    population, a population's neurons are missing or out of its range, a time is negative, or the population
    receives projections (it would be replaced by its trains)."""
    given = np.load(path, allow_pickle=False)
    inputs = {{}}
    for key in given.files:
        name, _, field = key.rpartition("/")
        if name not in POPULATIONS or field not in ("times_ms", "neurons"):
            refuse(f"--inputs {{path}}: {{key!r}} is not <population>/times_ms or /neurons of "
                         f"{{sorted(POPULATIONS)}}")
        if field == "neurons":
            continue
        if name + "/neurons" not in given.files:
            refuse(f"--inputs {{path}}: {{name}}/times_ms has no {{name}}/neurons beside it")
        times, neurons = np.asarray(given[key], float), np.asarray(given[name + "/neurons"])
        inside = not len(neurons) or 0 <= neurons.min() <= neurons.max() < POPULATIONS[name]
        if times.shape != neurons.shape or not inside:
            refuse(f"--inputs {{path}}: {{name}}'s neurons must be one per spike time, in 0 … "
                         f"{{POPULATIONS[name] - 1}}")
        if len(times) and times.min() < 0:
            refuse(f"--inputs {{path}}: {{name}}'s spike times must be ≥ 0 ms")
        if any(post == name for _, post in PROJECTIONS.values()):
            refuse(f"--inputs {{path}}: {{name}} receives projections; only a population nothing projects "
                         "onto can be given as spike trains")
        inputs[name] = (times, neurons)
    return inputs


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("simulator", nargs="?", default="nest", help="the PyNN back-end (pyNN.<simulator>)")
    parser.add_argument("--duration", type=float, default=1000.0, help="ms of network time")
    parser.add_argument("--inputs", type=Path, default=None, help="spike trains: <population>/times_ms, /neurons")
    parser.add_argument("--save", type=Path, default=None, help="every spike: <population>/times_ms, /neurons")
    parser.add_argument("--timestep", type=float, default={step!r}, help="the integration step (ms)")
    parser.add_argument("--izhikevich-2003", action="store_true",
                        help="NEST: Izhikevich's published integration (consistent_integration false), not Euler")
    args = parser.parse_args()
    if args.izhikevich_2003 and args.simulator != "nest":
        refuse("--izhikevich-2003 sets NEST's izhikevich integration: it needs the nest back-end")
    inputs = {{}} if args.inputs is None else read_inputs(args.inputs)
    sim = importlib.import_module("pyNN." + args.simulator)
    sim.setup(timestep=args.timestep, min_delay={step!r})
    # A SpikeSourceArray's spike must come after min_delay (PyNN sends it through a parrot neuron that early):
    # with inputs the whole run starts LEAD ms later and the recorded times are moved back by it.
    lead = {step!r} if inputs else 0.0
    inputs = {{name: (times + lead, neurons) for name, (times, neurons) in inputs.items()}}
    pops = build(sim, np.load(DATA, allow_pickle=False), inputs)
    if args.izhikevich_2003:
        # Izhikevich's published numerics (v in two half steps, u from the new v): NEST's izhikevich with
        # consistent_integration off; its default is forward Euler of v and u
        for name, pop in pops.items():
            if name not in inputs:
                pop.node_collection.set(consistent_integration=False)
    for pop in pops.values():
        pop.record("spikes")
    sim.run(args.duration + lead)
    saved = {{}}
    for name, pop in pops.items():
        trains = pop.get_data("spikes").segments[0].spiketrains
        times = np.concatenate([np.asarray(t.magnitude, float) for t in trains]) if trains else np.zeros(0)
        neurons = np.concatenate([np.full(len(t), i, np.int64) for i, t in enumerate(trains)]) if trains else \\
            np.zeros(0, np.int64)
        keep = times >= lead  # the run's own window
        saved[name + "/times_ms"], saved[name + "/neurons"] = times[keep] - lead, neurons[keep]
        rate = int(keep.sum()) / (POPULATIONS[name] * args.duration / 1000.0)
        print(json.dumps({{"population": name, "neurons": POPULATIONS[name], "rate_hz": round(rate, 4),
                          "input": name in inputs}}))
    if args.save is not None:
        np.savez(args.save, **saved)
    sim.end()


if __name__ == "__main__":
    main()
'''
