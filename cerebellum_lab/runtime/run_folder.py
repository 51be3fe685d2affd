"""Run folders that are never reused: claimed atomically before any work, removed again if refused.

A run's folder is created with ``os.mkdir`` — atomic on every file system the project targets — so
two runs started in the same instant (two processes, two machines on a shared disk) can never share
one: the second finds the name taken and takes the next free one (``<name>-1``, ``<name>-2``, …).
An explicit ``hydra.run.dir`` is used as given if it does not exist yet (or is an empty folder) and
refused if it holds anything. Writability is proved by writing and removing a probe file, which also
holds for root, for whom ``os.access`` always says yes.
"""

from __future__ import annotations

import errno
import os
import shutil
import tempfile
from pathlib import Path
from typing import Any

from cerebellum_lab.errors import ConfigError

#: Files a refused job may leave that are not results (Hydra's bookkeeping, logs, the resolved config).
_NOT_RESULTS = (".hydra", "multirun.yaml", "config.yaml")

#: Folder claimed in this process → the topmost folder the claim had to create (removed on refusal).
_CREATED: dict[Path, Path] = {}


def holds_results(folder: Path) -> bool:
    """Whether ``folder`` (or a job folder in it) holds anything but Hydra's bookkeeping, logs and the
    resolved config."""
    for entry in folder.iterdir():
        if entry.name in _NOT_RESULTS or (entry.suffix == ".log" and entry.is_file()):
            continue
        if entry.is_dir() and not entry.is_symlink():
            if holds_results(entry):
                return True
            continue
        return True
    return False


def remove_unfinished(folder: Path | None) -> None:
    """Undo the run folder of a refused job, unless it holds a result (then it is left as it is).

    A folder this process claimed goes with the parents the claim created; a sweep's job folder
    goes; a folder the user made beforehand stays, emptied of what the refused job put there.
    """
    if folder is None or not folder.is_dir() or holds_results(folder):
        return
    folder = folder.resolve()
    if folder in _CREATED or (folder.parent / "multirun.yaml").is_file():
        remove_tree(folder)
        return
    for entry in folder.iterdir():
        shutil.rmtree(entry, ignore_errors=True) if entry.is_dir() else entry.unlink(missing_ok=True)


def remove_tree(folder: Path) -> None:
    """Remove ``folder`` and, if this process created them for it, its now empty parents."""
    folder = folder.resolve()
    shutil.rmtree(folder, ignore_errors=True)
    top = _CREATED.pop(folder, None)
    if top is None:
        return
    parent = folder.parent
    while top in (parent, *parent.parents) and parent.is_dir() and not any(parent.iterdir()):
        parent.rmdir()
        if parent == top:
            break
        parent = parent.parent


def _describe(error: OSError) -> str:
    if error.errno in (errno.EACCES, errno.EPERM, errno.EROFS):
        return "cannot write there (permission denied or read-only)"
    if error.errno == errno.ENOTDIR:
        return "a part of the path is a file, not a folder"
    if error.errno == errno.ENOSPC:
        return "no space left on the device"
    return error.strerror or str(error)


def _missing_parents(path: Path) -> list[Path]:
    missing = []
    for p in (path, *path.parents):
        if p.exists():
            if not p.is_dir():
                raise NotADirectoryError(errno.ENOTDIR, "not a folder", str(p))
            break
        missing.append(p)
    return missing


def _probe_writable(folder: Path) -> None:
    probe = folder / ".cerebellum_lab_write_probe"
    with open(probe, "w", encoding="utf-8") as f:
        f.write("probe")
    probe.unlink()


def _mark_claimed(folder: Path, key: str, subdir: str | None) -> None:
    """Claim an explicit folder atomically: two runs started into the same empty folder at once both find it
    empty, but only one can make its Hydra output folder (``hydra.output_subdir``, ``.hydra`` by default;
    ``os.mkdir``); the other is refused before Hydra writes its config there. Hydra then writes into the
    folder that the claim made. With ``hydra.output_subdir=null`` Hydra writes none, and the claim makes
    none either (a folder nothing would fill)."""
    if key != "hydra.run.dir" or not subdir:
        return
    try:
        os.mkdir(folder / subdir)
    except FileExistsError:
        raise ConfigError(key, str(folder), "was taken by another run just now; give a new folder") from None


