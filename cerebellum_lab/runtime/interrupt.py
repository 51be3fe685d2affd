"""SIGINT / SIGTERM ask a run to stop at the next safe point, where it keeps what it has done.

The handler only sets a flag: the loops (a control period, a babbling iteration) poll it through a
``should_stop`` callable and end cleanly, so a checkpoint is written whole, the MCAP log is finished
and the summary says ``interrupted``. A second signal stops at once (Python's default behaviour).
The exit codes are the shell's: 128 + the signal number (130 for SIGINT, 143 for SIGTERM).
"""

from __future__ import annotations

import os
import signal
import sys
import threading
import time
from collections.abc import Iterator
from contextlib import contextmanager
from types import FrameType


class RunInterruptedError(Exception):
    """Raised after a run stopped at a safe point because of a signal; ``kept`` says what was saved."""

    def __init__(self, signum: int, kept: str = "nothing was saved"):
        super().__init__(f"interrupted by {signal.Signals(signum).name}")
        self.signum, self.kept = signum, kept

    @property
    def signal_name(self) -> str:
        return signal.Signals(self.signum).name

    @property
    def exit_code(self) -> int:
        return 128 + self.signum


class StopRequest:
    """The flag the signal handlers set; ``bool(request)`` is True once a stop was asked for."""

    def __init__(self) -> None:
        self.signum: int | None = None

    def __bool__(self) -> bool:
        return self.signum is not None

    def __call__(self) -> bool:  # usable as a ``should_stop`` callable
        return self.signum is not None

    @property
    def signal_name(self) -> str | None:
        return signal.Signals(self.signum).name if self.signum is not None else None

    def raise_if_set(self, kept: str) -> None:
        if self.signum is not None:
            raise RunInterruptedError(self.signum, kept)


#: The process's stop request (a run polls it; tests may set ``signum`` directly).
STOP = StopRequest()


def _handler(signum: int, frame: FrameType | None) -> None:
    if STOP.signum is not None:  # a second signal: stop now
        signal.signal(signum, signal.SIG_DFL)
        raise KeyboardInterrupt
    STOP.signum = signum


@contextmanager
def stop_at_safe_points() -> Iterator[StopRequest]:
    """Install the handlers for SIGINT and SIGTERM for the duration (main thread only)."""
    if threading.current_thread() is not threading.main_thread():
        yield STOP
        return
    previous = {s: signal.signal(s, _handler) for s in (signal.SIGINT, signal.SIGTERM)}
    try:
        yield STOP
    finally:
        for s, h in previous.items():
            signal.signal(s, h)


@contextmanager
def stop_now_on_signals(kept: str) -> Iterator[None]:
    """For a command without safe points (an export writes one file whole): SIGINT or SIGTERM raises
    :class:`RunInterruptedError` at once, which ``guards.one_line.bad_input_exits`` turns into one line naming
    ``kept`` and the shell's exit code, instead of a KeyboardInterrupt traceback and −2."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return

    def raise_now(signum: int, frame: FrameType | None) -> None:
        raise RunInterruptedError(signum, kept)

    previous = {s: signal.signal(s, raise_now) for s in (signal.SIGINT, signal.SIGTERM)}
    try:
        yield
    finally:
        for s, h in previous.items():
            signal.signal(s, h)


#: Set by a sweep's main process to its pid (its jobs' workers inherit it): a worker started by that process
#: (joblib's loky workers are its children) watches it and stops when it is gone.
SWEEP_PID_VARIABLE = "CEREBELLUM_LAB_SWEEP_PID"
#: How often an orphaned worker looks for its sweep (s): the cost is one getppid() per period.
ORPHAN_POLL_S = 0.5


_WATCHER: threading.Thread | None = None


def sweep_pid() -> int | None:
    """The pid of the command whose jobs this process runs (:func:`mark_sweep_process`), if it was told one."""
    sweep = os.environ.get(SWEEP_PID_VARIABLE, "")
    return int(sweep) if sweep.isdigit() else None


def mark_sweep_process() -> None:
    """In the command's own process: name it as the sweep that the jobs' workers watch."""
    os.environ[SWEEP_PID_VARIABLE] = str(os.getpid())


def stop_when_the_sweep_is_gone(poll_s: float = ORPHAN_POLL_S) -> threading.Thread | None:
    """In a job's worker process, started by the sweep's main process: when that process dies (SIGKILL,
    SIGTERM, a closed terminal), the worker is re-parented and its job stops at its next safe point as if it
    had been sent SIGTERM, keeping what it has done, instead of running to its end unwatched. A job that runs
    in the command's own process (a plain run, the basic launcher) or on another host watches nothing."""
    global _WATCHER
    sweep = sweep_pid()
    if sweep is None or sweep == os.getpid() or sweep != os.getppid():
        return None
    if _WATCHER is not None and _WATCHER.is_alive():  # a worker runs many jobs: one watcher for them all
        return _WATCHER

    def watch() -> None:
        while os.getppid() == sweep:
            time.sleep(poll_s)
        if STOP.signum is None:
            STOP.signum = signal.SIGTERM

    _WATCHER = threading.Thread(target=watch, name="sweep-watch", daemon=True)
    _WATCHER.start()
    return _WATCHER


def exit_if_the_sweep_is_gone() -> None:
    """After a job, in a worker whose sweep has died: leave (exit 143) instead of idling as an orphan until
    loky's idle timeout; the job's files are already written."""
    if _WATCHER is None:
        return
    if os.getppid() != sweep_pid():
        for stream in (sys.stdout, sys.stderr):
            stream.flush()
        os._exit(128 + signal.SIGTERM)
