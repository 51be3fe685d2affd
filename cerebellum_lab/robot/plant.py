"""Velocity-controlled joints: speed limit, first-order lag, hard joint range.

The UR3 is driven by joint-velocity commands (like URScript ``speedj``).  Between commands the actual
joint velocity follows the (saturated) command with a first-order lag ``tau``; over one control period
of constant command the lag has the exact solution used here, so the result does not depend on a
sub-step size.  A joint that would leave its range stops at the limit with zero velocity: no command
can drive a joint past it.
"""

from __future__ import annotations

import numpy as np


class VelocityJointPlant:
    """Joint state (theta, theta_dot) of the free joints, advanced one control period at a time."""

    def __init__(self, lower: np.ndarray, upper: np.ndarray, speed_limit: float, lag_time_constant: float,
                 theta0: np.ndarray):
        self.lower = np.asarray(lower, dtype=float).copy()
        self.upper = np.asarray(upper, dtype=float).copy()
        if speed_limit <= 0:
            raise ValueError("speed_limit must be > 0")
        if lag_time_constant < 0:
            raise ValueError("lag_time_constant must be >= 0")
        self.speed_limit = float(speed_limit)
        self.tau = float(lag_time_constant)
        self.theta = np.zeros_like(self.lower)
        self.theta_dot = np.zeros_like(self.lower)
        self.reset(theta0)

    def reset(self, theta: np.ndarray, theta_dot: np.ndarray | None = None) -> None:
        """Place the joints (clipped into range) at rest, or with the given velocity."""
        self.theta = np.clip(np.asarray(theta, dtype=float), self.lower, self.upper).copy()
        self.theta_dot = np.zeros_like(self.theta) if theta_dot is None else np.asarray(theta_dot, float).copy()

    def saturate(self, command: np.ndarray) -> np.ndarray:
        """Scale the command so no joint exceeds the speed limit (keeps its direction in joint space)."""
        u = np.asarray(command, dtype=float)
        if not np.all(np.isfinite(u)):  # a controller fault: never turned silently into "stand still"
            raise FloatingPointError(f"the joint velocity command {u.tolist()} is not finite; the controller failed")
        peak = float(np.max(np.abs(u))) if u.size else 0.0
        return u * (self.speed_limit / peak) if peak > self.speed_limit else u

    def step(self, command: np.ndarray, dt: float) -> None:
        """Hold ``command`` (rad/s) for ``dt`` seconds."""
        u = self.saturate(command)
        v0 = self.theta_dot
        if self.tau > 0:
            decay = np.exp(-dt / self.tau)
            theta = self.theta + u * dt + (v0 - u) * self.tau * (1.0 - decay)
            vel = u + (v0 - u) * decay
        else:
            theta = self.theta + u * dt
            vel = u.copy()
        hit = (theta <= self.lower) | (theta >= self.upper)
        self.theta = np.clip(theta, self.lower, self.upper)
        vel[hit] = 0.0
        self.theta_dot = vel
