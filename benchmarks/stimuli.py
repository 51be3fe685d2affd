"""The cerebellum's stimulus of the engine and scale benchmarks (no thread setting of its own: importing
it leaves ``NUMBA_NUM_THREADS`` as the caller set it)."""

from __future__ import annotations

import numpy as np

from cerebellum_lab.network.coding import GaussianEncoder, regular_spike_mask
from cerebellum_lab.network.compiler import CompiledNetwork

MF_AMPLITUDE = 40.0  # controller.cb.coding.mf_amplitude of configs/controller/dm_cb.yaml
IO_RATE_HZ = 50.0  # controller.cb.coding.io_rate_hz of configs/controller/dm_cb.yaml


def cerebellum_stimuli(
    net: CompiledNetwork, n_iterations: int, seed: int = 1
) -> list[tuple[np.ndarray, np.ndarray, np.ndarray]]:
    """Per 80-step iteration (istim, fstim, reward), as ``CerebellarForwardModel.teach`` builds them.

    MF: Gaussian receptive-field currents (amplitude 40, width 1), one value per MF assembly drawn
    uniformly over the encoder's range [0, 1], held for the iteration; other neurons at their bias.
    IO: one assembly of each DOF (x, y: half of the four) forced at 50 Hz, staggered phases, the sign
    drawn per iteration. Reward (float32 per neuron, the push-pull rule): +1 on the PC assembly whose IO
    fired, -1 on the opposite assembly of its DOF, 0 elsewhere.
    """
    rng = np.random.default_rng(seed)
    n = net.n_neurons
    mf = list(net.assemblies["MF"].values())
    io = list(net.assemblies["IO"].values())
    pc = list(net.assemblies["PC"].values())
    encoders = [GaussianEncoder(0.0, 1.0, a.size, MF_AMPLITUDE, 1.0) for a in mf]
    out = []
    for _ in range(n_iterations):
        istim = np.full((80, n), np.nan, np.float32)
        for encoder, part in zip(encoders, mf, strict=True):
            istim[:, part.as_slice()] = encoder.currents(float(rng.random()))
        fstim = np.zeros((80, n), bool)
        reward = np.zeros(n, np.float32)
        for j in range(len(io) // 2):
            sign = int(rng.integers(2))
            assembly = io[2 * j + sign]
            phase = rng.random(assembly.size) * 1000.0 / IO_RATE_HZ
            fstim[:, assembly.as_slice()] = regular_spike_mask(IO_RATE_HZ, 80, assembly.size, phase)
            reward[pc[2 * j + sign].as_slice()] = 1.0
            reward[pc[2 * j + 1 - sign].as_slice()] = -1.0
        out.append((istim, fstim, reward))
    return out
