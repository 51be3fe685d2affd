"""From a validated config to the objects of one run: robot, plant, sensors, task plan, controller.

Every random draw comes from ``named_rng(seed, <object name>)``, so two runs with the same config and
seed are identical bit for bit, and adding a new random object does not shift the others' draws.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np

from cerebellum_lab.closed_loop.plan import TaskPlan
from cerebellum_lab.closed_loop.task_registry import available_tasks, get_task, validate_task_values
from cerebellum_lab.config.validate import check_camera_view, thread_policy, validate_controller, validate_robot
from cerebellum_lab.control import Controller, ControllerContext, TargetGenerator, build_controller, named_rng
from cerebellum_lab.errors import ConfigError
from cerebellum_lab.robot import PinholeCamera, VelocityJointPlant
from cerebellum_lab.robot.cameras import make_camera
from cerebellum_lab.robot.models import build_robot
from cerebellum_lab.robot.planar_arm import PlanarArm
from cerebellum_lab.robot.servo import make_plant, servo_settings
from cerebellum_lab.robot.stereo_camera import StereoCamera


@dataclass
class RunSetup:
    """Everything one closed-loop run is made of, built and checked before the first period.

    Attributes:
        dt: the control period (s).
        robot: the arm's kinematics (FK, Jacobian, IK, limits), n joints.
        plant: the joint-velocity drives (speed limit, first-order lag) that integrate the commands.
        camera: the pinhole camera that reads the marker (noise and quantisation in pixels).
        camera_delay: D, the camera's latency in control periods.
        encoder_delay: the encoders' latency in control periods.
        target_generator: TG, the reference velocity toward the current goal at the task's speed.
        plan: the task's goals in order (``closed_loop.plan``).
        controller: what turns an observation into joint velocities.
        margin: the workspace margin (rad) inside the joint limits that targets keep.
    """

    dt: float
    robot: PlanarArm
    plant: VelocityJointPlant
    camera: PinholeCamera | StereoCamera
    camera_delay: int
    encoder_delay: int
    target_generator: TargetGenerator
    plan: TaskPlan
    controller: Controller
    margin: float


def build_camera(r: Mapping[str, Any], robot: PlanarArm, seed: int) -> PinholeCamera | StereoCamera:
    """The camera of ``robot.camera.*``, with its noise drawn from the run's seed."""
    return make_camera(r["camera"], robot.plane_y, named_rng(seed, "robot.camera"), robot.task_dim)


def build_plan(t: Mapping[str, Any], robot: PlanarArm, seed: int, margin: float) -> TaskPlan:
    """The task's goals (its registered class plans them); ConfigError when a target or its path leaves
    the workspace, or when the task plans in another space than the arm moves in (a planar task on a
    spatial arm, or the reverse)."""
    check_task_space(t, robot)
    return get_task(t["name"]).plan(t, robot, seed, margin)


def check_task_space(t: Mapping[str, Any], robot: PlanarArm) -> None:
    """ConfigError on ``task.name`` when the task plans in another space than the arm moves in (a planar task on a
    spatial arm, or the reverse), naming the tasks of the arm's space."""
    task = get_task(t["name"])
    if task.task_dim != robot.task_dim:
        kind = {2: "a planar arm (robot=ur3, planar3)", 3: "a spatial arm (robot=ur3_spatial)"}
        fitting = ", ".join(n for n in available_tasks() if get_task(n).task_dim == robot.task_dim)
        raise ConfigError("task.name", t["name"], f"plans in {task.task_dim}-D, for {kind[task.task_dim]}; the "
                          f"robot moves in {robot.task_dim}-D: choose a {robot.task_dim}-D task ({fitting})")


@dataclass
class LoopParts:
    """Everything of one run but its controller, built and checked: what the controller's preparation and its
    factory are given (``context``), and the rest of :class:`RunSetup`."""

    dt: float
    robot: PlanarArm
    plant: VelocityJointPlant
    camera: PinholeCamera | StereoCamera
    target_generator: TargetGenerator
    plan: TaskPlan
    margin: float
    context: ControllerContext

    def with_controller(self, controller: Controller) -> RunSetup:
        """The run, with ``controller`` (built from :attr:`context`, or carried over from an earlier phase)."""
        ctx = self.context
        return RunSetup(self.dt, self.robot, self.plant, self.camera, ctx.camera_delay, ctx.encoder_delay,
                        self.target_generator, self.plan, controller, self.margin)


def build_parts(cfg: Mapping[str, Any]) -> LoopParts:
    """Validate ``cfg`` (robot, task, controller, seed; plain) and build the run's parts but its controller;
    ConfigError on bad values."""
    r, t, c = cfg["robot"], cfg["task"], cfg["controller"]
    validate_robot(r)
    validate_task_values(t)
    validate_controller(c)
    seed = int(cfg["seed"])
    robot = build_robot(r)
    margin = float(np.radians(r["workspace_margin_deg"]))
    cam = r["camera"]
    camera = build_camera(r, robot, seed)
    check_camera_view(robot, camera)
    plan = build_plan(t, robot, seed, margin)
    tg = TargetGenerator(t["speed"])
    dt = float(r["control_period"])
    ctx = ControllerContext(dt=dt, camera_delay=int(cam["delay_periods"]),
                            encoder_delay=int(r["encoder"]["delay_periods"]),
                            target_generator=tg, seed=seed, robot=robot, speed_limit=float(r["speed_limit"]),
                            lag_time_constant=float(r["lag_time_constant"]), servo=servo_settings(r), robot_config=r,
                            lesion=cfg.get("lesion"), threads=thread_policy(cfg.get("engine")))
    try:
        theta0 = robot.ik_or_raise(plan.start, "the task's start")
    except ValueError as error:
        raise ConfigError("task", str(error)) from None
    plant = make_plant(ctx.servo, robot.lower, robot.upper, r["speed_limit"], r["lag_time_constant"], theta0)
    return LoopParts(dt, robot, plant, camera, tg, plan, margin, ctx)


def build_run(cfg: Mapping[str, Any], controller: Controller | None = None, prepared: Any = None) -> RunSetup:
    """Validate ``cfg`` (robot, task, controller, seed) and build the run; ConfigError on bad values.

    The controller is built from ``prepared``, what a job step's
    :func:`~cerebellum_lab.control.base.prepare_controller` made for it (a spiking controller needs one:
    :func:`cerebellum_lab.jobs.preparation.prepared_run` does both steps). ``controller`` instead reuses an
    existing controller (with what it has learnt): experiments carry a learning controller from phase to phase.
    """
    parts = build_parts(cfg)
    if controller is None:
        return parts.with_controller(build_controller(cfg["controller"], parts.context, prepared))
    # a carried controller was built for a period, delay and speed: the new run must have them
    carried = (("dt", parts.dt, "robot.control_period"), ("delay", parts.context.camera_delay,
                                                           "robot.camera.delay_periods"),
               ("speed", parts.target_generator.speed, "task.speed"))
    for attr, value, key in carried:
        if hasattr(controller, attr) and getattr(controller, attr) != value:
            raise ConfigError(key, value, f"a controller carried over from an earlier phase was built for "
                                          f"{getattr(controller, attr)}; it cannot change between phases")
    return parts.with_controller(controller)
