"""The paper's three experiments, each with and without the cerebellum on the same targets and seed.

``job: paper`` with ``paper.experiment`` one of:

- ``random_reach`` — random target reaching. The DM alone reaches the random targets
  (``without_cb/``); then DM + CB repeats the same reaches, learning, for at least
  ``paper.training_iterations`` iterations (the paper: "after ca. 10000 training iterations") in
  ``training/epoch_NN/``; then the same reaches once more with the trained CB (``with_cb/``).
- ``radial`` — the 8-target star. The DM alone reaches each target once (``without_cb/``); DM + CB
  reaches every target ``paper.rounds`` times in rounds (``with_cb/``, learning throughout); the
  snapshots are the DM alone (0) and the k-th repetition with the CB (the paper's 0, 4 and 8).
  ``with_cb`` reports the last round.
- ``contour`` — the ∞ contour. The DM alone follows it once; DM + CB follows it
  ``paper.training_laps`` times learning (``training/lap_NN/``), then once more (``with_cb/``).

The cerebellum learns online in every DM + CB phase, as in the paper's closed loop. Two more
conditions decide whether its *learning* is what helps, both on held-out targets it never trained on
(``paper.held_out``: the radial star rotated by 22.5°, a fresh draw of random targets, the ∞
traversed the other way round):

- ``untrained_cb/``: the same Smith loop with a cerebellum that never learned (a fresh network of the
  same seed, learning off): neutral, its predictions near zero;
- ``trained_cb/``: the cerebellum as ``with_cb`` left it, frozen (learning off);
- ``without_cb_held_out/``: the DM alone on the same held-out targets.

The three are paired: each is built afresh from the seed, so they share every random stream (the DM's
noise, the camera's noise, the target order, the networks' initial states), and ``trained_cb`` then takes
the weights training left. ``untrained_cb`` and ``trained_cb`` differ in the cerebellum's weights alone: where
no weight changed (``lesion=io``, ``lesion=pf_plasticity``) they are the same run, to the last digit.

The forward-model probe (``cerebellum_lab.jobs.forward_probe``) asks the untrained and the
trained cerebellum for the motion of held-out commands, against the truth J(θ)·θ̇ and the trivial
predictor ẋ = ẋ_ref. ``summary.json`` holds the four conditions' task metrics (same flat keys), the
reductions, ``learning_effect`` (trained vs untrained), ``forward_model``, ``parallel_fibres`` (dead,
saturated fractions), ``e_pred_per_cycle`` (mean |e_pred| per training cycle: per reach, per round or
per lap) and where the DCN rasters at the beginning and the end of training are (``dcn_rasters.npz``).
"""

from __future__ import annotations

import copy
import logging
import time
from pathlib import Path
from typing import Any

import numpy as np

from cerebellum_lab.closed_loop.phase import run_phase
from cerebellum_lab.closed_loop.summary import lesion_label
from cerebellum_lab.control.cb_controller import ExactForwardModel
from cerebellum_lab.errors import ConfigError
from cerebellum_lab.guards.interrupt import RunInterruptedError
from cerebellum_lab.jobs.forward_probe import (
    ProbeSettings,
    draw_probe,
    probe_cerebellum,
    probe_reference_only,
    probe_region,
)
from cerebellum_lab.jobs.preparation import prepared_run
from cerebellum_lab.jobs.run_figure import draw_run_figure
from cerebellum_lab.storage import run_dir as rd

log = logging.getLogger(__name__)

EXPERIMENTS = ("random_reach", "radial", "contour")
#: The conditions every paper experiment reports, each with the same flat metric keys.
CONDITIONS = ("without_cb", "with_cb", "untrained_cb", "trained_cb", "without_cb_held_out")
REACHING_KEYS = ("mean_max_deviation_mm", "std_max_deviation_mm", "mean_reach_time_s", "success_rate")
CONTOUR_KEYS = ("max_error_mm", "max_error_raw_mm", "mean_error_mm", "completion_time_s", "skipped_points")

