"""``cerebellum-lab-aggregate SWEEP_DIR [--x KEY]``: statistics over the jobs of a finished ``-m`` sweep.

Reads every job's ``summary.json``, groups the jobs by their overrides less ``seed``, and writes
``aggregate.json`` into the sweep folder (n, mean, sd and 95 % t-interval of every metric per group, and
the paired differences trained − untrained and with − without CB). It prints one table row per group and,
with ``--x robot.camera.delay_periods``, draws the headline metric against that swept key, one line per
condition. Running it again replaces ``aggregate.json``: it is derived data. The same runs at the end
of a sweep as the Hydra callback ``AggregateCallback`` (``configs/experiment/study/delay.yaml``).

    cerebellum-lab-aggregate runs/multirun/2026-12-16_10-00-00-000000 --x robot.camera.delay_periods
"""

from __future__ import annotations

import sys
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

from cerebellum_lab.analysis.aggregate import _fmt, aggregate_sweep, study_table
from cerebellum_lab.errors import FileFormatError
from cerebellum_lab.guards.arguments import OneLineArgumentParser
from cerebellum_lab.guards.one_line import bad_input_exits
from cerebellum_lab.storage.file_checks import read_json

#: The headline metrics of a plain (not paper) sweep, in the order the table shows them.
HEADLINES = ("mean_max_deviation_mm", "max_error_mm", "success_rate", "mean_reach_time_s", "completion_time_s")


def plain_table(result: Mapping[str, Any]) -> str:
    """Markdown: one row per group, the headline metrics present (mean [95 % CI] over seeds)."""
    names = [m for m in HEADLINES if any(m in g["metrics"] for g in result["groups"])]
    head = "| overrides | seeds | " + " | ".join(names) + " |"
    rows = [head, "|" + "---|" * (len(names) + 2)]
    for group in result["groups"]:
        label = ", ".join(f"{k}={v}" for k, v in sorted(group["overrides"].items())) or "(none)"
        rows.append(f"| {label} | {group['n']} | " + " | ".join(_fmt(group["metrics"].get(m)) for m in names) + " |")
    return "\n".join(rows)


def _check_sweep(folder: Path) -> None:
    if not folder.is_dir():
        raise FileFormatError(folder, "not a folder (give a sweep folder, e.g. runs/multirun/<time>)")
    summaries = sorted(folder.glob("*/summary.json"))
    if not summaries:
        raise FileFormatError(folder, "holds no job with a summary.json (not a sweep folder, or no job finished)")
    for path in summaries:  # every summary must be a JSON object before any statistic is made
        if not isinstance(read_json(path, "summary"), dict):
            raise FileFormatError(path, "not a JSON object")


def main(argv: Sequence[str] | None = None) -> int:
    prog = "cerebellum-lab-aggregate"
    parser = OneLineArgumentParser(prog=prog, description=__doc__.splitlines()[0])
    parser.add_argument("sweep", type=Path, metavar="SWEEP_DIR", help="a -m sweep's folder")
    parser.add_argument("--x", default=None, metavar="KEY", help="a swept key to draw the metric against")
    args = parser.parse_args(argv)
    with bad_input_exits(prog):
        _check_sweep(args.sweep)
        path = aggregate_sweep(args.sweep, args.x)
    result = read_json(path)
    paper = any(k.startswith(("with_cb.", "without_cb.")) for g in result["groups"] for k in g["metrics"])
    print(study_table(result, args.x or "seed") if paper else plain_table(result))
    print(f"wrote {path}" + (f" and the figure for {args.x}" if args.x else ""))
    return 0


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
