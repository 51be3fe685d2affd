"""The neuron-model registry: one class per neuron model, holding everything the package needs of it.

A neuron model is a frozen dataclass whose fields are its parameters (typed, as the YAML writes them under a
population's ``neuron``) and whose methods say what the rest of the package asks of it:

- :meth:`NeuronModel.check` — the ranges a type cannot express (τ_m > 0, ...), as a one-line error
  naming the parameter;
- :meth:`NeuronModel.kernel_parameters` — its parameters as the per-neuron rows the kernel reads
  (``NeuronArrays.params``), in the order of its :attr:`~NeuronModel.dynamics`;
- :meth:`NeuronModel.initial_u` — the start of the state's second variable when the population's
  ``u0`` is null.

``@register_neuron_model("lif")`` (as Nengo's ``Builder.register`` and the connector registry,
:mod:`.connector_registry`) makes the class the model of that name. The spec finds a model through
:func:`parse_neuron_model` (``neuron: {model: lif, ...}``; no ``model`` key is Izhikevich's, so every config
written before the registry means what it meant), the compiler calls its ``kernel_parameters``, and Hydra's
schema (``config/schema.py``) learns its parameters from :func:`neuron_model_parameters`.

A model is a *parameterisation* of one of the registered dynamics (:mod:`.dynamics`: NeMo's Izhikevich, a
current-based LIF, or any registered with ``dynamics.register_dynamics``), which it names by its registered
name (:attr:`NeuronModel.dynamics`). A new model of an existing dynamics is one class in one file
(``tests/network/test_neuron_models.py`` registers a perfect integrate-and-fire on LIF's dynamics, and
:class:`IzhikevichClass` names Izhikevich's 2003 cell classes); so is a new dynamics with its model: its range
update, its registration and the class, in one module (the same test file registers a perfect integrator with
a threshold, a dynamics of its own, and runs it beside Izhikevich neurons), no kernel edited.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from typing import Any, ClassVar, TypeVar

import numpy as np

from cerebellum_lab.network.dynamics import registered_dynamics
from cerebellum_lab.plugins import ClassRegistry
from cerebellum_lab.typed_config import ErrorFactory, from_mapping

#: The model of a ``neuron`` node without a ``model`` key: NeMo's, the only one before the registry.
DEFAULT_MODEL = "izhikevich"
#: The kernels' step (ms): NeMo's 1-ms step.
STEP_MS = 1.0
#: The most refractory steps: the counter is a float32, exact for whole numbers below 2²⁴.
MAX_REFRACTORY_STEPS = 2**24 - 1


class NeuronModelError(ValueError):
    """A neuron parameter out of its range; the spec adds the config path (``network.populations.GC.neuron``)."""

    def __init__(self, parameter: str, problem: str):
        super().__init__(f"{parameter}: {problem}")
        self.parameter = parameter
        self.problem = problem


@dataclass(frozen=True, kw_only=True)
class NeuronModel:
    """Base of the registered neuron models; a subclass's own fields are its parameters.

    ``model`` is the name as written in the config (null: :data:`DEFAULT_MODEL`), kept for messages.
    """

    model: str | None = None

    #: the canonical name, set by :func:`register_neuron_model`
    name: ClassVar[str] = ""
    #: the registered name of the dynamics that runs it (:mod:`.dynamics`: ``"izhikevich"``, ``"lif"``, ...)
    dynamics: ClassVar[str] = "izhikevich"
    #: whether the population's ``u0`` may be given (Izhikevich's recovery variable; LIF's u is its own)
    takes_u0: ClassVar[bool] = True

    def check(self) -> None:
        """Raise :class:`NeuronModelError` when a parameter is out of its range (every one finite, at least)."""
        for f in dataclasses.fields(self):
            value = getattr(self, f.name)
            if isinstance(value, float) and not math.isfinite(value):
                raise NeuronModelError(f.name, f"{value} is not allowed; a finite number is required")

    def kernel_parameters(self) -> tuple[float, ...]:
        """The rows of ``NeuronArrays.params`` for one neuron, in the order of :attr:`dynamics`."""
        raise NotImplementedError

    def initial_u(self, v0: float) -> float:
        """u at the start when the population's ``u0`` is null."""
        raise NotImplementedError


