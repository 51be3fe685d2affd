"""The DM as a controller (``controller=dm``), and the training-or-loading that precedes it.

``controller=dm`` needs a trained map. With ``controller.checkpoint=PATH`` it loads those weights;
without, it looks in ``controller.cache_dir`` for the checkpoint of the same DM config, babbling
settings, robot and seed (the file name holds a fingerprint of all of them), and trains and caches
it by motor babbling when there is none. It always says which file it used. An interrupted babbling
run leaves ``<fingerprint>.partial.npz`` behind and the next run resumes from it.

Control starts from the trained weights and the network's initial neuron state, whether the weights
were just trained or loaded, so a cached and a fresh run give the same commands bit for bit.
"""

from __future__ import annotations

import logging
from collections.abc import Mapping
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

import numpy as np

from cerebellum_lab.control.babbling import BABBLING_VERSION
from cerebellum_lab.control.base import (
    RECORD_OUTPUTS,
    Command,
    Controller,
    ControllerContext,
    Observation,
    PopulationChoice,
    SpikeRaster,
    WindowSpikes,
    register_controller,
)
from cerebellum_lab.control.differential_map import ConjunctiveCode, DifferentialMap, DMCoding
from cerebellum_lab.control.dm_training import (
    CHECKPOINT_FORMAT,
    BabblingArm,
    BabblingSettings,
    BabblingTrainer,
    CheckpointError,
    fingerprint,
    load_checkpoint,
)
from cerebellum_lab.errors import ConfigError
from cerebellum_lab.network.compiler import CompiledNetwork, compile_network
from cerebellum_lab.network.spec import NetworkSpec, laid_out_config, network_spec_from_config
from cerebellum_lab.network.thread_policy import ThreadPolicy
from cerebellum_lab.robot.cameras import camera_fingerprint
from cerebellum_lab.robot.models import robot_model
from cerebellum_lab.robot.servo import servo_settings
from cerebellum_lab.typed_config import check_bounds

log = logging.getLogger(__name__)
#: The cache files this process has said it loads (each is announced once per process).
_ANNOUNCED: set[Path] = set()


#: The name of the DM's checkpoint in a run folder (``controller.checkpoint=<run>/dm_checkpoint.npz``
#: re-makes the run).
DM_IN_RUN = "dm_checkpoint.npz"


@dataclass
class PreparedDM:
    """A DM network with trained weights, and where they came from."""

    network: CompiledNetwork
    coding: DMCoding
    weights: np.ndarray
    source: str  # "checkpoint", "cache" or "trained"
    path: Path
    meta: dict[str, Any]

    def inputs(self) -> dict[str, Path]:
        """The checkpoint a run folder keeps (:meth:`Controller.inputs`)."""
        return {DM_IN_RUN: self.path}

    def fresh(self, seed: int, threads: ThreadPolicy | None = None) -> DifferentialMap:
        """A DM at its initial neuron state carrying the trained weights (on ``threads``' count for its size)."""
        count = 1 if threads is None else threads.for_network(self.network.n_neurons)
        dm = DifferentialMap(self.network, self.coding, seed, threads=count)
        dm.simulation.set_weights(self.weights)
        return dm


def input_code(c: Mapping[str, Any], key: str = "controller.coding.input_code") -> ConjunctiveCode | None:
    """``coding.input_code`` (at ``key``): None (absent or null) is the paper's code."""
    node = c.get("input_code")
    if node is None:
        return None
    node = dict(node)
    if node.get("kind") != "conjunctive":
        raise ConfigError(f"{key}.kind", node.get("kind"), "choose 'conjunctive' (or input_code: null for the paper's)")
    grid = node.get("theta_grid")
    if not isinstance(grid, (list, tuple)) or not all(isinstance(n, int) and not isinstance(n, bool) and 2 <= n <= 100
                                                      for n in grid):
        raise ConfigError(f"{key}.theta_grid", grid, "must be a list of integers in 2 … 100 (cells per joint)")
    check_bounds(ConjunctiveCode, node, key, ConfigError)  # each field's range, declared with it
    return ConjunctiveCode(theta_grid=tuple(int(n) for n in grid), directions=int(node["directions"]),
                           theta_width=float(node["theta_width"]), direction_width=float(node["direction_width"]),
                           normalise=str(node["normalise"]), min_speed=float(node["min_speed"]))


