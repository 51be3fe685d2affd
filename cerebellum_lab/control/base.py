"""The one small interface every controller implements, classical or spiking, and the registry that builds them.

How the closed loop uses a controller (``cerebellum_lab.closed_loop.loop``)::

    ctrl = build_controller(cfg.controller, ctx, prepared)  # registry lookup by cfg.controller.name
    ctrl.reset(obs0)                                    # start of the run and after every repositioning
    every control period k (t = k * dt):
        obs = Observation(...)                          # delayed sensors + target generator output
        cmd = ctrl.step(obs)                            # exactly one call per period
        plant.step(cmd.theta_dot, dt)                   # the command is held for the whole period
        recorder.values("/controller/internals", t, cmd.internals)
    ctrl.close()

A controller sees only what a real one would: the delayed camera reading, the delayed encoders, the
target, and the target generator's reference velocity.  The ``ControllerContext`` gives it construction
-time facts (period, nominal delays, the target generator, a seeded generator factory, and the robot
model, which only model-based baselines such as the classical Smith predictor may use).

Later modules add their controllers with ``register_controller("dm", factory, prepare=preparer)``; a
factory takes the controller's plain config node (with at least ``name``) and the context, and only builds.
What takes time before a controller can be built (babbling a DM, loading and verifying its checkpoint,
the cerebellum's babbling phase) is the ``preparer``'s, which a job step calls first, as PyNEST separates
building, preparing and running::

    prepared = prepare_controller(cfg.controller, ctx)   # trains or loads: minutes, or a file read
    ctrl = build_controller(cfg.controller, ctx, prepared)  # builds from what was prepared: no training

A factory finds the preparation in ``ctx.prepared``; one preparation can build any number of controllers,
each the same bit for bit (a paper experiment builds one per phase).
Controllers are never built from a user-supplied Hydra ``_target_``, so a YAML file cannot import and
run arbitrary code.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import TYPE_CHECKING, Any, NamedTuple

import numpy as np

from cerebellum_lab.control.target_generator import TargetGenerator
from cerebellum_lab.network.thread_policy import ThreadPolicy
from cerebellum_lab.plugins import Registry, provider_of
from cerebellum_lab.rng import named_rng
from cerebellum_lab.robot.servo import ServoSettings

if TYPE_CHECKING:
    from cerebellum_lab.robot.planar_arm import PlanarArm


class SpikeRaster(NamedTuple):
    """Spikes of one network iteration, as the loop logs them (``recorder.spikes(topic, t, *raster)``).

    ``steps`` count from the iteration's first step (0 … steps per iteration − 1); ``first_step`` is
    the network's absolute step there (its engine counts settling and teaching steps too)."""

    steps: np.ndarray
    neurons: np.ndarray
    first_step: int = 0


#: ``recording.populations``: which spiking populations the log records, every period. ``outputs`` (the
#: default): each network's output layer (the DM's ``output``, the cerebellum's ``DCN``), what the controller
#: acts on; ``all``: every population (the GC layer makes this the largest part of the log); or a list of
#: population names.
RECORD_OUTPUTS, RECORD_ALL = "outputs", "all"
PopulationChoice = str | tuple[str, ...]
#: The output layers: the DM's (``DifferentialMap.OUTPUT``) and the cerebellum's nuclei.
OUTPUT_LAYERS = ("output", "DCN")


@dataclass(frozen=True)
class WindowSpikes:
    """The spikes of a network's last window: absolute ``steps`` and ``neurons`` (network-wide indices), and
    the window's first step. A network wrapper keeps the window its controller acts on (the DM's command,
    the cerebellum's final prediction), so the log records the spikes that made the period's decision."""

    steps: np.ndarray
    neurons: np.ndarray
    first_step: int

    @classmethod
    def empty(cls, first_step: int = 0) -> WindowSpikes:
        """No window ran: no spikes, at the network's present step (so the log's first_step never goes back)."""
        return cls(np.zeros(0, np.int32), np.zeros(0, np.int32), int(first_step))


