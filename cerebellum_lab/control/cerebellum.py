"""The cellular cerebellum as a forward model: (θ, θ̇_cmd, ẋ_ref) → ẋ_cereb, learnt from e_pred.

Mossy fibres (MF) carry Gaussian receptive-field currents for the joint angles θ and the DM's command
θ̇_cmd (MF_JS) and the desired task velocity ẋ_ref (MF_TS); granule cells (GC) recode them sparsely;
Purkinje cells (PC) learn, through the plastic parallel fibres (GC → PC, antisymmetric STDP), to fire
in the states where the inferior olive (IO) signalled an error; PC inhibit the deep cerebellar nuclei
(DCN), which also receive all MF, and the DCN rates are decoded with the paper's equation

    ẋ_cereb_j = (Σ α_DCN+ − Σ α_DCN−) / (α_DCN_max · n_DCN) · ẋ_max_j.

The teaching signal follows the paper's IO rule: for degree of freedom j, the positive IO assembly
fires at α_IO_max when e_pred_j > 0 and the negative one when e_pred_j < 0 (IO firing is imposed,
as a rate, by forced spikes). A climbing-fibre spike (IO → PC, 500) makes its PC fire, so the GC
active just before potentiate (the antisymmetric rule's Δt > 0 branch).

Two readings the paper leaves open, both config values (``controller.cb.*``):

- ``teaching: push_pull`` (default) — plasticity is gated per PC by its climbing fibre ("PC synapses
  are only modulated when neurons in IO are active"): the PC assembly whose IO fired gets reward +1,
  the opposite PC assembly of the same DOF −1 (its GC-driven firing in that state is unlearnt), all
  others 0. ``gate`` gives the opposite assembly 0 instead; ``global`` applies NeMo's reward 1 to all.
  With ``gate``/``global`` both PC assemblies of a DOF only ever potentiate, drift to their bound and
  cancel; push-pull makes the pair a signed error-driven (LMS-like) learner.
- the sign of the PC → DCN wiring: a PC taught by the positive IO (prediction too low) must *raise*
  the prediction once it fires on its own, so it inhibits the NEGATIVE DCN assembly of its DOF
  (``projections.PC_DCN.connector.assembly_map`` in ``configs/network/cerebellum.yaml``). IO → DCN
  excites the DCN of the same sign, which raises the prediction while the error is signalled.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Annotated, Any

import numpy as np

from cerebellum_lab.control.base import (
    RECORD_OUTPUTS,
    PopulationChoice,
    SpikeRaster,
    WindowSpikes,
    window_rasters,
)
from cerebellum_lab.network.coding import (
    EncoderBank,
    GaussianEncoder,
    dcn_decode,
    firing_rates_hz,
    io_rates,
    regular_spike_mask,
)
from cerebellum_lab.network.compiler import CompiledNetwork
from cerebellum_lab.network.engine import Simulation
from cerebellum_lab.network.taught_plasticity import TaughtRule, TaughtRuleSettings
from cerebellum_lab.rng import named_rng
from cerebellum_lab.typed_config import POSITIVE, Bounds

TEACHING_MODES = ("push_pull", "gate", "global", "climbing_fibre")
ELIGIBILITIES = ("replay", "trace")
#: The variables the mossy fibres can carry, in the order of the MF assemblies: the joint angles θ
#: (m assemblies), the command θ̇_cmd (m) and the desired task velocity ẋ_ref (one per task DOF).
MF_INPUTS = ("theta", "theta_dot", "x_dot_ref")


def mossy_fibre_counts(n_joints: int, n_dof: int) -> dict[str, int]:
    """How many MF assemblies each of :data:`MF_INPUTS` takes: one per joint for θ and θ̇_cmd, one per task
    DOF (the DCN's assembly pairs) for ẋ_ref. The forward model reads the MF in this layout, and the pre-run
    check (``jobs.job_checks.check_mossy_fibres``) refuses a network that is not laid out so."""
    return {"theta": n_joints, "theta_dot": n_joints, "x_dot_ref": n_dof}


#: A bound several CBCoding fields share.
UP_TO_1000 = Bounds("must be in [0, 1000]", 0.0, 1e3)


@dataclass(frozen=True)
class CBCoding:
    """Ranges and rates of the cerebellum's input and output coding (units of the task speed, Hz, NeMo
    currents). No field has a default: every value comes from ``controller.cb.coding`` in the YAML."""

    theta_lower: tuple[float, ...]
    theta_upper: tuple[float, ...]
    inputs: tuple[str, ...]  # which of MF_INPUTS the MF carry, in assembly order
    theta_dot_max: Annotated[float, POSITIVE]  # θ̇/v coded by the MF θ̇ assemblies: [−max, max]
    x_dot_ref_max: Annotated[float, POSITIVE]  # ẋ_ref/v coded by the MF ẋ_ref assemblies
    x_dot_max: Annotated[float, POSITIVE]  # ẋ_max_j of the DCN decode equation
    mf_amplitude: Annotated[float, POSITIVE, Bounds("must be in (0, 1000] (NeMo current)", 0, 1e3, low_open=True)]
    mf_width: Annotated[float, POSITIVE]
    io_rate_hz: Annotated[float, POSITIVE, Bounds("at most one spike per 1-ms step", high=1000)]  # α_IO_max
    dcn_rate_max_hz: Annotated[float, POSITIVE]  # α_DCN_max
    teaching: Annotated[str, Bounds(f"choose one of {list(TEACHING_MODES)}", choices=TEACHING_MODES)]
    # NeMo's fixed point cannot hold a smaller reward than 0.001
    # push_pull: the reward of the opposite PC assembly of the taught DOF (≤ 0)
    opposite_reward: Annotated[float, Bounds("must be 0 or in [-10, -0.001]", -10.0, -1e-3, also=(0.0,))]
    # |e_pred| (in the CB's units: of the task speed) below this signals no error
    io_dead_zone: Annotated[float, UP_TO_1000]
    # 0: the paper's sign rule (α_IO_max for any error); > 0: α_IO_max·min(1, |e|/this)
    io_full_scale: Annotated[float, Bounds("must be in [0, 10] (0: sign rule)", 0.0, 10.0)]
    # the olive fires tonically at α_IO_max/2 on both assemblies of a DOF, the error moving them apart:
    # α± = α_IO_max/2·(1 ± clip(e/io_full_scale, −1, 1)) (needs io_full_scale > 0 and teaching climbing_fibre)
    io_tonic: bool
    # replay: a teaching window runs the network again on the state that made the prediction; trace: the
    # climbing-fibre rule pairs the error with the GC counts of the prediction's own window, kept as an
    # eligibility trace until the error is seen (needs teaching climbing_fibre; no network run to teach)
    eligibility: str
    # background current noise of the DCN: decorrelates the neurons of an assembly
    dcn_noise_std: Annotated[float, UP_TO_1000]
    # background current noise of the PC: dithers their all-or-none onset (0: the paper's)
    pc_noise_std: Annotated[float, UP_TO_1000]
    steps_per_iteration: int
    # steps run on a new input before each prediction or teaching window (no IO, no learning)
    settle_steps: Annotated[int, Bounds("must be an integer in [0, 1000]", 0, 1000, integer=True)]
    closed_window: bool  # teaching counts exactly the pairings of its own iteration (engine closed window)
    # teaching ``climbing_fibre`` (network.taught_plasticity): the change per (PF spike, CF spike) pair, and
    # the non-associative change per PF spike as a share of the balanced one (1: the common mode never drifts)
    cf_gain: Annotated[float, Bounds("must be in (0, 1] (weight per PF-CF pair)", 0.0, 1.0, low_open=True)]
    pf_balance: Annotated[float, Bounds("must be in [0, 4] (1: balanced)", 0.0, 4.0)]
    # the task's teaching error is scaled by this before it reaches the olive (babbling's is not): with the
    # tonic olive, whose change is ∝ the error, the task's learning rate relative to babbling's (1: the same)
    online_rate: float

    def __post_init__(self) -> None:
        if self.teaching not in TEACHING_MODES:
            raise ValueError(f"teaching {self.teaching!r}; choose one of {list(TEACHING_MODES)}")
        if self.eligibility not in ELIGIBILITIES:
            raise ValueError(f"eligibility {self.eligibility!r}; choose one of {list(ELIGIBILITIES)}")
        if self.eligibility == "trace" and self.teaching != "climbing_fibre":
            raise ValueError("eligibility trace needs teaching climbing_fibre")
        if self.io_tonic and (self.io_full_scale <= 0 or self.teaching != "climbing_fibre"):
            raise ValueError("io_tonic needs io_full_scale > 0 and teaching climbing_fibre")
        if not 0.0 < self.online_rate <= 1.0 or (self.online_rate != 1.0 and not self.io_tonic):
            raise ValueError(f"online_rate {self.online_rate}: must be in (0, 1], and 1 unless io_tonic")
        if not self.inputs or any(x not in MF_INPUTS for x in self.inputs) or len(set(self.inputs)) != len(self.inputs):
            raise ValueError(f"inputs {list(self.inputs)}; choose distinct names from {list(MF_INPUTS)}")


#: The paper's "cerebellar disfunctions", as lesions of the model (``lesion=`` in the config):
#: ``io`` no climbing-fibre teaching (the IO stays silent, so nothing is learnt); ``pf_plasticity`` the
#: IO still fires but GC → PC synapses cannot change; ``pc`` the Purkinje cells silenced (every synapse
#: onto and out of them cut); ``dcn`` the output cut (ẋ_cereb = 0); ``gc_fraction`` a random fraction
#: of the granule cells removed (every synapse onto and out of them cut).
LESIONS = ("none", "io", "pf_plasticity", "pc", "dcn", "gc_fraction")


@dataclass(frozen=True)
class Lesion:
    """Which part of the cerebellum is lesioned; ``fraction`` is the share of GC removed (gc_fraction)."""

    kind: str
    fraction: float

    def __post_init__(self) -> None:
        if self.kind not in LESIONS:
            raise ValueError(f"lesion {self.kind!r}; choose one of {list(LESIONS)}")
        if not 0.0 <= self.fraction < 1.0:
            raise ValueError(f"lesion fraction {self.fraction!r} must be in [0, 1)")

    @property
    def label(self) -> str:
        """``none``, ``io``, …, ``gc_fraction=0.5``: what a summary records."""
        return f"gc_fraction={self.fraction:g}" if self.kind == "gc_fraction" else self.kind


NO_LESION = Lesion("none", 0.0)


@dataclass(frozen=True)
class CerebellumSnapshot:
    """A cerebellum's whole mutable state (:meth:`CerebellarForwardModel.snapshot`): the engine's arrays, the
    positions of its IO-phase, DCN-noise and PC-noise generators, and its last prediction window."""

    engine: dict[str, np.ndarray]
    generators: tuple[dict[str, Any], ...]
    last_window: WindowSpikes
    last_trace: np.ndarray


class CerebellarForwardModel:
    """A compiled cerebellum network with its encoders; ``predict`` and ``teach`` run one iteration each."""

    def __init__(self, network: CompiledNetwork, coding: CBCoding, seed: int, lesion: Lesion = NO_LESION,
                 threads: int = 1):
        self.network = network
        self.coding = coding
        self.lesion = lesion
        m = len(coding.theta_lower)
        for population in ("MF", "PC", "IO", "DCN"):
            if population not in network.populations:
                raise ValueError(f"a cerebellum needs populations MF, GC, PC, IO, DCN; got {list(network.populations)}")
        mf = list(network.assemblies["MF"].values())
        self.n_dof = len(network.assemblies["DCN"]) // 2
        dims = mossy_fibre_counts(m, self.n_dof)
        expected = sum(dims[x] for x in coding.inputs)
        if len(mf) != expected:
            layout = ", ".join(f"{dims[x]} {x}" for x in coding.inputs)
            raise ValueError(f"MF needs {layout} assemblies (in that order) for inputs {list(coding.inputs)}; "
                             f"it has {len(mf)}")
        size = mf[0].size

        def encoder(lo: float, hi: float) -> GaussianEncoder:
            return GaussianEncoder(lo, hi, size, coding.mf_amplitude, coding.mf_width)

        ranges = {
            "theta": [(coding.theta_lower[j], coding.theta_upper[j]) for j in range(m)],
            "theta_dot": [(-coding.theta_dot_max, coding.theta_dot_max)] * m,
            "x_dot_ref": [(-coding.x_dot_ref_max, coding.x_dot_ref_max)] * self.n_dof,
        }
        self.encoders = [encoder(lo, hi) for name in coding.inputs for lo, hi in ranges[name]]
        self._mf = [a.as_slice() for a in mf]
        self._mf_bank = EncoderBank(self.encoders, self._mf)  # every MF current in one expression
        self._io = [a for a in network.assemblies["IO"].values()]
        self._pc = [a.as_slice() for a in network.assemblies["PC"].values()]
        self._dcn = [a.as_slice() for a in network.assemblies["DCN"].values()]
        self.simulation = Simulation.from_network(network, threads=threads)
        self._rng = named_rng(seed, "cb/io_phase")
        self._noise = named_rng(seed, "cb/dcn_noise")
        self._dcn_all = network.populations["DCN"].as_slice()
        self._dcn_bias = network.neurons.bias[self._dcn_all]
        self._pc_noise = named_rng(seed, "cb/pc_noise")  # its own stream: the DCN's is the same with or without
        self._pc_all = network.populations["PC"].as_slice()
        self._pc_bias = network.neurons.bias[self._pc_all]
        steps = coding.steps_per_iteration
        self._settle = int(coding.settle_steps)
        # rows 0 … settle−1: the settling steps; the window's steps follow
        self._istim = np.full((self._settle + steps, network.n_neurons), np.nan, np.float32)
        # forced firing (the IO's climbing-fibre spikes) for the same rows: none while settling
        self._fstim_rows = np.zeros((self._settle + steps, network.n_neurons), np.bool_)
        self._fstim = self._fstim_rows[self._settle:]
        self._reward = np.zeros(network.n_neurons, np.float32)
        #: every spike of the last prediction window (what the log records, recording.populations)
        self.last_window = WindowSpikes.empty()
        #: the spike count per neuron of the last prediction window: the eligibility trace its teaching pairs
        self.last_trace = np.zeros(network.n_neurons, np.int64)
        self._taught = self._taught_rule() if coding.teaching == "climbing_fibre" else None
        self._apply_lesion(seed)
        #: the weights before any learning, and after the babbling phase (set by whoever babbles it)
        self.initial_weights = self.weight_state()
        self.babbled_weights = self.initial_weights

    def _taught_rule(self) -> TaughtRule:
        """The climbing-fibre rule on the parallel fibres, balanced for the sign rule: in each teaching
        window one IO assembly of a DOF fires c_max = α_IO_max·T spikes per neuron, so a PC receives c_max/2 on
        average, and ``spike_gain = cf_gain·c_max/2·pf_balance`` (the bounds are the GC → PC rule's)."""
        table = self.network.stdp_table("GC_PC")
        if table is None:
            raise ValueError("teaching climbing_fibre needs a plastic GC_PC projection (its rule gives the bounds)")
        c_max = self.coding.io_rate_hz * self.coding.steps_per_iteration / 1000.0
        settings = TaughtRuleSettings(teacher_gain=self.coding.cf_gain,
                                      spike_gain=self.coding.cf_gain * c_max / 2.0 * self.coding.pf_balance,
                                      lower=float(table.bounds[0]), upper=float(table.bounds[1]))
        return TaughtRule(self.network, "GC_PC", "IO_PC", settings)

    def _apply_lesion(self, seed: int) -> None:
        """Cut the synapses of lesioned cells (a weight of exactly 0 stays 0: NeMo never revives it)."""
        cut = None
        populations = self.network.populations
        if self.lesion.kind == "pc":
            pc = populations["PC"]
            cut = pc.as_slice()
        elif self.lesion.kind == "gc_fraction" and self.lesion.fraction > 0:
            gc = populations["GC"]
            rng = named_rng(seed, "cb/lesion/gc")
            chosen = rng.choice(gc.size, size=int(round(self.lesion.fraction * gc.size)), replace=False)
            cut = gc.start + np.sort(chosen)
        if cut is None:
            return
        cells = np.zeros(self.network.n_neurons, np.bool_)
        cells[cut] = True
        synapses = self.network.synapses
        weights = self.simulation.weights.copy()
        weights[cells[synapses.source] | cells[synapses.target]] = 0.0
        self.simulation.set_weights(weights)

    def _set_mossy_fibres(self, theta: np.ndarray, theta_dot: np.ndarray, x_dot_ref: np.ndarray) -> None:
        given = {"theta": theta, "theta_dot": theta_dot, "x_dot_ref": x_dot_ref}
        values = np.concatenate([np.asarray(given[name], float).reshape(-1) for name in self.coding.inputs])
        self._mf_bank.write(self._istim, values)
        if self.coding.dcn_noise_std > 0:
            noise = self._noise.normal(0.0, self.coding.dcn_noise_std, (self._istim.shape[0], self._dcn_bias.size))
            self._istim[:, self._dcn_all] = self._dcn_bias[None, :] + noise.astype(np.float32)
        if self.coding.pc_noise_std > 0:
            noise = self._pc_noise.normal(0.0, self.coding.pc_noise_std, (self._istim.shape[0], self._pc_bias.size))
            self._istim[:, self._pc_all] = self._pc_bias[None, :] + noise.astype(np.float32)

    @property
    def window_currents(self) -> np.ndarray:
        """The external currents of the last window's steps (float32 [steps, N]), after its settling."""
        return self._istim[self._settle:]

    def drive(self, theta: np.ndarray, theta_dot: np.ndarray, x_dot_ref: np.ndarray) -> None:
        """Set the mossy fibres to a state and let the network settle on it (IO silent, no learning).

        The network carries over from the previous window, which was another state (or a teaching
        window with the IO firing); without settling, the first tens of ms of a window decode, or are
        paired with a teaching signal, while the GC and PC still answer the previous input."""
        self._set_mossy_fibres(theta, theta_dot, x_dot_ref)
        self._settle_on_input()

    def rasters(self, populations: PopulationChoice = RECORD_OUTPUTS) -> dict[str, SpikeRaster]:
        """{topic: SpikeRaster} of the chosen populations (``recording.populations``) in the last prediction
        window (its DCN by default)."""
        return window_rasters(self.network, self.last_window, populations)

    @property
    def last_window_start(self) -> int:
        """The network's absolute step at the first step of the last prediction window (its spikes' origin)."""
        return self.last_window.first_step

    @property
    def last_dcn_spikes(self) -> tuple[np.ndarray, np.ndarray]:
        """(absolute steps, network-wide neuron indices) of the DCN's spikes in the last prediction window."""
        dcn = self.network.populations["DCN"]
        mine = (self.last_window.neurons >= dcn.start) & (self.last_window.neurons < dcn.stop)
        return self.last_window.steps[mine], self.last_window.neurons[mine]

    def _settle_on_input(self) -> None:
        """The settling steps alone, in a call of their own (IO silent, no learning)."""
        if self._settle:
            self.simulation.run(self._settle, self._istim[: self._settle], None, learn=False)

    def predict(self, theta: np.ndarray, theta_dot: np.ndarray, x_dot_ref: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """ẋ_cereb for the command θ̇ at θ (IO silent, no learning); returns (ẋ_cereb, DCN rates in Hz).

        The settling (:meth:`drive`) and the window run in one engine call, the same steps as two calls
        (bit for bit); only the window's spikes are decoded."""
        self._set_mossy_fibres(theta, theta_dot, x_dot_ref)
        start = self.simulation.step + self._settle
        spikes = self.simulation.run(self._settle + self.coding.steps_per_iteration, self._istim, None, learn=False)
        in_window = spikes.steps >= start
        steps, neurons = spikes.steps[in_window], spikes.neurons[in_window]
        self.last_window = WindowSpikes(steps, neurons, int(start))
        counts = np.bincount(neurons, minlength=self.network.n_neurons)
        self.last_trace = counts
        rates = firing_rates_hz(counts, self.coding.steps_per_iteration)
        dcn = self.network.populations["DCN"]
        x_dot = np.array([
            dcn_decode(rates[self._dcn[2 * j]], rates[self._dcn[2 * j + 1]], self.coding.dcn_rate_max_hz,
                       self.coding.x_dot_max)
            for j in range(self.n_dof)
        ])
        if self.lesion.kind == "dcn":  # the output cut: the network runs, nothing leaves it
            x_dot = np.zeros(self.n_dof)
        return x_dot, rates[dcn.as_slice()]

    def io_signal(self, e_pred: np.ndarray) -> list[tuple[float, float]]:
        """(α_IO+, α_IO−) per DOF: the paper's sign rule (with the optional dead zone and graded size), or with
        ``io_tonic`` both assemblies at α_IO_max/2 moved apart by the error (their sum stays α_IO_max)."""
        e_pred = np.where(np.abs(e_pred) < self.coding.io_dead_zone, 0.0, e_pred)
        scale = self.coding.io_full_scale
        if self.coding.io_tonic:
            half = self.coding.io_rate_hz / 2.0
            return [(half * (1.0 + z), half * (1.0 - z)) for z in np.clip(e_pred / scale, -1.0, 1.0)]
        return [io_rates(float(e), self.coding.io_rate_hz * (1.0 if scale <= 0 else min(1.0, abs(float(e)) / scale)))
                for e in e_pred]

    def teach(self, theta: np.ndarray, theta_dot: np.ndarray, x_dot_ref: np.ndarray, e_pred: np.ndarray,
              trace: np.ndarray | None = None) -> None:
        """One teaching iteration: the state that made the prediction, the IO rule for its error, STDP.

        With ``eligibility: trace`` and the ``trace`` of the prediction (its :attr:`last_trace`), the climbing-fibre
        rule pairs the error with that window's counts and the network does not run (:meth:`_teach_trace`).
        The settling (IO silent, no learning) and the teaching window run in one engine call: the closed
        STDP window opens after the settling steps (``window_from``), bit for bit the two calls of
        :meth:`drive` and a window. Without a closed window (NeMo's rule) they stay two calls, since an
        open window would pair the settling steps too."""
        if self.coding.eligibility == "trace" and trace is not None:
            self._teach_trace(trace, np.asarray(e_pred, float))
            return
        self._set_mossy_fibres(theta, theta_dot, x_dot_ref)
        self._fstim_rows.fill(False)
        self._reward.fill(0.0)
        steps, settle = self.coding.steps_per_iteration, self._settle
        if self.lesion.kind == "io":  # no climbing fibre: the window passes, nothing is taught
            self.simulation.run(settle + steps, self._istim, None, learn=False)
            return
        for j, sign, io, mask in self._olive_trains(np.asarray(e_pred, float)):
            self._fstim[:, io.as_slice()] = mask
            self._reward[self._pc[2 * j + sign]] = 1.0
            if self.coding.teaching == "push_pull":
                self._reward[self._pc[2 * j + 1 - sign]] = self.coding.opposite_reward
        if self.lesion.kind == "pf_plasticity":  # the IO fires and drives PC and DCN; the PF cannot change
            self.simulation.run(settle + steps, self._istim, self._fstim_rows, learn=False)
            return
        if self._taught is not None:  # the climbing-fibre rule: the window's spikes, then the weights' change
            start = self.simulation.step + settle
            spikes = self.simulation.run(settle + steps, self._istim, self._fstim_rows, learn=False)
            self._taught.update(self.simulation, spikes.neurons[spikes.steps >= start])
            return
        if self.coding.closed_window:
            self.simulation.run(settle + steps, self._istim, self._fstim_rows, learn=True, closed_window=True,
                                window_from=settle)
        else:
            self._settle_on_input()
            self.simulation.run(steps, self.window_currents, self._fstim, learn=True)
        if self.coding.teaching == "global":
            self.simulation.apply_stdp(1.0)
        else:
            self.simulation.apply_stdp(self._reward)

    def _teach_trace(self, trace: np.ndarray, e_pred: np.ndarray) -> None:
        """The climbing-fibre rule on a kept window: the parallel fibres' counts of the prediction window, the
        IO's counts the rule would have forced for this error (the same regular trains and random phases as a
        teaching window). The granule cells do not see the IO, so a replayed window would give them (nearly)
        the same counts; the trace is exactly the activity that made the prediction."""
        if self.lesion.kind in ("io", "pf_plasticity"):
            return
        assert self._taught is not None  # CBCoding admits trace only with the climbing-fibre rule
        counts = np.array(trace, np.int64, copy=True)
        for io in self._io:
            counts[io.as_slice()] = 0
        for _, _, io, mask in self._olive_trains(e_pred):
            counts[io.as_slice()] = mask.sum(axis=0)
        self._taught.update_counts(self.simulation, counts)

    def _olive_trains(self, e_pred: np.ndarray) -> list[tuple[int, int, Any, np.ndarray]]:
        """(DOF, sign, IO assembly, its forced spikes [steps, neurons]) of every IO assembly the rule makes fire
        for ``e_pred``: regular trains at the rule's rate, each neuron at a random phase (one draw per assembly,
        in DOF and sign order, so a teaching window and a trace take the same stream)."""
        trains = []
        for j, (rate_pos, rate_neg) in enumerate(self.io_signal(e_pred)):
            for sign, rate in ((0, rate_pos), (1, rate_neg)):
                if rate <= 0:
                    continue
                io = self._io[2 * j + sign]
                phase = self._rng.random(io.size) * 1000.0 / rate
                trains.append((j, sign, io, regular_spike_mask(rate, self.coding.steps_per_iteration, io.size, phase)))
        return trains

    def weight_state(self) -> np.ndarray:
        """Every synapse's weight as the engine holds it (Q11.20 fixed point, input order): what learning
        changed, exactly, for :meth:`load_weight_state` of a cerebellum compiled from the same spec and seed."""
        return self.simulation.get_state()["weight_fixed"]

    def snapshot(self) -> CerebellumSnapshot:
        """Everything of this cerebellum that its runs change: the engine's state (neurons, weights, firing
        history, step), its generators' positions and its last window. :meth:`restore` on a cerebellum compiled
        from the same spec and seed makes it go on as this one would, bit for bit: a prepared babbling phase
        builds any number of controllers from it, and a probe puts the network back as it found it."""
        return CerebellumSnapshot(self.simulation.get_state(),
                                  tuple(g.bit_generator.state for g in self._generators()),
                                  self.last_window, self.last_trace.copy())

    def restore(self, snapshot: CerebellumSnapshot) -> None:
        """Take the state of another cerebellum of the same spec and seed (:meth:`snapshot`)."""
        self.simulation.set_state(snapshot.engine)  # copied into the engine's own arrays
        for generator, position in zip(self._generators(), snapshot.generators, strict=True):
            generator.bit_generator.state = position
        self.last_window = snapshot.last_window
        self.last_trace = snapshot.last_trace.copy()

    def _generators(self) -> tuple[np.random.Generator, ...]:
        return (self._rng, self._noise, self._pc_noise)

    def load_weight_state(self, weight_fixed: np.ndarray) -> None:
        """Take another cerebellum's :meth:`weight_state`, bit for bit; the network's state is left as it is."""
        state = self.simulation.get_state()
        if np.shape(weight_fixed) != state["weight_fixed"].shape:
            raise ValueError(f"weights of {np.shape(weight_fixed)} synapses for a cerebellum of "
                             f"{state['weight_fixed'].shape}: not the same network")
        state["weight_fixed"] = np.asarray(weight_fixed, np.int32)
        self.simulation.set_state(state)

    def pf_weights(self) -> np.ndarray:
        """The parallel-fibre (GC → PC) weights, for monitoring learning."""
        return self.simulation.weights[self.network.projections["GC_PC"].as_slice()]

    def pf_report(self) -> dict[str, float]:
        """The state of the parallel fibres: how many are dead (weight exactly 0, which NeMo's rule never
        revives), how many sit at the upper bound, and their mean weight."""
        w = self.pf_weights()
        upper = float(np.max(w)) if w.size else 0.0
        bound = self._pf_upper_bound()
        return {"n": int(w.size), "dead_fraction": float(np.mean(w == 0.0)) if w.size else 0.0,
                "saturated_fraction": float(np.mean(w >= bound)) if w.size and bound > 0 else 0.0,
                "mean_weight": float(np.mean(w)) if w.size else 0.0, "max_weight": upper}

    def _pf_upper_bound(self) -> float:
        table = self.network.stdp_table("GC_PC")
        return float(table.bounds[1]) if table is not None else 0.0
