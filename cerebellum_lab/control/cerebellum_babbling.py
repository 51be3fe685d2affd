"""The cerebellum's developmental phase: motor babbling of the forward model, before any task.

In the loop the Smith correction makes the motion follow the reference, ẋ ≈ ẋ_ref, so a cerebellum taught
only there learns that shortcut and never what depends on the command (the DM's errors; README, "What the
cerebellum adds"). As the DM is first trained by babbling, the cerebellum is first taught where the command
varies: ``controller.cb.babbling.iterations`` teaching iterations, each a state θ drawn uniformly over the
DM's reliable region (the disc, or in 3-D the ball, where its reaches are trusted; the whole joint range for a
DM trusted everywhere, whose region is null), a reference ẋ_ref of the task speed in a
uniformly drawn direction, the DM's command for it perturbed by a relative ``perturbation`` (so that the
command is not a function of ẋ_ref alone), and the arm's motion for that command, J(θ)·θ̇ (what a camera
without delay or noise would see; the loop's online learning later sees the delayed, noisy one). The DM is
left as it was: its network state and noise stream are restored, so a babbled run's DM is the same as an
unbabbled one's.
"""

from __future__ import annotations

from collections.abc import Callable, Iterator
from contextlib import contextmanager
from dataclasses import dataclass
from typing import Any

import numpy as np

from cerebellum_lab.rng import named_rng


@dataclass(frozen=True)
class CBBabbling:
    """``iterations`` teaching iterations (0: none, the paper's cerebellum); ``perturbation``: the relative size
    of the random change of the DM's command."""

    iterations: int
    perturbation: float

    def __post_init__(self) -> None:
        if not 0 <= self.iterations <= 1_000_000:
            raise ValueError(f"babbling iterations {self.iterations}: must be in [0, 1000000]")
        if not 0.0 <= self.perturbation <= 2.0:
            raise ValueError(f"babbling perturbation {self.perturbation}: must be in [0, 2]")


@dataclass(frozen=True)
class MotorCommands:
    """States, references, commands and the arm's motion for them (SI units), one row per command."""

    theta: np.ndarray  # [K, m]
    theta_dot: np.ndarray  # [K, m]
    x_dot_ref: np.ndarray  # [K, n]
    x_dot_true: np.ndarray  # [K, n] J(θ)·θ̇


@contextmanager
def untouched(simulation: Any, *generators: np.random.Generator) -> Iterator[None]:
    """Run the body, then put the network's state and the generators' positions back where they were (a DM asked
    for commands by the probe or by babbling runs on afterwards as if it had not been asked)."""
    state = simulation.get_state()
    positions = [g.bit_generator.state for g in generators]
    try:
        yield
    finally:
        simulation.set_state(state)
        for g, position in zip(generators, positions, strict=True):
            g.bit_generator.state = position


def _ideal_command(J: np.ndarray, x_dot: np.ndarray) -> np.ndarray:
    """J⁻¹ẋ for a square J (the UR3's), the minimum-norm J⁺ẋ for a redundant arm's 2 × n."""
    if J.shape[0] == J.shape[1]:
        return np.linalg.solve(J, x_dot)
    return np.linalg.lstsq(J, x_dot, rcond=None)[0]


def _state_in_joint_range(robot: Any, rng: np.random.Generator, margin: float) -> np.ndarray:
    """θ uniform over the joint ranges shrunk by ``margin`` (rad): the whole joint-limited workspace."""
    lower, upper = robot.lower + margin, robot.upper - margin
    return lower + rng.random(lower.shape) * (upper - lower)


def _point_in_ball(centre: np.ndarray, radius: float, rng: np.random.Generator) -> np.ndarray:
    """A point uniform in the disc (a plane's task space: one radius and one angle, the draws the planar runs have
    always made) or in the ball (3-D: a Gaussian direction and a radius ∝ U^(1/3)) of ``radius`` about ``centre``."""
    if centre.size == 2:
        r, phi = radius * np.sqrt(rng.random()), 2.0 * np.pi * rng.random()
        return centre + r * np.array([np.cos(phi), np.sin(phi)])
    direction = rng.standard_normal(centre.size)
    direction /= max(float(np.linalg.norm(direction)), 1e-12)
    return centre + radius * rng.random() ** (1.0 / centre.size) * direction


