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

import logging
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from omegaconf import OmegaConf

from cerebellum_lab.closed_loop.phase import run_phase
from cerebellum_lab.closed_loop.summary import lesion_label
from cerebellum_lab.closed_loop.task_registry import task_family
from cerebellum_lab.control.cb_controller import ExactForwardModel
from cerebellum_lab.jobs.forward_probe import (
    ProbeSettings,
    draw_probe,
    probe_cerebellum,
    probe_reference_only,
    probe_region,
)
from cerebellum_lab.jobs.paper_config import (
    EXPERIMENTS,
    baseline_config,
    dm_only,
    held_out_run,
    validate_paper_config,
    with_task,
)
from cerebellum_lab.jobs.paper_measures import (
    dcn_rasters,
    e_pred_cycles,
    learning_effect,
    learning_trace,
    over_exact,
    percent,
    phase_metrics,
    probe_with,
    reductions,
    round_means,
    true_prediction_error,
)
from cerebellum_lab.jobs.preparation import prepared_run
from cerebellum_lab.jobs.run_figure import draw_run_figure
from cerebellum_lab.runtime.interrupt import RunInterruptedError
from cerebellum_lab.storage import run_dir as rd

log = logging.getLogger(__name__)

__all__ = ["CONDITIONS", "EXPERIMENTS", "PAPER_RESULTS", "describe_paper", "run_paper_experiment"]

#: The conditions every paper experiment reports, each with the same flat metric keys.
CONDITIONS = ("without_cb", "with_cb", "untrained_cb", "trained_cb", "without_cb_held_out")

#: The paper's figures, for the report (as printed; the radial reaching time reads "ca. 120 %").
PAPER_RESULTS = {
    "random_reach": {"max_deviation_reduction_pct": 31.0, "max_deviation_reduction_sd_pct": 18.0,
                     "reach_time_reduction_pct": 75.0},
    "radial": {"max_deviation_reduction_pct": 55.0, "max_deviation_reduction_sd_pct": 35.0,
               "reach_time_reduction_pct": 120.0},
    "contour": {"max_error_mm": [8.0, 2.5], "completion_time_s": [46.0, 33.0]},
}


@dataclass
class Training:
    """What a training schedule leaves: the ``with_cb`` metrics and reductions, the folders it trained in."""

    with_metrics: dict[str, Any]
    reductions: dict[str, Any]
    folders: list[Path]
    snapshots: dict[str, Any] = field(default_factory=lambda: {"repetitions": [], "e_pred_per_round": []})


