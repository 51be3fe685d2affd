"""The one Hydra start-up of the Hydra apps (``cerebellum-lab``, ``cerebellum-lab-network``).

Every app starts the same way: Hydra raises instead of printing its own report (``HYDRA_FULL_ERROR``, so that
a refusal is one line), ``--version`` answers before anything else, every job the command line makes is
checked and its folder claimed before Hydra writes anything (the preflight), the command is recorded for the
run's provenance, and the Hydra app then runs in the claimed folder with its errors as one line.
"""

from __future__ import annotations

import os
import sys
from collections.abc import Callable, Mapping
from typing import Any

from cerebellum_lab.guards.one_line import bad_input_exits, run_with_clear_errors
from cerebellum_lab.guards.preflight import preflight, run_in_claimed_folder
from cerebellum_lab.paths import CONFIG_DIR
from cerebellum_lab.storage.provenance import print_version_if_asked, record_command


def start_hydra_app(prog: str, app: Callable[[], Any], config_name: str, check: Callable[[dict[str, Any]], Any],
                    job_name: str, before: Callable[[list[str]], list[str]] | None = None,
                    open_mappings: Mapping[str, Any] | None = None, after_checks: Callable[[], None] | None = None
                    ) -> None:
    """Start the Hydra ``app`` (a ``@hydra.main`` function) of command ``prog`` on ``sys.argv``.

    ``before(argv)`` runs inside the one-line guard and returns the arguments to check (an app's own
    refusals and renamed keys); ``check`` is the job check the preflight runs on each job of ``config_name``;
    ``job_name`` is Hydra's (the log file's name); ``after_checks`` runs once every job has passed."""
    os.environ.setdefault("HYDRA_FULL_ERROR", "1")
    print_version_if_asked(prog, sys.argv[1:])
    with bad_input_exits(prog):  # every job checked and its folder claimed before Hydra writes anything
        argv = list(sys.argv[1:]) if before is None else before(sys.argv[1:])
        kwargs = {} if open_mappings is None else {"open_mappings": open_mappings}
        argv = preflight(argv, CONFIG_DIR, config_name, check, job_name=job_name, **kwargs)
    record_command(list(sys.argv))
    if after_checks is not None:
        after_checks()
    sys.argv = [sys.argv[0], *argv]
    run_in_claimed_folder(lambda: run_with_clear_errors(app, prog=prog), argv)