def check_input_layout(cfg: Mapping[str, Any], key: str, n_joints: int, task_dim: int = 2) -> None:
    """A conjunctive code needs one grid axis per joint and an input population of exactly its size (a
    ConfigError naming the key)."""
    code = input_code(dict(cfg["coding"]), f"{key}.coding.input_code")
    if code is None:
        return
    if task_dim not in (2, 3):
        raise ConfigError(f"{key}.coding.input_code.kind", "conjunctive", "its directions are a ring (a plane) or a "
                          f"sphere (3-D); the robot moves in {task_dim}-D: choose the paper's code (input_code: null)")
    if len(code.theta_grid) != n_joints:
        raise ConfigError(f"{key}.coding.input_code.theta_grid", list(code.theta_grid),
                          f"needs one entry (cells) per joint: the robot has {n_joints} (and the input population "
                          f"{key}.network.populations.input then needs their product × directions neurons)")
    population = dict(dict(cfg["network"].get("populations") or {}).get("input") or {})
    size = population.get("assembly_size")
    assemblies = population.get("assemblies") or []
    if not isinstance(size, int) or size * max(1, len(assemblies)) != code.size:
        grid = " × ".join(str(n) for n in code.theta_grid)
        raise ConfigError(f"{key}.network.populations.input.assembly_size", size,
                          f"the conjunctive input code ({grid} joint cells × {code.directions} directions) needs "
                          f"{code.size} input neurons in one assembly (controller.coding.input_code)")


def check_network_layout(cfg: Mapping[str, Any], spec: NetworkSpec, key: str, n_joints: int,
                         task_dim: int = 2) -> None:
    """The DM's assemblies as laid out for the robot (``spec``, its names expanded): one θ̇ output assembly per
    joint, and for the paper's code one ẋ input assembly per task dimension (``task_dim``: the camera's plane 2,
    a spatial arm's 3) then one θ assembly per joint (a ConfigError naming the key, where the map itself would
    fail at its first iteration)."""
    populations = spec.populations
    if "input" not in populations or "output" not in populations:
        raise ConfigError(f"{key}.network.populations", sorted(populations), "a DM needs populations input and output")
    output = populations["output"]
    if output.n_assemblies != n_joints:
        raise ConfigError(f"{key}.network.populations.output.assemblies", output.assembly_names,
                          f"needs one θ̇ assembly per joint: the robot has {n_joints} (\"theta_dot_{{joints}}\" "
                          "lays them out)")
    inputs = populations["input"]
    paper_code = input_code(dict(cfg["coding"]), f"{key}.coding.input_code") is None
    if paper_code and inputs.n_assemblies != task_dim + n_joints:
        space = "the camera's plane" if task_dim == 2 else "the world's x, y, z"
        names = ", ".join(f"x_dot_{k + 1}" for k in range(task_dim))
        raise ConfigError(f"{key}.network.populations.input.assemblies", inputs.assembly_names,
                          f"needs {task_dim} ẋ assemblies ({space}) then one θ assembly per joint: "
                          f"{task_dim + n_joints} for the robot's {n_joints} ({names}, \"theta_{{joints}}\")")


def dm_coding(cfg: Mapping[str, Any], lower: np.ndarray, upper: np.ndarray, dt: float,
              key: str = "controller", task_dim: int = 2) -> DMCoding:
    """``coding:`` of the DM's config (at ``key``) with the robot's joint range and task dimension; a ConfigError
    naming the key."""
    c = dict(cfg["coding"])
    check_bounds(DMCoding, c, f"{key}.coding", ConfigError)  # each field's range, declared with it
    coding = DMCoding(
        x_dot_max=float(c["x_dot_max"]), theta_lower=tuple(float(x) for x in lower),
        theta_upper=tuple(float(x) for x in upper), theta_dot_max=float(c["theta_dot_max"]),
        input_amplitude=float(c["input_amplitude"]), output_amplitude=float(c["output_amplitude"]),
        width=float(c["width"]), noise_std=float(c["noise_std"]), steps_per_iteration=int(round(dt * 1000)),
        reference_speed=float(c["reference_speed"]), input_code=input_code(c, f"{key}.coding.input_code"),
        task_dim=int(task_dim),
    )
    coding.check(f"{key}.coding", ConfigError)  # the checks across fields, beside the class
    return coding