class PaperExperiment:
    """One paper experiment in ``out``: its phases, in order, each a run folder, and what they measure.

    The experiment's controller (DM + cerebellum, prepared once) is carried from phase to phase while it
    trains; the held-out conditions are built afresh from the seed, so they share every random stream.
    """

    def __init__(self, plain: dict[str, Any], out: Path):
        self.paper = validate_paper_config(plain)
        self.plain, self.out = plain, out
        self.experiment = self.paper["experiment"]
        self.started = time.perf_counter()
        self.setup = prepared_run(plain)  # validates everything and trains or loads the DM before any file
        from cerebellum_lab.closed_loop.build import build_plan

        # the held-out targets must lie in the workspace too: found now, not after hours of training
        build_plan(held_out_run(plain, self.paper, learning=False)["task"], self.setup.robot, int(plain["seed"]),
                   self.setup.margin)
        self.controller = self.setup.controller
        self.delay = int(plain["robot"]["camera"]["delay_periods"])
        self.phases: dict[str, Any] = {}
        self.cycles: list[dict[str, Any]] = []
        self.true_errors: dict[str, np.ndarray] = {}

    # --- the phases ------------------------------------------------------------------------------------
    def phase(self, name: str, config: dict[str, Any], carry: bool = True, figures: bool | None = None,
              cb_weights: np.ndarray | None = None, exact_model: bool = False) -> tuple[dict[str, Any], Any]:
        """One phase into ``out/name``: with the experiment's controller (``carry``, what it learnt kept), or
        with a controller built afresh from ``config`` and the seed (the cerebellum's weights replaced by
        ``cb_weights``, a :meth:`~CerebellarForwardModel.weight_state`, when given; the cerebellum itself
        replaced by the arm's exact forward model with ``exact_model``). Returns its summary and loop result."""
        log.info(f"paper/{self.experiment}: {name}")
        t0 = time.perf_counter()
        try:
            if carry:
                summary, result, _ = run_phase(config, self.out / name, controller=self.controller)
            else:
                fresh = prepared_run(config)
                if cb_weights is not None:
                    fresh.controller.cb.load_weight_state(cb_weights)
                if exact_model:
                    fresh.controller.cb = ExactForwardModel(fresh.robot)
                summary, result, phase_setup = run_phase(config, self.out / name, setup=fresh)
                phase_setup.controller.close()
        except RunInterruptedError as stop:  # the phases done so far, and this one's partial run, are kept
            rd.write_summary(self.out, {"job": "paper", "experiment": self.experiment, "interrupted": stop.signal_name,
                                        "interrupted_phase": name, "phases": self.phases, "seed": self.plain["seed"]})
            raise RunInterruptedError(stop.signum, f"the finished phases and the partial {name} are in "
                                                   f"{self.out}") from None
        draw_run_figure(config, self.out / name, result, figures)
        self.phases[name] = {"folder": name, "wall_s": time.perf_counter() - t0, "iterations": summary["iterations"]}
        if carry:
            self.true_errors[name] = true_prediction_error(result)
        return summary, result

    def training_phase(self, name: str, config: dict[str, Any], per: str, figures: bool | None = None
                       ) -> dict[str, Any]:
        """A phase of the carried controller, learning; its e_pred per cycle (``per`` reach or phase) kept."""
        summary, result = self.phase(name, config, figures=figures)
        self.cycles += e_pred_cycles(result, self.delay, summary, len(self.cycles), per=per,
                                     true_error=self.true_errors[name])
        return summary

    # --- the schedules ---------------------------------------------------------------------------------
    def train_random(self, without: dict[str, Any]) -> Training:
        """Epochs of the random reaches until ``paper.training_iterations``, then the reaches once more."""
        done, epoch, folders = 0, 0, []
        while done < int(self.paper["training_iterations"]):
            name = f"training/epoch_{epoch:02d}"
            done += self.training_phase(name, self.plain, "reach", figures=False)["iterations"]
            folders.append(self.out / name)
            epoch += 1
        with_cb = self.training_phase("with_cb", self.plain, "reach")
        return Training(phase_metrics(with_cb), reductions(without["reaches"], with_cb["reaches"]), folders)

    def train_radial(self, without: dict[str, Any]) -> Training:
        """``paper.rounds`` rounds of the star in one phase; the snapshots of the rounds asked for."""
        rounds = int(self.paper["rounds"])
        with_cb = self.training_phase("with_cb", with_task(self.plain, repetitions=rounds, order="by_round"), "reach")
        reaches = with_cb["reaches"]
        per_round = [[r for r in reaches if r["repetition"] == k] for k in range(rounds)]
        snapshots = {"repetitions": [{"rounds_with_cb": 0, "source": "without_cb", **phase_metrics(without)}],
                     "e_pred_per_round": round_means(self.cycles, rounds)}
        for k in self.paper["snapshots"]:  # checked: every one is a round of this run; round k is repetition k-1
            snapshots["repetitions"].append({"rounds_with_cb": int(k), "source": "with_cb",
                                             **phase_metrics(with_cb, per_round[int(k) - 1])})
        return Training(phase_metrics(with_cb, per_round[-1]), reductions(without["reaches"], per_round[-1]),
                        [self.out / "with_cb"], snapshots)

    def train_contour(self, without: dict[str, Any]) -> Training:
        """``paper.training_laps`` laps learning, then one more."""
        folders = []
        for lap in range(int(self.paper["training_laps"])):
            name = f"training/lap_{lap:02d}"
            self.training_phase(name, self.plain, "phase", figures=False)
            folders.append(self.out / name)
        with_cb = self.training_phase("with_cb", self.plain, "phase")

        def change(key: str) -> float | None:
            if without.get(key) is None or with_cb.get(key) is None:
                return None
            return without[key] - with_cb[key]

        return Training(phase_metrics(with_cb), {
            "max_error_reduction_pct": percent(change("max_error_mm"), without.get("max_error_mm")),
            "completion_time_reduction_pct": percent(change("completion_time_s"), without.get("completion_time_s")),
        }, folders)

    # --- the held-out test -----------------------------------------------------------------------------
    def held_out_conditions(self) -> dict[str, Any]:
        """The deciding comparison, on held-out targets, paired: each controller is built afresh from the same
        seed (the same DM noise, camera noise, target order, network states), and the trained one then takes
        the weights training left; they differ in the cerebellum's weights alone (built without the babbling
        phase: each takes its weights, the untrained one those before any learning)."""
        held_out = held_out_run(self.plain, self.paper, learning=False)
        held_out["controller"]["cb"]["babbling"]["iterations"] = 0
        cb = self.controller.cb
        conditions = {"untrained_cb": self.phase("untrained_cb", held_out, carry=False,
                                                 cb_weights=cb.initial_weights)[0]}
        if self.plain["controller"]["cb"]["babbling"]["iterations"]:
            conditions["babbled_cb"] = self.phase("babbled_cb", held_out, carry=False,
                                                  cb_weights=cb.babbled_weights)[0]
        conditions["trained_cb"] = self.phase("trained_cb", held_out, carry=False, cb_weights=cb.weight_state())[0]
        conditions["without_cb_held_out"] = self.phase("without_cb_held_out", dm_only(held_out), carry=False)[0]
        return conditions

    def baselines(self) -> dict[str, Any]:
        return {name: phase_metrics(self.phase(f"baselines/{name}", baseline_config(self.plain, self.paper, name),
                                               carry=False, exact_model=name == "exact_cb")[0])
                for name in self.paper.get("baselines") or []}

    # --- the whole experiment --------------------------------------------------------------------------
    def run(self) -> dict[str, Any]:
        plain, controller = self.plain, self.controller
        self.out.mkdir(parents=True, exist_ok=True)
        rd.claim(self.out)
        rd.write_text_atomic(self.out / rd.CONFIG, OmegaConf.to_yaml(OmegaConf.create(plain)))
        probe_set, forward_model = self._probe_before_training()
        parallel_fibres = {"untrained": controller.cb.pf_report()}
        alone = dm_only(plain)
        if self.experiment == "radial":  # the DM alone does not learn: one reach per target is its measurement
            alone["task"]["repetitions"] = 1
        without = self.phase("without_cb", alone, carry=False)[0]
        training = {"random_reach": self.train_random, "radial": self.train_radial,
                    "contour": self.train_contour}[self.experiment](without)
        forward_model["trained"] = probe_cerebellum(controller.cb, probe_set)
        parallel_fibres["trained"] = controller.cb.pf_report()
        conditions = self.held_out_conditions()
        baselines = self.baselines()
        untrained, trained = conditions["untrained_cb"], conditions["trained_cb"]
        effect = learning_effect(phase_metrics(untrained), phase_metrics(trained), plain["task"]["name"],
                                 untrained.get("reaches"), trained.get("reaches"))
        if "exact_cb" in baselines:  # how far the trained cerebellum is from a perfect one, in the same loop
            effect.update(over_exact(phase_metrics(trained), baselines["exact_cb"], plain["task"]["name"]))
        first_training = training.folders[0] if training.folders else self.out / "with_cb"
        rasters = (dcn_rasters(self.out, first_training, self.out / "with_cb",
                               network=str(plain["controller"]["cb"]["network"]["name"]))
                   if plain.get("log_mcap", True) else None)
        summary = self._summary(without, training, conditions, effect, baselines, forward_model, parallel_fibres,
                                rasters)
        rd.write_summary(self.out, summary)
        controller.close()
        return summary

    def _probe_before_training(self) -> tuple[Any, dict[str, Any]]:
        """The forward-model probe's held-out questions, and the answers of the cerebellum before any learning
        (and after its babbling phase, when it had one)."""
        plain, cb = self.plain, self.controller.cb
        centre, radius = probe_region(plain["task"])
        probe_set = draw_probe(self.setup.robot, self.controller.dm, centre, radius, float(plain["task"]["speed"]),
                               ProbeSettings.from_config(self.paper["probe"]), int(plain["seed"]), self.setup.margin)
        babbled_first = bool(plain["controller"]["cb"]["babbling"]["iterations"])  # a babbling phase came first
        forward_model: dict[str, Any] = {
            "reference_only": probe_reference_only(probe_set),
            "untrained": (probe_with(cb, cb.initial_weights, probe_set) if babbled_first
                          else probe_cerebellum(cb, probe_set)),
            "n_questions": int(len(probe_set.theta)), "settings": dict(self.paper["probe"])}
        if babbled_first:  # the forward model the task starts from
            forward_model["babbled"] = probe_cerebellum(cb, probe_set)
        return probe_set, forward_model

    def _summary(self, without: dict[str, Any], training: Training, conditions: dict[str, Any],
                 effect: dict[str, Any], baselines: dict[str, Any], forward_model: dict[str, Any],
                 parallel_fibres: dict[str, Any], rasters: str | None) -> dict[str, Any]:
        plain, controller = self.plain, self.controller
        babbled = conditions.get("babbled_cb")
        return {
            "job": "paper",
            "lesion": lesion_label(plain.get("lesion")),
            "experiment": self.experiment,
            "task": plain["task"]["name"],
            # the task space's dimension: 2 (the paper's plane), 3 (experiment=paper3d/*: the spatial arm)
            "task_dim": int(self.setup.robot.task_dim),
            "controller": "dm_cb",
            # which map the DM is (the network's name: the paper's or the better one, paper_dm=paper|best)
            "dm_network": str(plain["controller"]["dm"]["network"]["name"]),
            "seed": int(plain["seed"]),
            "camera_delay": self.delay,
            "engine_threads": controller.engine_threads(),
            "without_cb": phase_metrics(without),
            "with_cb": training.with_metrics,
            "untrained_cb": phase_metrics(conditions["untrained_cb"]),
            "trained_cb": phase_metrics(conditions["trained_cb"]),
            # the DM alone on the held-out targets, built afresh as the two above (paired with them by target)
            "without_cb_held_out": phase_metrics(conditions["without_cb_held_out"]),
            # the cerebellum after its babbling phase, before the task (null without one)
            "babbled_cb": None if babbled is None else phase_metrics(babbled),
            "held_out": dict(self.paper["held_out"]),
            "reduction": training.reductions,
            "learning_effect": effect,
            "baselines": baselines,
            "forward_model": forward_model,
            "parallel_fibres": parallel_fibres,
            "e_pred_per_cycle": self.cycles,
            # the true prediction error over the first periods of training (t, x, y in mm/s), smoothed
            "learning_trace": learning_trace(next(iter(self.true_errors.values()),
                                                 np.zeros((0, 1 + int(self.setup.robot.task_dim))))),
            "snapshots": training.snapshots,
            "phases": self.phases,
            "dcn_rasters": rasters,
            "paper": PAPER_RESULTS[self.experiment],
            "wall_time_s": time.perf_counter() - self.started,
            "dm_source": str(getattr(getattr(controller, "prepared", None), "path", "")),
            "inputs": rd.keep_inputs(self.out, controller.inputs()),  # the DM every phase used, in the folder itself
        }


