"""What the third task dimension costs the DM and the cerebellum (not a test): one JSON line per network and arm,
ratios against the planar one.

For the paper's map on the planar UR3 (``robot=ur3 controller=dm_paper``: 2 ẋ + 2 θ input assemblies, 2 θ̇
output assemblies) and on the spatial one (``robot=ur3_spatial controller=dm_paper3d``: 3 + 3 inputs, 3 outputs),
the better (conjunctive) map in the plane (``controller=dm``: 7 × 6 joint cells × 20 directions on a ring) and in
3-D (``controller=dm3d``: 5 × 6 × 5 cells × 32 directions on a sphere), and the cerebellum (``controller=dm_cb``:
MF 2n + 2 assemblies, PC/IO/DCN 4; ``controller=dm_cb3d``: 2n + 3, 6), each composed as the app composes it and
laid out for its robot's joints: neurons, synapses, and wall seconds per call (``DifferentialMap.infer``: one
control period of inference; the cerebellum's ``predict`` and ``teach``, one window each: a learning period runs
two predictions and one teaching), median of ``--repeats`` after a warm-up, one thread, all in this process, so
the ratio is measured against the planar network on the same machine at the same time.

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
BETTER_MAPS = (("planar", ["robot=ur3", "controller=dm"]), ("spatial", ["robot=ur3_spatial", "controller=dm3d"]))
CEREBELLA = (("planar", ["robot=ur3", "controller=dm_cb"]), ("spatial", ["robot=ur3_spatial", "controller=dm_cb3d"]))


def measure(overrides: list[str], repeats: int) -> dict:
    plain = compose(overrides)
    robot = build_robot(plain["robot"])
    c = plain["controller"]
    spec = network_spec_from_config(c["network"], key="controller.network", dimensions={"joints": robot.n_joints})
    network = compile_network(spec, 0)
    dm = DifferentialMap(network, dm_coding(c, robot.lower, robot.upper, float(plain["robot"]["control_period"]),
                                                 task_dim=robot.task_dim), 0)
    rng = np.random.default_rng(0)
    x_dot = 0.05 * rng.normal(size=robot.task_dim)
    theta = 0.5 * (robot.lower + robot.upper)
    dm.infer(x_dot, theta)  # compiles the kernels
    return {"task_dim": robot.task_dim, "joints": robot.n_joints, "neurons": int(network.n_neurons),
            "synapses": int(network.n_synapses),
            "input_assemblies": len(network.assemblies["input"]),
            "output_assemblies": len(network.assemblies["output"]),
            "s_per_period": median_time(lambda: dm.infer(x_dot, theta), repeats)}


def measure_cerebellum(overrides: list[str], repeats: int) -> dict:
    from cerebellum_lab.control.cb_controller import cb_coding
    from cerebellum_lab.control.cerebellum import CerebellarForwardModel

    plain = compose(overrides)
    robot = build_robot(plain["robot"])
    cb = plain["controller"]["cb"]
    spec = network_spec_from_config(cb["network"], key="controller.cb.network", dimensions={"joints": robot.n_joints})
    network = compile_network(spec, 0)
    model = CerebellarForwardModel(network, cb_coding(cb["coding"], robot.lower, robot.upper,
                                                      float(plain["robot"]["control_period"])), 0)
    rng = np.random.default_rng(0)
    theta, theta_dot = 0.5 * (robot.lower + robot.upper), rng.normal(size=robot.n_joints)
    x_dot_ref = rng.normal(size=robot.task_dim)
    error = 0.2 * rng.normal(size=robot.task_dim)
    model.predict(theta, theta_dot, x_dot_ref)  # compiles the kernels
    model.teach(theta, theta_dot, x_dot_ref, error)
    return {"task_dim": robot.task_dim, "joints": robot.n_joints, "neurons": int(network.n_neurons),
            "synapses": int(network.n_synapses), "mf_assemblies": len(network.assemblies["MF"]),
            "dcn_assemblies": len(network.assemblies["DCN"]),
            "s_per_predict": median_time(lambda: model.predict(theta, theta_dot, x_dot_ref), repeats),
            "s_per_teach": median_time(lambda: model.teach(theta, theta_dot, x_dot_ref, error), repeats)}


def _emit_pair(figure: str, pairs: tuple, measure_one, repeats: int, timed: tuple[str, ...]) -> None:
    planar = None
    for name, overrides in pairs:
        record = measure_one(overrides, repeats)
        planar = planar or record
        emit({"figure": figure, "arm": name, "overrides": overrides, **record,
              **{k: round(record[k], 6) for k in timed},
              "ratio_vs_planar": {k: round(record[k] / planar[k], 3) for k in ("neurons", "synapses", *timed)},
              "threads": 1, "repeats": repeats})


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=200)
    args = parser.parse_args()
    emit({"figure": "environment", **environment()})
    _emit_pair("dm_dimension_cost", ARMS, measure, args.repeats, ("s_per_period",))
    _emit_pair("better_dm_dimension_cost", BETTER_MAPS, measure, args.repeats, ("s_per_period",))
    _emit_pair("cerebellum_dimension_cost", CEREBELLA, measure_cerebellum, max(10, args.repeats // 4),
               ("s_per_predict", "s_per_teach"))


if __name__ == "__main__":
    main()
