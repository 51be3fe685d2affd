"""The differential map (DM): a two-layer spiking network that maps (ẋ, θ) to θ̇.

Training (motor babbling) presents, for one control iteration, the measured task-space velocity ẋ and
the joint angles θ to the input layer and the joint velocity θ̇ that caused them to the output layer,
each as Gaussian receptive-field currents, while the symmetric STDP rule strengthens the synapses
between co-active neurons. In control only the input is driven and θ̇ is read from the output
assemblies' spike counts over the iteration (population vector). Both layers get weak background
noise, so STDP also sees uncorrelated firing and weakens it (Bouganis & Shanahan 2010).

A differential map is linear in the magnitude of ẋ at a given θ (θ̇ = J⁺(θ)ẋ). The network codes
velocities inside the range that babbling explored; the controller therefore presents ẋ_ref scaled
to ``coding.reference_speed`` (a typical babbling speed) and scales the decoded θ̇ back by the same
factor. This keeps the map usable at any task speed without re-training.

Two input codes (``coding.input_code``):

- ``null`` — the paper's: n assemblies for the components of ẋ and m for the joint angles, each a
  one-dimensional Gaussian code (``configs/network/differential_map.yaml``). The output neuron sums
  what each input assembly taught it, so the map it can hold is a sum of a function of ẋ and one of
  θ, while θ̇ = J⁻¹(θ)ẋ is a product.
- :class:`ConjunctiveCode` — a gain field: one input population whose neurons are each tuned to a
  joint configuration (a cell of a grid over the joint range) *and* a direction of ẋ (a ring), their
  current the product of the two Gaussian tunings (as in posterior parietal cortex, where a
  neuron's response to a direction is scaled by the posture, Andersen et al. 1985; Salinas & Abbott
  1995). A neuron is active only when θ and the direction of ẋ are both near its preference, so
  what it teaches an output neuron belongs to one (θ, direction) pair and the output can hold any
  smooth function of both (``configs/network/dm_conjunctive.yaml``). The code carries the direction
  only; the speed is the reference speed's, in babbling too: a sample (ẋ, θ̇) is presented as
  (ẋ, θ̇)·v_ref/‖ẋ‖, exactly what the linearity the controller relies on says it is worth.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import asdict, dataclass
from typing import Annotated

import numpy as np

from cerebellum_lab.control.base import (
    RECORD_OUTPUTS,
    PopulationChoice,
    SpikeRaster,
    WindowSpikes,
    window_rasters,
)
from cerebellum_lab.network.coding import EncoderBank, GaussianEncoder
from cerebellum_lab.network.compiler import CompiledNetwork
from cerebellum_lab.network.engine import Simulation
from cerebellum_lab.rng import named_rng
from cerebellum_lab.typed_config import NON_NEGATIVE, POSITIVE, Bounds, check_bounds


def _value_error(key: str, value: object, allowed: str) -> ValueError:
    return ValueError(f"{key}={value!r}: {allowed}")


#: A receptive field's width, in spacings of the preferred values: beyond 10 every neuron codes everything.
SPACINGS = Bounds("must be in (0, 10] (spacings of the preferred values)", 0.0, 10.0, low_open=True)

#: NeMo's currents: 1000 drives an Izhikevich cell far past any rate it can fire (a typo, not a setting).
NEMO_CURRENT = Bounds("must be at most 1000 (NeMo current units)", high=1e3)


@dataclass(frozen=True)
class ConjunctiveCode:
    """A gain-field input code over (θ, direction of ẋ) pairs; see the module docstring.

    Neuron ``(i_1, …, i_m, d)`` (row-major over ``theta_grid``, then the direction: for 2 joints index
    ``(i·theta_grid[1] + j)·directions + d``) prefers the joint angles (ψ_1,i_1, …, ψ_m,i_m) of an even grid
    over the joint range, ends included (one axis per joint), and a direction of ẋ: in a plane the angle
    2π·d/directions (a ring), in a 3-D task space the d-th point of a Fibonacci sphere of ``directions``
    points (:func:`preferred_directions`). Its current is ``amplitude · exp(−Σ_k (θ_k − ψ_k)² / 2σ_k²) ·
    exp(−Δφ² / 2σ_φ²)`` with σ_k = ``theta_width`` grid spacings and σ_φ = ``direction_width`` direction
    spacings (the ring's 2π/directions, the sphere's √(4π/directions)); Δφ is the angle between ẋ and the
    preferred direction (in the plane wrapped to ±π).
    ``normalise: max`` divides the activations by their largest, so the best-tuned neuron always gets
    the full amplitude between grid points too (divisive normalisation); ``none`` leaves them.
    Babbling samples slower than ``min_speed`` (m/s) are not presented: their direction is mostly
    camera noise (≈ 2.5 mm/s per axis at 80 ms).
    """

    theta_grid: tuple[int, ...]  # checked with the robot's joints (dm_controller.input_code)
    directions: Annotated[int, Bounds("must be an integer in 3 … 360", 3, 360, integer=True)]
    theta_width: Annotated[float, SPACINGS]
    direction_width: Annotated[float, SPACINGS]
    normalise: Annotated[str, Bounds("choose one of ['max', 'none']", choices=("max", "none"))]
    min_speed: Annotated[float, Bounds("must be a speed in [0, 1) m/s", 0.0, 1.0, high_open=True)]

    NORMALISE = ("max", "none")

    def __post_init__(self) -> None:  # a code built by hand (a notebook) meets the config's bounds too
        if len(self.theta_grid) < 1 or any(int(n) < 2 for n in self.theta_grid):
            raise ValueError(f"theta_grid needs ≥ 2 cells per joint, got {list(self.theta_grid)}")
        check_bounds(ConjunctiveCode, asdict(self), "ConjunctiveCode", _value_error)

    @property
    def size(self) -> int:
        return int(np.prod(self.theta_grid)) * int(self.directions)


#: Conjunctive code: the activation (of the peak) below which an input neuron gets no background noise.
NOISE_FLOOR = 0.01


def preferred_directions(count: int, task_dim: int) -> np.ndarray:
    """``count`` unit vectors spread evenly over the directions of a ``task_dim``-D task space: the ring's
    angles 2π·d/count in a plane, the Fibonacci (golden-angle) sphere in 3-D, whose points each cover
    ≈ 4π/count sr (the most even spread a formula gives for any count; a geodesic grid exists only for
    12, 42, 162, … points)."""
    d = np.arange(count, dtype=float)
    if task_dim == 2:
        angle = 2.0 * np.pi * d / count
        return np.column_stack([np.cos(angle), np.sin(angle)])
    if task_dim != 3:
        raise ValueError(f"a conjunctive code's directions are a ring (2-D) or a sphere (3-D), not {task_dim}-D")
    z = 1.0 - (2.0 * d + 1.0) / count
    ring = np.sqrt(1.0 - z**2)
    azimuth = d * np.pi * (3.0 - np.sqrt(5.0))
    return np.column_stack([ring * np.cos(azimuth), ring * np.sin(azimuth), z])


def direction_spacing(count: int, task_dim: int) -> float:
    """The angle (rad) between neighbouring preferred directions: 2π/count on the ring, √(4π/count) on the sphere."""
    return 2.0 * np.pi / count if task_dim == 2 else float(np.sqrt(4.0 * np.pi / count))


class ConjunctiveEncoder:
    """The currents of a :class:`ConjunctiveCode` for (ẋ, θ) over a joint box, in a ``task_dim``-D task space."""

    def __init__(self, code: ConjunctiveCode, lower: tuple[float, ...], upper: tuple[float, ...], amplitude: float,
                 task_dim: int = 2):
        if len(code.theta_grid) != len(lower):
            raise ValueError(f"theta_grid has {len(code.theta_grid)} entries for {len(lower)} joints")
        self.code, self.amplitude, self.task_dim = code, float(amplitude), int(task_dim)
        self.lower, self.upper = np.asarray(lower, float), np.asarray(upper, float)
        self.axes = [np.linspace(lo, hi, int(n)) for lo, hi, n in zip(self.lower, self.upper, code.theta_grid,
                                                                          strict=True)]
        self.sigmas = [code.theta_width * (axis[1] - axis[0]) for axis in self.axes]
        # the ring's angles (the plane's code, computed as it always was) or the sphere's unit vectors
        self.preferred_directions = (2.0 * np.pi * np.arange(code.directions) / code.directions
                                     if self.task_dim == 2 else preferred_directions(code.directions, self.task_dim))
        # the plane's σ as it was always computed (w·2π/n, not w·(2π/n): one ulp apart for some n)
        self.direction_sigma = (code.direction_width * 2.0 * np.pi / code.directions if self.task_dim == 2
                                else code.direction_width * direction_spacing(code.directions, self.task_dim))

    def direction_offsets(self, x_dot: np.ndarray) -> np.ndarray:
        """The angle (rad) between ẋ and each preferred direction (in the plane signed, wrapped to ±π)."""
        if self.task_dim == 2:
            return np.angle(np.exp(1j * (np.arctan2(x_dot[1], x_dot[0]) - self.preferred_directions)))
        unit = x_dot[: self.task_dim] / float(np.linalg.norm(x_dot[: self.task_dim]))
        return np.arccos(np.clip(self.preferred_directions @ unit, -1.0, 1.0))

    def activation(self, x_dot: np.ndarray, theta: np.ndarray) -> np.ndarray:
        """α in [0, 1] per neuron (float64 [size]); all zero for ẋ = 0 (no direction)."""
        x_dot, theta = np.asarray(x_dot, float), np.clip(np.asarray(theta, float), self.lower, self.upper)
        if not (np.all(np.isfinite(x_dot)) and np.all(np.isfinite(theta))):
            raise ValueError(f"cannot encode non-finite values (ẋ {x_dot}, θ {theta})")
        if not np.any(x_dot):
            return np.zeros(self.code.size)
        posture = np.ones(1)
        for value, axis, sigma in zip(theta, self.axes, self.sigmas, strict=True):
            posture = np.outer(posture, np.exp(-((value - axis) ** 2) / (2.0 * sigma**2))).ravel()
        offset = self.direction_offsets(x_dot)
        alpha = np.outer(posture, np.exp(-(offset**2) / (2.0 * self.direction_sigma**2))).ravel()
        if self.code.normalise == "max":
            alpha = alpha / alpha.max()
        return alpha

    def currents(self, x_dot: np.ndarray, theta: np.ndarray) -> np.ndarray:
        return (self.amplitude * self.activation(x_dot, theta)).astype(np.float32)


@dataclass(frozen=True)
class DMCoding:
    """How values become currents and spikes become values (all SI units).

    No field has a default: the YAML (``configs/controller/dm.yaml`` or ``dm_paper.yaml``, ``coding:``) is
    the one source of every number, built by ``control.dm_controller.dm_coding``. Hydra's schema of
    ``coding`` is made from this class (``config/schema.DMCodingConfig``, less the joint range and the
    period's steps, which the robot gives), and that of ``input_code`` from :class:`ConjunctiveCode` (plus
    its ``kind``), so a field is declared here once.
    """

    x_dot_max: Annotated[float, POSITIVE]  # m/s: the ẋ assemblies code [−x_dot_max, x_dot_max]
    theta_lower: tuple[float, ...]  # rad: the θ assemblies code the joint ranges
    theta_upper: tuple[float, ...]
    theta_dot_max: Annotated[float, POSITIVE]  # rad/s: the θ̇ assemblies code [−theta_dot_max, theta_dot_max]
    input_amplitude: Annotated[float, POSITIVE, NEMO_CURRENT]  # peak receptive-field current (NeMo units)
    output_amplitude: Annotated[float, POSITIVE, NEMO_CURRENT]  # peak teaching current of the output layer
    width: Annotated[float, POSITIVE]  # σ in units of the spacing between preferred values
    noise_std: Annotated[float, NON_NEGATIVE, NEMO_CURRENT]  # background current noise, every neuron, every step
    steps_per_iteration: int  # 1-ms network steps per control period
    reference_speed: Annotated[float, NON_NEGATIVE]  # m/s; 0 → present ẋ_ref unscaled
    input_code: ConjunctiveCode | None  # None: the paper's separate ẋ and θ assemblies
    task_dim: int  # the task space's dimension (the robot's: 2 the camera's plane, 3 the spatial arm's world)

    def __post_init__(self) -> None:  # a coding built by hand (a notebook) meets the config's bounds too
        # the noise is drawn as σ·z (not Generator.normal, which refused σ < 0 itself): refused here
        check_bounds(DMCoding, {k: v for k, v in asdict(self).items() if k != "input_code"}, "DMCoding",
                     _value_error)

    def check(self, key: str, error: Callable[..., Exception]) -> None:
        """The checks across fields (each field's own range is declared with it)."""
        if self.input_code is not None and not self.reference_speed > 0:
            raise error(f"{key}.reference_speed", self.reference_speed,
                        "the conjunctive input code codes the direction only: it needs a reference speed > 0")


class DifferentialMap:
    """A compiled DM network with its encoders; one ``train``/``infer`` call per control iteration."""

    INPUT, OUTPUT = "input", "output"

    def __init__(self, network: CompiledNetwork, coding: DMCoding, seed: int, threads: int = 1):
        self.network = network
        self.coding = coding
        self.conjunctive = coding.input_code is not None
        self._check_layout()
        n_dims = len(coding.theta_lower)
        if self.conjunctive:
            self.x_dot_encoders, self.theta_encoders = [], []
            self.input_encoder = ConjunctiveEncoder(coding.input_code, coding.theta_lower, coding.theta_upper,
                                                    coding.input_amplitude, coding.task_dim)
        else:
            self.x_dot_encoders = [
                GaussianEncoder(-coding.x_dot_max, coding.x_dot_max, self._size(self.INPUT), coding.input_amplitude,
                                coding.width) for _ in range(self.n_task)
            ]
            self.theta_encoders = [
                GaussianEncoder(coding.theta_lower[j], coding.theta_upper[j], self._size(self.INPUT),
                                coding.input_amplitude, coding.width) for j in range(n_dims)
            ]
        self.theta_dot_encoders = [
            GaussianEncoder(-coding.theta_dot_max, coding.theta_dot_max, self._size(self.OUTPUT),
                            coding.output_amplitude, coding.width) for _ in range(n_dims)
        ]
        self.simulation = Simulation.from_network(network, threads=threads)
        #: every spike of the last inference window (what the log records, recording.populations)
        self.last_window = WindowSpikes.empty()
        self.noise_rng = named_rng(seed, "dm/background_noise")
        self._istim = np.empty((coding.steps_per_iteration, network.n_neurons), np.float32)
        self._noise = np.empty(self._istim.shape, np.float64)  # the background noise's draws (paper's code)
        self._input_slices = [a.as_slice() for a in network.assemblies[self.INPUT].values()]
        # the paper's code: the ẋ then θ encoders in one expression (bit for bit theirs)
        self._input_bank = None if self.conjunctive else EncoderBank(
            self.x_dot_encoders + self.theta_encoders, self._input_slices[: self.n_task + n_dims])
        self._output_slices = [a.as_slice() for a in network.assemblies[self.OUTPUT].values()]
        inputs = network.populations[self.INPUT]
        self._outside_input = np.setdiff1d(np.arange(network.n_neurons), np.arange(inputs.start, inputs.stop))

    # --- layout -----------------------------------------------------------------------------------
    def _size(self, population: str) -> int:
        return next(iter(self.network.assemblies[population].values())).size

    @property
    def n_task(self) -> int:
        if self.conjunctive:
            return self.coding.task_dim  # the directions' ring (a plane) or sphere (3-D)
        return len(self.network.assemblies[self.INPUT]) - len(self.coding.theta_lower)

    def _check_layout(self) -> None:
        for population in (self.INPUT, self.OUTPUT):
            if population not in self.network.populations:
                raise ValueError(
                    f"a DM network needs populations 'input' and 'output', got {list(self.network.populations)}"
                )
        m = len(self.coding.theta_lower)
        n_in, n_out = len(self.network.assemblies[self.INPUT]), len(self.network.assemblies[self.OUTPUT])
        if self.conjunctive:
            code, size = self.coding.input_code, self.network.populations[self.INPUT].size
            if n_out != m or size != code.size:
                grid = " × ".join(str(n) for n in code.theta_grid)
                raise ValueError(
                    f"a conjunctive DM for {m} joints needs an input population of {grid} × {code.directions} = "
                    f"{code.size} neurons and {m} output assemblies; the network has {size} and {n_out}"
                )
            return
        if n_out != m or n_in <= m:
            raise ValueError(
                f"a DM for {m} joints needs n + {m} input assemblies (ẋ then θ) and {m} output assemblies; "
                f"the network has {n_in} and {n_out}"
            )

    # --- one iteration ----------------------------------------------------------------------------
    def _fill_input(self, x_dot: np.ndarray, theta: np.ndarray) -> None:
        if self.conjunctive:
            self._fill_conjunctive(x_dot, theta)
            return
        # Generator.normal(0, σ) is 0 + σ·z, z its standard normal draws in order: the same draws into a
        # buffer kept between calls, scaled, then cast as astype would (the same floats; no new arrays)
        noise = self._noise
        self.noise_rng.standard_normal(out=noise)
        np.multiply(noise, self.coding.noise_std, out=noise)
        noise += 0.0
        np.copyto(self._istim, noise, casting="same_kind")
        values = np.concatenate([np.asarray(x_dot, float).reshape(-1)[: self.n_task],
                                 np.asarray(theta, float).reshape(-1)[: len(self.theta_encoders)]])
        self._input_bank.write(self._istim, values, add=True)

    def _fill_conjunctive(self, x_dot: np.ndarray, theta: np.ndarray) -> None:
        """The gain-field input. Background noise goes to the output layer and to the input neurons the
        sample drives (activation ≥ :data:`NOISE_FLOOR`): an input neuron far from every preference gets
        at most 0.4 units (NeMo) of current and, with the noise alone (σ = 2), a regular-spiking neuron
        stays ~5 σ of its membrane fluctuation below threshold (≈ 0.004 spikes per iteration over all of
        them): drawing its noise would cost three quarters of the iteration's random numbers and change
        nothing the network does."""
        steps, noise = self._istim.shape[0], np.float32(self.coding.noise_std)
        self._istim.fill(0.0)
        start = self._input_slices[0].start
        currents = self.input_encoder.currents(x_dot, theta)
        driven = np.flatnonzero(currents >= np.float32(NOISE_FLOOR * self.coding.input_amplitude))
        noisy = np.concatenate([start + driven, self._outside_input])
        self._istim[:, noisy] = self.noise_rng.standard_normal((steps, noisy.size), dtype=np.float32) * noise
        self._istim[:, start + driven] += currents[driven]

    def presented(self, x_dot: np.ndarray, theta_dot: np.ndarray) -> tuple[np.ndarray, np.ndarray] | None:
        """The babbling sample as the input code presents it: unchanged for the paper's code; scaled to
        the reference speed for the conjunctive code (None: too slow to have a direction)."""
        if not self.conjunctive:
            return x_dot, theta_dot
        speed = float(np.linalg.norm(x_dot))
        if speed <= 0 or speed < self.coding.input_code.min_speed:
            return None
        scale = self.coding.reference_speed / speed if self.coding.reference_speed > 0 else 1.0
        return np.asarray(x_dot, float) * scale, np.asarray(theta_dot, float) * scale

    def train(self, x_dot: np.ndarray, theta: np.ndarray, theta_dot: np.ndarray,
              reward: float = 1.0) -> np.ndarray | None:
        """Present one babbling sample for an iteration with STDP on; returns the spike counts.

        ``reward`` scales this iteration's STDP change (NeMo's ``applyStdp(reward)``); babbling's
        novelty weighting sets it (``babbling.novelty``), 1 otherwise. A sample the input code does not
        present (:meth:`presented`) runs nothing and returns None.
        """
        sample = self.presented(x_dot, theta_dot)
        if sample is None:
            return None
        x_dot, theta_dot = sample
        self._fill_input(x_dot, theta)
        for j, encoder in enumerate(self.theta_dot_encoders):
            self._istim[:, self._output_slices[j]] += encoder.currents(float(theta_dot[j]))
        spikes = self.simulation.run(self.coding.steps_per_iteration, self._istim, learn=True)
        self.simulation.apply_stdp(float(reward))
        return spikes.counts

    def rasters(self, populations: PopulationChoice = RECORD_OUTPUTS) -> dict[str, SpikeRaster]:
        """{topic: SpikeRaster} of the chosen populations (``recording.populations``) in the last inference
        window (its output layer by default)."""
        return window_rasters(self.network, self.last_window, populations)

    def infer(self, x_dot: np.ndarray, theta: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """θ̇ for (ẋ, θ): drive the input only, decode the output; returns (θ̇, output counts).

        ẋ is scaled to ``reference_speed`` before encoding and θ̇ scaled back (the map is linear in
        |ẋ|). A silent output assembly decodes to 0 rad/s.
        """
        x_dot = np.asarray(x_dot, dtype=np.float64)
        scale = 1.0
        speed = float(np.linalg.norm(x_dot))
        if self.coding.reference_speed > 0 and speed > 0:
            scale = speed / self.coding.reference_speed
            x_dot = x_dot / scale
        self._fill_input(x_dot, theta)
        start = self.simulation.step
        spikes = self.simulation.run(self.coding.steps_per_iteration, self._istim, learn=False)
        self.last_window = WindowSpikes(spikes.steps, spikes.neurons, int(start))
        counts = spikes.counts
        theta_dot = np.array(
            [encoder.decode(counts[s], default=0.0) for encoder, s in zip(self.theta_dot_encoders, self._output_slices,
                                                                            strict=True)]
        )
        return theta_dot * scale, counts[self.network.populations[self.OUTPUT].as_slice()]
