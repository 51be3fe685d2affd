"""DM + cerebellum as a Smith predictor (``controller=dm_cb``): the paper's full spiking controller.

One control period k (the camera reading x_s is D periods old; ẋ_s is the camera velocity over the
period that reading closes, i.e. the motion caused by the command of period k − D − 1):

1. ``e_pred = ẋ_s − ẋ_cereb(k − τ)`` with τ = D + 1 periods: the measured motion against what the
   cerebellum predicted for the command that caused it (the paper's equation for e_pred).
2. Learning (while ``learning``): the cerebellum is taught with the state it predicted from at k − τ
   (θ, θ̇_cmd, ẋ_ref of that period) and the IO rule for that e_pred; replaying the past state keeps
   the teaching signal paired with the activity that caused the error (``teach_with: current`` pairs
   it with the current state instead, as a single-run reading of the paper would).
3. ``ẋ_pred = ẋ_cereb + e_pred``, where ẋ_cereb is the prediction made one iteration earlier for the
   previous command ("these predictions are provided ahead (one iteration earlier), it allows for the
   modulation of the reference value sent to the DM before attempting the motion").
4. The DM's input is corrected by the difference between the reference and the predicted motion:
   ``correction: proportional``: ẋ_in = ẋ_ref + K·(ẋ_ref − ẋ_pred) (the paper's words, "the difference
   between ẋ_ref and ẋ_pred shall provide the necessary correction"); ``integral``: ẋ_in(k) =
   ẋ_in(k−1) + K·(ẋ_ref − ẋ_pred), which drives the predicted motion onto the reference (reset at
   every new episode). With K·‖A‖ near 1 the proportional form oscillates; K < 1 keeps it stable.
5. θ̇_cmd = DM(ẋ_in, θ), and the cerebellum predicts ẋ_cereb(k) for that command.
6. ``position_prediction: true`` completes the Smith predictor on the position the target generator
   sees: x̂ = x_s + Δt·Σ (ẋ_cereb + e_pred) over the D commands the camera has not seen yet, and ẋ_ref
   is recomputed from x̂ (the classical Smith structure, with the cerebellum as the model). ``false``
   uses the delayed reading as the paper's block diagram draws it.

The cerebellum works in units of the task speed v (ẋ/v, θ̇/v): the forward model ẋ = J̃(θ)θ̇ is linear
in the speed, so one trained cerebellum serves any reference speed, and its coding ranges are set
once (``cb.coding``).
"""

from __future__ import annotations

import logging
import time
from collections import deque
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Annotated, Any

import numpy as np

from cerebellum_lab.control.base import (
    RECORD_OUTPUTS,
    Command,
    Controller,
    ControllerContext,
    Observation,
    PopulationChoice,
    SignalLog,
    SpikeRaster,
    WindowSpikes,
    register_controller,
)
from cerebellum_lab.control.cerebellum import (
    ELIGIBILITIES,
    MF_INPUTS,
    NO_LESION,
    CBCoding,
    CerebellarForwardModel,
    CerebellumSnapshot,
    Lesion,
)
from cerebellum_lab.control.cerebellum_babbling import CBBabbling, babble_cerebellum
from cerebellum_lab.control.differential_map import DifferentialMap
from cerebellum_lab.errors import ConfigError
from cerebellum_lab.network.compiler import CompiledNetwork, compile_network
from cerebellum_lab.network.spec import network_spec_from_config
from cerebellum_lab.typed_config import Bounds, check_bounds

log = logging.getLogger(__name__)

CORRECTIONS = ("proportional", "integral", "none")
#: The cerebellum's final weights in a run folder (:meth:`CerebellarSmithController.outputs`).
CB_WEIGHTS_IN_RUN = "cerebellum_weights.npz"
CB_WEIGHTS_FORMAT = "cerebellum-lab/cerebellum-weights/1"


PREDICTIONS = ("issued", "previous")


