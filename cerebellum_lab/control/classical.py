"""Classical baselines behind the spiking controllers' interface.

* ``jacobian``     θ̇_cmd = J(θ)⁻¹ · TG(x_d, x_s): the ideal differential map, fed the delayed camera.
* ``smith``        the same map with a classical Smith predictor built on the true model (below).
* ``coarse``       a deliberately wrong map J⁻¹(θ)·G(θ) standing in for the untrained spiking DM.
* ``coarse_smith`` the coarse map with the true-model Smith predictor (the classical analogue of DM + CB).

Smith predictor (standard form).  With camera delay D the reading x_s(k) shows the marker where it was at
the start of period k − D.  The predictor runs a copy of the plant (same speed limit, lag and joint range
as the true plant — "the true model") on the commands it issues, and feeds back

    x_fb(k) = x_s(k) + [x_model(k) − x_model(k − D)]

i.e. the delayed reading plus the model's displacement over the last D periods.  For a small lag this is
the sum of the true-model displacements J(θ_j) θ̇_cmd,j Δt over the last D commands, added to the delayed
reading; integrating the model plant instead of the linearisation keeps it exact at any speed.  Model and
plant start from the same encoder reading, so with a perfect model x_fb(k) equals the current position up
to camera noise, and the delay drops out of the loop.  The joint angles given to the map are predicted the
same way over the encoder delay E: θ_fb(k) = θ_enc(k) + θ_model(k) − θ_model(k − E).  With D = E = 0 it
is exactly ``jacobian``.
"""

from __future__ import annotations

from collections import deque
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Annotated, Any

import numpy as np

from cerebellum_lab.control.base import Command, Controller, ControllerContext, Observation, register_controller
from cerebellum_lab.control.target_generator import TargetGenerator
from cerebellum_lab.errors import ConfigError
from cerebellum_lab.robot.servo import ServoSettings, make_plant
from cerebellum_lab.typed_config import Bounds, check_bounds


class IdealInverse:
    """θ̇ = J(θ)⁺ ẋ, the minimum-norm joint velocity (J is the UR3's well-conditioned 2×2 inside the paper's
    joint range, where J⁺ = J⁻¹; a redundant arm's 2×n; the spatial UR3's 3×3)."""

    def __init__(self, robot: Any):
        self.robot = robot

    def __call__(self, theta: np.ndarray, xdot: np.ndarray) -> tuple[np.ndarray, dict[str, float]]:
        J = self.robot.jacobian(theta)
        return np.linalg.lstsq(J, xdot, rcond=None)[0], {}


class SmoothErrorField:
    """A seeded, smooth scalar field over the joint range: a sum of low-frequency sinusoids.

    f(θ) = Σ_m c_m sin(2π n_m · s(θ) + ψ_m) / Σ_m |c_m|,  s = (θ − lower)/(upper − lower) ∈ [0, 1]ⁿ,
    with integer wave numbers n_m ∈ {−max_wavenumber..max_wavenumber}ⁿ (not all 0), so |f| ≤ 1 and f
    varies on the scale of the whole range, as the error of a coarse learned map does.
    """

    def __init__(self, rng: np.random.Generator, lower: np.ndarray, upper: np.ndarray, n_modes: int,
                 max_wavenumber: int):
        self.lower = np.asarray(lower, float)
        self.span = np.asarray(upper, float) - self.lower
        n = []
        while len(n) < n_modes:
            k = rng.integers(-max_wavenumber, max_wavenumber + 1, size=self.lower.size)
            if np.any(k != 0):
                n.append(k)
        self.n = np.array(n, dtype=float).reshape(n_modes, self.lower.size)
        self.phase = rng.uniform(0.0, 2.0 * np.pi, size=n_modes)
        c = rng.normal(size=n_modes)
        self.c = c / np.sum(np.abs(c))

    def __call__(self, theta: np.ndarray) -> float:
        s = (np.asarray(theta, float) - self.lower) / self.span
        return float(self.c @ np.sin(2.0 * np.pi * (self.n @ s) + self.phase))


