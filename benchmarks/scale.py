"""How the engine's cost grows with the granular layer, on 1 and on N threads.

For the paper's cerebellum with dm_cb's wiring (``tests/control/cerebellum_factory.dm_cb_config``) and
GC ∈ {10³, 10⁴, 10⁵, 3·10⁵}, each size in a fresh process (so that its peak memory is its own):
build the network, drive it as ``benchmarks/engine.py`` does (MF Gaussian fields, IO forced at 50 Hz on
one assembly per DOF, push-pull reward after every 80-step iteration, STDP on), run one iteration to
compile, then time ``--iterations`` more on each thread count. It checks that every thread count gives
the same spikes and weights, bit for bit, and prints one JSON line per (size, threads):

* ``s_per_sim_s``: wall seconds per simulated second, after compilation (median of ``--repeats``);
* ``bytes_per_synapse``: the process's peak resident memory, less that of the same work on a network
  of one granule cell (imports, compiled kernels, the same number of threads), over the extra synapses;
  ``peak_rss_gb``: the whole process's peak;
* a last line ``fit``: least squares of cost against synapse count per thread count (s per simulated s
  = a + b · synapses), with R².

Do not time threads on a busy machine: the threads of one step wait for each other, and a thread that
shares its core with another process makes every step wait for the scheduler (measured on this 2-core
machine with one core busy: 30× slower on 2 threads than on 1).

With the paper's per-synapse GC → PC weight and learning (``--pf-scaling none``, the default) each PC's drive
grows with the number of GC: at 10⁵ GC the PC fire at ~575 Hz (43 Hz at 10³), and STDP, which evaluates
each PC spike against its ~80 000 parallel fibres, is most of the cost. ``--pf-scaling per_pc`` scales the
weight, the learning rates and the bounds by 1000/GC, so each PC's summed drive is that of the paper's
network (the PC fire at ~43 Hz at every size): the cost of a bigger granular layer at the same activity.

    python benchmarks/scale.py                       # ~4 min on 2 cores
    python benchmarks/scale.py --gc 1000 100000 --threads 1 2
    python benchmarks/scale.py --gc 100000 --threads 1 2 --pf-scaling per_pc
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np

REPO = Path(__file__).resolve().parents[1]

CHILD = r"""
import json, resource, sys, time
threads = [int(t) for t in sys.argv[3].split(",")]
import numpy as np
sys.path.insert(0, sys.argv[5])
from tests.control.cerebellum_factory import dm_cb_config
from cerebellum_lab.network.compiler import compile_network
from cerebellum_lab.network.engine import Simulation
from cerebellum_lab.network.spec import network_spec_from_config
sys.path.insert(0, sys.argv[5] + "/benchmarks")
from stimuli import cerebellum_stimuli
gc, iterations, repeats, pf_scaling = int(sys.argv[1]), int(sys.argv[2]), int(sys.argv[4]), sys.argv[6]
config = dm_cb_config()["cb"]["network"]
config["populations"]["GC"]["assembly_size"] = gc
if pf_scaling == "per_pc":  # each PC's summed parallel-fibre drive and learning as with the paper's 1000 GC
    k = 1000.0 / gc
    config["projections"]["GC_PC"]["weight"] *= k
    for key in ("S_a", "S_b", "w_min_exc", "w_max_exc"):
        config["plasticity"]["pf_stdp"][key] *= k
t0 = time.perf_counter()
network = compile_network(network_spec_from_config(config), 0)
build_s = time.perf_counter() - t0
stimuli = cerebellum_stimuli(network, iterations + 1)
rows, reference = [], None
for k in threads:
    sim = Simulation.from_network(network, threads=k)
    initial = sim.get_state()
    times = []
    for _ in range(repeats):
        sim.set_state(initial)
        spikes = []
        istim, fstim, reward = stimuli[0]
        sim.run(80, istim, fstim)           # the first call compiles
        sim.apply_stdp(reward)
        t0 = time.perf_counter()
        for istim, fstim, reward in stimuli[1:]:
            spikes.append(sim.run(80, istim, fstim).as_array())
            sim.apply_stdp(reward)
        times.append(time.perf_counter() - t0)
    result = (np.concatenate(spikes), sim.get_state()["weight_fixed"])
    if reference is None:
        reference = result
    same = bool(np.array_equal(result[0], reference[0]) and np.array_equal(result[1], reference[1]))
    rows.append({"threads": k, "s_per_sim_s": float(np.median(times)) / (0.08 * iterations),
                 "same_as_first": same, "spikes": int(result[0].shape[0])})
peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024
pc = network.populations["PC"]
pc_rate = float(np.sum((result[0][:, 1] >= pc.start) & (result[0][:, 1] < pc.stop))) / (pc.size * 0.08 * iterations)
parts = {}
if sys.argv[7] == "1":  # where one thread's time goes: the same work less STDP, and less every synapse too
    bare = dict(config, projections={}, plasticity={})
    for part, net, learn in (("no_stdp", network, False), ("no_synapses", compile_network(
            network_spec_from_config(bare), 0), False)):
        sim = Simulation.from_network(net, threads=1)
        sim.run(80, stimuli[0][0], stimuli[0][1], learn=learn)
        t0 = time.perf_counter()
        for istim, fstim, _ in stimuli[1:]:
            sim.run(80, istim, fstim, learn=learn)
        parts[part] = (time.perf_counter() - t0) / (0.08 * iterations)
