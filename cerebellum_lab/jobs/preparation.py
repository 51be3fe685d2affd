"""The job step that prepares a run's controller, then has it built: what PyNEST calls Prepare before Run.

A spiking controller cannot be built from its config alone: its DM must be trained by babbling (minutes) or
loaded from a checkpoint whose fingerprint is checked, and a cerebellum with a babbling phase must go through
it. :func:`~cerebellum_lab.control.base.prepare_controller` does that; the factories
(``control/dm_controller.make_dm``, ``cb_controller.make_dm_cb``) only build from what it made. The order here
is the one that keeps bad input cheap: every part of the run is built and checked first, then the controller
is prepared, then built.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

from cerebellum_lab.closed_loop.build import RunSetup, build_parts
from cerebellum_lab.control.base import build_controller, prepare_controller


def prepared_run(plain: Mapping[str, Any]) -> RunSetup:
    """The run of ``plain`` (a plain config: robot, task, controller, seed), its controller prepared (trained or
    loaded, with a babbling bar unless ``progress=false``) and built; ConfigError on bad values, before any
    training."""
    parts = build_parts(plain)
    prepared = prepare_controller(plain["controller"], parts.context, progress=bool(plain.get("progress", True)))
    return parts.with_controller(build_controller(plain["controller"], parts.context, prepared))