def spike_topic(network: str, population: str) -> str:
    """The log topic of a population's spikes: ``/<network>/<population, lower case>_spikes``."""
    return f"/{network}/{population.lower()}_spikes"


def window_rasters(network: Any, window: WindowSpikes, choice: PopulationChoice) -> dict[str, SpikeRaster]:
    """{topic: SpikeRaster} of the populations of a compiled ``network`` that ``choice`` (``recording.populations``)
    names, in its last ``window``: steps from the window's first step, neurons numbered within their population."""
    wanted = set(OUTPUT_LAYERS) if choice == RECORD_OUTPUTS else None if choice == RECORD_ALL else set(choice)
    out: dict[str, SpikeRaster] = {}
    for name, where in network.populations.items():
        if wanted is not None and name not in wanted:
            continue
        mine = (window.neurons >= where.start) & (window.neurons < where.stop)
        out[spike_topic(network.name, name)] = SpikeRaster(window.steps[mine] - window.first_step,
                                                           window.neurons[mine] - where.start, int(window.first_step))
    return out


class SignalLog:
    """One named signal a controller exposes (a declared probe, as Nengo's): a row per period it is recorded
    in, the time then the values (``columns`` names them, ``t`` first).

    The loop clears every signal at the start of a run and hands their rows back in its result
    (``LoopResult.signals``), so that each run's signals hold its own periods and no job reaches into a
    controller to reset or read them."""

    def __init__(self, columns: tuple[str, ...]):
        if not columns or columns[0] != "t":
            raise ValueError(f"a signal's columns start with t, got {columns}")
        self.columns = tuple(columns)
        self._rows: list[tuple[float, ...]] = []

    def record(self, t: float, values: np.ndarray | tuple[float, ...]) -> None:
        self._rows.append((float(t), *(float(v) for v in values)))

    def clear(self) -> None:
        self._rows = []

    def rows(self) -> np.ndarray:
        """float [K, len(columns)]: every row recorded since the last :meth:`clear`."""
        return np.array(self._rows, dtype=float).reshape(-1, len(self.columns))


@dataclass(frozen=True)
class Observation:
    """What the controller receives at the start of control period ``k`` (SI units, plane coordinates).

    Attributes
    ----------
    t: simulated time (s) = k * dt.
    k: control iteration index.
    x_s: camera position of the marker, delayed by the camera delay D (m, plane coordinates).
    xdot_s: camera velocity estimate, (x_s[k] - x_s[k-1]) / dt (m/s); zero at k = 0 and after a reset.
    theta, theta_dot: encoder joint angles (rad) and velocities (rad/s), delayed by the encoder delay.
    x_d: current target (m).
    xdot_ref: target generator's reference velocity computed from x_s (m/s).
    episode_start: True on the first period after a reset (start or repositioning).
    """

    t: float
    k: int
    x_s: np.ndarray
    xdot_s: np.ndarray
    theta: np.ndarray
    theta_dot: np.ndarray
    x_d: np.ndarray
    xdot_ref: np.ndarray
    episode_start: bool = False


@dataclass
class Command:
    """The controller's output for one period: joint velocities (rad/s) and internals to log.

    ``internals`` maps a name to a float or a list of floats (e.g. ``"x_pred": [x, y]``); the loop writes
    it to the ``/controller/internals`` topic unchanged.
    """

    theta_dot: np.ndarray
    internals: dict[str, float | list[float]] = field(default_factory=dict)


