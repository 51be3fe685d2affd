"""One closed-loop run into a folder: config.yaml, log.mcap and summary.json (its job draws the figure).

The servo job is one phase; a paper experiment is several, carrying its learning controller from one
to the next. Everything is validated and built before the first file is written.
"""

from __future__ import annotations

import logging
from pathlib import Path
from typing import TYPE_CHECKING, Any

from omegaconf import OmegaConf

from cerebellum_lab.closed_loop.build import build_run
from cerebellum_lab.closed_loop.loop import run_loop
from cerebellum_lab.closed_loop.summary import build_summary
from cerebellum_lab.control.base import RECORD_OUTPUTS, PopulationChoice
from cerebellum_lab.runtime.interrupt import STOP, RunInterruptedError
from cerebellum_lab.storage import run_dir as rd

if TYPE_CHECKING:
    from cerebellum_lab.closed_loop.build import RunSetup
    from cerebellum_lab.closed_loop.results import LoopResult
    from cerebellum_lab.control.base import Controller

log = logging.getLogger(__name__)


def run_phase(plain: dict[str, Any], out: Path, controller: Controller | None = None,
              setup: RunSetup | None = None) -> tuple[dict[str, Any], LoopResult, RunSetup]:
    """One closed-loop run of ``plain``'s task into ``out`` (config.yaml, log.mcap, summary.json; the job
    draws its figure, :func:`cerebellum_lab.jobs.run_figure.draw_run_figure`).

    ``controller`` carries a controller over from an earlier phase (keeping what it learnt); ``setup``
    a run already built (validated) by the caller. Returns (summary, loop result, setup).
    """
    setup = setup if setup is not None else build_run(plain, controller)
    out.mkdir(parents=True, exist_ok=True)
    rd.claim(out)
    rd.write_text_atomic(out / rd.CONFIG, OmegaConf.to_yaml(OmegaConf.create(plain)))
    recorder = None
    try:
        if plain.get("log_mcap", True):
            recorder = _open_recorder(plain, out, setup.robot)
        result = run_loop(setup, recorder, progress=bool(plain.get("progress", False)), should_stop=STOP,
                          spike_populations=recorded_choice(plain))
    finally:
        if recorder is not None:
            recorder.close()
    summary = build_summary(plain, result, setup.plan, str(out))
    summary["engine_threads"] = setup.controller.engine_threads()
    summary["inputs"] = rd.keep_inputs(out, setup.controller.inputs())
    summary["outputs"] = rd.write_outputs(out, setup.controller.outputs())
    if result.extra.get("interrupted"):  # SIGINT / SIGTERM: keep what the run did, marked as such
        summary["interrupted"] = STOP.signal_name
        rd.write_summary(out, summary)
        raise RunInterruptedError(STOP.signum or 2, f"the run so far ({result.extra['iterations']} control periods: "
                                  f"{rd.SUMMARY}, {rd.LOG}) is in {out}")
    rd.write_summary(out, summary)
    return summary, result, setup


def recorded_choice(plain: dict[str, Any]) -> PopulationChoice:
    """``recording.populations`` as the controllers take it: ``outputs``, ``all`` or a tuple of names."""
    choice = (plain.get("recording") or {}).get("populations", RECORD_OUTPUTS)
    return choice if isinstance(choice, str) else tuple(str(name) for name in choice)


def _live_view(live: dict[str, Any]) -> Any:
    """The process's Foxglove WebSocket server when ``live.enabled`` (recording.live), else None."""
    if not live.get("enabled"):
        return None
    from cerebellum_lab.recording.live import shared_live_view

    view = shared_live_view(str(live["host"]), int(live["port"]))
    if not getattr(view, "announced", False):
        view.announced = True
        log.info(f"live: Foxglove WebSocket at {view.url} (Foxglove: Open connection → Foxglove WebSocket; "
                 "layout foxglove/cerebellum_lab.json)")
    return view


def _open_recorder(plain: dict[str, Any], out: Path, robot: Any) -> Any:
    """The run's log.mcap recorder: poses in the robot's world frame (its plane mapped there), spikes
    as ``recording.spikes`` says, and the robot's URDF (attachment + /robot_description) when it has one."""
    from cerebellum_lab.recording import McapRecorder, Plane

    plane_y = float(robot.plane_y)
    spatial = getattr(robot, "task_dim", 2) == 3  # the task space is the world: no plane to map
    meta = {"task": plain["task"]["name"], "controller": plain["controller"]["name"],
            "seed": plain["seed"], "camera_delay": plain["robot"]["camera"]["delay_periods"],
            "control_period_s": plain["robot"]["control_period"],
            "plane": "poses in world coordinates; the task space is the world's x, y, z" if spatial else
            f"poses in world coordinates; plane x = x_world, y = z_world, at y_world = {plane_y:.6g} m"}
    spikes = str((plain.get("recording") or {}).get("spikes", "json"))
    recorder = McapRecorder(out / rd.LOG, flush_every_s=1.0, metadata=meta,
                            plane=None if spatial else Plane.of(*robot.plane_frame()),
                            spikes=spikes, live=_live_view(plain.get("live") or {}))
    try:
        urdf = robot.urdf_text()
        if urdf is not None:
            recorder.robot_description(urdf, name=f"{plain['robot']['name']}.urdf")
    except BaseException:
        recorder.close()
        raise
    return recorder
