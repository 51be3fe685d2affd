"""Analysis of recorded runs: paper-style figures (``figures``), read from runs on disk."""

from .figures import (
    COLOR_WITH_CB,
    COLOR_WITHOUT_CB,
    compare_reaches,
    distance_to_closed_polyline,
    first_order_filter,
    plot_contour,
    plot_error_over_time,
    plot_raster,
    plot_reaches,
    plot_run,
    plot_star,
    plot_star_series,
    spike_times_ms,
)

__all__ = [
    "COLOR_WITHOUT_CB",
    "COLOR_WITH_CB",
    "compare_reaches",
    "distance_to_closed_polyline",
    "first_order_filter",
    "plot_contour",
    "plot_error_over_time",
    "plot_raster",
    "plot_reaches",
    "plot_run",
    "plot_star",
    "plot_star_series",
    "spike_times_ms",
]