def _directions(task_dim: int, count: int, rng: np.random.Generator) -> np.ndarray:
    """``count`` unit vectors uniform over the task space's directions: on the circle from uniform angles (the
    plane's draws, as before), on the sphere from normalised Gaussian vectors."""
    if task_dim == 2:  # one angle at a time, each cos and sin as before (a vectorised cos may round otherwise)
        return np.array([np.array([np.cos(angle), np.sin(angle)]) for angle in 2.0 * np.pi * rng.random(count)])
    vectors = rng.standard_normal((count, task_dim))
    return vectors / np.maximum(np.linalg.norm(vectors, axis=1, keepdims=True), 1e-12)


def draw_motor_commands(robot: Any, command: Callable[[np.ndarray, np.ndarray], np.ndarray],
                        centre: np.ndarray | None, radius: float | None, speed: float, n_states: int,
                        n_directions: int, perturbation: float, rng: np.random.Generator,
                        margin: float = 0.0) -> MotorCommands:
    """``n_states`` states uniform in the disc, or the ball in a 3-D task space (through the inverse kinematics), or
    uniform over the joint ranges when ``centre`` is None (the whole workspace: a DM trusted everywhere has no
    reliable region), ``n_directions`` references of ``speed`` at each in uniform directions, ``command(ẋ_ref, θ)``
    perturbed, and J(θ)·θ̇."""
    thetas, commands, references, truths = [], [], [], []
    task_dim = int(getattr(robot, "task_dim", 2))
    tries = 0
    while len(thetas) < n_states * n_directions:
        tries += 1
        if tries > 1000 * n_states:
            raise ValueError(f"the disc (centre {list(centre)}, radius {radius} m) hardly meets the workspace: "
                             "no states to draw")
        if centre is None:
            theta = _state_in_joint_range(robot, rng, margin)
        else:
            point = _point_in_ball(np.asarray(centre, float), float(radius), rng)
            if not robot.in_workspace(point, margin):
                continue
            theta = robot.ik(point)
        J = robot.jacobian(theta)
        for direction in _directions(task_dim, n_directions, rng):
            x_dot_ref = speed * direction
            theta_dot = np.asarray(command(x_dot_ref, theta), float)
            size = float(np.linalg.norm(theta_dot)) or float(np.linalg.norm(_ideal_command(J, x_dot_ref)))
            theta_dot = theta_dot + perturbation * size * rng.normal(size=theta_dot.shape)
            thetas.append(theta)
            commands.append(theta_dot)
            references.append(x_dot_ref)
            truths.append(J @ theta_dot)
    return MotorCommands(np.array(thetas), np.array(commands), np.array(references), np.array(truths))


def babble_cerebellum(cb: Any, dm: Any, robot: Any, centre: np.ndarray | None, radius: float | None, speed: float,
                      settings: CBBabbling, seed: int, margin: float = 0.0) -> MotorCommands:
    """Teach ``cb`` ``settings.iterations`` babbled commands (predict, then teach with the error against the
    arm's motion), in units of ``speed``; the DM's network and noise stream are left as they were. Returns the
    commands taught."""
    n_directions = 8
    n_states = -(-settings.iterations // n_directions)
    with untouched(dm.simulation, dm.noise_rng):
        commands = draw_motor_commands(robot, lambda x, th: dm.infer(x, th)[0], centre, radius, speed, n_states,
                                       n_directions, settings.perturbation, named_rng(seed, "cb/babbling"), margin)
    for k in range(settings.iterations):
        theta, theta_dot, x_dot_ref = commands.theta[k], commands.theta_dot[k] / speed, commands.x_dot_ref[k] / speed
        predicted, _ = cb.predict(theta, theta_dot, x_dot_ref)
        cb.teach(theta, theta_dot, x_dot_ref, commands.x_dot_true[k] / speed - predicted, cb.last_trace)
    return commands


__all__ = ["CBBabbling", "MotorCommands", "babble_cerebellum", "draw_motor_commands", "untouched"]
