"""Run by ``test_threads.py`` in a process of its own, with ``NUMBA_NUM_THREADS`` set before Numba starts.

For each thread count given on the command line it runs the same cases and prints one JSON object:
per case and count, a digest of everything the engine produced (spikes of every call, final v, u,
weights and STDP accumulators), and for the NeMo cases whether they equal NeMo's own output.
"""

from __future__ import annotations

import hashlib
import json
import sys
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parents[1]))  # the repository root: tests.control.cerebellum_factory

from cerebellum_lab.control.cb_controller import cb_coding  # noqa: E402
from cerebellum_lab.control.cerebellum import CerebellarForwardModel  # noqa: E402
from cerebellum_lab.network.arrays import NeuronArrays, StdpTable, SynapseArrays  # noqa: E402
from cerebellum_lab.network.compiler import compile_network  # noqa: E402
from cerebellum_lab.network.engine import NonFiniteStateError, Simulation  # noqa: E402
from cerebellum_lab.network.nemo_replay import EXPECTED_KEYS, INPUT_KEYS, replay_case  # noqa: E402
from cerebellum_lab.network.spec import network_spec_from_config  # noqa: E402
from tests.control.cerebellum_factory import LOWER, UPPER, dm_cb_config  # noqa: E402


class Digest:
    """SHA-256 over arrays, in the order they are added (dtype and shape included)."""

    def __init__(self) -> None:
        self._hash = hashlib.sha256()

    def add(self, *arrays: np.ndarray) -> None:
        for array in arrays:
            array = np.ascontiguousarray(array)
            self._hash.update(f"{array.dtype}{array.shape}".encode())
            self._hash.update(array.tobytes())

    def hex(self) -> str:
        return self._hash.hexdigest()


def state_digest(digest: Digest, sim: Simulation) -> None:
    state = sim.get_state()
    digest.add(*(state[key] for key in sorted(state)))


def nemo_case(name: str, threads: int) -> dict:
    with np.load(HERE.parent / "data" / "nemo" / f"{name}.npz", allow_pickle=False) as npz:
        inputs = {key: npz[key] for key in INPUT_KEYS if key in npz}
        expected = {key: npz[key] for key in EXPECTED_KEYS}
    result = replay_case(inputs, threads=threads)
    digest = Digest()
    digest.add(*(result[key] for key in sorted(result)))
    same = all(np.array_equal(result[key], expected[key]) for key in EXPECTED_KEYS)
    return {"digest": digest.hex(), "equals_nemo": bool(same), "spikes": int(len(result["spikes"]))}


def cerebellum(threads: int) -> dict:
    """The controller's cerebellum (dm_cb's YAML): teach with closed windows and push-pull rewards, then
    predict; every call's spikes and the final state."""
    cb = dm_cb_config()["cb"]
    network = compile_network(network_spec_from_config(cb["network"], key="controller.cb.network"), 3)
    model = CerebellarForwardModel(network, cb_coding(cb["coding"], LOWER, UPPER, 0.08), 3, threads=threads)
    rng = np.random.default_rng(11)
    digest = Digest()
    spikes = 0
    for _ in range(12):
        theta = rng.uniform(LOWER, UPPER)
        theta_dot, x_dot_ref, e_pred = rng.normal(0, 2, 2), rng.normal(0, 0.6, 2), rng.normal(0, 0.5, 2)
        model.teach(theta, theta_dot, x_dot_ref, e_pred)
        x_dot, rates = model.predict(theta, theta_dot, x_dot_ref)
        digest.add(x_dot, rates, *model.last_dcn_spikes)
        spikes += int(model.last_dcn_spikes[0].size)
    state_digest(digest, model.simulation)
    return {"digest": digest.hex(), "dcn_spikes": spikes, "threads_used": model.simulation.threads}


