"""Files of a run folder: config.yaml (resolved), summary.json, log.mcap, figures.

Writes are atomic (temporary file + rename) and never replace an existing run's results, so a failed
or concurrent run cannot corrupt one that is already on disk.
"""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Any

from cerebellum_lab.storage.atomic_files import write_npz_atomic, write_text_atomic

__all__ = ["write_npz_atomic", "write_text_atomic", "claim", "write_summary", "read_summary"]

SUMMARY = "summary.json"
CONFIG = "config.yaml"
LOG = "log.mcap"


class RunDirInUseError(RuntimeError):
    pass


def _clean(obj: Any) -> Any:
    """JSON-safe copy: NaN/inf become null (NaN is not JSON)."""
    if isinstance(obj, float):
        return obj if math.isfinite(obj) else None
    if isinstance(obj, dict):
        return {str(k): _clean(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_clean(v) for v in obj]
    return obj


def claim(run_dir: Path) -> None:
    """Refuse a folder that already holds a run's results (two runs started in the same instant)."""
    for name in (SUMMARY, LOG):
        if (run_dir / name).exists():
            raise RunDirInUseError(f"{run_dir / name} already exists; refusing to overwrite another run")


def write_summary(run_dir: Path, summary: dict[str, Any]) -> Path:
    """``summary.json``, with the run's ``provenance`` (package, git commit, versions, machine, command)."""
    from cerebellum_lab.storage.provenance import provenance

    path = run_dir / SUMMARY
    write_text_atomic(path, json.dumps(_clean({**summary, "provenance": provenance()}), indent=2) + "\n")
    return path


def read_summary(run_dir: str | Path) -> dict[str, Any]:
    return json.loads((Path(run_dir) / SUMMARY).read_text(encoding="utf-8"))