print(json.dumps({"gc": gc, "pc_rate_hz": pc_rate, "parts": parts, "neurons": network.n_neurons,
                  "synapses": network.synapses.n,
                  "plastic_synapses": int(network.synapses.plastic.sum()), "build_s": build_s,
                  "peak_bytes": peak, "rows": rows}))
"""


#: How the parallel fibres (GC → PC) are set as the granular layer grows (``--pf-scaling``).
PF_SCALINGS = ("none", "per_pc")


def measure(gc: int, iterations: int, threads: list[int], repeats: int, pf_scaling: str, parts: bool = False) -> dict:
    env = {**os.environ, "NUMBA_NUM_THREADS": str(max(threads))}
    done = subprocess.run([sys.executable, "-c", CHILD, str(gc), str(iterations), ",".join(map(str, threads)),
                           str(repeats), str(REPO), pf_scaling, "1" if parts else "0"], capture_output=True, text=True,
                          env=env, cwd=REPO)
    if done.returncode:
        raise SystemExit(f"GC {gc}: the child failed:\n{done.stderr[-2000:]}")
    return json.loads(done.stdout.strip().splitlines()[-1])


def fit(points: list[tuple[int, float]]) -> dict:
    """Least squares s_per_sim_s = a + b · synapses, and R²."""
    x = np.array([p[0] for p in points], float)
    y = np.array([p[1] for p in points], float)
    b, a = np.polyfit(x, y, 1)
    residual = y - (a + b * x)
    total = np.sum((y - y.mean()) ** 2)
    return {"intercept_s": float(a), "s_per_sim_s_per_million_synapses": float(b * 1e6),
            "r2": float(1 - np.sum(residual**2) / total) if total > 0 else 1.0}


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--gc", type=int, nargs="+", default=[1000, 10_000, 100_000, 300_000])
    parser.add_argument("--threads", type=int, nargs="+", default=[1, os.cpu_count() or 1])
    parser.add_argument("--iterations", type=int, default=10, help="timed 80-step iterations per repeat")
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--pf-scaling", choices=PF_SCALINGS, default="none",
                        help="none: the paper's per-synapse GC → PC weight and learning at every size (the PC fire "
                             "faster as GC grows: 43 Hz at 10^3, 575 Hz at 10^5); per_pc: both × 1000/GC, so each "
                             "PC's summed drive and learning are those of the paper's 1000 GC (43 Hz at every size)")
    parser.add_argument("--parts", action="store_true",
                        help="also time one thread without STDP (learn=False) and without any synapse (the "
                             "neurons' update alone): a 'parts' line per size says where the time goes")
    args = parser.parse_args(argv)
    threads = sorted(set(args.threads))
    by_threads: dict[int, list[tuple[int, float]]] = {k: [] for k in threads}
    ok = True
    empty = measure(1, 1, threads, 1, "none")
    for gc in args.gc:
        row = measure(gc, args.iterations, threads, args.repeats, args.pf_scaling, args.parts)
        used = max(row["peak_bytes"] - empty["peak_bytes"], 1) / max(row["synapses"] - empty["synapses"], 1)
        for r in row["rows"]:
            by_threads[r["threads"]].append((row["synapses"], r["s_per_sim_s"]))
            ok &= r["same_as_first"]
            print(json.dumps({"figure": "cerebellum_scale", "gc": gc, "pf_scaling": args.pf_scaling,
                              "pc_rate_hz": round(row["pc_rate_hz"], 1), "neurons": row["neurons"],
                              "synapses": row["synapses"], "plastic_synapses": row["plastic_synapses"],
                              "threads": r["threads"], "s_per_sim_s": round(r["s_per_sim_s"], 4),
                              "ratio_vs_1_thread": round(r["s_per_sim_s"] / row["rows"][0]["s_per_sim_s"], 3),
                              "same_spikes_and_weights_as_1_thread": r["same_as_first"], "spikes": r["spikes"],
                              "bytes_per_synapse": round(used, 1),
                              "peak_rss_gb": round(row["peak_bytes"] / 2**30, 3), "build_s": round(row["build_s"], 2)}),
                  flush=True)
        if row["parts"]:
            whole = row["rows"][0]["s_per_sim_s"] if row["rows"][0]["threads"] == 1 else float("nan")
            neurons, no_stdp = row["parts"]["no_synapses"], row["parts"]["no_stdp"]
            print(json.dumps({"figure": "parts", "gc": gc, "pf_scaling": args.pf_scaling, "threads": 1,
                              "s_per_sim_s": round(whole, 4), "neuron_update": round(neurons, 4),
                              "delivery": round(no_stdp - neurons, 4), "stdp": round(whole - no_stdp, 4)}),
                  flush=True)
    if len(args.gc) >= 2:
        for k, points in by_threads.items():
            print(json.dumps({"figure": "fit", "threads": k, **{key: round(v, 6) for key, v in fit(points).items()}}))
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
