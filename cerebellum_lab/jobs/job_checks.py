"""Every check a ``cerebellum-lab`` job needs before it starts, cheap enough to run for every job of a sweep.

The preflight (``cerebellum_lab.guards.preflight``) calls ``jobs.runner.check_job`` on each job's plain
config before Hydra creates a folder; the job itself calls it again (a programmatic caller gets the
same checks). Order: the values (types, ranges, finiteness), then the memory and time the config
implies (before anything large is built), then the geometry (targets inside the workspace, the
workspace inside the camera image). Nothing here writes a file.
"""

from __future__ import annotations

import json
from collections.abc import Iterator, Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from cerebellum_lab.closed_loop.build import build_camera, build_plan, check_task_space
from cerebellum_lab.closed_loop.task_registry import get_task, validate_task_values
from cerebellum_lab.config.export_metadata import check_export_settings
from cerebellum_lab.config.renamed_keys import check_renamed_keys, given_as
from cerebellum_lab.config.validate import (
    check_camera_view,
    check_numbers_finite,
    require_planar,
    thread_policy,
    validate_controller,
    validate_robot,
    validate_seed,
)
from cerebellum_lab.errors import ConfigError
from cerebellum_lab.network.footprint import footprint
from cerebellum_lab.network.spec import network_spec_from_config
from cerebellum_lab.robot.models import build_robot
from cerebellum_lab.runtime.resources import Footprint, Limits, limits_from_config
from cerebellum_lab.runtime.run_folder import check_folder_usable

#: Mappings whose keys a job checks itself, so ``+<mapping>.<key>=`` may add one (paper.held_out takes
#: any task key; validate_paper_config refuses the others).
OPEN_MAPPINGS = ("paper.held_out",)
#: Python and plant cost of one control period without networks (measured: ~0.1 ms, jacobian).
SECONDS_PER_PERIOD = 3e-4
#: Memory kept per control period (true path, camera reading, target, joint angles) and per goal.
BYTES_PER_PERIOD = 1_000
BYTES_PER_GOAL = 2_000
#: A delay line keeps one small array per period of delay (camera: 2 values, encoders: 4).
BYTES_PER_DELAY_PERIOD = 150


def networks_in(config: Any, path: str = "") -> Iterator[tuple[str, Mapping[str, Any]]]:
    """Every network description (a mapping with populations and projections) in a plain config."""
    if isinstance(config, Mapping):
        if "populations" in config and "projections" in config:
            yield path, config
            return
        for key, value in config.items():
            yield from networks_in(value, f"{path}.{key}" if path else str(key))


def add_networks(plain: Mapping[str, Any], steps: float, fp: Footprint,
                 duration: tuple[str, Any] | None = None) -> float:
    """Add each network's memory and the time of ``steps`` simulated steps; returns seconds per step.

    ``duration`` (key, value): the config key that sets how long the networks run, named when the time
    is too long (the network's size is named when its memory is).
    """
    per_step = 0.0
    dimensions = {"joints": build_robot(plain["robot"]).n_joints} if "robot" in plain else {}
    for path, node in networks_in({k: v for k, v in plain.items() if k not in ("hydra", "paper")}):
        spec = network_spec_from_config(node, path, dimensions)  # laid out for the run's robot, as the controller
        size = footprint(spec)
        biggest = max(spec.populations, key=lambda name: spec.populations[name].size)
        key = f"{path}.populations.{biggest}.assembly_size"
        what = f"{path}: {size.neurons} neurons, {size.synapses} synapses"
        fp.add_memory(key, spec.populations[biggest].assembly_size, size.peak_bytes, what)
        time_key, time_value = duration or (key, spec.populations[biggest].assembly_size)
        fp.add_time(time_key, time_value, size.seconds_per_step * steps, f"{what}, {steps:.3g} steps")
        per_step += size.seconds_per_step
    return per_step