def babbling_settings(cfg: Mapping[str, Any], key: str = "controller") -> BabblingSettings:
    """``babbling:`` of the DM's config (at ``key``) as settings; a ConfigError naming the key for a bad value."""
    b = dict(cfg["babbling"])
    check_bounds(BabblingSettings, b, f"{key}.babbling", ConfigError)  # each field's range, declared with it
    optional = {name: b.get(name) for name in ("drift", "novelty_directions", "novelty_cap", "probe_every",
                                            "error_exponent", "error_smoothing")}
    settings = BabblingSettings(
        strategy=str(b["strategy"]), iterations=int(b["iterations"]), theta_dot_max=float(b["theta_dot_max"]),
        checkpoint_every=int(b["checkpoint_every"]), grid=int(b["grid"]),
        teach_velocity=str(b["teach_velocity"]),
        drift=None if optional["drift"] is None else float(optional["drift"]),
        novelty_directions=None if optional["novelty_directions"] is None else int(optional["novelty_directions"]),
        novelty_cap=None if optional["novelty_cap"] is None else float(optional["novelty_cap"]),
        revisit="least_visited" if b.get("revisit") is None else str(b["revisit"]),
        probe_every=None if optional["probe_every"] is None else int(optional["probe_every"]),
        error_exponent=None if optional["error_exponent"] is None else float(optional["error_exponent"]),
        error_smoothing=None if optional["error_smoothing"] is None else float(optional["error_smoothing"]),
        servo_acceleration=None if b.get("servo_acceleration") is None else float(b["servo_acceleration"]),
    )
    settings.check(f"{key}.babbling", ConfigError)  # the checks across fields, beside the class
    return settings


def build_babbling_arm(ctx: ControllerContext, settings: BabblingSettings | None = None) -> BabblingArm:
    """A plant and camera like the run's, for babbling (same robot config, own generators). Under speedj the
    babbling's commands are sent with ``settings.servo_acceleration`` (``speedj`` takes its acceleration with each
    command), where it is set."""
    from cerebellum_lab.control.base import named_rng
    from cerebellum_lab.robot.cameras import make_camera
    from cerebellum_lab.robot.servo import make_plant

    robot, r = ctx.robot, ctx.robot_config
    if robot is None or r is None:
        raise ValueError("babbling needs the run's robot and robot config in the controller context")
    camera = make_camera(r["camera"], robot.plane_y, named_rng(ctx.seed, "dm/babbling/camera"), robot.task_dim)
    # the servo of the robot config, the fingerprint's source (a context built by hand may not carry it)
    servo = servo_settings(r)
    if servo.kind == "speedj" and settings is not None and settings.servo_acceleration is not None:
        servo = replace(servo, acceleration=settings.servo_acceleration)
    plant = make_plant(servo, robot.lower, robot.upper, r["speed_limit"], r["lag_time_constant"],
                       0.5 * (robot.lower + robot.upper))
    return BabblingArm(plant, robot.fk, camera, ctx.dt)


def _robot_part(r: Mapping[str, Any] | None) -> dict[str, Any]:
    """The robot settings that change what babbling sees (not the camera delay: babbling ignores it)."""
    if r is None:
        return {}
    r = dict(r)
    camera = camera_fingerprint(r.get("camera", {}))
    keep = ("control_period", "locked_posture_deg", "shoulder_range_deg", "elbow_range_deg", "speed_limit",
            "lag_time_constant")
    # another model and its geometry (a link chain's): the UR3's part, and so its cached maps, stay as before
    geometry = {} if robot_model(r) == "ur3_planar" else {k: r[k] for k in ("model", "link_lengths", "joint_names",
                                                                            "joint_range_deg", "base",
                                                                            "pan_range_deg") if k in r}
    # another servo than the ideal changes what babbling sees; the ideal one is left out, so that every DM
    # trained before robot.servo existed keeps its fingerprint and its cache
    servo = dict(r.get("servo") or {})
    moved = {} if servo.get("kind", "ideal") == "ideal" else {"servo": servo}
    return {**{k: r.get(k) for k in keep}, **geometry, "camera": camera, **moved}


def _connectors_as_given(network: Mapping[str, Any]) -> dict[str, Any]:
    """``network`` with each connector's and each neuron's null parameters left out, and each plasticity rule's
    beyond the paper's rules' keys. Hydra's connector schema holds every registered connector's parameters
    (null unless given), its neuron schema every neuron model's (``model`` included), its plasticity schema every
    rule's, so installing a new connector, neuron model or rule would otherwise change every DM's fingerprint and
    retrain every cached map."""
    network = dict(network)
    network["projections"] = {
        name: {**projection, "connector": {k: v for k, v in dict(projection["connector"]).items() if v is not None}}
        for name, projection in dict(network.get("projections") or {}).items()
    }
    if isinstance(network.get("populations"), Mapping):
        network["populations"] = {
            name: {**population, "neuron": {k: v for k, v in dict(population["neuron"]).items() if v is not None}}
            if isinstance(population, Mapping) and isinstance(population.get("neuron"), Mapping) else population
            for name, population in dict(network["populations"]).items()
        }
    if isinstance(network.get("plasticity"), Mapping):  # a rule of an installed package: its nulls too
        network["plasticity"] = {
            name: {k: v for k, v in dict(rule).items() if v is not None or k in PAPER_RULE_KEYS}
            if isinstance(rule, Mapping) else rule
            for name, rule in dict(network["plasticity"]).items()
        }
    return network


