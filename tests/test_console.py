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


def test_the_log_file_starts_with_the_lines_logged_before_it_was_known(tmp_path, capsys) -> None:
    """suite.log used to miss the DM's babbling lines: they come before the suite's folder is claimed."""
    loggers = [logging.getLogger(name) for name in ("cerebellum_lab.results", "cerebellum_lab")]
    before = {logger.name: list(logger.handlers) for logger in loggers}
    try:
        for logger in loggers:
            logger.handlers = [h for h in logger.handlers if not getattr(h, "_cerebellum_lab", False)]
        log_to_console()
        logging.getLogger("cerebellum_lab.control.dm_controller").info("DM: babbling 3000 iterations")
        log_to_console(tmp_path / "suite.log")
        logging.getLogger("cerebellum_lab.jobs.paper").info("paper/radial: with_cb")
        log_to_console(tmp_path / "suite.log")  # again: nothing twice
        logging.getLogger("cerebellum_lab.jobs.paper").info("paper/radial: done")
    finally:
        for logger in loggers:
            for handler in logger.handlers:
                if handler not in before[logger.name]:
                    handler.close()
            logger.handlers = before[logger.name]
    lines = (tmp_path / "suite.log").read_text().splitlines()
    assert [line.rsplit("] ", 1)[1] for line in lines] == ["DM: babbling 3000 iterations", "paper/radial: with_cb",
                                                            "paper/radial: done"]
    assert capsys.readouterr().err.count("DM: babbling 3000 iterations") == 1  # on the console once, at once


def test_the_suites_bar_shows_the_phase_each_running_experiment_is_in() -> None:
    from cerebellum_lab.jobs.paper_suite import phases_on_the_bar

    class Bar:
        postfix = ""

        def set_postfix_str(self, text: str, refresh: bool = True) -> None:
            self.postfix = text

    bar = Bar()
    paper = logging.getLogger("cerebellum_lab.jobs.paper")
    with phases_on_the_bar(bar) as phases:
        paper.info("paper/radial: without_cb")
        paper.info("paper/contour: training/lap_01")
        assert bar.postfix == "contour: training/lap_01, radial: without_cb"
        paper.info("paper/radial: with_cb")
        paper.info("paper/radial (seed 0): done in 12 s → runs/paper/x/radial")  # not a phase
        assert bar.postfix == "contour: training/lap_01, radial: with_cb"
        phases.finished("radial")
        assert bar.postfix == "contour: training/lap_01"
    paper.info("paper/random_reach: without_cb")  # the bar is closed: nothing is shown on it
    assert bar.postfix == "contour: training/lap_01"