def run_paper_experiment(plain: dict[str, Any], out: Path) -> dict[str, Any]:
    """Run ``paper.experiment`` and write its folder; returns the summary."""
    return PaperExperiment(plain, out).run()


def describe_paper(summary: dict[str, Any]) -> str:
    """The lines printed at the end of a paper experiment."""
    w, c, r = summary["without_cb"], summary["with_cb"], summary["reduction"]
    lesion = summary.get("lesion") or "none"
    head = (f"paper/{summary['experiment']} (seed {summary['seed']}, camera delay {summary['camera_delay']}"
            + ("" if lesion == "none" else f", lesion {lesion}") + ")")  # a lesion study's lines differ by it
    if task_family(summary["task"]) == "contour":
        return (f"{head}: max error {w['max_error_mm']:.2f} → {c['max_error_mm']:.2f} mm, completion "
                f"{w['completion_time_s']:.1f} → {c['completion_time_s']:.1f} s, skipped {w['skipped_points']} → "
                f"{c['skipped_points']}; {summary['wall_time_s']:.0f} s wall")
    return (f"{head}: max deviation {w['mean_max_deviation_mm']:.2f} ± {w['std_max_deviation_mm']:.2f} → "
            f"{c['mean_max_deviation_mm']:.2f} ± {c['std_max_deviation_mm']:.2f} mm "
            f"({r.get('max_deviation_reduction_pct', float('nan')):.0f} % ± "
            f"{r.get('max_deviation_reduction_sd_pct', float('nan')):.0f} %), reach time "
            f"{w['mean_reach_time_s']:.1f} → {c['mean_reach_time_s']:.1f} s "
            f"({r.get('reach_time_reduction_pct', float('nan')):.0f} %); {summary['wall_time_s']:.0f} s wall")
