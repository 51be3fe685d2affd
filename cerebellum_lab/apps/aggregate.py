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

import math
import sys
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

from cerebellum_lab.analysis.aggregate import (
    METRIC_PARTS,
    _fmt,
    aggregate_sweep,
    job_overrides,
    metrics_of,
    missing_lines,
    study_table,
)
from cerebellum_lab.errors import ConfigError, FileFormatError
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


#: A job's files are derived data, read before any statistic: larger than this is not a job's file.
MAX_JOB_FILE_BYTES = 64 * 2**20


def _check_sweep(folder: Path) -> None:
    """Everything aggregate reads, checked before it reads it: each job's summary.json is a JSON object whose
    metrics are numbers, all of one kind of job, and its ``.hydra/overrides.yaml`` a list of ``key=value``
    strings (``aggregate.job_overrides``)."""
    if not folder.is_dir():
        raise FileFormatError(folder, "not a folder (give a sweep folder, e.g. runs/multirun/<time>)")
    summaries = sorted(folder.glob("*/summary.json"))
    if not summaries:
        raise FileFormatError(folder, "holds no job with a summary.json (not a sweep folder, or no job finished)")
    kinds: dict[str, Path] = {}
    any_metric = False
    for path in summaries:  # every summary must be a summary before any statistic is made
        if not path.is_file():  # a FIFO would block the read for ever, a folder cannot be read
            raise FileFormatError(path, "not a regular file (a job writes its summary.json as one)")
        if path.stat().st_size > MAX_JOB_FILE_BYTES:
            raise FileFormatError(path, f"{path.stat().st_size} bytes: larger than a job's summary can be "
                                        f"({MAX_JOB_FILE_BYTES} bytes at most)")
        summary = read_json(path, "summary")
        if not isinstance(summary, dict):
            raise FileFormatError(path, "not a JSON object")
        _check_metrics(path, summary)
        any_metric = any_metric or bool(metrics_of(summary))
        kinds.setdefault(_kind(summary), path)
        job_overrides(path.parent)
    if len(kinds) > 1:
        (a, first), (b, second) = list(kinds.items())[:2]
        raise FileFormatError(folder, f"mixes kinds of jobs ({first.parent.name} is a {a}, {second.parent.name} "
                                      f"a {b}); aggregate one sweep at a time")
    if not any_metric:
        raise FileFormatError(folder, "no job's summary.json holds a metric (the jobs of a sweep aggregate can "
                                      "average are servo runs, DM babbling and paper experiments)")


def _check_metrics(path: Path, summary: Mapping[str, Any]) -> None:
    """What aggregate averages must be numbers: every leaf of a paper summary's metric parts, a plain run's
    headline metrics. A string there (``"12.5"``) would be left out of the statistics without a word."""
    if not isinstance(summary.get("job", "servo"), str):
        raise FileFormatError(path, f"job is {summary.get('job')!r}; a job's summary names its job as text")
    def check(value: Any, name: str) -> None:
        if isinstance(value, Mapping):
            for key, item in value.items():
                check(item, f"{name}.{key}")
        elif isinstance(value, list):
            for item in value:
                check(item, name)
        elif isinstance(value, bool) and name.split(".")[-1] in METRIC_NAMES:
            raise FileFormatError(path, f"{name} is {value}; a metric is a number or null, not true or false")
        elif isinstance(value, (int, float)) and not isinstance(value, bool) and not _finite(value):
            raise FileFormatError(path, f"{name} is {str(value)[:60]}; a metric is a finite number or null")
        elif value is not None and not isinstance(value, (bool, int, float)):
            raise FileFormatError(path, f"{name} is {str(value)[:60]!r}; a metric is a number or null")
    if summary.get("job") == "paper":
        for part in METRIC_PARTS:
            if part in summary:
                check(summary[part], part)
    else:
        for name in HEADLINES:
            if name in summary:
                check(summary[name], name)


#: The metrics a job's summary reports (the headline and the paper's), which are numbers, never true/false.
METRIC_NAMES = ("mean_max_deviation_mm", "std_max_deviation_mm", "mean_reach_time_s", "success_rate", "max_error_mm",
                "max_error_raw_mm", "mean_error_mm", "completion_time_s", "skipped_points")


def _finite(value: int | float) -> bool:
    """Whether a JSON number is one a statistic can take (10⁴⁰⁰ and NaN are not)."""
    try:
        return math.isfinite(float(value))
    except OverflowError:
        return False


def _kind(summary: Mapping[str, Any]) -> str:
    """``paper experiment`` or ``<job> run``: what can be averaged with what."""
    return "paper experiment" if summary.get("job") == "paper" else f"{summary.get('job', 'servo')} run"


def _check_x(folder: Path, x: str | None) -> None:
    """``--x`` must be a key the sweep varied: another draws an empty figure."""
    if x is None:
        return
    values: dict[str, set[str | None]] = {}
    jobs = [job_overrides(path.parent) for path in folder.glob("*/summary.json")]
    for key in {k for job in jobs for k in job}:
        values[key] = {job.get(key) for job in jobs}
    varied = sorted(k for k, v in values.items() if len(v) > 1 and k != "seed")
    if x not in varied:
        raise ConfigError("--x", x, f"not a key this sweep varied; choose one of {varied or '(none)'}")


def main(argv: Sequence[str] | None = None) -> int:
    prog = "cerebellum-lab-aggregate"
    parser = OneLineArgumentParser(prog=prog, description=__doc__.splitlines()[0])
    parser.add_argument("sweep", type=Path, metavar="SWEEP_DIR", help="a -m sweep's folder")
    parser.add_argument("--x", default=None, metavar="KEY", help="a swept key to draw the metric against")
    args = parser.parse_args(argv)
    with bad_input_exits(prog):
        _check_sweep(args.sweep)
        _check_x(args.sweep, args.x)
        path = aggregate_sweep(args.sweep, args.x)
    result = read_json(path)
    for line in missing_lines(result):
        print(f"{prog}: warning: {line}", file=sys.stderr)
    paper = any(k.startswith(("with_cb.", "without_cb.")) for g in result["groups"] for k in g["metrics"])
    print(study_table(result, args.x) if paper else plain_table(result))
    figure = result.get("figure")
    print(f"wrote {path}" + (f" and {figure}" if figure else ""))
    return 0


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
