"""The paper suite's job (its command: :mod:`cerebellum_lab.apps.paper`): every experiment and seed composed and
checked before anything runs, each seed's DM prepared once, the folder claimed, and one experiment per worker
process (:func:`run_one`), whose ``paper/<experiment>: <phase>`` lines the suite's bar shows."""

from __future__ import annotations

import logging
import os
import re
import time
from collections.abc import Iterator
from contextlib import contextmanager
from datetime import datetime
from pathlib import Path
from typing import Any

log = logging.getLogger(__name__)

#: The suite's own files in its folder: every line it logged, and its wall times.
SUITE_LOG = "suite.log"
SUITE_JSON = "suite.json"
#: The most seeds one command runs (each runs all three experiments: minutes each).
MAX_SEEDS = 1000
#: ``--suite``: the experiment group each suite's three experiments come from (``paper``: the paper's, planar;
#: ``3d``: the same on the spatial arm, issue 27).
SUITES = {"paper": "paper", "3d": "paper3d"}


def compose_experiment(name: str, overrides: list[str], suite: str = "paper") -> dict[str, Any]:
    """The resolved config of ``experiment=<group>/<name>`` (the suite's group, :data:`SUITES`) with ``overrides``,
    as the CLI composes it."""
    from hydra import compose, initialize_config_dir
    from omegaconf import OmegaConf

    from cerebellum_lab.config.renamed_keys import renamed_overrides
    from cerebellum_lab.config.schema import register_schemas
    from cerebellum_lab.control import load_plugins
    from cerebellum_lab.paths import CONFIG_DIR

    register_schemas()
    load_plugins()
    from cerebellum_lab.config.added_keys import check_added_keys
    from cerebellum_lab.jobs.job_checks import OPEN_MAPPINGS

    overrides = [f"experiment={SUITES[suite]}/{name}", "progress=false", *renamed_overrides(overrides)]
    with initialize_config_dir(str(CONFIG_DIR), version_base="1.3"):
        check_added_keys("config", overrides, open_mappings=OPEN_MAPPINGS)
        config = compose("config", overrides)
    return OmegaConf.to_container(config, resolve=True)  # type: ignore[return-value]


def run_one(name: str, overrides: list[str], out: str, suite: str = "paper") -> tuple[str, str, float]:
    """One experiment of ``suite`` in a worker process; returns (name, its folder, wall seconds)."""
    from cerebellum_lab.jobs.runner import run_experiment

    started = time.perf_counter()
    run_experiment(compose_experiment(name, overrides, suite), Path(out))
    return name, out, time.perf_counter() - started


def prepare_seed_dm(name: str, overrides: list[str], suite: str = "paper") -> None:
    """Train (or find) the DM once, so the parallel experiments do not all babble."""
    from cerebellum_lab.control.dm_controller import prepare_dm
    from cerebellum_lab.jobs.dm_babbling import babbling_context

    plain = compose_experiment(name, overrides, suite)
    prepare_dm(plain["controller"]["dm"], babbling_context(plain), progress=True)


def _base_seed(overrides: list[str]) -> tuple[int, list[str]]:
    """The ``seed=`` override (default 0) and the overrides without it."""
    from cerebellum_lab.errors import ConfigError

    seed, rest = 0, []
    for item in overrides:
        key, _, value = item.partition("=")
        if key.lstrip("+~") == "seed":
            text = value.strip()
            if not text.isdigit():  # a whole number ≥ 0, as validate_seed requires of the composed value
                raise ConfigError("seed", value, "must be an integer ≥ 0")
            seed = int(text)
        else:
            rest.append(item)
    return seed, rest


def usable_cores() -> int:
    """The cores this process may run on (its affinity, as a container or ``taskset`` limits it), else all."""
    affinity = getattr(os, "sched_getaffinity", None)  # not on macOS
    return len(affinity(0)) if affinity is not None else (os.cpu_count() or 1)


def default_jobs(n_runs: int, per_seed: int, cores: int) -> int:
    """How many experiments run at once: at least one per core, and at least a seed's experiments.

    One seed's three experiments take very different times (on 2 cores, 2026-12-24: radial 76 s, random
    reach 76 s, contour 23 s), so two at a time leave a core idle while the third runs alone (111 s wall);
    all three at once share the two cores to the end (104 s). Each runs its networks on one thread
    (``engine.cores=1``), so a third process time-shares a core and never spins waiting on another."""
    return max(1, min(n_runs, max(cores, per_seed)))


