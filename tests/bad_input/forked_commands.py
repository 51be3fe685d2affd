"""Run many console-script invocations, each in its own process, paying the imports once.

``python -m tests.bad_input.forked_commands JOBS.json`` imports every console script's entry point of
the project (``[project.scripts]`` in the installed metadata), then runs each job of JOBS.json in a
child forked from that warm process: the child changes into the job's folder, sends its stdout and
stderr to the job's files, limits its address space, sets ``sys.argv`` and the environment, and calls
the entry point exactly as the console-script wrapper does (``sys.exit(main())``). Its exit status is
written back into JOBS.json.

Why: the bad-input corpus runs ~280 refusals. A refusal itself takes well under a second, but a fresh
interpreter spends more than that importing NumPy, Numba, Pinocchio and Hydra. A fork shares those
imports and nothing else: each case still starts from the same untouched state in a process of its
own, so one case cannot leak into the next, and a crash or a memory blow-up stays in its child. The
child runs the exit handlers and logging's shutdown before it ends, as the interpreter would. What a
fork cannot show (a console script that fails to import, or one that relies on a registration only
another script makes) is held by tests/test_command_help.py, which runs every real script.
"""

from __future__ import annotations

import atexit
import json
import logging
import os
import resource
import signal
import sys
import traceback
from collections.abc import Callable
from importlib.metadata import entry_points
from pathlib import Path

DISTRIBUTION_SCRIPTS = "cerebellum_lab"


def _entry_points() -> dict[str, Callable[[], object]]:
    """Every console script of the project by name, imported (the warm-up the children share)."""
    scripts = {}
    for ep in entry_points(group="console_scripts"):
        if ep.value.startswith(DISTRIBUTION_SCRIPTS + "."):
            scripts[ep.name] = ep.load()
    return scripts


def _exit_status(code: object) -> int:
    """What the interpreter makes of ``sys.exit(code)``: None → 0, an int as is, anything else printed → 1."""
    if code is None:
        return 0
    if isinstance(code, int):
        return code
    print(code, file=sys.stderr)
    return 1


def _child(job: dict, entry: Callable[[], object]) -> None:
    """Become the job's process: never returns (``os._exit``)."""
    status = 1
    try:
        os.chdir(job["cwd"])
        for fd, name in ((1, "stdout"), (2, "stderr")):
            target = os.open(job[name], os.O_WRONLY | os.O_CREAT | os.O_TRUNC, 0o644)
            os.dup2(target, fd)
            os.close(target)
        limit = int(job["memory_limit_bytes"])
        resource.setrlimit(resource.RLIMIT_AS, (limit, limit))
        os.environ.update(job.get("env") or {})
        signal.alarm(int(job["timeout_s"]))  # SIGALRM's default action ends a case that hangs
        sys.argv = [job["prog"], *job["args"]]
        try:
            status = _exit_status(entry())
        except SystemExit as stop:
            status = _exit_status(stop.code)
    except BaseException:  # noqa: BLE001 — a child must report, never unwind into the parent's loop
        traceback.print_exc()
        status = 1
    finally:
        try:  # what the interpreter does at exit, so that a line or a file written then is seen too
            atexit._run_exitfuncs()
            logging.shutdown()
            sys.stdout.flush()
            sys.stderr.flush()
        finally:
            os._exit(status)


def run_jobs(jobs: list[dict], workers: int) -> None:
    """Run ``jobs`` (each gets ``returncode``), at most ``workers`` children at a time."""
    scripts = _entry_points()
    running: dict[int, dict] = {}
    pending = list(jobs)
    while pending or running:
        while pending and len(running) < workers:
            job = pending.pop(0)
            sys.stdout.flush()
            sys.stderr.flush()
            pid = os.fork()
            if pid == 0:
                _child(job, scripts[job["prog"]])
            running[pid] = job
        pid, wait_status = os.wait()
        running.pop(pid)["returncode"] = os.waitstatus_to_exitcode(wait_status)


def main() -> None:
    path = Path(sys.argv[1])
    spec = json.loads(path.read_text(encoding="utf-8"))
    run_jobs(spec["jobs"], int(spec["workers"]))
    path.write_text(json.dumps(spec), encoding="utf-8")


if __name__ == "__main__":
    main()
