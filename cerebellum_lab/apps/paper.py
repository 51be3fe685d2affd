"""``cerebellum-lab-paper``: the paper's three experiments and the report, in one command.

    cerebellum-lab-paper                         # defaults: seed 0, camera delay 2, the three at once
    cerebellum-lab-paper seed=1 robot.camera.delay_periods=3 --jobs 1
    cerebellum-lab-paper --seeds 5               # seeds 0 … 4: every number as mean ± 95 % CI
    cerebellum-lab-paper --suite 3d              # the three on the spatial arm (experiment=paper3d/*)

Every argument that is not an option is a Hydra override given to all three experiments. The DM is
trained (or found in the cache) once, before the experiments start in parallel processes; each
experiment writes its folder under ``runs/paper/<time>/`` and the report goes to
``runs/paper/<time>/report/`` (``runs/paper3d/…`` for ``--suite 3d``). With ``--seeds N`` the experiments
run for seeds s, s + 1, …, s + N − 1 (s from ``seed=``, default 0) in
``runs/paper/<time>/seed_<k>/<experiment>/``, the report covers every run, and ``aggregate.json``
(``cerebellum_lab.analysis.aggregate``) and ``seeds.md`` hold each metric's mean, sd and 95 % t-interval over
the seeds, with the paired differences trained − untrained and with − without CB.
"""

from __future__ import annotations

import json
import logging
import time
from concurrent.futures import ProcessPoolExecutor, as_completed
from pathlib import Path
from typing import Any

from cerebellum_lab.console import log_to_console, log_to_queue, logs_from_workers, progress_bar, report
from cerebellum_lab.jobs.paper_config import EXPERIMENTS
from cerebellum_lab.jobs.paper_suite import (
    MAX_SEEDS,
    SUITE_JSON,
    SUITE_LOG,
    SUITES,
    count_of,
    default_jobs,
    phases_on_the_bar,
    planned_runs,
    run_one,
    usable_cores,
)

log = logging.getLogger(__name__)


def _parsed(argv: list[str] | None) -> Any:
    """The command's arguments, checked (--only's repeats, --jobs and --seeds bounds), --jobs defaulted."""
    from cerebellum_lab.guards.arguments import OneLineArgumentParser, positive_int

    parser = OneLineArgumentParser(prog="cerebellum-lab-paper", description=__doc__.splitlines()[0])
    parser.add_argument("overrides", nargs="*", help="Hydra overrides for every experiment (e.g. seed=1)")
    parser.add_argument("--jobs", type=positive_int, default=None,
                        help="parallel experiments (default: a seed's experiments at once, or one per core if more)")
    parser.add_argument("--out", type=Path, default=None,
                        help="folder (default runs/paper/<time>, runs/paper3d/<time> for --suite 3d)")
    parser.add_argument("--only", choices=EXPERIMENTS, action="append", help="run only these experiments")
    parser.add_argument("--seeds", type=positive_int, default=1, help="run every experiment for this many seeds")
    parser.add_argument("--suite", choices=sorted(SUITES), default="paper",
                        help="paper: the paper's planar experiments (experiment=paper/*); 3d: the same on the "
                             "spatial arm with the stereo rig (experiment=paper3d/*)")
    args = parser.parse_args(argv)
    args.names = tuple(args.only) if args.only else EXPERIMENTS
    if len(set(args.names)) != len(args.names):  # each experiment has one folder: a repeat would fail after its run
        repeated = next(name for name in args.names if args.names.count(name) > 1)
        parser.error(f"argument --only: {repeated!r} is given twice; name each experiment once")
    if args.jobs is not None and args.jobs > 4 * usable_cores():
        parser.error(f"argument --jobs: {args.jobs} is not allowed; at most {4 * usable_cores()} (4 per usable core)")
    if args.jobs is None:
        args.jobs = default_jobs(len(args.names) * args.seeds, len(args.names), usable_cores())
    if args.seeds > MAX_SEEDS:
        parser.error(f"argument --seeds: {args.seeds} is not allowed; at most {MAX_SEEDS} (each seed runs every "
                     "experiment)")
    return args


def run_all(args: Any, out: Path, runs: list[tuple[str, int, list[str], Path]]
             ) -> tuple[dict[tuple[str, int], str], dict[tuple[str, int], float]]:
    """The experiments, ``args.jobs`` at a time, each in its own process: {(name, seed): folder}, and walls."""
    from cerebellum_lab.guards.one_line import bad_input_exits

    folders: dict[tuple[str, int], str] = {}
    walls: dict[tuple[str, int], float] = {}
    log_to_console(out / SUITE_LOG)
    with bad_input_exits("cerebellum-lab-paper", run_folder=out), logs_from_workers() as worker_logs, \
            ProcessPoolExecutor(max_workers=args.jobs, initializer=log_to_queue, initargs=(worker_logs,)) as pool, \
            progress_bar(total=len(runs), desc="paper experiments", unit="exp") as bar, \
            phases_on_the_bar(bar) as phases:
        futures = {pool.submit(run_one, name, overrides, str(folder), args.suite): seed
                   for name, seed, overrides, folder in runs}
        for future in as_completed(futures):
            name, folder, wall = future.result()
            folders[(name, futures[future])] = folder
            walls[(name, futures[future])] = wall
            log.info(f"paper/{name} (seed {futures[future]}): done in {wall:.0f} s → {folder}")
            phases.finished(name)
            bar.update(1)
    return folders, walls


def main(argv: list[str] | None = None) -> None:
    from cerebellum_lab.guards.one_line import bad_input_exits

    args = _parsed(argv)
    log_to_console()  # the DM's status lines before the folder exists; the log file joins once it does
    started = time.perf_counter()
    names = args.names
    with bad_input_exits("cerebellum-lab-paper"):
        out, seeds, runs = planned_runs(args)
    folders, walls = run_all(args, out, runs)
    from cerebellum_lab.apps.report import main as report_main

    report_code = report_main([*(folders[(n, s)] for s in seeds for n in names), "--out", str(out / "report")])
    if args.seeds > 1:
        from cerebellum_lab.analysis.aggregate import write_seed_aggregate

        table = write_seed_aggregate(out, [(n, s, Path(folders[(n, s)])) for s in seeds for n in names])
        report(table)
    wall_time = time.perf_counter() - started
    per_run = {(f"seed_{s}/{n}" if args.seeds > 1 else n): {"wall_time_s": walls[(n, s)], "folder": folders[(n, s)]}
               for s in seeds for n in names}
    from cerebellum_lab.storage.atomic_files import write_text_atomic
    from cerebellum_lab.storage.provenance import provenance

    suite = {"suite": args.suite, "wall_time_s": wall_time, "jobs": args.jobs, "seeds": seeds, "experiments": per_run,
             "provenance": provenance()}
    write_text_atomic(out / SUITE_JSON, json.dumps(suite, indent=2) + "\n")
    report(f"{count_of(names, seeds)} in {wall_time:.0f} s wall; folder {out}")
    if report_code:  # the runs and suite.json are kept; the report's own line said what it lacked. Not 2,
        raise SystemExit(1)  # which says "bad input, nothing written"


if __name__ == "__main__":
    main()
