"""One registry for everything a config names: controllers, tasks, neuron dynamics, neuron models, connectors,
plasticity rules; who provides each name, and the refusal when two do.

Each kind is a :class:`Registry` (a :class:`ClassRegistry` for the kinds that are dataclasses: connectors,
neuron models, plasticity rules) with its entry point group, ``cerebellum_lab.<kind>s``. An installed package
adds to any of them by declaring an entry point there, with no file of this repository touched: the entry is a
module that registers on import, or an object the registry takes under the entry's name (a controller
factory, a Task class, a connector class …). A registry reads the shipped modules and its group the first
time it is asked for a name (Nengo's ``Builder.register`` and PyNN's ``synapse_type`` classes are the models).

A second provider of a name already taken would make a config's meaning depend on which package happened to
be imported first, so the registries refuse it. That refusal is a fault of the installation, not of the
program, so it is a :class:`PluginConflictError` (a ``BadInputError``): the command prints one line naming
the name and both providers, module and distribution, and exits 2, instead of a traceback from inside an
import. The registries record each name's :class:`Provider` when it is registered; while an entry point is
loaded (:func:`loading`), what it registers is attributed to that entry and its distribution.
"""

from __future__ import annotations

import contextvars
import dataclasses
import typing
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from dataclasses import dataclass
from types import ModuleType
from typing import Any, Generic, TypeVar

from cerebellum_lab.errors import BadInputError

R = TypeVar("R")
T = TypeVar("T")

#: The entry point being loaded, if any: what registers meanwhile is its distribution's.
_LOADING: contextvars.ContextVar[Any] = contextvars.ContextVar("cerebellum_lab_loading_entry_point", default=None)


@dataclass(frozen=True)
class Provider:
    """Where a registered object comes from: its module, and the entry point (with its distribution)
    that registered it, if one did."""

    module: str
    entry: str | None = None          # "<group>:<name>" of the entry point
    distribution: str | None = None   # "<name> <version>" of the entry point's distribution

    def describe(self) -> str:
        """``module (distribution[, entry point group:name])``; the distribution is looked up from the
        module's top-level package when no entry point named it (the shipped names)."""
        parts = [self.distribution or _distribution_of(self.module) or "no installed distribution"]
        if self.entry:
            parts.append(f"entry point {self.entry}")
        return f"{self.module} ({', '.join(parts)})"


def provider_of(obj: Any) -> Provider:
    """The provider of ``obj`` as it is being registered now."""
    module = str(getattr(obj, "__module__", None) or type(obj).__module__)
    entry = _LOADING.get()
    if entry is None:
        return Provider(module)
    dist = getattr(entry, "dist", None)
    name = getattr(dist, "name", None) if dist is not None else None
    version = getattr(dist, "version", None) if dist is not None else None
    distribution = f"{name} {version}".strip() if name else None
    return Provider(module, f"{getattr(entry, 'group', '?')}:{getattr(entry, 'name', '?')}", distribution)


@contextmanager
def loading(entry: Any) -> Iterator[None]:
    """Attribute what registers inside the block to the entry point ``entry`` (its load and registration)."""
    token = _LOADING.set(entry)
    try:
        yield
    finally:
        _LOADING.reset(token)


def _distribution_of(module: str) -> str | None:
    """``name version`` of the installed distribution that holds ``module``'s top-level package, or None.

    Called only to word a refusal (reading every distribution's file list takes tens of milliseconds)."""
    import importlib.metadata as metadata

    top = module.split(".")[0]
    try:
        names = metadata.packages_distributions().get(top) or []
        if not names and top == "cerebellum_lab":  # an editable install lists its finder, not the package
            names = ["cerebellum-lab"]
        return f"{names[0]} {metadata.version(names[0])}" if names else None
    except (metadata.PackageNotFoundError, OSError, ValueError):
        return None


class PluginConflictError(BadInputError):
    """Two providers register one name; ``str()`` is the one line naming the name and both."""

    def __init__(self, kind: str, name: str, first: Provider, second: Provider) -> None:
        super().__init__(f"{kind} {name!r} is already registered, by {first.describe()}; {second.describe()} "
                         f"registers it too: uninstall one of the two packages, or rename one of the {kind}s")
        self.kind, self.name, self.first, self.second = kind, name, first, second

    def __reduce__(self):  # rebuilt from its arguments, so it survives a trip through a process pool
        return (type(self), (self.kind, self.name, self.first, self.second))


