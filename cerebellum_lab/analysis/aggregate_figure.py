"""The figure of an aggregated study: a task metric against one swept value, one line per condition.

One panel per combination of the other swept values (e.g. task × speed); in each, the mean over
seeds and its 95 % t-interval for every condition the summaries hold: the DM alone, the untrained
and the trained-then-frozen cerebellum (held-out targets), the cerebellum learning online, and the
classical baselines (the ideal Jacobian without a predictor, the Smith predictor on the true model).
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
from matplotlib.figure import Figure

from cerebellum_lab.analysis.categories import CONTROLS

#: (metric prefix, label, colour) of each condition, in drawing order.
CONDITIONS = (
    ("without_cb", "DM alone", "tab:red"),
    ("untrained_cb", "untrained CB (held-out)", "tab:blue"),
    ("trained_cb", "trained CB, frozen (held-out)", "tab:purple"),
    ("with_cb", "CB learning online", "tab:green"),
    ("without_cb_held_out", "DM alone (held-out)", "tab:orange"),
    ("babbled_cb", "babbled CB, before the task (held-out)", "tab:cyan"),
    ("baselines.jacobian", "ideal Jacobian, no predictor", "0.4"),
    ("baselines.smith", "Smith predictor, true model", "k"),
    ("baselines.exact_cb", "the DM with an exact forward model", "0.6"),
)
#: The saved figure's resolution (a sweep's figure has many panels: a smaller file than the runs' 150).
DPI = 120
#: The headline metric of a task: reaching deviation or contour error.
METRICS = ("mean_max_deviation_mm", "max_error_mm")


def _metric(group: dict[str, Any]) -> str:
    for name in METRICS:
        if any(key.endswith("." + name) for key in group["metrics"]):
            return name
    return METRICS[0]


def plot_conditions_against(result: dict[str, Any], x_key: str, path: Path | None = None) -> Figure:
    """Draw ``result`` (``aggregate.aggregate``'s output) against the override ``x_key``."""
    panels: dict[tuple[tuple[str, str], ...], list[dict[str, Any]]] = {}
    for group in result["groups"]:
        if x_key not in group["overrides"]:
            continue
        rest = tuple(sorted((k, v) for k, v in group["overrides"].items() if k != x_key))
        panels.setdefault(rest, []).append(group)
    # a panel is named by the values that tell it from the others (and the task, always)
    varying = {k for rest in panels for k, v in rest if any(dict(o).get(k) != v for o in panels)} | {"task"}
    n = max(1, len(panels))
    cols = min(3, n)
    rows = int(np.ceil(n / cols))
    fig = Figure(figsize=(5.0 * cols, 3.8 * rows), layout="constrained")
    axes = fig.subplots(rows, cols, squeeze=False).ravel()
    for ax, (rest, groups) in zip(axes, sorted(panels.items()), strict=False):
        try:
            groups = sorted(groups, key=lambda g: float(g["overrides"][x_key]))
            xs = np.array([float(g["overrides"][x_key]) for g in groups])
            categorical = False
        except ValueError:  # a swept value that is not a number: categories, the control first
            groups = sorted(groups, key=lambda g: (str(g["overrides"][x_key]) not in CONTROLS,
                                                   str(g["overrides"][x_key])))
            xs = np.arange(len(groups), dtype=float)
            ax.set_xticks(xs, [str(g["overrides"][x_key]) for g in groups])
            categorical = True
        metric = _metric(groups[0])
        drawn = [c for c in CONDITIONS if any((g["metrics"].get(f"{c[0]}.{metric}") or {}).get("mean") is not None
                                              for g in groups)]
        for k, (prefix, label, colour) in enumerate(drawn):
            stats = [g["metrics"].get(f"{prefix}.{metric}") for g in groups]
            mean = np.array([s["mean"] if s and s["mean"] is not None else np.nan for s in stats])
            lo = np.array([s["ci95"][0] if s and s.get("ci95") else np.nan for s in stats])
            hi = np.array([s["ci95"][1] if s and s.get("ci95") else np.nan for s in stats])
            if categorical:  # points with their intervals side by side; a line would join unordered categories
                x = xs + (k - (len(drawn) - 1) / 2) * 0.8 / max(1, len(drawn))
                below, above = mean - np.maximum(lo, 0.0), hi - mean
                ax.errorbar(x, mean, yerr=np.nan_to_num(np.vstack([below, above])), fmt="o", color=colour,
                            label=label, ms=4, capsize=2, lw=1)
            else:
                ax.plot(xs, mean, "o-", color=colour, label=label, lw=1.5, ms=4)
                ax.fill_between(xs, np.maximum(lo, 0.0), hi, color=colour, alpha=0.15, lw=0)  # ≥ 0: a distance
        ax.set_xlabel(x_key)
        ax.set_ylabel(metric.replace("_", " "))
        ax.set_title(", ".join(f"{k}={v}" for k, v in rest if k in varying) or "all jobs", fontsize=9)
        ax.grid(alpha=0.3)
    for ax in axes[len(panels):]:
        ax.set_visible(False)
    if panels and axes[0].get_legend_handles_labels()[0]:  # a sweep of metrics no condition names: none
        axes[0].legend(fontsize=7)
    fig.suptitle("mean and 95 % CI over seeds")
    if path is not None:
        fig.savefig(path, dpi=DPI)
    return fig
