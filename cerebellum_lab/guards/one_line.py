"""Bad input → one line on stderr and exit code 2; an interrupt → one line and exit 130 / 143.

Hydra prints its own multi-line reports (or a traceback) for a failed job. The project's entry points
instead set ``HYDRA_FULL_ERROR=1`` so every error reaches them as an exception, and turn the ones that
come from bad input — a :class:`~cerebellum_lab.errors.BadInputError`, an OmegaConf/Hydra composition
error, a YAML file that does not parse — into a single line that names the config key (or the file)
and what is allowed. Anything else is a bug and keeps its full traceback.
"""

from __future__ import annotations

import errno
import os
import sys
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import TypeVar

import yaml
from hydra.errors import HydraException
from omegaconf.errors import OmegaConfBaseException

from cerebellum_lab.errors import BAD_INPUT_EXIT_CODE, BadInputError, format_value
from cerebellum_lab.runtime.interrupt import RunInterruptedError
from cerebellum_lab.runtime.run_folder import remove_unfinished
from cerebellum_lab.storage.file_checks import yaml_error_line

T = TypeVar("T")

BAD_INPUT_TYPES: tuple[type[BaseException], ...] = (BadInputError, OmegaConfBaseException, HydraException,
                                                     yaml.YAMLError)

#: What a path with a file or folder name the file system cannot hold is told.
NAME_TOO_LONG = "a file or folder name in this path is longer than the file system allows (255 bytes per name)"

#: Lines of OmegaConf's messages that are context, not the error (and its unformatted templates).
_NOISE = ("full_key:", "object_type=", "reference_type=", "$VALUE", "$KEY", "$FULL_KEY", "$OBJECT_TYPE")


def one_line(error: BaseException, prog: str = "error") -> str:
    """A single line describing ``error`` and, where OmegaConf knows it, the full config key."""
    return f"{prog}: error: {error_text(error)}"


def error_text(error: BaseException) -> str:
    """:func:`one_line` without the ``<prog>: error:`` prefix (to add context to a refusal)."""
    full_key = None
    chain: list[BaseException] = []
    current: BaseException | None = error
    while current is not None and current not in chain:
        chain.append(current)
        full_key = full_key or getattr(current, "full_key", None)
        # Python's own rule for the chain it prints: the cause, else the context unless ``raise … from None``
        # suppressed it (a refusal that replaces a library's error says it once)
        cause = current.__cause__
        current = cause if cause is not None or current.__suppress_context__ else current.__context__
    yaml_errors = [e for e in chain if isinstance(e, yaml.YAMLError)]
    if yaml_errors:
        text = yaml_error_line(yaml_errors[0])
    else:
        lines: list[str] = []
        for item in chain:
            if type(item).__name__ == "_RemoteTraceback":
                # concurrent.futures chains a worker's traceback, as text, to the error it sends back: the
                # error is the line; the traceback is where it was raised, not what was wrong
                continue
            for line in str(item).splitlines():
                line = line.strip()
                if line and not any(n in line for n in _NOISE) and line not in lines:
                    lines.append(line)
        lines = [line for line in lines if line != "None"]  # Hydra's parse errors end with a bare "None"
        text = "; ".join(lines) or type(error).__name__
        text = text.replace(":;", ":").replace("\t", "")
        if text.startswith("Error merging override "):  # Hydra: "Error merging override k=v; <why>"
            override, _, why = text[len("Error merging override "):].partition("; ")
            text = f"{override}: {why}" if why else override
        elif full_key and not text.startswith(f"{full_key}"):
            text = f"{full_key}: {text}"
    return text


@contextmanager
def bad_input_exits(prog: str = "error", run_folder: Path | None = None) -> Iterator[None]:
    """Inside a job: bad input → one line and exit code 2 (``run_folder`` removed if still empty);
    an interrupt → one line naming what was kept, and exit code 130 (SIGINT) or 143 (SIGTERM).

    Hydra logs "Error executing job with overrides …" for any exception a job raises; a SystemExit
    passes through without that line.
    """
    try:
        yield
    except BAD_INPUT_TYPES as error:
        print(one_line(error, prog), file=sys.stderr, flush=True)
        remove_unfinished(run_folder)
        raise SystemExit(BAD_INPUT_EXIT_CODE) from None
    except RunInterruptedError as stop:
        print(f"{prog}: interrupted by {stop.signal_name}; {stop.kept}", file=sys.stderr, flush=True)
        raise SystemExit(stop.exit_code) from None
    except OSError as error:
        if error.errno != errno.ENAMETOOLONG:  # any other OS error is not the input's: its traceback stays
            raise
        # Python 3.11's Path.exists() and is_dir() raise this instead of answering False, wherever a path
        # given by the user is first looked at: one line for all of them
        print(f"{prog}: error: {format_value(error.filename)}: {NAME_TOO_LONG}", file=sys.stderr, flush=True)
        remove_unfinished(run_folder)
        raise SystemExit(BAD_INPUT_EXIT_CODE) from None


def run_with_clear_errors(entry: Callable[[], T], prog: str = "error") -> T:
    """Run an entry point; bad input → one line on stderr (``<prog>: error: …``) and exit code 2."""
    os.environ.setdefault("HYDRA_FULL_ERROR", "1")
    with bad_input_exits(prog):
        return entry()
