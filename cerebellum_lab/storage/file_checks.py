"""Readers that check what they read: format, version, keys, dtypes and shapes, in one line per fault.

A file a user points at may be anything: a ``.npy`` named ``.npz``, a truncated download, an array of
the wrong shape, another program's archive. Each reader here refuses such a file with a
:class:`~cerebellum_lab.errors.FileFormatError` that names the file and what is wrong with it, before
anything is built from it — and never unpickles (``allow_pickle=False``).
"""

from __future__ import annotations

import json
import zipfile
from collections.abc import Callable, Collection, Mapping
from pathlib import Path
from typing import Any

import numpy as np

from cerebellum_lab.errors import FileFormatError

#: ``{key: (dtype kinds, ndim)}``: kinds as numpy's ``dtype.kind`` letters (``"f"`` float, ``"iu"``
#: integer, ``"U"`` text, ``"b"`` bool); ndim ``None`` for any.
ArraySchema = Mapping[str, tuple[str, int | None]]


def read_npz(path: str | Path, schema: ArraySchema, *, max_bytes: float | None = None,
             only: Collection[str] | Callable[[str], bool] | None = None) -> dict[str, np.ndarray]:
    """The arrays of the ``.npz`` at ``path``, each checked against ``schema`` (extra keys are kept).

    ``max_bytes`` refuses an archive whose arrays would unpack to more than that (a crafted header).
    ``only`` (names, or a test of a name) reads just those arrays and the schema's: an unused array,
    however big, is never unpacked.
    """
    def wanted(name: str) -> bool:
        if only is None or name in schema:
            return True
        return only(name) if callable(only) else name in only

    path = Path(path)
    if not path.is_file():
        raise FileFormatError(path, "no such file")
    if not zipfile.is_zipfile(path):
        raise FileFormatError(path, "not an .npz archive (not a zip file; a .npy or a truncated file?)")
    try:
        with np.load(path, allow_pickle=False) as data:
            if not isinstance(data, np.lib.npyio.NpzFile):
                raise FileFormatError(path, "not an .npz archive")
            _check_members(path, max_bytes, wanted)
            missing = sorted(set(schema) - set(data.files))
            if missing:
                raise FileFormatError(path, f"lacks the arrays {missing} (it has {sorted(data.files)})")
            arrays = {key: data[key] for key in data.files if wanted(key)}
    except FileFormatError:
        raise
    except (OSError, ValueError, EOFError, zipfile.BadZipFile, KeyError) as error:
        raise FileFormatError(path, f"cannot be read as an .npz archive ({type(error).__name__}: "
                              f"{str(error).splitlines()[0] if str(error) else ''})") from None
    for key, (kinds, ndim) in schema.items():
        array = arrays[key]
        if array.dtype.kind not in kinds:
            raise FileFormatError(path, f"array {key!r} has dtype {array.dtype}; expected kind {kinds!r}")
        if ndim is not None and array.ndim != ndim:
            raise FileFormatError(path, f"array {key!r} has shape {array.shape}; expected {ndim} dimension(s)")
    return arrays


def _check_members(path: Path, max_bytes: float | None, wanted: Callable[[str], bool]) -> None:
    """Each member's .npy header, read before its data: no object arrays (pickle), no more bytes than
    ``max_bytes`` in all, and no header that declares more data than the member holds (a crafted or
    truncated archive would otherwise make numpy allocate what the header says)."""
    total = 0
    with zipfile.ZipFile(path) as archive:
        for info in archive.infolist():
            if not wanted(info.filename.removesuffix(".npy")):
                continue
            with archive.open(info) as member:
                version = np.lib.format.read_magic(member)
                read_header = (np.lib.format.read_array_header_1_0 if version == (1, 0)
                               else np.lib.format.read_array_header_2_0)
                shape, _, dtype = read_header(member)
                header_bytes = member.tell()
            name = info.filename.removesuffix(".npy")
            if dtype.hasobject:
                raise FileFormatError(path, f"array {name!r} holds Python objects (it would need pickle)")
            declared = int(np.prod(shape, dtype=np.float64)) * dtype.itemsize
            if declared > info.file_size - header_bytes:
                raise FileFormatError(path, f"array {name!r} declares {declared} bytes but holds "
                                      f"{info.file_size - header_bytes} (a damaged or crafted archive)")
            total += declared
            if max_bytes is not None and total > max_bytes:
                raise FileFormatError(path, f"unpacks to more than {max_bytes / 1e9:.3g} GB")


def require_shape(path: str | Path, arrays: Mapping[str, np.ndarray], key: str, shape: tuple[int, ...]) -> None:
    if arrays[key].shape != tuple(shape):
        raise FileFormatError(path, f"array {key!r} has shape {arrays[key].shape}; this config needs {tuple(shape)}")


def json_text(path: str | Path, arrays: Mapping[str, np.ndarray], key: str) -> Any:
    """A JSON document stored as a 0-d text array (a checkpoint's ``meta``)."""
    try:
        return json.loads(str(arrays[key]))
    except (json.JSONDecodeError, KeyError, RecursionError) as error:
        raise FileFormatError(path, f"array {key!r} is not valid JSON ({error})") from None


def read_json(path: str | Path, what: str = "JSON file") -> Any:
    path = Path(path)
    try:
        return json.loads(path.read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise FileFormatError(path, "no such file") from None
    except (OSError, UnicodeDecodeError, json.JSONDecodeError, RecursionError) as error:
        raise FileFormatError(path, f"not a readable {what} ({type(error).__name__}: {str(error)[:200]})") from None


def inside(folder: str | Path, relative: Any, key: str) -> Path:
    """``folder / relative``, refused unless it stays inside ``folder`` (a path read from a file)."""
    folder = Path(folder).resolve()
    if not isinstance(relative, str) or not relative:
        raise FileFormatError(folder, f"{key} is {relative!r}; expected a path inside the folder")
    target = (folder / relative).resolve()
    if target != folder and folder not in target.parents:
        raise FileFormatError(folder, f"{key} = {relative!r} points outside the run folder")
    return target


def yaml_error_line(error: Any, name: Any = None) -> str:
    """``file:line:column: invalid YAML (problem)`` for a PyYAML error, which prints a multi-line context.

    ``name`` replaces the file name PyYAML knows (``<file>`` when it read a stream)."""
    mark = getattr(error, "problem_mark", None) or getattr(error, "context_mark", None)
    problem = getattr(error, "problem", None) or str(error).splitlines()[0]
    context = getattr(error, "context", None)
    where_file = name if name is not None else (mark.name if mark is not None else "YAML")
    where = f"{where_file}:{mark.line + 1}:{mark.column + 1}" if mark is not None else str(where_file)
    text = f"{context} {problem}" if context and "duplicate" in str(problem) else str(problem)
    return f"{where}: invalid YAML ({text.strip()})"
