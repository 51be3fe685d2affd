"""An argparse parser whose errors are one line, like every other refusal of the project.

argparse prints the usage and then the error (2–4 lines); here the error line alone says what is
wrong and names ``--help`` for the rest.
"""

from __future__ import annotations

import argparse
import sys
from typing import Any, NoReturn

from cerebellum_lab.errors import BAD_INPUT_EXIT_CODE


class _PrintVersion(argparse.Action):
    """``--version``: the line as it is (argparse's own action wraps it to the terminal's width)."""

    def __call__(self, parser: argparse.ArgumentParser, *args: Any) -> NoReturn:
        from cerebellum_lab.storage.provenance import version_line

        print(version_line(parser.prog), flush=True)
        raise SystemExit(0)


class OneLineArgumentParser(argparse.ArgumentParser):
    """Errors in one line; ``--help`` without the docstrings' reStructuredText literals (````x````); ``--version``
    gives the package's version and commit, as every command's does."""

    def __init__(self, *args: Any, **kwargs: Any) -> None:
        super().__init__(*args, **kwargs)
        self.add_argument("--version", action=_PrintVersion, nargs=0, help="print the package's version and commit, "
                          "and exit")

    def format_help(self) -> str:
        return super().format_help().replace("``", "")

    def format_usage(self) -> str:
        return super().format_usage().replace("``", "")

    def error(self, message: str) -> NoReturn:
        print(f"{self.prog}: error: {message} (see {self.prog} --help)", file=sys.stderr, flush=True)
        raise SystemExit(BAD_INPUT_EXIT_CODE)


def _number(text: str, kind: type) -> float:
    try:
        return kind(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not {'an integer' if kind is int else 'a number'}") from None


def non_negative_int(text: str) -> int:
    """An argparse type: an integer ≥ 0."""
    value = int(_number(text, int))
    if value < 0:
        raise argparse.ArgumentTypeError(f"{value} is not allowed; it must be an integer ≥ 0")
    return value


def non_negative_float(text: str) -> float:
    """An argparse type: a finite number ≥ 0."""
    value = _number(text, float)
    if not 0 <= value < float("inf"):
        raise argparse.ArgumentTypeError(f"{text} is not allowed; it must be a finite number ≥ 0")
    return value


def positive_int(text: str) -> int:
    """An argparse type: an integer ≥ 1."""
    value = int(_number(text, int))
    if value < 1:
        raise argparse.ArgumentTypeError(f"{value} is not allowed; it must be an integer ≥ 1")
    return value


def positive_float(text: str) -> float:
    """An argparse type: a finite number > 0."""
    value = _number(text, float)
    if not (value > 0 and value < float("inf")):
        raise argparse.ArgumentTypeError(f"{text} is not allowed; it must be a finite number > 0")
    return value
