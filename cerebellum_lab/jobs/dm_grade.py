"""How good is a differential map? Grade it against Pinocchio's exact inverse on a grid.

For every joint configuration θ of a grid over the joint range and every direction of a fan of unit
directions u, the DM is asked for θ̇_DM = DM(v·u, θ). The task-space velocity that command really
produces, ẋ_DM = J(θ)·θ̇_DM, is compared with the requested v·u (equivalently θ̇_DM with the exact
J⁻¹(θ)·v·u):

- direction error: the angle between ẋ_DM and u, in degrees (180° when the DM commands nothing);
- magnitude ratio: ‖ẋ_DM‖ / v.

The summary gives the mean, median and 90th percentile over the grid, the fraction of silent answers,
and per grid point the mean direction error, drawn as a heat map over the workspace (x, y) — the paper
notes that some regions of its DM are worse than others.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from cerebellum_lab.control.differential_map import DifferentialMap


@dataclass(frozen=True)
class GradeResult:
    theta: np.ndarray  # [G, 2] grid of joint configurations
    position: np.ndarray  # [G, 2] marker position at each (m)
    direction_error_deg: np.ndarray  # [G, D]
    magnitude_ratio: np.ndarray  # [G, D]

    def summary(self) -> dict[str, Any]:
        errors = self.direction_error_deg
        answered = self.magnitude_ratio > 0
        return {
            "grid_points": int(errors.shape[0]),
            "directions": int(errors.shape[1]),
            "direction_error_mean_deg": float(errors.mean()),
            "direction_error_median_deg": float(np.median(errors)),
            "direction_error_p90_deg": float(np.percentile(errors, 90)),
            "magnitude_ratio_median": float(np.median(self.magnitude_ratio[answered])) if answered.any() else 0.0,
            "magnitude_ratio_iqr": [float(np.percentile(self.magnitude_ratio[answered], q)) for q in (25, 75)]
            if answered.any() else [0.0, 0.0],
            "silent_fraction": float(1.0 - answered.mean()),
        }


def joint_grid(lower: np.ndarray, upper: np.ndarray, n: int, margin: float) -> np.ndarray:
    """An n × n grid over the joint box, ``margin`` rad inside its limits."""
    axes = [np.linspace(lo + margin, hi - margin, n) for lo, hi in zip(lower, upper, strict=True)]
    return np.array([(a, b) for a in axes[0] for b in axes[1]])


def grade_map(
    command: Callable[[np.ndarray, np.ndarray], np.ndarray],
    jacobian: Callable[[np.ndarray], np.ndarray],
    fk: Callable[[np.ndarray], np.ndarray],
    theta_grid: np.ndarray,
    n_directions: int = 8,
    speed: float = 0.05,
) -> GradeResult:
    """Grade ``command(ẋ, θ) → θ̇`` against the exact Jacobian at every grid point and direction."""
    angles = 2.0 * np.pi * np.arange(n_directions) / n_directions
    directions = np.stack([np.cos(angles), np.sin(angles)], axis=1)
    errors = np.empty((len(theta_grid), n_directions))
    ratios = np.empty((len(theta_grid), n_directions))
    positions = np.empty((len(theta_grid), 2))
    for g, theta in enumerate(theta_grid):
        J = jacobian(theta)
        positions[g] = fk(theta)
        for k, u in enumerate(directions):
            produced = J @ np.asarray(command(speed * u, theta), dtype=np.float64)
            norm = float(np.linalg.norm(produced))
            ratios[g, k] = norm / speed
            if norm == 0.0:
                errors[g, k] = 180.0
            else:
                errors[g, k] = float(np.degrees(np.arccos(np.clip(produced @ u / norm, -1.0, 1.0))))
    return GradeResult(np.asarray(theta_grid, float), positions, errors, ratios)


def plot_grade(result: GradeResult, title: str, save_to: str | Path | None = None):
    """Heat map of the mean direction error over the workspace, beside its distribution."""
    from matplotlib.figure import Figure

    figure = Figure(figsize=(10, 4.2))
    ax_map, ax_hist = figure.subplots(1, 2, gridspec_kw={"width_ratios": [1.3, 1]})
    mean_error = result.direction_error_deg.mean(axis=1)
    points = ax_map.scatter(result.position[:, 0] * 1e3, result.position[:, 1] * 1e3, c=mean_error, cmap="viridis_r",
                            s=90, marker="s", vmin=0, vmax=max(90.0, float(mean_error.max())))
    figure.colorbar(points, ax=ax_map, label="mean direction error (°)")
    ax_map.set(xlabel="x (mm)", ylabel="y (mm)", title="direction error over the workspace", aspect="equal")
    ax_hist.hist(result.direction_error_deg.ravel(), bins=36, range=(0, 180), color="tab:blue")
    summary = result.summary()
    ax_hist.axvline(summary["direction_error_median_deg"], color="k", ls="--",
                    label=f"median {summary['direction_error_median_deg']:.1f}°")
    ax_hist.set(xlabel="direction error (°)", ylabel="count", title="all grid points × directions")
    ax_hist.legend()
    figure.suptitle(title)
    figure.tight_layout()
    if save_to is not None:
        figure.savefig(save_to, dpi=150)
    return figure


def grade_weights(network: Any, coding: Any, weights: np.ndarray, robot: Any, seed: int, grid_n: int,
                  directions: int, speed: float) -> GradeResult:
    """Grade the map with ``weights`` in a fresh DM (the training run is left untouched)."""
    dm = DifferentialMap(network, coding, seed)
    dm.simulation.set_weights(weights)
    grid = joint_grid(robot.lower, robot.upper, grid_n, np.radians(5.0))
    return grade_map(lambda x_dot, theta: dm.infer(x_dot, theta)[0], robot.jacobian, robot.fk, grid, directions, speed)


#: The most probes one grade makes (grid² × directions); the default 7² × 8 is 392.
MAX_PROBES = 100_000


def main(argv: list[str] | None = None) -> None:
    """``cerebellum-lab-grade-dm CHECKPOINT [--grid N] [--directions D] [--out DIR]``.

    Rebuilds the DM a checkpoint was trained for (its network, coding and robot are stored in it),
    grades it and writes ``grade.json`` and ``dm_grade.png`` (default: next to the checkpoint).
    Everything is checked before the work: the checkpoint's format, arrays and the size of the
    network it names (against ``--memory-gb``), and that the output folder can be written.
    """
    import json

    from cerebellum_lab.config.validate import check_numbers_finite, validate_seed
    from cerebellum_lab.control.dm_controller import dm_coding
    from cerebellum_lab.control.dm_training import CheckpointError, read_checkpoint
    from cerebellum_lab.errors import ConfigError
    from cerebellum_lab.guards.arguments import OneLineArgumentParser, positive_float, positive_int
    from cerebellum_lab.guards.one_line import bad_input_exits
    from cerebellum_lab.guards.resources import GB, Footprint, Limits, machine_memory_bytes
    from cerebellum_lab.guards.run_folder import check_folder_usable
    from cerebellum_lab.network.compiler import compile_network
    from cerebellum_lab.network.footprint import footprint
    from cerebellum_lab.network.spec import network_spec_from_config
    from cerebellum_lab.robot.models import build_robot
    from cerebellum_lab.storage.atomic_files import write_text_atomic
    from cerebellum_lab.storage.file_checks import json_text

    prog = "cerebellum-lab-grade-dm"
    parser = OneLineArgumentParser(prog=prog, description=main.__doc__.splitlines()[0])
    parser.add_argument("checkpoint", type=Path)
    parser.add_argument("--grid", type=positive_int, default=7, help="grid points per joint, ≥ 2 (default 7)")
    parser.add_argument("--directions", type=positive_int, default=8, help="directions per grid point (default 8)")
    parser.add_argument("--speed", type=positive_float, default=0.05, help="requested speed in m/s (default 0.05)")
    parser.add_argument("--out", type=Path, default=None, help="output folder (default: the checkpoint's)")
    parser.add_argument("--memory-gb", type=positive_float, default=None,
                        help="refuse a checkpoint whose network needs more (default: this machine's memory)")
    args = parser.parse_args(argv)
    if args.grid < 2:
        parser.error(f"argument --grid: {args.grid} is not allowed; it must be an integer ≥ 2")
    if args.grid * args.grid * args.directions > MAX_PROBES:
        parser.error(f"arguments --grid/--directions: {args.grid}² × {args.directions} probes; at most {MAX_PROBES} "
                     "(about 0.3 ms each): make them smaller")
    limit = float(args.memory_gb * GB) if args.memory_gb else float(machine_memory_bytes())
    with bad_input_exits(prog):
        arrays = read_checkpoint(args.checkpoint, max_bytes=limit)
        meta = json_text(args.checkpoint, arrays, "meta")
        if not isinstance(meta, dict) or not all(k in meta for k in ("robot", "controller", "seed")):
            raise CheckpointError(f"{args.checkpoint}: its meta lacks robot, controller or seed")
        try:
            check_numbers_finite(meta)
        except ConfigError as error:
            raise CheckpointError(f"{args.checkpoint}: meta.{error}") from None
        seed = validate_seed(meta["seed"])
        if not isinstance(meta["controller"], dict) or "network" not in meta["controller"]:
            raise CheckpointError(f"{args.checkpoint}: its meta has no controller.network")
        spec = network_spec_from_config(meta["controller"]["network"], "meta.controller.network")
        size = footprint(spec)
        fp = Footprint()
        fp.add_memory("meta.controller.network", f"{size.neurons} neurons", size.peak_bytes,
                      f"the network the checkpoint names ({size.synapses} synapses)")
        fp.check(Limits(limit, float("inf"), args.memory_gb is None))
        weights = arrays["weights"]
        out = (args.out or args.checkpoint.parent).expanduser().absolute()
        check_folder_usable(str(out), "--out")  # made only when the grade is written
        try:  # the robot part of the meta (posture, joint ranges, period) and the coding
            robot_cfg = meta["robot"]
            robot = build_robot(robot_cfg)
            coding = dm_coding(meta["controller"], robot.lower, robot.upper, float(robot_cfg["control_period"]))
        except (KeyError, TypeError, ValueError) as error:
            raise CheckpointError(f"{args.checkpoint}: its meta's robot or controller.coding is unusable "
                                  f"({type(error).__name__}: {error})") from None
        if robot.n_joints != 2:
            raise CheckpointError(f"{args.checkpoint}: its meta's robot has {robot.n_joints} joints; the DM is laid "
                                  "out for 2")
        network = compile_network(spec, seed)
        if network.n_synapses != weights.size:
            raise CheckpointError(f"{args.checkpoint}: {weights.size} weights for a network of {network.n_synapses} "
                                  "synapses (a damaged checkpoint)")
    result = grade_weights(network, coding, weights, robot, seed, args.grid, args.directions, args.speed)
    summary = result.summary()
    out.mkdir(parents=True, exist_ok=True)
    write_text_atomic(out / "grade.json", json.dumps({"checkpoint": str(args.checkpoint), **summary}, indent=2) + "\n")
    plot_grade(result, f"DM {args.checkpoint.name}", out / "dm_grade.png")
    print(f"direction error: mean {summary['direction_error_mean_deg']:.1f}°, median "
          f"{summary['direction_error_median_deg']:.1f}°, 90th percentile {summary['direction_error_p90_deg']:.1f}°; "
          f"magnitude ratio median {summary['magnitude_ratio_median']:.2f}; silent {summary['silent_fraction']:.0%}")
    print(f"wrote {out / 'grade.json'} and {out / 'dm_grade.png'}")
