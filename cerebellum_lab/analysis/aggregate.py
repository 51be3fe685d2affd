"""Statistics over seeds: one module for ``cerebellum-lab-paper --seeds N`` and for Hydra sweeps.

A *record* is one job: its overrides (``{"robot.camera.delay_periods": "4", "seed": "1", ...}``) and its
``summary.json``. Records are grouped by their overrides less ``seed``; within a group every numeric
metric of the summary (flattened to dotted names: ``trained_cb.mean_max_deviation_mm``,
``forward_model.trained.r2.x``, ``learning_effect.max_error_ratio``) gets n, mean, sd and a 95 %
t-interval of the mean. Paired conditions (``trained_cb`` vs ``untrained_cb``, ``with_cb`` vs
``without_cb``) also get the per-seed difference with its own interval: the seeds are the pairs, so
the spread of the seeds cancels.

``aggregate_sweep(folder)`` reads every job folder below a Hydra sweep folder (``.hydra/overrides.yaml``
+ ``summary.json``) and writes ``aggregate.json`` into it, replacing an earlier one (it is derived
data). ``AggregateCallback`` does this at the end of a ``-m`` run.
"""

from __future__ import annotations

import json
import math
from collections.abc import Iterable, Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from cerebellum_lab.analysis.categories import CONTROLS
from cerebellum_lab.errors import FileFormatError

#: 97.5 % quantiles of Student's t (two-sided 95 %) for 1 … 30 degrees of freedom; beyond, the
#: Cornish–Fisher expansion about the normal's 1.96 (2.042 at 30, within 0.001 of the table).
_T975 = (12.706, 4.303, 3.182, 2.776, 2.571, 2.447, 2.365, 2.306, 2.262, 2.228, 2.201, 2.179, 2.160, 2.145,
         2.131, 2.120, 2.110, 2.101, 2.093, 2.086, 2.080, 2.074, 2.069, 2.064, 2.060, 2.056, 2.052, 2.048,
         2.045, 2.042)
#: (condition, baseline) pairs whose per-seed differences are reported.
PAIRS = (("trained_cb", "untrained_cb"), ("with_cb", "without_cb"), ("trained_cb", "without_cb_held_out"))
AXES = ("x", "y")
#: The names of a per-axis list's components by its length: the plane's (x, y), the spatial arm's (x, y, z).
AXES_BY_LENGTH = {2: AXES, 3: ("x", "y", "z")}


def t_quantile(df: int) -> float:
    if 1 <= df <= len(_T975):
        return _T975[df - 1]
    z = 1.959964
    return z + (z**3 + z) / (4 * df) + (5 * z**5 + 16 * z**3 + 3 * z) / (96 * df**2)


def describe(values: Sequence[float]) -> dict[str, Any]:
    """n, mean, sd (n − 1) and the 95 % t-interval of the mean (None where undefined)."""
    x = np.asarray([v for v in values if v is not None and math.isfinite(v)], float)
    if not x.size:
        return {"n": 0, "mean": None, "sd": None, "ci95": None}
    mean = float(x.mean())
    if x.size == 1:
        return {"n": 1, "mean": mean, "sd": None, "ci95": None}
    sd = float(x.std(ddof=1))
    half = t_quantile(x.size - 1) * sd / math.sqrt(x.size)
    return {"n": int(x.size), "mean": mean, "sd": sd, "ci95": [mean - half, mean + half]}


def flatten(summary: Mapping[str, Any], prefix: str = "") -> dict[str, float]:
    """Every number of a summary by dotted name; per-axis lists [x, y] become ``.x`` and ``.y`` (and [x, y, z] of a
    spatial arm's run ``.z`` too)."""
    out: dict[str, float] = {}
    for key, value in summary.items():
        name = f"{prefix}{key}"
        if isinstance(value, bool):  # a flag (interrupted, cerebellum), not a number to average
            continue
        if isinstance(value, (int, float)):
            out[name] = float(value)
        elif isinstance(value, Mapping):
            out.update(flatten(value, name + "."))
        elif (isinstance(value, list) and len(value) in AXES_BY_LENGTH
              and all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in value)):
            out.update({f"{name}.{axis}": float(v) for axis, v in zip(AXES_BY_LENGTH[len(value)], value, strict=True)})
    return out


