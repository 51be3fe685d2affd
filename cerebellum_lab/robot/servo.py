"""The joint servo: how the arm's joint velocity follows a commanded one (``robot.servo``).

* ``ideal``: the first-order lag of :class:`~cerebellum_lab.robot.plant.VelocityJointPlant` with
  ``robot.lag_time_constant`` (the default; every planar experiment's numbers were made with it).
* ``speedj``: what a UR controller does for URScript's ``speedj(qd, a, t)`` and ur_rtde's
  ``RTDEControlInterface::speedJ(qd, acceleration = 0.5, time = 0.0)``: "Accelerate linearly in joint space
  and continue with constant joint speed", with ``a`` the "joint acceleration [rad/s^2] (of leading axis)".
  The velocity moves along the straight line in joint space from the present velocity to the command, the
  joint with the largest change (the leading axis) at exactly ``acceleration`` rad/s², the others in
  proportion, so that every joint arrives at once; a command is reached in ``max|Δθ̇| / a`` seconds.
  ``latency_periods`` holds each command back that many control periods before the servo sees it.

A servo is a plant: the loop, motor babbling and a Smith predictor's internal model all build theirs with
:func:`make_plant`, so that a model-based predictor is told which servo it assumes.
"""

from __future__ import annotations

from collections import deque
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np

from cerebellum_lab.robot.plant import VelocityJointPlant

#: The servos ``robot.servo.kind`` chooses from.
SERVOS = ("ideal", "speedj")

#: ur_rtde's default ``acceleration`` of ``speedJ`` (rad/s² of the leading axis): RTDEControlInterface's
#: signature ``speedJ(const std::vector<double>& qd, double acceleration = 0.5, double time = 0.0)``.
UR_SPEEDJ_ACCELERATION = 0.5


@dataclass(frozen=True)
class ServoSettings:
    """``robot.servo``: the servo's kind and, for ``speedj``, its acceleration and latency."""

    kind: str = "ideal"
    acceleration: float | None = None  # rad/s² of the leading axis (speedj only)
    latency_periods: int = 0  # control periods a command waits before the servo acts on it (speedj only)

    def __post_init__(self) -> None:  # a servo built by hand (a notebook) is checked as the config is
        if self.kind not in SERVOS:
            raise ValueError(f"servo kind {self.kind!r}; choose one of {list(SERVOS)}")
        if self.kind == "speedj" and not (self.acceleration is not None and np.isfinite(self.acceleration)
                                          and self.acceleration > 0):
            raise ValueError(f"speedj acceleration must be a finite number > 0 rad/s², got {self.acceleration!r}")
        if int(self.latency_periods) != self.latency_periods or self.latency_periods < 0:
            raise ValueError(f"servo latency_periods must be an integer ≥ 0, got {self.latency_periods!r}")

    def describe(self) -> str:
        if self.kind == "ideal":
            return "ideal (first-order lag robot.lag_time_constant)"
        return f"speedj (a = {self.acceleration:g} rad/s² of the leading axis, latency {self.latency_periods} periods)"


def servo_settings(robot_config: Mapping[str, Any] | None) -> ServoSettings:
    """``robot.servo`` of a config (checked by ``config.validate``) as settings; absent: the ideal servo."""
    node = None if robot_config is None else robot_config.get("servo")
    if node is None:
        return ServoSettings()
    node = dict(node)
    acceleration = node.get("acceleration")
    return ServoSettings(kind=str(node["kind"]), acceleration=None if acceleration is None else float(acceleration),
                         latency_periods=int(node.get("latency_periods") or 0))


class SpeedjJointPlant(VelocityJointPlant):
    """Joints driven as by ``speedj``: the velocity ramps linearly in joint space to the command (see the module
    docstring), then holds it; exact over a period of constant command, with no sub-step.

    The speed limit scales the command first (as for the ideal servo); a joint that reaches its range stops there
    with zero velocity, as the ideal servo's does (a real UR3 would stop protectively: the workspace margin keeps
    tasks away from it)."""

    def __init__(self, lower: np.ndarray, upper: np.ndarray, speed_limit: float, acceleration: float,
                 latency_periods: int, theta0: np.ndarray):
        if not (np.isfinite(acceleration) and acceleration > 0):
            raise ValueError("acceleration must be a finite number > 0")
        if int(latency_periods) != latency_periods or latency_periods < 0:
            raise ValueError("latency_periods must be an integer ≥ 0")
        self.acceleration = float(acceleration)
        self.latency_periods = int(latency_periods)
        self._pending: deque[np.ndarray] = deque()
        super().__init__(lower, upper, speed_limit, 0.0, theta0)

    def reset(self, theta: np.ndarray, theta_dot: np.ndarray | None = None) -> None:
        """Place the joints (and forget the commands not yet acted on: the servo holds the given velocity)."""
        super().reset(theta, theta_dot)
        self._pending = deque(self.theta_dot.copy() for _ in range(self.latency_periods))

    def pending(self) -> np.ndarray:
        """The commands not yet acted on, oldest first (latency_periods × joints): a checkpoint keeps them."""
        return np.array(list(self._pending), dtype=float).reshape(self.latency_periods, self.lower.size)

    def set_pending(self, commands: np.ndarray) -> None:
        """Restore :meth:`pending` (after :meth:`reset`, which forgets them)."""
        commands = np.asarray(commands, dtype=float)
        if commands.shape != (self.latency_periods, self.lower.size):
            raise ValueError(f"pending commands must be {self.latency_periods} × {self.lower.size}, got "
                             f"{commands.shape}")
        self._pending = deque(c.copy() for c in commands)

    def step(self, command: np.ndarray, dt: float) -> None:
        """Take ``command`` (rad/s); act for ``dt`` seconds on the one issued ``latency_periods`` periods ago."""
        u = self.saturate(command)
        if self.latency_periods:
            self._pending.append(u)
            u = self._pending.popleft()
        v0 = self.theta_dot
        change = u - v0
        lead = float(np.max(np.abs(change))) if change.size else 0.0
        ramp = lead / self.acceleration  # seconds until the command is reached
        if ramp >= dt:  # still ramping at the period's end
            fraction = self.acceleration * dt / lead
            vel = v0 + change * fraction
            theta = self.theta + v0 * dt + change * (fraction * dt / 2.0)
        else:  # reached within the period, then held
            vel = u.copy()
            theta = self.theta + v0 * ramp + change * (ramp / 2.0) + u * (dt - ramp)
        hit = (theta <= self.lower) | (theta >= self.upper)
        self.theta = np.clip(theta, self.lower, self.upper)
        vel[hit] = 0.0
        self.theta_dot = vel


def make_plant(servo: ServoSettings, lower: np.ndarray, upper: np.ndarray, speed_limit: float,
               lag_time_constant: float, theta0: np.ndarray) -> VelocityJointPlant:
    """The joints as ``servo`` drives them: the loop's plant, babbling's and a Smith predictor's model alike."""
    if servo.kind == "speedj":
        assert servo.acceleration is not None  # ServoSettings refuses a speedj without one
        return SpeedjJointPlant(lower, upper, speed_limit, servo.acceleration, servo.latency_periods, theta0)
    return VelocityJointPlant(lower, upper, speed_limit, lag_time_constant, theta0)