#: The paper's figures, for the report (as printed; the radial reaching time reads "ca. 120 %").
PAPER_RESULTS = {
    "random_reach": {"max_deviation_reduction_pct": 31.0, "max_deviation_reduction_sd_pct": 18.0,
                     "reach_time_reduction_pct": 75.0},
    "radial": {"max_deviation_reduction_pct": 55.0, "max_deviation_reduction_sd_pct": 35.0,
               "reach_time_reduction_pct": 120.0},
    "contour": {"max_error_mm": [8.0, 2.5], "completion_time_s": [46.0, 33.0]},
}


def _metrics(summary: dict[str, Any], reaches: list[dict[str, Any]] | None = None) -> dict[str, Any]:
    """The task metrics of a phase (of a subset of its reaches, when given)."""
    if summary["task"] == "contour":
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


def _reductions(without: list[dict[str, Any]], with_: list[dict[str, Any]]) -> dict[str, Any]:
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
        "reach_time_reduction_pct": _percent(t_without - t_with, t_without),
        # the paper's radial "120 %" cannot be a fraction of the time without the CB; the same change
        # relative to the time with the CB is given for comparison
        "reach_time_reduction_relative_to_with_cb_pct": _percent(t_without - t_with, t_with),
    }


def _percent(change: float | None, reference: float | None) -> float | None:
    """100 · change / reference, or None where it is undefined (a zero or missing reference)."""
    if change is None or not reference:
        return None
    return 100.0 * change / reference


def _true_prediction_error(controller: Any, result: Any) -> np.ndarray:
    """[K, 3] rows (t, |ẋ_cereb − ẋ_true| in x, y): the prediction against the true motion of its period.

    An analysis quantity the controller never sees: ẋ_true = (x(k+1) − x(k))/Δt from the plant's true
    path, free of the camera noise that e_pred carries (≈ 2.5 mm/s per reading), so it shows what
    the cerebellum has learnt.
    """
    predictions = np.array(controller.prediction_log_t, dtype=float).reshape(-1, 3)
    index = {round(float(t), 6): k for k, t in enumerate(result.t)}
    rows = []
    for t, px, py in predictions:
        k = index.get(round(t, 6))
        if k is None or k + 1 >= len(result.t) or abs(result.t[k + 1] - t - result.dt) > 1e-9:
            continue  # the last period of a goal (no next true position before a repositioning)
        true = (result.x_true[k + 1] - result.x_true[k]) / result.dt
        rows.append((t, abs(px - true[0]), abs(py - true[1])))
    return np.array(rows, dtype=float).reshape(-1, 3)


def _probe_with(cb: Any, weights: np.ndarray, probe_set: Any) -> dict[str, list[float]]:
    """The probe of ``cb`` with ``weights`` (its weight state), its own weights put back bit for bit after."""
    own = cb.weight_state()
    cb.load_weight_state(weights)
    try:
        return probe_cerebellum(cb, probe_set)
    finally:
        cb.load_weight_state(own)


def _e_pred_cycles(controller: Any, summary: dict[str, Any], cycle_offset: int, per: str,
                   true_error: np.ndarray | None = None) -> list[dict[str, Any]]:
    """Mean |e_pred| (mm/s) per training cycle of one phase, from the controller's log of the phase,
    and the mean error of the prediction against the true motion in the same cycle.

    An e_pred logged at t measures the motion of the period τ = D + 1 periods earlier, so it is
    credited to the cycle that motion belongs to; cycles are half-open [t_start, t_end).
    """
    log = np.array(controller.e_pred_log_t, dtype=float).reshape(-1, 3)
    if len(log):
        log[:, 0] -= (controller.delay + 1) * controller.dt
    if summary["task"] == "contour" or per == "phase":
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