#: Parts of a paper summary that are metrics (the rest is bookkeeping: phases, cycles, paths).
METRIC_PARTS = ("without_cb", "with_cb", "untrained_cb", "trained_cb", "without_cb_held_out", "babbled_cb",
                "reduction", "learning_effect", "forward_model", "parallel_fibres", "baselines")


def metrics_of(summary: Mapping[str, Any]) -> dict[str, float]:
    """The numeric metrics of one job's summary: a paper summary's parts, or a servo run's top level."""
    parts = {k: summary[k] for k in METRIC_PARTS if isinstance(summary.get(k), Mapping)}
    if not parts:
        return {k: v for k, v in flatten(summary).items() if not k.startswith(("reaches", "seed"))}
    metrics = flatten(parts)
    return {k: v for k, v in metrics.items() if ".settings." not in k}


def group_key(overrides: Mapping[str, str]) -> tuple[tuple[str, str], ...]:
    return tuple(sorted((k, str(v)) for k, v in overrides.items() if k not in ("seed", "+seed")))


def aggregate(records: Iterable[tuple[Mapping[str, str], Mapping[str, Any]]]) -> dict[str, Any]:
    """Group the records by overrides less seed; describe every metric and every paired difference."""
    groups: dict[tuple[tuple[str, str], ...], list[tuple[str, dict[str, float]]]] = {}
    for overrides, summary in records:
        seed = str(overrides.get("seed", summary.get("seed", "")))
        groups.setdefault(group_key(overrides), []).append((seed, metrics_of(summary)))
    out = []
    for key, members in sorted(groups.items()):
        names = sorted({name for _, m in members for name in m})
        metrics = {name: describe([m.get(name) for _, m in members]) for name in names}  # type: ignore[misc]
        paired: dict[str, Any] = {}
        for condition, baseline in PAIRS:
            for name in names:
                if not name.startswith(condition + "."):
                    continue
                other = baseline + name[len(condition):]
                diffs = [m[name] - m[other] for _, m in members if name in m and other in m]
                if diffs:
                    paired[f"{condition} - {baseline}{name[len(condition):]}"] = describe(diffs)
        out.append({"overrides": dict(key), "seeds": sorted(seed for seed, _ in members), "n": len(members),
                    "metrics": metrics, "paired": paired})
    return {"groups": out}


# --- sweep folders ---------------------------------------------------------------------------------------


#: A job's overrides file is a few lines; larger is not one (and is not read).
MAX_OVERRIDES_BYTES = 2**20


def job_overrides(job: Path) -> dict[str, str]:
    """A Hydra job's command-line overrides (``.hydra/overrides.yaml``), as key → value; none if the file is
    absent. Refused in one line (naming the file) unless it is a UTF-8 YAML list of ``key=value`` strings."""
    import yaml

    from cerebellum_lab.storage.file_checks import yaml_error_line

    path = job / ".hydra" / "overrides.yaml"
    if not path.exists() and not path.is_symlink():
        return {}
    if not path.is_file():  # a FIFO, a folder, a dangling link: not what Hydra writes
        raise FileFormatError(path, "not a regular file (Hydra writes a job's overrides as one)")
    if path.stat().st_size > MAX_OVERRIDES_BYTES:
        raise FileFormatError(path, f"{path.stat().st_size} bytes: not a job's overrides "
                                    f"(at most {MAX_OVERRIDES_BYTES})")
    try:
        items = yaml.safe_load(path.read_bytes().decode("utf-8"))
    except UnicodeDecodeError as error:
        raise FileFormatError(path, f"not UTF-8 text ({error.reason} at byte {error.start})") from None
    except yaml.YAMLError as error:
        raise FileFormatError(path, yaml_error_line(error, "overrides.yaml")) from None
    except RecursionError:
        raise FileFormatError(path, "nested too deeply to be a list of overrides") from None
    if items is None:
        return {}
    if not isinstance(items, list) or not all(isinstance(i, str) and "=" in i for i in items):
        raise FileFormatError(path, "not a list of key=value strings (Hydra writes the job's overrides so)")
    out = {}
    for item in items:
        key, _, value = item.partition("=")
        out[key.lstrip("+~")] = value
    return out


