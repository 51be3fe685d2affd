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
  babbling after 3000 iterations. Its legs are straight, so in each cell the arm moves in the few
  directions of the legs that cross it: a map that must learn every direction at every posture (the
  conjunctive DM) sees most (cell, direction) pairs never.
- ``even`` — joint space *and* directions evenly: every iteration a fresh random direction of the
  joints (uniform on the circle, speed uniform in [½, 1]·θ̇_max) blended with a pull toward a
  waypoint in a least-visited cell of the joint grid (``drift``: 0 is a random walk of random
  directions, 1 the coverage schedule's straight legs; the waypoint cell is drawn at random among the
  least visited, the point uniformly in its middle).

Novelty weighting (``novelty_directions`` set): each sample's STDP change is scaled (NeMo's
``applyStdp`` reward) by how rare its (joint cell, direction of ẋ) bin is — the mean count of the
visited bins over its own count, within [1/cap, cap]. Where babbling has been often the map is
taught less per visit and where it seldom goes more, so the taught map approaches one that had seen
every (posture, direction) equally often: the output neurons' votes are a histogram of what was taught,
and a histogram skewed toward the directions the arm happens to move in most pulls the read-out there.

Error-driven revisiting (``revisit: largest_error``, the ``even`` strategy): the paper's future work
asks for a babbling that goes where the map is worst. Every ``probe_every``-th presented sample the
trainer first asks the DM what it would command for the motion it is about to be taught (an inference
run, no learning), and the schedule keeps per joint cell a running estimate of the relative error
‖θ̇_DM − θ̇_taught‖ / ‖θ̇_taught‖ (exponential smoothing ``error_smoothing``: the map changes as it
learns, so old probes go stale). Babbling needs no kinematic model for this: the taught θ̇ is what the
encoders measured. A new waypoint's cell is drawn among the never-probed cells while there are any (the
coverage first), then with probability ∝ error^``error_exponent`` — sampling in proportion, as
prioritised experience replay does (Schaul et al. 2016), rather than always the worst cell, so a
cell whose error the network's form cannot remove (the paper's two layers add what θ̇ = J⁻¹ẋ
multiplies) does not capture the whole budget; ``error_exponent=inf`` (YAML ``.inf``) is the limit,
always the worst cell. ``largest_error_per_visit`` divides each cell's error by the samples it has had
(visits, transits included): the arm crosses the middle of the joint box on its way anywhere, so
the edges, where the error stays largest, get few samples unless the choice corrects for it, as
``least_visited`` does. ``least_visited`` (the default) draws among the least-visited cells and
probes nothing.

Measured (README, "Error-driven revisiting"): neither error-driven choice beats ``least_visited``.
The cells whose error stays largest are the edges and corners of the joint box, where the range's
reflections shape what babbling can teach, and more samples there do not lower it; samples taken
from the rest raise the error there. So ``controller=dm`` keeps ``least_visited``.
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field

import numpy as np

STRATEGIES = ("random", "coverage", "even")
#: How the ``even`` strategy picks the cell of its next waypoint (see the module docstring).
REVISITS = ("least_visited", "largest_error", "largest_error_per_visit")
#: Part of the DM cache fingerprint: bump when a schedule's behaviour changes, so old caches are not reused.
BABBLING_VERSION = 2


#: The coverage schedule's Halton sequences, one base per joint: the waypoint's point, its jitter, and (base 5)
#: the leg's speed. Distinct primes, so no two coordinates correlate; a 2-joint arm's are 2, 3 and 7, 11, as
#: they were before arms of more joints (its cached maps stay valid). At most 6 joints.
HALTON_POINT_BASES = (2, 3, 13, 17, 19, 23)
HALTON_JITTER_BASES = (7, 11, 29, 31, 37, 41)


