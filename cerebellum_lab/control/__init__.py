"""Controllers behind one interface (``base``), the target generator, and the classical baselines.

Importing this package registers the classical controllers (jacobian, smith, coarse, coarse_smith).
Spiking controllers register themselves with ``register_controller`` when their module is imported.
"""

from cerebellum_lab.control import classical as _classical  # noqa: F401  (registers the baselines)
from cerebellum_lab.control.base import (
    Command,
    Controller,
    ControllerContext,
    Observation,
    SpikeRaster,
    available_controllers,
    build_controller,
    load_plugins,
    named_rng,
    register_controller,
)
from cerebellum_lab.control.target_generator import TargetGenerator

__all__ = [
    "Command",
    "Controller",
    "ControllerContext",
    "Observation",
    "SpikeRaster",
    "TargetGenerator",
    "available_controllers",
    "build_controller",
    "load_plugins",
    "register_controller",
    "named_rng",
]