def add_servo(plain: Mapping[str, Any], fp: Footprint) -> None:
    """Memory and time of one closed-loop run of ``plain``'s task (an upper bound: every goal times out)."""
    r, t = plain["robot"], plain["task"]
    key, goals = get_task(t["name"]).goal_count(t)  # the key that sets the number of goals, and that number
    value = t[key.split(".")[1]]
    dt = float(r["control_period"])
    periods = goals * (float(t["timeout_s"]) / dt + 1.0)
    fp.add_memory(key, value, goals * BYTES_PER_GOAL + periods * BYTES_PER_PERIOD, f"{goals:.3g} goals")
    for part, prefix, what in ((r["camera"], "robot.camera", "the camera's delay line"),
                               (r["encoder"], "robot.encoder", "the encoders' delay line")):
        fp.add_memory(given_as(part, prefix, "delay_periods"), part["delay_periods"],
                      (float(part["delay_periods"]) + 1) * BYTES_PER_DELAY_PERIOD, what)
    delay = plain["controller"].get("delay_periods")
    if isinstance(delay, int) and not isinstance(delay, bool):  # a Smith predictor's model delay line
        fp.add_memory(given_as(plain["controller"], "controller", "delay_periods"), delay,
                      (float(delay) + 1) * 3 * BYTES_PER_DELAY_PERIOD, "the Smith predictor's delay lines")
    paper = plain.get("paper") or {}
    if plain.get("job") == "paper":  # the training phases come on top of the measured ones
        training = {"random_reach": ("paper.training_iterations", paper.get("training_iterations", 0), 1.0),
                    "radial": ("paper.rounds", paper.get("rounds", 1), periods),
                    "contour": ("paper.training_laps", paper.get("training_laps", 0), periods)}.get(
                        paper.get("experiment"))
        if training is not None:
            key, value = training[0], training[1]
            periods += float(value) * training[2]
    steps = periods * max(1.0, round(dt * 1000.0)) * 2.0  # a cerebellum runs its network twice per period
    fp.add_time(key, value, periods * SECONDS_PER_PERIOD, f"{periods:.3g} control periods")
    add_networks(plain, steps, fp, (key, value))


def check_servo_values(plain: Mapping[str, Any]) -> None:
    validate_robot(plain["robot"])
    validate_task_values(plain["task"])
    validate_controller(plain["controller"])


#: The (task, robot, seed) whose plan was checked and fits, by their JSON text: planning a task checks
#: every target and path against the workspace (~50 ms), and the jobs of a sweep over other keys (an
#: Optuna preflight's corners of the cerebellum's parameters, a basic sweep's grid) share one plan.
_PLANS_FIT: set[str] = set()
#: More entries than this and the set starts over (a long-lived notebook process).
_PLANS_KEPT = 4096


def check_plan(t: Mapping[str, Any], r: Mapping[str, Any], robot: Any, seed: int) -> None:
    """The task's goals inside the workspace (``build_plan``; ConfigError if not), once per distinct
    (task, robot, seed): a plan depends on nothing else, and a refusal is never remembered."""
    key = json.dumps([t, r, seed], sort_keys=True, default=repr)
    if key in _PLANS_FIT:
        return
    build_plan(t, robot, seed, float(np.radians(r["workspace_margin_deg"])))
    if len(_PLANS_FIT) >= _PLANS_KEPT:
        _PLANS_FIT.clear()
    _PLANS_FIT.add(key)


def check_geometry(plain: Mapping[str, Any]) -> None:
    """The task's targets and paths inside the workspace, and the workspace inside the image."""
    r = plain["robot"]
    robot = build_robot(r)
    check_camera_view(robot, build_camera(r, robot, int(plain["seed"])))
    check_task_space(plain["task"], robot)  # before the controller's layout: the task says which arm was meant
    check_controller_settings(plain, robot)
    check_plan(plain["task"], r, robot, int(plain["seed"]))


#: Switches of every job: each must be true or false (an untyped "maybe" would read as true).
SWITCHES = ("figures", "progress", "log_mcap")


