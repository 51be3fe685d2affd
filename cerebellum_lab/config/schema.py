"""Typed schemas for the robot, task and controller config groups, registered in Hydra's ConfigStore.

Each YAML entry of ``configs/robot``, ``configs/task`` and ``configs/controller`` starts with
``defaults: [/schema/<group>/<name>@_here_, _self_]``, so Hydra merges it onto the dataclass: a misspelled
key or a value of the wrong type fails at composition time, naming the key.  The schemas live in their own
group, ``schema/``, so that they are not choices of the user's groups (``controller=dm_schema`` does not
exist, and ``--help`` does not list them), while a user's own config file can still extend one.  The
defaults themselves (with the reasoning behind each value) live in the YAML files; fields here are
``MISSING`` so there is one place for every number.  Range checks that types cannot express are in ``validate.py``.

A new controller adds its schema to :data:`SCHEMAS`, e.g. ``("controller", "dm"): DMControllerConfig``,
which stores it as ``schema/controller/dm``.  A task names its schema itself (``Task.schema``), and
registering the task stores it (:func:`store_schema`); the shipped tasks' schemas are also listed here,
so that :func:`register_schemas` alone makes every shipped config composable without importing the
closed loop.
"""

from __future__ import annotations

import dataclasses
import typing
from dataclasses import dataclass, field
from typing import Any

from hydra.core.config_store import ConfigStore
from omegaconf import MISSING

from cerebellum_lab.config.help import SCHEMA_GROUP, register_helps
from cerebellum_lab.config.renamed_keys import register_renamed_keys_resolver
from cerebellum_lab.control.cb_controller import SmithSettings
from cerebellum_lab.control.cerebellum import CBCoding
from cerebellum_lab.control.cerebellum_babbling import CBBabbling
from cerebellum_lab.control.differential_map import ConjunctiveCode, DMCoding
from cerebellum_lab.control.dm_training import BabblingSettings

#: A renamed key's schema value: its old name's, when a file sets only that (config.renamed_keys); the number
#: itself is in the YAML.
ALIASED_DELAY: Any = "${renamed_from:delay}"


def _importable(cls: type) -> type:
    """Make the generated dataclass ``cls`` a module attribute (``Generated<name>``), so that pickle finds it by
    reference. A launcher ships Hydra's ConfigStore to its workers (joblib, submitit and Ray pickle it);
    a class made at run time and named nowhere would arrive without its fields there. Its ``__name__``
    stays as given, since Hydra's messages name it ("Key 'm' not in 'ConnectorSpec'")."""
    attribute = f"Generated{cls.__name__}"
    cls.__module__, cls.__qualname__ = __name__, attribute
    globals()[attribute] = cls
    return cls


def _nullable(tp: Any) -> Any:
    """``tp | None`` (``Any`` stays ``Any``; a type that already allows null stays as it is)."""
    if tp is Any or type(None) in typing.get_args(tp):
        return tp
    return tp | None


def _schema_of(runtime: type, name: str, exclude: tuple[str, ...] = (), nullable: tuple[str, ...] = (),
               retype: dict[str, Any] | None = None, first: tuple[tuple[str, Any], ...] = ()) -> type:
    """The schema of a runtime settings dataclass: its fields (less ``exclude``, what the program derives),
    each required ("???") unless its type allows null (then null: "absent", as the spec's rule is) or it is
    in ``nullable`` (made ``T | None``, null: what the program's parser reads as its default). ``retype``
    gives a field the schema's type where the runtime holds a built object (the DM's ``input_code``: the
    code's schema, where the runtime holds the code); ``first`` are (name, type) fields of the config only,
    required, put first (the code's ``kind``, which picks the runtime class). Mutable and not frozen, as
    Hydra merges into it; the runtime class stays the one declaration of the fields."""
    hints = {**typing.get_type_hints(runtime), **(retype or {})}
    unknown = (set(exclude) | set(nullable) | set(retype or {})) - {f.name for f in dataclasses.fields(runtime)}
    if unknown:
        raise ValueError(f"{runtime.__name__} has no fields {sorted(unknown)}")
    specs = [(field_name, tp, field(default=MISSING)) for field_name, tp in first]
    for f in dataclasses.fields(runtime):
        if f.name in exclude:
            continue
        tp = _nullable(hints[f.name]) if f.name in nullable else hints[f.name]
        default = None if type(None) in typing.get_args(tp) else MISSING
        specs.append((f.name, tp, field(default=default)))
    return _importable(dataclasses.make_dataclass(name, specs))


