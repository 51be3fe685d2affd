"""The cerebellum's learning, offline: teach it the arm's forward model, then probe it on held-out states.

    python benchmarks/cerebellum_probe.py [--iterations 4000] [--stages] [--points 4] [overrides ...] > probe.jsonl
    python benchmarks/cerebellum_curve.py probe.jsonl [other.jsonl ...] --out curve.png   # the learning curves

Outside the closed loop, so that what the network *can* learn is measured apart from what a task's
schedule gives it: ``--iterations`` teaching iterations on states and perturbed DM commands drawn over
the radial task's disc (the probe's draw, another seed), each taught with e_pred = J(θ)·θ̇ − ẋ_cereb;
the forward-model probe (``jobs/forward_probe.py``, 800 held-out questions) before, during and
after. ``--stages`` also reports where information is lost on its way out: how well the granule
cells' spike counts could give ẋ by the best linear readout (ridge regression, an upper bound for any
PC layer), how well the PC assemblies' count difference follows the truth, and how well the DCN's
does (the decoded output). Overrides are Hydra overrides of ``controller=dm_cb`` (e.g.
``controller.cb.coding.opposite_reward=-1``). Prints JSON lines.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from typing import Any

import numpy as np

from cerebellum_lab.jobs.forward_probe import (
    ProbeSettings,
    draw_probe,
    fit,
    probe_cerebellum,
    probe_reference_only,
    probe_region,
)


def compose(overrides: list[str]) -> dict[str, Any]:
    from hydra import compose as hydra_compose
    from hydra import initialize_config_dir
    from omegaconf import OmegaConf

    from cerebellum_lab.config.schema import register_schemas
    from cerebellum_lab.control import load_plugins
    from cerebellum_lab.paths import CONFIG_DIR

    register_schemas()
    load_plugins()
    with initialize_config_dir(str(CONFIG_DIR), version_base="1.3"):
        cfg = hydra_compose("config", ["task=radial", "controller=dm_cb", "progress=false", *overrides])
    return OmegaConf.to_container(cfg, resolve=True)  # type: ignore[return-value]


def _counts(cb: Any, probe: Any, k: int) -> np.ndarray:
    v = probe.speed
    cb.drive(probe.theta[k], probe.theta_dot[k] / v, probe.x_dot_ref[k] / v)
    return cb.simulation.run(cb.coding.steps_per_iteration, cb.window_currents, None, learn=False).counts


def stages(cb: Any, train: Any, test: Any, n_train: int = 2000) -> dict[str, list[float]]:
    """R² against the truth at each stage: the best linear readout (ridge, fitted on the training draw) of the
    GC, of the PC and of the DCN counts, and the count differences the circuit itself uses (PC+ − PC−, DCN+ −
    DCN−). A readout far above its difference says the cells hold what their fixed wiring does not read."""
    network = cb.network
    snapshot = cb.snapshot()
    populations = {name: network.populations[name].as_slice() for name in ("GC", "PC", "DCN")}
    pc = [a.as_slice() for a in network.assemblies["PC"].values()]
    dcn = [a.as_slice() for a in network.assemblies["DCN"].values()]
    try:
        x_train = np.array([_counts(cb, train, k) for k in range(min(n_train, len(train.theta)))], float)
        x_test = np.array([_counts(cb, test, k) for k in range(len(test.theta))], float)
    finally:
        cb.restore(snapshot)
    truth = test.x_dot_true

    def readout(cells: slice) -> list[float]:
        design = np.c_[x_train[:, cells], np.ones(len(x_train))]
        ridge = np.linalg.solve(design.T @ design + 100.0 * np.eye(design.shape[1]),
                                design.T @ train.x_dot_true[: len(x_train)])
        return fit(np.c_[x_test[:, cells], np.ones(len(x_test))] @ ridge, truth)["r2"]

    def difference(assemblies: list[slice]) -> list[float]:
        diff = np.array([[r[assemblies[2 * j]].sum() - r[assemblies[2 * j + 1]].sum() for j in range(2)]
                         for r in x_test], float)
        return fit(diff, truth)["r2"]

    # the parallel fibres' drive of each PC over the window, Σ_i w_ij·n_i (the learnt weights on the GC counts):
    # what the PC would code if its spike count followed its input linearly
    gc_pc = network.projections["GC_PC"].as_slice()
    source = network.synapses.source[gc_pc]
    target = network.synapses.target[gc_pc] - network.populations["PC"].start
    weight = cb.pf_weights().astype(np.float64)
    drive = np.zeros((len(x_test), network.populations["PC"].size))
    for j in range(drive.shape[1]):
        mine = target == j
        drive[:, j] = x_test[:, source[mine]] @ weight[mine]
    local = [slice(a.start - network.populations["PC"].start, a.stop - network.populations["PC"].start)
             for a in network.assemblies["PC"].values()]
    drive_diff = np.array([[d[local[2 * j]].sum() - d[local[2 * j + 1]].sum() for j in range(2)] for d in drive])
    pc_counts = x_test[:, populations["PC"]]
    follows = [float(np.corrcoef(drive[:, j], pc_counts[:, j])[0, 1] ** 2) for j in range(drive.shape[1])
               if pc_counts[:, j].std() > 0 and drive[:, j].std() > 0]
    # each DCN assembly against the PC assembly that inhibits it (PC_DCN's assembly map)
    inhibiting = _inhibiting_assembly(network)
    dcn_follows = [float(np.corrcoef(x_test[:, pc_slice].sum(1), x_test[:, dcn_slice].sum(1))[0, 1] ** 2)
                   for dcn_slice, pc_slice in inhibiting]
    return {"gc_linear_readout_r2": readout(populations["GC"]), "pf_drive_difference_r2": fit(drive_diff, truth)["r2"],
            "pc_linear_readout_r2": readout(populations["PC"]), "pc_difference_r2": difference(pc),
            "dcn_linear_readout_r2": readout(populations["DCN"]), "dcn_difference_r2": difference(dcn),
            "pc_count_follows_drive_r2_median": float(np.median(follows)) if follows else None,
            "dcn_follows_its_pc_assembly_r2": dcn_follows, **decode_noise(cb, test)}


def _inhibiting_assembly(network: Any) -> list[tuple[slice, slice]]:
    """(DCN assembly, the PC assembly whose synapses reach it), read from the compiled PC → DCN synapses."""
    pc_dcn = network.projections["PC_DCN"].as_slice()
    source, target = network.synapses.source[pc_dcn], network.synapses.target[pc_dcn]
    pairs = []
    for dcn_assembly in network.assemblies["DCN"].values():
        into = (target >= dcn_assembly.start) & (target < dcn_assembly.stop)
        for pc_assembly in network.assemblies["PC"].values():
            if np.any((source[into] >= pc_assembly.start) & (source[into] < pc_assembly.stop)):
                pairs.append((dcn_assembly.as_slice(), pc_assembly.as_slice()))
                break
    return pairs


def decode_noise(cb: Any, test: Any, repeats: int = 3) -> dict[str, list[float]]:
    """The decode's own noise: each question asked ``repeats`` times (the network carried on between), the sd
    of ẋ_cereb/v within a question, and the reliability var(signal) / var(single decode) per axis. Its R²
    ceiling for a perfect mean prediction is the reliability."""
    v = test.speed
    snapshot = cb.snapshot()
    try:
        predictions = np.array([[cb.predict(test.theta[k], test.theta_dot[k] / v, test.x_dot_ref[k] / v)[0]
                                 for k in range(len(test.theta))] for _ in range(repeats)])
    finally:
        cb.restore(snapshot)
    noise = predictions.var(axis=0, ddof=1).mean(axis=0)
    signal = predictions.mean(axis=0).var(axis=0) - noise / repeats
    return {"decode_noise_sd": np.sqrt(noise).tolist(), "decode_reliability": (signal / (signal + noise)).tolist()}


def ideal_learners(cb: Any, train: Any, test: Any, n: int, steps: tuple[float, ...] = (1e-4, 3e-4, 3e-3)
                   ) -> dict[str, Any]:
    """What the learning rule would reach on the granule cells' spike counts, with no spiking PC or DCN: the
    PC pair as two rectified units of the counts, y = max(0, n·w⁺) − max(0, n·w⁻), w ≥ 0, taught online, one
    pass over ``n`` training questions, by the climbing-fibre rule's sign form (the taught side +step·n, the
    other −step·n: the balanced rule, common mode fixed). Against the ridge readout of the same counts."""
    gc = cb.network.populations["GC"].as_slice()
    snapshot = cb.snapshot()
    try:
        x_train = np.array([_counts(cb, train, k)[gc] for k in range(n)], float)
        x_test = np.array([_counts(cb, test, k)[gc] for k in range(len(test.theta))], float)
    finally:
        cb.restore(snapshot)
    y_train, truth = train.x_dot_true[:n] / train.speed, test.x_dot_true / test.speed
    out: dict[str, Any] = {}
    for step in steps:
        w_pos = np.full((x_train.shape[1], truth.shape[1]), 0.002)
        w_neg = w_pos.copy()
        for k in range(n):
            predicted = np.maximum(x_train[k] @ w_pos, 0) - np.maximum(x_train[k] @ w_neg, 0)
            change = step * np.outer(x_train[k], np.sign(y_train[k] - predicted))
            w_pos, w_neg = np.maximum(w_pos + change, 1e-5), np.maximum(w_neg - change, 1e-5)
        predicted = np.maximum(x_test @ w_pos, 0) - np.maximum(x_test @ w_neg, 0)
        out[f"sign_rule_step_{step:g}_r2"] = fit(predicted, truth)["r2"]
    return out


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--iterations", type=int, default=4000)
    parser.add_argument("--stages", action="store_true", help="also report the information at each stage")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--noise", type=float, default=0.0,
                        help="sd of Gaussian noise on the taught motion, in units of the speed (the camera's "
                             "velocity noise is ≈ 0.5 at 5 mm/s)")
    parser.add_argument("--points", type=int, default=4, help="probes during teaching (evenly spaced)")
    parser.add_argument("--ideal", action="store_true", help="also the rule on the GC counts, without spiking PC/DCN")
    parser.add_argument("overrides", nargs="*")
    args = parser.parse_args(argv)
    from cerebellum_lab.jobs.preparation import prepared_run

    cfg = compose([f"seed={args.seed}", *args.overrides])
    setup = prepared_run(cfg)
    controller, speed = setup.controller, float(cfg["task"]["speed"])
    centre, radius = probe_region(cfg["task"])
    draw = lambda n, seed: draw_probe(setup.robot, controller.dm, centre, radius, speed,  # noqa: E731
                                      ProbeSettings(n, 8, 0.3), seed, setup.margin)
    test, train = draw(100, args.seed + 1000), draw(args.iterations // 8 + 1, args.seed + 2000)
    cb = controller.cb
    noise = np.random.default_rng(args.seed + 3000).normal(0.0, args.noise, train.x_dot_true.shape)

    def emit(record: dict[str, Any]) -> None:
        print(json.dumps(record), flush=True)

    emit({"figure": "reference_only", **probe_reference_only(test)})
    emit({"figure": "probe", "iterations": 0, **probe_cerebellum(cb, test), **cb.pf_report()})
    started = time.perf_counter()
    for k in range(args.iterations):
        theta, theta_dot, x_dot_ref = train.theta[k], train.theta_dot[k] / speed, train.x_dot_ref[k] / speed
        predicted, _ = cb.predict(theta, theta_dot, x_dot_ref)
        cb.teach(theta, theta_dot, x_dot_ref, train.x_dot_true[k] / speed + noise[k] - predicted, cb.last_trace)
        if (k + 1) % max(1, args.iterations // max(1, args.points)) == 0:
            emit({"figure": "probe", "iterations": k + 1, **probe_cerebellum(cb, test), **cb.pf_report(),
                  "wall_s": time.perf_counter() - started})
    if args.stages:
        emit({"figure": "stages", "iterations": args.iterations, **stages(cb, train, test)})
    if args.ideal:
        emit({"figure": "ideal", "iterations": args.iterations, **ideal_learners(cb, train, test, args.iterations)})
    return 0


if __name__ == "__main__":
    sys.exit(main())