@dataclass(frozen=True)
class ControllerContext:
    """Construction-time facts a controller may use.

    ``robot`` is the true kinematic model (a :class:`~cerebellum_lab.robot.planar_arm.PlanarArm`: the planar UR3,
    another arm of ``robot.models``, or the spatial UR3, whose task space is 3-D): model-based baselines use it,
    learning controllers must not (they learn from the sensors).  ``camera_delay`` / ``encoder_delay`` are
    the nominal delays in periods; ``speed_limit`` (rad/s), ``lag_time_constant`` (s) and ``servo`` describe
    the joint drives, for baselines that model the plant (a Smith predictor's model is told which servo).
    ``robot_config`` is the run's ``robot.*`` node:
    a learning controller that babbles builds its own plant and camera from it (interacting with the
    arm, not reading a model). ``threads`` (``engine.*``) says how many threads each spiking network
    runs on. ``prepared`` is what the job step's :func:`prepare_controller` made for the factory.
    """

    dt: float
    camera_delay: int
    encoder_delay: int
    target_generator: TargetGenerator
    seed: int
    robot: PlanarArm | None = None
    speed_limit: float = float("inf")
    lag_time_constant: float = 0.0
    servo: ServoSettings = ServoSettings()  # ``robot.servo``: how the joints follow a command (robot/servo.py)
    robot_config: Mapping[str, Any] | None = None
    lesion: Mapping[str, Any] | None = None  # the run's ``lesion.*`` (kind, fraction); for the cerebellum
    threads: ThreadPolicy = ThreadPolicy()  # ``engine.*``: the thread count of each network's engine
    #: what the controller's preparer made (:func:`prepare_controller`: a trained DM, a babbled cerebellum);
    #: None for a controller that needs no preparation
    prepared: Any = None

    def rng(self, name: str) -> np.random.Generator:
        return named_rng(self.seed, name)


class Controller(ABC):
    """Base class: one ``step`` per control period.

    ``learning`` tells whether the controller adapts online (a spiking CB learns from e_pred); the loop
    never changes it behind the controller's back, experiments switch it with ``set_learning``.
    """

    name: str = "controller"
    learning: bool = False

    def reset(self, obs: Observation) -> None:  # noqa: B027 - optional hook
        """Start an episode at ``obs`` (clears per-episode buffers; keeps whatever was learned)."""

    @abstractmethod
    def step(self, obs: Observation) -> Command:
        """The command for this period."""

    def set_learning(self, on: bool) -> None:
        self.learning = bool(on)

    def spike_rasters(self, populations: PopulationChoice = RECORD_OUTPUTS) -> dict[str, SpikeRaster]:
        """Spikes of the period just run, {topic: SpikeRaster}, of the ``populations`` chosen
        (``recording.populations``), for the loop to log (spiking controllers only)."""
        return {}

    def inputs(self) -> dict[str, Path]:
        """Files the controller was built from (a trained map), by the name they get in the run folder.

        The run folder keeps a copy of each (a hard link where it can), with its SHA-256 in
        ``summary.json``'s ``inputs``: a cache path can change or vanish, the folder's copy cannot, so a
        run can be re-made from its folder alone."""
        return {}

    def outputs(self) -> dict[str, dict[str, np.ndarray]]:
        """Arrays the run folder keeps after the run, by file name (``.npz``): what a learning controller
        ends with (the cerebellum's final weights), for analysis and export.  Called once, after the loop."""
        return {}

    def engine_threads(self) -> dict[str, int]:
        """The threads each of the controller's spiking networks runs on, by network (``dm``, ``cb``), for
        ``summary.json``; none for a controller without networks."""
        return {}

    def signals(self) -> dict[str, SignalLog]:
        """The named signals the controller exposes (its probes: the cerebellum's prediction, e_pred), which
        the loop records for each run (:class:`SignalLog`)."""
        return {}

    def close(self) -> None:  # noqa: B027 - optional hook
        """Release resources (files, devices); called once at the end of the run."""


ControllerFactory = Callable[[Mapping[str, Any], ControllerContext], Controller]
#: ``(cfg, ctx, progress) -> preparation``: what must exist before the factory can build (trained weights).
ControllerPreparer = Callable[[Mapping[str, Any], ControllerContext, bool], Any]


@dataclass(frozen=True)
class ControllerKind:
    """A registered controller: its factory, and its preparer if it needs one."""

    factory: ControllerFactory
    prepare: ControllerPreparer | None = None


class ControllerNotPreparedError(ValueError):
    """A controller that needs a preparation was built without one (a caller's mistake, not a config's)."""