M = TypeVar("M", bound=type[NeuronModel])
#: The neuron models by name, and who provided each.
#: The entry point group of neuron models from installed packages (a NeuronModel class, or a module registering
#: one, with its dynamics if it is new).
ENTRY_POINT_GROUP = "cerebellum_lab.neuron_models"
NEURON_MODELS: ClassRegistry[NeuronModel] = ClassRegistry("neuron model", NeuronModel, ENTRY_POINT_GROUP)
_parameters = ClassRegistry.fields


def register_neuron_model(*names: str, replace: bool = False) -> Callable[[M], M]:
    """Class decorator: ``names[0]`` (canonical) and the aliases after it name this neuron model (a name
    another class holds is refused unless ``replace``: which dynamics a population runs must not depend on
    import order; :class:`~cerebellum_lab.plugins.ClassRegistry`). The dynamics it names must be registered
    first (refused in one line otherwise: a model the kernels cannot run would fail only when compiled)."""
    register = NEURON_MODELS.register(*names, replace=replace)

    def checked(cls: M) -> M:
        registered_dynamics(cls.dynamics)
        return register(cls)  # type: ignore[return-value]

    return checked


def unregister_neuron_model(name: str) -> None:
    """Remove ``name`` and its aliases (a test's own model, once the test is done)."""
    NEURON_MODELS.unregister(name)


def neuron_model_names() -> list[str]:
    """Every name a config may write, aliases included, sorted."""
    return sorted(NEURON_MODELS.names())


def neuron_model_class(name: str) -> type[NeuronModel] | None:
    return NEURON_MODELS.get(name)


def neuron_model_parameters(load: bool = True) -> dict[str, Any]:
    """Every registered model's parameters, name → type (``Any`` where two disagree), ``model`` first:
    Hydra's schema for ``neuron`` (``config/schema.py``); :func:`parse_neuron_model` keeps the chosen model's."""
    return NEURON_MODELS.parameter_union(load)


def parse_neuron_model(data: Any, key: str, error: ErrorFactory) -> NeuronModel:
    """The registered model that ``data`` (``{model: name, parameter: value, ...}``; no ``model``:
    :data:`DEFAULT_MODEL`) names, typed.

    A null value is "not given" (Hydra's schema holds every model's parameters, null unless set); a value for
    another model's parameter is refused, not ignored: Izhikevich's ``a`` under a LIF means the YAML says two
    things (an override that switches a population's model sets the old model's parameters to null).
    """
    if isinstance(data, NeuronModel):
        return data
    if not isinstance(data, Mapping):
        raise error(key, f"expected a mapping {{model: <neuron model>, <its parameters>}}, got {type(data).__name__}")
    name = data.get("model")
    cls = NEURON_MODELS.get(DEFAULT_MODEL if name is None else name) if isinstance(name, (str, type(None))) else None
    if cls is None:
        raise error(f"{key}.model", f"unknown neuron model {name!r}; choose one of {neuron_model_names()} "
                                    f"(none given: {DEFAULT_MODEL})")
    own = _parameters(cls)
    kept = {}
    for parameter, value in data.items():
        if value is None:
            continue  # not given: the model's default, or "is missing"
        takers = [other.name for other in NEURON_MODELS.classes()
                  if other is not cls and parameter in _parameters(other)]
        if parameter not in own and takers:
            listed = ", ".join(p for p in own if p != "model")
            raise error(f"{key}.{parameter}", f"is a parameter of {', '.join(sorted(takers))}, not of the "
                                              f"{cls.name} model (its parameters: {listed})")
        kept[parameter] = value  # from_mapping types it, or refuses an unknown key
    return from_mapping(cls, kept, key, error)


# --- the built-in models ----------------------------------------------------------------------------


@register_neuron_model("izhikevich")
@dataclass(frozen=True, kw_only=True)
class IzhikevichSpec(NeuronModel):
    """Izhikevich (2003) parameters: v' = 0.04v² + 5v + 140 − u + I, u' = a(bv − u), reset v←c, u←u+d
    (NeMo's update, bit for bit: ``dynamics._update_neurons``)."""

    a: float
    b: float
    c: float
    d: float

    def kernel_parameters(self) -> tuple[float, ...]:
        return (self.a, self.b, self.c, self.d)

    def initial_u(self, v0: float) -> float:
        return float(np.float32(self.b) * np.float32(v0))  # b · v0 in float32, as the kernel's u