@dataclass
class CameraConfig:
    kind: str = "mono"            # mono (a ray meets the marker plane) or stereo (configs/robot/camera/*.yaml)
    baseline: float | None = None  # m between the stereo rig's two cameras (stereo)
    width: int = MISSING
    height: int = MISSING
    focal_px: float = MISSING
    distance: float = MISSING
    view_center: list[float] = MISSING
    noise_px: float = MISSING
    quantization_px: float = MISSING
    delay_periods: int = ALIASED_DELAY  # camera latency D in control periods
    delay: int | None = None      # the old name of delay_periods (config.renamed_keys)


@dataclass
class EncoderConfig:
    delay_periods: int = ALIASED_DELAY  # encoder latency in control periods
    delay: int | None = None      # the old name of delay_periods (config.renamed_keys)


@dataclass
class ServoConfig:
    """``robot.servo`` (configs/robot/servo/*.yaml; robot/servo.py): how the joints follow a command."""

    kind: str = "ideal"           # ideal (first-order lag) or speedj (the UR controller's linear ramp)
    acceleration: float | None = None  # rad/s² of the leading axis (speedj)
    latency_periods: int = 0      # control periods a command waits (speedj)


@dataclass
class RobotConfig:
    """What every robot has: its kinematic ``model`` (a key of ``closed_loop.build.ROBOT_MODELS``), the
    control period, the drives, the workspace margin, the camera and the encoders."""

    name: str = MISSING
    model: str = MISSING
    runs_folder: str = ""  # the folder under runs/ that its runs land in ("": runs/ itself, the paper's UR3)
    control_period: float = MISSING
    speed_limit: float = MISSING
    lag_time_constant: float = MISSING
    workspace_margin_deg: float = MISSING
    camera: CameraConfig = field(default_factory=CameraConfig)
    encoder: EncoderConfig = field(default_factory=EncoderConfig)
    servo: ServoConfig = field(default_factory=ServoConfig)


@dataclass
class UR3RobotConfig(RobotConfig):
    """The UR3 reduced to its two planar joints (``model: ur3_planar``)."""

    locked_posture_deg: dict[str, float] = MISSING
    shoulder_range_deg: list[float] = MISSING
    elbow_range_deg: list[float] = MISSING


@dataclass
class UR3SpatialRobotConfig(RobotConfig):
    """The UR3 with shoulder pan, shoulder lift and elbow free, the wrist locked (``model: ur3_spatial``)."""

    locked_posture_deg: dict[str, float] = MISSING
    pan_range_deg: list[float] = MISSING
    shoulder_range_deg: list[float] = MISSING
    elbow_range_deg: list[float] = MISSING


@dataclass
class LinkChainRobotConfig(RobotConfig):
    """n revolute joints in series in the plane (``model: link_chain``), in closed form."""

    link_lengths: list[float] = MISSING
    joint_names: list[str] = MISSING
    joint_range_deg: list[Any] = MISSING  # [lower, upper] pairs; OmegaConf cannot type nested lists
    base: list[float] = MISSING


@dataclass
class TaskConfig:
    """What every task has (``closed_loop.task_registry`` checks these); a task's schema extends it."""

    name: str = MISSING
    speed: float = MISSING
    tolerance: float = MISSING
    timeout_s: float = MISSING


@dataclass
class TargetRegionConfig:
    center: list[float] | None = None
    radius: float | None = None


@dataclass
class RandomTaskConfig(TaskConfig):
    n_targets: int = MISSING
    start: list[float] = MISSING
    min_distance: float = MISSING
    max_distance: float = MISSING
    target_set: int = MISSING
    region: TargetRegionConfig = field(default_factory=TargetRegionConfig)


@dataclass
class RadialTaskConfig(TaskConfig):
    center: list[float] = MISSING
    radius: float = MISSING
    n_targets: int = MISSING
    repetitions: int = MISSING
    order: str = MISSING
    return_mode: str = MISSING
    rotation_deg: float = MISSING


@dataclass
class Radial3dTaskConfig(TaskConfig):
    center: list[float] = MISSING  # world x, y, z (m)
    radius: float = MISSING
    diagonals: bool = MISSING      # the eight diagonals besides ±x, ±y, ±z
    rotation_deg: float = MISSING  # the star turned about the vertical z axis (the held-out star)
    repetitions: int = MISSING
    order: str = MISSING
    return_mode: str = MISSING


@dataclass
class ContourTaskConfig(TaskConfig):
    center: list[float] = MISSING
    radius: float = MISSING
    n_points: int = MISSING
    filter_time_constant: float = MISSING
    mirror: bool = MISSING


@dataclass
class Contour3dTaskConfig(ContourTaskConfig):
    tilt_deg: float = MISSING      # the ∞'s plane turned about world x toward the depth y (0: the x–z plane)


@dataclass
class Random3dTaskConfig(RandomTaskConfig):
    """task=random's keys; ``start`` and ``region.center`` are world points (x, y, z)."""


