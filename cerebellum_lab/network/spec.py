"""Typed description of a spiking network: populations, projections, plasticity rules.

The vocabulary is PyNN's: a network is made of :class:`PopulationSpec` (neurons of one registered model,
split into named assemblies), :class:`ProjectionSpec` (pre → post through a *connector*, with a weight, a delay
and optionally a plasticity rule) and the network's ``plasticity`` table of registered rules
(:mod:`cerebellum_lab.network.plasticity`: one type per rule, an STDP rule sampled into NeMo's tables).
A connector is one of the registered connection rules (:mod:`cerebellum_lab.network.connector_registry`;
the built-in ones, with the paper's and PyNN's names, are in :mod:`cerebellum_lab.network.connectors`).
Each plastic projection names its own rule in the network's ``plasticity`` table. A population's neuron
model is one of the registered models (:mod:`cerebellum_lab.network.neuron_models`: ``neuron: {model: lif,
tau_m: 10, ...}``); a ``neuron`` without ``model`` is Izhikevich's ``{a, b, c, d}``, as every config written
before there were other models.

The dataclasses have no defaults of their own except "absent" ones (``None``, an empty list or
table: no assemblies, no plasticity, no ``model`` (Izhikevich), ``u0`` from the model: ``b · v0`` for
Izhikevich's): every number comes from the YAML, which says why it is what it is. Hydra types a network
YAML (``defaults: [/schema/network@_here_, _self_]``) against these dataclasses when it composes it (a
misspelled key is an error), with the connector typed as the union of the registered connectors'
parameters and the neuron as the union of the registered neuron models' (``config/schema.py``).
:func:`network_spec_from_config` does the same for a config loaded without Hydra, then runs the
cross-checks that a schema cannot express (unknown population, probability outside (0, 1], a LIF's
τ_m ≤ 0, ...). Every error is a :class:`SpecError` whose
one-line message names the config key and what is allowed.
"""

from __future__ import annotations

import math
import re
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

import cerebellum_lab.network.connectors  # noqa: F401 - registers the built-in connectors
from cerebellum_lab.errors import BadInputError
from cerebellum_lab.network.arrays import MAX_ABS_WEIGHT, MAX_DELAY
from cerebellum_lab.network.connector_registry import Connector, ConnectorError, Ends, parse_connector
from cerebellum_lab.network.neuron_models import (
    IzhikevichSpec,  # noqa: F401 - the spec's name for the Izhikevich model, as before the registry
    NeuronModel,
    NeuronModelError,
    parse_neuron_model,
)
from cerebellum_lab.network.plasticity import PlasticityError, PlasticityRule, parse_plasticity_table
from cerebellum_lab.typed_config import PARSER, from_mapping


class SpecError(BadInputError):
    """A network description that cannot be built; the message names the config key."""

    def __init__(self, key: str, problem: str):
        super().__init__(f"{key}: {problem}")
        self.key = key
        self.problem = problem


# --- populations -------------------------------------------------------------------------------


@dataclass(kw_only=True)
class PopulationSpec:
    """A population of ``assembly_size × len(assemblies)`` identical neurons of one model.

    ``neuron`` is ``{model: <registered name>, <its parameters>}`` in the YAML (no ``model``: Izhikevich's
    a, b, c, d) and the registered :class:`~cerebellum_lab.network.neuron_models.NeuronModel` once parsed.
    ``assemblies`` names the groups that code one variable each (e.g. one per joint); a population
    without named assemblies is one anonymous assembly. A name holding a dimension of the network in braces
    stands for one assembly per unit of it: ``theta_{joints}`` is ``theta_1 … theta_n`` for
    ``dimensions: {joints: n}`` (:attr:`NetworkSpec.dimensions`); the parsed spec holds the expanded names.
    ``u0`` null means the model's start (``b · v0``, the usual Izhikevich start; a LIF neuron starts out of its
    refractory period and takes no ``u0``).
    ``bias`` is a constant external current in every step that is given no other
    current (the paper's constant inhibition of the Purkinje cells).
    """

    neuron: Any = field(metadata={PARSER: parse_neuron_model})
    assembly_size: int
    assemblies: list[str] = field(default_factory=list)
    v0: float
    u0: float | None = None
    bias: float

    @property
    def n_assemblies(self) -> int:
        return max(1, len(self.assemblies))

    @property
    def size(self) -> int:
        return self.assembly_size * self.n_assemblies

    @property
    def assembly_names(self) -> list[str]:
        return list(self.assemblies) if self.assemblies else ["all"]


