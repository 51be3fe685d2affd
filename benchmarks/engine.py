"""Engine benchmark (not a test): prints one JSON line per figure.

Figures, all on ONE thread (``NUMBA_NUM_THREADS=1`` is set before numba is imported; no kernel uses
``parallel=True``), after a warm-up, as the median of >= 5 repeats:

* wall seconds per simulated second for each shared NeMo case (the full replay: stimuli and
  ``applyStdp`` schedule as in the case);
* wall seconds per 80-step control iteration (80 ms, STDP on, ``apply_stdp(reward)`` after each with
  the controller's per-neuron push-pull reward) of the paper's cerebellum, the real YAML network
  ``compile_network(load_network_spec("cerebellum"), 0)`` (1200 neurons, ~25,600 plastic synapses),
  MF driven by Gaussian currents (amplitude 40), IO forced at 50 Hz on half the assemblies; once
  with the table's MF→GC wiring and once with controller=dm_cb's override (RandPerAssembly, n 1);
* seconds per ``CerebellarForwardModel.predict`` / ``.teach`` call, the cerebellum as the dm_cb
  controller uses it (built like ``build_cerebellum``);
* first-call compile time of each kernel, and the number of compiled signatures of each kernel after
  everything ran (must be exactly 1).

Every timing also comes with a baseline measured in the same process: a straightforward per-step
pure-NumPy implementation of the same update and delivery rules (no STDP; exact, it checks itself
against the engine), where STDP is on the engine itself with ``learn=False``, and for the forward
model the bare engine iteration the call wraps.

Run from the repository root: ``python benchmarks/engine.py [--repeats 7] [--cases DIR]``.
"""

from __future__ import annotations

import os

os.environ["NUMBA_NUM_THREADS"] = "1"  # before numba is imported (through the engine)

import argparse  # noqa: E402
import sys  # noqa: E402
import time  # noqa: E402
from collections.abc import Callable  # noqa: E402
from pathlib import Path  # noqa: E402

import numpy as np  # noqa: E402
from common import emit, environment, median_time  # noqa: E402
from stimuli import IO_RATE_HZ, MF_AMPLITUDE, cerebellum_stimuli  # noqa: E402

from cerebellum_lab.network.arrays import NeuronArrays, StdpTable, SynapseArrays  # noqa: E402
from cerebellum_lab.network.compiler import CompiledNetwork, compile_network  # noqa: E402
from cerebellum_lab.network.csr import build_csr  # noqa: E402
from cerebellum_lab.network.engine import KERNELS, Simulation  # noqa: E402
from cerebellum_lab.network.loading import load_network_spec  # noqa: E402
from cerebellum_lab.network.nemo_replay import INPUT_KEYS, load_case  # noqa: E402

REPO = Path(__file__).resolve().parents[1]
CASE_DIR = REPO / "tests" / "data" / "nemo"  # NeMo's own cases, copied from shared/reference/nemo/
TARGETS = {"izh2003": 0.010, "dm_symmetric": 0.005, "cerebellum": 1.5e-3}
BASELINE_NUMPY = "numpy_per_step_reference (same delivery and neuron rules, no STDP, one process)"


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
# The paper's cerebellum: the YAML network (configs/network/cerebellum.yaml) through the compiler
# --------------------------------------------------------------------------------------------------

#: The composed controller's cerebellum is laid out for the paper's planar UR3 (network.dimensions)
UR3_JOINTS = {"joints": 2}
DM_CB_OVERRIDES = ("projections.MF_GC.connector.type=RandPerAssembly", "projections.MF_GC.connector.n=1")


def build_cerebellum_network(seed: int = 0, overrides: tuple[str, ...] = ()) -> CompiledNetwork:
    """The reference construction: ``compile_network(load_network_spec("cerebellum"), seed)``."""
    return compile_network(load_network_spec("cerebellum", list(overrides)), seed)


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


