"""Train a differential map by motor babbling, with checkpoints that resume bit for bit.

A checkpoint is one ``.npz`` (no pickle): the DM's weights, the whole engine state, the babbling
schedule, the plant's joint state and the states of every random generator involved, plus a
fingerprint of the configuration that made it. A run interrupted part-way resumes from its last
checkpoint and ends with the same weights as an uninterrupted run of the same seed. A checkpoint of
another network (other sizes) is refused with a message saying what differs.
"""

from __future__ import annotations

import hashlib
import json
from collections.abc import Callable, Mapping
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Annotated, Any

import numpy as np

from cerebellum_lab.console import progress_bar
from cerebellum_lab.control.babbling import REVISITS, STRATEGIES, BabblingSchedule, restore_rng, rng_state_json
from cerebellum_lab.control.differential_map import DifferentialMap
from cerebellum_lab.errors import BadInputError, ConfigError, FileFormatError
from cerebellum_lab.rng import named_rng
from cerebellum_lab.storage.atomic_files import write_npz_atomic
from cerebellum_lab.storage.file_checks import json_text, read_npz
from cerebellum_lab.typed_config import Bounds

CHECKPOINT_FORMAT = "cerebellum_lab.dm_checkpoint/1"


class CheckpointError(BadInputError):
    """A checkpoint that cannot be used with this configuration; the message says why."""


@dataclass(frozen=True)
class BabblingSettings:
    """Motor babbling; no defaults: ``configs/controller/dm.yaml`` or ``dm_paper.yaml`` (``babbling:``) sets
    every value."""

    strategy: Annotated[str, Bounds(f"choose one of {', '.join(repr(s) for s in STRATEGIES)}", choices=STRATEGIES)]
    iterations: Annotated[int, Bounds("must be an integer ≥ 0", low=0, integer=True)]
    theta_dot_max: Annotated[float, Bounds("must be > 0 rad/s", low=0.0, low_open=True)]
    checkpoint_every: Annotated[int, Bounds("must be an integer ≥ 0 (0: only at the end)", low=0, integer=True)]
    grid: Annotated[int, Bounds("must be an integer in 1 … 100 (cells per joint)", 1, 100, integer=True)]
    teach_velocity: Annotated[str, Bounds("choose 'measured' (encoder Δθ/Δt) or 'commanded'",
                                          choices=("measured", "commanded"))]
    # strategy even: the pull toward the waypoint (None for the others)
    drift: Annotated[float | None, Bounds("the even strategy needs a drift in [0, 1]", 0.0, 1.0)]
    # novelty weighting's direction bins per joint cell; None: off
    novelty_directions: Annotated[int | None, Bounds("must be an integer in 1 … 360 (direction bins per joint "
                                                     "cell) or null (off)", 1, 360, integer=True)]
    # novelty weights lie in [1/cap, cap]
    novelty_cap: Annotated[float | None, Bounds("novelty weighting needs a cap in [1, 100]", 1.0, 100.0)]
    revisit: str  # the even strategy's waypoint cells: least_visited, or error-driven (control/babbling.py)
    # error-driven: probe the DM's prediction at every this many-th iteration
    probe_every: Annotated[int | None, Bounds("must be an integer in 1 … 1000 (iterations)", 1, 1000, integer=True)]
    # error-driven: a cell's draw probability ∝ its error ** exponent (inf: the worst)
    error_exponent: Annotated[float | None, Bounds("must be in [0, 10], or inf (always the worst cell)", 0.0, 10.0,
                                                   also=(float("inf"),))]
    # error-driven: a new probe's weight in its cell's running error
    error_smoothing: Annotated[float | None, Bounds("must be in (0, 1]", 0.0, 1.0, low_open=True)]
    # robot/servo=speedj: the acceleration (rad/s², leading axis) the babbling's commands are sent with; None: the
    # run's robot.servo.acceleration. Ignored (and out of the fingerprint) under the ideal servo.
    servo_acceleration: Annotated[float | None, Bounds("must be in (0, 1000] rad/s² (speedj's leading axis) or null",
                                                       0.0, 1000.0, low_open=True)]

    def check(self, key: str, error: Callable[..., Exception]) -> None:
        """The checks across fields (each field's own range is declared with it): a strategy or revisit with
        the keys it needs, and none it ignores; ``error(key, value, allowed)`` for the first that fails."""
        if self.strategy == "even" and self.drift is None:
            raise error(f"{key}.drift", self.drift, "the even strategy needs a drift in [0, 1]")
        if self.novelty_directions is not None and self.novelty_cap is None:
            raise error(f"{key}.novelty_cap", self.novelty_cap, "novelty weighting needs a cap in [1, 100]")
        if self.revisit not in REVISITS:
            raise error(f"{key}.revisit", self.revisit, f"choose one of {', '.join(REVISITS)} (or null)")
        error_driven = ("probe_every", "error_exponent", "error_smoothing")
        if self.revisit == "least_visited":
            for name in error_driven:
                if getattr(self, name) is not None:
                    raise error(f"{key}.{name}", getattr(self, name),
                                "only with an error-driven revisit (largest_error…); null otherwise")
            return
        if self.strategy != "even":
            raise error(f"{key}.revisit", self.revisit,
                        f"{self.revisit} needs strategy=even (its waypoints), not {self.strategy!r}")
        missing = [name for name in error_driven if getattr(self, name) is None]
        if missing:
            allowed = dict(zip(error_driven, ("must be an integer in 1 … 1000 (iterations)",
                                              "must be in [0, 10], or inf (always the worst cell)",
                                              "must be in (0, 1]"), strict=True))
            raise error(f"{key}.{missing[0]}", None, f"{allowed[missing[0]]}: {self.revisit} needs it")


