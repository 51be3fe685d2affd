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

    python benchmarks/scale.py                       # ~4 min on 2 cores
    python benchmarks/scale.py --gc 1000 100000 --threads 1 2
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
gc, iterations, repeats = int(sys.argv[1]), int(sys.argv[2]), int(sys.argv[4])
config = dm_cb_config()["cb"]["network"]
config["populations"]["GC"]["assembly_size"] = gc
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
print(json.dumps({"gc": gc, "neurons": network.n_neurons, "synapses": network.synapses.n,
                  "plastic_synapses": int(network.synapses.plastic.sum()), "build_s": build_s,
                  "peak_bytes": peak, "rows": rows}))
"""


def measure(gc: int, iterations: int, threads: list[int], repeats: int) -> dict:
    env = {**os.environ, "NUMBA_NUM_THREADS": str(max(threads))}
    done = subprocess.run([sys.executable, "-c", CHILD, str(gc), str(iterations), ",".join(map(str, threads)),
                           str(repeats), str(REPO)], capture_output=True, text=True, env=env, cwd=REPO)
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
    args = parser.parse_args(argv)
    threads = sorted(set(args.threads))
    by_threads: dict[int, list[tuple[int, float]]] = {k: [] for k in threads}
    ok = True
    empty = measure(1, 1, threads, 1)
    for gc in args.gc:
        row = measure(gc, args.iterations, threads, args.repeats)
        used = max(row["peak_bytes"] - empty["peak_bytes"], 1) / max(row["synapses"] - empty["synapses"], 1)
        for r in row["rows"]:
            by_threads[r["threads"]].append((row["synapses"], r["s_per_sim_s"]))
            ok &= r["same_as_first"]
            print(json.dumps({"figure": "cerebellum_scale", "gc": gc, "neurons": row["neurons"],
                              "synapses": row["synapses"], "plastic_synapses": row["plastic_synapses"],
                              "threads": r["threads"], "s_per_sim_s": round(r["s_per_sim_s"], 4),
                              "ratio_vs_1_thread": round(r["s_per_sim_s"] / row["rows"][0]["s_per_sim_s"], 3),
                              "same_spikes_and_weights_as_1_thread": r["same_as_first"], "spikes": r["spikes"],
                              "bytes_per_synapse": round(used, 1),
                              "peak_rss_gb": round(row["peak_bytes"] / 2**30, 3), "build_s": round(row["build_s"], 2)}),
                  flush=True)
    if len(args.gc) >= 2:
        for k, points in by_threads.items():
            print(json.dumps({"figure": "fit", "threads": k, **{key: round(v, 6) for key, v in fit(points).items()}}))
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