def claim_run_folder(path: str | Path, key: str = "hydra.run.dir", explicit: bool = False,
                     subdir: str | None = ".hydra") -> Path:
    """Create a fresh, writable run folder at ``path`` (or the next free ``path-<n>``) and return it.

    ``explicit``: the user named the folder, so it is used as given or refused, never renamed; it is claimed
    by making Hydra's ``subdir`` in it (``hydra.output_subdir``).
    Raises ConfigError (naming ``key``) when the folder cannot be made or written.
    """
    path = Path(path).expanduser().absolute()
    missing: list[Path] = []
    try:
        missing = _missing_parents(path.parent)
        if explicit and path.exists():
            if not path.is_dir():
                raise ConfigError(key, str(path), "is a file; give a folder that does not exist yet")
            if any(path.iterdir()):
                raise ConfigError(key, str(path), "already holds files (an earlier run?); a run folder is never "
                                  "reused: give a new folder")
            _probe_writable(path)
            _mark_claimed(path, key, subdir)
            return path
        path.parent.mkdir(parents=True, exist_ok=True)
        candidate, n = path, 0
        while True:
            try:
                os.mkdir(candidate)
                break
            except FileExistsError:
                if explicit:
                    raise ConfigError(key, str(path), "was taken by another run just now; give a new folder") from None
                n += 1
                candidate = path.with_name(f"{path.name}-{n}")
        try:
            _probe_writable(candidate)
        except OSError:
            candidate.rmdir()
            raise
        if explicit:
            _mark_claimed(candidate, key, subdir)
    except OSError as error:
        for made in missing:  # the parents this claim created, deepest first
            try:
                made.rmdir()
            except OSError:
                break
        raise ConfigError(key, str(path), _describe(error)) from None
    top = missing[-1] if missing else candidate
    _CREATED[candidate.resolve()] = top.resolve() if top.exists() else candidate.resolve()
    return candidate


def check_output_folder_free(path: str | Path, key: str = "--out") -> None:
    """An explicit run folder to claim later: it must not hold files, nor lie under a file (creates nothing)."""
    path = Path(path).expanduser().absolute()
    if path.exists() and (not path.is_dir() or any(path.iterdir())):
        raise ConfigError(key, str(path), "already holds files (or is a file); a run folder is never reused")
    try:
        missing = _missing_parents(path)
        # the nearest folder that exists must take a new folder, as the claim will make one there (a probe
        # folder, made and removed at once: permissions, a read-only or full filesystem, /proc)
        existing = missing[-1].parent if missing else path
        Path(tempfile.mkdtemp(prefix=".cerebellum_lab_probe_", dir=existing)).rmdir()
    except OSError as error:
        raise ConfigError(key, str(path), _describe(error)) from None


def check_output_folder(path: str | Path, key: str) -> Path:
    """An output folder (``--out``) that exists or can be made, and can be written; checked before any work."""
    path = Path(path).expanduser().absolute()
    if path.exists() and not path.is_dir():
        raise ConfigError(key, str(path), "is a file; give a folder")
    try:
        _missing_parents(path)
        path.mkdir(parents=True, exist_ok=True)
        _probe_writable(path)
    except OSError as error:
        raise ConfigError(key, str(path), _describe(error)) from None
    return path


def check_folder_usable(path: Any, key: str) -> None:
    """A folder the job will create or write later (a cache): it must be a folder, or creatable, and
    writable — checked now without creating anything (a probe file in the nearest existing folder)."""
    if not isinstance(path, str) or not path.strip():
        raise ConfigError(key, path, "must be a folder path")
    target = Path(path).expanduser().absolute()
    existing = next(p for p in (target, *target.parents) if p.exists())
    if not existing.is_dir():
        raise ConfigError(key, path, f"{existing} is a file, not a folder")
    probe = existing / f".cerebellum_lab_probe_{os.getpid()}"
    try:
        probe.write_text("probe")
        probe.unlink()
    except OSError as error:
        raise ConfigError(key, path, f"cannot write in {existing} ({error.strerror})") from None
