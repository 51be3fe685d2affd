"""Hydra search-path plugin of cerebellum-lab: a user's ``--config-dir`` before the shipped configs.

It only acts when a cerebellum-lab command has set ``CEREBELLUM_LAB_CONFIG_DIR``
(``cerebellum_lab.paths``), so other Hydra apps in the same environment are untouched.
"""

from __future__ import annotations

from hydra.core.config_search_path import ConfigSearchPath, SearchPathQuery
from hydra.plugins.search_path_plugin import SearchPathPlugin

from cerebellum_lab.paths import PROVIDER, user_config_dir


class UserConfigDirFirst(SearchPathPlugin):
    """Prepends the user's folder before the app's own config path (provider ``main``)."""

    def manipulate_search_path(self, search_path: ConfigSearchPath) -> None:
        folder = user_config_dir()
        if folder is not None:
            search_path.prepend(provider=PROVIDER, path=f"file://{folder}", anchor=SearchPathQuery(provider="main"))
