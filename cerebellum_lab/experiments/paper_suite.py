"""``cerebellum-lab-paper``: the paper's three experiments and the report, in one command.

    cerebellum-lab-paper                         # defaults: seed 0, camera delay 2, 2 parallel jobs
    cerebellum-lab-paper seed=1 robot.camera.delay=3 --jobs 1

Every argument that is not an option is a Hydra override given to all three experiments. The DM is
trained (or found in the cache) once, before the experiments start in parallel processes; each
experiment writes its folder under ``runs/paper/<time>/`` and the report goes to
``runs/paper/<time>/report/``.
"""

from __future__ import annotations

import argparse
import os
import sys
import time
from concurrent.futures import ProcessPoolExecutor, as_completed
from datetime import datetime
from pathlib import Path
from typing import Any

from tqdm import tqdm

EXPERIMENTS = ("random_reach", "radial", "contour")


def compose_experiment(name: str, overrides: list[str]) -> dict[str, Any]:
    """The resolved config of ``experiment=paper/<name>`` with ``overrides``, as the CLI composes it."""
    from hydra import compose, initialize_config_dir
    from omegaconf import OmegaConf

    from cerebellum_lab.control import load_plugins
    from cerebellum_lab.experiments.schema import register_schemas
    from cerebellum_lab.paths import CONFIG_DIR

    register_schemas()
    load_plugins()
    with initialize_config_dir(str(CONFIG_DIR), version_base="1.3"):
        config = compose("config", [f"experiment=paper/{name}", "progress=false", *overrides])
    return OmegaConf.to_container(config, resolve=True)  # type: ignore[return-value]


def _run_one(name: str, overrides: list[str], out: str) -> tuple[str, str, float]:
    """One experiment in a worker process; returns (name, its folder, wall seconds)."""
    from cerebellum_lab.experiments.runner import run_experiment

    started = time.perf_counter()
    run_experiment(compose_experiment(name, overrides), Path(out))
    return name, out, time.perf_counter() - started


def _prepare_dm(overrides: list[str]) -> None:
    """Train (or find) the DM once, so the parallel experiments do not all babble."""
    from cerebellum_lab.control.dm_controller import prepare_dm
    from cerebellum_lab.experiments.dm_babbling import babbling_context

    plain = compose_experiment(EXPERIMENTS[0], overrides)
    prepare_dm(plain["controller"]["dm"], babbling_context(plain), progress=True)


def main(argv: list[str] | None = None) -> None:
    from cerebellum_lab.errors import bad_input_exits

    parser = argparse.ArgumentParser(prog="cerebellum-lab-paper", description=__doc__.splitlines()[0])
    parser.add_argument("overrides", nargs="*", help="Hydra overrides for every experiment (e.g. seed=1)")
    parser.add_argument("--jobs", type=int, default=min(2, os.cpu_count() or 1), help="parallel experiments")
    parser.add_argument("--out", type=Path, default=None, help="folder (default runs/paper/<time>)")
    parser.add_argument("--only", choices=EXPERIMENTS, action="append", help="run only these experiments")
    args = parser.parse_args(argv)
    if args.jobs < 1:
        parser.error("--jobs must be ≥ 1")
    out = args.out or Path("runs") / "paper" / datetime.now().strftime("%Y-%m-%d_%H-%M-%S")
    names = tuple(args.only) if args.only else EXPERIMENTS
    started = time.perf_counter()
    from cerebellum_lab.experiments.paper import validate_paper_config

    with bad_input_exits("cerebellum-lab-paper"):
        for name in names:  # fail on a bad override or value before anything runs or is written
            validate_paper_config(compose_experiment(name, args.overrides))
        _prepare_dm(args.overrides)
    folders: dict[str, str] = {}
    with bad_input_exits("cerebellum-lab-paper"), ProcessPoolExecutor(max_workers=args.jobs) as pool, \
            tqdm(total=len(names), desc="paper experiments", unit="exp", file=sys.stderr) as bar:
        futures = [pool.submit(_run_one, name, args.overrides, str(out / name)) for name in names]
        for future in as_completed(futures):
            name, folder, wall = future.result()
            folders[name] = folder
            bar.write(f"paper/{name}: done in {wall:.0f} s → {folder}")
            bar.update(1)
    from cerebellum_lab.analysis.report import main as report_main

    report_main([*(folders[n] for n in names), "--out", str(out / "report")])
    print(f"all {len(names)} experiments in {time.perf_counter() - started:.0f} s wall; folder {out}")


if __name__ == "__main__":
    main()