def expected_jobs(folder: Path) -> list[dict[str, str]] | None:
    """The jobs a basic-sweeper sweep launched, from its ``multirun.yaml`` (the command line's overrides over
    ``hydra.sweeper.params``, expanded as Hydra's BasicSweeper does); None where that cannot be known (no file,
    another sweeper such as Optuna's, whose trials are not a grid)."""
    import itertools

    import yaml
    from hydra.core.override_parser.overrides_parser import OverridesParser

    path = folder / "multirun.yaml"
    if not path.is_file() or path.stat().st_size > MAX_OVERRIDES_BYTES * 16:
        return None
    try:
        config = yaml.safe_load(path.read_text(encoding="utf-8")) or {}
        hydra = config["hydra"]
        if "BasicSweeper" not in str(hydra["sweeper"].get("_target_", "")):
            return None
        params = hydra["sweeper"].get("params") or {}
        given = [str(o) for o in hydra["overrides"]["task"]]
        keys_given = {o.partition("=")[0].lstrip("+~") for o in given}
        overrides = [f"{k}={v}" for k, v in params.items() if k not in keys_given] + given
        axes = []
        for override in OverridesParser.create().parse_overrides(overrides):
            key = override.get_key_element().lstrip("+~")
            values = (list(override.sweep_string_iterator()) if override.is_sweep_override()
                      else [override.get_value_element_as_str()])
            axes.append([(key, v) for v in values])
        return [dict(combination) for combination in itertools.product(*axes)]
    except Exception:  # noqa: BLE001 - a sweep folder aggregate cannot read the plan of still aggregates
        return None


def missing_jobs(folder: Path, finished: Sequence[Mapping[str, str]]) -> list[str] | None:
    """The planned jobs (``expected_jobs``) with no finished job of the same overrides, as ``k=v, …`` lines."""
    expected = expected_jobs(folder)
    if expected is None:
        return None
    def done(job: Mapping[str, str]) -> bool:
        return any(all(str(f.get(k)) == v for k, v in job.items()) for f in finished)
    return [", ".join(f"{k}={v}" for k, v in job.items()) for job in expected if not done(job)]


def missing_lines(result: Mapping[str, Any]) -> list[str]:
    """What aggregate.json says is missing, as warning lines (one per job, at most 10, then a count)."""
    missing = result.get("missing_jobs") or []
    if not missing:
        return []
    planned = result.get("planned_jobs")
    lines = [f"{len(missing)} of {planned} planned jobs have no summary.json (failed, killed or not yet run); "
             "the statistics are over the others:"]
    lines += [f"  missing: {job}" for job in missing[:10]]
    if len(missing) > 10:
        lines.append(f"  … and {len(missing) - 10} more (aggregate.json, missing_jobs)")
    return lines


def sweep_records(folder: Path) -> list[tuple[dict[str, str], dict[str, Any]]]:
    """(overrides, summary) of every finished job below ``folder`` (jobs without a summary are left out)."""
    records = []
    for summary_path in sorted(folder.glob("*/summary.json")):
        job = summary_path.parent
        records.append((job_overrides(job), json.loads(summary_path.read_text())))
    return records


def aggregate_sweep(folder: Path, figure_x: str | None = None) -> Path:
    """Write ``aggregate.json`` (and, with ``figure_x``, ``aggregate_<x>.png``) into a sweep folder."""
    from cerebellum_lab.storage.run_dir import write_text_atomic

    records = sweep_records(folder)
    result = aggregate(records)
    result["folder"] = str(folder)
    missing = missing_jobs(folder, [overrides for overrides, _ in records])
    if missing is not None:
        result["planned_jobs"], result["missing_jobs"] = len(missing) + len(records), missing
    figure = None
    if figure_x:
        name = figure_x.replace(".", "_").replace("/", "_")  # robot.camera.delay, controller/cb
        figure = folder / f"aggregate_{name}.png"
        result["figure"] = str(figure)
    path = folder / "aggregate.json"
    write_text_atomic(path, json.dumps(result, indent=2) + "\n")
    if figure is not None:
        from cerebellum_lab.analysis.aggregate_figure import plot_conditions_against

        plot_conditions_against(result, str(figure_x), figure)
    return path


