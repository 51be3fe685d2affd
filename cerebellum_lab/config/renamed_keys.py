"""Keys renamed to carry their unit, and the old names that keep working.

A *delay* means two things here: 1-ms network steps on a synapse (``network.projections.X.delay``, NeMo's
and PyNN's word and unit) and 80-ms control periods in the loop. Where the loop's delays meet the
network's, the loop's now say their unit: ``robot.camera.delay_periods``, ``robot.encoder.delay_periods``
and ``controller.delay_periods``. Scripts, sweeps and a user's YAML files say ``robot.camera.delay=4``;
those old names stay in the schemas as aliases, ``null`` unless given.

The new key's YAML value reads the alias first::

    delay_periods: ${renamed_from:delay,0}     # the old key `delay` if given, else 0

so every composition (the commands, a notebook's ``compose``, a sweep) resolves the same number, with
no step that a caller could forget. Giving both names with different values is refused by
:func:`check_renamed_keys`.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

from omegaconf import Container, OmegaConf

from cerebellum_lab.errors import ConfigError

RESOLVER = "renamed_from"
#: new key → its old name, both as config paths.
RENAMED: dict[str, str] = {
    "robot.camera.delay_periods": "robot.camera.delay",
    "robot.encoder.delay_periods": "robot.encoder.delay",
    "controller.delay_periods": "controller.delay",
}


def _renamed_from(old_key: str, default: Any, *, _parent_: Container) -> Any:
    """The old key's value where the user gave it (not null), else ``default``."""
    value = _parent_.get(old_key) if old_key in _parent_ else None
    return default if value is None else value


def register_renamed_keys_resolver() -> None:
    """Make ``${renamed_from:old,default}`` known to OmegaConf (idempotent)."""
    if not OmegaConf.has_resolver(RESOLVER):
        OmegaConf.register_new_resolver(RESOLVER, _renamed_from)


def _get(plain: Mapping[str, Any], path: str) -> Any:
    node: Any = plain
    for part in path.split("."):
        if not isinstance(node, Mapping) or part not in node:
            return None
        node = node[part]
    return node


def given_as(part: Mapping[str, Any], prefix: str, leaf: str) -> str:
    """The name under which the user gave ``part[leaf]`` (``part`` is the config node at ``prefix``): the
    old name where that is set, so that a refusal names what was typed (``robot.camera.delay=-1`` is
    refused as ``robot.camera.delay``, not as ``robot.camera.delay_periods``)."""
    new_key = f"{prefix}.{leaf}"
    old_key = RENAMED.get(new_key)
    if old_key is not None and part.get(old_key.rsplit(".", 1)[1]) is not None:
        return old_key
    return new_key


def check_renamed_keys(plain: Mapping[str, Any]) -> None:
    """Refuse a config that gives a key under both its names with different values."""
    for new_key, old_key in RENAMED.items():
        old, new = _get(plain, old_key), _get(plain, new_key)
        if old is not None and new is not None and old != new:
            raise ConfigError(old_key, old, f"is the old name of {new_key}, which is {new}; give one of the two")
