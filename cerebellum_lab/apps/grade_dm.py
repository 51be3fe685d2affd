"""``cerebellum-lab-grade-dm``: grade a DM checkpoint, or draw the DM's learning curves (``--curve``).

``cerebellum-lab-grade-dm CHECKPOINT`` rebuilds the map a checkpoint holds and grades it over the
robot's whole joint range (:mod:`cerebellum_lab.jobs.dm_grading`: direction error mean, median and
90th percentile, magnitude ratio, heat maps over the workspace). ``cerebellum-lab-grade-dm --curve
OUT`` babbles maps of each network form and babbling schedule for several seeds and grades them on
the way (:mod:`cerebellum_lab.jobs.dm_curve`).
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from cerebellum_lab.jobs.dm_grading import (  # noqa: F401  (the grading's names, as before they moved)
    DIRECTIONS,
    GRID,
    MARGIN_DEG,
    MAX_PROBES,
    SPEED,
    GradeResult,
    grade_map,
    grade_range,
    grade_weights,
    joint_grid,
    plot_grade,
)

#: The options only ``--curve`` takes (a checkpoint is graded as it is): refused without it.
CURVE_OPTIONS = ("forms", "babbling", "seeds", "at", "set", "jobs")
PROG = "cerebellum-lab-grade-dm"


def _parser() -> Any:
    from cerebellum_lab.guards.arguments import (
        OneLineArgumentParser,
        non_negative_float,
        non_negative_int,
        positive_float,
        positive_int,
    )
    from cerebellum_lab.jobs import dm_curve

    parser = OneLineArgumentParser(prog=PROG, description=main.__doc__.splitlines()[0])
    parser.add_argument("checkpoint", type=Path, nargs="?", default=None, help="a DM checkpoint (.npz)")
    parser.add_argument("--grid", type=positive_int, default=GRID, help=f"grid points per joint, ≥ 2 (default {GRID})")
    parser.add_argument("--directions", type=positive_int, default=DIRECTIONS,
                        help=f"directions per grid point (default {DIRECTIONS})")
    parser.add_argument("--speed", type=positive_float, default=SPEED, help=f"requested speed in m/s (default {SPEED})")
    parser.add_argument("--margin-deg", type=non_negative_float, default=MARGIN_DEG,
                        help="keep the grid this far inside the joint limits (default 0: the whole range)")
    parser.add_argument("--out", type=Path, default=None, help="output folder (default: the checkpoint's)")
    parser.add_argument("--memory-gb", type=positive_float, default=None,
                        help="refuse a checkpoint whose network needs more (default: this machine's memory)")
    curve = parser.add_argument_group("learning curves (--curve)")
    curve.add_argument("--curve", type=Path, default=None, metavar="OUT",
                       help="draw the learning curves into folder OUT (instead of grading a checkpoint)")
    curve.add_argument("--forms", nargs="+", default=list(dm_curve.FORMS), metavar="CONFIG",
                       help=f"controller configs to babble (default: {' '.join(dm_curve.FORMS)})")
    curve.add_argument("--babbling", nargs="+", default=list(dm_curve.DEFAULT_SCHEDULES), choices=dm_curve.SCHEDULES,
                       metavar="SCHEDULE", help=f"babbling schedules, of {' '.join(dm_curve.SCHEDULES)} (default: "
                       f"{' '.join(dm_curve.DEFAULT_SCHEDULES)})")
    curve.add_argument("--seeds", nargs="+", type=non_negative_int, default=list(dm_curve.SEEDS),
                       help="seeds (default: 0 1 2 3 4)")
    curve.add_argument("--at", nargs="+", type=non_negative_int, default=list(dm_curve.AT), metavar="ITERATIONS",
                       help=f"iterations at which to grade; babbling runs to the largest (default: "
                            f"{' '.join(map(str, dm_curve.AT))})")
    curve.add_argument("--set", nargs="+", default=[], metavar="KEY=VALUE",
                       help="Hydra overrides for every run (e.g. controller.babbling.theta_dot_max=0.4)")
    curve.add_argument("--jobs", type=positive_int, default=1, help="runs at a time, one process each (default 1)")
    return parser


def _check_arguments(parser: Any, args: Any) -> None:
    """What argparse's types cannot say: the grid's size, checkpoint or --curve, the curve's own options."""
    if args.grid < 2:
        parser.error(f"argument --grid: {args.grid} is not allowed; it must be an integer ≥ 2")
    if args.grid * args.grid * args.directions > MAX_PROBES:
        parser.error(f"arguments --grid/--directions: {args.grid}² × {args.directions} probes; at most {MAX_PROBES} "
                     "(about 1 ms each): make them smaller")
    if (args.checkpoint is None) == (args.curve is None):
        parser.error("the following arguments are required: checkpoint (a DM checkpoint), or --curve OUT (not both)")
    if args.curve is None:  # the curve's own options mean nothing to a checkpoint's grade: a typo, not a choice
        given = [f"--{name}" for name in CURVE_OPTIONS if getattr(args, name) != parser.get_default(name)]
        if given:
            parser.error(f"argument {given[0]}: only --curve OUT takes it (a checkpoint is graded as it is)")
    from cerebellum_lab.jobs.paper_suite import usable_cores

    if args.jobs > 4 * usable_cores():
        parser.error(f"argument --jobs: {args.jobs} is not allowed; at most {4 * usable_cores()} (4 per usable core)")