def cerebellum_figure(repeats: int, n_iterations: int = 25, overrides: tuple[str, ...] = ()) -> dict:
    """Engine seconds per 80-step iteration of the YAML cerebellum, STDP on, per-neuron reward after each."""
    net = build_cerebellum_network(0, overrides)
    stimuli = cerebellum_stimuli(net, n_iterations)

    def make(learn: bool) -> Callable[[], None]:
        sim = Simulation.from_network(net)
        initial = sim.get_state()

        def go() -> None:
            sim.set_state(initial)
            for istim, fstim, reward in stimuli:
                sim.run(80, istim, fstim, learn=learn)
                if learn:
                    sim.apply_stdp(reward)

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
    # activity and learning, to show the network is doing something
    probe = Simulation.from_network(net)
    counts = np.zeros(net.n_neurons, np.int64)
    for istim, fstim, reward in stimuli:
        counts += probe.run(80, istim, fstim).counts
        probe.apply_stdp(reward)
    pf = net.projections["GC_PC"].as_slice()
    dw = probe.weights[pf] - net.synapses.weight[pf]
    seconds = 0.08 * n_iterations
    rates = {name: round(float(counts[s.as_slice()].mean() / seconds), 1) for name, s in net.populations.items()}
    return {
        "figure": "cerebellum_wall_s_per_80_step_iteration",
        "value": round(engine, 6),
        "target": TARGETS["cerebellum"],
        "met": bool(engine <= TARGETS["cerebellum"]),
        "stdp": True,
        "apply_stdp_each_iteration": "per-neuron float32 reward (push-pull: +1 / -1 / 0)",
        "network": "compile_network(load_network_spec('cerebellum'" + (f", {list(overrides)}" if overrides else "")
        + "), 0)",
        "neurons": net.n_neurons,
        "synapses": net.n_synapses,
        "plastic_synapses": int(net.plastic_synapses.size),
        "populations": {name: s.size for name, s in net.populations.items()},
        "stimulus": f"MF Gaussian amplitude {MF_AMPLITUDE:g}, one value per assembly per iteration; "
        f"IO {IO_RATE_HZ:g} Hz on 2 of 4 assemblies",
        "iterations_per_repeat": n_iterations,
        "repeats": repeats,
        "threads": 1,
        "mean_rate_hz": rates,
        "pf_weight_change": {"mean": round(float(dw.mean()), 5), "min": round(float(dw.min()), 4),
                             "max": round(float(dw.max()), 4)},
        "learn_false_s_per_iteration": round(t_nolearn, 6),
        "ratio_vs_learn_false": round(engine / t_nolearn, 3),
        "baseline": BASELINE_NUMPY,
        "baseline_s_per_iteration": round(t_base, 6),
        "ratio_vs_baseline": round(engine / t_base, 4),
        "speedup_vs_baseline": round(t_base / engine, 1),
    }