class BabblingArm:
    """The physical side of babbling: a joint-velocity plant, its kinematics and the camera.

    ``fk`` maps joint angles to the true marker position, ``camera`` measures it (noise, pixels) and
    maps it back to plane coordinates; only the measured positions reach the DM.
    """

    def __init__(self, plant: Any, fk: Callable[[np.ndarray], np.ndarray], camera: Any, dt: float):
        self.plant, self.fk, self.camera, self.dt = plant, fk, camera, float(dt)

    def measure(self) -> np.ndarray:
        return self.camera.to_task(self.camera.measure(self.fk(self.plant.theta)))

    def move(self, theta_dot: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Hold θ̇ for one period; returns (θ at the start, camera velocity, encoder velocity Δθ/Δt).

        The joints follow a command with a lag, so the motion the camera sees over the period is
        J·Δθ/Δt, not J·θ̇_cmd: the encoders' Δθ/Δt is the joint velocity that goes with the camera's ẋ.
        """
        theta = self.plant.theta.copy()
        before = self.measure()
        self.plant.step(theta_dot, self.dt)
        return theta, (self.measure() - before) / self.dt, (self.plant.theta - theta) / self.dt


def fingerprint(parts: Mapping[str, Any]) -> str:
    """A short stable hash of everything that determines the trained weights."""
    text = json.dumps(parts, sort_keys=True, default=str)
    return hashlib.sha256(text.encode("utf-8")).hexdigest()[:16]


def compile_kernels(network: Any, coding: Any, seed: int) -> None:
    """Run the engine's kernels once on a throwaway DM, so their compilation (seconds, once per process;
    one signature serves every network) is not counted in a babbling run's time."""
    dm = DifferentialMap(network, coding, seed)
    x_dot = np.zeros(dm.n_task)
    x_dot[0] = coding.reference_speed or 0.05
    dm.infer(x_dot, np.asarray(coding.theta_lower))
    dm.simulation.run(1, None, learn=True)
    dm.simulation.apply_stdp(1.0)