# --- projections and networks ------------------------------------------------------------------

WEIGHT_PROFILES = ("constant", "assembly_distance")


@dataclass(kw_only=True)
class ProjectionSpec:
    """pre → post through a connector (PyNN's ``Projection(pre, post, connector, synapse_type)``).

    ``connector`` is ``{type: <registered name>, <its parameters>}`` in the YAML and the registered
    :class:`~cerebellum_lab.network.connector_registry.Connector` once parsed.
    ``weight`` is in NeMo's units (current per spike, |w| < 2048); ``weight_profile``
    ``assembly_distance`` scales it by |i − j| / (assembly_size − 1) for the in-assembly indices of the
    pair, the DM's lateral inhibition that grows with the distance between preferred values.
    ``plasticity`` names an entry of the network's ``plasticity`` table, or is null for a static
    projection; each plastic projection may name its own rule.
    """

    pre: str
    post: str
    connector: Any = field(metadata={PARSER: parse_connector})
    weight: float
    weight_profile: str
    delay: int
    plasticity: str | None = None


@dataclass(kw_only=True)
class NetworkSpec:
    """A whole network; population, projection and plasticity names are the YAML keys.

    ``dimensions`` counts what the network is laid out for (``joints``: the arm's joints). An assembly name
    holding ``{joints}`` expands to one assembly per joint, so one YAML serves a 2-joint and a 3-joint arm.
    A count of null is given by whoever builds the network: a controller gives its robot's joint count
    (``network_spec_from_config(..., dimensions=)``), and refuses a count written in the YAML that differs.
    """

    name: str
    populations: dict[str, PopulationSpec]
    projections: dict[str, ProjectionSpec] = field(default_factory=dict)
    plasticity: dict[str, PlasticityRule] = field(default_factory=dict, metadata={PARSER: parse_plasticity_table})
    dimensions: dict[str, int | None] = field(default_factory=dict)

    def ends(self, projection: ProjectionSpec) -> Ends:
        """The populations ``projection`` joins, as its connector sees them (both must exist)."""
        return Ends(projection.pre, projection.post, self.populations[projection.pre],
                    self.populations[projection.post])

    def rule_names(self) -> list[str]:
        """The plasticity rules the projections use, in order of first use: the compiler's rule index."""
        return list(dict.fromkeys(p.plasticity for p in self.projections.values() if p.plasticity is not None))


def network_spec_from_config(config: Any, key: str = "network",
                             dimensions: Mapping[str, int] | None = None) -> NetworkSpec:
    """Type-check ``config`` (a mapping: a plain dict or a composed DictConfig) against :class:`NetworkSpec`,
    then validate it.

    ``key`` is the config path of the node, used in error messages (``network.projections.X.delay``).
    ``dimensions`` are the counts the builder lays the network out for (a controller: ``{"joints": n}`` of its
    robot); each fills a null of ``config``'s ``dimensions`` and must equal a count written there. The
    returned spec's assembly names are expanded (``theta_{joints}`` → ``theta_1 … theta_n``).
    Raises :class:`SpecError` with a one-line message.
    """
    if not isinstance(config, Mapping):
        raise SpecError(key, f"expected a mapping describing a network, got {type(config).__name__}")
    config = {k: v for k, v in config.items() if k != "defaults"}  # Hydra's defaults list, if composed by hand
    spec = from_mapping(NetworkSpec, config, key, _unknown_key_error)
    _set_dimensions(spec, dimensions or {}, key)
    for name, population in spec.populations.items():
        population.assemblies = _expanded(population.assemblies, spec.dimensions,
                                          f"{key}.populations.{name}.assemblies", key)
    validate_network_spec(spec, key)
    return spec