def _draw_curves(args: Any) -> None:
    from cerebellum_lab.console import log_to_console
    from cerebellum_lab.guards.one_line import bad_input_exits
    from cerebellum_lab.jobs import dm_curve
    from cerebellum_lab.runtime.run_folder import check_folder_usable

    log_to_console()  # each run's line on stderr as it finishes
    out = args.curve.expanduser().absolute()
    with bad_input_exits(PROG):
        check_folder_usable(str(out), "--curve")
        settings = dm_curve.CurveSettings(
            forms=tuple(args.forms), schedules=tuple(args.babbling), seeds=tuple(args.seeds), at=tuple(args.at),
            overrides=tuple(args.set), grid=args.grid, directions=args.directions, speed=args.speed,
            margin_deg=args.margin_deg)
        result = dm_curve.run_curve(settings, out, jobs=args.jobs)
    print(dm_curve.curve_table(result))
    print(f"wrote {out / 'curve.json'} and {out / 'dm_learning_curve.png'}")


@dataclass
class _Graded:
    """A checkpoint's map, rebuilt and checked: what the grade needs."""

    network: Any
    coding: Any
    weights: np.ndarray
    robot: Any
    robot_cfg: dict[str, Any]
    spec: Any
    seed: int
    out: Path


def _checkpoint_meta(path: Path, arrays: dict[str, np.ndarray]) -> tuple[dict[str, Any], int]:
    """The checkpoint's meta, its numbers finite and its seed valid (CheckpointError naming the file)."""
    from cerebellum_lab.config.validate import check_numbers_finite, validate_seed
    from cerebellum_lab.control.dm_training import CheckpointError
    from cerebellum_lab.errors import ConfigError, format_value
    from cerebellum_lab.storage.file_checks import json_text

    meta = json_text(path, arrays, "meta")
    if not isinstance(meta, dict) or not all(k in meta for k in ("robot", "controller", "seed")):
        raise CheckpointError(f"{path}: its meta lacks robot, controller or seed")
    try:
        check_numbers_finite(meta)
    except ConfigError as error:
        raise CheckpointError(f"{path}: meta.{error}") from None
    try:
        seed = validate_seed(meta["seed"])
    except ConfigError as error:
        raise CheckpointError(f"{path}: meta.seed={format_value(meta['seed'])}: {error.allowed}") from None
    if not isinstance(meta["controller"], dict) or "network" not in meta["controller"]:
        raise CheckpointError(f"{path}: its meta has no controller.network")
    return meta, seed


