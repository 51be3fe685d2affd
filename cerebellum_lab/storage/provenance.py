"""Where a run came from: the package, its git commit, the Python and package versions, the machine,
the command and when it started. Written into every ``summary.json`` (``storage.run_dir``)."""

from __future__ import annotations

import importlib.metadata
import platform
import shlex
import subprocess
import sys
from datetime import datetime, timezone
from functools import lru_cache
from pathlib import Path
from typing import Any

#: When this process started to run (the module is imported before any run begins).
STARTED = datetime.now(timezone.utc).isoformat(timespec="seconds")
#: The packages whose versions decide a run's numbers.
PACKAGES = ("numpy", "numba", "pin", "hydra-core", "mcap")
_SOURCE = Path(__file__).resolve().parents[2]
#: The command line as the user typed it (the preflight adds the run folder it claimed to Hydra's).
_COMMAND: list[str] = list(sys.argv)


def record_command(argv: list[str]) -> None:
    """Keep the user's command line before an entry point rewrites ``sys.argv``."""
    _COMMAND[:] = list(argv)


def _version(name: str) -> str:
    try:
        return importlib.metadata.version(name)
    except importlib.metadata.PackageNotFoundError:
        return "not installed"


def _git(*args: str) -> str | None:
    try:
        done = subprocess.run(["git", "-C", str(_SOURCE), *args], capture_output=True, text=True, timeout=10)
    except (OSError, subprocess.TimeoutExpired):
        return None
    return done.stdout if done.returncode == 0 else None


@lru_cache(maxsize=1)
def _static() -> dict[str, Any]:
    commit = _git("rev-parse", "HEAD")
    status = _git("status", "--porcelain", "--untracked-files=no") if commit else None
    return {
        "version": _version("cerebellum-lab"),
        "git_commit": commit.strip() if commit else "unknown",
        "dirty": bool(status.strip()) if status is not None else None,
        "python": platform.python_version(),
        "packages": {name: _version(name) for name in PACKAGES},
        "machine": {"node": platform.node(), "system": platform.system(), "machine": platform.machine(),
                    "processor": platform.processor() or platform.machine()},
    }


def provenance() -> dict[str, Any]:
    """The run's provenance (the static part is computed once per process)."""
    argv = _COMMAND or sys.argv
    return {**_static(), "command": shlex.join([Path(argv[0]).name, *argv[1:]]), "started": STARTED}


def version_line(prog: str) -> str:
    """What ``PROG --version`` prints: the package's version and the commit it runs from."""
    static = _static()
    commit = static["git_commit"]
    where = "not a git checkout" if commit == "unknown" else f"commit {commit[:12]}" + (
        ", with uncommitted changes" if static["dirty"] else "")
    return f"{prog} {static['version']} ({where}; Python {static['python']})"


def print_version_if_asked(prog: str, argv: list[str]) -> None:
    """For the Hydra apps, whose own ``--version`` is Hydra's: ``--version`` anywhere before ``--`` prints
    :func:`version_line` and exits 0."""
    if "--version" in (argv[: argv.index("--")] if "--" in argv else argv):
        print(version_line(prog))
        raise SystemExit(0)