@dataclass
class ControllerConfig:
    name: str = MISSING


@dataclass
class JacobianControllerConfig(ControllerConfig):
    pass


@dataclass
class SmithControllerConfig(ControllerConfig):
    delay_periods: int = ALIASED_DELAY  # the delay the predictor compensates, in control periods
    delay: int | None = None      # the old name of delay_periods (config.renamed_keys)


@dataclass
class CoarseControllerConfig(ControllerConfig):
    rotation_amplitude_deg: float = MISSING
    gain_amplitude: float = MISSING
    n_modes: int = MISSING
    max_wavenumber: int = MISSING


@dataclass
class CoarseSmithControllerConfig(CoarseControllerConfig):
    delay_periods: int = ALIASED_DELAY  # as SmithControllerConfig
    delay: int | None = None      # the old name of delay_periods (config.renamed_keys)


# The controllers' settings are declared once, as their runtime dataclasses (no defaults: the YAML sets every
# value); their schemas are made from them (_schema_of), so a field is added, renamed or retyped in one place.
# The DM's input code: `kind` picks the code (conjunctive: control/differential_map.ConjunctiveCode), the rest
# are the code's own fields. The DM's coding: the runtime DMCoding less what the robot gives (the joint range,
# the period's steps, the task space's dimension); its input_code null is the paper's separate ẋ and θ assemblies.
ConjunctiveCodeConfig = _schema_of(ConjunctiveCode, "ConjunctiveCodeConfig", first=(("kind", str),))
DMCodingConfig = _schema_of(DMCoding, "DMCodingConfig", exclude=("theta_lower", "theta_upper", "steps_per_iteration",
                                                                   "task_dim"),
                            retype={"input_code": ConjunctiveCodeConfig | None})
BabblingConfig = _schema_of(BabblingSettings, "BabblingConfig", nullable=("revisit",))  # null revisit: least_visited


@dataclass
class DMControllerConfig(ControllerConfig):
    # the network node is a network spec (configs/network/differential_map.yaml), type-checked by its own
    # schema when composed and validated by cerebellum_lab.network.spec
    network: Any = MISSING
    coding: DMCodingConfig = field(default_factory=DMCodingConfig)
    babbling: BabblingConfig = field(default_factory=BabblingConfig)
    checkpoint: str | None = None
    cache_dir: str = MISSING
    progress: bool = True
    reliable_region: TargetRegionConfig = MISSING   # where the map is trusted to reach (random targets)


#: the runtime coding without what the controller derives (the joint range from the robot, the steps from
#: ``window_ms`` or the control period)
CBCodingConfig = _schema_of(CBCoding, "CBCodingConfig", exclude=("theta_lower", "theta_upper", "steps_per_iteration"),
                            first=(("window_ms", int | None),))


CBBabblingConfig = _schema_of(CBBabbling, "CBBabblingConfig")


@dataclass
class CBConfig:
    network: Any = MISSING  # configs/network/cerebellum.yaml
    coding: CBCodingConfig = field(default_factory=CBCodingConfig)
    babbling: CBBabblingConfig = field(default_factory=CBBabblingConfig)


SmithConfig = _schema_of(SmithSettings, "SmithConfig")


@dataclass
class DMCBControllerConfig(ControllerConfig):
    dm: DMControllerConfig = field(default_factory=DMControllerConfig)
    cb: CBConfig = field(default_factory=CBConfig)
    smith: SmithConfig = field(default_factory=SmithConfig)


#: (user group, name) → schema, stored as ``schema/<group>/<name>``.
SCHEMAS: dict[tuple[str, str], Any] = {
    ("robot", "ur3"): UR3RobotConfig,
    ("robot", "link_chain"): LinkChainRobotConfig,
    ("robot", "ur3_spatial"): UR3SpatialRobotConfig,
    ("task", "random"): RandomTaskConfig,
    ("task", "radial"): RadialTaskConfig,
    ("task", "radial3d"): Radial3dTaskConfig,
    ("task", "contour"): ContourTaskConfig,
    ("task", "random3d"): Random3dTaskConfig,
    ("task", "contour3d"): Contour3dTaskConfig,
    ("controller", "jacobian"): JacobianControllerConfig,
    ("controller", "dm"): DMControllerConfig,
    ("controller", "dm_cb"): DMCBControllerConfig,
    ("controller", "smith"): SmithControllerConfig,
    ("controller", "coarse"): CoarseControllerConfig,
    ("controller", "coarse_smith"): CoarseSmithControllerConfig,
}


