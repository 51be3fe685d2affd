"""The plasticity rules: one registered type per rule, each with its own typed parameters, sampled into NeMo's
prefire/postfire tables (PyNN gives each rule its own ``synapse_type`` class; here a network's ``plasticity``
table names one by its ``rule``).

A rule is a frozen dataclass derived from :class:`PlasticityRule` (the tables' lengths and the weight
bounds, NeMo's six-argument ``setStdpFunction``), whose own fields are its parameters and whose
:meth:`~PlasticityRule.change` is Δw as a function of Δt; ``@register_plasticity_rule("name")`` makes it the
rule of that name. A new rule is that one class, in any module, or an installed package's entry point
(group ``cerebellum_lab.plasticity_rules``): the spec parses and checks it through the registry, the
compiler samples it, Hydra's schema learns its parameters from :func:`plasticity_parameters`.

NeMo measures spike timing from the spike's *arrival* at the synapse: ``prefire[k]`` is the change for
an arrival k steps before (k = 0: in the same step as) the postsynaptic spike, i.e. Δt = t_post −
t_arrival = k ≥ 0; ``postfire[k]`` is the change for an arrival k + 1 steps after it, Δt = −(k + 1).
The paper's formulas are written in Δt = t_post − t_pre; with the synaptic delay folded into the
arrival time the two are the same thing.

Readings of the printed formulas (see also configs/network/*.yaml):
- antisymmetric: the printed exponents ``exp(−Δt/τ_a)`` for Δt ≤ 0 grows without bound; it is read as
  ``exp(−|Δt|/τ_a)``, a depression that decays away from coincidence. Δt = 0 belongs to the
  depression branch, as printed (``Δt ≤ 0``).
- symmetric: the printed ``exp(|Δt|/τ_2)`` is read as ``exp(−|Δt|/τ_2)``: a Mexican hat, positive for
  |Δt| < τ_1 and negative beyond.
Values are computed in float64 and stored as float32, as NeMo's user API receives them.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from typing import Any, ClassVar, TypeVar

import numpy as np

from cerebellum_lab.network.arrays import MAX_ABS_WEIGHT, MAX_STDP_WINDOW, StdpTable
from cerebellum_lab.plugins import ClassRegistry
from cerebellum_lab.typed_config import ErrorFactory, convert, from_mapping


class PlasticityError(ValueError):
    """A rule's parameter that is out of range; the spec adds the config path."""

    def __init__(self, parameter: str, problem: str):
        super().__init__(f"{parameter}: {problem}")
        self.parameter, self.problem = parameter, problem


@dataclass(frozen=True, kw_only=True)
class PlasticityRule:
    """Base of the registered rules: NeMo's table lengths and weight bounds; a subclass's fields are its parameters.

    Δt = t_post − t_arrival (ms). ``pre_window``/``post_window`` are NeMo's table lengths (Q and P,
    P + Q ≤ 64). Weights stay in [``w_min_exc``, ``w_max_exc``] if excitatory and in [``w_max_inh``,
    ``w_min_inh``] if inhibitory (``w_max_inh`` is the most negative), as NeMo's six-argument
    ``setStdpFunction``. ``rule`` is the name as the config writes it.
    """

    rule: str
    pre_window: int
    post_window: int
    w_min_exc: float
    w_max_exc: float
    w_min_inh: float
    w_max_inh: float

    #: the canonical name, set by :func:`register_plasticity_rule`
    name: ClassVar[str] = ""

    @classmethod
    def parameter_names(cls) -> tuple[str, ...]:
        """The rule's own parameters (its fields beyond the base's)."""
        base = {f.name for f in dataclasses.fields(PlasticityRule)}
        return tuple(f.name for f in dataclasses.fields(cls) if f.name not in base)

    def change(self, dt: np.ndarray) -> np.ndarray:
        """Δw at Δt (ms, float64)."""
        raise NotImplementedError

    def check(self) -> None:
        """The checks a type cannot express (:class:`PlasticityError` naming the parameter): every parameter
        finite, time constants > 0, the tables' lengths and the bounds NeMo takes."""
        for parameter in self.parameter_names():
            value = getattr(self, parameter)
            if not math.isfinite(value):
                raise PlasticityError(parameter, f"{value} is not allowed; a finite number is required")
            if parameter.startswith("tau") and value <= 0:
                raise PlasticityError(parameter, f"{value} is not allowed; a time constant must be > 0 ms")
        for window in ("pre_window", "post_window"):
            if getattr(self, window) < 0:
                raise PlasticityError(window, f"{getattr(self, window)} is not allowed; a window must be ≥ 0 steps")
        if self.pre_window + self.post_window > MAX_STDP_WINDOW:
            raise PlasticityError("pre_window", f"pre_window + post_window = {self.pre_window + self.post_window}; "
                                                f"NeMo allows at most {MAX_STDP_WINDOW}")
        if not 0.0 <= self.w_min_exc <= self.w_max_exc < MAX_ABS_WEIGHT:
            raise PlasticityError("w_max_exc", f"need 0 ≤ w_min_exc ≤ w_max_exc < {MAX_ABS_WEIGHT:g}")
        if not -MAX_ABS_WEIGHT < self.w_max_inh <= self.w_min_inh <= 0.0:
            raise PlasticityError("w_max_inh", f"need −{MAX_ABS_WEIGHT:g} < w_max_inh ≤ w_min_inh ≤ 0")


