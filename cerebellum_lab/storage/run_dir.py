"""Files of a run folder: config.yaml (resolved), summary.json, log.mcap, figures.

Writes are atomic (temporary file + rename) and never replace an existing run's results, so a failed
or concurrent run cannot corrupt one that is already on disk.
"""

from __future__ import annotations

import hashlib
import json
import math
import os
import shutil
from pathlib import Path
from typing import Any

from cerebellum_lab.storage.atomic_files import write_npz_atomic, write_text_atomic, write_with_atomic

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


def keep_inputs(run_dir: Path, files: dict[str, Path]) -> dict[str, dict[str, Any]]:
    """Put each input file into ``run_dir`` under its name (a hard link, else an atomic copy) and describe
    it for ``summary.json``'s ``inputs``: its SHA-256, size and where it came from.

    A file already there with the same content is kept (a DM trained into the folder)."""
    described: dict[str, dict[str, Any]] = {}
    for name, source in files.items():
        source = Path(source)
        digest = sha256_of(source)
        target = run_dir / name
        if not (target.is_file() and sha256_of(target) == digest):
            write_with_atomic(target, lambda tmp, src=source: _link_or_copy(src, tmp))
        described[name] = {"sha256": digest, "bytes": source.stat().st_size, "from": str(source)}
    return described


def write_outputs(run_dir: Path, files: dict[str, dict[str, Any]]) -> dict[str, dict[str, Any]]:
    """Write each ``{name: arrays}`` as ``run_dir/name`` (``.npz``, atomic) and describe it for
    ``summary.json``'s ``outputs``: SHA-256 and size."""
    described: dict[str, dict[str, Any]] = {}
    for name, arrays in files.items():
        path = run_dir / name
        write_npz_atomic(path, arrays)
        described[name] = {"sha256": sha256_of(path), "bytes": path.stat().st_size}
    return described


def _link_or_copy(source: Path, target: Path) -> None:
    """Fill the (empty, just created) temporary ``target`` with ``source``'s bytes."""
    try:
        os.unlink(target)
        os.link(source, target)  # no second copy on disk; the cache can be deleted, the link stays
    except OSError:  # another file system, or links not allowed
        shutil.copyfile(source, target)


def sha256_of(path: Path) -> str:
    """The SHA-256 of a file's bytes, read in 1 MB blocks."""
    h = hashlib.sha256()
    with open(path, "rb") as f:
        for block in iter(lambda: f.read(1 << 20), b""):
            h.update(block)
    return h.hexdigest()


def read_summary(run_dir: str | Path) -> dict[str, Any]:
    return json.loads((Path(run_dir) / SUMMARY).read_text(encoding="utf-8"))
