"""Is ``cerebellum_lab.network.footprint`` an upper bound of what a network really takes?

For the paper's cerebellum with GC ∈ {10³, 10⁴, 10⁵, 3·10⁵} this builds the network and runs 10
iterations of 80 ms with STDP in a fresh process, and prints the peak resident memory it took (less
the same process without the network) beside the estimate the resource check uses.

    python benchmarks/footprint.py            # about a minute
    python benchmarks/footprint.py --gc 1000 100000
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys

CHILD = r"""
import json, resource, sys
import numpy as np
from tests.control.cerebellum_factory import dm_cb_config
from cerebellum_lab.network.compiler import compile_network
from cerebellum_lab.network.engine import Simulation
from cerebellum_lab.network.footprint import footprint
from cerebellum_lab.network.spec import network_spec_from_config
gc = int(sys.argv[1])
config = dm_cb_config()["cb"]["network"]
base = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024
estimate = None
if gc:
    config["populations"]["GC"]["assembly_size"] = gc
    spec = network_spec_from_config(config)
    estimate = footprint(spec)
    network = compile_network(spec, 0)
    sim = Simulation.from_network(network)
    istim = np.full((80, network.n_neurons), np.nan, np.float32)
    for _ in range(10):
        sim.run(80, istim, learn=True)
        sim.apply_stdp(1.0)
peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024
print(json.dumps({"peak": peak, "base": base, "estimate": estimate.peak_bytes if estimate else None,
                  "synapses": estimate.synapses if estimate else 0}))
"""


def measure(gc: int) -> dict:
    done = subprocess.run([sys.executable, "-c", CHILD, str(gc)], capture_output=True, text=True, check=True)
    return json.loads(done.stdout.strip().splitlines()[-1])


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--gc", type=int, nargs="+", default=[1000, 10_000, 100_000, 300_000])
    args = parser.parse_args()
    empty = measure(0)["peak"]
    print(f"{'GC':>8}{'synapses':>12}{'measured MB':>14}{'estimate MB':>14}{'estimate/measured':>20}")
    for gc in args.gc:
        row = measure(gc)
        used = max(row["peak"] - empty, 1)
        print(f"{gc:>8}{row['synapses']:>12}{used / 1e6:>14.0f}{row['estimate'] / 1e6:>14.0f}"
              f"{row['estimate'] / used:>20.2f}")


if __name__ == "__main__":
    main()
