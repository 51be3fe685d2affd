"""What a command shows while it runs: result lines, status lines and progress bars, all through logging.

* :func:`report` — a result (a run's summary line, its folder): logger ``cerebellum_lab.results``, which
  the apps' logging config sends to stdout and to the run's log file.
* ``logging.getLogger(__name__).info(...)`` in any module — a status line (which DM, which phase): the
  ``cerebellum_lab`` logger, sent to stderr and the log file.
* :func:`progress_bar` — a tqdm bar on stderr that, while it is open, routes those console handlers
  through ``tqdm.write`` (``tqdm.contrib.logging``), so a status line never lands inside a bar.

Without a logging config (a notebook calling the jobs directly) nothing is printed but warnings, as
Python's logging does by default; :func:`log_to_console` gives a script the same console as the apps.
"""

from __future__ import annotations

import logging
import logging.handlers
import multiprocessing
import sys
from collections import deque
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any

from tqdm import tqdm
from tqdm.contrib.logging import logging_redirect_tqdm

RESULTS = "cerebellum_lab.results"
_LOGGERS = (logging.getLogger(RESULTS), logging.getLogger("cerebellum_lab"), logging.getLogger())


def report(*lines: str) -> None:
    """Log result lines (stdout and the run's log under the apps' logging config)."""
    for line in lines:
        logging.getLogger(RESULTS).info(line)


@contextmanager
def progress_bar(**tqdm_args: Any) -> Iterator[tqdm]:
    """A tqdm bar on stderr; log lines written meanwhile appear above it instead of inside it."""
    tqdm_args.setdefault("file", sys.stderr)
    with logging_redirect_tqdm(loggers=list(_LOGGERS)), tqdm(**tqdm_args) as bar:
        yield bar


def _marked(handler: logging.Handler) -> logging.Handler:
    handler._cerebellum_lab = True  # type: ignore[attr-defined]
    return handler


class _EarlyLines(logging.Handler):
    """Keeps the lines logged before the command's log file exists (the DM's babbling, before the suite's
    folder is claimed), so that the file, once it is known, holds them too, with their own times."""

    #: More than any command logs before its folder exists; beyond it the oldest are dropped.
    CAPACITY = 10_000

    def __init__(self) -> None:
        super().__init__()
        self.records: deque[logging.LogRecord] = deque(maxlen=self.CAPACITY)

    def emit(self, record: logging.LogRecord) -> None:
        self.records.append(record)


def log_to_console(log_file: Path | None = None) -> None:
    """The apps' console for a command that is not a Hydra app (``cerebellum-lab-paper`` and its worker
    processes): results on stdout, status lines on stderr; with ``log_file``, both also go there, with
    times.  Calling it again adds only what is missing (a log file once the folder is known); the file then
    starts with the lines logged before it was known."""
    fmt = logging.Formatter("[%(asctime)s][%(name)s][%(levelname)s] %(message)s")
    for name, stream in ((RESULTS, sys.stdout), ("cerebellum_lab", sys.stderr)):
        logger = logging.getLogger(name)
        logger.setLevel(logging.INFO)
        logger.propagate = False
        ours = [h for h in logger.handlers if getattr(h, "_cerebellum_lab", False)]
        if not any(isinstance(h, logging.StreamHandler) and not isinstance(h, logging.FileHandler) for h in ours):
            logger.addHandler(_marked(logging.StreamHandler(stream)))
        early = next((h for h in ours if isinstance(h, _EarlyLines)), None)
        wanted = None if log_file is None else str(Path(log_file).absolute())
        if wanted is None:
            if early is None and not any(isinstance(h, logging.FileHandler) for h in ours):
                logger.addHandler(_marked(_EarlyLines()))
            continue
        if not any(isinstance(h, logging.FileHandler) and h.baseFilename == wanted for h in ours):
            handler = logging.FileHandler(wanted)
            handler.setFormatter(fmt)
            for record in early.records if early is not None else []:
                handler.handle(record)
            logger.addHandler(_marked(handler))
        if early is not None:
            logger.removeHandler(early)


class _ToItsLogger(logging.Handler):
    """Hands a record from a worker process to the logger of its name here, so it goes through this
    process's handlers as they are now (the bar's, while a bar is open)."""

    def emit(self, record: logging.LogRecord) -> None:
        logging.getLogger(record.name).handle(record)


@contextmanager
def logs_from_workers() -> Iterator[Any]:
    """A queue for worker processes' log records (give it to :func:`log_to_queue` as their initializer),
    replayed here while the context is open: every line is shown once, above the bar, and reaches the
    log file once, whatever the workers' start method."""
    queue = multiprocessing.get_context().Queue()
    listener = logging.handlers.QueueListener(queue, _ToItsLogger())
    listener.start()
    try:
        yield queue
    finally:
        listener.stop()


def log_to_queue(queue: Any) -> None:
    """A worker's logging (a process-pool initializer): the project's loggers send every record to the
    parent through ``queue``, and nothing else (a forked worker's inherited handlers are dropped)."""
    for name in (RESULTS, "cerebellum_lab"):
        logger = logging.getLogger(name)
        for handler in list(logger.handlers):
            logger.removeHandler(handler)
        logger.addHandler(logging.handlers.QueueHandler(queue))
        logger.setLevel(logging.INFO)
        logger.propagate = False
