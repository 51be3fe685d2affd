"""The closed loop: one control period per iteration, sensors → supervisor → controller → plant → log.

Timing of period k (t = k·dt):
1. the true state θ(k) gives the true marker position x(k) = FK(θ(k));
2. the camera measures x(k) (noise, quantisation, calibration) into its delay line and the controller
   receives the reading taken D periods ago; the encoders likewise with their delay;
3. the supervisor checks the active goal against that camera reading (a real supervisor only has the
   camera) and may switch goal or ask for a repositioning;
4. the target generator turns (x_d, x_s) into ẋ_ref, the controller returns θ̇_cmd;
5. the plant holds θ̇_cmd for dt (lag, speed limit, joint range) → θ(k+1).
Everything is logged at t, the simulated time, so the MCAP timeline is the experiment's timeline.
"""

from __future__ import annotations

import inspect
import sys
import time
from collections.abc import Callable
from typing import Any

import numpy as np
from tqdm import tqdm

from cerebellum_lab.closed_loop.build import RunSetup
from cerebellum_lab.closed_loop.results import LoopResult
from cerebellum_lab.closed_loop.supervisor import Supervisor
from cerebellum_lab.control.base import RECORD_OUTPUTS, Observation, PopulationChoice
from cerebellum_lab.robot import DelayLine