def store_schema(group: str, name: str, node: Any) -> None:
    """Store one schema as ``schema/<group>/<name>`` now: a task registered at run time (a plugin's, a
    test's) is composable at once, with no entry in :data:`SCHEMAS`."""
    ConfigStore.instance().store(group=f"{SCHEMA_GROUP}/{group}", name=name, node=node)


def _retyped(cls: type, name: str, types: dict[str, Any]) -> type:
    """A copy of the dataclass ``cls`` named ``name`` with the fields in ``types`` retyped (defaults kept)."""
    hints = typing.get_type_hints(cls)
    specs = []
    for f in dataclasses.fields(cls):
        default: Any = {"default": f.default} if f.default is not dataclasses.MISSING else {}
        if f.default_factory is not dataclasses.MISSING:
            default = {"default_factory": f.default_factory}
        if dataclasses.is_dataclass(types.get(f.name)):  # a nested schema: its own defaults ("???" and null)
            default = {"default_factory": types[f.name]}
        specs.append((f.name, types.get(f.name, hints[f.name]), field(**default)))
    return _importable(dataclasses.make_dataclass(name, specs, kw_only=True))


def network_schema(load: bool = True) -> type:
    """:class:`~cerebellum_lab.network.spec.NetworkSpec` for Hydra, with each connector typed as the union of
    the registered connectors' parameters (null unless given; ``type`` required), each population's
    neuron as the union of the registered neuron models' parameters (null unless given; no ``model``:
    Izhikevich's), and each plasticity rule as the union of the registered rules' (their own null unless
    given; the tables' lengths and bounds required).

    Hydra types a node against one dataclass, and a connector's parameters depend on its ``type`` (a neuron's
    on its ``model``); the union keeps composition typed (a misspelled key fails), lets
    ``connector={type: Prob, p: 0.1}`` override a connector of another type, and
    :func:`~cerebellum_lab.network.connector_registry.parse_connector` (``neuron_models.parse_neuron_model``)
    keeps the parameters of the chosen one. ``load``: the registries read the installed packages' entry points
    first (not while this package is still being imported: a plugin module imports it).
    """
    from cerebellum_lab.network.connector_registry import connector_parameters
    from cerebellum_lab.network.neuron_models import neuron_model_parameters
    from cerebellum_lab.network.plasticity import PlasticityRule, plasticity_parameters
    from cerebellum_lab.network.spec import NetworkSpec, PopulationSpec, ProjectionSpec

    parameters = connector_parameters(load)
    connector = _importable(dataclasses.make_dataclass(
        "ConnectorSpec",  # the names Hydra's messages give ("Key 'm' not in 'ConnectorSpec'")
        [("type", str, field(default=MISSING))]
        + [(name, tp | None if tp is not Any else Any, field(default=None))
           for name, tp in parameters.items() if name != "type"],
    ))
    neuron = _importable(dataclasses.make_dataclass(
        "NeuronSpec",  # "Key 'tau' not in 'NeuronSpec'"
        [(name, _nullable(tp), field(default=None)) for name, tp in neuron_model_parameters(load).items()],
    ))
    base = {f.name for f in dataclasses.fields(PlasticityRule)}
    plasticity = _importable(dataclasses.make_dataclass(
        "PlasticitySpec",  # "Key 'tau' not in 'PlasticitySpec'"
        [("rule", str, field(default=MISSING))]  # then each rule's own (null unless given), then the tables'
        + [(name, _nullable(tp), field(default=None)) for name, tp in plasticity_parameters(load).items()
           if name not in base]
        + [(name, tp, field(default=MISSING)) for name, tp in plasticity_parameters(load).items()
           if name in base and name != "rule"],
        kw_only=True,
    ))
    projection = _retyped(ProjectionSpec, "ProjectionSpec", {"connector": connector})
    population = _retyped(PopulationSpec, "PopulationSpec", {"neuron": neuron})
    return _retyped(NetworkSpec, "NetworkSpec", {"projections": dict[str, projection],
                                                 "populations": dict[str, population],
                                                 "plasticity": dict[str, plasticity]})


def register_schemas(load: bool = True) -> None:
    """Store every schema, and the apps' help entries, in Hydra's ConfigStore (idempotent); ``load``: the
    network schema with the installed packages' connectors, neuron models and rules (:func:`network_schema`)."""
    register_renamed_keys_resolver()
    cs = ConfigStore.instance()
    # configs/network/*.yaml start with `defaults: [/schema/network@_here_, _self_]`: typed at composition
    cs.store(group=SCHEMA_GROUP, name="network", node=network_schema(load))
    for (group, name), node in SCHEMAS.items():
        store_schema(group, name, node)
    register_helps()


# at import: a worker unpickling the ConfigStore finds the generated classes here (the installed packages' parameters
# join them when register_schemas runs, after the imports)
network_schema(load=False)