#: The keys a plasticity entry had before the rules were registered types (the paper's two rules): their
#: nulls stay in the fingerprint, as they always were; another rule's null parameters are left out.
PAPER_RULE_KEYS = frozenset({"rule", "S_a", "S_b", "tau_a", "tau_b", "S", "tau_1", "tau_2", "pre_window",
                             "post_window", "w_min_exc", "w_max_exc", "w_min_inh", "w_max_inh"})


#: Keys added to the DM's config after its first maps were cached, each with the values that do what the code
#: did before it (null always; ``revisit: least_visited`` too). With such a value a key is left out of the
#: fingerprint: the paper's DM (controller=dm_paper) keeps the fingerprints, and so the cached maps, it had
#: before they existed.
_OFF = (None,)
LATER_KEYS: dict[str, dict[str, tuple[Any, ...]]] = {
    "coding": {"input_code": _OFF},
    "babbling": {"servo_acceleration": _OFF, "drift": _OFF, "novelty_directions": _OFF, "novelty_cap": _OFF,
                 "revisit": (None, "least_visited"), "probe_every": _OFF, "error_exponent": _OFF,
                 "error_smoothing": _OFF},
}


def _fingerprinted(cfg: Mapping[str, Any], node: str, robot_config: Mapping[str, Any] | None = None) -> dict[str, Any]:
    """``cfg[node]`` less the keys added later at a value that changes nothing (maps made before them keep their
    fingerprints), and less the babbling's servo acceleration where the run's servo is not speedj (it acts only
    there)."""
    part = dict(cfg[node])
    for key, as_before in LATER_KEYS[node].items():
        if part.get(key) in as_before:
            part.pop(key, None)
    if node == "babbling" and servo_settings(robot_config).kind != "speedj":
        part.pop("servo_acceleration", None)
    return part


def dm_setup(cfg: Mapping[str, Any], ctx: ControllerContext) -> tuple[CompiledNetwork, DMCoding, BabblingSettings,
                                                                       dict[str, Any]]:
    """The DM's network, coding and babbling settings, and the metadata its checkpoints carry (``cfg`` plain,
    left as it is)."""
    cfg = dict(cfg)
    spec = network_spec_from_config(cfg["network"], key="controller.network",
                                    dimensions={"joints": ctx.robot.n_joints})
    cfg["network"] = laid_out_config(cfg["network"], spec)  # the fingerprint and the meta: names, no counts
    check_input_layout(cfg, "controller", ctx.robot.n_joints, ctx.robot.task_dim)
    check_network_layout(cfg, spec, "controller", ctx.robot.n_joints, ctx.robot.task_dim)
    network = compile_network(spec, ctx.seed)
    coding = dm_coding(cfg, ctx.robot.lower, ctx.robot.upper, ctx.dt, task_dim=ctx.robot.task_dim)
    settings = babbling_settings(cfg)
    fp = fingerprint({"format": CHECKPOINT_FORMAT, "babbling_version": BABBLING_VERSION,
                      "network": _connectors_as_given(cfg["network"]),
                      "coding": _fingerprinted(cfg, "coding"),
                      "babbling": _fingerprinted(cfg, "babbling", ctx.robot_config),
                      "robot": _robot_part(ctx.robot_config), "seed": ctx.seed})
    meta = {
        "fingerprint": fp, "n_neurons": network.n_neurons, "n_synapses": network.n_synapses,
        "n_joints": ctx.robot.n_joints,
        "projections": {k: s.size for k, s in network.projections.items()}, "seed": ctx.seed,
        "controller": {"network": cfg["network"], "coding": _fingerprinted(cfg, "coding"),
                       "babbling": _fingerprinted(cfg, "babbling", ctx.robot_config)},
        "robot": _robot_part(ctx.robot_config),
    }
    return network, coding, settings, meta


def cache_path(cfg: Mapping[str, Any], meta: Mapping[str, Any]) -> Path:
    """Where the trained map of this configuration is cached."""
    return Path(cfg["cache_dir"]) / f"dm_{meta['fingerprint']}.npz"


