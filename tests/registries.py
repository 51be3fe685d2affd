"""Tests that register their own plugins, or fake installed packages, do it on copies of the registries."""

from __future__ import annotations

import pytest

from cerebellum_lab.plugins import Registry


def isolate(monkeypatch: pytest.MonkeyPatch, *registries: Registry, reload: bool = False) -> None:
    """Within the test, ``registries`` change copies of their names (restored afterwards); with ``reload``,
    each reads its shipped modules and entry points again at its next lookup (a faked ``entry_points``)."""
    for registry in registries:
        monkeypatch.setattr(registry, "_entries", dict(registry._entries))
        monkeypatch.setattr(registry, "_providers", dict(registry._providers))
        if reload:
            monkeypatch.setattr(registry, "_loaded", False)
