"""The connector registry: one class per connection rule, holding everything the package needs of it.

A connector is a frozen dataclass whose fields are its parameters (typed, as the YAML writes them) and
whose methods say what the rest of the package asks of a connection rule:

- :meth:`Connector.check` — the cross-checks a type cannot express (``n`` against the pre population);
- :meth:`Connector.build` — the (pre, post) pairs, with random draws from the generator it is given;
- :meth:`Connector.count` — how many synapses :meth:`build` will make, without making them, for the
  resource check that refuses a too-big network before it is built (``network/footprint.py``);
- :meth:`Connector.build_bytes` — the transient memory of building beyond the synapses themselves.

``@register_connector("Rand", "FixedNumberPre")`` (as Nengo's ``Builder.register``) makes the class the
connector of those names; the first is canonical. A new connector is therefore one class in one module:
the spec finds it through :func:`parse_connector`, the compiler calls its ``build``, the footprint its
``count``, and Hydra's schema (``config/schema.py``) learns its parameters from :func:`connector_parameters`.
The built-in connectors are in :mod:`cerebellum_lab.network.connectors`.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from typing import Any, ClassVar, Protocol, TypeVar

import numpy as np

from cerebellum_lab.plugins import ClassRegistry
from cerebellum_lab.typed_config import ErrorFactory, from_mapping

Pairs = tuple[np.ndarray, np.ndarray]

#: Field metadata of a parameter whose value changes what the wiring means (an assembly pairing): set on a
#: connector that does not take it, it is refused rather than ignored as a left-over of a Hydra merge.
EXCLUSIVE = "connector.exclusive"


class ConnectorError(ValueError):
    """A connector's parameter that does not fit the populations; the spec adds the config path."""

    def __init__(self, parameter: str, problem: str):
        super().__init__(f"{parameter}: {problem}")
        self.parameter = parameter
        self.problem = problem


class PopulationShape(Protocol):
    """What a connector reads of a population (``network.spec.PopulationSpec`` is one): its size and its
    assemblies. A protocol, so that the connectors need not import the spec that imports them."""

    assembly_size: int

    @property
    def size(self) -> int: ...

    @property
    def n_assemblies(self) -> int: ...

    @property
    def assembly_names(self) -> list[str]: ...


@dataclass(frozen=True)
class Ends:
    """The two populations a projection joins, by name and spec, as a connector sees them."""

    pre_name: str
    post_name: str
    pre: PopulationShape
    post: PopulationShape

    @property
    def same_population(self) -> bool:
        return self.pre_name == self.post_name


@dataclass(frozen=True, kw_only=True)
class Connector:
    """Base of the registered connectors; a subclass's own fields are its parameters.

    ``type`` is the name as written in the config (the canonical name or an alias), kept for messages.
    ``allow_self`` matters only when pre and post are the same population, and there it must be given:
    whether a neuron may synapse onto itself is a modelling choice the YAML states, not a default.
    """

    type: str
    allow_self: bool | None = None

    #: the canonical name, set by :func:`register_connector`
    name: ClassVar[str] = ""

    def exclude_self(self, ends: Ends) -> bool:
        """Whether pairs (i, i) are left out: within one population unless ``allow_self``."""
        return ends.same_population and not self.allow_self

    def check(self, ends: Ends) -> None:  # noqa: B027 - most connectors fit any populations
        """Raise :class:`ConnectorError` when the parameters do not fit ``ends``."""

    def build(self, ends: Ends, rng: np.random.Generator) -> Pairs:
        """Local (pre, post) index arrays, sorted by post then pre (see :func:`sorted_pairs`)."""
        raise NotImplementedError

    def count(self, ends: Ends) -> int:
        """The number of synapses :meth:`build` makes: exact, or its expected value for a random count."""
        raise NotImplementedError

    def build_bytes(self, ends: Ends) -> int:
        """Transient bytes of :meth:`build` beyond the synapses it returns (a dense random matrix)."""
        return 0