def random_direction(n: int, rng: np.random.Generator) -> np.ndarray:
    """A direction uniform on the unit sphere of n joints: on the circle from one uniform angle for two joints
    (the draw of the schedule before arms of more joints, so a 2-joint arm babbles as it did), otherwise a
    normalised Gaussian vector."""
    if n == 2:
        angle = rng.uniform(0.0, 2.0 * np.pi)
        return np.array([np.cos(angle), np.sin(angle)])
    vector = rng.standard_normal(n)
    return vector / max(float(np.linalg.norm(vector)), 1e-12)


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
    drift: float | None = None  # even: the pull toward the waypoint, 0 … 1
    novelty_directions: int | None = None  # novelty weighting: direction bins per joint cell (None: off)
    novelty_cap: float | None = None  # the weights lie in [1/cap, cap]
    direction_visits: np.ndarray | None = None
    revisit: str = "least_visited"  # the waypoint cell: least visited, or drawn by the probed error (REVISITS)
    error_exponent: float | None = None  # largest_error: cell probability ∝ error ** exponent
    error_smoothing: float | None = None  # largest_error: weight of a new probe in its cell's estimate
    cell_error: np.ndarray | None = None  # largest_error: the running error estimate per cell (NaN: unprobed)

    def __post_init__(self) -> None:
        if self.strategy not in STRATEGIES:
            raise ValueError(f"babbling strategy {self.strategy!r}; choose one of {list(STRATEGIES)}")
        if self.strategy == "even" and (self.drift is None or not 0.0 <= self.drift <= 1.0):
            raise ValueError(f"the even strategy needs a drift in [0, 1], got {self.drift}")
        if self.novelty_directions is not None and (self.novelty_directions < 1 or self.novelty_cap is None
                                                    or not self.novelty_cap >= 1.0):
            raise ValueError("novelty weighting needs novelty_directions ≥ 1 and novelty_cap ≥ 1")
        if self.revisit not in REVISITS:
            raise ValueError(f"revisit {self.revisit!r}; choose one of {list(REVISITS)}")
        if self.revisit != "least_visited" and (
                self.strategy != "even" or self.error_exponent is None or not self.error_exponent >= 0.0
                or self.error_smoothing is None or not 0.0 < self.error_smoothing <= 1.0):
            raise ValueError(f"revisit {self.revisit} needs the even strategy, error_exponent ≥ 0 and "
                             "error_smoothing in (0, 1]")
        self.lower = np.asarray(self.lower, dtype=np.float64)
        self.upper = np.asarray(self.upper, dtype=np.float64)
        if self.strategy == "coverage" and self.lower.size > len(HALTON_POINT_BASES):
            raise ValueError(f"the coverage strategy's Halton points have bases for {len(HALTON_POINT_BASES)} joints "
                             f"at most, not {self.lower.size}")
        if self.visits is None:
            self.visits = np.zeros((self.grid,) * self.lower.size, dtype=np.int64)
        if self.novelty_directions is not None and self.direction_visits is None:
            self.direction_visits = np.zeros((self.grid,) * self.lower.size + (self.novelty_directions,), np.int64)
        if self.revisit != "least_visited" and self.cell_error is None:
            self.cell_error = np.full((self.grid,) * self.lower.size, np.nan)

    @property
    def probes(self) -> bool:
        """Whether this schedule wants the DM's prediction errors (:meth:`record_error`)."""
        return self.revisit != "least_visited"

    def record_error(self, theta: np.ndarray, error: float) -> None:
        """Fold one probe's relative prediction error at posture θ into its cell's running estimate."""
        assert self.cell_error is not None, "record_error needs an error-driven revisit"
        cell = self._cell(theta)
        old = self.cell_error[cell]
        self.cell_error[cell] = error if np.isnan(old) else old + self.error_smoothing * (error - old)

    def _waypoint_cell(self, rng: np.random.Generator) -> np.ndarray:
        """The joint cell of the next waypoint (see the module docstring)."""
        if self.revisit == "least_visited":
            cells = np.argwhere(self.visits == self.visits.min())
            return cells[rng.integers(len(cells))]
        assert self.cell_error is not None
        unprobed = np.argwhere(np.isnan(self.cell_error))
        if len(unprobed):
            return unprobed[rng.integers(len(unprobed))]
        error = np.maximum(self.cell_error, 1e-6)
        if self.revisit == "largest_error_per_visit":  # the error per sample the cell has already had
            error = error / np.maximum(self.visits, 1)
        if np.isinf(self.error_exponent):  # the limit of p ∝ e^α: the largest, ties at random
            cells = np.argwhere(error == error.max())
            return cells[rng.integers(len(cells))]
        priority = (error / error.max()).ravel() ** self.error_exponent
        flat = int(rng.choice(priority.size, p=priority / priority.sum()))
        return np.array(np.unravel_index(flat, self.cell_error.shape))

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
        elif self.strategy == "even":
            theta_dot = self._even(theta, rng)
        else:
            theta_dot = self._toward_waypoint(theta)
        after = theta + theta_dot * self.dt
        return np.where((after < self.lower) | (after > self.upper), -theta_dot, theta_dot)

    def _even(self, theta: np.ndarray, rng: np.random.Generator) -> np.ndarray:
        """A random direction pulled toward a waypoint in a least-visited cell (see the module docstring)."""
        span = self.upper - self.lower
        where = (theta - self.lower) / span
        if self.waypoint is None or np.all(np.abs((self.waypoint - theta) / span) < 0.5 / self.grid):
            self.leg += 1
            cell = self._waypoint_cell(rng)
            self.waypoint = self.lower + (cell + rng.uniform(0.2, 0.8, theta.size)) / self.grid * span
        toward = (self.waypoint - self.lower) / span - where
        norm = float(np.linalg.norm(toward))
        toward = toward / norm if norm > 0 else toward
        direction = (1.0 - self.drift) * random_direction(theta.size, rng) + self.drift * toward
        direction = direction / max(float(np.linalg.norm(direction)), 1e-12)
        return self.theta_dot_max * rng.uniform(0.5, 1.0) * direction

    def novelty(self, theta: np.ndarray, x_dot: np.ndarray) -> float:
        """The learning weight of the sample (θ, ẋ) (1 with novelty weighting off); counts it."""
        if self.direction_visits is None:
            return 1.0
        angle = float(np.arctan2(x_dot[1], x_dot[0])) % (2.0 * np.pi)
        bin_ = min(int(angle / (2.0 * np.pi) * self.novelty_directions), self.novelty_directions - 1)
        index = (*self._cell(theta), bin_)
        self.direction_visits[index] += 1
        visited = self.direction_visits[self.direction_visits > 0]
        weight = float(visited.mean()) / float(self.direction_visits[index])
        return float(np.clip(weight, 1.0 / self.novelty_cap, self.novelty_cap))

    def _toward_waypoint(self, theta: np.ndarray) -> np.ndarray:
        """Move toward the current waypoint, choosing a new one (see the module docstring) when reached."""
        span = self.upper - self.lower
        if self.waypoint is None or np.all(np.abs(self.waypoint - theta) < self.theta_dot_max * self.dt):
            self.leg += 1
            # the least-visited cells of the joint grid; among them the one a Halton point falls closest to
            counts = self.visits
            cells = np.argwhere(counts == counts.min())
            n = theta.size
            fraction = np.array([van_der_corput(self.leg, base) for base in HALTON_POINT_BASES[:n]])
            centres = (cells + 0.5) / self.grid
            pick = centres[np.argmin(((centres - fraction) ** 2).sum(axis=1))]
            jitter = (np.array([van_der_corput(self.leg, base) for base in HALTON_JITTER_BASES[:n]]) - 0.5) / self.grid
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
        state = {"k": np.array(self.k, np.int64), "visits": self.visits.copy(), "leg": np.array(self.leg, np.int64),
                 "waypoint": waypoint.copy(), "leg_speed": np.array(self.leg_speed)}
        if self.direction_visits is not None:  # only with novelty weighting: the paper's checkpoints are unchanged
            state["direction_visits"] = self.direction_visits.copy()
        if self.cell_error is not None:  # only with error-driven revisiting
            state["cell_error"] = self.cell_error.copy()
        return state

    def set_state(self, state: dict[str, np.ndarray]) -> None:
        self.k = int(state["k"])
        self.visits = np.asarray(state["visits"], dtype=np.int64).copy()
        self.leg = int(state["leg"])
        waypoint = np.asarray(state["waypoint"], dtype=np.float64)
        self.waypoint = None if np.any(np.isnan(waypoint)) else waypoint.copy()
        self.leg_speed = float(state["leg_speed"])
        if self.direction_visits is not None:
            visits = np.asarray(state["direction_visits"], dtype=np.int64)
            if visits.shape != self.direction_visits.shape:
                raise ValueError(f"direction_visits has shape {visits.shape}, expected {self.direction_visits.shape}")
            self.direction_visits = visits.copy()
        if self.cell_error is not None:
            errors = np.asarray(state["cell_error"], dtype=np.float64)
            if errors.shape != self.cell_error.shape:
                raise ValueError(f"cell_error has shape {errors.shape}, expected {self.cell_error.shape}")
            self.cell_error = errors.copy()


def rng_state_json(rng: np.random.Generator) -> str:
    """A generator's state as JSON (checkpoints hold no pickle)."""
    return json.dumps(rng.bit_generator.state)


def restore_rng(rng: np.random.Generator, state_json: str) -> None:
    rng.bit_generator.state = json.loads(state_json)