def prepare_dm(cfg: Mapping[str, Any], ctx: ControllerContext, progress: bool = True,
               run_dir: Path | None = None) -> PreparedDM:
    """Load the DM of ``controller.checkpoint``, or the cached one, or train and cache it (``cfg`` plain)."""
    network, coding, settings, meta = dm_setup(cfg, ctx)
    checkpoint = cfg.get("checkpoint")
    if checkpoint:
        path = Path(checkpoint)
        arrays = load_checkpoint(path, meta)
        log.info(f"DM: weights from checkpoint {path}")
        return PreparedDM(network, coding, arrays["weights"], "checkpoint", path, meta)
    cache = cache_path(cfg, meta)
    if cache.is_file():
        arrays = load_checkpoint(cache, meta, require_same_fingerprint=True)
        if cache not in _ANNOUNCED:  # a paper experiment builds its controller for each phase: say it once
            _ANNOUNCED.add(cache)
            log.info(f"DM: weights from cache {cache}")
        return PreparedDM(network, coding, arrays["weights"], "cache", cache, meta)
    threads = ctx.threads.for_network(network.n_neurons)
    trainer = BabblingTrainer(DifferentialMap(network, coding, ctx.seed, threads=threads),
                              build_babbling_arm(ctx, settings), settings, ctx.seed, meta)
    partial = cache.with_name(cache.stem + ".partial.npz")
    if partial.is_file():
        trainer.resume(partial)
        log.info(f"DM: resuming babbling from {partial} at iteration {trainer.iteration}")
    else:
        log.info(f"DM: no trained map for this config; babbling {settings.iterations} iterations")
    trainer.run(checkpoint_path=partial, progress=progress)
    trainer.save(cache)
    partial.unlink(missing_ok=True)
    if run_dir is not None:
        trainer.save(Path(run_dir) / "dm_checkpoint.npz")
    log.info(f"DM: trained map cached at {cache}")
    return PreparedDM(network, coding, trainer.dm.simulation.weights, "trained", cache, meta)


class DMController(Controller):
    """θ̇_cmd = DM(ẋ_ref, θ): the spiking map alone, no delay compensation (the paper's "DM only")."""

    name = "dm"

    def __init__(self, dm: DifferentialMap, prepared: PreparedDM):
        self.dm = dm
        self.prepared = prepared

    def command(self, x_dot: np.ndarray, theta: np.ndarray) -> tuple[np.ndarray, int]:
        """The DM's θ̇ for (ẋ, θ) and the number of output spikes it was decoded from."""
        if not np.any(x_dot):
            # nothing ran this period: no spikes to log
            self.dm.last_window = WindowSpikes.empty(self.dm.simulation.step)
            return np.zeros(len(theta)), 0
        theta_dot, counts = self.dm.infer(x_dot, theta)
        return theta_dot, int(counts.sum())

    def inputs(self) -> dict[str, Path]:
        return self.prepared.inputs()

    def spike_rasters(self, populations: PopulationChoice = RECORD_OUTPUTS) -> dict[str, SpikeRaster]:
        """The DM's spikes in the window that gave this period's command (its output layer by default)."""
        return self.dm.rasters(populations)

    def engine_threads(self) -> dict[str, int]:
        return {"dm": self.dm.simulation.threads}

    def step(self, obs: Observation) -> Command:
        theta_dot, spikes = self.command(obs.xdot_ref, obs.theta)
        return Command(theta_dot, {"dm_theta_dot": theta_dot.tolist(), "dm_output_spikes": float(spikes)})


def prepared_dm(cfg: Mapping[str, Any], ctx: ControllerContext, progress: bool = True) -> PreparedDM:
    """The preparer of ``controller=dm`` (and of the DM of ``dm_cb``): :func:`prepare_dm`, its checkpoint's
    problems as one line naming the key."""
    try:
        return prepare_dm(cfg, ctx, progress=progress and bool(cfg.get("progress", True)))
    except CheckpointError as error:
        text = str(error)
        key, _, problem = text.partition(": ")
        raise ConfigError(key if key.startswith("controller") else "controller.checkpoint",
                          problem if key.startswith("controller") else text) from None


def make_dm(cfg: Mapping[str, Any], ctx: ControllerContext) -> Controller:
    """``controller=dm`` from its prepared map (``ctx.prepared``, a :class:`PreparedDM`): builds, trains nothing."""
    prepared: PreparedDM = ctx.prepared
    return DMController(prepared.fresh(ctx.seed, ctx.threads), prepared)


register_controller("dm", make_dm, prepare=prepared_dm)
