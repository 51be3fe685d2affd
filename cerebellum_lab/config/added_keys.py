"""``+key=value`` refused for a key the config does not have: a typo that Hydra would add silently.

Used by the preflight of every Hydra app and by the jobs that compose configs themselves (the paper suite, the
DM's learning curves), so it lives with the configs, not with the command line.
"""

from __future__ import annotations

from collections.abc import Sequence

from hydra import compose
from hydra.core.global_hydra import GlobalHydra
from hydra.core.override_parser.overrides_parser import OverridesParser
from omegaconf import DictConfig, OmegaConf

from cerebellum_lab.errors import ConfigError


def _is_group(key: str) -> bool:
    """Whether ``key`` names a config group (``controller``, ``hydra.launcher``), not a value."""
    return bool(GlobalHydra.instance().config_loader().get_group_options(key.replace(".", "/")))


def check_added_keys(config_name: str, job: list[str], parser: OverridesParser | None = None,
                     open_mappings: Sequence[str] = ()) -> None:
    """Refuse ``+key=value`` for a key the config does not have, unless its parent is a table of entries
    (``network.populations``: a new population is a new entry; ``task``: a new key is a typo) or one of
    ``open_mappings`` (mappings whose keys the job checks itself, e.g. ``paper.held_out``)."""
    parser = parser or OverridesParser.create(config_loader=GlobalHydra.instance().config_loader())
    parsed = parser.parse_overrides(job)
    adds = [o for o in parsed if (o.is_add() or o.is_force_add()) and not o.key_or_group.startswith("hydra")
            and not _is_group(o.key_or_group)]
    if not adds:
        return
    base = compose(config_name, [o.input_line for o in parsed if o not in adds and not o.is_delete()])
    for override in adds:
        key = override.key_or_group
        if OmegaConf.select(base, key, default=_ABSENT) is not _ABSENT:
            continue
        parent_key, _, leaf = key.rpartition(".")
        if parent_key in open_mappings:
            continue
        parent = OmegaConf.select(base, parent_key) if parent_key else base
        if isinstance(parent, DictConfig) and len(parent) and all(
                isinstance(parent._get_node(k), DictConfig) for k in parent):
            continue  # a table of named entries: adding one is allowed (the entry is checked by its schema)
        known = sorted(str(k) for k in parent) if isinstance(parent, DictConfig) else []
        where = parent_key or "the config"
        allowed = f"unknown key; {where} has: {', '.join(known)}" if known else f"unknown key; {where} has no keys"
        raise ConfigError(key, override.get_value_element_as_str(), allowed)


_ABSENT = object()
