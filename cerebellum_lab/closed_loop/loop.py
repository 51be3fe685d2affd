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
        self.cam_line = DelayLine(setup.camera_delay, np.zeros(2))
        self.enc_line = DelayLine(setup.encoder_delay, np.zeros(2 * self.n_joints))  # θ, θ̇
        self.last_reading = np.zeros(2)
        self.x_s_prev = np.zeros(2)
        self.lost = 0

    def _reading(self, x_true: np.ndarray) -> np.ndarray:
        uv = self.camera.measure(x_true)
        if self.camera.in_view(uv):
            self.last_reading = self.camera.to_plane(uv)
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


def run_loop(setup: RunSetup, recorder: Any | None = None, progress: bool = False,
             max_iterations: int | None = None, should_stop: Callable[[], bool] | None = None,
             spike_populations: PopulationChoice = RECORD_OUTPUTS) -> LoopResult:
    """Run the task's plan to the end (or ``max_iterations``); log through ``recorder`` when given, with the
    spikes of ``spike_populations`` (``recording.populations``).

    ``should_stop`` is polled once per control period (a signal handler's flag); when it says yes the
    loop ends there as if it had run out of iterations, and ``extra["interrupted"]`` is True.
    """
    dt, robot, plant, ctrl, tg = setup.dt, setup.robot, setup.plant, setup.controller, setup.target_generator
    plan = setup.plan
    names = list(robot.joint_names)
    n_joints = robot.n_joints
    sup = Supervisor(plan)
    sensors = _Sensors(setup)
    rasters_of = _raster_source(ctrl)
    if max_iterations is None:
        max_iterations = int(sum(np.ceil(g.timeout_s / dt) + 1 for g in plan.goals)) + 1
    n_events = 0

    def reposition(xy: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        plant.reset(robot.ik_or_raise(xy, "the repositioning target"))
        return sensors.prime(robot.fk(plant.theta), plant.theta, plant.theta_dot)

    ts, thetas, xs_true, xs_cam, targets = [], [], [], [], []

    def keep(t: float, x_true: np.ndarray, x_s: np.ndarray, x_d: np.ndarray) -> None:
        """Store one period of the true path, the camera reading and the target for the metrics."""
        ts.append(t)
        thetas.append(plant.theta.copy())
        xs_true.append(x_true)
        xs_cam.append(x_s)
        targets.append(x_d.copy())

    def log_state(t: float, theta_dot: np.ndarray, x_true: np.ndarray, x_s: np.ndarray, x_d: np.ndarray) -> None:
        """The arm's state at ``t`` into the log: joints, link frames, marker (true, camera) and target."""
        recorder.joint_state(t, names, plant.theta, theta_dot)
        recorder.transforms(t, robot.link_frames(plant.theta))
        recorder.point("/ee/true", t, x_true)
        recorder.point("/ee/camera", t, x_s)
        recorder.point("/target", t, x_d)

    t0 = time.perf_counter()
    sup.start(0.0, 0, plan.start)
    reposition(plan.start if sup.pending_reposition is None else sup.pending_reposition)
    sup.pending_reposition = None
    episode_start = True
    # The bar counts goals, whose number is known: a count of periods needs an estimate of each goal's
    # length, and its total drifted and overran (547 of 527) as the goals took longer or shorter than it.
    bar = tqdm(total=len(plan.goals), disable=not progress, file=sys.stderr, unit="goal", mininterval=0.5,
               desc=f"{plan.name}/{ctrl.name}", leave=False)
    k = 0
    bar_goal = sup.index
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
                keep(t, x_true, x_s, x_d)
                if recorder is not None:
                    log_state(t, plant.theta_dot, x_true, x_s, x_d)
                break
            if sup.pending_reposition is not None:
                # The period that ends a goal is logged with the arm held where the goal left it; the arm is
                # moved during that period and the new goal starts one period later, so logs and plots
                # never show the repositioning as a path.
                if recorder is not None:
                    log_state(t, np.zeros(n_joints), x_true, x_s, x_d)
                    for te, text in sup.events[n_events:]:
                        recorder.event(te, text)
                    n_events = len(sup.events)
                keep(t, x_true, x_s, x_d)
                k += 1
                t = k * dt
                x_s, enc = reposition(sup.pending_reposition)
                sup.pending_reposition = None
                sup.records[-1].t_start, sup.records[-1].k_start = t, k
                sup.events.append((t, "repositioned"))
                x_true = robot.fk(plant.theta)
                episode_start = True
            if sup.index != bar_goal:  # goals ended since the last period
                bar.update(sup.index - bar_goal)
                bar_goal = sup.index
            x_d = new_target
            xdot_s = np.zeros(2) if episode_start else (x_s - sensors.x_s_prev) / dt
            sensors.x_s_prev = x_s
            xdot_ref = tg.reference(x_d, x_s)
            obs = Observation(t, k, x_s, xdot_s, enc[:n_joints], enc[n_joints:], x_d.copy(), xdot_ref, episode_start)
            if episode_start:
                ctrl.reset(obs)
            episode_start = False
            cmd = ctrl.step(obs)
            u = np.asarray(cmd.theta_dot, dtype=float)
            if recorder is not None:
                log_state(t, plant.theta_dot, x_true, x_s, x_d)
                recorder.plane_vector("/velocity/reference", t, xdot_ref)  # task-plane velocities: world frame
                recorder.vector("/velocity/command", t, u)  # joint velocities (rad/s), one per joint
                recorder.plane_vector("/velocity/camera", t, xdot_s)
                if cmd.internals:
                    recorder.values("/controller/internals", t, cmd.internals)
                for topic, raster in rasters_of(spike_populations).items():
                    recorder.spikes(topic, t, *raster)  # steps, neurons (and the window's first step)
                for te, text in sup.events[n_events:]:
                    recorder.event(te, text)
                n_events = len(sup.events)
            keep(t, x_true, x_s, x_d)
            plant.step(u, dt)
            k += 1
            if k % 25 == 0:
                bar.set_postfix_str(f"{k} periods", refresh=False)
        if not interrupted and sup.done:  # every goal ended (an interrupted run's bar stays where it stopped)
            bar.update(bar.total - bar.n)
    finally:
        bar.set_postfix_str(f"{k} periods", refresh=False)
        bar.refresh()  # its last state is drawn, whatever mininterval skipped
        bar.close()
    t_end = k * dt
    if recorder is not None:
        for te, text in sup.events[n_events:]:
            recorder.event(te, text)
    if not sup.done:  # ran out of iterations: close the open goal as not reached
        rec = sup.records[-1]
        rec.t_end, rec.k_end, rec.reached, rec.x_end = t_end, k, False, robot.fk(plant.theta)
    return LoopResult(dt, np.array(ts), np.array(thetas).reshape(-1, n_joints), np.array(xs_true).reshape(-1, 2),
                      np.array(xs_cam).reshape(-1, 2), np.array(targets).reshape(-1, 2), sup.records, sup.events,
                      time.perf_counter() - t0, {"marker_lost": sensors.lost, "iterations": k,
                                                   "interrupted": interrupted})
