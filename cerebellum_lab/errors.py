"""One clear line for bad input, instead of a traceback.

Hydra prints its own multi-line reports (or a traceback) for a failed job. The project's entry points
instead set ``HYDRA_FULL_ERROR=1`` so every error reaches them as an exception, and turn the ones that
come from bad input — a config key that does not exist, a value out of range, an unknown config group
option — into a single line on stderr that names the config key and what is allowed, with exit code 2.
Anything else is a bug and keeps its full traceback.
"""

from __future__ import annotations

import os
import sys
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from typing import Any, TypeVar

from hydra.errors import HydraException
from omegaconf.errors import OmegaConfBaseException

#: Exit code for bad input (argparse's convention).
BAD_INPUT_EXIT_CODE = 2

T = TypeVar("T")


class ConfigError(ValueError):
    """A config value that is not allowed; ``str(err)`` is the one line shown to the user.

    ``ConfigError(key, value, allowed)`` reads ``<key>=<value>: <what is allowed>``;
    ``ConfigError(key, problem)`` reads ``<key>: <problem>``.
    """

    def __init__(self, key: str, *detail: Any):
        if len(detail) == 2:
            self.value, self.allowed = detail
            text = f"{key}={_format_value(self.value)}: {self.allowed}"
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


def _format_value(value: Any) -> str:
    if isinstance(value, (list, tuple)) or (hasattr(value, "tolist") and hasattr(value, "ndim") and value.ndim):
        return "[" + ", ".join(_format_value(x) for x in list(value)) + "]"
    if isinstance(value, float):
        return f"{value:g}"
    return str(value)


def _bad_input_types() -> tuple[type[BaseException], ...]:
    from cerebellum_lab.network.spec import SpecError

    return (ConfigError, SpecError, OmegaConfBaseException, HydraException)


def one_line(error: BaseException, prog: str = "error") -> str:
    """A single line describing ``error`` and, where OmegaConf knows it, the full config key."""
    full_key = None
    chain: list[BaseException] = []
    current: BaseException | None = error
    while current is not None and current not in chain:
        chain.append(current)
        full_key = full_key or getattr(current, "full_key", None)
        current = current.__cause__ or current.__context__
    lines: list[str] = []
    for item in chain:
        for line in str(item).splitlines():
            line = line.strip()
            if line and not line.startswith(("full_key:", "object_type=", "reference_type=")) and line not in lines:
                lines.append(line)
    text = "; ".join(lines) or type(error).__name__
    text = text.replace(":;", ":").replace("\t", "")
    if full_key and not text.startswith(f"{full_key}:"):
        text = f"{full_key}: {text}"
    return f"{prog}: error: {text}" if prog != "error" else f"error: {text}"


@contextmanager
def bad_input_exits(prog: str = "error") -> Iterator[None]:
    """Inside a Hydra task function: bad input → one line on stderr and exit code 2.

    Hydra logs "Error executing job with overrides …" for any exception a job raises; a SystemExit
    passes through without that line.
    """
    try:
        yield
    except _bad_input_types() as error:
        print(one_line(error, prog), file=sys.stderr)
        raise SystemExit(BAD_INPUT_EXIT_CODE) from None


def run_with_clear_errors(entry: Callable[[], T], prog: str = "error") -> T:
    """Run a Hydra entry point; bad input → one line on stderr (``<prog>: error: …``) and exit code 2.

    This catches what fails before a job starts (composition: an unknown key, a wrong type); the task
    function itself uses :func:`bad_input_exits`.
    """
    os.environ.setdefault("HYDRA_FULL_ERROR", "1")
    try:
        return entry()
    except _bad_input_types() as error:
        print(one_line(error, prog), file=sys.stderr)
        raise SystemExit(BAD_INPUT_EXIT_CODE) from None