#: Izhikevich (2003), "Simple model of spiking neurons", IEEE Trans. Neural Netw. 14(6), Fig. 2: the
#: (a, b, c, d) of each named cell class (RS regular spiking, IB intrinsically bursting, CH chattering,
#: FS fast spiking, LTS low-threshold spiking, TC thalamo-cortical, RZ resonator).
IZHIKEVICH_2003_CLASSES: dict[str, tuple[float, float, float, float]] = {
    "RS": (0.02, 0.2, -65.0, 8.0),
    "IB": (0.02, 0.2, -55.0, 4.0),
    "CH": (0.02, 0.2, -50.0, 2.0),
    "FS": (0.1, 0.2, -65.0, 2.0),
    "LTS": (0.02, 0.25, -65.0, 2.0),
    "TC": (0.02, 0.25, -65.0, 0.05),
    "RZ": (0.1, 0.26, -65.0, 2.0),
}


@register_neuron_model("izhikevich_class")
@dataclass(frozen=True, kw_only=True)
class IzhikevichClass(NeuronModel):
    """An Izhikevich neuron of one of the 2003 paper's named classes: ``neuron: {model: izhikevich_class,
    cell: FS}`` is ``{a: 0.1, b: 0.2, c: -65, d: 2}`` (:data:`IZHIKEVICH_2003_CLASSES`)."""

    cell: str

    def check(self) -> None:
        if self.cell not in IZHIKEVICH_2003_CLASSES:
            raise NeuronModelError("cell", f"{self.cell!r} is not allowed; Izhikevich (2003) names "
                                           f"{list(IZHIKEVICH_2003_CLASSES)}")

    def _as_izhikevich(self) -> IzhikevichSpec:
        a, b, c, d = IZHIKEVICH_2003_CLASSES[self.cell]
        return IzhikevichSpec(a=a, b=b, c=c, d=d)

    def kernel_parameters(self) -> tuple[float, ...]:
        return self._as_izhikevich().kernel_parameters()

    def initial_u(self, v0: float) -> float:
        return self._as_izhikevich().initial_u(v0)


@register_neuron_model("lif")
@dataclass(frozen=True, kw_only=True)
class LifModel(NeuronModel):
    """A current-based leaky integrate-and-fire neuron: τ_m dv/dt = v_rest − v + R·I, a spike when
    v ≥ v_threshold, then v ← v_reset, held there for ``t_ref`` ms (``dynamics._update_lif``).

    I is the current an Izhikevich neuron gets (NeMo's fixed-point synaptic sum plus istim or the bias, in
    NeMo's units); ``R`` converts it to mV (R = 1: a current of 1 unit holds v 1 mV above rest). ``tau_m`` and
    ``t_ref`` are in ms; ``t_ref`` is a whole number of the kernel's 1-ms steps (u counts them down).
    The kernel integrates each step exactly (the current is one value per step), with decay = exp(−1/τ_m)
    and gain = R·(1 − decay) in its rows.
    """

    tau_m: float
    v_rest: float
    v_reset: float
    v_threshold: float
    R: float
    t_ref: float

    dynamics: ClassVar[str] = "lif"
    takes_u0: ClassVar[bool] = False

    def check(self) -> None:
        super().check()
        if not self.tau_m > 0:
            raise NeuronModelError("tau_m", f"{self.tau_m} is not allowed; a membrane time constant must be > 0 ms")
        if not self.R > 0:
            raise NeuronModelError("R", f"{self.R} is not allowed; an input resistance must be > 0")
        if not self.v_threshold > self.v_reset:
            raise NeuronModelError("v_threshold", f"{self.v_threshold} is not allowed; the threshold must be above "
                                                  f"v_reset ({self.v_reset})")
        steps = self.t_ref / STEP_MS
        if not (steps == int(steps) and 0 <= steps <= MAX_REFRACTORY_STEPS):
            raise NeuronModelError("t_ref", f"{self.t_ref} is not allowed; the refractory period is a whole number of "
                                            f"{STEP_MS:g}-ms steps, 0 … {MAX_REFRACTORY_STEPS}")

    def kernel_parameters(self) -> tuple[float, ...]:
        decay = math.exp(-STEP_MS / self.tau_m)
        return (decay, self.v_rest, self.R * (1.0 - decay), self.v_threshold, self.v_reset, self.t_ref / STEP_MS)

    def initial_u(self, v0: float) -> float:
        return 0.0  # not refractory