def _adopt_factory(name: str, loaded: Any) -> None:
    """An entry point's object that is not a module: a factory ``(cfg, ctx) -> Controller`` named by the entry."""
    if not callable(loaded):
        raise TypeError(f"entry point {ENTRY_POINT_GROUP}:{name} gives {loaded!r}: a controller entry is a module "
                        "that calls register_controller, or a factory (cfg, ctx) -> Controller")
    held = CONTROLLERS.held(name)
    if held is not None and held.factory is loaded:  # the module registered it on import, with its preparer
        return
    register_controller(name, loaded)


#: Modules whose import registers the shipped spiking controllers (imported when a controller is looked
#: up, not at package import, so the classical baselines stay usable without compiling any kernel).
PLUGIN_MODULES: tuple[str, ...] = (
    "cerebellum_lab.control.dm_controller",
    "cerebellum_lab.control.cb_controller",
)
#: The entry point group of controllers from installed packages: each entry is a module that calls
#: ``register_controller`` when imported, or a factory ``(cfg, ctx) -> Controller`` registered under the
#: entry's name. Only installed packages can add one, never a config value, so no YAML file can make the
#: program import code.
ENTRY_POINT_GROUP = "cerebellum_lab.controllers"
#: The controllers by ``controller.name`` (:class:`~cerebellum_lab.plugins.Registry`).
CONTROLLERS: Registry[ControllerKind] = Registry("controller", ENTRY_POINT_GROUP, PLUGIN_MODULES, _adopt_factory)


def register_controller(name: str, factory: ControllerFactory, *, prepare: ControllerPreparer | None = None,
                        replace: bool = False) -> None:
    """Make ``controller.name == name`` build with ``factory(cfg, ctx)``, after ``prepare(cfg, ctx, progress)``
    when the controller needs one (its result is ``ctx.prepared``).

    A name another factory holds is refused (PluginConflictError: one line naming both providers), unless
    ``replace``: which of two packages' controllers a config builds must not depend on import order."""
    CONTROLLERS.add(name, ControllerKind(factory, prepare), replace=replace, provider=provider_of(factory))


def load_plugins() -> None:
    """Register the shipped spiking controllers and those of installed packages (once per process; a conflict
    is raised again at the next call)."""
    CONTROLLERS.load()


def available_controllers() -> list[str]:
    return sorted(CONTROLLERS.names())  # also in processes that never ran the CLI's import (sweep workers)


def _lookup(name: str) -> ControllerKind:
    kind = CONTROLLERS.get(name)
    if kind is None:
        raise KeyError(f"unknown controller {name!r}; registered: {', '.join(available_controllers())}")
    return kind


def needs_preparation(cfg: Mapping[str, Any]) -> bool:
    """Whether the controller of ``cfg`` has a preparer (a spiking one: trained weights first)."""
    return _lookup(cfg["name"]).prepare is not None


def prepare_controller(cfg: Mapping[str, Any], ctx: ControllerContext, progress: bool = True) -> Any:
    """What the controller of ``cfg`` needs before it can be built (its preparer's result; None if it has none).

    This is the step that may take minutes (babbling a DM) or read a file (a cached map, its fingerprint
    checked); a job calls it once, after every check, and hands the result to :func:`build_controller`."""
    preparer = _lookup(cfg["name"]).prepare
    return None if preparer is None else preparer(cfg, ctx, progress)


def build_controller(cfg: Mapping[str, Any], ctx: ControllerContext, prepared: Any = None) -> Controller:
    """Build the controller named by ``cfg["name"]`` from ``prepared`` (:func:`prepare_controller`'s result);
    KeyError (naming the choices) when unknown, ControllerNotPreparedError when it needs a preparation and
    none is given."""
    kind = _lookup(cfg["name"])
    if prepared is None and kind.prepare is not None:
        raise ControllerNotPreparedError(f"controller {cfg['name']!r} is built from a preparation: call "
                                         "prepare_controller(cfg, ctx) first and pass its result")
    return kind.factory(cfg, replace(ctx, prepared=prepared))