class CoarseInverse:
    """θ̇ = J(θ)⁻¹ · g(θ) · Rot(φ(θ)) · ẋ — the ideal map with a smooth direction and gain error.

    φ(θ) = rotation_amplitude · f_φ(θ) and g(θ) = 1 + gain_amplitude · f_g(θ), with f_φ, f_g independent
    ``SmoothErrorField``s drawn from the run's seed, so the error never exceeds the amplitudes.
    """

    def __init__(self, robot: Any, rng: np.random.Generator, rotation_amplitude: float,
                 gain_amplitude: float, n_modes: int, max_wavenumber: int):
        if not 0 <= gain_amplitude < 1:
            raise ValueError("gain_amplitude must be in [0, 1)")
        self.ideal = IdealInverse(robot)
        self.rotation_amplitude = float(rotation_amplitude)
        self.gain_amplitude = float(gain_amplitude)
        self.f_rot = SmoothErrorField(rng, robot.lower, robot.upper, n_modes, max_wavenumber)
        self.f_gain = SmoothErrorField(rng, robot.lower, robot.upper, n_modes, max_wavenumber)

    def distortion(self, theta: np.ndarray) -> tuple[float, float]:
        return self.rotation_amplitude * self.f_rot(theta), 1.0 + self.gain_amplitude * self.f_gain(theta)

    def __call__(self, theta: np.ndarray, xdot: np.ndarray) -> tuple[np.ndarray, dict[str, float]]:
        phi, g = self.distortion(theta)
        c, s = np.cos(phi), np.sin(phi)
        xdot_wrong = g * np.array([c * xdot[0] - s * xdot[1], s * xdot[0] + c * xdot[1]])
        u, _ = self.ideal(theta, xdot_wrong)
        return u, {"map_rotation_deg": float(np.degrees(phi)), "map_gain": g}


class SmithPredictor:
    """True-model Smith predictor: x_fb(k) = x_s(k) + x_model(k) − x_model(k − D) (see module docstring)."""

    def __init__(self, robot: Any, delay: int, dt: float, speed_limit: float, lag_time_constant: float,
                 encoder_delay: int = 0, servo: ServoSettings | None = None):
        if int(delay) != delay or delay < 0 or int(encoder_delay) != encoder_delay or encoder_delay < 0:
            raise ValueError("Smith predictor delays must be non-negative integers")
        self.robot = robot
        self.delay = int(delay)
        self.encoder_delay = int(encoder_delay)
        self._q_hist: deque[np.ndarray] = deque(maxlen=self.encoder_delay + 1)
        self.dt = float(dt)
        self.servo = ServoSettings() if servo is None else servo  # the servo the model assumes: the run's
        self.model = make_plant(self.servo, robot.lower, robot.upper, speed_limit, lag_time_constant,
                                0.5 * (robot.lower + robot.upper))
        self._x_hist: deque[np.ndarray] = deque(maxlen=self.delay + 1)

    def reset(self, obs: Observation) -> None:
        self.model.reset(obs.theta, obs.theta_dot)
        x0 = self.robot.fk(self.model.theta)
        self._x_hist.clear()
        for _ in range(self.delay + 1):
            self._x_hist.append(x0.copy())
        self._q_hist.clear()
        for _ in range(self.encoder_delay + 1):
            self._q_hist.append(self.model.theta.copy())

    def feedback(self, obs: Observation) -> tuple[np.ndarray, np.ndarray]:
        """(x_fb, θ_fb): predicted current position and joint angles."""
        x_fb = obs.x_s + (self._x_hist[-1] - self._x_hist[0]) if self.delay else obs.x_s
        theta_fb = obs.theta + (self._q_hist[-1] - self._q_hist[0]) if self.encoder_delay else obs.theta
        return x_fb, theta_fb

    def advance(self, command: np.ndarray) -> None:
        self.model.step(command, self.dt)
        self._x_hist.append(self.robot.fk(self.model.theta))
        self._q_hist.append(self.model.theta.copy())


