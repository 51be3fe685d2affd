"""Load a network spec from a YAML file of ``configs/network/`` without going through a Hydra app.

Notebooks, tests and the controllers use this; Hydra apps compose the same files through the config
group ``network`` and pass the node to :func:`~cerebellum_lab.network.spec.network_spec_from_config`.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import yaml

from cerebellum_lab.network.spec import NetworkSpec, SpecError, network_spec_from_config
from cerebellum_lab.paths import CONFIG_DIR
from cerebellum_lab.storage.file_checks import yaml_error_line
from cerebellum_lab.typed_config import parse_scalar


def network_config_path(name_or_path: str | Path) -> Path:
    """``cerebellum`` → configs/network/cerebellum.yaml; a path to a YAML file is taken as it is."""
    path = Path(name_or_path)
    if path.suffix in (".yaml", ".yml"):
        return path
    return CONFIG_DIR / "network" / f"{name_or_path}.yaml"


class _UniqueKeyLoader(yaml.SafeLoader):
    """PyYAML's safe loader (no Python tags) that refuses a key given twice in one mapping."""


def _construct_unique_mapping(loader: yaml.SafeLoader, node: yaml.MappingNode, deep: bool = False) -> dict:
    seen = set()
    for key_node, _ in node.value:
        key = loader.construct_object(key_node, deep=deep)
        if key in seen:
            raise yaml.constructor.ConstructorError("while constructing a mapping", node.start_mark,
                                                    f"found duplicate key {key!r}", key_node.start_mark)
        seen.add(key)
    return loader.construct_mapping(node, deep=deep)


_UniqueKeyLoader.add_constructor(yaml.resolver.BaseResolver.DEFAULT_MAPPING_TAG, _construct_unique_mapping)


def _apply_override(config: dict, override: str) -> None:
    """``populations.PC.bias=-80``: set one dotted key (created if missing) to a value read as Hydra reads it."""
    dotted, sep, text = override.partition("=")
    if not sep or not dotted:
        raise SpecError("network", f"override {override!r} is not key=value")
    *parents, leaf = dotted.split(".")
    node = config
    for name in parents:
        child = node.setdefault(name, {})
        if not isinstance(child, dict):
            raise SpecError(f"network.{dotted}", f"{name} is not a mapping")
        node = child
    node[leaf] = parse_scalar(text)


def load_network_spec(name_or_path: str | Path, overrides: Sequence[str] = ()) -> NetworkSpec:
    """Read a network YAML, apply dotlist ``overrides`` (``populations.PC.bias=-80``), validate it."""
    path = network_config_path(name_or_path)
    if not path.is_file():
        known = sorted(p.stem for p in (CONFIG_DIR / "network").glob("*.yaml"))
        raise SpecError("network", f"no network config {str(name_or_path)!r}; known networks are {known}")
    try:
        with open(path, encoding="utf-8") as f:
            config = yaml.load(f, Loader=_UniqueKeyLoader)  # noqa: S506 - a safe loader
    except yaml.YAMLError as error:  # syntax, a duplicate key, a !!python tag: one line with the place
        raise SpecError("network", yaml_error_line(error, path)) from None
    if not isinstance(config, dict):
        raise SpecError("network", f"{path}: expected a mapping describing a network")
    for override in overrides:
        _apply_override(config, override)
    return network_spec_from_config(config)