class BabblingTrainer:
    """Runs babbling on a DM and an arm; owns the schedule and the babbling generator."""

    def __init__(self, dm: DifferentialMap, arm: BabblingArm, settings: BabblingSettings, seed: int,
                 meta: Mapping[str, Any]):
        self.dm, self.arm, self.settings = dm, arm, settings
        self.rng = named_rng(seed, "dm/babbling")
        self.schedule = BabblingSchedule(settings.strategy, arm.plant.lower, arm.plant.upper, settings.theta_dot_max,
                                         arm.dt, grid=settings.grid, drift=settings.drift,
                                         novelty_directions=settings.novelty_directions,
                                         novelty_cap=settings.novelty_cap, revisit=settings.revisit,
                                         error_exponent=settings.error_exponent,
                                         error_smoothing=settings.error_smoothing)
        self.iteration = 0
        #: iterations whose sample the input code did not present (too slow for a direction); counted
        #: since this trainer was made, not across a resume
        self.skipped = 0
        #: samples probed before teaching (error-driven revisiting, :meth:`_probe`) since this trainer was made
        self.probed = 0
        self.meta = dict(meta)

    # --- checkpoints ------------------------------------------------------------------------------
    def checkpoint_arrays(self) -> dict[str, np.ndarray]:
        arrays: dict[str, np.ndarray] = {
            "format": np.array(CHECKPOINT_FORMAT),
            "meta": np.array(json.dumps(self.meta, sort_keys=True)),
            "iteration": np.array(self.iteration, np.int64),
            "weights": self.dm.simulation.weights,
            "plant_theta": self.arm.plant.theta.copy(),
            "plant_theta_dot": self.arm.plant.theta_dot.copy(),
            **({"plant_pending": self.arm.plant.pending()} if hasattr(self.arm.plant, "pending") else {}),
            "rng_babbling": np.array(rng_state_json(self.rng)),
            "rng_noise": np.array(rng_state_json(self.dm.noise_rng)),
            "rng_camera": np.array(rng_state_json(self.arm.camera.rng)),
        }
        arrays.update({f"sim_{k}": v for k, v in self.dm.simulation.get_state().items()})
        arrays.update({f"schedule_{k}": v for k, v in self.schedule.get_state().items()})
        return arrays

    def save(self, path: Path) -> Path:
        write_npz_atomic(Path(path), self.checkpoint_arrays())
        return Path(path)

    def resume(self, path: Path) -> None:
        """Continue from a checkpoint of this same configuration."""
        arrays = load_checkpoint(path, self.meta, require_same_fingerprint=True)
        try:
            self.dm.simulation.set_state({k[4:]: v for k, v in arrays.items() if k.startswith("sim_")})
            self.schedule.set_state({k[9:]: v for k, v in arrays.items() if k.startswith("schedule_")})
            self.arm.plant.reset(arrays["plant_theta"], arrays["plant_theta_dot"])
            if "plant_pending" in arrays:  # a servo's commands not yet acted on (speedj's latency)
                self.arm.plant.set_pending(arrays["plant_pending"])
            restore_rng(self.rng, str(arrays["rng_babbling"]))
            restore_rng(self.dm.noise_rng, str(arrays["rng_noise"]))
            restore_rng(self.arm.camera.rng, str(arrays["rng_camera"]))
        except (KeyError, ValueError, TypeError) as error:  # a damaged or hand-made checkpoint
            raise CheckpointError(f"cannot resume from {path}: {error}") from None
        if int(arrays["iteration"]) > self.settings.iterations:
            raise CheckpointError(f"cannot resume from {path}: it is at iteration {int(arrays['iteration'])}, past "
                                  f"the configured {self.settings.iterations}")
        self.iteration = int(arrays["iteration"])

    # --- training ---------------------------------------------------------------------------------
    def _probe(self, x_dot: np.ndarray, theta: np.ndarray, taught: np.ndarray) -> None:
        """With error-driven revisiting, at every ``probe_every``-th iteration whose sample is presented:
        what the DM commands now for the motion it is about to be taught, and its relative error against
        the taught θ̇ (capped at 2, the error of the opposite command), given to the schedule. The probe
        runs inside ``Simulation.probe()``: it leaves the network as it was, so it does not prime the
        teaching run with the map's own answer (measured in a study script, seeds 0–4, waypoints
        unchanged: the probes alone took the conjunctive map from 10.6° to 14°). The probe is decided by
        the iteration count, so a resumed run probes where an uninterrupted one does."""
        if not self.schedule.probes or self.iteration % int(self.settings.probe_every) != 0:
            return
        with self.dm.simulation.probe():  # the probe must not prime the teaching run (measured: it did)
            predicted, _ = self.dm.infer(x_dot, theta)
        norm = float(np.linalg.norm(taught))
        if norm > 0:
            self.schedule.record_error(theta, min(float(np.linalg.norm(predicted - taught)) / norm, 2.0))
            self.probed += 1

    def run(self, until: int | None = None, checkpoint_path: Path | None = None, progress: bool = True,
            on_iteration: Callable[[int], None] | None = None,
            should_stop: Callable[[], bool] | None = None) -> bool:
        """Babble until ``until`` iterations in all (default: the configured number).

        ``should_stop`` is polled after every iteration (a signal handler's flag): when it says yes,
        the run stops there and writes its checkpoint, so a resume continues exactly where it left
        off. Returns True if it ran to the end, False if it was stopped.
        """
        until = self.settings.iterations if until is None else int(until)
        stopped = False

        def one_iteration() -> None:
            theta_dot = self.schedule.command(self.arm.plant.theta, self.rng)
            theta, x_dot, theta_dot_measured = self.arm.move(theta_dot)
            taught = theta_dot_measured if self.settings.teach_velocity == "measured" else theta_dot
            if self.dm.presented(x_dot, taught) is None:
                self.skipped += 1
            else:
                self._probe(x_dot, theta, taught)
                self.dm.train(x_dot, theta, taught, self.schedule.novelty(theta, x_dot))
            self.iteration += 1
            if on_iteration is not None:
                on_iteration(self.iteration)
            every = self.settings.checkpoint_every
            if checkpoint_path is not None and every > 0 and self.iteration % every == 0:
                self.save(checkpoint_path)

        # the first iteration compiles the kernels (seconds): run it before the bar, whose rate and time left
        # would otherwise start from it (1/3000 [00:08<7:06:05])
        if self.iteration < until and not (should_stop is not None and should_stop()):
            one_iteration()
        with progress_bar(total=until, initial=self.iteration, desc="babbling", unit="it", disable=not progress,
                          mininterval=0.5) as bar:
            while self.iteration < until:
                if should_stop is not None and should_stop():
                    stopped = True
                    break
                one_iteration()
                bar.update(1)
        if checkpoint_path is not None:
            self.save(checkpoint_path)
        return not stopped


