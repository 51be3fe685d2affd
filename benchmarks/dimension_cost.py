"""What the third task dimension costs the DM (not a test): one JSON line per arm, ratios against the planar one.

For the paper's map on the planar UR3 (``robot=ur3 controller=dm_paper``: 2 ẋ + 2 θ input assemblies, 2 θ̇
output assemblies) and on the spatial one (``robot=ur3_spatial controller=dm_paper3d``: 3 + 3 inputs, 3 outputs),
each composed as the app composes it and laid out for its robot's joints: neurons, synapses (all plastic: the
map is all to all), and wall seconds per control period of inference (``DifferentialMap.infer``: 80 network
steps, median of ``--repeats`` after a warm-up, one thread), all in this process, so the ratio is measured
against the planar map on the same machine at the same time.

Run from the repository root: ``python benchmarks/dimension_cost.py [--repeats 200]``.
"""

from __future__ import annotations

import argparse

import numpy as np
from common import compose, emit, environment, median_time

from cerebellum_lab.control.differential_map import DifferentialMap
from cerebellum_lab.control.dm_controller import dm_coding
from cerebellum_lab.network.compiler import compile_network
from cerebellum_lab.network.spec import network_spec_from_config
from cerebellum_lab.robot.models import build_robot

ARMS = (("planar", ["robot=ur3", "controller=dm_paper"]), ("spatial", ["robot=ur3_spatial", "controller=dm_paper3d"]))


def measure(overrides: list[str], repeats: int) -> dict:
    plain = compose(overrides)
    robot = build_robot(plain["robot"])
    c = plain["controller"]
    spec = network_spec_from_config(c["network"], key="controller.network", dimensions={"joints": robot.n_joints})
    network = compile_network(spec, 0)
    dm = DifferentialMap(network, dm_coding(c, robot.lower, robot.upper, float(plain["robot"]["control_period"])), 0)
    rng = np.random.default_rng(0)
    x_dot = 0.05 * rng.normal(size=robot.task_dim)
    theta = 0.5 * (robot.lower + robot.upper)
    dm.infer(x_dot, theta)  # compiles the kernels
    return {"task_dim": robot.task_dim, "joints": robot.n_joints, "neurons": int(network.n_neurons),
            "synapses": int(network.n_synapses),
            "input_assemblies": len(network.assemblies["input"]),
            "output_assemblies": len(network.assemblies["output"]),
            "s_per_period": median_time(lambda: dm.infer(x_dot, theta), repeats)}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=200)
    args = parser.parse_args()
    emit({"figure": "environment", **environment()})
    planar = None
    for name, overrides in ARMS:
        record = measure(overrides, args.repeats)
        planar = planar or record
        emit({"figure": "dm_dimension_cost", "arm": name, "overrides": overrides, **record,
              "s_per_period": round(record["s_per_period"], 6),
              "ratio_vs_planar": {k: round(record[k] / planar[k], 3) for k in ("neurons", "synapses", "s_per_period")},
              "threads": 1, "repeats": args.repeats})


if __name__ == "__main__":
    main()
