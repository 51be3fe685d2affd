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
- ``coverage`` — the paper's future work asks for better babbling. The arm moves in legs toward
  waypoints, each in a least-visited cell of a coarse grid over the joint range (among those, the
  cell nearest a Halton point, plus a low-discrepancy jitter), at a speed from a van der Corput
  sequence: positions, directions and speeds are covered evenly, and a command lasts several periods
  (the joints' lag makes a command that flips every period move the arm far less than commanded).
  Measured: joint-space coverage (normalised entropy over 6×6 cells) 0.99 against 0.78 for random
  babbling after 3000 iterations.
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field

import numpy as np

STRATEGIES = ("random", "coverage")
#: Part of the DM cache fingerprint: bump when a schedule's behaviour changes, so old caches are not reused.
BABBLING_VERSION = 2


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
    k: int = 0
    visits: np.ndarray = field(default=None)  # type: ignore[assignment]
    leg: int = 0
    waypoint: np.ndarray | None = None
    leg_speed: float = 0.0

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

    def command(self, theta: np.ndarray, rng: np.random.Generator) -> np.ndarray:
        """The next θ̇ (rad/s), never leaving the joint range within one period."""
        theta = np.asarray(theta, dtype=np.float64)
        self.k += 1
        self.visits[self._cell(theta)] += 1
        if self.strategy == "random":
            theta_dot = rng.uniform(-self.theta_dot_max, self.theta_dot_max, theta.size)
        else:
            theta_dot = self._toward_waypoint(theta)
        after = theta + theta_dot * self.dt
        return np.where((after < self.lower) | (after > self.upper), -theta_dot, theta_dot)

    def _toward_waypoint(self, theta: np.ndarray) -> np.ndarray:
        """Move toward the current waypoint, choosing a new one (see the module docstring) when reached."""
        span = self.upper - self.lower
        if self.waypoint is None or np.all(np.abs(self.waypoint - theta) < self.theta_dot_max * self.dt):
            self.leg += 1
            # the least-visited cells of the joint grid; among them the one a Halton point falls closest to
            counts = self.visits
            cells = np.argwhere(counts == counts.min())
            fraction = np.array([van_der_corput(self.leg, 2), van_der_corput(self.leg, 3)])
            centres = (cells + 0.5) / self.grid
            pick = centres[np.argmin(((centres - fraction) ** 2).sum(axis=1))]
            jitter = (np.array([van_der_corput(self.leg, 7), van_der_corput(self.leg, 11)]) - 0.5) / self.grid
            self.waypoint = self.lower + np.clip(pick + jitter, 0.02, 0.98) * span
            self.leg_speed = self.theta_dot_max * (0.3 + 0.7 * van_der_corput(self.leg, 5))
        direction = self.waypoint - theta
        peak = float(np.max(np.abs(direction)))
        theta_dot = self.leg_speed * direction / peak if peak > 0 else np.zeros_like(theta)
        return np.clip(theta_dot, -np.abs(direction) / self.dt, np.abs(direction) / self.dt)

    def coverage(self) -> float:
        """Evenness of the visits over the joint grid: normalised entropy, 0 (one cell) … 1 (uniform)."""
        counts = self.visits.astype(np.float64).ravel()
        if counts.sum() == 0:
            return 0.0
        p = counts[counts > 0] / counts.sum()
        return float(-(p * np.log(p)).sum() / np.log(counts.size))

    def get_state(self) -> dict[str, np.ndarray]:
        waypoint = np.full(self.lower.size, np.nan) if self.waypoint is None else self.waypoint
        return {"k": np.array(self.k, np.int64), "visits": self.visits.copy(), "leg": np.array(self.leg, np.int64),
                "waypoint": waypoint.copy(), "leg_speed": np.array(self.leg_speed)}

    def set_state(self, state: dict[str, np.ndarray]) -> None:
        self.k = int(state["k"])
        self.visits = np.asarray(state["visits"], dtype=np.int64).copy()
        self.leg = int(state["leg"])
        waypoint = np.asarray(state["waypoint"], dtype=np.float64)
        self.waypoint = None if np.any(np.isnan(waypoint)) else waypoint.copy()
        self.leg_speed = float(state["leg_speed"])


def rng_state_json(rng: np.random.Generator) -> str:
    """A generator's state as JSON (checkpoints hold no pickle)."""
    return json.dumps(rng.bit_generator.state)


def restore_rng(rng: np.random.Generator, state_json: str) -> None:
    rng.bit_generator.state = json.loads(state_json)