@dataclass(frozen=True)
class SmithSettings:
    """How the Smith loop uses the cerebellum (``controller.smith`` in configs/controller/dm_cb.yaml,
    where each value's reason is written). No field has a default: the YAML is the one source.

    Attributes:
        correction: how ẋ_ref − ẋ_pred corrects the DM's input: ``"integral"`` (ẋ_in += K·(ẋ_ref − ẋ_pred)
            each period), ``"proportional"`` (ẋ_in = ẋ_ref + K·(ẋ_ref − ẋ_pred)) or ``"none"``.
        gain: K of that correction (dimensionless; the integral form is stable for K < 2 cos φ).
        position_prediction: the target generator sees x̂ = x_s + Δt·Σ(ẋ_cereb + e_pred) over the D commands
            the camera has not yet seen (True), or the delayed reading x_s (False, the paper's diagram).
        teach_with: ``"replay"`` teaches the CB with the state it predicted from, D + 1 periods ago;
            ``"current"`` with the present state.
        learning: whether the GC→PC synapses learn from the climbing fibres (False: a frozen cerebellum).
        max_input_ratio: anti-windup bound, |ẋ_in| ≤ ratio·|ẋ_ref|.
        e_pred_filter_periods: time constant (control periods) of a first-order filter on e_pred where it
            enters ẋ_pred and x̂; 0 = unfiltered, the paper's equation.
        use_e_pred: ẋ_pred = ẋ_cereb + e_pred (True, the paper) or ẋ_cereb alone (False, an ablation).
        predict: ``"issued"``: the prediction is for the command being issued now (a provisional command,
            its prediction, then the corrected command); ``"previous"``: the one made a period earlier.
    """

    correction: Annotated[str, Bounds(f"choose one of {list(CORRECTIONS)}", choices=CORRECTIONS)]
    gain: Annotated[float, Bounds("must be in (0, 2]", 0.0, 2.0, low_open=True)]
    position_prediction: bool
    teach_with: Annotated[str, Bounds("choose 'replay' or 'current'", choices=("replay", "current"))]
    learning: bool
    max_input_ratio: Annotated[float, Bounds("must be ≥ 1", low=1.0)]
    e_pred_filter_periods: float
    use_e_pred: bool
    predict: Annotated[str, Bounds(f"choose one of {list(PREDICTIONS)}", choices=PREDICTIONS)]


@dataclass
class _Period:
    """What the controller remembers of one period, until its motion is seen by the camera."""

    theta: np.ndarray
    theta_dot: np.ndarray  # normalised by the speed
    x_dot_ref: np.ndarray  # normalised
    x_dot_cereb: np.ndarray  # m/s
    trace: np.ndarray | None  # the prediction window's spike counts (the eligibility trace, coding.eligibility: trace)


