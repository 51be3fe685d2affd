"""Engine benchmark (not a test): prints one JSON line per figure.

Figures, all on ONE thread (``NUMBA_NUM_THREADS=1`` is set before numba is imported; no kernel uses
``parallel=True``), after a warm-up, as the median of >= 5 repeats:

* wall seconds per simulated second for each shared NeMo case (the full replay: stimuli and
  ``applyStdp`` schedule as in the case);
* wall seconds per 80-step control iteration (80 ms, STDP on, ``apply_stdp(1.0)`` after each) of a
  ~1100-neuron network built from the paper's cerebellum table (``build_cerebellum_network``: swap
  that one function for the compiler's YAML network when it is ready);
* first-call compile time of each kernel, and the number of compiled signatures of each kernel after
  everything ran (must be exactly 1).

Every timing also comes with a baseline measured in the same process: a straightforward per-step
pure-NumPy implementation of the same update and delivery rules (no STDP; exact, it checks itself
against the engine), and, where STDP is on, the engine itself with ``learn=False``.

Run: ``python benchmarks/engine.py [--repeats 7] [--cases DIR]``.
"""

from __future__ import annotations

import os

os.environ["NUMBA_NUM_THREADS"] = "1"  # before numba is imported (through the engine)

import argparse  # noqa: E402
import json  # noqa: E402
import platform  # noqa: E402
import sys  # noqa: E402
import time  # noqa: E402
from collections.abc import Callable  # noqa: E402
from dataclasses import dataclass  # noqa: E402
from pathlib import Path  # noqa: E402

import numpy as np  # noqa: E402

from cerebellum_lab.network.arrays import NeuronArrays, StdpTable, SynapseArrays  # noqa: E402
from cerebellum_lab.network.csr import build_csr  # noqa: E402
from cerebellum_lab.network.engine import KERNELS, Simulation  # noqa: E402
from cerebellum_lab.network.nemo_replay import INPUT_KEYS, load_case  # noqa: E402

REPO = Path(__file__).resolve().parents[1]
CASE_DIR = REPO.parent / "shared" / "reference" / "nemo"
TARGETS = {"izh2003": 0.010, "dm_symmetric": 0.005, "cerebellum": 1.5e-3}
BASELINE_NUMPY = "numpy_per_step_reference (same delivery and neuron rules, no STDP, one process)"


def emit(record: dict) -> None:
    print(json.dumps(record), flush=True)


def median_time(fn: Callable[[], object], repeats: int) -> float:
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return float(np.median(times))


# --------------------------------------------------------------------------------------------------
# Baseline: a straightforward per-step NumPy implementation (exact for static weights)
# --------------------------------------------------------------------------------------------------


