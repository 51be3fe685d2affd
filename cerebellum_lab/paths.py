"""Where the project's configs are: package data, so that an installed wheel and an editable checkout
find the same files, and a user's ``--config-dir``, which comes first.

Hydra's own ``--config-dir`` adds the folder after the app's config path, so a file there that the app
also ships (``task/radial.yaml``) would lose to the shipped one; a user's folder is meant to win, as a
user's config does in every tool of this kind.  Hydra's way to change the search path is a
``SearchPathPlugin`` (``hydra_plugins/cerebellum_lab_search_path``), which Hydra runs whenever it builds a
search path: for the app, for the compose API (the preflight, notebooks) and in a launcher's workers.
The command tells it the folder through one environment variable, which child processes inherit.

The same plugin adds, after the shipped configs, the user's presets folder (:func:`user_presets_dir`),
where a tuning study writes the preset of its best values, so that ``controller/cb=tuned`` finds it from
any working directory and whether the package is installed editable or into a read-only site-packages.
"""

from __future__ import annotations

import os
from pathlib import Path

#: The configs as a Python package: Hydra's search path entry is ``pkg://`` + this.
CONFIG_PACKAGE = "cerebellum_lab.configs"
#: Hydra's ``config_path`` for the apps (``@hydra.main``).
CONFIG_SEARCH_PATH = f"pkg://{CONFIG_PACKAGE}"
#: The same folder on disk (a wheel installs it unzipped), for listing group entries and for the compose API.
CONFIG_DIR = Path(__file__).resolve().parent / "configs"
#: Files for the user to open, shipped in the wheel too: ``foxglove/cerebellum_lab.json`` (the Foxglove layout)
#: and ``notebooks/paper_figures.ipynb`` (a checkout's top-level foxglove/ and notebooks/ link here).
SHARE_DIR = Path(__file__).resolve().parent / "share"
#: The source checkout's root; only meaningful when running from a clone (tests, benchmarks).
REPO_ROOT = Path(__file__).resolve().parents[1]

#: The folder the plugin puts first; set by :func:`use_user_config_dir`.
USER_CONFIG_DIR_ENV = "CEREBELLUM_LAB_CONFIG_DIR"
#: The provider name the entry has in ``--info searchpath``.
PROVIDER = "cerebellum-lab --config-dir"


#: The scheme of a path in the user's presets folder (``hydra.sweeper.preset.path: user://controller/cb/tuned.yaml``).
USER_PRESETS_SCHEME = "user://"
#: The provider name the user's presets folder has in ``--info searchpath``.
USER_PRESETS_PROVIDER = "cerebellum-lab user presets"


def user_presets_dir() -> Path:
    """The per-user folder of config presets that runs write (a tuning study's ``controller/cb/tuned.yaml``):
    ``$XDG_CONFIG_HOME/cerebellum-lab``, by default ``~/.config/cerebellum-lab``.

    Not the installed package, which may be read-only (site-packages) and is replaced by a reinstall; not
    the working directory, so the preset is found from wherever the comparison runs, and on a cluster's
    nodes that share the home folder. The search-path plugin puts it after the shipped configs (when it
    exists), so its presets add group entries (``controller/cb=tuned``) but cannot shadow a shipped file;
    a ``--config-dir`` still comes first. As the XDG specification says, a relative $XDG_CONFIG_HOME is
    ignored."""
    base = os.environ.get("XDG_CONFIG_HOME", "")
    root = Path(base) if base and Path(base).is_absolute() else Path.home() / ".config"
    return root / "cerebellum-lab"


def use_user_config_dir(folder: str | Path | None) -> None:
    """Put ``folder`` first in every search path this process (and its children) builds; None: none."""
    if folder is None:
        os.environ.pop(USER_CONFIG_DIR_ENV, None)
    else:
        os.environ[USER_CONFIG_DIR_ENV] = str(Path(folder).absolute())


def user_config_dir() -> Path | None:
    """The folder :func:`use_user_config_dir` set, or None."""
    value = os.environ.get(USER_CONFIG_DIR_ENV)
    return Path(value) if value else None
