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
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from cerebellum_lab.network.coding import GaussianEncoder
from cerebellum_lab.network.compiler import CompiledNetwork
from cerebellum_lab.network.engine import Simulation
from cerebellum_lab.rng import named_rng


@dataclass(frozen=True)
class DMCoding:
    """How values become currents and spikes become values (all SI units).

    No field has a default: the YAML (``configs/controller/dm.yaml``, ``coding:``) is the one source of
    every number, built by ``control.dm_controller.dm_coding``.
    """

    x_dot_max: float  # m/s: the ẋ assemblies code [−x_dot_max, x_dot_max]
    theta_lower: tuple[float, ...]  # rad: the θ assemblies code the joint ranges
    theta_upper: tuple[float, ...]
    theta_dot_max: float  # rad/s: the θ̇ assemblies code [−theta_dot_max, theta_dot_max]
    input_amplitude: float  # peak receptive-field current (NeMo units)
    output_amplitude: float  # peak teaching current of the output layer in training
    width: float  # σ in units of the spacing between preferred values
    noise_std: float  # background current noise, every neuron, every step
    steps_per_iteration: int  # 1-ms network steps per control period
    reference_speed: float  # m/s; 0 → present ẋ_ref unscaled


class DifferentialMap:
    """A compiled DM network with its encoders; one ``train``/``infer`` call per control iteration."""

    INPUT, OUTPUT = "input", "output"

    def __init__(self, network: CompiledNetwork, coding: DMCoding, seed: int):
        self.network = network
        self.coding = coding
        self._check_layout()
        n_dims = len(coding.theta_lower)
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
        self.simulation = Simulation.from_network(network)
        self.noise_rng = named_rng(seed, "dm/background_noise")
        self._istim = np.empty((coding.steps_per_iteration, network.n_neurons), np.float32)
        self._input_slices = [a.as_slice() for a in network.assemblies[self.INPUT].values()]
        self._output_slices = [a.as_slice() for a in network.assemblies[self.OUTPUT].values()]

    # --- layout -----------------------------------------------------------------------------------
    def _size(self, population: str) -> int:
        return next(iter(self.network.assemblies[population].values())).size

    @property
    def n_task(self) -> int:
        return len(self.network.assemblies[self.INPUT]) - len(self.coding.theta_lower)

    def _check_layout(self) -> None:
        for population in (self.INPUT, self.OUTPUT):
            if population not in self.network.populations:
                raise ValueError(
                    f"a DM network needs populations 'input' and 'output', got {list(self.network.populations)}"
                )
        m = len(self.coding.theta_lower)
        n_in, n_out = len(self.network.assemblies[self.INPUT]), len(self.network.assemblies[self.OUTPUT])
        if n_out != m or n_in <= m:
            raise ValueError(
                f"a DM for {m} joints needs n + {m} input assemblies (ẋ then θ) and {m} output assemblies; "
                f"the network has {n_in} and {n_out}"
            )

    # --- one iteration ----------------------------------------------------------------------------
    def _fill_input(self, x_dot: np.ndarray, theta: np.ndarray) -> None:
        self._istim[:] = self.noise_rng.normal(0.0, self.coding.noise_std, self._istim.shape).astype(np.float32)
        for k, encoder in enumerate(self.x_dot_encoders):
            self._istim[:, self._input_slices[k]] += encoder.currents(float(x_dot[k]))
        for j, encoder in enumerate(self.theta_encoders):
            self._istim[:, self._input_slices[self.n_task + j]] += encoder.currents(float(theta[j]))

    def train(self, x_dot: np.ndarray, theta: np.ndarray, theta_dot: np.ndarray) -> np.ndarray:
        """Present one babbling sample for an iteration with STDP on; returns the spike counts."""
        self._fill_input(x_dot, theta)
        for j, encoder in enumerate(self.theta_dot_encoders):
            self._istim[:, self._output_slices[j]] += encoder.currents(float(theta_dot[j]))
        spikes = self.simulation.run(self.coding.steps_per_iteration, self._istim, learn=True)
        self.simulation.apply_stdp(1.0)
        return spikes.counts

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
        spikes = self.simulation.run(self.coding.steps_per_iteration, self._istim, learn=False)
        counts = spikes.counts
        theta_dot = np.array(
            [encoder.decode(counts[s], default=0.0) for encoder, s in zip(self.theta_dot_encoders, self._output_slices,
                                                                            strict=True)]
        )
        return theta_dot * scale, counts[self.network.populations[self.OUTPUT].as_slice()]