class Registry(Generic[T]):
    """Names → registered objects of one ``kind``, who provided each, and the entry point ``group`` that adds more.

    ``shipped`` are the modules whose import registers the package's own (imported at the first lookup, so a
    kind's heavy modules load only when one is asked for); ``adopt(name, obj)`` registers what an entry point
    gives that is not a module (its default: ``add(name, obj)``). A name another object holds is refused
    (:class:`PluginConflictError`) unless ``replace``; registering the same object again is a no-op (a module
    imported twice).
    """

    def __init__(self, kind: str, group: str | None = None, shipped: tuple[str, ...] = (),
                 adopt: Callable[[str, Any], None] | None = None):
        self.kind, self.group, self.shipped = kind, group, shipped
        self._adopt = adopt
        self._entries: dict[str, T] = {}
        self._providers: dict[str, Provider] = {}
        self._loaded = False
        self._loading = False

    # --- registering ---------------------------------------------------------------------------------
    def add(self, name: str, obj: T, *, replace: bool = False, provider: Provider | None = None) -> None:
        """Register ``obj`` as ``name`` (``provider``: who, by default the module of ``obj`` or the entry
        point being loaded)."""
        held = self._entries.get(name)
        if held is not None and not replace and held is not obj and held != obj:
            first = self._providers.get(name) or Provider(str(getattr(held, "__module__", "?")))
            raise PluginConflictError(self.kind, name, first, provider or provider_of(obj))
        self._entries[name] = obj
        self._providers[name] = provider or provider_of(obj)

    def unregister(self, name: str) -> None:
        """Remove ``name`` and every alias of the same object (a test's own, once the test is done)."""
        obj = self._entries.get(name)
        for alias in [alias for alias, held in self._entries.items() if held is obj]:
            del self._entries[alias]
            self._providers.pop(alias, None)

    # --- looking up ----------------------------------------------------------------------------------
    def load(self) -> None:
        """Import the shipped modules and the entry points of :attr:`group`, once. A conflict is raised and
        not remembered as loaded: the next call (the CLI's, inside its one-line guard) meets it again."""
        if self._loaded or self._loading:
            return
        import importlib
        from importlib.metadata import entry_points

        self._loading = True
        try:
            for module in self.shipped:
                importlib.import_module(module)
            for entry in entry_points(group=self.group) if self.group else ():
                with loading(entry):  # what the entry registers, on import or here, is its distribution's
                    loaded = entry.load()
                    if not isinstance(loaded, ModuleType):
                        (self._adopt or self.add)(getattr(entry, "name", ""), loaded)
            self._loaded = True
        finally:
            self._loading = False

    def reload(self) -> None:
        """Read the shipped modules and the entry points again at the next lookup (tests that fake them)."""
        self._loaded = False

    @contextmanager
    def isolated(self) -> Iterator[Registry[T]]:
        """Within the block, registrations and loads change a copy; afterwards the registry is as it was."""
        saved = dict(self._entries), dict(self._providers), self._loaded
        try:
            yield self
        finally:
            self._entries, self._providers, self._loaded = dict(saved[0]), dict(saved[1]), saved[2]

    def get(self, name: str) -> T | None:
        self.load()
        return self._entries.get(name)

    def __contains__(self, name: object) -> bool:
        self.load()
        return name in self._entries

    def names(self) -> list[str]:
        """Every registered name (aliases included), in registration order: the shipped ones first."""
        self.load()
        return list(self._entries)

    def values(self, load: bool = True) -> list[T]:
        """Each registered object once, in registration order (``load``: the installed packages' too)."""
        if load:
            self.load()
        unique: dict[int, T] = {}
        for obj in self._entries.values():
            unique.setdefault(id(obj), obj)
        return list(unique.values())

    def provider(self, name: str) -> Provider | None:
        return self._providers.get(name)

    def held(self, name: str) -> T | None:
        """What ``name`` holds now, without loading anything (for a registration that checks its own name)."""
        return self._entries.get(name)


class ClassRegistry(Registry[type[R]]):
    """Names → dataclasses derived from one ``base``: connectors, neuron models, plasticity rules.

    ``register(*names)`` is a class decorator: the first name is canonical (set as ``cls.name``), the
    rest are aliases. Its entry point group's entries are classes (registered under the class's own ``name``
    when it has one, else the entry's) or modules that register on import.
    """

    def __init__(self, kind: str, base: type[R], group: str | None = None, shipped: tuple[str, ...] = ()):
        super().__init__(kind, group, shipped, adopt=self._adopt_class)
        self.base = base

    def _adopt_class(self, name: str, cls: Any) -> None:
        """An entry point's class, under the name it was registered with (its own ``name``, not one it inherits
        from a registered parent), else the entry's."""
        if any(held is cls for held in self._entries.values()):
            return  # its module registered it on import
        own = vars(cls).get("name") if isinstance(cls, type) else None
        self.register(own or name)(cls)

    def register(self, *names: str, replace: bool = False) -> Callable[[type[R]], type[R]]:
        if not names:
            raise ValueError(f"a {self.kind} needs at least one name")

        def register(cls: type[R]) -> type[R]:
            if not (isinstance(cls, type) and issubclass(cls, self.base) and dataclasses.is_dataclass(cls)):
                raise TypeError(f"{cls!r} is not a dataclass derived from {self.base.__name__}")
            for name in names:  # every name checked before any is taken
                held = self._entries.get(name)
                if held is not None and not replace and held is not cls:
                    first = self._providers.get(name) or Provider(held.__module__)
                    raise PluginConflictError(self.kind, name, first, provider_of(cls))
            cls.name = names[0]  # type: ignore[attr-defined]
            for name in names:
                self.add(name, cls, replace=True)
            return cls

        return register

    def classes(self, load: bool = True) -> list[type[R]]:
        """Each registered class once, in the order of registration."""
        return self.values(load)

    @staticmethod
    def fields(cls: type) -> dict[str, dataclasses.Field]:
        return {f.name: f for f in dataclasses.fields(cls)}

    def parameter_union(self, load: bool = True) -> dict[str, Any]:
        """Every registered class's fields, name → type (``Any`` where two disagree); without ``load``, only
        those registered so far (a schema made while the package is still being imported).

        Hydra types a composed config against one dataclass per node, so the schema of a node that names
        one of these classes is the union of all of them (``config/schema.py``); the parser then keeps the
        chosen class's fields."""
        union: dict[str, Any] = {}
        for cls in self.classes(load):
            hints = typing.get_type_hints(cls)
            for name in self.fields(cls):
                union[name] = hints[name] if union.get(name, hints[name]) == hints[name] else Any
        return union
