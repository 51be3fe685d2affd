"""Every random draw of a run comes from a generator named after the object that draws.

``named_rng(seed, name)`` depends only on the run's seed and the object's name (crc32 is stable
across processes and Python versions; Python's ``hash()`` of a str is salted per process), so the same
config and seed give the same numbers bit for bit, and adding a random object does not shift the
draws of the others.
"""

from __future__ import annotations

import zlib

import numpy as np


def named_rng(seed: int, name: str) -> np.random.Generator:
    """The generator of the object called ``name`` in a run with ``seed``."""
    return np.random.default_rng([int(seed) & 0xFFFFFFFF, zlib.crc32(name.encode("utf-8"))])