def check_switches(plain: Mapping[str, Any]) -> None:
    for key in SWITCHES:
        if key in plain and not isinstance(plain[key], bool):
            raise ConfigError(key, plain[key], "must be true or false")


def _network_populations(controller: Any) -> dict[str, list[str]]:
    """{network name: population names} of the spiking networks a controller config declares (its own
    ``network`` and its sub-controllers', as dm_cb's ``dm`` and ``cb``)."""
    found: dict[str, list[str]] = {}
    if not isinstance(controller, Mapping):
        return found
    for section in [controller, *(v for v in controller.values() if isinstance(v, Mapping))]:
        network = section.get("network")
        if isinstance(network, Mapping) and isinstance(network.get("populations"), Mapping):
            found[str(network.get("name", "network"))] = [str(name) for name in network["populations"]]
    return found


def check_recording(plain: Mapping[str, Any]) -> None:
    """``recording.spikes`` one of the recorder's spike modes (a typo would silently log JSON), and
    ``recording.populations`` ``outputs``, ``all`` or a list of populations of the controller's networks."""
    from cerebellum_lab.control.base import RECORD_ALL, RECORD_OUTPUTS
    from cerebellum_lab.recording import SPIKE_MODES

    recording = plain.get("recording", {"spikes": "json"})
    allowed = "{spikes: json|compact|off, populations: outputs|all|[NAME, ...]} (configs/config.yaml)"
    if not isinstance(recording, Mapping) or "spikes" not in recording or not set(recording) <= {"spikes",
                                                                                                   "populations"}:
        raise ConfigError("recording", recording, f"must be {allowed}")
    if recording["spikes"] not in SPIKE_MODES:
        raise ConfigError("recording.spikes", recording["spikes"], f"choose one of {', '.join(SPIKE_MODES)}")
    choice = recording.get("populations", RECORD_OUTPUTS)
    if choice in (RECORD_OUTPUTS, RECORD_ALL):
        return
    networks = _network_populations(plain.get("controller"))
    names = sorted({name for populations in networks.values() for name in populations})
    what = (f"{RECORD_OUTPUTS}, {RECORD_ALL}, or a list of the controller's populations ({', '.join(names)})"
            if names else f"{RECORD_OUTPUTS} or {RECORD_ALL} (this controller runs no spiking network)")
    if isinstance(choice, str) or not isinstance(choice, Sequence) or not choice:
        raise ConfigError("recording.populations", choice, f"choose {what}")
    for i, name in enumerate(choice):
        if not isinstance(name, str) or name not in names:
            raise ConfigError("recording.populations", name, f"not a population of the controller's networks; "
                              f"choose {what}")
        if name in choice[:i]:
            raise ConfigError("recording.populations", name, "is named twice; name each population once")


def check_live(plain: Mapping[str, Any]) -> None:
    """``live.*``: a switch, and (when on) a host and port the server can bind, checked before any file is
    written (recording.live.check_bindable). A server this process already runs (a paper experiment's
    later phases) holds its port: that is not a port in use."""
    live = plain.get("live", {"enabled": False})
    if not isinstance(live, Mapping) or set(live) != {"enabled", "host", "port"}:
        raise ConfigError("live", live, "must be {enabled: true|false, host: <address>, port: <0–65535>} "
                          "(configs/config.yaml)")
    if not isinstance(live["enabled"], bool):
        raise ConfigError("live.enabled", live["enabled"], "must be true or false")
    if not live["enabled"]:
        return
    if not plain.get("log_mcap", True):
        raise ConfigError("live.enabled", True, "streams what log.mcap records: it needs log_mcap=true")
    from cerebellum_lab.recording import live as live_view

    running = live_view.running_view()
    if running is not None and (running.host, running.requested_port) == (live["host"], live["port"]):
        return
    live_view.check_bindable(live["host"], live["port"])


#: The sections every closed-loop job needs (``~controller`` deletes one).
SECTIONS = ("robot", "task", "controller")


