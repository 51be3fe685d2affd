"""Keys renamed to carry their unit, and the old names that keep working.

A *delay* means two things here: 1-ms network steps on a synapse (``network.projections.X.delay``, NeMo's
and PyNN's word and unit) and 80-ms control periods in the loop. Where the loop's delays meet the
network's, the loop's now say their unit: ``robot.camera.delay_periods``, ``robot.encoder.delay_periods``
and ``controller.delay_periods``. Scripts, sweeps and a user's YAML files say ``robot.camera.delay=4``;
those old names stay in the schemas as aliases, ``null`` unless given.

The new key's YAML value reads the alias first::

    delay_periods: ${renamed_from:delay,0}     # the old key `delay` if given, else 0

so every composition (the commands, a notebook's ``compose``, a YAML file that sets the old key)
resolves the same number, with no step that a caller could forget. Giving both names with different
values is refused by :func:`check_renamed_keys`.

On the command line the commands also rename the overrides themselves (:func:`renamed_overrides`)
before Hydra parses them: an experiment file that sweeps ``robot.camera.delay_periods`` is then
replaced by the user's ``robot.camera.delay=0,3``, as a sweep of the same key would be, instead of
Hydra taking the product of two keys.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

from omegaconf import Container, OmegaConf
from omegaconf.errors import MissingMandatoryValue

from cerebellum_lab.errors import ConfigError

RESOLVER = "renamed_from"
#: new key → its old name, both as config paths.
RENAMED: dict[str, str] = {
    "robot.camera.delay_periods": "robot.camera.delay",
    "robot.encoder.delay_periods": "robot.encoder.delay",
    "controller.delay_periods": "controller.delay",
}


def _renamed_from(old_key: str, *default: Any, _parent_: Container) -> Any:
    """The old key's value where the user gave it (not null), else ``default``; with no default (the schema's
    ``${renamed_from:delay}``, which a user's own file extending it inherits) the value is missing."""
    value = _parent_.get(old_key) if old_key in _parent_ else None
    if value is not None:
        return value
    if default:
        return default[0]
    raise MissingMandatoryValue(f"missing: set it, or its old name {old_key!r}")


_PREFIXES = ("++", "+", "~")


def renamed_overrides(overrides: list[str]) -> list[str]:
    """``overrides`` with every old key spelt as its new name (``robot.camera.delay=3`` →
    ``robot.camera.delay_periods=3``); flags and other overrides unchanged. A key given under both names
    is refused, naming the old one."""
    old_to_new = {old: new for new, old in RENAMED.items()}
    renamed, given = [], {}
    for item in overrides:
        if item.startswith("-") or "=" not in item and not item.startswith("~"):
            renamed.append(item)
            continue
        key, sep, value = item.partition("=")
        prefix = next((p for p in _PREFIXES if key.startswith(p)), "")
        bare = key[len(prefix):]
        new = old_to_new.get(bare, bare)
        if new in given and given[new] != bare:
            old = bare if bare != new else given[new]
            raise ConfigError(old, f"is the old name of {new}, which is given too; give one of the two")
        given[new] = bare
        renamed.append(f"{prefix}{new}{sep}{value}")
    return renamed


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
        if old is not None and new not in (None, "???") and old != new:
            raise ConfigError(old_key, old, f"is the old name of {new_key}, which is {new}; give one of the two")
