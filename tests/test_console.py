"""Worker processes' log lines reach the parent once each, through the parent's handlers (above its bar)."""

from __future__ import annotations

import logging
from concurrent.futures import ProcessPoolExecutor

from cerebellum_lab.console import log_to_console, log_to_queue, logs_from_workers, progress_bar


def _work(k: int) -> int:
    logging.getLogger("cerebellum_lab.jobs.paper").info(f"worker line {k}")
    return k


class _Keep(logging.Handler):
    def __init__(self) -> None:
        super().__init__()
        self.lines: list[str] = []

    def emit(self, record: logging.LogRecord) -> None:
        self.lines.append(record.getMessage())


def test_each_worker_line_arrives_once(capsys) -> None:
    log_to_console()  # the parent's console handlers, which a forked worker would inherit
    keep = _Keep()
    logger = logging.getLogger("cerebellum_lab")
    logger.addHandler(keep)
    try:
        with logs_from_workers() as queue, \
                ProcessPoolExecutor(2, initializer=log_to_queue, initargs=(queue,)) as pool, \
                progress_bar(total=4, desc="work") as bar:
            for _ in pool.map(_work, range(4)):
                bar.update(1)
    finally:
        logger.removeHandler(keep)
    assert sorted(keep.lines) == [f"worker line {k}" for k in range(4)]
    err = capsys.readouterr().err
    for k in range(4):
        assert err.count(f"worker line {k}") == 1  # shown once, by the parent, not also by the worker