def laid_out_config(config: Mapping[str, Any], spec: NetworkSpec) -> dict[str, Any]:
    """``config`` (a plain network mapping) as ``spec`` laid it out: each population's assembly names
    expanded, no ``dimensions``. It builds the same network with no builder's counts (a checkpoint's
    meta, grading, export), and for a network without assembly families it is ``config`` itself, so a
    fingerprint made of it is the one made before families existed."""
    out = {k: v for k, v in config.items() if k != "dimensions"}
    populations = dict(out.get("populations") or {})
    for name, population in populations.items():
        if isinstance(population, Mapping) and population.get("assemblies") and name in spec.populations:
            populations[name] = {**population, "assemblies": list(spec.populations[name].assemblies)}
    out["populations"] = populations
    return out


#: The most units a dimension may count (a network of 1000 joints is a typo, not an arm).
MAX_DIMENSION = 1000
#: A dimension named in an assembly name: ``{joints}``.
_DIMENSION_FIELD = re.compile(r"\{([A-Za-z_][A-Za-z0-9_]*)\}")


def _set_dimensions(spec: NetworkSpec, given: Mapping[str, int], key: str) -> None:
    """Fill the spec's null dimensions from the builder's, refuse a written count that differs, check ranges."""
    for name, count in given.items():
        written = spec.dimensions.get(name)
        if written is not None and written != count:
            raise SpecError(f"{key}.dimensions.{name}", f"{written} is not allowed here; this network is built for "
                                                        f"{count} {name} (leave it null to take that count)")
        spec.dimensions[name] = int(count)
    for name, count in spec.dimensions.items():
        if count is not None and not 1 <= count <= MAX_DIMENSION:
            raise SpecError(f"{key}.dimensions.{name}", f"{count} is not allowed; a count must be 1 … {MAX_DIMENSION}")


def _expanded(names: list[str], dimensions: Mapping[str, int | None], where: str, key: str) -> list[str]:
    """``names`` with each ``prefix_{dimension}`` replaced by one name per unit of that dimension."""
    out: list[str] = []
    for name in names:
        fields = set(_DIMENSION_FIELD.findall(name))
        if not fields:
            out.append(name)
            continue
        if len(fields) > 1:
            raise SpecError(where, f"{name!r} names {len(fields)} dimensions; an assembly name may hold one")
        (dimension,) = fields
        if dimension not in dimensions:
            raise SpecError(where, f"{name!r} names the dimension {dimension!r}, which {key}.dimensions does not "
                                   f"declare (it declares {sorted(dimensions)})")
        count = dimensions[dimension]
        if count is None:
            raise SpecError(f"{key}.dimensions.{dimension}", f"null: {name!r} needs a count of {dimension} (a "
                                                             f"controller gives its robot's; on its own, write one)")
        out.extend(name.replace(f"{{{dimension}}}", str(k)) for k in range(1, count + 1))
    return out


def _unknown_key_error(key: str, problem: str) -> SpecError:
    if problem.startswith("unknown key"):
        problem += ("; check the spelling against the schema in cerebellum_lab.network.spec "
                    "(a connector's in cerebellum_lab.network.connectors, a neuron model's in "
                    "cerebellum_lab.network.neuron_models)")
    return SpecError(key, problem)


def validate_network_spec(spec: NetworkSpec, key: str = "network") -> None:
    """Cross-checks a schema cannot express; raises :class:`SpecError` naming the offending key."""
    if not spec.populations:
        raise SpecError(f"{key}.populations", "a network needs at least one population")
    for name, population in spec.populations.items():
        _validate_population(population, f"{key}.populations.{name}")
    for name, rule in spec.plasticity.items():
        _validate_plasticity(rule, f"{key}.plasticity.{name}")
    for name, projection in spec.projections.items():
        _validate_projection(spec, projection, f"{key}.projections.{name}")