P = TypeVar("P", bound=type[PlasticityRule])
#: The entry point group of rules from installed packages (a rule class, or a module registering one).
ENTRY_POINT_GROUP = "cerebellum_lab.plasticity_rules"
#: The rules by name (:class:`~cerebellum_lab.plugins.ClassRegistry`).
PLASTICITY_RULES: ClassRegistry[PlasticityRule] = ClassRegistry("plasticity rule", PlasticityRule, ENTRY_POINT_GROUP)


def register_plasticity_rule(*names: str, replace: bool = False) -> Callable[[P], P]:
    """Class decorator: ``names[0]`` (canonical) and the aliases after it name this rule."""
    return PLASTICITY_RULES.register(*names, replace=replace)  # type: ignore[return-value]


def plasticity_rule_names() -> list[str]:
    return PLASTICITY_RULES.names()


def plasticity_parameters(load: bool = True) -> dict[str, Any]:
    """Every registered rule's fields, name → type: Hydra's schema of a ``plasticity`` entry (``config/schema.py``);
    :func:`parse_plasticity_rule` keeps the chosen rule's."""
    return PLASTICITY_RULES.parameter_union(load)


def parse_plasticity_rule(data: Any, key: str, error: ErrorFactory) -> PlasticityRule:
    """The registered rule that ``data`` (``{rule: name, its parameters, the tables and bounds}``) names, typed.

    Another rule's parameters are left out: Hydra's schema holds every rule's, null unless set, and an override
    that switches an entry's rule leaves the old rule's values, which the new rule does not read."""
    if isinstance(data, PlasticityRule):
        return data
    if not isinstance(data, Mapping):
        raise error(key, f"expected a mapping {{rule: <plasticity rule>, <its parameters>}}, got {type(data).__name__}")
    if "rule" not in data:
        raise error(f"{key}.rule", "is missing")
    name = convert(str, data["rule"], f"{key}.rule", error)  # "must be a string, got …", as every str field
    cls = PLASTICITY_RULES.get(name)
    if cls is None:
        raise error(f"{key}.rule", f"{name!r} is not allowed; choose one of {plasticity_rule_names()}")
    for parameter in cls.parameter_names():
        if data.get(parameter) is None:
            raise error(f"{key}.{parameter}", f"the {cls.name} rule needs {parameter} (a number)")
    others = {p for other in PLASTICITY_RULES.classes() if other is not cls for p in other.parameter_names()}
    own = set(ClassRegistry.fields(cls))
    kept = {k: v for k, v in data.items() if k in own or k not in others}  # an unknown key: from_mapping refuses it
    return from_mapping(cls, kept, key, error)


def parse_plasticity_table(data: Any, key: str, error: ErrorFactory) -> dict[str, PlasticityRule]:
    """A network's ``plasticity`` table: rule entries by the name projections give them."""
    if not isinstance(data, Mapping):
        raise error(key, f"expected a mapping of named plasticity rules, got {type(data).__name__}")
    return {str(name): parse_plasticity_rule(rule, f"{key}.{name}", error) for name, rule in data.items()}


# --- the paper's rules ----------------------------------------------------------------------------------


def antisymmetric_stdp(dt: np.ndarray, S_a: float, S_b: float, tau_a: float, tau_b: float) -> np.ndarray:
    """The paper's antisymmetric rule at Δt = t_post − t_pre (ms): potentiation for pre before post."""
    dt = np.asarray(dt, dtype=np.float64)
    return np.where(dt > 0, S_b * np.exp(-dt / tau_b), -S_a * np.exp(-np.abs(dt) / tau_a))


def symmetric_stdp(dt: np.ndarray, S: float, tau_1: float, tau_2: float) -> np.ndarray:
    """The paper's symmetric rule read as a Mexican hat: S·(1 − (Δt/τ₁)²)·exp(−|Δt|/τ₂)."""
    dt = np.asarray(dt, dtype=np.float64)
    return S * (1.0 - (dt / tau_1) ** 2) * np.exp(-np.abs(dt) / tau_2)


@register_plasticity_rule("antisymmetric")
@dataclass(frozen=True, kw_only=True)
class AntisymmetricSTDP(PlasticityRule):
    """The cerebellum's PF rule: Δε = S_b·exp(−Δt/τ_b) for Δt > 0 (pre before post) and −S_a·exp(−|Δt|/τ_a)
    for Δt ≤ 0 (the paper prints the exponent with the sign that grows without bound; read as decaying)."""

    S_a: float
    S_b: float
    tau_a: float
    tau_b: float

    def change(self, dt: np.ndarray) -> np.ndarray:
        return antisymmetric_stdp(dt, self.S_a, self.S_b, self.tau_a, self.tau_b)


@register_plasticity_rule("symmetric")
@dataclass(frozen=True, kw_only=True)
class SymmetricSTDP(PlasticityRule):
    """The DM's rule, a Mexican hat: Δε = S·(1 − (Δt/τ_1)²)·exp(−|Δt|/τ_2)."""

    S: float
    tau_1: float
    tau_2: float

    def change(self, dt: np.ndarray) -> np.ndarray:
        return symmetric_stdp(dt, self.S, self.tau_1, self.tau_2)


def sample_stdp_table(rule: PlasticityRule) -> StdpTable:
    """Sample ``rule`` at 1 ms into NeMo's tables, with the rule's weight bounds."""
    prefire = rule.change(np.arange(rule.pre_window, dtype=np.float64))
    postfire = rule.change(-np.arange(1, rule.post_window + 1, dtype=np.float64))
    bounds = [rule.w_min_exc, rule.w_max_exc, rule.w_min_inh, rule.w_max_inh]
    return StdpTable.create(prefire.astype(np.float32), postfire.astype(np.float32), bounds)
