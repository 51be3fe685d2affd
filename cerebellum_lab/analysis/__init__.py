"""Analysis of recorded runs: paper-style figures (``figures``, ``paper_figures``) and the report, read
from runs on disk. The public names of ``figures`` are re-exported here (one list, kept there)."""

from . import figures
from .figures import *  # noqa: F403

__all__ = list(figures.__all__)
