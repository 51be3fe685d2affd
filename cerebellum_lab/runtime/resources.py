"""Memory and time a config implies, estimated up front and held against explicit limits.

A config that cannot fit is refused in one line naming the key that makes it big, before any array
is allocated: ``robot.camera.delay_periods=1000000000`` or a GC assembly of 10⁹ neurons used to run until
the machine killed them. The limits are config values (``limits.memory_gb``, ``limits.max_hours``):
the memory defaults to this machine's physical memory, so every real workload of the project — a
cerebellum of 3·10⁵ granule cells on a 24-GB machine — is admitted, and a user who means it raises
the limit on the command line.
"""

from __future__ import annotations

import math
import os
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

from cerebellum_lab.errors import ConfigError, ResourceError, format_value

GB = 1e9
#: The Python process itself before any network or task array: interpreter, numpy, numba's compiled
#: kernels, Pinocchio (measured ≈ 0.3 GB peak for a small run; benchmarks/footprint.py).
PROCESS_BYTES = 0.5 * GB


def machine_memory_bytes() -> int:
    """This machine's physical memory (not what is free now: a refusal must not depend on the load)."""
    try:
        physical = int(os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_PHYS_PAGES"))
    except (ValueError, OSError, AttributeError):  # not POSIX: no limit from the machine
        physical = 2**62
    try:  # a process limit (ulimit -v, prlimit, a batch system) is this machine, for this process
        import resource

        soft = resource.getrlimit(resource.RLIMIT_AS)[0]
        if soft != resource.RLIM_INFINITY and soft > 0:
            return min(physical, int(soft))
    except (ImportError, ValueError, OSError):
        pass
    return physical


@dataclass(frozen=True)
class Limits:
    memory_bytes: float
    max_seconds: float
    memory_is_machine: bool


def _number(value: Any, key: str, allowed: str) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value) or value <= 0:
        raise ConfigError(key, value, allowed)
    return float(value)


def limits_from_config(limits: Mapping[str, Any] | None) -> Limits:
    """``limits.memory_gb`` (null: this machine's memory) and ``limits.max_hours``, checked."""
    if not isinstance(limits, Mapping):
        raise ConfigError("limits", limits, "must be a mapping with memory_gb and max_hours")
    memory = limits.get("memory_gb")
    hours = _number(limits.get("max_hours"), "limits.max_hours", "must be a finite number of hours > 0")
    if memory is None:
        return Limits(float(machine_memory_bytes()), hours * 3600.0, True)
    memory_bytes = _number(memory, "limits.memory_gb", "must be a finite number of GB > 0, or null (this "
                           "machine's memory)") * GB
    return Limits(memory_bytes, hours * 3600.0, False)


@dataclass
class Footprint:
    """What a job will need, item by item; each item names the config key that sets its size."""

    memory: list[tuple[str, Any, float, str]] = field(
        default_factory=lambda: [("limits.memory_gb", "…", PROCESS_BYTES, "the Python process itself")])
    time: list[tuple[str, Any, float, str]] = field(default_factory=list)    # key, value, seconds, what

    def add_memory(self, key: str, value: Any, nbytes: float, what: str) -> None:
        self.memory.append((key, value, float(nbytes), what))

    def add_time(self, key: str, value: Any, seconds: float, what: str) -> None:
        self.time.append((key, value, float(seconds), what))

    @property
    def memory_bytes(self) -> float:
        return sum(item[2] for item in self.memory)

    @property
    def seconds(self) -> float:
        return sum(item[2] for item in self.time)

    def check(self, limits: Limits) -> None:
        """ResourceError (one line, naming the largest item's key) unless the job fits the limits."""
        if self.memory and self.memory_bytes > limits.memory_bytes:
            key, value, nbytes, what = max(self.memory, key=lambda item: item[2])
            where = "this machine's memory" if limits.memory_is_machine else "the limit"
            raise ResourceError(
                f"{key}={_short(value)}: needs about {_gb(self.memory_bytes)} of memory ({what}: {_gb(nbytes)}), "
                f"more than {where} ({_gb(limits.memory_bytes)}); make it smaller, or raise limits.memory_gb")
        if self.time and self.seconds > limits.max_seconds:
            key, value, seconds, what = max(self.time, key=lambda item: item[2])
            raise ResourceError(
                f"{key}={_short(value)}: would run about {_duration(self.seconds)} ({what}), more than "
                f"limits.max_hours={limits.max_seconds / 3600:g}; make it smaller, or raise limits.max_hours")


def _short(value: Any) -> str:
    if isinstance(value, float) and value.is_integer() and abs(value) >= 1e6:
        return f"{value:.3g}"
    return format_value(value)


def _gb(nbytes: float) -> str:
    return f"{nbytes / GB:.3g} GB" if nbytes >= 1e8 else f"{nbytes / 1e6:.3g} MB"


def _duration(seconds: float) -> str:
    if seconds < 3600 * 48:
        return f"{seconds / 3600:.3g} h"
    days = seconds / 86400
    return f"{days:.3g} days" if days < 3650 else f"{days / 365:.3g} years"
