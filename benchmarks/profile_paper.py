"""Where the paper suite's time goes: the paper experiments under cProfile, their time by part.

Runs ``experiment=paper/<name>`` for each experiment (default: all three, one after the other, in this
process, on one thread, figures and MCAP logs on as in ``cerebellum-lab-paper``) and sorts every
function's own time (cProfile's ``tottime``) into the parts of a run:

* ``network kernels``: ``Simulation.run`` (the Numba kernel runs inside it: cProfile does not see into
  it, so its time is the run call's own), ``apply_stdp``, the closed window's kernel;
* ``encode``: the input codes (``network/coding.py``, the DM's input and noise, the MF currents);
* ``controller Python``: the rest of ``control/`` (the Smith loop, decoding, the DM's and CB's glue);
* ``plant and camera``: ``robot/`` and Pinocchio;
* ``MCAP writing`` / ``MCAP reading``: the recorder, the reader (figures, DCN rasters) and their JSON;
* ``figures``: ``analysis/`` and matplotlib;
* ``compilation``: Numba and LLVM (the first call of each kernel);
* ``loop and other Python``: everything else (the closed loop, the task, metrics, numpy glue).

It prints one JSON line per experiment and one for the total (seconds and shares; cProfile's own
overhead inflates the Python parts, by roughly 1.3–2× on this machine, not the kernels), and the top
functions by own time with ``--top``. The wall time without the profiler is in each experiment's
``summary.json`` (``wall_time_s``) and in ``cerebellum-lab-paper``'s ``suite.json``.

    python benchmarks/profile_paper.py                      # ~10 min on this machine
    python benchmarks/profile_paper.py --only radial --top 25
"""

from __future__ import annotations

import os

os.environ.setdefault("NUMBA_NUM_THREADS", "1")  # before numba is imported: the suite's jobs run on 1 thread

import argparse  # noqa: E402
import cProfile  # noqa: E402
import json  # noqa: E402
import pstats  # noqa: E402
import sys  # noqa: E402
import tempfile  # noqa: E402
import time  # noqa: E402
from pathlib import Path  # noqa: E402

REPO = Path(__file__).resolve().parents[1]
if str(REPO) not in sys.path:
    sys.path.insert(0, str(REPO))

from cerebellum_lab.jobs.paper_config import EXPERIMENTS  # noqa: E402

PARTS = ("network kernels", "encode", "controller Python", "plant and camera", "MCAP writing", "MCAP reading",
         "figures", "compilation", "loop and other Python")

_KERNEL_FUNCTIONS = ("run", "apply_stdp", "_close_window_kernel", "run_kernel", "apply_kernel")
_ENCODE_FUNCTIONS = ("_fill_input", "_fill_conjunctive", "_set_mossy_fibres", "currents", "activation")


def part_of(filename: str, function: str) -> str:
    """The part of a run a function belongs to, from its file and name."""
    path = filename.replace("\\", "/")
    if path.endswith(("network/engine.py", "network/kernels.py")):
        return "network kernels" if function in _KERNEL_FUNCTIONS else "controller Python"
    if path.endswith(("network/coding.py", "control/differential_map.py", "control/cerebellum.py")) \
            and function in _ENCODE_FUNCTIONS:
        return "encode"
    if "/numba/" in path or "/llvmlite/" in path:
        return "compilation"
    if "/cerebellum_lab/recording/mcap_reader.py" in path or "/mcap/reader.py" in path \
            or "/mcap/stream_reader.py" in path or "/mcap/data_stream.py" in path or "json/decoder.py" in path:
        return "MCAP reading"
    if "/cerebellum_lab/recording/" in path or "/mcap/" in path or "json/encoder.py" in path \
            or "/protobuf/" in path:
        return "MCAP writing"
    if "/cerebellum_lab/analysis/" in path or "/matplotlib/" in path or "/PIL/" in path:
        return "figures"
    if "/cerebellum_lab/robot/" in path or "pinocchio" in path:
        return "plant and camera"
    if "/cerebellum_lab/control/" in path or "/cerebellum_lab/network/" in path:
        return "controller Python"
    return "loop and other Python"


def by_part(stats: pstats.Stats) -> dict[str, float]:
    """Seconds of own time per part."""
    totals = dict.fromkeys(PARTS, 0.0)
    for (filename, _line, function), row in stats.stats.items():  # type: ignore[attr-defined]
        totals[part_of(filename, function)] += row[2]  # tottime
    return totals


def profile_experiment(name: str, out: Path, overrides: list[str]) -> tuple[pstats.Stats, float]:
    from cerebellum_lab.jobs.paper_suite import compose_experiment
    from cerebellum_lab.jobs.runner import run_experiment

    config = compose_experiment(name, overrides)
    profiler = cProfile.Profile()
    started = time.perf_counter()
    profiler.enable()
    run_experiment(config, out)
    profiler.disable()
    return pstats.Stats(profiler), time.perf_counter() - started


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("overrides", nargs="*", help="Hydra overrides for every experiment (e.g. seed=1)")
    parser.add_argument("--only", choices=EXPERIMENTS, action="append", help="profile only these experiments")
    parser.add_argument("--top", type=int, default=0, help="also print the N functions with the most own time")
    args = parser.parse_args(argv)
    from cerebellum_lab.jobs.paper_suite import prepare_seed_dm

    names = tuple(args.only) if args.only else EXPERIMENTS
    prepare_seed_dm(names[0], list(args.overrides))  # trained or found in the cache before timing, as the suite does
    grand = dict.fromkeys(PARTS, 0.0)
    wall_total = 0.0
    merged: pstats.Stats | None = None
    with tempfile.TemporaryDirectory(prefix="profile_paper_") as tmp:
        for name in names:
            stats, wall = profile_experiment(name, Path(tmp) / name, [*args.overrides, "progress=false"])
            parts = by_part(stats)
            for key, value in parts.items():
                grand[key] += value
            wall_total += wall
            merged = stats if merged is None else (merged.add(stats) or merged)
            print(json.dumps({"figure": "paper_profile", "experiment": name, "wall_s_profiled": round(wall, 1),
                              "parts_s": {k: round(v, 1) for k, v in parts.items()},
                              "shares": {k: round(v / max(sum(parts.values()), 1e-9), 3) for k, v in parts.items()}}),
                  flush=True)
    print(json.dumps({"figure": "paper_profile", "experiment": "all", "wall_s_profiled": round(wall_total, 1),
                      "parts_s": {k: round(v, 1) for k, v in grand.items()},
                      "shares": {k: round(v / max(sum(grand.values()), 1e-9), 3) for k, v in grand.items()}}))
    if args.top and merged is not None:
        merged.sort_stats("tottime").print_stats(args.top)
    return 0


if __name__ == "__main__":
    sys.exit(main())
