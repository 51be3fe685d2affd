"""Typed description of a spiking network: populations, projections, plasticity rules.

The vocabulary is PyNN's: a network is made of :class:`PopulationSpec` (Izhikevich neurons, split into
named assemblies), :class:`ProjectionSpec` (pre → post through a *connector*, with a weight, a delay
and optionally a plasticity rule) and :class:`PlasticitySpec` (an STDP rule sampled into NeMo's tables).

The dataclasses are registered in Hydra's ConfigStore, so a network YAML that starts with
``defaults: [/schema/network@_here_, _self_]`` is type-checked when Hydra composes it (a misspelled key is an
error). :func:`network_spec_from_config` does the same for a config loaded without Hydra, then runs the
cross-checks that a schema cannot express (unknown population, probability outside (0, 1], ...).
Every error is a :class:`SpecError` whose one-line message names the config key and what is allowed.

Connector names may be written as in the paper's table or as in PyNN (see ``CONNECTOR_ALIASES``).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

from cerebellum_lab.errors import BadInputError
from cerebellum_lab.network.arrays import MAX_ABS_WEIGHT, MAX_DELAY, MAX_STDP_WINDOW
from cerebellum_lab.typed_config import from_mapping


class SpecError(BadInputError):
    """A network description that cannot be built; the message names the config key."""

    def __init__(self, key: str, problem: str):
        super().__init__(f"{key}: {problem}")
        self.key = key
        self.problem = problem


# --- connectors --------------------------------------------------------------------------------

#: Canonical connector names (the paper's) and the PyNN-style names accepted for them.
CONNECTOR_ALIASES: dict[str, str] = {
    "Rand": "Rand",
    "FixedNumberPre": "Rand",
    "RandPerAssembly": "RandPerAssembly",
    "FixedNumberPrePerAssembly": "RandPerAssembly",
    "Prob": "Prob",
    "FixedProbability": "Prob",
    "A2A": "A2A",
    "AllToAll": "A2A",
    "O2O": "O2O",
    "OneToOne": "O2O",
    "GroupO2O": "GroupO2O",
    "AssemblyToAssembly": "GroupO2O",
}

#: Which parameter each canonical connector needs.
_CONNECTOR_PARAMETER = {"Rand": "n", "RandPerAssembly": "n", "Prob": "p"}


@dataclass
class ConnectorSpec:
    """How pre neurons are chosen for each post neuron.

    - ``Rand`` (PyNN ``FixedNumberPre``): ``n`` distinct random pre neurons per post neuron.
    - ``RandPerAssembly``: ``n`` distinct random pre neurons from *each* pre assembly per post neuron
      (the text's "one random MF neuron from each assembly" is ``n: 1``).
    - ``Prob`` (``FixedProbability``): each (pre, post) pair with probability ``p`` in (0, 1].
    - ``A2A`` (``AllToAll``): every pair.
    - ``O2O`` (``OneToOne``): pre i → post i; both populations have the same size.
    - ``GroupO2O`` (``AssemblyToAssembly``): the one-to-one of *groups* that PC, IO and DCN need: every
      neuron of pre assembly k connects to every neuron of post assembly k. Assemblies are matched by
      name when both populations use the same names, otherwise by position; ``assembly_map``
      ({pre assembly: post assembly}) pairs them explicitly (e.g. crossed, x_pos → x_neg).

    ``allow_self`` matters only when pre and post are the same population.
    """

    type: str = "A2A"
    n: int | None = None
    p: float | None = None
    allow_self: bool = False
    assembly_map: dict[str, str] | None = None


# --- populations -------------------------------------------------------------------------------


@dataclass
class IzhikevichSpec:
    """Izhikevich (2003) parameters: v' = 0.04v² + 5v + 140 − u + I, u' = a(bv − u), reset v←c, u←u+d."""

    a: float = 0.02
    b: float = 0.2
    c: float = -65.0
    d: float = 8.0


@dataclass
class PopulationSpec:
    """A population of ``assembly_size × len(assemblies)`` identical Izhikevich neurons.

    ``assemblies`` names the groups that code one variable each (e.g. one per joint); a population
    without named assemblies is one anonymous assembly. ``u0`` defaults to ``b · v0`` (the usual
    Izhikevich start). ``bias`` is a constant external current in every step that is given no other
    current (the paper's constant inhibition of the Purkinje cells).
    """

    neuron: IzhikevichSpec = field(default_factory=IzhikevichSpec)
    assembly_size: int = 1
    assemblies: list[str] = field(default_factory=list)
    v0: float = -65.0
    u0: float | None = None
    bias: float = 0.0

    @property
    def n_assemblies(self) -> int:
        return max(1, len(self.assemblies))

    @property
    def size(self) -> int:
        return self.assembly_size * self.n_assemblies

    @property
    def assembly_names(self) -> list[str]:
        return list(self.assemblies) if self.assemblies else ["all"]


# --- plasticity --------------------------------------------------------------------------------

PLASTICITY_RULES = ("antisymmetric", "symmetric")


@dataclass
class PlasticitySpec:
    """An STDP rule, sampled by the compiler into NeMo's prefire/postfire tables at 1 ms.

    Δt = t_post − t_arrival (ms). ``antisymmetric`` (the cerebellum's PF rule):
    Δε = S_b·exp(−Δt/τ_b) for Δt > 0 (pre before post) and −S_a·exp(−|Δt|/τ_a) for Δt ≤ 0.
    ``symmetric`` (the DM's rule, a Mexican hat): Δε = S·(1 − (Δt/τ_1)²)·exp(−|Δt|/τ_2).
    The paper prints both exponents with the sign that grows without bound; they are read as decaying.

    ``pre_window``/``post_window`` are NeMo's table lengths (Q and P, P + Q ≤ 64). Weights stay in
    [``w_min_exc``, ``w_max_exc``] if excitatory and in [``w_max_inh``, ``w_min_inh``] if inhibitory
    (``w_max_inh`` is the most negative), as NeMo's six-argument ``setStdpFunction``.
    """

    rule: str = "antisymmetric"
    # antisymmetric
    S_a: float | None = None
    S_b: float | None = None
    tau_a: float | None = None
    tau_b: float | None = None
    # symmetric
    S: float | None = None
    tau_1: float | None = None
    tau_2: float | None = None
    # tables and bounds
    pre_window: int = 20
    post_window: int = 20
    w_min_exc: float = 0.0
    w_max_exc: float = 8.0
    w_min_inh: float = 0.0
    w_max_inh: float = -8.0

    @property
    def parameter_names(self) -> tuple[str, ...]:
        return ("S_a", "S_b", "tau_a", "tau_b") if self.rule == "antisymmetric" else ("S", "tau_1", "tau_2")


# --- projections and networks ------------------------------------------------------------------

WEIGHT_PROFILES = ("constant", "assembly_distance")


@dataclass
class ProjectionSpec:
    """pre → post through a connector (PyNN's ``Projection(pre, post, connector, synapse_type)``).

    ``weight`` is in NeMo's units (current per spike, |w| < 2048); ``weight_profile``
    ``assembly_distance`` scales it by |i − j| / (assembly_size − 1) for the in-assembly indices of the
    pair, the DM's lateral inhibition that grows with the distance between preferred values.
    ``plasticity`` names an entry of the network's ``plasticity`` table, or is null for a static
    projection.
    """

    pre: str = "???"
    post: str = "???"
    connector: ConnectorSpec = field(default_factory=ConnectorSpec)
    weight: float = 0.0
    weight_profile: str = "constant"
    delay: int = 1
    plasticity: str | None = None


@dataclass
class NetworkSpec:
    """A whole network; population, projection and plasticity names are the YAML keys."""

    name: str = "network"
    populations: dict[str, PopulationSpec] = field(default_factory=dict)
    projections: dict[str, ProjectionSpec] = field(default_factory=dict)
    plasticity: dict[str, PlasticitySpec] = field(default_factory=dict)


def network_spec_from_config(config: Any, key: str = "network") -> NetworkSpec:
    """Type-check ``config`` (a mapping: a plain dict or a composed DictConfig) against :class:`NetworkSpec`,
    then validate it.

    ``key`` is the config path of the node, used in error messages (``network.projections.X.delay``).
    Raises :class:`SpecError` with a one-line message.
    """
    if not isinstance(config, Mapping):
        raise SpecError(key, f"expected a mapping describing a network, got {type(config).__name__}")
    config = {k: v for k, v in config.items() if k != "defaults"}  # Hydra's defaults list, if composed by hand
    spec = from_mapping(NetworkSpec, config, key, _unknown_key_error)
    validate_network_spec(spec, key)
    return spec


def _unknown_key_error(key: str, problem: str) -> SpecError:
    if problem.startswith("unknown key"):
        problem += "; check the spelling against the schema in cerebellum_lab.network.spec"
    return SpecError(key, problem)


def validate_network_spec(spec: NetworkSpec, key: str = "network") -> None:
    """Cross-checks a schema cannot express; raises :class:`SpecError` naming the offending key."""
    if not spec.populations:
        raise SpecError(f"{key}.populations", "a network needs at least one population")
    for name, population in spec.populations.items():
        _validate_population(population, f"{key}.populations.{name}")
    for name, rule in spec.plasticity.items():
        _validate_plasticity(rule, f"{key}.plasticity.{name}")
    used_rules = set()
    for name, projection in spec.projections.items():
        _validate_projection(spec, projection, f"{key}.projections.{name}")
        if projection.plasticity is not None:
            used_rules.add(projection.plasticity)
    if len(used_rules) > 1:
        raise SpecError(
            f"{key}.projections",
            f"NeMo has one STDP function per network, but projections use {sorted(used_rules)}; use one rule",
        )


def _require_finite(value: float, key: str) -> None:
    if not math.isfinite(value):
        raise SpecError(key, f"{value} is not allowed; a finite number is required")


def _validate_population(population: PopulationSpec, key: str) -> None:
    if population.assembly_size < 1:
        raise SpecError(f"{key}.assembly_size", f"{population.assembly_size} is not allowed; a size must be ≥ 1")
    if len(set(population.assemblies)) != len(population.assemblies):
        raise SpecError(f"{key}.assemblies", f"assembly names must be unique, got {population.assemblies}")
    for parameter in ("a", "b", "c", "d"):
        _require_finite(getattr(population.neuron, parameter), f"{key}.neuron.{parameter}")
    _require_finite(population.v0, f"{key}.v0")
    _require_finite(population.bias, f"{key}.bias")
    if population.u0 is not None:
        _require_finite(population.u0, f"{key}.u0")


def _validate_plasticity(rule: PlasticitySpec, key: str) -> None:
    if rule.rule not in PLASTICITY_RULES:
        raise SpecError(f"{key}.rule", f"{rule.rule!r} is not allowed; choose one of {list(PLASTICITY_RULES)}")
    for parameter in rule.parameter_names:
        value = getattr(rule, parameter)
        if value is None:
            raise SpecError(f"{key}.{parameter}", f"the {rule.rule} rule needs {parameter} (a number)")
        _require_finite(value, f"{key}.{parameter}")
        if parameter.startswith("tau") and value <= 0:
            raise SpecError(f"{key}.{parameter}", f"{value} is not allowed; a time constant must be > 0 ms")
    for window in ("pre_window", "post_window"):
        if getattr(rule, window) < 0:
            raise SpecError(f"{key}.{window}", f"{getattr(rule, window)} is not allowed; a window must be ≥ 0 steps")
    if rule.pre_window + rule.post_window > MAX_STDP_WINDOW:
        raise SpecError(
            f"{key}.pre_window",
            f"pre_window + post_window = {rule.pre_window + rule.post_window}; NeMo allows at most {MAX_STDP_WINDOW}",
        )
    if not 0.0 <= rule.w_min_exc <= rule.w_max_exc < MAX_ABS_WEIGHT:
        raise SpecError(f"{key}.w_max_exc", f"need 0 ≤ w_min_exc ≤ w_max_exc < {MAX_ABS_WEIGHT:g}")
    if not -MAX_ABS_WEIGHT < rule.w_max_inh <= rule.w_min_inh <= 0.0:
        raise SpecError(f"{key}.w_max_inh", f"need −{MAX_ABS_WEIGHT:g} < w_max_inh ≤ w_min_inh ≤ 0")


def _validate_projection(spec: NetworkSpec, projection: ProjectionSpec, key: str) -> None:
    known = sorted(spec.populations)
    for end in ("pre", "post"):
        name = getattr(projection, end)
        if name not in spec.populations:
            raise SpecError(f"{key}.{end}", f"unknown population {name!r}; known populations are {known}")
    pre = spec.populations[projection.pre]
    post = spec.populations[projection.post]
    connector = projection.connector
    canonical = CONNECTOR_ALIASES.get(connector.type)
    if canonical is None:
        raise SpecError(
            f"{key}.connector.type",
            f"unknown connector {connector.type!r}; choose one of {sorted(CONNECTOR_ALIASES)}",
        )
    needed = _CONNECTOR_PARAMETER.get(canonical)
    if needed == "p":
        if connector.p is None or not (0.0 < connector.p <= 1.0):
            raise SpecError(f"{key}.connector.p", f"{connector.p} is not allowed; a probability must be in (0, 1]")
    elif needed == "n":
        available = pre.size if canonical == "Rand" else pre.assembly_size
        if connector.n is None or not (1 <= connector.n <= available):
            raise SpecError(
                f"{key}.connector.n",
                f"{connector.n} is not allowed; {connector.type} needs 1 ≤ n ≤ {available} "
                f"(pre neurons {'in ' + projection.pre if canonical == 'Rand' else 'per assembly'})",
            )
    if canonical == "O2O" and pre.size != post.size:
        raise SpecError(
            f"{key}.connector.type",
            f"O2O needs equal sizes but {projection.pre} has {pre.size} and {projection.post} has "
            f"{post.size} neurons; use GroupO2O to connect assembly to assembly",
        )
    if canonical == "GroupO2O" and pre.n_assemblies != post.n_assemblies:
        raise SpecError(
            f"{key}.connector.type",
            f"GroupO2O needs as many assemblies in {projection.pre} ({pre.n_assemblies}) as in "
            f"{projection.post} ({post.n_assemblies})",
        )
    if connector.assembly_map is not None:
        if canonical != "GroupO2O":
            raise SpecError(
                f"{key}.connector.assembly_map", f"only GroupO2O takes an assembly_map, not {connector.type}"
            )
        for pre_name, post_name in connector.assembly_map.items():
            if pre_name not in pre.assembly_names:
                raise SpecError(f"{key}.connector.assembly_map.{pre_name}",
                                f"unknown assembly of {projection.pre}; it has {pre.assembly_names}")
            if post_name not in post.assembly_names:
                raise SpecError(f"{key}.connector.assembly_map.{pre_name}",
                                f"unknown assembly {post_name!r} of {projection.post}; it has {post.assembly_names}")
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
