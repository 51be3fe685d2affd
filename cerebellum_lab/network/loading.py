"""Load a network spec from a YAML file of ``configs/network/`` without going through a Hydra app.

Notebooks, tests and the controllers use this; Hydra apps compose the same files through the config
group ``network`` and pass the node to :func:`~cerebellum_lab.network.spec.network_spec_from_config`.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import yaml
from omegaconf import OmegaConf
from omegaconf.errors import OmegaConfBaseException

from cerebellum_lab.network.spec import NetworkSpec, SpecError, network_spec_from_config
from cerebellum_lab.paths import CONFIG_DIR


def network_config_path(name_or_path: str | Path) -> Path:
    """``cerebellum`` → configs/network/cerebellum.yaml; a path to a YAML file is taken as it is."""
    path = Path(name_or_path)
    if path.suffix in (".yaml", ".yml"):
        return path
    return CONFIG_DIR / "network" / f"{name_or_path}.yaml"


def load_network_spec(name_or_path: str | Path, overrides: Sequence[str] = ()) -> NetworkSpec:
    """Read a network YAML, apply dotlist ``overrides`` (``populations.PC.bias=-80``), validate it."""
    path = network_config_path(name_or_path)
    if not path.is_file():
        known = sorted(p.stem for p in (CONFIG_DIR / "network").glob("*.yaml"))
        raise SpecError("network", f"no network config {str(name_or_path)!r}; known networks are {known}")
    try:
        config = OmegaConf.load(path)
        if overrides:
            config = OmegaConf.merge(config, OmegaConf.from_dotlist(list(overrides)))
    except OmegaConfBaseException as error:
        raise SpecError("network", f"cannot read {path}: {str(error).splitlines()[0]}") from None
    except yaml.YAMLError as error:  # syntax, a duplicate key, a !!python tag: one line with the place
        mark = getattr(error, "problem_mark", None)
        where = f"{path}:{mark.line + 1}:{mark.column + 1}" if mark is not None else str(path)
        problem = getattr(error, "problem", None) or str(error).splitlines()[0]
        raise SpecError("network", f"{where}: invalid YAML ({problem})") from None
    return network_spec_from_config(config)
