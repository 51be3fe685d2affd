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

from cerebellum_lab.config.schema import register_schemas
from cerebellum_lab.guards.one_line import bad_input_exits, run_with_clear_errors
from cerebellum_lab.guards.preflight import preflight, run_in_claimed_folder
from cerebellum_lab.paths import CONFIG_DIR
from cerebellum_lab.plugins import PluginConflictError
from cerebellum_lab.storage.provenance import print_version_if_asked, record_command


def load_all_plugins() -> None:
    """Every registry's shipped entries and installed packages' (controllers, tasks, jobs, neuron dynamics and
    models, connectors, plasticity rules), then the schemas that hold their parameters; PluginConflictError
    when two packages register one name."""
    from cerebellum_lab.closed_loop.task_registry import TASKS
    from cerebellum_lab.control.base import CONTROLLERS
    from cerebellum_lab.jobs.kinds import JOBS
    from cerebellum_lab.network.connector_registry import CONNECTORS
    from cerebellum_lab.network.dynamics import DYNAMICS
    from cerebellum_lab.network.neuron_models import NEURON_MODELS
    from cerebellum_lab.network.plasticity import PLASTICITY_RULES

    for registry in (CONTROLLERS, TASKS, JOBS, DYNAMICS, NEURON_MODELS, CONNECTORS, PLASTICITY_RULES):
        registry.load()
    register_schemas()


def load_plugins_at_import() -> None:
    """:func:`load_all_plugins` when an app's module is imported (a launcher's worker imports it to run the job
    and never runs ``main``). A conflict is not raised here, where it would be a traceback from inside an
    import: ``main`` loads them again inside its one-line guard (a failed load is not remembered), and a worker
    meets it in its job's guard, when it looks the name up."""
    try:
        load_all_plugins()
    except PluginConflictError:  # the schemas of what is registered so far, the conflict left to main
        register_schemas(load=False)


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
        load_all_plugins()  # a name two installed packages register: its one line, exit 2
        argv = list(sys.argv[1:]) if before is None else before(sys.argv[1:])
        kwargs = {} if open_mappings is None else {"open_mappings": open_mappings}
        argv = preflight(argv, CONFIG_DIR, config_name, check, job_name=job_name, **kwargs)
    record_command(list(sys.argv))
    if after_checks is not None:
        after_checks()
    sys.argv = [sys.argv[0], *argv]
    run_in_claimed_folder(lambda: run_with_clear_errors(app, prog=prog), argv)