C = TypeVar("C", bound=type[Connector])
#: The connectors by name, and who provided each (its module, and the entry point whose import registered
#: it): named when another class claims the name (a plugin's module, imported through an entry point).
#: The entry point group of connectors from installed packages (a Connector class, or a module registering one).
ENTRY_POINT_GROUP = "cerebellum_lab.connectors"
CONNECTORS: ClassRegistry[Connector] = ClassRegistry("connector", Connector, ENTRY_POINT_GROUP,
                                                     shipped=("cerebellum_lab.network.connectors",))
_parameters = ClassRegistry.fields


def register_connector(*names: str, replace: bool = False) -> Callable[[C], C]:
    """Class decorator: ``names[0]`` (canonical) and the aliases after it name this connector (a name
    another class holds is refused unless ``replace``: :class:`~cerebellum_lab.plugins.ClassRegistry`)."""
    return CONNECTORS.register(*names, replace=replace)  # type: ignore[return-value]


def unregister_connector(name: str) -> None:
    """Remove ``name`` and its aliases (a test's own connector, once the test is done)."""
    CONNECTORS.unregister(name)


def connector_names() -> list[str]:
    """Every name a config may write, aliases included, sorted."""
    return sorted(CONNECTORS.names())


def connector_class(name: str) -> type[Connector] | None:
    return CONNECTORS.get(name)


def connector_parameters(load: bool = True) -> dict[str, Any]:
    """Every registered connector's parameters, name → type (``Any`` where two disagree), ``type`` first:
    Hydra's schema for a connector (``config/schema.py``); :func:`parse_connector` keeps the chosen one's."""
    return CONNECTORS.parameter_union(load)


def parse_connector(data: Any, key: str, error: ErrorFactory) -> Connector:
    """The registered connector that ``data`` (``{type: name, parameter: value, ...}``) names, typed.

    A key that is a parameter of another connector is ignored when null or left over from a Hydra merge
    (``connector={type: Prob, p: 0.1}`` over a ``Rand`` keeps its ``n``, as configs saved before the
    registry hold every connector's parameters), except an :data:`EXCLUSIVE` one; any other key is refused.
    """
    if isinstance(data, Connector):
        return data
    if not isinstance(data, Mapping):
        raise error(key, f"expected a mapping {{type: <connector>, <its parameters>}}, got {type(data).__name__}")
    name = data.get("type")
    cls = CONNECTORS.get(name) if isinstance(name, str) else None
    if cls is None:
        if name is None:
            raise error(f"{key}.type", f"is missing; choose one of {connector_names()}")
        raise error(f"{key}.type", f"unknown connector {name!r}; choose one of {connector_names()}")
    own = _parameters(cls)
    others = [other for other in CONNECTORS.classes() if other is not cls]
    kept = {}
    for parameter, value in data.items():
        takers = [other for other in others if parameter in _parameters(other)]
        if value is None and parameter in own and _has_default(own[parameter]):
            continue  # the schema's null (its node holds every connector's parameters): this one's default
        if parameter in own or not takers:
            kept[parameter] = value  # from_mapping types it, or refuses an unknown key
            continue
        exclusive = [other.name for other in takers if _parameters(other)[parameter].metadata.get(EXCLUSIVE)]
        if value is not None and exclusive:
            raise error(f"{key}.{parameter}", f"only {', '.join(exclusive)} takes an {parameter}, not {name}")
    return from_mapping(cls, kept, key, error)


def _has_default(parameter: dataclasses.Field) -> bool:
    return parameter.default is not dataclasses.MISSING or parameter.default_factory is not dataclasses.MISSING


# --- helpers the connectors share ---------------------------------------------------------------


def sorted_pairs(pre: np.ndarray, post: np.ndarray) -> Pairs:
    """int64 pairs sorted by post neuron, then pre neuron: the synapse order does not depend on how a
    connector happens to draw them."""
    pre = np.asarray(pre, dtype=np.int64)
    post = np.asarray(post, dtype=np.int64)
    order = np.lexsort((pre, post))
    return pre[order], post[order]


def drop_self(pairs: Pairs, exclude: bool) -> Pairs:
    """``pairs`` without (i, i) when ``exclude``."""
    pre, post = pairs
    if exclude:
        keep = pre != post
        return pre[keep], post[keep]
    return pre, post