class CerebellarSmithController(Controller):
    """θ̇_cmd = DM(ẋ_ref corrected by the cerebellum's prediction); the cerebellum learns online."""

    name = "dm_cb"

    def __init__(self, dm: DifferentialMap, cb: CerebellarForwardModel, settings: SmithSettings,
                 ctx: ControllerContext, prepared: Any = None):
        self.dm, self.cb, self.settings = dm, cb, settings
        self.prepared = prepared  # where the DM's weights came from (PreparedDM), for the run's summary
        self.speed = float(ctx.target_generator.speed)
        self.tg = ctx.target_generator
        self.dt = float(ctx.dt)
        self.delay = int(ctx.camera_delay)
        self.learning = settings.learning
        # the task's learning rate relative to babbling's (coding.online_rate); a stand-in model without a
        # coding (a test's exact forward model) is taught at the full rate
        self.online_rate = float(getattr(getattr(cb, "coding", None), "online_rate", 1.0))
        self.history: deque[_Period] = deque(maxlen=self.delay + 2)
        #: the task space's dimension m: the camera's plane (2) or the spatial arm's world (3)
        self.task_dim = int(getattr(ctx.robot, "task_dim", 2))
        self.x_dot_in = np.zeros(self.task_dim)
        self.e_pred = np.zeros(self.task_dim)
        self.e_pred_smooth = np.zeros(self.task_dim)
        self.since_reset = 0
        #: the probes it exposes: e_pred (m/s) of each learning period, ẋ_cereb (m/s) of every period
        columns = ("t", *"xyz"[: self.task_dim])
        self._signals = {"e_pred": SignalLog(columns), "prediction": SignalLog(columns)}

    def inputs(self) -> dict[str, Path]:
        """The DM's checkpoint (the cerebellum itself starts untrained from its seed)."""
        return {} if self.prepared is None else self.prepared.inputs()

    @property
    def spiking_cb(self) -> bool:
        """Whether the forward model is the spiking cerebellum (not the exact model of a baseline)."""
        return isinstance(self.cb, CerebellarForwardModel)

    def outputs(self) -> dict[str, dict[str, np.ndarray]]:
        """The cerebellum's weights as the run leaves them, in the compiled synapses' order (the network is
        compiled again from the run's config and seed for their connectivity)."""
        if not self.spiking_cb:
            return {}
        return {CB_WEIGHTS_IN_RUN: {"format": np.array(CB_WEIGHTS_FORMAT),
                                    "weights": self.cb.simulation.weights.astype(np.float32)}}

    def engine_threads(self) -> dict[str, int]:
        return {"dm": self.dm.simulation.threads, **({"cb": self.cb.simulation.threads} if self.spiking_cb else {})}

    def spike_rasters(self, populations: PopulationChoice = RECORD_OUTPUTS) -> dict[str, SpikeRaster]:
        """The spikes of the windows that made this period's command and prediction: the DM's (its output
        layer by default) and the cerebellum's final prediction (its DCN by default), steps from each
        window's first step, neurons numbered within their population."""
        return {**self.dm.rasters(populations), **(self.cb.rasters(populations) if self.spiking_cb else {})}

    def signals(self) -> dict[str, SignalLog]:
        """``e_pred``: (t, x, y[, z]) of each period it learnt from; ``prediction``: (t, ẋ_cereb x, y[, z]) of every
        period (z on a spatial arm)."""
        return self._signals

    def reset(self, obs: Observation) -> None:
        self.history.clear()
        self.x_dot_in = obs.xdot_ref.copy()
        self.e_pred = np.zeros(self.task_dim)
        self.e_pred_smooth = np.zeros(self.task_dim)
        self.since_reset = 0

    def _state(self, obs: Observation, theta_dot: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        return obs.theta.copy(), theta_dot / self.speed, obs.xdot_ref / self.speed

    def _bounded(self, x_dot_in: np.ndarray, x_dot_ref: np.ndarray) -> np.ndarray:
        """Anti-windup: where the map is too wrong to correct, the integral must not grow without bound."""
        limit = self.settings.max_input_ratio * float(np.linalg.norm(x_dot_ref))
        norm = float(np.linalg.norm(x_dot_in))
        return x_dot_in * (limit / norm) if norm > limit > 0 else x_dot_in

    def _command(self, x_dot_in: np.ndarray, theta: np.ndarray) -> np.ndarray:
        if not np.any(x_dot_in):
            # nothing ran: no DM spikes to log for this command
            self.dm.last_window = WindowSpikes.empty(self.dm.simulation.step)
            return np.zeros(len(theta))
        return self.dm.infer(x_dot_in, theta)[0]  # θ̇: one per joint

    def _predict(self, obs: Observation, theta_dot: np.ndarray) -> np.ndarray:
        """ẋ_cereb (m/s) for the command θ̇ at the observed state."""
        theta, theta_dot_n, x_dot_ref_n = self._state(obs, theta_dot)
        return self.cb.predict(theta, theta_dot_n, x_dot_ref_n)[0] * self.speed

    def step(self, obs: Observation) -> Command:
        internals: dict[str, float | list[float]] = {}
        tau = self.delay + 1
        # 1-2. the prediction error of the motion the camera has just seen, and learning from it
        seen = len(self.history) >= tau and self.since_reset >= tau
        if seen:
            past = self.history[-tau]
            self.e_pred = obs.xdot_s - past.x_dot_cereb
            filter_periods = self.settings.e_pred_filter_periods
            alpha = 1.0 if filter_periods <= 0 else 1.0 - np.exp(-1.0 / filter_periods)
            self.e_pred_smooth = self.e_pred_smooth + alpha * (self.e_pred - self.e_pred_smooth)
            if self.learning:
                taught = self.e_pred / self.speed * self.online_rate
                if self.settings.teach_with == "replay":
                    self.cb.teach(past.theta, past.theta_dot, past.x_dot_ref, taught, past.trace)
                else:
                    theta, theta_dot, x_dot_ref = self._state(obs, past.theta_dot * self.speed)
                    self.cb.teach(theta, theta_dot, x_dot_ref, taught)
                self._signals["e_pred"].record(obs.t, self.e_pred)
        # 6. the position the target generator should see
        x_dot_ref = obs.xdot_ref
        if self.settings.position_prediction and self.delay > 0 and self.history:
            unseen = list(self.history)[-self.delay:]
            e_term = self.e_pred_smooth if self.settings.use_e_pred else np.zeros(self.task_dim)
            x_hat = obs.x_s + self.dt * sum(p.x_dot_cereb + e_term for p in unseen)
            x_dot_ref = self.tg.reference(obs.x_d, x_hat)
            internals["x_hat"] = x_hat.tolist()
        # 3-5. correct the DM's input by the predicted motion, then command and prediction
        e_term = self.e_pred_smooth if self.settings.use_e_pred else np.zeros(self.task_dim)
        previous_input = self.x_dot_in.copy()
        if self.settings.predict == "issued" and self.settings.correction != "none" and np.any(x_dot_ref):
            # the motion the command about to be issued would cause: a provisional command from the
            # uncorrected input, its prediction, then the corrected command (the Smith predictor's model
            # acts before the camera has seen anything, from the first period of every episode)
            provisional = x_dot_ref if self.settings.correction != "integral" else previous_input
            theta_dot_0 = self._command(self._bounded(provisional, x_dot_ref), obs.theta)
            x_dot_cereb_0 = self._predict(obs, theta_dot_0)
            x_dot_pred = x_dot_cereb_0 + e_term
            internals["x_dot_cereb_provisional"] = x_dot_cereb_0.tolist()
        else:
            x_dot_pred = (self.history[-1].x_dot_cereb if self.history else np.zeros(self.task_dim)) + e_term
        have_prediction = self.settings.predict == "issued" or bool(self.history)
        if not np.any(x_dot_ref):
            self.x_dot_in = np.zeros(self.task_dim)
        elif self.settings.correction == "proportional":
            self.x_dot_in = x_dot_ref + self.settings.gain * (x_dot_ref - x_dot_pred)
        elif self.settings.correction == "integral" and have_prediction:
            self.x_dot_in = previous_input + self.settings.gain * (x_dot_ref - x_dot_pred)
        else:
            self.x_dot_in = x_dot_ref.copy()
        self.x_dot_in = self._bounded(self.x_dot_in, x_dot_ref)
        theta_dot = self._command(self.x_dot_in, obs.theta)
        theta, theta_dot_n, x_dot_ref_n = self._state(obs, theta_dot)
        x_dot_cereb = self.cb.predict(theta, theta_dot_n, x_dot_ref_n)[0] * self.speed
        # the window's counts, for a teaching from the trace (a forward model without spikes keeps none)
        self.history.append(_Period(theta, theta_dot_n, x_dot_ref_n, x_dot_cereb, getattr(self.cb, "last_trace", None)))
        self._signals["prediction"].record(obs.t, x_dot_cereb)
        self.since_reset += 1
        internals.update({
            "x_dot_cereb": x_dot_cereb.tolist(), "e_pred": self.e_pred.tolist(), "x_dot_pred": x_dot_pred.tolist(),
            "x_dot_dm_input": self.x_dot_in.tolist(), "learning": float(self.learning and seen),
        })
        internals.setdefault("x_hat", obs.x_s.tolist())
        return Command(theta_dot, internals)


def cb_coding(c: Mapping[str, Any], lower: np.ndarray, upper: np.ndarray, dt: float) -> CBCoding:
    c = dict(c)
    inputs = tuple(str(x) for x in c["inputs"])
    if not inputs or any(x not in MF_INPUTS for x in inputs) or len(set(inputs)) != len(inputs):
        raise ConfigError("controller.cb.coding.inputs", list(inputs), f"distinct names from {list(MF_INPUTS)}")
    check_bounds(CBCoding, c, "controller.cb.coding", ConfigError)  # each field's range, declared with it
    return CBCoding(
        theta_lower=tuple(float(x) for x in lower), theta_upper=tuple(float(x) for x in upper), inputs=inputs,
        theta_dot_max=float(c["theta_dot_max"]), x_dot_ref_max=float(c["x_dot_ref_max"]),
        x_dot_max=float(c["x_dot_max"]), mf_amplitude=float(c["mf_amplitude"]), mf_width=float(c["mf_width"]),
        io_rate_hz=float(c["io_rate_hz"]), dcn_rate_max_hz=float(c["dcn_rate_max_hz"]), teaching=str(c["teaching"]),
        opposite_reward=float(c["opposite_reward"]),
        io_dead_zone=float(c["io_dead_zone"]), io_full_scale=float(c["io_full_scale"]),
        io_tonic=_io_tonic(c), eligibility=_eligibility(c),
        dcn_noise_std=float(c["dcn_noise_std"]), pc_noise_std=float(c["pc_noise_std"]),
        steps_per_iteration=_window_steps(c["window_ms"], dt), closed_window=bool(c["closed_window"]),
        settle_steps=int(c["settle_steps"]), cf_gain=float(c["cf_gain"]), pf_balance=float(c["pf_balance"]),
        online_rate=_online_rate(c),
    )


def _online_rate(c: Mapping[str, Any]) -> float:
    rate = c["online_rate"]
    if isinstance(rate, bool) or not isinstance(rate, (int, float)) or not 0.0 < float(rate) <= 1.0:
        raise ConfigError("controller.cb.coding.online_rate", rate, "must be in (0, 1] (the task's learning rate "
                          "relative to babbling's)")
    if float(rate) != 1.0 and not c["io_tonic"]:
        raise ConfigError("controller.cb.coding.online_rate", rate, "needs coding.io_tonic=true: only the tonic "
                          "olive's change is in proportion to the error (the sign rule's is not scaled by it)")
    return float(rate)


def _io_tonic(c: Mapping[str, Any]) -> bool:
    tonic = c["io_tonic"]
    if not isinstance(tonic, bool):
        raise ConfigError("controller.cb.coding.io_tonic", tonic, "must be true or false")
    if tonic and (c["teaching"] != "climbing_fibre" or not float(c["io_full_scale"]) > 0):
        raise ConfigError("controller.cb.coding.io_tonic", tonic, "needs coding.teaching=climbing_fibre and "
                          "coding.io_full_scale > 0 (the error that moves the olive's rate to 0 or α_IO_max)")
    return tonic


def _eligibility(c: Mapping[str, Any]) -> str:
    eligibility = c["eligibility"]
    if eligibility not in ELIGIBILITIES:
        raise ConfigError("controller.cb.coding.eligibility", eligibility, f"choose one of {list(ELIGIBILITIES)}")
    if eligibility == "trace" and c["teaching"] != "climbing_fibre":
        raise ConfigError("controller.cb.coding.eligibility", eligibility,
                          "trace needs coding.teaching=climbing_fibre (the rule that pairs counts, not spike times)")
    return str(eligibility)


def _window_steps(window_ms: Any, dt: float) -> int:
    """The network steps (1 ms) of one prediction or teaching window: ``window_ms``, or the control period."""
    if window_ms is None:
        return int(round(dt * 1000))
    if isinstance(window_ms, bool) or not isinstance(window_ms, int) or not 10 <= window_ms <= 1000:
        raise ConfigError("controller.cb.coding.window_ms", window_ms, "must be null (the control period) or an "
                          "integer number of 1-ms steps in [10, 1000]")
    return window_ms


def smith_settings(s: Mapping[str, Any]) -> SmithSettings:
    """``controller.smith``, each value checked against its field's bounds (:class:`SmithSettings`)."""
    check_bounds(SmithSettings, s, "controller.smith", ConfigError)
    return SmithSettings(correction=str(s["correction"]), gain=float(s["gain"]),
                         position_prediction=bool(s["position_prediction"]), teach_with=str(s["teach_with"]),
                         learning=bool(s["learning"]), max_input_ratio=float(s["max_input_ratio"]),
                         e_pred_filter_periods=float(s["e_pred_filter_periods"]), use_e_pred=bool(s["use_e_pred"]),
                         predict=str(s["predict"]))


class ExactForwardModel:
    """ẋ = J(θ)·θ̇ of the true arm, in the cerebellum's place (the paper experiments' ``exact_cb`` baseline).

    With it the Smith loop predicts every command's motion, so it measures what a perfect cerebellum could
    give this loop and this DM: the ceiling of learning. It is exact for an ideal servo
    (``robot.lag_time_constant=0``); with the drives' lag the arm moves less than dt·J(θ)·θ̇ in the period
    after a change of command, which it does not know (the cerebellum, taught by the camera, could). It
    reads the robot's model, as only a baseline may, and learns nothing. Inputs and output are in units of
    the task speed, as the cerebellum's (:meth:`CerebellarSmithController._predict`)."""

    def __init__(self, robot: Any):
        self.robot = robot

    def predict(self, theta: np.ndarray, theta_dot: np.ndarray, x_dot_ref: np.ndarray) -> tuple[np.ndarray, None]:
        return self.robot.jacobian(theta) @ np.asarray(theta_dot, float), None

    def teach(self, *args: Any, **kwargs: Any) -> None:
        """Nothing to learn."""


def compile_cerebellum(cfg: Mapping[str, Any], ctx: ControllerContext) -> CompiledNetwork:
    """The cerebellum's network from ``controller.cb.network``, laid out for the robot's joints."""
    spec = network_spec_from_config(cfg["network"], key="controller.cb.network",
                                    dimensions={"joints": ctx.robot.n_joints})
    return compile_network(spec, ctx.seed)


def build_cerebellum(cfg: Mapping[str, Any], ctx: ControllerContext,
                     network: CompiledNetwork | None = None) -> CerebellarForwardModel:
    """A cerebellum at its initial state, on ``network`` (compiled from ``cfg`` and the seed when not given: a
    compiled network is never changed by the engines that run it, so one serves every controller)."""
    network = compile_cerebellum(cfg, ctx) if network is None else network
    coding = cb_coding(cfg["coding"], ctx.robot.lower, ctx.robot.upper, ctx.dt)
    lesion = NO_LESION if ctx.lesion is None else Lesion(str(ctx.lesion["kind"]), float(ctx.lesion["fraction"]))
    problem: str | None = None
    try:
        threads = ctx.threads.for_network(network.n_neurons)
        return CerebellarForwardModel(network, coding, ctx.seed, lesion, threads=threads)
    except ValueError as e:  # the MF assemblies do not match the inputs named
        problem = str(e)
    # raised outside the handler, so that the one line is ours alone (the handler's error would be its context)
    raise ConfigError("controller.cb.coding.inputs", list(coding.inputs), problem)


def cb_babbling(c: Mapping[str, Any]) -> CBBabbling:
    """``controller.cb.babbling`` checked, naming the key."""
    iterations, perturbation = c["iterations"], c["perturbation"]
    if isinstance(iterations, bool) or not isinstance(iterations, int) or not 0 <= iterations <= 1_000_000:
        raise ConfigError("controller.cb.babbling.iterations", iterations, "must be an integer in [0, 1000000]")
    if isinstance(perturbation, bool) or not isinstance(perturbation, (int, float)) or not 0 <= perturbation <= 2:
        raise ConfigError("controller.cb.babbling.perturbation", perturbation, "must be a number in [0, 2]")
    return CBBabbling(iterations, float(perturbation))


#: Where the cerebellum babbles: the DM's reliable region (centre, radius), or None for the whole workspace.
BabblingRegion = tuple[np.ndarray, float] | None


def babbling_region(dm_cfg: Mapping[str, Any]) -> BabblingRegion:
    """The DM's ``reliable_region`` as the cerebellum babbles over it: its disc, or None (both null) for a DM
    trusted over the whole workspace (``controller=dm``), which babbles over the joint ranges as its random
    targets are drawn there; one of the two null is refused, naming the key."""
    region = dm_cfg.get("reliable_region") or {}
    if region.get("center") is None and region.get("radius") is None:
        return None
    if region.get("center") is None or region.get("radius") is None:
        raise ConfigError("controller.dm.reliable_region", region, "the cerebellum babbles over it "
                          "(controller.cb.babbling.iterations > 0): give its center and radius, or both null "
                          "(the whole workspace)")
    return np.asarray(region["center"], float), float(region["radius"])


def babble(cb: CerebellarForwardModel, dm: DifferentialMap, babbling: CBBabbling, region: BabblingRegion,
           ctx: ControllerContext) -> None:
    """The cerebellum's developmental phase (:mod:`~cerebellum_lab.control.cerebellum_babbling`), timed."""
    where = "the whole workspace" if region is None else "the DM's reliable region"
    log.info(f"CB: babbling {babbling.iterations} iterations over {where}")
    started = time.perf_counter()
    margin = float(np.radians(float((ctx.robot_config or {}).get("workspace_margin_deg", 0.0))))
    centre, radius = (None, None) if region is None else region
    babble_cerebellum(cb, dm, ctx.robot, centre, radius, float(ctx.target_generator.speed), babbling,
                      ctx.seed, margin)
    log.info(f"CB: babbled in {time.perf_counter() - started:.1f} s")


@dataclass(frozen=True)
class PreparedSmith:
    """What ``controller=dm_cb`` is built from: the prepared DM, and the cerebellum as its babbling phase left
    it (its :meth:`~CerebellarForwardModel.snapshot`; None without a babbling phase: it starts untrained)."""

    dm: Any  # a PreparedDM
    network: CompiledNetwork  # the cerebellum's, compiled once from its spec and the seed
    babbled: CerebellumSnapshot | None


def prepare_dm_cb(cfg: Mapping[str, Any], ctx: ControllerContext, progress: bool = True) -> PreparedSmith:
    """The preparer of ``controller=dm_cb``: the DM loaded, found in the cache or trained, then the
    cerebellum's babbling phase with that DM (``controller.cb.babbling``), whose end state the factory restores.
    The settings are checked first, so that a bad value is one line before minutes of training."""
    from cerebellum_lab.control.dm_controller import prepared_dm

    smith_settings(cfg["smith"])
    babbling = cb_babbling(cfg["cb"]["babbling"])
    region = babbling_region(cfg["dm"]) if babbling.iterations else None
    cb = build_cerebellum(cfg["cb"], ctx)
    dm = prepared_dm(cfg["dm"], ctx, progress)
    if not babbling.iterations or cb.lesion.kind in ("io", "pf_plasticity"):  # a lesioned CB cannot learn
        return PreparedSmith(dm, cb.network, None)
    babble(cb, dm.fresh(ctx.seed, ctx.threads), babbling, region, ctx)
    return PreparedSmith(dm, cb.network, cb.snapshot())


def make_dm_cb(cfg: Mapping[str, Any], ctx: ControllerContext) -> Controller:
    """``controller=dm_cb`` from its preparation (``ctx.prepared``, a :class:`PreparedSmith`): a fresh DM with the
    prepared weights, a cerebellum compiled from its spec and seed, put in the babbled state; trains nothing."""
    prepared: PreparedSmith = ctx.prepared
    cb = build_cerebellum(cfg["cb"], ctx, prepared.network)
    if prepared.babbled is not None:
        cb.restore(prepared.babbled)
    cb.babbled_weights = cb.weight_state()
    return CerebellarSmithController(prepared.dm.fresh(ctx.seed, ctx.threads), cb, smith_settings(cfg["smith"]), ctx,
                                     prepared=prepared.dm)


register_controller("dm_cb", make_dm_cb, prepare=prepare_dm_cb)
__all__ = ["CerebellarSmithController", "PreparedSmith", "SmithSettings", "build_cerebellum", "cb_coding",
           "smith_settings"]
