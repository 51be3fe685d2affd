"""The project's exception for bad input, free of any framework.

Every error that a user's input causes (a config value, a file, an argument) is a :class:`BadInputError`;
its ``str()`` is the one line the command line prints.  The entry points (``cerebellum_lab.guards``)
turn a ``BadInputError`` into that line on stderr and exit code 2; anything else is a bug and keeps its
traceback.  This module imports neither Hydra nor OmegaConf, so the core packages (network, robot,
control) can raise these errors and stay usable from a notebook or another framework.
"""

from __future__ import annotations

from typing import Any

#: Exit code for bad input (argparse's convention).
BAD_INPUT_EXIT_CODE = 2


class BadInputError(ValueError):
    """Input that the project refuses; ``str(err)`` is one line naming what is wrong and what is allowed."""


class ConfigError(BadInputError):
    """A config value that is not allowed; ``str(err)`` is the one line shown to the user.

    ``ConfigError(key, value, allowed)`` reads ``<key>=<value>: <what is allowed>``;
    ``ConfigError(key, problem)`` reads ``<key>: <problem>``.
    """

    def __init__(self, key: str, *detail: Any):
        if len(detail) == 2:
            self.value, self.allowed = detail
            text = f"{key}={format_value(self.value)}: {self.allowed}"
        elif len(detail) == 1:
            self.value, self.allowed = None, str(detail[0])
            text = f"{key}: {self.allowed}"
        else:
            raise TypeError("ConfigError(key, problem) or ConfigError(key, value, allowed)")
        super().__init__(text)
        self.key = key
        self._detail = detail

    def __reduce__(self):  # rebuilt from its arguments, so it survives a trip through a process pool
        return (type(self), (self.key, *self._detail))


class FileFormatError(BadInputError):
    """A file that is not what it should be (format, version, keys, dtypes, shapes); names the file."""

    def __init__(self, path: Any, problem: str):
        super().__init__(f"{path}: {problem}")
        self.path, self.problem = path, problem

    def __reduce__(self):
        return (type(self), (self.path, self.problem))


class ResourceError(BadInputError):
    """A config whose estimated memory or time does not fit the limits; names the key to raise."""


#: The most list items and characters an error line echoes of a value: a list of 10⁸ seeds or a value of
#: 500 MB must still give one readable line, not the value itself.
ECHO_ITEMS = 8
ECHO_CHARS = 200


#: How deep a nested list is echoed (a YAML alias can make a list that holds itself).
ECHO_DEPTH = 6


def format_value(value: Any, _depth: int = 0) -> str:
    """A config value as the user typed it (lists in brackets, floats without trailing zeros), shortened to
    its first and last items (and its length) when it is long, and to ``[…]`` below :data:`ECHO_DEPTH`."""
    if isinstance(value, (list, tuple)) or (hasattr(value, "tolist") and hasattr(value, "ndim") and value.ndim):
        if _depth >= ECHO_DEPTH:
            return "[…]"
        size = len(value)
        if size > ECHO_ITEMS:  # sliced, not copied: a value of 10⁸ items is not listed to print 8
            head = ", ".join(format_value(x, _depth + 1) for x in value[: ECHO_ITEMS - 2])
            tail = ", ".join(format_value(x, _depth + 1) for x in value[-2:])
            return _clip(f"[{head}, …, {tail}] ({size} items)")
        return _clip("[" + ", ".join(format_value(x, _depth + 1) for x in value) + "]")
    if isinstance(value, float):
        return f"{value:g}"
    return _clip(str(value))


def escaped(text: str) -> str:
    """``text`` with its control characters and lone surrogates written as escapes (``\\x1b``), so that an
    error line echoes a value without moving the terminal's cursor or colouring it."""
    return "".join(c if c.isprintable() or c == " " else c.encode("unicode_escape", "backslashreplace").decode("ascii")
                   for c in text)


def _clip(text: str) -> str:
    if len(text) <= ECHO_CHARS:
        return text
    return f"{text[: ECHO_CHARS - 40]}… ({len(text)} characters)"