def planned_runs(args: Any) -> tuple[Path, list[int], list[tuple[str, int, list[str], Path]]]:
    """Every experiment and seed checked (overrides, values, the output folder) before anything runs or is
    written, each seed's DM prepared, the folder claimed: (folder, seeds, runs)."""
    from cerebellum_lab.errors import ConfigError
    from cerebellum_lab.jobs.runner import check_job
    from cerebellum_lab.runtime.run_folder import check_output_folder_free, claim_run_folder

    names = args.names
    for item in args.overrides:  # what this command decides itself
        key = item.partition("=")[0].lstrip("+~")
        if key in ("experiment", "job") or key.startswith(("hydra.", "hydra/")):
            raise ConfigError(key, item.partition("=")[2], "is chosen by cerebellum-lab-paper: use --only for "
                              "the experiments and --out for the folder")
    base, rest = _base_seed(args.overrides)
    chosen = any(item.partition("=")[0].lstrip("+~") in ("engine", "engine.cores") for item in rest)
    if args.jobs > 1 and len(names) * args.seeds > 1 and not chosen:
        # parallel experiments share the cores: a threaded network among them would wait on the others
        # at every step (cerebellum_lab.network.thread_policy); a user's engine.cores (or engine) is kept
        rest.append("engine.cores=1")
    seeds = [base + k for k in range(args.seeds)]
    for name in names:  # fail on a bad override or value before anything runs or is written
        for seed in seeds:
            plain = compose_experiment(name, [*rest, f"seed={seed}"], args.suite)
            check_job(plain)
            if not plain.get("log_mcap", True):
                raise ConfigError("log_mcap", "false", "the suite's report reads every run's log.mcap: keep "
                                  "log_mcap=true here (cerebellum-lab experiment=paper/... runs one without)")
    if args.out is not None:  # checked now, claimed once the DMs are ready
        check_output_folder_free(args.out)
    for seed in seeds:  # each seed has its own DM (the DM's babbling is seeded too)
        prepare_seed_dm(names[0], [*rest, f"seed={seed}"], args.suite)
    default = Path("runs") / SUITES[args.suite] / datetime.now().strftime("%Y-%m-%d_%H-%M-%S-%f")
    out = claim_run_folder(args.out or default, "--out", explicit=args.out is not None)
    runs = [(name, seed, [*rest, f"seed={seed}"],
             out / name if args.seeds == 1 else out / f"seed_{seed}" / name) for seed in seeds for name in names]
    return out, seeds, runs


class _PhasesOnTheBar(logging.Handler):
    """Shows, beside the suite's bar, the phase each running experiment is in, read from the workers'
    ``paper/<experiment>: <phase>`` lines: an experiment takes minutes, and a bar that only counts finished
    experiments would sit at 0/3 until the first one ends."""

    PHASE = re.compile(r"paper/(?P<experiment>[a-z_]+): (?P<phase>[\w/]+)$")

    def __init__(self, bar: Any) -> None:
        super().__init__()
        self.bar, self.current = bar, {}

    def emit(self, record: logging.LogRecord) -> None:
        match = self.PHASE.match(record.getMessage())
        if match:
            self.current[match["experiment"]] = match["phase"]
            self._show()

    def finished(self, experiment: str) -> None:
        self.current.pop(experiment, None)
        self._show()

    def _show(self) -> None:
        self.bar.set_postfix_str(", ".join(f"{k}: {v}" for k, v in sorted(self.current.items())), refresh=True)


@contextmanager
def phases_on_the_bar(bar: Any) -> Iterator[_PhasesOnTheBar]:
    handler = _PhasesOnTheBar(bar)
    logger = logging.getLogger("cerebellum_lab.jobs.paper")
    logger.addHandler(handler)
    try:
        yield handler
    finally:
        logger.removeHandler(handler)


def count_of(names: tuple[str, ...], seeds: list[int]) -> str:
    """"3 experiments", "1 experiment", "3 experiments x 5 seeds"."""
    text = f"{len(names)} experiment{'s' if len(names) != 1 else ''}"
    return text + (f" x {len(seeds)} seeds" if len(seeds) > 1 else "")