#: What every DM checkpoint holds (kinds and dimensions; sizes are checked against the config).
CHECKPOINT_ARRAYS = {"format": ("U", 0), "meta": ("U", 0), "iteration": ("iu", 0), "weights": ("f", 1),
                     "plant_theta": ("f", 1), "plant_theta_dot": ("f", 1), "rng_babbling": ("U", 0),
                     "rng_noise": ("U", 0), "rng_camera": ("U", 0)}


def read_checkpoint(path: Path, max_bytes: float | None = None) -> dict[str, np.ndarray]:
    """A DM checkpoint's arrays, checked for format, keys, kinds and dimensions (FileFormatError)."""
    arrays = read_npz(path, {"format": ("U", 0)}, max_bytes=max_bytes)
    if str(arrays["format"]) != CHECKPOINT_FORMAT:
        raise FileFormatError(path, f"format {str(arrays['format'])!r} is not a DM checkpoint ({CHECKPOINT_FORMAT})")
    arrays = read_npz(path, CHECKPOINT_ARRAYS, max_bytes=max_bytes,
                      only=lambda name: name.startswith(("sim_", "schedule_")) or name == "plant_pending")
    weights = arrays["weights"]
    if weights.dtype != np.float32 or not np.all(np.isfinite(weights)) or np.any(np.abs(weights) >= 2048.0):
        raise FileFormatError(path, f"weights must be finite float32 with |w| < 2048 (dtype {weights.dtype}); a "
                              "damaged checkpoint")
    for key in ("plant_theta", "plant_theta_dot", "plant_pending"):  # plant_pending: speedj's latency only
        if key in arrays and not (arrays[key].dtype.kind == "f" and np.all(np.isfinite(arrays[key]))):
            raise FileFormatError(path, f"{key} is not finite; a damaged checkpoint")
    if not 0 <= int(arrays["iteration"]) < 2**40:
        raise FileFormatError(path, f"iteration {int(arrays['iteration'])} is not a count of iterations")
    return arrays


