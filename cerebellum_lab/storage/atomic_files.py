"""Files written whole or not at all: a temporary file in the same folder, then ``os.replace``.

A crash or a kill never leaves half a file, and a reader never sees one. The final file gets the
mode any other file of the user gets (``0666`` less the umask), not ``mkstemp``'s private ``0600``.
"""

from __future__ import annotations

import os
import tempfile
from collections.abc import Callable, Mapping
from pathlib import Path

import numpy as np


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


#: The mode of a new file under the user's umask (read when the process starts).
FILE_MODE = 0o666 & ~_umask()


def _temporary(path: Path, suffix: str) -> str:
    if path.exists() and not path.is_file() or path.is_symlink():  # never replace a device, folder or link
        raise IsADirectoryError(f"{path} exists and is not a regular file; refusing to replace it")
    path.parent.mkdir(parents=True, exist_ok=True)
    handle, temporary = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=suffix)
    os.close(handle)
    os.chmod(temporary, FILE_MODE)
    return temporary


def write_text_atomic(path: Path, text: str) -> None:
    path = Path(path)
    temporary = _temporary(path, ".tmp")
    try:
        with open(temporary, "w", encoding="utf-8") as f:
            f.write(text)
        os.replace(temporary, path)
    finally:
        if os.path.exists(temporary):
            os.unlink(temporary)


def write_npz_atomic(path: Path, arrays: Mapping[str, np.ndarray], compressed: bool = False) -> None:
    """``np.savez`` (or ``savez_compressed``) into place; object arrays are refused (no pickle)."""
    path = Path(path)
    temporary = _temporary(path, ".tmp.npz")
    try:
        for key, value in arrays.items():
            if np.asarray(value).dtype == object:
                raise TypeError(f"{key}: object arrays need pickle; store numbers or strings")
        (np.savez_compressed if compressed else np.savez)(temporary, **arrays)
        os.replace(temporary, path)
    finally:
        if os.path.exists(temporary):
            os.unlink(temporary)


def write_with_atomic(path: Path, write: Callable[[Path], None], suffix: str = ".tmp") -> None:
    """``write(temporary)`` fills a temporary file beside ``path``, which then replaces ``path`` whole.

    For writers that want a file name rather than a stream (HDF5 libraries open the file themselves).
    If ``write`` raises, the temporary file is removed and ``path`` is left as it was.
    """
    path = Path(path)
    temporary = _temporary(path, suffix)
    try:
        write(Path(temporary))
        os.chmod(temporary, FILE_MODE)  # a library may have re-created the file with its own mode
        os.replace(temporary, path)
    finally:
        if os.path.exists(temporary):
            os.unlink(temporary)