# --- paper runs over seeds ------------------------------------------------------------------------------

#: The rows of the seed table: (label, metric name; {metric} = the task's headline metric).
_SEED_ROWS = (
    ("DM alone", "without_cb.{metric}"),
    ("DM + CB, learning online", "with_cb.{metric}"),
    ("untrained CB, held-out", "untrained_cb.{metric}"),
    ("trained CB (frozen), held-out", "trained_cb.{metric}"),
    ("DM alone, held-out", "without_cb_held_out.{metric}"),
    ("trained / untrained", "learning_effect.{ratio}"),
    ("trained − untrained (paired)", "trained_cb - untrained_cb.{metric}"),
    ("trained − DM alone, held-out (paired)", "trained_cb - without_cb_held_out.{metric}"),
    ("probe R² x, trained", "forward_model.trained.r2.x"),
    ("probe R² y, trained", "forward_model.trained.r2.y"),
    ("probe slope x, trained", "forward_model.trained.slope.x"),
    ("probe slope y, trained", "forward_model.trained.slope.y"),
    ("probe R² x / y, ẋ = ẋ_ref", "forward_model.reference_only.r2.{axis}"),
)


def _fmt(stats: Mapping[str, Any] | None, digits: int = 2) -> str:
    if not stats or stats.get("mean") is None:
        return "–"
    text = f"{stats['mean']:.{digits}f}"
    if stats.get("ci95"):
        lo, hi = stats["ci95"]
        text += f" [{lo:.{digits}f}, {hi:.{digits}f}]"
    return text.replace("-", "−")


def seed_table(result: Mapping[str, Any]) -> str:
    """A markdown table per experiment: mean [95 % CI] over seeds of the headline numbers."""
    lines = []
    for group in result["groups"]:
        experiment = group["overrides"].get("experiment", "?")
        contour = any(k.endswith(".max_error_mm") for k in group["metrics"])
        metric, ratio = ("max_error_mm", "max_error_ratio") if contour else ("mean_max_deviation_mm",
                                                                              "mean_max_deviation_ratio")
        unit = "max contour error [mm]" if contour else "mean max deviation [mm]"
        lines += [f"{experiment} (n = {group['n']} seeds: {', '.join(group['seeds'])})", "",
                  f"| quantity | {unit}: mean [95 % CI] |", "|---|---|"]
        for label, name in _SEED_ROWS:
            if "{axis}" in name:
                axes = AXES_BY_LENGTH[3] if any(k.endswith(".z") for k in group["metrics"]) else AXES
                cells = [_fmt(group["metrics"].get(name.format(axis=a))) for a in axes]
                lines.append(f"| {label} | {' / '.join(cells)} |")
                continue
            key = name.format(metric=metric, ratio=ratio)
            stats = group["paired"].get(key) if " - " in key else group["metrics"].get(key)
            lines.append(f"| {label} | {_fmt(stats)} |")
        lines.append("")
    return "\n".join(lines)


#: The conditions of a study table, in its column order: (metric prefix, column head).
STUDY_COLUMNS = (("without_cb", "DM alone"), ("untrained_cb", "untrained CB"), ("trained_cb", "trained CB"),
                 ("with_cb", "CB online"), ("baselines.jacobian", "Jacobian"),
                 ("baselines.smith", "Smith (true model)"), ("baselines.exact_cb", "exact forward model"),
                 ("without_cb_held_out", "DM alone, held-out"))


