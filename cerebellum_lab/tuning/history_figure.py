"""The figure of an Optuna study: each trial's value in order, the best so far, and the failed trials.

Written by the sweeper (``cerebellum_lab.tuning.study``) into the sweep folder when a study ends, beside
``optimization_results.yaml``: whether the search still improves (a best-so-far line that keeps
stepping) or has settled, how noisy a trial's value is (the scatter of the points), and how many trials
the study lost.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import numpy as np
from matplotlib.figure import Figure
from matplotlib.ticker import MaxNLocator

#: The figure's file in the sweep folder.
STUDY_FIGURE = "optimization_history.png"


def plot_study(values: Sequence[float | None], objective: str, direction: str, path: Path | None = None,
               first_of_this_sweep: int = 0) -> Figure:
    """Draw trial ``k``'s value (None: failed, drawn as a cross on the axis) and the best so far.

    ``direction`` is ``maximize`` or ``minimize``; trials from ``first_of_this_sweep`` on ran in this sweep
    (a resumed study draws its earlier trials lighter)."""
    fig = Figure(figsize=(7.0, 4.0))
    ax = fig.add_subplot()
    numbers = np.arange(len(values))
    done = np.array([v is not None for v in values], bool)
    y = np.array([np.nan if v is None else float(v) for v in values])
    earlier = numbers < first_of_this_sweep
    for mask, colour, label in ((done & earlier, "0.6", "trial (an earlier sweep)"),
                                (done & ~earlier, "tab:blue", "trial")):
        if mask.any():
            ax.plot(numbers[mask], y[mask], "o", color=colour, label=label)
    if done.any():
        pick = np.fmax if direction == "maximize" else np.fmin
        best = pick.accumulate(np.where(done, y, -np.inf if direction == "maximize" else np.inf))
        ax.step(numbers[done.argmax():], best[done.argmax():], where="post", color="tab:green", label="best so far")
    if (~done).any():
        bottom = np.nanmin(y) if done.any() else 0.0
        ax.plot(numbers[~done], np.full((~done).sum(), bottom), "x", color="tab:red", label="failed")
    ax.set_xlabel("trial")
    ax.xaxis.set_major_locator(MaxNLocator(integer=True))  # trials are numbered: no tick at trial 0.5
    ax.set_ylabel(objective)
    ax.set_title(f"Optuna study: {objective} ({direction}), {int(done.sum())} of {len(values)} trials complete")
    ax.grid(alpha=0.3)
    ax.legend(loc="best", fontsize=8)
    fig.tight_layout()
    if path is not None:
        fig.savefig(path, dpi=120)
    return fig
