"""Hydra search-path plugin of cerebellum-lab: a user's ``--config-dir`` before the shipped configs, and
the user's presets folder after them.

The ``--config-dir`` entry is only added when a cerebellum-lab command has set
``CEREBELLUM_LAB_CONFIG_DIR`` (``cerebellum_lab.paths``), and the presets folder only in a search path
that holds the shipped configs, so other Hydra apps in the same environment are untouched.
"""

from __future__ import annotations

from hydra.core.config_search_path import ConfigSearchPath, SearchPathQuery
from hydra.plugins.search_path_plugin import SearchPathPlugin

from cerebellum_lab.paths import (
    CONFIG_DIR,
    CONFIG_SEARCH_PATH,
    PROVIDER,
    USER_PRESETS_PROVIDER,
    user_config_dir,
    user_presets_dir,
)


class UserConfigDirFirst(SearchPathPlugin):
    """Prepends the user's folder before the app's own config path (provider ``main``); appends the user's
    presets folder (a tuning study's ``controller/cb/tuned.yaml``) at the end, below the shipped configs,
    so that a preset a run wrote adds an entry but never replaces a shipped file."""

    def manipulate_search_path(self, search_path: ConfigSearchPath) -> None:
        folder = user_config_dir()
        if folder is not None:
            search_path.prepend(provider=PROVIDER, path=f"file://{folder}", anchor=SearchPathQuery(provider="main"))
        presets = user_presets_dir()
        shipped = {CONFIG_SEARCH_PATH, f"file://{CONFIG_DIR}", str(CONFIG_DIR)}
        if presets.is_dir() and any(element.path in shipped for element in search_path.get_path()):
            search_path.append(provider=USER_PRESETS_PROVIDER, path=f"file://{presets}")