class _Sensors:
    """Camera and encoders with their delay lines; ``prime`` fills them after a (re)positioning."""

    def __init__(self, setup: RunSetup):
        self.camera = setup.camera
        self.n_joints = setup.robot.n_joints
        self.task_dim = int(getattr(setup.robot, "task_dim", 2))  # the plane's 2, a spatial arm's 3
        self.cam_line = DelayLine(setup.camera_delay, np.zeros(self.task_dim))
        self.enc_line = DelayLine(setup.encoder_delay, np.zeros(2 * self.n_joints))  # θ, θ̇
        self.last_reading = np.zeros(self.task_dim)
        self.last_pixels: np.ndarray | None = None  # the last measurement (pixels), seen or not
        self.x_s_prev = np.zeros(self.task_dim)
        self.lost = 0

    def _reading(self, x_true: np.ndarray) -> np.ndarray:
        uv = self.camera.measure(x_true)
        self.last_pixels = uv
        if self.camera.in_view(uv):
            self.last_reading = self.camera.to_task(uv)
        else:  # the tracker keeps its last detection while the marker is out of view
            self.lost += 1
        return self.last_reading

    def prime(self, x_true: np.ndarray, theta: np.ndarray, theta_dot: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        x = self._reading(x_true)
        self.cam_line.prime(x)
        self.enc_line.prime(np.concatenate([theta, theta_dot]))
        self.x_s_prev = x.copy()
        return x, np.concatenate([theta, theta_dot])

    def read(self, x_true: np.ndarray, theta: np.ndarray, theta_dot: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        x_s = self.cam_line.push(self._reading(x_true))
        enc = self.enc_line.push(np.concatenate([theta, theta_dot]))
        return x_s, enc


def _raster_source(ctrl: Any) -> Callable[[PopulationChoice], dict[str, Any]]:
    """``ctrl.spike_rasters`` taking the populations to log; a plugin controller written before
    ``recording.populations`` existed (``spike_rasters(self)``) gives what it gives, whatever the choice."""
    try:
        takes_choice = bool(inspect.signature(ctrl.spike_rasters).parameters)
    except (TypeError, ValueError):  # no signature to read (a builtin): call it as the interface says
        takes_choice = True
    return ctrl.spike_rasters if takes_choice else (lambda _choice: ctrl.spike_rasters())


class _Path:
    """The samples a run keeps for its metrics: one per period (time, θ, true marker, camera reading, target)."""

    def __init__(self) -> None:
        self.t: list[float] = []
        self.theta: list[np.ndarray] = []
        self.x_true: list[np.ndarray] = []
        self.x_camera: list[np.ndarray] = []
        self.target: list[np.ndarray] = []

    def keep(self, t: float, theta: np.ndarray, x_true: np.ndarray, x_s: np.ndarray, x_d: np.ndarray) -> None:
        self.t.append(t)
        self.theta.append(theta.copy())
        self.x_true.append(x_true)
        self.x_camera.append(x_s)
        self.target.append(x_d.copy())


class _Log:
    """What a run writes to its recorder (none: nothing), period by period, and the supervisor's events."""

    def __init__(self, recorder: Any | None, setup: RunSetup, rasters_of: Callable[[PopulationChoice], dict],
                 spike_populations: PopulationChoice):
        self.recorder, self.robot = recorder, setup.robot
        self.names = list(setup.robot.joint_names)
        self.rasters_of, self.spike_populations = rasters_of, spike_populations
        self.n_events = 0
        # a stereo rig's views: each one's calibration once, then the marker's pixels per period
        self.views = setup.camera.calibrations() if hasattr(setup.camera, "calibrations") else []
        self.recorder_size = (setup.camera.width, setup.camera.height)
        self.calibrated = False

    def state(self, t: float, theta: np.ndarray, theta_dot: np.ndarray, x_true: np.ndarray, x_s: np.ndarray,
              x_d: np.ndarray, pixels: np.ndarray | None = None) -> None:
        """The arm's state at ``t``: joints, link frames, marker (true, camera) and target; a stereo rig's pixels."""
        if self.recorder is None:
            return
        if self.views and pixels is not None:
            self._pixels(t, pixels)
        self.recorder.joint_state(t, self.names, theta, theta_dot)
        self.recorder.transforms(t, self.robot.link_frames(theta))
        self.recorder.point("/ee/true", t, x_true)
        self.recorder.point("/ee/camera", t, x_s)
        self.recorder.point("/target", t, x_d)

    def _pixels(self, t: float, pixels: np.ndarray) -> None:
        """Each view's calibration (at the first period) and the marker's measured pixel in it."""
        for k, (name, K, P) in enumerate(self.views):
            if not self.calibrated:
                width, height = self.recorder_size
                self.recorder.camera_calibration(f"/camera/{name}/calibration", t, f"camera_{name}", width, height,
                                                 K, P)
            self.recorder.image_point(f"/camera/{name}/marker", t, pixels[2 * k:2 * k + 2])
        self.calibrated = True

    def command(self, t: float, obs: Observation, cmd: Any, u: np.ndarray) -> None:
        """A period's velocities, the controller's internals and its spikes."""
        if self.recorder is None:
            return
        self.recorder.plane_vector("/velocity/reference", t, obs.xdot_ref)  # task-plane velocities: world frame
        self.recorder.vector("/velocity/command", t, u)  # joint velocities (rad/s), one per joint
        self.recorder.plane_vector("/velocity/camera", t, obs.xdot_s)
        if cmd.internals:
            self.recorder.values("/controller/internals", t, cmd.internals)
        for topic, raster in self.rasters_of(self.spike_populations).items():
            self.recorder.spikes(topic, t, *raster)  # steps, neurons (and the window's first step)

    def events(self, events: list[tuple[float, str]]) -> None:
        """The supervisor's events not logged yet."""
        if self.recorder is None:
            return
        for te, text in events[self.n_events:]:
            self.recorder.event(te, text)
        self.n_events = len(events)


class _GoalBar:
    """The progress bar of a run. It counts goals, whose number is known: a count of periods needs an estimate
    of each goal's length, and its total drifted and overran (547 of 527) as the goals took longer or shorter."""

    def __init__(self, n_goals: int, progress: bool, desc: str, first_goal: int):
        self.bar = tqdm(total=n_goals, disable=not progress, file=sys.stderr, unit="goal", mininterval=0.5,
                        desc=desc, leave=False)
        self.goal = first_goal

    def at_goal(self, index: int) -> None:
        if index != self.goal:  # goals ended since the last period
            self.bar.update(index - self.goal)
            self.goal = index

    def periods(self, k: int) -> None:
        if k % 25 == 0:
            self.bar.set_postfix_str(f"{k} periods", refresh=False)

    def all_done(self) -> None:
        self.bar.update(self.bar.total - self.bar.n)

    def close(self, k: int) -> None:
        self.bar.set_postfix_str(f"{k} periods", refresh=False)
        self.bar.refresh()  # its last state is drawn, whatever mininterval skipped
        self.bar.close()


class _Run:
    """One run's objects and its three moves: reposition the arm, start the next goal, run a control period."""

    def __init__(self, setup: RunSetup, logged: _Log):
        self.setup, self.logged = setup, logged
        self.robot, self.plant, self.ctrl = setup.robot, setup.plant, setup.controller
        self.sup = Supervisor(setup.plan)
        self.sensors = _Sensors(setup)
        self.path = _Path()
        self.n_joints = setup.robot.n_joints

    def reposition(self, xy: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        self.plant.reset(self.robot.ik_or_raise(xy, "the repositioning target"))
        return self.sensors.prime(self.robot.fk(self.plant.theta), self.plant.theta, self.plant.theta_dot)

    def moved_for_the_next_goal(self, k: int) -> tuple[int, float, np.ndarray, np.ndarray, np.ndarray]:
        """The arm put where the supervisor asks, the next goal started at period ``k``."""
        sup, t = self.sup, k * self.setup.dt
        x_s, enc = self.reposition(sup.pending_reposition)
        sup.pending_reposition = None
        sup.records[-1].t_start, sup.records[-1].k_start = t, k
        sup.events.append((t, "repositioned"))
        return k, t, x_s, enc, self.robot.fk(self.plant.theta)

    def control_period(self, t: float, k: int, x_true: np.ndarray, x_s: np.ndarray, enc: np.ndarray,
                       x_d: np.ndarray, episode_start: bool) -> None:
        """Steps 4 and 5 of a period: the reference, the controller's command, the log, the plant."""
        dt, n, plant = self.setup.dt, self.n_joints, self.plant
        xdot_s = np.zeros_like(x_s) if episode_start else (x_s - self.sensors.x_s_prev) / dt
        self.sensors.x_s_prev = x_s
        obs = Observation(t, k, x_s, xdot_s, enc[:n], enc[n:], x_d.copy(), self.setup.target_generator.reference(
            x_d, x_s), episode_start)
        if episode_start:
            self.ctrl.reset(obs)
        cmd = self.ctrl.step(obs)
        u = np.asarray(cmd.theta_dot, dtype=float)
        self.logged.state(t, plant.theta, plant.theta_dot, x_true, x_s, x_d, self.sensors.last_pixels)
        self.logged.command(t, obs, cmd, u)
        self.logged.events(self.sup.events)
        self.path.keep(t, plant.theta, x_true, x_s, x_d)
        plant.step(u, dt)


def run_loop(setup: RunSetup, recorder: Any | None = None, progress: bool = False,
             max_iterations: int | None = None, should_stop: Callable[[], bool] | None = None,
             spike_populations: PopulationChoice = RECORD_OUTPUTS) -> LoopResult:
    """Run the task's plan to the end (or ``max_iterations``); log through ``recorder`` when given, with the
    spikes of ``spike_populations`` (``recording.populations``).

    ``should_stop`` is polled once per control period (a signal handler's flag); when it says yes the
    loop ends there as if it had run out of iterations, and ``extra["interrupted"]`` is True.
    """
    dt, robot, plant, ctrl, plan = setup.dt, setup.robot, setup.plant, setup.controller, setup.plan
    logged = _Log(recorder, setup, _raster_source(ctrl), spike_populations)
    run = _Run(setup, logged)
    sup, sensors, path = run.sup, run.sensors, run.path
    if max_iterations is None:
        max_iterations = int(sum(np.ceil(g.timeout_s / dt) + 1 for g in plan.goals)) + 1
    signals = ctrl.signals()
    for signal in signals.values():  # this run's signals hold this run's periods (a controller carried on too)
        signal.clear()
    t0 = time.perf_counter()
    sup.start(0.0, 0, plan.start)
    run.reposition(plan.start if sup.pending_reposition is None else sup.pending_reposition)
    sup.pending_reposition = None
    episode_start = True
    bar = _GoalBar(len(plan.goals), progress, f"{plan.name}/{ctrl.name}", sup.index)
    k = 0
    x_d = sup.goal.target
    interrupted = False
    try:
        while k < max_iterations:
            if should_stop is not None and should_stop():
                interrupted = True
                break
            t = k * dt
            x_true = robot.fk(plant.theta)
            x_s, enc = sensors.read(x_true, plant.theta, plant.theta_dot)
            new_target = sup.update(t, k, x_s, x_true)
            if new_target is None:  # the last goal ended: this period is measured, so it is logged too
                path.keep(t, plant.theta, x_true, x_s, x_d)
                logged.state(t, plant.theta, plant.theta_dot, x_true, x_s, x_d, sensors.last_pixels)
                break
            if sup.pending_reposition is not None:
                # The period that ends a goal is logged with the arm held where the goal left it; the arm is
                # moved during that period and the new goal starts one period later, so logs and plots
                # never show the repositioning as a path.
                logged.state(t, plant.theta, np.zeros(run.n_joints), x_true, x_s, x_d, sensors.last_pixels)
                logged.events(sup.events)
                path.keep(t, plant.theta, x_true, x_s, x_d)
                k, t, x_s, enc, x_true = run.moved_for_the_next_goal(k + 1)
                episode_start = True
            bar.at_goal(sup.index)
            x_d = new_target
            run.control_period(t, k, x_true, x_s, enc, x_d, episode_start)
            episode_start = False
            k += 1
            bar.periods(k)
        if not interrupted and sup.done:  # every goal ended (an interrupted run's bar stays where it stopped)
            bar.all_done()
    finally:
        bar.close(k)
    logged.events(sup.events)
    if not sup.done:  # ran out of iterations: close the open goal as not reached
        rec = sup.records[-1]
        rec.t_end, rec.k_end, rec.reached, rec.x_end = k * dt, k, False, robot.fk(plant.theta)
    return LoopResult(dt, np.array(path.t), np.array(path.theta).reshape(-1, run.n_joints),
                      np.array(path.x_true).reshape(-1, sensors.task_dim),
                      np.array(path.x_camera).reshape(-1, sensors.task_dim),
                      np.array(path.target).reshape(-1, sensors.task_dim), sup.records, sup.events,
                      time.perf_counter() - t0,
                      {"marker_lost": sensors.lost, "iterations": k, "interrupted": interrupted},
                      {name: signal.rows() for name, signal in signals.items()})