def forward_model_figures(repeats: int, n_calls: int = 25) -> list[dict]:
    """Seconds per ``CerebellarForwardModel.predict`` and ``.teach`` call, built as ``build_cerebellum``
    (cerebellum_lab/control/cb_controller.py) builds it for ``controller=dm_cb``.

    Coding: ``cb_coding(cfg["coding"], lower, upper, 0.08)`` with controller.cb.coding of the composed
    ``controller=dm_cb`` config and the robot's joint limits; network: configs/network/cerebellum.yaml
    with dm_cb.yaml's MF_GC override applied through load_network_spec (checked equal to the network
    the composed config builds). Baseline, same process and network: the bare engine iteration the
    call wraps (``run(80, learn=False)`` for predict; ``run(80, learn=True)`` + ``apply_stdp(reward)``
    for teach) on the same stimuli.
    """
    from common import compose

    from cerebellum_lab.control.cb_controller import cb_coding
    from cerebellum_lab.control.cerebellum import CerebellarForwardModel
    from cerebellum_lab.network.spec import network_spec_from_config
    from cerebellum_lab.robot.models import build_robot

    cfg = compose(["controller=dm_cb"])
    robot = build_robot(cfg["robot"])
    dt = float(cfg["robot"]["control_period"])
    coding = cb_coding(cfg["controller"]["cb"]["coding"], robot.lower, robot.upper, dt)
    seed = int(cfg["seed"])
    net = build_cerebellum_network(seed, DM_CB_OVERRIDES)
    composed = compile_network(network_spec_from_config(cfg["controller"]["cb"]["network"], dimensions=UR3_JOINTS),
                               seed)
    same = net.summary() == composed.summary() and np.array_equal(net.synapses.source, composed.synapses.source)

    rng = np.random.default_rng(2)
    states = [
        (rng.uniform(robot.lower, robot.upper), rng.uniform(-1.0, 1.0, 2) * coding.theta_dot_max,
         (lambda a: np.array([np.cos(a), np.sin(a)]))(rng.uniform(0, 2 * np.pi)), rng.normal(0.0, 0.3, 2))
        for _ in range(n_calls)
    ]

    def make_model() -> CerebellarForwardModel:
        return CerebellarForwardModel(net, coding, seed)

    model = make_model()
    initial = model.simulation.get_state()

    def predict_all() -> None:
        model.simulation.set_state(initial)
        for theta, theta_dot, x_dot_ref, _ in states:
            model.predict(theta, theta_dot, x_dot_ref)

    def teach_all() -> None:
        model.simulation.set_state(initial)
        for theta, theta_dot, x_dot_ref, e_pred in states:
            model.teach(theta, theta_dot, x_dot_ref, e_pred)

    # the baseline: the same stimuli, captured from the model, on a bare engine
    capture = make_model()
    recorded_predict, recorded_teach = [], []
    for theta, theta_dot, x_dot_ref, e_pred in states:
        capture.predict(theta, theta_dot, x_dot_ref)
        recorded_predict.append(capture._istim.copy())
        capture.teach(theta, theta_dot, x_dot_ref, e_pred)
        recorded_teach.append((capture._istim.copy(), capture._fstim.copy(), capture._reward.copy()))
    settle = coding.settle_steps
    bare = Simulation.from_network(net)
    bare_initial = bare.get_state()

    def bare_predict() -> None:
        bare.set_state(bare_initial)
        for istim in recorded_predict:
            bare.run(settle, istim[:settle], None, learn=False)
            bare.run(80, istim[settle:], None, learn=False)

    def bare_teach() -> None:
        bare.set_state(bare_initial)
        for istim, fstim, reward in recorded_teach:
            bare.run(settle, istim[:settle], None, learn=False)
            bare.run(80, istim[settle:], fstim, learn=True, closed_window=coding.closed_window)
            bare.apply_stdp(reward)

    for fn in (predict_all, teach_all, bare_predict, bare_teach):
        fn()  # warm-up
    out = []
    common_fields = {
        "network": "load_network_spec('cerebellum', " + str(list(DM_CB_OVERRIDES)) + ")",
        "same_network_as_composed_dm_cb": bool(same),
        "neurons": net.n_neurons,
        "synapses": net.n_synapses,
        "plastic_synapses": int(net.plastic_synapses.size),
        "coding": "cb_coding(controller=dm_cb coding, robot limits, 0.08)",
        "calls_per_repeat": n_calls,
        "repeats": repeats,
        "threads": 1,
    }
    for name, fn, base, base_name in (
        ("predict", predict_all, bare_predict, "engine run(settle) + run(80, learn=False)"),
        ("teach", teach_all, bare_teach,
         "engine run(settle) + run(80, learn=True, closed window) + apply_stdp(reward array)"),
    ):
        t = median_time(fn, repeats) / n_calls
        t_base = median_time(base, repeats) / n_calls
        record = {
            "figure": f"cb_forward_model_{name}_s_per_call",
            "value": round(t, 6),
            **common_fields,
            "baseline": base_name + " on the same stimuli",
            "baseline_s_per_call": round(t_base, 6),
            "ratio_vs_baseline": round(t / t_base, 3),
        }
        if name == "teach":
            record["target"] = TARGETS["cerebellum"]
            record["met"] = bool(t <= TARGETS["cerebellum"])
        out.append(record)
    return out


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=7, help="timed repeats per figure (median; >= 5)")
    parser.add_argument("--cases", type=Path, default=CASE_DIR, help="folder of the NeMo reference cases")
    args = parser.parse_args(argv)
    repeats = max(5, args.repeats)
    emit(environment())
    for record in compile_times():
        emit(record)
    for name in ("izh2003", "dm_symmetric"):
        path = args.cases / f"{name}.npz"
        if path.is_file():
            emit(case_figure(path, repeats))
        else:
            emit({"figure": f"{name}_wall_s_per_sim_s", "skipped": f"{path} not found"})
    emit(cerebellum_figure(repeats))
    emit(cerebellum_figure(repeats, overrides=DM_CB_OVERRIDES))
    for record in forward_model_figures(repeats):
        emit(record)
    ok = True
    for name, kernel in KERNELS.items():
        count = len(kernel.signatures)
        # this benchmark runs on one thread: the threaded kernels are never called (benchmarks/scale.py runs them)
        good = count <= 1 if name.startswith("threaded_") else count == 1
        ok &= good
        emit({"figure": "compiled_signatures", "kernel": name, "value": count, "ok": good})
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