def numpy_reference(
    neurons: NeuronArrays, synapses: SynapseArrays, istim: np.ndarray | None, fstim: np.ndarray | None, n_steps: int
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """NeMo's step in plain vectorised NumPy, one Python iteration per step; returns (spikes, v, u).

    Spikes are accumulated into a 64-slot delay ring at send time (exact because weights are static
    here). Used as the benchmark's baseline, not by the engine.
    """
    n = neurons.n
    csr = build_csr(synapses, n)
    wfix = np.trunc(csr.weight * np.float32(2**20)).astype(np.int64)
    ring = np.zeros((64, 2 * n), np.int64)
    slot_of = csr.target.astype(np.int64) + n * (wfix < 0)
    a, b, c, d, bias = neurons.a, neurons.b, neurons.c, neurons.d, neurons.bias
    v, u = neurons.v0.copy(), neurons.u0.copy()
    inv = np.float32(2.0**-20)
    quarter = np.float32(0.25)
    lo, hi = -(2**31), 2**31 - 1
    spikes = []
    for t in range(n_steps):
        sums = np.clip(ring[t % 64], lo, hi)
        ring[t % 64] = 0
        ext = bias if istim is None else np.where(np.isnan(istim[t]), bias, istim[t])
        current = (sums[:n].astype(np.float32) * inv + sums[n:].astype(np.float32) * inv) + ext
        cd = current.astype(np.float64)
        fired = np.zeros(n, bool)
        for _ in range(4):
            vd = v.astype(np.float64)
            vn = (vd + 0.25 * ((0.04 * vd + 5.0) * vd + 140.0 - u.astype(np.float64) + cd)).astype(np.float32)
            un = u + quarter * (a * (b * vn - u))
            v = np.where(fired, v, vn)
            u = np.where(fired, u, un)
            fired |= vn >= np.float32(30.0)
        if fstim is not None:
            fired |= fstim[t]
        v = np.where(fired, c, v)
        u = np.where(fired, u + d, u)
        src = np.flatnonzero(fired)
        if src.size:
            spikes.append(np.stack([np.full(src.size, t), src], axis=1))
            starts, stops = csr.offsets[src], csr.offsets[src + 1]
            lengths = stops - starts
            k = np.repeat(starts - np.cumsum(lengths) + lengths, lengths) + np.arange(lengths.sum())
            flat = ((t + csr.delay[k]) % 64) * (2 * n) + slot_of[k]
            np.add.at(ring.reshape(-1), flat, wfix[k])
    out = np.concatenate(spikes).astype(np.int32) if spikes else np.zeros((0, 2), np.int32)
    return out, v, u


# --------------------------------------------------------------------------------------------------
# The cerebellum-like network (synthetic for now; swap this one function for the compiler's network)
# --------------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class Network:
    neurons: NeuronArrays
    synapses: SynapseArrays
    stdp: StdpTable
    populations: dict[str, slice]

    @property
    def labels(self) -> tuple[tuple[str, int, int], ...]:
        return tuple((name, s.start, s.stop) for name, s in self.populations.items())


def build_cerebellum_network(seed: int = 0) -> Network:
    """The paper's cerebellum table as flat arrays (MF 120, GC 1000, PC 8, IO 8, DCN 4; 1140 neurons).

    MF→GC 4 random MF per GC (1.6); MF→DCN all-to-all (1.0); GC→PC probability 0.8 (0.2, plastic);
    IO→PC one-to-one (500); IO→DCN and PC→DCN group-wise, 2 → 1 (1.7 and -5); all delays 1 ms.
    PC bias -70. STDP: the antisymmetric rule of configs/network/cerebellum.yaml (S = 0.05, τ = 20,
    windows of 20 steps each side, excitatory weights in [0, 8]).

    This is the one function to replace by ``compile_network(load_network_spec("cerebellum"), seed)``
    (cerebellum_lab.network.compiler) once that is the reference construction.
    """
    rng = np.random.default_rng(seed)
    sizes = {"MF": 120, "GC": 1000, "PC": 8, "IO": 8, "DCN": 4}
    params = {
        "MF": (0.1, 0.2, -65.0, 2.0),
        "GC": (0.02, 0.25, -65.0, 2.0),
        "PC": (1.0, 1.5, -60.0, 0.0),
        "IO": (0.1, 0.2, -65.0, 2.0),
        "DCN": (0.05, 0.1, -65.0, 2.0),
    }
    pops, start = {}, 0
    for name, size in sizes.items():
        pops[name] = slice(start, start + size)
        start += size
    n = start
    p = np.concatenate([np.tile(params[k], (sizes[k], 1)) for k in sizes]).astype(np.float32)
    v0 = np.full(n, -65.0, np.float32)
    bias = np.zeros(n, np.float32)
    bias[pops["PC"]] = -70.0
    neurons = NeuronArrays.create(p[:, 0], p[:, 1], p[:, 2], p[:, 3], v0, p[:, 1] * v0, bias)

    def idx(name: str) -> np.ndarray:
        return np.arange(pops[name].start, pops[name].stop)

    mf, gc, pc, io, dcn = (idx(k) for k in sizes)
    src, tgt, w, plastic = [], [], [], []

    def add(s: np.ndarray, t: np.ndarray, weight: float, is_plastic: bool = False) -> None:
        src.append(s)
        tgt.append(t)
        w.append(np.full(s.size, weight, np.float32))
        plastic.append(np.full(s.size, is_plastic))

    add(np.concatenate([rng.choice(mf, 4, replace=False) for _ in gc]), np.repeat(gc, 4), 1.6)
    add(np.repeat(mf, dcn.size), np.tile(dcn, mf.size), 1.0)
    mask = rng.random((gc.size, pc.size)) < 0.8
    gi, pi = np.nonzero(mask)
    add(gc[gi], pc[pi], 0.2, True)
    add(io, pc, 500.0)
    add(io, dcn[np.arange(io.size) // 2], 1.7)
    add(pc, dcn[np.arange(pc.size) // 2], -5.0)
    source = np.concatenate(src)
    synapses = SynapseArrays.create(
        source, np.concatenate(tgt), np.ones(source.size, np.int32), np.concatenate(w), np.concatenate(plastic)
    )
    k = np.arange(20, dtype=np.float64)
    prefire = np.where(k == 0, -0.05, 0.05 * np.exp(-k / 20.0))  # Δt = t_post - t_pre = k ≥ 0
    postfire = -0.05 * np.exp(-(k + 1) / 20.0)  # Δt = -(k + 1)
    stdp = StdpTable.create(prefire.astype(np.float32), postfire.astype(np.float32), [0.0, 8.0, 0.0, -8.0])
    return Network(neurons, synapses, stdp, pops)


def cerebellum_stimuli(net: Network, n_iterations: int, seed: int = 1) -> list[tuple[np.ndarray, np.ndarray]]:
    """Per 80-step iteration: MF Gaussian receptive-field currents (amplitude 20, 6 assemblies of 20,
    each coding a value drawn in [0, 1]); IO assemblies (2 neurons) forced at 10 Hz with p = 0.5."""
    rng = np.random.default_rng(seed)
    n = net.neurons.n
    mf, io = net.populations["MF"], net.populations["IO"]
    centres = np.linspace(0.0, 1.0, 20)
    out = []
    for it in range(n_iterations):
        istim = np.full((80, n), np.nan, np.float32)
        x = rng.random(6)
        mf_current = 20.0 * np.exp(-((x[:, None] - centres[None, :]) ** 2) / (2 * 0.25**2))
        istim[:, mf] = mf_current.reshape(-1).astype(np.float32)
        fstim = np.zeros((80, n), bool)
        active = np.repeat(rng.random(4) < 0.5, 2)
        steps = np.arange(80) + 80 * it
        fire_now = (steps % 100) == 0
        fstim[np.ix_(fire_now, np.arange(io.start, io.stop)[active])] = True
        out.append((istim, fstim))
    return out


# --------------------------------------------------------------------------------------------------
# Figures
# --------------------------------------------------------------------------------------------------


def compile_times() -> list[dict]:
    """First call (compile + a trivial run) of each kernel, on a 2-neuron plastic network."""
    neurons = NeuronArrays.create([0.02] * 2, [0.2] * 2, [-65.0] * 2, [8.0] * 2, [-70.0] * 2, [-14.0] * 2)
    synapses = SynapseArrays.create([0], [1], [1], [1.0], [True])
    sim = Simulation(neurons, synapses, StdpTable.create([0.1], [-0.1], [0.0, 2.0, 0.0, -2.0]))
    t0 = time.perf_counter()
    sim.run(2)
    t_run = time.perf_counter() - t0
    t0 = time.perf_counter()
    sim.apply_stdp(1.0)
    t_apply = time.perf_counter() - t0
    return [
        {"figure": "first_call_compile_s", "kernel": "run (includes stdp_group)", "value": round(t_run, 3)},
        {"figure": "first_call_compile_s", "kernel": "apply_stdp", "value": round(t_apply, 3)},
    ]


def replay_fn(sim: Simulation, istim, fstim, apply_step, apply_reward, learn: bool = True) -> Callable[[], None]:
    """A closure that resets ``sim`` to its initial state and replays the case's schedule."""
    initial = sim.get_state()
    order = np.argsort(apply_step, kind="stable")
    t_total = istim.shape[0]

    def go() -> None:
        sim.set_state(initial)
        done = 0
        for r in order:
            until = int(apply_step[r]) + 1
            if until > done:
                sim.run(until - done, istim[done:until], fstim[done:until], learn=learn)
                done = until
            if learn:
                sim.apply_stdp(float(apply_reward[r]))
        if done < t_total:
            sim.run(t_total - done, istim[done:], fstim[done:], learn=learn)

    return go


def case_figure(path: Path, repeats: int) -> dict:
    with np.load(path, allow_pickle=False) as npz:
        arrays = {key: npz[key] for key in INPUT_KEYS}
    neurons, synapses, stdp, istim, fstim, apply_step, apply_reward = load_case(arrays)
    sim = Simulation(neurons, synapses, stdp if stdp.enabled else None)
    t_total = istim.shape[0]
    sim_seconds = t_total / 1000.0
    go = replay_fn(sim, istim, fstim, apply_step, apply_reward)
    go()  # warm-up
    engine = median_time(go, repeats) / sim_seconds
    record = {
        "figure": f"{path.stem}_wall_s_per_sim_s",
        "value": round(engine, 5),
        "target": TARGETS.get(path.stem),
        "met": bool(engine <= TARGETS.get(path.stem, np.inf)),
        "steps": t_total,
        "neurons": neurons.n,
        "synapses": synapses.n,
        "repeats": repeats,
        "threads": 1,
    }
    if stdp.enabled:
        nolearn = replay_fn(Simulation(neurons, synapses, stdp), istim, fstim, apply_step, apply_reward, False)
        nolearn()
        t_nolearn = median_time(nolearn, repeats) / sim_seconds
        record["learn_false_s_per_sim_s"] = round(t_nolearn, 5)
        record["ratio_vs_learn_false"] = round(engine / t_nolearn, 3)
    base_repeats = max(3, min(repeats, 5))
    ref = {}

    def baseline() -> None:
        ref["out"] = numpy_reference(neurons, synapses, istim, fstim, t_total)

    t_base = median_time(baseline, base_repeats) / sim_seconds
    check = Simulation(neurons, synapses)
    spikes = check.run(t_total, istim, fstim).as_array()
    record.update(
        {
            "baseline": BASELINE_NUMPY,
            "baseline_s_per_sim_s": round(t_base, 5),
            "ratio_vs_baseline": round(engine / t_base, 4),
            "speedup_vs_baseline": round(t_base / engine, 1),
            "baseline_identical_to_engine_without_stdp": bool(
                np.array_equal(ref["out"][0], spikes)
                and np.array_equal(ref["out"][1], check.v)
                and np.array_equal(ref["out"][2], check.u)
            ),
        }
    )
    return record


def cerebellum_figure(repeats: int, n_iterations: int = 25) -> dict:
    net = build_cerebellum_network()
    stimuli = cerebellum_stimuli(net, n_iterations)

    def make(learn: bool) -> Callable[[], None]:
        sim = Simulation(net.neurons, net.synapses, net.stdp, labels=net.labels)
        initial = sim.get_state()

        def go() -> None:
            sim.set_state(initial)
            for istim, fstim in stimuli:
                sim.run(80, istim, fstim, learn=learn)
                if learn:
                    sim.apply_stdp(1.0)

        return go

    learn_run, nolearn_run = make(True), make(False)
    learn_run()
    nolearn_run()
    engine = median_time(learn_run, repeats) / n_iterations
    t_nolearn = median_time(nolearn_run, repeats) / n_iterations
    all_istim = np.concatenate([s[0] for s in stimuli])
    all_fstim = np.concatenate([s[1] for s in stimuli])
    t_base = median_time(
        lambda: numpy_reference(net.neurons, net.synapses, all_istim, all_fstim, 80 * n_iterations),
        max(3, min(repeats, 5)),
    ) / n_iterations
    # activity, to show the network is doing something
    probe = Simulation(net.neurons, net.synapses, net.stdp, labels=net.labels)
    counts = np.zeros(net.neurons.n, np.int64)
    for istim, fstim in stimuli:
        counts += probe.run(80, istim, fstim).counts
        probe.apply_stdp(1.0)
    seconds = 0.08 * n_iterations
    rates = {name: round(float(counts[s].mean() / seconds), 1) for name, s in net.populations.items()}
    return {
        "figure": "cerebellum_wall_s_per_80_step_iteration",
        "value": round(engine, 6),
        "target": TARGETS["cerebellum"],
        "met": bool(engine <= TARGETS["cerebellum"]),
        "stdp": True,
        "apply_stdp_each_iteration": True,
        "neurons": net.neurons.n,
        "synapses": net.synapses.n,
        "plastic_synapses": int(net.synapses.plastic.sum()),
        "iterations_per_repeat": n_iterations,
        "repeats": repeats,
        "threads": 1,
        "network": "synthetic, from the paper's table (build_cerebellum_network)",
        "mean_rate_hz": rates,
        "learn_false_s_per_iteration": round(t_nolearn, 6),
        "ratio_vs_learn_false": round(engine / t_nolearn, 3),
        "baseline": BASELINE_NUMPY,
        "baseline_s_per_iteration": round(t_base, 6),
        "ratio_vs_baseline": round(engine / t_base, 4),
        "speedup_vs_baseline": round(t_base / engine, 1),
    }


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=7, help="timed repeats per figure (median; >= 5)")
    parser.add_argument("--cases", type=Path, default=CASE_DIR, help="folder of the NeMo reference cases")
    args = parser.parse_args(argv)
    repeats = max(5, args.repeats)
    emit(
        {
            "figure": "environment",
            "python": platform.python_version(),
            "numpy": np.__version__,
            "numba": __import__("numba").__version__,
            "numba_num_threads": int(os.environ["NUMBA_NUM_THREADS"]),
            "cpu_count": os.cpu_count(),
            "machine": platform.processor() or platform.machine(),
        }
    )
    for record in compile_times():
        emit(record)
    for name in ("izh2003", "dm_symmetric"):
        path = args.cases / f"{name}.npz"
        if path.is_file():
            emit(case_figure(path, repeats))
        else:
            emit({"figure": f"{name}_wall_s_per_sim_s", "skipped": f"{path} not found"})
    emit(cerebellum_figure(repeats))
    ok = True
    for name, kernel in KERNELS.items():
        count = len(kernel.signatures)
        ok &= count == 1
        emit({"figure": "compiled_signatures", "kernel": name, "value": count, "ok": count == 1})
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