def mixed_network(threads: int) -> dict:
    """Every delay 1 … 64, inhibitory and zero weights, two STDP rules, forced firing, per-neuron and
    global rewards, open and closed windows, single steps and long calls."""
    rng = np.random.default_rng(5)
    n, s = 90, 2400
    neurons = NeuronArrays.create(rng.uniform(0.02, 0.1, n), rng.uniform(0.2, 0.25, n), rng.uniform(-65, -50, n),
                                  rng.uniform(2, 8, n), np.full(n, -65.0), np.full(n, -13.0))
    source, target = rng.integers(0, n, s), rng.integers(0, n, s)
    delay = rng.integers(1, 65, s)
    weight = rng.uniform(0.5, 6.0, s) * np.where(rng.random(s) < 0.25, -1.0, 1.0)
    weight[:7] = 0.0
    plastic = rng.random(s) < 0.7
    rule = np.where(rng.random(s) < 0.5, 0, 1)
    synapses = SynapseArrays.create(source, target, delay, weight, plastic, rule=rule)
    tables = [StdpTable.create([0.3, -0.1, 0.0, 0.25, 0.125], [-0.2, 0.05, 0.0], [0.0, 8.0, 0.0, -8.0]),
              StdpTable.create([0.1] * 12, [-0.15] * 20, [0.01, 6.0, -0.01, -6.0])]
    sim = Simulation(neurons, synapses, tables, threads=threads)
    digest = Digest()
    for k in range(8):
        steps = 1 if k % 3 == 2 else 70
        istim = rng.normal(6.0, 5.0, (steps, n)).astype(np.float32)
        istim[:, ::7] = np.nan  # the bias applies
        fstim = rng.random((steps, n)) < 0.02
        train = sim.run(steps, istim, fstim, learn=True, closed_window=k % 2 == 1)
        digest.add(train.as_array())
        sim.apply_stdp(rng.normal(0.0, 1.0, n).astype(np.float32) if k % 2 else 1.5)
    state_digest(digest, sim)
    return {"digest": digest.hex()}


def hub_and_tiny(threads: int) -> dict:
    """A target with 6000 plastic synapses of each rule (more than one STDP work item of 4096), and
    networks of 1 and 3 neurons (fewer than the blocks), with forced firing and STDP."""
    rng = np.random.default_rng(9)
    digest = Digest()
    for n, s in ((60, 20_000), (3, 6), (1, 2)):
        neurons = NeuronArrays.create(np.full(n, 0.02), np.full(n, 0.2), np.full(n, -65.0), np.full(n, 8.0),
                                      np.full(n, -65.0), np.full(n, -13.0))
        source = rng.integers(0, n, s)
        target = np.where(rng.random(s) < 0.6, 0, rng.integers(0, n, s))
        synapses = SynapseArrays.create(source, target, rng.integers(1, 21, s), rng.uniform(0.1, 2.0, s),
                                        np.ones(s, bool), rule=np.where(rng.random(s) < 0.5, 0, 1))
        tables = [StdpTable.create([0.2, 0.1, 0.05], [-0.1, -0.05, -0.02], [0.0, 4.0, 0.0, -4.0]),
                  StdpTable.create([0.1] * 20, [-0.12] * 20, [0.01, 4.0, -0.01, -4.0])]
        sim = Simulation(neurons, synapses, tables, threads=threads)
        for k in range(6):
            istim = rng.normal(8.0, 4.0, (50, n)).astype(np.float32)
            train = sim.run(50, istim, rng.random((50, n)) < 0.05, learn=True, closed_window=k % 2 == 1)
            digest.add(train.as_array())
            sim.apply_stdp(rng.normal(0.0, 1.0, n).astype(np.float32) if k % 2 else 1.0)
        state_digest(digest, sim)
        if n == 60:
            hub = int(np.sum(np.asarray(synapses.target) == 0))
    return {"digest": digest.hex(), "hub_synapses": hub}