def _require_finite(value: float, key: str) -> None:
    if not math.isfinite(value):
        raise SpecError(key, f"{value} is not allowed; a finite number is required")


def _validate_population(population: PopulationSpec, key: str) -> None:
    if population.assembly_size < 1:
        raise SpecError(f"{key}.assembly_size", f"{population.assembly_size} is not allowed; a size must be ≥ 1")
    if len(set(population.assemblies)) != len(population.assemblies):
        raise SpecError(f"{key}.assemblies", f"assembly names must be unique, got {population.assemblies}")
    neuron = population.neuron
    if not isinstance(neuron, NeuronModel):
        raise SpecError(f"{key}.neuron", f"expected a registered neuron model, got {type(neuron).__name__}; "
                                         "network_spec_from_config parses the YAML mapping into one")
    try:
        neuron.check()
    except NeuronModelError as error:
        raise SpecError(f"{key}.neuron.{error.parameter}", error.problem) from None
    _require_finite(population.v0, f"{key}.v0")
    _require_finite(population.bias, f"{key}.bias")
    if population.u0 is not None:
        if not neuron.takes_u0:
            raise SpecError(f"{key}.u0", f"the {neuron.name} model takes no u0 (its u is its own state); leave it null")
        _require_finite(population.u0, f"{key}.u0")


def _validate_plasticity(rule: PlasticityRule, key: str) -> None:
    try:
        rule.check()
    except PlasticityError as error:
        raise SpecError(f"{key}.{error.parameter}", error.problem) from None


def _validate_projection(spec: NetworkSpec, projection: ProjectionSpec, key: str) -> None:
    known = sorted(spec.populations)
    for end in ("pre", "post"):
        name = getattr(projection, end)
        if name not in spec.populations:
            raise SpecError(f"{key}.{end}", f"unknown population {name!r}; known populations are {known}")
    connector = projection.connector
    if not isinstance(connector, Connector):
        raise SpecError(f"{key}.connector", f"expected a registered connector, got {type(connector).__name__}; "
                                            "network_spec_from_config parses the YAML mapping into one")
    ends = spec.ends(projection)
    if ends.same_population and connector.allow_self is None:
        raise SpecError(f"{key}.connector.allow_self", f"{projection.pre} projects onto itself: say whether a neuron "
                                                        "may synapse onto itself (allow_self: true or false)")
    try:
        connector.check(ends)
        misfit = None
    except ConnectorError as error:
        misfit = error
    if misfit is not None:  # raised outside the handler: the one-line message has no chained cause
        raise SpecError(f"{key}.connector.{misfit.parameter}", misfit.problem)
    _require_finite(projection.weight, f"{key}.weight")
    if not abs(projection.weight) < MAX_ABS_WEIGHT:
        raise SpecError(
            f"{key}.weight", f"{projection.weight} is not allowed; NeMo's fixed point needs |w| < {MAX_ABS_WEIGHT:g}"
        )
    if projection.weight_profile not in WEIGHT_PROFILES:
        raise SpecError(
            f"{key}.weight_profile",
            f"{projection.weight_profile!r} is not allowed; choose one of {list(WEIGHT_PROFILES)}",
        )
    if not 1 <= projection.delay <= MAX_DELAY:
        raise SpecError(
            f"{key}.delay", f"{projection.delay} is not allowed; a delay must be 1 … {MAX_DELAY} steps (ms)"
        )
    if projection.plasticity is not None and projection.plasticity not in spec.plasticity:
        raise SpecError(
            f"{key}.plasticity",
            f"unknown plasticity rule {projection.plasticity!r}; defined rules are {sorted(spec.plasticity)} (or null)",
        )
