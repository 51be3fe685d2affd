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
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass
from typing import Any

from cerebellum_lab.errors import BadInputError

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
