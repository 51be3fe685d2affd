"""Population coding: Gaussian receptive-field encoders and the rate decoders of the paper.

The paper's MF current (its equation for α_MF):

    α_{i,j}(t) = exp(−‖ψ_j − ψ_{i,j}‖² / (2 σ_j²))

for the value ψ_j given to assembly j and the preferred value ψ_{i,j} of its neuron i. The paper says
σ_j "is calculated based on the number of neurons per layer N_l and the range" [Ψ_min, Ψ_max] without
the formula; here preferred values are spread evenly over the range, ψ_i = Ψ_min + i·Δψ with
Δψ = (Ψ_max − Ψ_min)/(N_l − 1), and σ = width · Δψ (width = 1 by default: neighbouring tuning curves
cross at exp(−1/8) ≈ 0.88 of their peak, so any value drives about three neurons strongly). α is a
number in [0, 1]; as an Izhikevich current it is scaled by ``amplitude`` (NeMo units), which the
paper also leaves open.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np


@dataclass(frozen=True)
class GaussianEncoder:
    """Gaussian receptive fields of ``n`` neurons over [lo, hi]; values outside are clipped."""

    lo: float
    hi: float
    n: int
    amplitude: float = 1.0
    width: float = 1.0

    def __post_init__(self) -> None:
        if not (np.isfinite(self.lo) and np.isfinite(self.hi) and self.hi > self.lo):
            raise ValueError(f"encoder range needs finite lo < hi, got [{self.lo}, {self.hi}]")
        if self.n < 2:
            raise ValueError(f"an encoder needs at least 2 neurons, got {self.n}")
        if not self.width > 0:
            raise ValueError(f"encoder width must be > 0, got {self.width}")

    @cached_property
    def centres(self) -> np.ndarray:
        """Preferred values ψ_i (float64 [n], read-only). Computed once: a controller encodes every value
        of every control period with it (measured: ``linspace`` was 4 % of a paper experiment)."""
        centres = np.linspace(self.lo, self.hi, self.n)
        centres.setflags(write=False)
        return centres

    @cached_property
    def sigma(self) -> float:
        return self.width * (self.hi - self.lo) / (self.n - 1)

    def activation(self, value: float) -> np.ndarray:
        """α_i in [0, 1] for one value (float64 [n])."""
        if not np.isfinite(value):
            raise ValueError(f"cannot encode a non-finite value ({value})")
        clipped = min(max(float(value), self.lo), self.hi)
        return np.exp(-((clipped - self.centres) ** 2) / (2.0 * self.sigma**2))

    def currents(self, value: float) -> np.ndarray:
        """The input current of each neuron, amplitude·α_i (float32 [n])."""
        return (self.amplitude * self.activation(value)).astype(np.float32)

    def decode(self, counts: np.ndarray, default: float = np.nan) -> float:
        """Population-vector estimate Σ r_i ψ_i / Σ r_i from the assembly's spike counts.

        A silent assembly decodes to ``default``.
        """
        counts = np.asarray(counts, dtype=np.float64)
        if counts.shape != (self.n,):
            raise ValueError(f"expected {self.n} counts, got shape {counts.shape}")
        total = counts.sum()
        if total <= 0:
            return float(default)
        return float(counts @ self.centres / total)


class EncoderBank:
    """Several :class:`GaussianEncoder` of one size, evaluated in one NumPy expression, and written into
    the neurons they drive (``slices``: one per encoder, of a step's row of currents).

    Why: a controller encodes six to eight values every period, each into 20–50 neurons, so the per-call
    overhead of NumPy was most of the cost of encoding (measured: 56 µs per cerebellum call, three calls a
    control period). Row k of :meth:`currents` is ``encoders[k].currents(values[k])``, bit for bit: the same
    clip, and the same float64 operations in the same order, element by element (a test checks it).
    """

    def __init__(self, encoders: list[GaussianEncoder], slices: list[slice] | None = None) -> None:
        if not encoders or len({e.n for e in encoders}) != 1:
            raise ValueError(f"an encoder bank needs one or more encoders of one size, got "
                             f"{sorted({e.n for e in encoders})}")
        self.encoders = list(encoders)
        self.n = encoders[0].n
        self._slices = list(slices) if slices is not None else []
        if slices is not None and (len(self._slices) != len(encoders)
                                   or any(p.stop - p.start != self.n for p in self._slices)):
            raise ValueError(f"an encoder bank of {len(encoders)} encoders of {self.n} neurons needs as many "
                             f"slices of that size, got {self._slices}")
        # assemblies in order, back to back (every shipped layout): one block, one write
        back_to_back = all(a.stop == b.start for a, b in zip(self._slices, self._slices[1:], strict=False))
        self._block = slice(self._slices[0].start, self._slices[-1].stop) if self._slices and back_to_back else None
        self._lo = np.array([e.lo for e in encoders], np.float64)
        self._hi = np.array([e.hi for e in encoders], np.float64)
        self._centres = np.stack([e.centres for e in encoders])
        # each row's divisor and gain as the encoder computes them (Python floats, then float64: exact)
        self._two_sigma_sq = np.array([2.0 * e.sigma**2 for e in encoders], np.float64)[:, None]
        self._amplitude = np.array([e.amplitude for e in encoders], np.float64)[:, None]

    def currents(self, values: np.ndarray) -> np.ndarray:
        """amplitude·α of every encoder's neurons for its value (float32 [E, n])."""
        values = np.asarray(values, dtype=np.float64).reshape(-1)
        if values.shape != (len(self.encoders),):
            raise ValueError(f"expected {len(self.encoders)} values, got {values.size}")
        if not np.all(np.isfinite(values)):
            raise ValueError(f"cannot encode a non-finite value ({values[~np.isfinite(values)][0]})")
        clipped = np.minimum(np.maximum(values, self._lo), self._hi)[:, None]
        activation = np.exp(-((clipped - self._centres) ** 2) / self._two_sigma_sq)
        return (self._amplitude * activation).astype(np.float32)

    def write(self, rows: np.ndarray, values: np.ndarray, add: bool = False) -> None:
        """Every row of ``rows`` (float32 [steps, N]) gets the currents of ``values`` at the bank's slices:
        set, or added to what is there (``add``: the DM's input on top of its noise)."""
        if not self._slices:
            raise ValueError("this encoder bank was made without the slices it writes to")
        currents = self.currents(values)
        if self._block is not None:
            parts = [(self._block, currents.reshape(-1))]
        else:
            parts = list(zip(self._slices, currents, strict=True))
        for part, row in parts:
            if add:
                rows[:, part] += row
            else:
                rows[:, part] = row


def firing_rates_hz(counts: np.ndarray, n_steps: int, step_ms: float = 1.0) -> np.ndarray:
    """Spike counts over ``n_steps`` steps of ``step_ms`` → rates in Hz."""
    if n_steps <= 0:
        raise ValueError(f"n_steps must be > 0, got {n_steps}")
    return np.asarray(counts, dtype=np.float64) / (n_steps * step_ms * 1e-3)


def dcn_decode(rates_pos: np.ndarray, rates_neg: np.ndarray, rate_max_hz: float, x_dot_max: float) -> float:
    """The paper's DCN read-out for one degree of freedom j:

        ẋ_cereb_j = (Σ_i α_DCN+_{i,j} − Σ_i α_DCN−_{i,j}) / (α_DCN_max · n_DCN) · ẋ_max_j

    with the rates of the positive and negative DCN assemblies of that DOF (n_DCN neurons each).
    """
    rates_pos = np.asarray(rates_pos, dtype=np.float64)
    rates_neg = np.asarray(rates_neg, dtype=np.float64)
    if rates_pos.shape != rates_neg.shape or rates_pos.ndim != 1:
        raise ValueError(f"positive and negative DCN assemblies differ: {rates_pos.shape} vs {rates_neg.shape}")
    if not rate_max_hz > 0:
        raise ValueError(f"rate_max_hz must be > 0, got {rate_max_hz}")
    n_dcn = rates_pos.size
    return float((rates_pos.sum() - rates_neg.sum()) / (rate_max_hz * n_dcn) * x_dot_max)


def io_rates(e_pred: float, rate_max_hz: float) -> tuple[float, float]:
    """The paper's teaching rule for one DOF: (α_IO+, α_IO−) = (α_max, 0) if e_pred > 0,
    (0, α_max) if e_pred < 0, and (0, 0) at e_pred = 0."""
    if e_pred > 0:
        return rate_max_hz, 0.0
    if e_pred < 0:
        return 0.0, rate_max_hz
    return 0.0, 0.0


def regular_spike_mask(rate_hz: float, n_steps: int, n_neurons: int, phase: np.ndarray | None = None) -> np.ndarray:
    """Forced-firing pattern (bool [n_steps, n_neurons]) of a regular train at ``rate_hz``.

    Used to impose a firing rate on a population from outside (the IO's teaching signal): neuron k
    fires at steps where floor((t + phase_k)·rate·1 ms) increments. ``phase`` (in steps) staggers the
    neurons of an assembly so they do not fire in lockstep.
    """
    mask = np.zeros((n_steps, n_neurons), dtype=np.bool_)
    if rate_hz <= 0:
        return mask
    rate_per_step = rate_hz * 1e-3
    if rate_per_step > 1.0:
        raise ValueError(f"a rate of {rate_hz} Hz exceeds one spike per 1 ms step")
    phase = np.zeros(n_neurons) if phase is None else np.asarray(phase, dtype=np.float64)
    t = np.arange(n_steps + 1, dtype=np.float64)[:, None] + phase[None, :]
    counts = np.floor(t * rate_per_step + 1e-9)
    mask[:] = np.diff(counts, axis=0) > 0
    return mask
