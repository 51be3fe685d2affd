"""Who provides a registered name (a task, a controller, a connector), and the refusal when two do.

Tasks (entry point group ``cerebellum_lab.tasks``), controllers (``cerebellum_lab.controllers``) and
connectors (registered when a plugin's module is imported) come from this package and from installed
packages. A second provider of a name already taken would make a config's meaning depend on which
package happened to be imported first, so the registries refuse it. That refusal is a fault of the
installation, not of the program, so it is a :class:`PluginConflictError` (a ``BadInputError``): the
command prints one line naming the name and both providers, module and distribution, and exits 2,
instead of a traceback from inside an import. The registries record each name's :class:`Provider`
when it is registered; while an entry point is loaded (:func:`loading`), what it registers is
attributed to that entry and its distribution.
"""

from __future__ import annotations

import contextvars
import dataclasses
import typing
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from dataclasses import dataclass
from typing import Any, Generic, TypeVar

from cerebellum_lab.errors import BadInputError

R = TypeVar("R")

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


class ClassRegistry(Generic[R]):
    """Names → dataclasses derived from one base: the registry behind connectors and neuron models.

    ``register(*names)`` is a class decorator: the first name is canonical (set as ``cls.name``), the
    rest are aliases. A name another class holds is refused (:class:`PluginConflictError`, one line
    naming both providers) unless ``replace``: which rule a network is built with must not depend on
    which package happened to be imported first. Each entry also records who provided it
    (:func:`provider_of`).
    """

    def __init__(self, kind: str, base: type[R]):
        self.kind, self.base = kind, base
        self._classes: dict[str, type[R]] = {}
        self._providers: dict[str, Provider] = {}

    def register(self, *names: str, replace: bool = False) -> Callable[[type[R]], type[R]]:
        if not names:
            raise ValueError(f"a {self.kind} needs at least one name")

        def register(cls: type[R]) -> type[R]:
            if not (isinstance(cls, type) and issubclass(cls, self.base) and dataclasses.is_dataclass(cls)):
                raise TypeError(f"{cls!r} is not a dataclass derived from {self.base.__name__}")
            for name in names:
                if name in self._classes and not replace and self._classes[name] is not cls:
                    first = self._providers.get(name) or Provider(self._classes[name].__module__)
                    raise PluginConflictError(self.kind, name, first, provider_of(cls))
            cls.name = names[0]  # type: ignore[attr-defined]
            for name in names:
                self._classes[name] = cls
                self._providers[name] = provider_of(cls)
            return cls

        return register

    def unregister(self, name: str) -> None:
        """Remove ``name`` and its aliases (a test's own class, once the test is done)."""
        cls = self._classes.get(name)
        for alias in [alias for alias, registered in self._classes.items() if registered is cls]:
            del self._classes[alias]
            self._providers.pop(alias, None)

    def names(self) -> list[str]:
        """Every name a config may write, aliases included, sorted."""
        return sorted(self._classes)

    def get(self, name: str) -> type[R] | None:
        return self._classes.get(name)

    def classes(self) -> list[type[R]]:
        """Each registered class once, in the order of registration."""
        return list(dict.fromkeys(self._classes.values()))

    @staticmethod
    def fields(cls: type) -> dict[str, dataclasses.Field]:
        return {f.name: f for f in dataclasses.fields(cls)}

    def parameter_union(self) -> dict[str, Any]:
        """Every registered class's fields, name → type (``Any`` where two disagree).

        Hydra types a composed config against one dataclass per node, so the schema of a node that names
        one of these classes is the union of all of them (``config/schema.py``); the parser then keeps the
        chosen class's fields."""
        union: dict[str, Any] = {}
        for cls in self.classes():
            hints = typing.get_type_hints(cls)
            for name in self.fields(cls):
                union[name] = hints[name] if union.get(name, hints[name]) == hints[name] else Any
        return union