class ClassicalController(Controller):
    """An inverse map fed by the target generator, optionally through a Smith predictor."""

    def __init__(self, name: str, inverse: Any, target_generator: TargetGenerator,
                 predictor: SmithPredictor | None = None):
        self.name = name
        self.inverse = inverse
        self.tg = target_generator
        self.predictor = predictor

    def reset(self, obs: Observation) -> None:
        if self.predictor is not None:
            self.predictor.reset(obs)

    def step(self, obs: Observation) -> Command:
        if self.predictor is None:
            x_fb, theta = obs.x_s, obs.theta
        else:
            x_fb, theta = self.predictor.feedback(obs)
        xdot_ref = self.tg.reference(obs.x_d, x_fb)
        u, extra = self.inverse(theta, xdot_ref)
        if self.predictor is not None:
            self.predictor.advance(u)
        internals: dict[str, float | list[float]] = {
            "x_fb": x_fb.tolist(),
            "xdot_ref_used": xdot_ref.tolist(),
        }
        if self.predictor is not None:
            internals["smith_correction"] = (x_fb - obs.x_s).tolist()
        internals.update(extra)
        return Command(theta_dot=u, internals=internals)


def _smith(cfg: Mapping[str, Any], ctx: ControllerContext) -> SmithPredictor:
    delay = cfg.get("delay_periods")
    return SmithPredictor(ctx.robot, ctx.camera_delay if delay is None else int(delay), ctx.dt,
                          ctx.speed_limit, ctx.lag_time_constant, ctx.encoder_delay, ctx.servo)


@dataclass(frozen=True)
class CoarseSettings:
    """The coarse map's error field (``configs/controller/coarse.yaml``), each field with its range."""

    # a rotation of 90° or more turns the command against the error: the loop diverges
    rotation_amplitude_deg: Annotated[float, Bounds("must be in [0, 90) degrees (a larger rotation makes the loop "
                                                    "diverge)", 0.0, 90.0, high_open=True)]
    # a gain of 1 ± 1 or beyond would stop or reverse the arm
    gain_amplitude: Annotated[float, Bounds("must be in [0, 1)", 0.0, 1.0, high_open=True)]
    n_modes: Annotated[int, Bounds("must be an integer in 1 … 1000", 1, 1000, integer=True)]
    max_wavenumber: Annotated[int, Bounds("must be an integer in 1 … 100", 1, 100, integer=True)]


def coarse_settings(cfg: Mapping[str, Any]) -> CoarseSettings:
    """The coarse map's keys of ``controller`` as settings; a ConfigError naming the key for a bad value."""
    check_bounds(CoarseSettings, cfg, "controller", ConfigError)
    return CoarseSettings(float(cfg["rotation_amplitude_deg"]), float(cfg["gain_amplitude"]), int(cfg["n_modes"]),
                          int(cfg["max_wavenumber"]))


def _coarse(cfg: Mapping[str, Any], ctx: ControllerContext) -> CoarseInverse:
    s = coarse_settings(cfg)
    return CoarseInverse(ctx.robot, ctx.rng("controller.coarse_map"), np.radians(s.rotation_amplitude_deg),
                         s.gain_amplitude, s.n_modes, s.max_wavenumber)


def make_jacobian(cfg: Mapping[str, Any], ctx: ControllerContext) -> Controller:
    return ClassicalController(cfg["name"], IdealInverse(ctx.robot), ctx.target_generator)


def make_smith(cfg: Mapping[str, Any], ctx: ControllerContext) -> Controller:
    return ClassicalController(cfg["name"], IdealInverse(ctx.robot), ctx.target_generator, _smith(cfg, ctx))


def make_coarse(cfg: Mapping[str, Any], ctx: ControllerContext) -> Controller:
    return ClassicalController(cfg["name"], _coarse(cfg, ctx), ctx.target_generator)


def make_coarse_smith(cfg: Mapping[str, Any], ctx: ControllerContext) -> Controller:
    return ClassicalController(cfg["name"], _coarse(cfg, ctx), ctx.target_generator, _smith(cfg, ctx))


register_controller("jacobian", make_jacobian)
register_controller("smith", make_smith)
register_controller("coarse", make_coarse)
register_controller("coarse_smith", make_coarse_smith)
