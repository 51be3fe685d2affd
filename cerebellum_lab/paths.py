"""Where the project's files are: the repository's configs/ and runs/ folders."""

from __future__ import annotations

from pathlib import Path

#: The repository root (the package is installed editable from it).
REPO_ROOT = Path(__file__).resolve().parents[1]
#: Hydra's config path: configs/ at the top of the repository.
CONFIG_DIR = REPO_ROOT / "configs"