def _learning_trace(true_error: np.ndarray, window: int = 25, limit: int = 1500) -> dict[str, Any]:
    """A moving average (``window`` periods) of the true prediction error over the first ``limit``
    periods of training: learning is fast, so this shows what per-cycle means hide.  Named columns
    (``t_s``, ``e_x_mm_s``, ``e_y_mm_s``), at most ~300 points."""
    trace: dict[str, Any] = {"t_s": [], "e_x_mm_s": [], "e_y_mm_s": [], "window_periods": window}
    if not len(true_error):
        return trace
    head = true_error[:limit]
    kernel = np.ones(window) / window
    smoothed = [np.convolve(head[:, j], kernel, mode="valid") for j in (1, 2)]
    t = head[window - 1:, 0]
    keep = slice(0, len(t), max(1, len(t) // 300))
    trace["t_s"] = [float(v) for v in t[keep]]
    trace["e_x_mm_s"], trace["e_y_mm_s"] = ([float(v) * 1000.0 for v in s[keep]] for s in smoothed)
    return trace


def _dm_only(plain: dict[str, Any]) -> dict[str, Any]:
    """The same run with the DM alone (the DM part of the dm_cb controller, same weights)."""
    config = copy.deepcopy(plain)
    config["controller"] = copy.deepcopy(plain["controller"]["dm"])
    return config


def _with_task(plain: dict[str, Any], **task: Any) -> dict[str, Any]:
    config = copy.deepcopy(plain)
    config["task"].update(task)
    return config


def _held_out(plain: dict[str, Any], paper: dict[str, Any], learning: bool) -> dict[str, Any]:
    """The held-out test: ``paper.held_out`` applied to the task (radial: one reach per target)."""
    config = _with_task(plain, **dict(paper["held_out"]))
    if plain["task"]["name"] == "radial":
        config["task"]["repetitions"] = 1
    config["controller"]["smith"]["learning"] = learning
    return config


def held_out_config(plain: dict[str, Any], paper: dict[str, Any]) -> dict[str, Any]:
    """The held-out test's config (frozen CB) of ``plain``."""
    return _held_out(plain, paper, learning=False)


#: Baselines a paper experiment can add on the held-out targets (``paper.baselines``): the ideal inverse
#: Jacobian without a predictor, the Smith predictor on the true model with the ideal Jacobian (the upper
#: bound of control), and ``exact_cb``: the experiment's DM and Smith loop with an exact forward model in the
#: cerebellum's place (control.cb_controller.ExactForwardModel), what a perfect cerebellum would give (the
#: ceiling of learning).
BASELINES = ("jacobian", "smith", "exact_cb")


def _baseline(plain: dict[str, Any], paper: dict[str, Any], name: str) -> dict[str, Any]:
    config = _held_out(plain, paper, learning=False)
    if name == "exact_cb":  # the dm_cb controller as held out; its cerebellum is replaced when it is built
        config["controller"]["cb"]["babbling"]["iterations"] = 0
        return config
    config["controller"] = {"name": name}
    if name == "smith":
        config["controller"]["delay_periods"] = int(plain["robot"]["camera"]["delay_periods"])
    return config


def _over_exact(trained: dict[str, Any], exact: dict[str, Any], task: str) -> dict[str, float | None]:
    """trained_cb / the exact_cb baseline of the task's headline metric: 1 is a perfect forward model's."""
    key = "max_error_mm" if task == "contour" else "mean_max_deviation_mm"
    a, b = exact.get(key), trained.get(key)
    ratio = float(b) / float(a) if a not in (None, 0) and b is not None else None
    return {("max_error" if task == "contour" else "mean_max_deviation") + "_over_exact": ratio}


def _learning_effect(untrained: dict[str, Any], trained: dict[str, Any], task: str,
                     untrained_reaches: list[dict[str, Any]] | None = None,
                     trained_reaches: list[dict[str, Any]] | None = None) -> dict[str, Any]:
    """trained_cb / untrained_cb on the same held-out targets: the effect of the cerebellum's learning."""
    def ratio(key: str) -> float | None:
        a, b = untrained.get(key), trained.get(key)
        return float(b) / float(a) if a not in (None, 0) and b is not None else None

    if task == "contour":
        return {"max_error_ratio": ratio("max_error_mm"), "completion_time_ratio": ratio("completion_time_s")}
    effect: dict[str, Any] = {"mean_max_deviation_ratio": ratio("mean_max_deviation_mm"),
                              "mean_reach_time_ratio": ratio("mean_reach_time_s")}
    if untrained_reaches and trained_reaches:
        effect["paired"] = _reductions(untrained_reaches, trained_reaches)
    return effect


#: The headline ratio of ``learning_effect`` per task (trained_cb / untrained_cb of the task's main metric).
HEADLINE_RATIO = {"contour": "max_error_ratio", "radial": "mean_max_deviation_ratio",
                  "random": "mean_max_deviation_ratio"}


def learning_gain(summary: dict[str, Any]) -> float | None:
    """1 − trained_cb / untrained_cb of the task's headline metric on the held-out targets (the mean
    maximum deviation when reaching, the maximum error on the contour): positive when the cerebellum's
    learning helps, 0 when it changes nothing, negative when it harms. None where the ratio is undefined
    (an untrained metric of 0). The objective the Optuna sweeper maximises (study/tune_cb)."""
    ratio = (summary.get("learning_effect") or {}).get(HEADLINE_RATIO.get(summary.get("task", ""), ""))
    return None if ratio is None else 1.0 - float(ratio)


def _same_kind(key: str, value: Any, like: Any) -> None:
    """ConfigError unless ``value`` is of the kind of ``like`` (bool, integer, or finite number)."""
    if isinstance(like, bool):
        ok, kind = isinstance(value, bool), "true or false"
    elif isinstance(like, int):
        ok, kind = isinstance(value, int) and not isinstance(value, bool), "an integer"
    elif isinstance(like, float):
        ok = isinstance(value, (int, float)) and not isinstance(value, bool) and np.isfinite(value)
        kind = "a finite number"
    else:
        ok, kind = type(value) is type(like), f"of the kind of the task's value {like!r}"
    if not ok:
        raise ConfigError(key, value, f"must be {kind}")


def _targets_in_dm_region(plain: dict[str, Any], paper: dict[str, Any]) -> None:
    """``paper.targets_in_dm_region``: the random task's ``region`` becomes the DM's ``reliable_region``
    (in ``plain``, so every check and phase sees the region the targets are drawn in)."""
    wanted = paper.get("targets_in_dm_region", False)
    if not isinstance(wanted, bool):
        raise ConfigError("paper.targets_in_dm_region", wanted, "must be true or false")
    if not wanted:
        return
    region = plain["task"].get("region") or {}
    reliable = plain["controller"]["dm"]["reliable_region"]
    if region == reliable:  # resolved already (the job's checks run before the job, on the same config)
        return
    if any(value is not None for value in region.values()):
        raise ConfigError("task.region", region, "is set from controller.dm.reliable_region while "
                          "paper.targets_in_dm_region=true: give the region there, or set the flag false")
    plain["task"]["region"] = copy.deepcopy(reliable)


def _check(plain: dict[str, Any]) -> dict[str, Any]:
    """Check ``paper.*`` and every phase's config before the experiment builds or writes anything (and
    resolve ``paper.targets_in_dm_region`` into ``plain``'s task)."""
    from cerebellum_lab.config.validate import validate_seed

    validate_seed(plain.get("seed"))
    paper = plain.get("paper") or {}
    if paper.get("experiment") not in EXPERIMENTS:
        raise ConfigError("paper.experiment", paper.get("experiment"), f"choose one of {list(EXPERIMENTS)}")
    if plain["controller"]["name"] != "dm_cb":
        raise ConfigError("controller", plain["controller"]["name"], "the paper's experiments need controller=dm_cb")
    task = {"random_reach": "random", "radial": "radial", "contour": "contour"}[paper["experiment"]]
    if plain["task"]["name"] != task:
        raise ConfigError("task", plain["task"]["name"], f"paper.experiment={paper['experiment']} needs task={task}")
    if task == "random":
        _targets_in_dm_region(plain, paper)
    needs = {"random_reach": ("training_iterations",), "radial": ("rounds", "snapshots"),
             "contour": ("training_laps",)}[paper["experiment"]]
    for key in needs:
        if key not in paper:
            raise ConfigError(f"paper.{key}", f"is missing (paper.experiment={paper['experiment']} needs it)")
    for key, low in (("training_iterations", 0), ("training_laps", 0), ("rounds", 1)):
        if key in paper and (isinstance(paper[key], bool) or not isinstance(paper[key], int) or paper[key] < low):
            raise ConfigError(f"paper.{key}", paper[key], f"must be an integer ≥ {low}")
    if "snapshots" in paper:
        snapshots = paper["snapshots"]
        rounds = paper.get("rounds", 1)
        if not isinstance(snapshots, list) or not all(isinstance(k, int) and not isinstance(k, bool)
                                                      and 1 <= k <= rounds for k in snapshots):
            raise ConfigError("paper.snapshots", snapshots, f"must be a list of rounds in 1 … {rounds} (paper.rounds)")
    held_out = paper.get("held_out")
    if not isinstance(held_out, dict):
        raise ConfigError("paper.held_out", held_out, "a mapping of task keys for the held-out test "
                          "(e.g. {rotation_deg: 22.5})")
    unknown = sorted(set(held_out) - set(plain["task"]))
    if unknown:
        raise ConfigError(f"paper.held_out.{unknown[0]}", held_out[unknown[0]],
                          f"not a key of task={plain['task']['name']}; choose from {sorted(plain['task'])}")
    for key, value in held_out.items():  # paper.* is not typed by a schema: the task's own value is the type
        _same_kind(f"paper.held_out.{key}", value, plain["task"][key])
    for name in paper.get("baselines") or []:
        if name not in BASELINES:
            raise ConfigError("paper.baselines", name, f"choose from {list(BASELINES)}")
    probe = paper.get("probe") or {}
    for key in ("n_states", "n_directions"):
        value = probe.get(key)
        if isinstance(value, bool) or not isinstance(value, int) or value < 1:
            raise ConfigError(f"paper.probe.{key}", value, "must be an integer ≥ 1")
    value = probe.get("perturbation")
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not 0.0 <= value <= 2.0:
        raise ConfigError("paper.probe.perturbation", value, "must be a number in [0, 2]")
    from cerebellum_lab.closed_loop.task_registry import validate_task_values
    from cerebellum_lab.config.validate import validate_controller, validate_robot

    validate_robot(plain["robot"])
    for config in (plain, _dm_only(plain), _held_out(plain, paper, learning=False)):
        validate_task_values(config["task"])
        validate_controller(config["controller"])
    return paper


validate_paper_config = _check


def _holds_window(log: dict[str, np.ndarray] | None, end: str, margin: float) -> bool:
    """Whether a read of a log's first (``end`` "start") or last window_s + ``margin`` seconds holds all of
    :func:`_dcn_rasters`' window: it has a spike, and the first (last) message with one is no more than
    ``margin`` from the log's end (its cut then ends inside what was read)."""
    if not log or not len(log["t"]) or not len(log["message"]):
        return False
    spiking = np.asarray(log["t"])[np.asarray(log["message"], dtype=int)]
    gap = spiking.min() - log["t"][0] if end == "start" else log["t"][-1] - spiking.max()
    return bool(gap <= margin)


def _dcn_rasters(out: Path, first: Path, last: Path, window_s: float = 4.0) -> str | None:
    """Save the DCN spikes of the first ``window_s`` of training (in ``first``) and of its last
    ``window_s`` (in ``last``) to dcn_rasters.npz: the paper's rasters "at the beginning and the end"."""
    from cerebellum_lab.recording import read_run

    arrays: dict[str, np.ndarray] = {}
    topic = "/cerebellum/dcn_spikes"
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


def run_paper_experiment(plain: dict[str, Any], out: Path) -> dict[str, Any]:
    """Run ``paper.experiment`` and write its folder; returns the summary."""
    paper = validate_paper_config(plain)
    experiment = paper["experiment"]
    started = time.perf_counter()
    setup = prepared_run(plain)  # validates everything and trains or loads the DM before any file is written
    from cerebellum_lab.closed_loop.build import build_plan

    # the held-out targets must lie in the workspace too: found now, not after hours of training
    build_plan(_held_out(plain, paper, learning=False)["task"], setup.robot, int(plain["seed"]), setup.margin)
    controller = setup.controller
    out.mkdir(parents=True, exist_ok=True)
    rd.claim(out)
    from omegaconf import OmegaConf

    rd.write_text_atomic(out / rd.CONFIG, OmegaConf.to_yaml(OmegaConf.create(plain)))
    phases: dict[str, Any] = {}
    cycles: list[dict[str, Any]] = []
    controller.clear_logs()
    true_errors: dict[str, np.ndarray] = {}
    # the forward-model probe: held-out questions, asked of the cerebellum before and after training
    centre, radius = probe_region(plain["task"])
    probe_set = draw_probe(setup.robot, controller.dm, centre, radius, float(plain["task"]["speed"]),
                           ProbeSettings.from_config(paper["probe"]), int(plain["seed"]), setup.margin)
    babbled_first = bool(plain["controller"]["cb"]["babbling"]["iterations"])  # a babbling phase came first
    forward_model: dict[str, Any] = {
        "reference_only": probe_reference_only(probe_set),
        "untrained": (_probe_with(controller.cb, controller.cb.initial_weights, probe_set) if babbled_first
                      else probe_cerebellum(controller.cb, probe_set)),
        "n_questions": int(len(probe_set.theta)), "settings": dict(paper["probe"])}
    if babbled_first:  # the forward model the task starts from
        forward_model["babbled"] = probe_cerebellum(controller.cb, probe_set)
    parallel_fibres = {"untrained": controller.cb.pf_report()}

    def phase(name: str, config: dict[str, Any], carry: bool = True, figures: bool | None = None,
              cb_weights: np.ndarray | None = None, exact_model: bool = False) -> dict[str, Any]:
        """One phase into ``out/name``: with the experiment's controller (``carry``, what it learnt kept), or
        with a controller built afresh from ``config`` and the seed (the cerebellum's weights replaced by
        ``cb_weights``, a :meth:`~CerebellarForwardModel.weight_state`, when given; the cerebellum itself
        replaced by the arm's exact forward model with ``exact_model``)."""
        log.info(f"paper/{experiment}: {name}")
        t0 = time.perf_counter()
        try:
            if carry:
                controller.clear_logs()
                summary, result, _ = run_phase(config, out / name, controller=controller)
            else:
                fresh = prepared_run(config)
                if cb_weights is not None:
                    fresh.controller.cb.load_weight_state(cb_weights)
                if exact_model:
                    fresh.controller.cb = ExactForwardModel(fresh.robot)
                summary, result, phase_setup = run_phase(config, out / name, setup=fresh)
                phase_setup.controller.close()
        except RunInterruptedError as stop:  # the phases done so far, and this one's partial run, are kept
            rd.write_summary(out, {"job": "paper", "experiment": experiment, "interrupted": stop.signal_name,
                                   "interrupted_phase": name, "phases": phases, "seed": plain["seed"]})
            raise RunInterruptedError(stop.signum, f"the finished phases and the partial {name} are in {out}") from None
        draw_run_figure(config, out / name, result, figures)
        phases[name] = {"folder": name, "wall_s": time.perf_counter() - t0, "iterations": summary["iterations"]}
        if carry:
            true_errors[name] = _true_prediction_error(controller, result)
        return summary

    alone = _dm_only(plain)
    if experiment == "radial":  # the DM alone does not learn: one reach per target is its measurement
        alone["task"]["repetitions"] = 1
    without = phase("without_cb", alone, carry=False)
    training_folders: list[Path] = []
    # radial: the star without the CB and after k rounds with it (the paper's Fig. 6 a/b/c)
    snapshots: dict[str, Any] = {"repetitions": [], "e_pred_per_round": []}
    if experiment == "random_reach":
        done, epoch = 0, 0
        while done < int(paper["training_iterations"]):
            name = f"training/epoch_{epoch:02d}"
            s = phase(name, plain, figures=False)
            cycles += _e_pred_cycles(controller, s, len(cycles), per="reach", true_error=true_errors[name])
            training_folders.append(out / name)
            done += s["iterations"]
            epoch += 1
        with_cb = phase("with_cb", plain)
        cycles += _e_pred_cycles(controller, with_cb, len(cycles), per="reach", true_error=true_errors["with_cb"])
        with_metrics = _metrics(with_cb)
        reductions = _reductions(without["reaches"], with_cb["reaches"])
    elif experiment == "radial":
        rounds = int(paper["rounds"])
        with_cb = phase("with_cb", _with_task(plain, repetitions=rounds, order="by_round"))
        training_folders = [out / "with_cb"]
        reaches = with_cb["reaches"]
        per_round = [[r for r in reaches if r["repetition"] == k] for k in range(rounds)]
        cycles = _e_pred_cycles(controller, with_cb, 0, per="reach", true_error=true_errors["with_cb"])
        snapshots["e_pred_per_round"] = _round_means(cycles, rounds)
        snapshots["repetitions"] = [{"rounds_with_cb": 0, "source": "without_cb", **_metrics(without)}]
        for k in paper["snapshots"]:  # checked: every one is a round of this run; round k has reaches' repetition k-1
            snapshots["repetitions"].append({"rounds_with_cb": int(k), "source": "with_cb",
                                             **_metrics(with_cb, per_round[int(k) - 1])})
        with_metrics = _metrics(with_cb, per_round[-1])
        reductions = _reductions(without["reaches"], per_round[-1])
    else:
        for lap in range(int(paper["training_laps"])):
            name = f"training/lap_{lap:02d}"
            s = phase(name, plain, figures=False)
            cycles += _e_pred_cycles(controller, s, len(cycles), per="phase", true_error=true_errors[name])
            training_folders.append(out / name)
        with_cb = phase("with_cb", plain)
        cycles += _e_pred_cycles(controller, with_cb, len(cycles), per="phase", true_error=true_errors["with_cb"])
        with_metrics = _metrics(with_cb)
        def change(key: str) -> float | None:
            if without.get(key) is None or with_cb.get(key) is None:
                return None
            return without[key] - with_cb[key]

        reductions = {
            "max_error_reduction_pct": _percent(change("max_error_mm"), without.get("max_error_mm")),
            "completion_time_reduction_pct": _percent(change("completion_time_s"), without.get("completion_time_s")),
        }
    forward_model["trained"] = probe_cerebellum(controller.cb, probe_set)
    parallel_fibres["trained"] = controller.cb.pf_report()
    # the deciding comparison, on held-out targets, paired: both controllers are built afresh from the same
    # seed (the same DM noise, camera noise, target order, network states), and the trained one then takes
    # the weights training left; they differ in the cerebellum's weights alone
    # (built without the babbling phase: each takes its weights, the untrained one those before any learning)
    held_out = _held_out(plain, paper, learning=False)
    held_out["controller"]["cb"]["babbling"]["iterations"] = 0
    cb = controller.cb
    untrained = phase("untrained_cb", held_out, carry=False, cb_weights=cb.initial_weights)
    babbled = (phase("babbled_cb", held_out, carry=False, cb_weights=cb.babbled_weights)
               if plain["controller"]["cb"]["babbling"]["iterations"] else None)
    trained = phase("trained_cb", held_out, carry=False, cb_weights=cb.weight_state())
    without_held_out = phase("without_cb_held_out", _dm_only(held_out), carry=False)
    baselines = {name: _metrics(phase(f"baselines/{name}", _baseline(plain, paper, name), carry=False,
                                      exact_model=name == "exact_cb"))
                 for name in paper.get("baselines") or []}
    learning_effect = _learning_effect(_metrics(untrained), _metrics(trained), plain["task"]["name"],
                                       untrained.get("reaches"), trained.get("reaches"))
    if "exact_cb" in baselines:  # how far the trained cerebellum is from a perfect one, in the same loop
        learning_effect.update(_over_exact(_metrics(trained), baselines["exact_cb"], plain["task"]["name"]))
    first_training = training_folders[0] if training_folders else out / "with_cb"
    rasters = _dcn_rasters(out, first_training, out / "with_cb") if plain.get("log_mcap", True) else None
    summary = {
        "job": "paper",
        "lesion": lesion_label(plain.get("lesion")),
        "experiment": experiment,
        "task": plain["task"]["name"],
        "controller": "dm_cb",
        # which map the DM is (the network's name: the paper's or the better one, paper_dm=paper|best)
        "dm_network": str(plain["controller"]["dm"]["network"]["name"]),
        "seed": int(plain["seed"]),
        "camera_delay": int(plain["robot"]["camera"]["delay_periods"]),
        "engine_threads": controller.engine_threads(),
        "without_cb": _metrics(without),
        "with_cb": with_metrics,
        "untrained_cb": _metrics(untrained),
        "trained_cb": _metrics(trained),
        # the DM alone on the held-out targets, built afresh as the two above (paired with them by target)
        "without_cb_held_out": _metrics(without_held_out),
        # the cerebellum after its babbling phase, before the task (null without one)
        "babbled_cb": None if babbled is None else _metrics(babbled),
        "held_out": dict(paper["held_out"]),
        "reduction": reductions,
        "learning_effect": learning_effect,
        "baselines": baselines,
        "forward_model": forward_model,
        "parallel_fibres": parallel_fibres,
        "e_pred_per_cycle": cycles,
        # the true prediction error over the first periods of training (t, x, y in mm/s), smoothed
        "learning_trace": _learning_trace(next(iter(true_errors.values()), np.zeros((0, 3)))),
        "snapshots": snapshots,
        "phases": phases,
        "dcn_rasters": rasters,
        "paper": PAPER_RESULTS[experiment],
        "wall_time_s": time.perf_counter() - started,
        "dm_source": str(getattr(getattr(controller, "prepared", None), "path", "")),
        "inputs": rd.keep_inputs(out, controller.inputs()),  # the DM every phase used, in the folder itself
    }
    rd.write_summary(out, summary)
    controller.close()
    return summary


def _round_means(cycles: list[dict[str, Any]], rounds: int) -> list[dict[str, Any]]:
    """Radial: the mean |e_pred| over the reaches of each round."""
    out = []
    for k in range(rounds):
        inside = [c["e_pred_mm_s"] for c in cycles if c.get("repetition") == k]
        if inside:
            mean = np.mean(inside, axis=0)
            out.append({"round": k + 1, "e_pred_mm_s": mean.tolist(), "e_pred_norm_mm_s": float(np.linalg.norm(mean))})
    return out


def describe_paper(summary: dict[str, Any]) -> str:
    """The lines printed at the end of a paper experiment."""
    w, c, r = summary["without_cb"], summary["with_cb"], summary["reduction"]
    lesion = summary.get("lesion") or "none"
    head = (f"paper/{summary['experiment']} (seed {summary['seed']}, camera delay {summary['camera_delay']}"
            + ("" if lesion == "none" else f", lesion {lesion}") + ")")  # a lesion study's lines differ by it
    if summary["task"] == "contour":
        return (f"{head}: max error {w['max_error_mm']:.2f} → {c['max_error_mm']:.2f} mm, completion "
                f"{w['completion_time_s']:.1f} → {c['completion_time_s']:.1f} s, skipped {w['skipped_points']} → "
                f"{c['skipped_points']}; {summary['wall_time_s']:.0f} s wall")
    return (f"{head}: max deviation {w['mean_max_deviation_mm']:.2f} ± {w['std_max_deviation_mm']:.2f} → "
            f"{c['mean_max_deviation_mm']:.2f} ± {c['std_max_deviation_mm']:.2f} mm "
            f"({r.get('max_deviation_reduction_pct', float('nan')):.0f} % ± "
            f"{r.get('max_deviation_reduction_sd_pct', float('nan')):.0f} %), reach time "
            f"{w['mean_reach_time_s']:.1f} → {c['mean_reach_time_s']:.1f} s "
            f"({r.get('reach_time_reduction_pct', float('nan')):.0f} %); {summary['wall_time_s']:.0f} s wall")
