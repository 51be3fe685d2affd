"""What a paper experiment measures from its phases: the conditions' task metrics, the reductions, the learning
effect (trained against untrained, and against the exact forward model), the cerebellum's prediction error per
training cycle, and the DCN rasters at the beginning and the end of training."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from cerebellum_lab.closed_loop.task_registry import task_family
from cerebellum_lab.jobs.forward_probe import probe_cerebellum
from cerebellum_lab.storage import run_dir as rd

REACHING_KEYS = ("mean_max_deviation_mm", "std_max_deviation_mm", "mean_reach_time_s", "success_rate")
CONTOUR_KEYS = ("max_error_mm", "max_error_raw_mm", "mean_error_mm", "completion_time_s", "skipped_points")


def phase_metrics(summary: dict[str, Any], reaches: list[dict[str, Any]] | None = None) -> dict[str, Any]:
    """The task metrics of a phase (of a subset of its reaches, when given)."""
    if task_family(summary["task"]) == "contour":
        return {k: summary.get(k) for k in CONTOUR_KEYS}
    reaches = summary["reaches"] if reaches is None else reaches
    deviation = [r["max_deviation_mm"] for r in reaches]
    times = [r["reach_time_s"] for r in reaches]
    return {
        "n_reaches": len(reaches),
        "mean_max_deviation_mm": float(np.mean(deviation)),
        "std_max_deviation_mm": float(np.std(deviation)),
        "mean_reach_time_s": float(np.mean(times)),
        "std_reach_time_s": float(np.std(times)),
        "success_rate": float(np.mean([r["reached"] for r in reaches])),
    }


def reductions(without: list[dict[str, Any]], with_: list[dict[str, Any]]) -> dict[str, Any]:
    """Per-reach reductions of the maximum deviation, and of the mean reaching time.

    Reaches are paired by target (radial: the same target; random: the same plan, so the same order).
    """
    before = {tuple(np.round(r["target"], 6)): r for r in without}
    pairs = [(before[tuple(np.round(r["target"], 6))], r) for r in with_ if tuple(np.round(r["target"], 6)) in before]
    if not pairs:
        return {}
    dev = np.array([100.0 * (a["max_deviation_mm"] - b["max_deviation_mm"]) / a["max_deviation_mm"]
                    for a, b in pairs if a["max_deviation_mm"] > 0])
    t_without = float(np.mean([a["reach_time_s"] for a, _ in pairs]))
    t_with = float(np.mean([b["reach_time_s"] for _, b in pairs]))
    return {
        "paired_reaches": len(pairs),
        "max_deviation_reduction_pct": float(dev.mean()) if dev.size else None,
        "max_deviation_reduction_sd_pct": float(dev.std()) if dev.size else None,
        "reach_time_reduction_pct": percent(t_without - t_with, t_without),
        # the paper's radial "120 %" cannot be a fraction of the time without the CB; the same change
        # relative to the time with the CB is given for comparison
        "reach_time_reduction_relative_to_with_cb_pct": percent(t_without - t_with, t_with),
    }


def percent(change: float | None, reference: float | None) -> float | None:
    """100 · change / reference, or None where it is undefined (a zero or missing reference)."""
    if change is None or not reference:
        return None
    return 100.0 * change / reference


def true_prediction_error(result: Any) -> np.ndarray:
    """[K, 1 + m] rows (t, |ẋ_cereb − ẋ_true| per task axis: x, y, and z on a spatial arm): the prediction (the
    controller's ``prediction`` signal of the run) against the true motion of its period.

    An analysis quantity the controller never sees: ẋ_true = (x(k+1) − x(k))/Δt from the plant's true
    path, free of the camera noise that e_pred carries (≈ 2.5 mm/s per reading), so it shows what
    the cerebellum has learnt.
    """
    predictions = result.signals["prediction"]
    index = {round(float(t), 6): k for k, t in enumerate(result.t)}
    rows = []
    for t, *predicted in predictions:
        k = index.get(round(t, 6))
        if k is None or k + 1 >= len(result.t) or abs(result.t[k + 1] - t - result.dt) > 1e-9:
            continue  # the last period of a goal (no next true position before a repositioning)
        true = (result.x_true[k + 1] - result.x_true[k]) / result.dt
        rows.append((t, *np.abs(np.asarray(predicted) - true)))
    return np.array(rows, dtype=float).reshape(-1, 1 + result.x_true.shape[1])


def probe_with(cb: Any, weights: np.ndarray, probe_set: Any) -> dict[str, list[float]]:
    """The probe of ``cb`` with ``weights`` (its weight state), its own weights put back bit for bit after."""
    own = cb.weight_state()
    cb.load_weight_state(weights)
    try:
        return probe_cerebellum(cb, probe_set)
    finally:
        cb.load_weight_state(own)


def e_pred_cycles(result: Any, delay: int, summary: dict[str, Any], cycle_offset: int, per: str,
                  true_error: np.ndarray | None = None) -> list[dict[str, Any]]:
    """Mean |e_pred| (mm/s) per training cycle of one phase, from the controller's ``e_pred`` signal of the
    phase's run (``result``), and the mean error of the prediction against the true motion in the same cycle.

    An e_pred logged at t measures the motion of the period τ = D + 1 periods earlier (``delay`` = D), so it is
    credited to the cycle that motion belongs to; cycles are half-open [t_start, t_end).
    """
    log = np.array(result.signals["e_pred"], dtype=float)
    log = log.reshape(-1, log.shape[1] if log.ndim == 2 else 3)  # t, then one column per task axis
    if len(log):
        log[:, 0] -= (delay + 1) * result.dt
    if task_family(summary["task"]) == "contour" or per == "phase":
        spans = [(0.0, float("inf"), {})]
    else:
        spans = [(r["t_start"], r["t_end"], {"target_index": r.get("target_index"), "repetition": r.get("repetition")})
                 for r in summary["reaches"]]
    cycles = []
    for t0, t1, extra in spans:
        inside = log[(log[:, 0] >= t0) & (log[:, 0] < t1)]
        if not len(inside):
            continue
        mean_abs = np.abs(inside[:, 1:]).mean(axis=0) * 1000.0
        cycle = {"cycle": cycle_offset + len(cycles), "e_pred_mm_s": mean_abs.tolist(),
                 "e_pred_norm_mm_s": float(np.linalg.norm(mean_abs)),
                 **{k: v for k, v in extra.items() if v is not None}}
        if true_error is not None and len(true_error):
            true_inside = true_error[(true_error[:, 0] >= t0) & (true_error[:, 0] < t1)]
            if len(true_inside):
                cycle["prediction_error_true_mm_s"] = (true_inside[:, 1:].mean(axis=0) * 1000.0).tolist()
        cycles.append(cycle)
    return cycles


def learning_trace(true_error: np.ndarray, window: int = 25, limit: int = 1500) -> dict[str, Any]:
    """A moving average (``window`` periods) of the true prediction error over the first ``limit``
    periods of training: learning is fast, so this shows what per-cycle means hide.  Named columns
    (``t_s``, ``e_x_mm_s``, ``e_y_mm_s``, and ``e_z_mm_s`` on a spatial arm), at most ~300 points."""
    axes = "xyz"[: max(2, true_error.shape[1] - 1)] if true_error.ndim == 2 else "xy"
    trace: dict[str, Any] = {"t_s": [], **{f"e_{a}_mm_s": [] for a in axes}, "window_periods": window}
    if not len(true_error):
        return trace
    head = true_error[:limit]
    kernel = np.ones(window) / window
    t = head[window - 1:, 0]
    keep = slice(0, len(t), max(1, len(t) // 300))
    trace["t_s"] = [float(v) for v in t[keep]]
    for j, axis in enumerate(axes, start=1):
        trace[f"e_{axis}_mm_s"] = [float(v) * 1000.0 for v in np.convolve(head[:, j], kernel, mode="valid")[keep]]
    return trace


def over_exact(trained: dict[str, Any], exact: dict[str, Any], task: str) -> dict[str, float | None]:
    """trained_cb / the exact_cb baseline of the task's headline metric: 1 is a perfect forward model's."""
    contour = task_family(task) == "contour"
    key = "max_error_mm" if contour else "mean_max_deviation_mm"
    a, b = exact.get(key), trained.get(key)
    ratio = float(b) / float(a) if a not in (None, 0) and b is not None else None
    return {("max_error" if contour else "mean_max_deviation") + "_over_exact": ratio}


def learning_effect(untrained: dict[str, Any], trained: dict[str, Any], task: str,
                     untrained_reaches: list[dict[str, Any]] | None = None,
                     trained_reaches: list[dict[str, Any]] | None = None) -> dict[str, Any]:
    """trained_cb / untrained_cb on the same held-out targets: the effect of the cerebellum's learning."""
    def ratio(key: str) -> float | None:
        a, b = untrained.get(key), trained.get(key)
        return float(b) / float(a) if a not in (None, 0) and b is not None else None

    if task_family(task) == "contour":
        return {"max_error_ratio": ratio("max_error_mm"), "completion_time_ratio": ratio("completion_time_s")}
    effect: dict[str, Any] = {"mean_max_deviation_ratio": ratio("mean_max_deviation_mm"),
                              "mean_reach_time_ratio": ratio("mean_reach_time_s")}
    if untrained_reaches and trained_reaches:
        effect["paired"] = reductions(untrained_reaches, trained_reaches)
    return effect


#: The headline ratio of ``learning_effect`` per task (trained_cb / untrained_cb of the task's main metric).
HEADLINE_RATIO = {"contour": "max_error_ratio", "radial": "mean_max_deviation_ratio",
                  "random": "mean_max_deviation_ratio"}


def learning_gain(summary: dict[str, Any]) -> float | None:
    """1 − trained_cb / untrained_cb of the task's headline metric on the held-out targets (the mean
    maximum deviation when reaching, the maximum error on the contour): positive when the cerebellum's
    learning helps, 0 when it changes nothing, negative when it harms. None where the ratio is undefined
    (an untrained metric of 0). The objective the Optuna sweeper maximises (study/tune_cb)."""
    headline = HEADLINE_RATIO.get(task_family(summary.get("task", "")) or "", "")
    ratio = (summary.get("learning_effect") or {}).get(headline)
    return None if ratio is None else 1.0 - float(ratio)


def _holds_window(log: dict[str, np.ndarray] | None, end: str, margin: float) -> bool:
    """Whether a read of a log's first (``end`` "start") or last window_s + ``margin`` seconds holds all of
    :func:`_dcn_rasters`' window: it has a spike, and the first (last) message with one is no more than
    ``margin`` from the log's end (its cut then ends inside what was read)."""
    if not log or not len(log["t"]) or not len(log["message"]):
        return False
    spiking = np.asarray(log["t"])[np.asarray(log["message"], dtype=int)]
    gap = spiking.min() - log["t"][0] if end == "start" else log["t"][-1] - spiking.max()
    return bool(gap <= margin)


def dcn_rasters(out: Path, first: Path, last: Path, window_s: float = 4.0, network: str = "cerebellum") -> str | None:
    """Save the DCN spikes of the first ``window_s`` of training (in ``first``) and of its last
    ``window_s`` (in ``last``) to dcn_rasters.npz: the paper's rasters "at the beginning and the end". The log
    names the topic after the cerebellum's network (``network``: ``cerebellum``, or ``cerebellum3d`` in 3-D)."""
    from cerebellum_lab.recording import read_run

    arrays: dict[str, np.ndarray] = {}
    topic = f"/{network}/dcn_spikes"
    margin = 1.0  # s read beyond the window, for the DCN's silent periods at the log's ends
    for name, folder in (("start", first), ("end", last)):
        # the cut below is measured from the first (last) message that holds spikes. Only the log's first
        # (last) window_s + margin seconds are read (the whole log took 7 s in radial); when the DCN were
        # silent for longer than the margin there, that read may miss some, and the whole log is read
        log = read_run(folder / rd.LOG, topics=(topic,), window=("first" if name == "start" else "last",
                                                               window_s + margin)).get(topic)
        if not _holds_window(log, name, margin):
            log = read_run(folder / rd.LOG, topics=(topic,)).get(topic)
        if not log or not len(log["t"]) or not len(log["message"]):  # no DCN spike in the whole log
            return None
        message_t = np.asarray(log["t"])[np.asarray(log["message"], dtype=int)]
        if name == "start":
            keep = message_t <= message_t.min() + window_s
        else:
            keep = message_t >= message_t.max() - window_s
        arrays[f"{name}_t_s"] = message_t[keep]
        # the network's absolute step: the window's first step + the step inside it (older logs: absolute, first 0)
        absolute = np.asarray(log["first_step"])[np.asarray(log["message"], dtype=int)] + np.asarray(log["steps"])
        arrays[f"{name}_step"] = absolute[keep].astype(np.int64)
        arrays[f"{name}_neuron"] = np.asarray(log["neurons"])[keep].astype(np.int32)
    rd.write_npz_atomic(out / "dcn_rasters.npz", arrays, compressed=True)
    return "dcn_rasters.npz"


def round_means(cycles: list[dict[str, Any]], rounds: int) -> list[dict[str, Any]]:
    """Radial: the mean |e_pred| over the reaches of each round."""
    out = []
    for k in range(rounds):
        inside = [c["e_pred_mm_s"] for c in cycles if c.get("repetition") == k]
        if inside:
            mean = np.mean(inside, axis=0)
            out.append({"round": k + 1, "e_pred_mm_s": mean.tolist(), "e_pred_norm_mm_s": float(np.linalg.norm(mean))})
    return out


