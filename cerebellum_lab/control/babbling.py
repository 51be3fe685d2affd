"""Motor babbling: random joint-velocity commands whose observed effect trains the differential map.

Each iteration: choose a joint-velocity command θ̇ (a babbling *schedule*), hold it for one control
period on the plant, read the marker before and after through the camera, ẋ = Δx_camera / Δt, and
present (ẋ, θ) to the DM's input layer and θ̇ to its output layer for that iteration (STDP on). The
camera's delay does not matter here: babbling pairs each command with the motion it caused, as the
recorded babbling data of the paper are paired.

Two schedules:

- ``random`` — the paper's: each joint's velocity uniform in [−θ̇_max, θ̇_max], independently, every
  iteration; a command that would leave the joint range is reflected. Its visits to joint space are a
  random walk, which covers the range unevenly (the paper blames the DM's weak regions on this).
- ``coverage`` — the paper's future work asks for better babbling. Directions follow the golden-angle
  sequence (a low-discrepancy cover of the circle of joint-space directions, so every direction is
  trained evenly at every speed) with speeds from a van der Corput sequence, and a drift steers the arm
  toward the least-visited cell of a coarse grid over the joint range, so the time spent per region
  evens out.
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field

import numpy as np

GOLDEN_ANGLE = np.pi * (3.0 - np.sqrt(5.0))
STRATEGIES = ("random", "coverage")


def van_der_corput(k: int, base: int = 2) -> float:
    """The k-th element (k ≥ 1) of the base-``base`` van der Corput sequence in [0, 1)."""
    value, denominator = 0.0, 1.0
    while k:
        k, remainder = divmod(k, base)
        denominator *= base
        value += remainder / denominator
    return value


@dataclass
class BabblingSchedule:
    """Chooses the babbling commands; its state is a few numbers, saved in checkpoints."""

    strategy: str
    lower: np.ndarray
    upper: np.ndarray
    theta_dot_max: float
    dt: float
    grid: int = 6
    drift: float = 0.5
    k: int = 0
    visits: np.ndarray = field(default=None)  # type: ignore[assignment]

    def __post_init__(self) -> None:
        if self.strategy not in STRATEGIES:
            raise ValueError(f"babbling strategy {self.strategy!r}; choose one of {list(STRATEGIES)}")
        self.lower = np.asarray(self.lower, dtype=np.float64)
        self.upper = np.asarray(self.upper, dtype=np.float64)
        if self.visits is None:
            self.visits = np.zeros((self.grid,) * self.lower.size, dtype=np.int64)

    def _cell(self, theta: np.ndarray) -> tuple[int, ...]:
        fraction = (np.asarray(theta) - self.lower) / (self.upper - self.lower)
        return tuple(np.clip((fraction * self.grid).astype(int), 0, self.grid - 1))

    def _least_visited_direction(self, theta: np.ndarray) -> np.ndarray:
        counts = self.visits.astype(np.float64)
        cells = np.argwhere(counts == counts.min())
        centres = self.lower + (cells + 0.5) / self.grid * (self.upper - self.lower)
        scaled = (centres - theta) / (self.upper - self.lower)
        nearest = centres[np.argmin(np.einsum("ij,ij->i", scaled, scaled))]
        direction = (nearest - theta) / (self.upper - self.lower)
        norm = np.linalg.norm(direction)
        return direction / norm if norm > 0 else direction

    def command(self, theta: np.ndarray, rng: np.random.Generator) -> np.ndarray:
        """The next θ̇ (rad/s), never leaving the joint range within one period."""
        theta = np.asarray(theta, dtype=np.float64)
        self.k += 1
        self.visits[self._cell(theta)] += 1
        if self.strategy == "random":
            theta_dot = rng.uniform(-self.theta_dot_max, self.theta_dot_max, theta.size)
        else:
            angle = self.k * GOLDEN_ANGLE
            speed = self.theta_dot_max * (0.15 + 0.85 * van_der_corput(self.k))
            explore = np.array([np.cos(angle), np.sin(angle)])
            theta_dot = speed * explore + self.drift * speed * self._least_visited_direction(theta)
            peak = np.max(np.abs(theta_dot))
            if peak > self.theta_dot_max:
                theta_dot *= self.theta_dot_max / peak
        after = theta + theta_dot * self.dt
        return np.where((after < self.lower) | (after > self.upper), -theta_dot, theta_dot)

    def coverage(self) -> float:
        """Evenness of the visits over the joint grid: normalised entropy, 0 (one cell) … 1 (uniform)."""
        counts = self.visits.astype(np.float64).ravel()
        if counts.sum() == 0:
            return 0.0
        p = counts[counts > 0] / counts.sum()
        return float(-(p * np.log(p)).sum() / np.log(counts.size))

    def get_state(self) -> dict[str, np.ndarray]:
        return {"k": np.array(self.k, np.int64), "visits": self.visits.copy()}

    def set_state(self, state: dict[str, np.ndarray]) -> None:
        self.k = int(state["k"])
        self.visits = np.asarray(state["visits"], dtype=np.int64).copy()


def rng_state_json(rng: np.random.Generator) -> str:
    """A generator's state as JSON (checkpoints hold no pickle)."""
    return json.dumps(rng.bit_generator.state)


def restore_rng(rng: np.random.Generator, state_json: str) -> None:
    rng.bit_generator.state = json.loads(state_json)