def study_table(result: Mapping[str, Any], x_key: str | None = None) -> str:
    """Markdown: one row per combination of the swept keys, one column per key that differs between rows
    (``x_key`` first), the task metric of every condition (mean [95 % CI] over seeds) and trained /
    untrained. The overrides every row shares are one line above the table, not a column."""
    groups = list(result["groups"])
    keys = sorted({k for g in groups for k in g["overrides"] if k != "experiment"})
    varying = [k for k in keys if len({str(g["overrides"].get(k, "")) for g in groups}) > 1]
    if x_key in keys and x_key not in varying:
        varying.append(x_key)  # asked for: shown even when one value
    columns = ([x_key] if x_key in varying else []) + [k for k in varying if k != x_key]
    shared = [f"{k}={groups[0]['overrides'][k]}" for k in keys if k not in varying and k in groups[0]["overrides"]]

    def order(group: Mapping[str, Any]) -> tuple[Any, ...]:
        def value(key: str) -> tuple[int, float, str]:  # numbers by value, words alphabetically, a control first
            text = str(group["overrides"].get(key, ""))
            try:
                return 1, float(text), ""
            except ValueError:
                return int(text not in CONTROLS), 0.0, text
        # rows that share the other keys together, the x key ascending within them
        return tuple(value(k) for k in ([*columns[1:], *columns[:1]] if x_key in columns else columns))

    # trained / exact (the exact_cb baseline: a perfect forward model in the same loop), where a row has it
    over_exact = any(k.endswith("_over_exact") and k.startswith("learning_effect.")
                     for g in groups for k in g["metrics"])
    rows = []
    for group in sorted(groups, key=order):
        contour = any(k.endswith(".max_error_mm") for k in group["metrics"])
        metric, ratio = ("max_error_mm", "max_error_ratio") if contour else ("mean_max_deviation_mm",
                                                                              "mean_max_deviation_ratio")
        cells = [_fmt(group["metrics"].get(f"{prefix}.{metric}"), 1) for prefix, _ in STUDY_COLUMNS]
        cells.append(_fmt(group["metrics"].get("learning_effect." + ratio)))
        if over_exact:
            cells.append(_fmt(group["metrics"].get(f"learning_effect.{metric.removesuffix('_mm')}_over_exact")))
        swept = [str(group["overrides"].get(k, "")) for k in columns]
        rows.append("| " + " | ".join([*swept, str(group["n"]), *cells]) + " |")
    ratios = ["trained / untrained", *(["trained / exact"] if over_exact else [])]
    head = "| " + " | ".join([*columns, "seeds", *(h for _, h in STUDY_COLUMNS), *ratios]) + " |"
    table = [head, "|" + "---|" * (len(columns) + len(STUDY_COLUMNS) + 1 + len(ratios)), *rows]
    return "\n".join(([f"every row: {', '.join(shared)}", ""] if shared else []) + table)


def write_seed_aggregate(out: Path, runs: Sequence[tuple[str, int, Path]]) -> str:
    """aggregate.json and seeds.md for paper runs (experiment, seed, folder); returns the table."""
    from cerebellum_lab.storage.run_dir import write_text_atomic

    records = [({"experiment": name, "seed": str(seed)}, json.loads((folder / "summary.json").read_text()))
               for name, seed, folder in runs]
    result = aggregate(records)
    write_text_atomic(out / "aggregate.json", json.dumps(result, indent=2) + "\n")
    table = seed_table(result)
    write_text_atomic(out / "seeds.md", "# Paper experiments over seeds\n\n" + table + "\n")
    return table


try:  # the callback needs Hydra; the statistics above do not
    from hydra.experimental.callback import Callback as _HydraCallback
except ImportError:  # pragma: no cover
    _HydraCallback = object  # type: ignore[assignment,misc]


class AggregateCallback(_HydraCallback):  # type: ignore[misc,valid-type]
    """``hydra.callbacks``: aggregate a ``-m`` sweep into its folder when the sweep ends."""

    def __init__(self, figure_x: str | None = None) -> None:
        self.figure_x = figure_x

    def on_multirun_end(self, config: Any, **kwargs: Any) -> None:
        folder = Path(str(config.hydra.sweep.dir))
        path = aggregate_sweep(folder, self.figure_x)
        print(f"aggregate: {path}")


__all__ = ["AggregateCallback", "aggregate", "aggregate_sweep", "describe", "expected_jobs", "flatten",
           "job_overrides", "metrics_of", "missing_jobs", "missing_lines", "seed_table", "study_table",
           "sweep_records", "t_quantile", "write_seed_aggregate"]