def check_sections(plain: Mapping[str, Any]) -> None:
    for key in SECTIONS:
        if not isinstance(plain.get(key), Mapping):
            raise ConfigError(key, plain.get(key), f"is required: choose one of configs/{key}/ (e.g. {key}=...)")


#: The most cells a joint grid may have: the 100 × 100 that a 2-joint arm's grids allow (babbling's visit counts,
#: a grade's postures), so that an arm of more joints gets fewer per joint (21 for 3), never more memory or time.
MAX_JOINT_CELLS = 100**2


def check_joint_cells(key: str, grid: int, n_joints: int) -> None:
    """``grid`` points per joint for ``n_joints`` joints: at most :data:`MAX_JOINT_CELLS` in all (ConfigError)."""
    if grid**n_joints > MAX_JOINT_CELLS:
        per_joint = 1
        while (per_joint + 1) ** n_joints <= MAX_JOINT_CELLS:
            per_joint += 1
        raise ConfigError(key, grid, f"{grid} per joint is {grid}^{n_joints} cells for the robot's {n_joints} joints; "
                          f"at most {MAX_JOINT_CELLS} in all ({per_joint} per joint)")


def check_reliable_region(dm: Mapping[str, Any], dm_key: str, robot: Any) -> None:
    """The DM's ``reliable_region`` as a point of the robot's task space (2 numbers in the plane, 3 on the spatial
    arm) and a radius > 0, or both null: the cerebellum babbles and the random targets are drawn there."""
    from cerebellum_lab.config.validate import check_vector

    region = dm.get("reliable_region") or {}
    if region.get("center") is None and region.get("radius") is None:
        return
    check_vector(region.get("center"), f"{dm_key}.reliable_region.center", int(getattr(robot, "task_dim", 2)))
    radius = region.get("radius")
    if isinstance(radius, bool) or not isinstance(radius, (int, float)) or not float(radius) > 0:
        raise ConfigError(f"{dm_key}.reliable_region.radius", radius, "must be a radius > 0 m (or null with the "
                          "center: the whole workspace)")


def check_dm_for_robot(dm: Mapping[str, Any], dm_key: str, robot: Any) -> None:
    """What of a DM's config depends on the robot's joint count (no network is compiled): the conjunctive
    code's grid, the assemblies as laid out for the robot, the babbling's waypoints and joint grid."""
    from cerebellum_lab.control.babbling import HALTON_POINT_BASES
    from cerebellum_lab.control.dm_controller import babbling_settings, check_input_layout, check_network_layout

    check_input_layout(dm, dm_key, robot.n_joints, robot.task_dim)
    spec = network_spec_from_config(dm["network"], f"{dm_key}.network", {"joints": robot.n_joints})
    check_network_layout(dm, spec, dm_key, robot.n_joints, robot.task_dim)
    b = babbling_settings(dm, dm_key)
    check_reliable_region(dm, dm_key, robot)
    if robot.task_dim != 2 and b.novelty_directions is not None:
        raise ConfigError(f"{dm_key}.babbling.novelty_directions", b.novelty_directions, "bins the directions of a "
                          "plane's ẋ; on a spatial arm leave it null")
    if b.strategy == "coverage" and robot.n_joints > len(HALTON_POINT_BASES):
        raise ConfigError(f"{dm_key}.babbling.strategy", b.strategy, f"its waypoints are laid out for at "
                          f"most {len(HALTON_POINT_BASES)} joints; the robot has {robot.n_joints}: choose random "
                          "or even")
    check_joint_cells(f"{dm_key}.babbling.grid", b.grid, robot.n_joints)