def check_checkpoint_file(key: str, path: str) -> None:
    """A DM checkpoint's file, read and checked before any work, its refusal naming the key that pointed to it
    (``controller.checkpoint``, ``controller.dm.checkpoint``, ``babbling_job.resume``)."""
    try:
        read_checkpoint(Path(path))
    except FileFormatError as error:
        raise ConfigError(key, path, str(error.problem)) from None


def load_checkpoint(
    path: Path, meta: Mapping[str, Any], require_same_fingerprint: bool = False
) -> dict[str, np.ndarray]:
    """Read and check a DM checkpoint against the network it is meant for.

    Sizes must match (neurons, synapses, and the projections' sizes); with
    ``require_same_fingerprint`` (resuming) the whole training configuration must match too.
    """
    path = Path(path)
    if not path.is_file():
        raise CheckpointError(f"controller.checkpoint: no file {path}")
    arrays = read_checkpoint(path)
    saved = json_text(path, arrays, "meta")
    if not isinstance(saved, dict):
        raise CheckpointError(f"{path}: its meta is not a mapping")
    made_for, built_for = saved.get("n_joints", 2), meta.get("n_joints", 2)  # made before n-joint arms: the UR3's 2
    if isinstance(made_for, bool) or not isinstance(made_for, int):
        raise CheckpointError(f"{path}: its meta's n_joints {made_for!r} is not a joint count (a damaged checkpoint)")
    if made_for != built_for:
        raise CheckpointError(f"controller.checkpoint: {path} was trained for an arm of {made_for} joints, but this "
                              f"robot has {built_for}; train a new one or pick a matching checkpoint")
    for key in ("n_neurons", "n_synapses", "projections"):
        if saved.get(key) != meta.get(key):
            raise CheckpointError(
                f"controller.checkpoint: {path} was trained for a DM with {key} = {saved.get(key)}, "
                f"but this config builds {meta.get(key)}; train a new one or pick a matching checkpoint"
            )
    if arrays["weights"].shape != (int(meta.get("n_synapses", -1)),):
        raise CheckpointError(f"{path}: {arrays['weights'].shape[0]} weights, but the network it names has "
                              f"{meta.get('n_synapses')} synapses (a damaged checkpoint)")
    for key in ("plant_theta", "plant_theta_dot"):
        if arrays[key].shape != (made_for,):
            raise CheckpointError(f"{path}: {key} has shape {arrays[key].shape}; the arm it is for has {made_for} "
                                  "joints")
    if require_same_fingerprint and saved.get("fingerprint") != meta.get("fingerprint"):
        raise CheckpointError(
            f"cannot resume from {path}: it was made with another DM/babbling configuration or seed "
            f"(fingerprint {saved.get('fingerprint')} ≠ {meta.get('fingerprint')})"
        )
    return arrays


def describe(settings: BabblingSettings) -> dict[str, Any]:
    return asdict(settings)
