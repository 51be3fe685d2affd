"""A run's figure, drawn by the job that made the run (the closed loop draws nothing: it knows no figures).

The servo job draws one for its run, a paper experiment one per phase (``figures``); both from the path the
loop kept in memory, so a run's figure needs no log read back, or none written (``log_mcap=false``).
"""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from cerebellum_lab.closed_loop.results import LoopResult


def draw_run_figure(plain: dict[str, Any], out: Path, result: LoopResult, figures: bool | None = None) -> None:
    """The task's figure of ``result`` into ``out`` when ``figures`` (None: the config's ``figures``) says so."""
    if plain.get("figures", False) if figures is None else figures:
        from cerebellum_lab.analysis.figures import plot_run

        plot_run(out, logged_path(result))  # the path in memory: the log need not be read back (3 s in radial)


def logged_path(result: LoopResult) -> dict[str, dict[str, Any]]:
    """The fields of the marker's true path that the run figures read (``/ee/true``: ``t`` s, ``xy`` plane m),
    as :func:`~cerebellum_lab.recording.read_run` gives them from ``log.mcap`` up to its nanosecond times (the
    loop logs the samples it keeps): a run's figure drawn without reading its log back, or without one
    (``log_mcap=false``). The PNG is the same, byte for byte, as the one drawn from the log."""
    if result.x_true.shape[1] == 3:  # a spatial arm's task space is the world: the log's xyz
        return {"/ee/true": {"t": result.t, "xyz": result.x_true}}
    return {"/ee/true": {"t": result.t, "xy": result.x_true}}