def check_mossy_fibres(cb: Mapping[str, Any], inputs: tuple[str, ...], n_joints: int) -> None:
    """The cerebellum's MF assemblies as laid out for the robot: per input, one per joint (θ, θ̇) or one per task
    DOF (ẋ_ref: the DCN's assembly pairs), as ``control.cerebellum.CerebellarForwardModel`` reads them (which
    refuses them only once the run has started, after the DM)."""
    from cerebellum_lab.control.cerebellum import mossy_fibre_counts

    spec = network_spec_from_config(cb["network"], "controller.cb.network", {"joints": n_joints})
    if "MF" not in spec.populations or "DCN" not in spec.populations:
        return  # the forward model names the populations it needs
    dims = mossy_fibre_counts(n_joints, spec.populations["DCN"].n_assemblies // 2)
    mf = spec.populations["MF"]
    if mf.n_assemblies != sum(dims[x] for x in inputs):
        layout = ", ".join(f"{dims[x]} {x}" for x in inputs)
        raise ConfigError("controller.cb.network.populations.MF.assemblies", mf.assembly_names,
                          f"needs {layout} assemblies (in that order) for controller.cb.coding.inputs {list(inputs)} "
                          f"on the robot's {n_joints} joints")


def check_cerebellum_axes(cb: Mapping[str, Any], robot: Any) -> None:
    """The cerebellum's output as laid out for the task space: a push-pull pair of PC, IO and DCN assemblies per
    task axis (the camera's plane 2, the spatial arm's world 3), refused naming the first of the DCN's, PC's and IO's
    assemblies that is not, with the controller that lays them out for this robot."""
    spec = network_spec_from_config(cb["network"], "controller.cb.network", {"joints": robot.n_joints})
    task_dim = int(getattr(robot, "task_dim", 2))
    for name in ("DCN", "PC", "IO"):
        population = spec.populations.get(name)
        if population is None or population.n_assemblies == 2 * task_dim:
            continue
        instead = "controller=dm_cb3d" if task_dim == 3 else "controller=dm_cb"
        raise ConfigError(f"controller.cb.network.populations.{name}.assemblies", population.assembly_names,
                          f"needs a push-pull pair per task axis: {2 * task_dim} assemblies for the robot's "
                          f"{task_dim}-D task space ({instead} lays the cerebellum out for it)")


#: Controllers that plan in the camera's plane only: the coarse maps turn ẋ by an angle in the plane.
PLANAR_ONLY_CONTROLLERS = ("coarse", "coarse_smith")


def check_controller_settings(plain: Mapping[str, Any], robot: Any) -> None:
    """The learning controllers' settings, checked by their own builders (no network is compiled)."""
    from cerebellum_lab.control.cb_controller import cb_coding, smith_settings
    from cerebellum_lab.control.dm_controller import dm_coding
    from cerebellum_lab.control.dm_training import check_checkpoint_file

    c = plain["controller"]
    if c["name"] in PLANAR_ONLY_CONTROLLERS:
        require_planar(robot, "controller.name", c["name"], f"controller={c['name']}")
    if c["name"] == "dm_cb":  # before the DM's checks: the layout's message names the controller to choose
        check_cerebellum_axes(c["cb"], robot)
    dt = float(plain["robot"]["control_period"])
    for dm_key, dm in (("controller", c if c["name"] == "dm" else None),
                       ("controller.dm", c.get("dm") if c["name"] == "dm_cb" else None)):
        if dm is None:
            continue
        dm_coding(dm, robot.lower, robot.upper, dt, dm_key, robot.task_dim)
        check_dm_for_robot(dm, dm_key, robot)
        check_folder_usable(dm.get("cache_dir"), f"{dm_key}.cache_dir")
        checkpoint = dm.get("checkpoint")
        if checkpoint is not None and not (isinstance(checkpoint, str) and Path(checkpoint).is_file()):
            raise ConfigError(f"{dm_key}.checkpoint", checkpoint, "must be the path of a DM checkpoint (.npz) or null")
        if checkpoint is not None:
            check_checkpoint_file(f"{dm_key}.checkpoint", checkpoint)  # read now: refused before any work
    if c["name"] == "dm_cb":
        coding = cb_coding(c["cb"]["coding"], robot.lower, robot.upper, dt)
        check_mossy_fibres(c["cb"], coding.inputs, robot.n_joints)
        smith = smith_settings(c["smith"])
        if not smith.e_pred_filter_periods >= 0:
            raise ConfigError("controller.smith.e_pred_filter_periods", smith.e_pred_filter_periods,
                              "must be ≥ 0 control periods (0: no filter)")


def check_lesion(plain: Mapping[str, Any]) -> None:
    """``lesion.kind`` one of LESIONS, ``lesion.fraction`` in [0, 1); a lesion needs a cerebellum."""
    from cerebellum_lab.control.cerebellum import LESIONS

    lesion = plain.get("lesion")
    if not isinstance(lesion, Mapping) or set(lesion) != {"kind", "fraction"}:
        raise ConfigError("lesion", lesion, f"choose lesion=<one of {', '.join(LESIONS)}> (configs/lesion/)")
    if lesion["kind"] not in LESIONS:
        raise ConfigError("lesion.kind", lesion["kind"], f"choose one of {', '.join(LESIONS)}")
    fraction = lesion["fraction"]
    if isinstance(fraction, bool) or not isinstance(fraction, (int, float)) or not 0.0 <= fraction < 1.0:
        raise ConfigError("lesion.fraction", fraction, "must be a fraction of the granule cells in [0, 1)")
    if fraction and lesion["kind"] != "gc_fraction":  # only the granule-cell lesion has a size
        raise ConfigError("lesion.fraction", fraction, f"applies to lesion=gc_fraction only; lesion={lesion['kind']} "
                          "takes none (0)")
    if lesion["kind"] != "none" and plain["controller"]["name"] != "dm_cb":
        raise ConfigError("lesion", lesion["kind"], f"lesions the cerebellum, but controller="
                          f"{plain['controller']['name']} has none: use controller=dm_cb or a paper experiment")


def check_common(plain: Mapping[str, Any]) -> Limits:
    """What every job's config must hold whatever the job (finite numbers, the seed, the switches, the
    recording, the live view, the export's metadata, the engine, the sections, the lesion, the limits);
    returns the limits."""
    check_numbers_finite(plain)
    check_renamed_keys(plain)
    validate_seed(plain.get("seed"))
    check_switches(plain)
    check_recording(plain)
    check_live(plain)
    check_export_settings(plain)
    thread_policy(plain.get("engine"))
    check_sections(plain)
    check_lesion(plain)
    return limits_from_config(plain.get("limits"))


def check_babbling_job_size(plain: Mapping[str, Any], limits: Limits, fp: Footprint) -> None:
    """``job: dm_babbling``: its settings, the DM for the robot, the grading grid, the babbling's size."""
    from cerebellum_lab.jobs.dm_babbling import check_babbling_job

    iterations = check_babbling_job(plain)
    validate_robot(plain["robot"])
    robot = build_robot(plain["robot"])
    check_dm_for_robot(plain["controller"], "controller", robot)
    check_joint_cells("babbling_job.grid", int(plain["babbling_job"]["grid"]), robot.n_joints)
    steps = iterations * max(1.0, round(float(plain["robot"]["control_period"]) * 1000.0))
    fp.add_time("controller.babbling.iterations", iterations, iterations * SECONDS_PER_PERIOD, "babbling")
    add_networks(plain, steps, fp, ("controller.babbling.iterations", iterations))
    fp.check(limits)


def check_paper_job(plain: Mapping[str, Any], limits: Limits, fp: Footprint) -> None:
    """``job: paper``: ``paper.*``, the servo values, the size of every phase, the geometry of the task and of
    its held-out test."""
    from cerebellum_lab.jobs.paper_config import held_out_config, validate_paper_config

    paper = validate_paper_config(plain)
    check_servo_values(plain)
    add_servo(plain, fp)
    fp.check(limits)
    check_geometry(plain)
    check_geometry(held_out_config(plain, paper))


def check_servo_job(plain: Mapping[str, Any], limits: Limits, fp: Footprint) -> None:
    """``job: servo``: the values, the run's size, the geometry."""
    check_servo_values(plain)
    add_servo(plain, fp)
    fp.check(limits)
    check_geometry(plain)