#: Izhikevich and LIF populations in turn (four ranges of dynamics, so 2 and 3 threads cut them into blocks
#: of other sizes), projections every way between them, one of them plastic. Used by test_neuron_models.py too.
MIXED_MODELS = {
    "name": "mixed_models",
    "populations": {
        "A": {"neuron": {"a": 0.02, "b": 0.2, "c": -65.0, "d": 8.0}, "assembly_size": 37, "v0": -65.0, "bias": 0.0},
        "L": {"neuron": {"model": "lif", "tau_m": 10.0, "v_rest": -65.0, "v_reset": -70.0, "v_threshold": -50.0,
                         "R": 2.0, "t_ref": 2.0}, "assembly_size": 25, "assemblies": ["l1", "l2"], "v0": -60.0,
              "bias": 0.0},
        "B": {"neuron": {"model": "izhikevich", "a": 0.1, "b": 0.2, "c": -65.0, "d": 2.0}, "assembly_size": 31,
              "v0": -65.0, "bias": 3.0},
        "M": {"neuron": {"model": "lif", "tau_m": 4.0, "v_rest": -70.0, "v_reset": -70.0, "v_threshold": -55.0,
                         "R": 1.5, "t_ref": 0.0}, "assembly_size": 23, "v0": -70.0, "bias": 6.0},
    },
    "projections": {
        "A_L": {"pre": "A", "post": "L", "connector": {"type": "Prob", "p": 0.3}, "weight": 4.0,
                "weight_profile": "constant", "delay": 2, "plasticity": "stdp"},
        "L_B": {"pre": "L", "post": "B", "connector": {"type": "Prob", "p": 0.2}, "weight": 3.0,
                "weight_profile": "constant", "delay": 1},
        "B_M": {"pre": "B", "post": "M", "connector": {"type": "Prob", "p": 0.25}, "weight": -2.5,
                "weight_profile": "constant", "delay": 3},
        "M_A": {"pre": "M", "post": "A", "connector": {"type": "Prob", "p": 0.3}, "weight": 2.0,
                "weight_profile": "constant", "delay": 5},
        "L_L": {"pre": "L", "post": "L", "connector": {"type": "Prob", "p": 0.1, "allow_self": False},
                "weight": 1.5, "weight_profile": "constant", "delay": 7},
    },
    "plasticity": {
        "stdp": {"rule": "antisymmetric", "S_a": 0.05, "S_b": 0.1, "tau_a": 10.0, "tau_b": 10.0, "pre_window": 10,
                 "post_window": 10, "w_min_exc": 0.0, "w_max_exc": 8.0, "w_min_inh": 0.0, "w_max_inh": -8.0},
    },
}


def mixed_models(threads: int) -> dict:
    """Izhikevich and LIF populations driven by noisy currents (NaN: the bias), with forced firing and
    STDP: every call's spikes and the final state."""
    network = compile_network(network_spec_from_config(MIXED_MODELS), 2)
    sim = Simulation.from_network(network, threads=threads)
    n = network.n_neurons
    rng = np.random.default_rng(13)
    digest = Digest()
    counts = np.zeros(n, np.int64)
    for k in range(6):
        steps = 1 if k == 3 else 60
        istim = rng.normal(9.0, 6.0, (steps, n)).astype(np.float32)
        istim[:, ::5] = np.nan
        train = sim.run(steps, istim, rng.random((steps, n)) < 0.01, learn=True, closed_window=k % 2 == 1)
        digest.add(train.as_array())
        counts += train.counts
        sim.apply_stdp(1.0)
    state_digest(digest, sim)
    fired = {name: int(counts[s.as_slice()].sum()) for name, s in network.populations.items()}
    return {"digest": digest.hex(), "spikes_per_population": fired, "blocks": int(sim._blocks.size - 1)}


def non_finite(threads: int) -> dict:
    """A current that overflows v: the same neuron and step in the error, on every count."""
    neurons = NeuronArrays.create([0.02] * 40, [0.2] * 40, [-65.0] * 40, [8.0] * 40, [-65.0] * 40, [-13.0] * 40)
    synapses = SynapseArrays.create([0], [1], [1], [1.0], [False])
    sim = Simulation(neurons, synapses, threads=threads)
    istim = np.full((20, 40), 5.0, np.float32)
    istim[9, 23] = np.float32(1e38)
    try:
        sim.run(20, istim)
    except NonFiniteStateError as error:
        return {"message": str(error), "step": sim.step}
    return {"message": None, "step": sim.step}


def main() -> None:
    out = {}
    for threads in (int(t) for t in sys.argv[1:]):
        out[str(threads)] = {
            "izh2003": nemo_case("izh2003", threads),
            "dm_symmetric": nemo_case("dm_symmetric", threads),
            "cerebellum": cerebellum(threads),
            "mixed_network": mixed_network(threads),
            "hub_and_tiny": hub_and_tiny(threads),
            "mixed_models": mixed_models(threads),
            "non_finite": non_finite(threads),
        }
    from cerebellum_lab.network.engine import KERNELS

    out["signatures"] = {name: len(kernel.signatures) for name, kernel in KERNELS.items()}
    print(json.dumps(out))


if __name__ == "__main__":
    main()