def _rebuilt(args: Any) -> _Graded:
    """The map ``args.checkpoint`` holds, rebuilt: its format, arrays, meta and size checked (against
    ``--memory-gb``), the output folder usable, the network laid out for its robot and of its weights' size."""
    from cerebellum_lab.control.dm_controller import check_network_layout, dm_coding
    from cerebellum_lab.control.dm_training import CheckpointError, read_checkpoint
    from cerebellum_lab.errors import ConfigError
    from cerebellum_lab.network.compiler import compile_network
    from cerebellum_lab.network.footprint import footprint
    from cerebellum_lab.network.spec import network_spec_from_config
    from cerebellum_lab.robot.models import build_robot
    from cerebellum_lab.runtime.resources import GB, Footprint, Limits, machine_memory_bytes
    from cerebellum_lab.runtime.run_folder import check_folder_usable

    limit = float(args.memory_gb * GB) if args.memory_gb else float(machine_memory_bytes())
    arrays = read_checkpoint(args.checkpoint, max_bytes=limit)
    meta, seed = _checkpoint_meta(args.checkpoint, arrays)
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
        coding = dm_coding(meta["controller"], robot.lower, robot.upper, float(robot_cfg["control_period"]),
                           task_dim=robot.task_dim)
    except (KeyError, TypeError, ValueError) as error:
        raise CheckpointError(f"{args.checkpoint}: its meta's robot or controller.coding is unusable "
                              f"({type(error).__name__}: {error})") from None
    layout = None
    try:  # the network it names must be laid out for that robot's joints (a meta of another arm's map)
        check_network_layout(meta["controller"], spec, "meta.controller", robot.n_joints)
    except ConfigError as error:
        layout = str(error)
    if layout is not None:  # raised outside the handler, so that the one line is ours alone
        raise CheckpointError(f"{args.checkpoint}: its network is not laid out for its robot's {robot.n_joints} "
                              f"joints ({layout})")
    network = compile_network(spec, seed)
    if network.n_synapses != weights.size:
        raise CheckpointError(f"{args.checkpoint}: {weights.size} weights for a network of {network.n_synapses} "
                              "synapses (a damaged checkpoint)")
    return _Graded(network, coding, weights, robot, robot_cfg, spec, seed, out)


def _grade(args: Any, graded: _Graded) -> None:
    import json

    from cerebellum_lab.robot.models import robot_model
    from cerebellum_lab.storage.atomic_files import write_text_atomic

    result = grade_weights(graded.network, graded.coding, graded.weights, graded.robot, graded.seed, args.grid,
                           args.directions, args.speed, args.margin_deg)
    summary, out = result.summary(), graded.out
    out.mkdir(parents=True, exist_ok=True)
    write_text_atomic(out / "grade.json", json.dumps({"checkpoint": str(args.checkpoint), **summary,
                                                      "per_point": result.per_point()}, indent=2) + "\n")
    plot_grade(result, f"DM {args.checkpoint.name}: network {graded.spec.name} on {robot_model(graded.robot_cfg)}, "
               f"seed {graded.seed}", out / "dm_grade.png")
    print(f"direction error: mean {summary['direction_error_mean_deg']:.1f}°, median "
          f"{summary['direction_error_median_deg']:.1f}°, 90th percentile {summary['direction_error_p90_deg']:.1f}°; "
          f"magnitude ratio median {summary['magnitude_ratio_median']:.2f}; silent {summary['silent_fraction']:.0%}")
    print(f"wrote {out / 'grade.json'} and {out / 'dm_grade.png'}")


def main(argv: list[str] | None = None) -> None:
    """``cerebellum-lab-grade-dm CHECKPOINT [--grid N] [--directions D] [--margin-deg M] [--out DIR]``, or
    ``cerebellum-lab-grade-dm --curve OUT [--forms …] [--babbling …] [--seeds …] [--at …] [--set KEY=VALUE …]``.

    With a checkpoint: rebuilds the DM it was trained for (its network, coding and robot are stored in
    it), grades it over the robot's whole joint range (``--margin-deg`` keeps the grid inside it) and
    writes ``grade.json`` (the summary, the settings and every grid point) and ``dm_grade.png`` (default:
    next to the checkpoint). Everything is checked before the work: the checkpoint's format, arrays and
    the size of the network it names (against ``--memory-gb``), and that the output folder can be written.

    With ``--curve OUT``: the learning curves (cerebellum_lab/jobs/dm_curve.py): one map per form
    (controller config), babbling schedule and seed, graded at each ``--at`` iteration; writes
    ``OUT/curve.json`` and ``OUT/dm_learning_curve.png`` and prints the last grades, mean [95 % CI].
    """
    from cerebellum_lab.guards.one_line import bad_input_exits

    parser = _parser()
    args = parser.parse_args(argv)
    _check_arguments(parser, args)
    if args.curve is not None:
        _draw_curves(args)
        return
    with bad_input_exits(PROG):
        graded = _rebuilt(args)
    robot = graded.robot
    if not args.margin_deg < 0.5 * float(np.degrees(np.min(robot.upper - robot.lower))):
        parser.error(f"argument --margin-deg: {args.margin_deg} leaves no joint range to grade")
    if args.grid**robot.n_joints * args.directions > MAX_PROBES:  # the grid has one axis per joint
        parser.error(f"arguments --grid/--directions: {args.grid}^{robot.n_joints} × {args.directions} probes for "
                     f"the checkpoint's {robot.n_joints}-joint arm; at most {MAX_PROBES} (about 1 ms each): make "
                     "them smaller")
    _grade(args, graded)
