"""``cerebellum-lab-export --populations``: which recorded populations become NWB units, and how many of them.

``outputs`` (the default) writes the output layers, what the controllers act on (the DM's ``output``, the
cerebellum's ``DCN``); ``all`` every population the log holds; or a comma-separated list of population
names, each optionally with the fraction of its neurons to keep, ``DCN,GC:0.1``. A fraction draws its
neurons from the run's seed and the population's name (:func:`cerebellum_lab.rng.named_rng`), so the same
run gives the same subsample, and the units keep their neurons' indices within the population.

Only what the run logged can be written: ``recording.populations`` chose that when the run was made.
A population asked for that the log lacks is one line saying how to record it.
"""

from __future__ import annotations

import re
from dataclasses import dataclass

import numpy as np

from cerebellum_lab.control.base import OUTPUT_LAYERS, RECORD_ALL, RECORD_OUTPUTS
from cerebellum_lab.errors import ConfigError, escaped, format_value
from cerebellum_lab.export.run_folder import RunFolder, SpikeTrains
from cerebellum_lab.rng import named_rng

KEY = "--populations"


@dataclass(frozen=True)
class Selected:
    """One population to write: its spike trains and the neurons (indices within it) that get a unit."""

    train: SpikeTrains
    neurons: np.ndarray  # int64, ascending


#: A fraction as it is typed: ASCII digits, a point, an exponent (Python's float() takes other scripts' digits).
_FRACTION = re.compile(r"([0-9]+\.?[0-9]*|\.[0-9]+)([eE][-+]?[0-9]+)?")


def parse_populations(text: str) -> str | dict[str, float]:
    """``outputs``, ``all``, or {population name: fraction of its neurons} (ConfigError naming --populations)."""
    if text in (RECORD_OUTPUTS, RECORD_ALL):
        return text
    wanted: dict[str, float] = {}
    for item in text.split(","):
        name, sep, share = item.strip().partition(":")
        if not name:
            raise ConfigError(KEY, escaped(text), f"choose {RECORD_OUTPUTS}, {RECORD_ALL}, or population names with "
                              "an optional fraction of their neurons, e.g. DCN,GC:0.1")
        if name in (RECORD_OUTPUTS, RECORD_ALL):
            raise ConfigError(KEY, escaped(text), f"{name} stands alone; to add populations to it, name them all "
                              "(e.g. DCN,output,GC:0.1)")
        fraction = 1.0
        if sep:
            fraction = float(share) if _FRACTION.fullmatch(share) else float("nan")
            if not 0.0 < fraction <= 1.0:
                raise ConfigError(KEY, escaped(item), "a population's fraction must be a number in (0, 1], e.g. "
                                  "GC:0.1")
        if name in wanted:
            raise ConfigError(KEY, escaped(text), f"names {escaped(name)} twice")
        wanted[name] = fraction
    return wanted


def _subsample(run: RunFolder, train: SpikeTrains, fraction: float) -> np.ndarray:
    size = train.population.size
    if fraction >= 1.0:
        return np.arange(size, dtype=np.int64)
    keep = max(1, int(round(fraction * size)))
    rng = named_rng(int(run.config["seed"]), f"export/{train.population.network}/{train.population.name}")
    return np.sort(rng.choice(size, size=keep, replace=False)).astype(np.int64)


def select_populations(run: RunFolder, choice: str | dict[str, float]) -> list[Selected]:
    """The recorded populations ``choice`` names, each with the neurons to write: ``outputs`` and ``all`` in
    the networks' order (the DM's, then the cerebellum's, each in its config's order), a list in its own."""
    place = {(p.network, p.name): i for i, p in enumerate(run.populations)}
    trains = sorted(run.spikes, key=lambda t: place.get((t.population.network, t.population.name), len(place)))
    recorded = {train.population.name: train for train in trains}
    if choice == RECORD_OUTPUTS:
        outputs = [Selected(t, _subsample(run, t, 1.0)) for t in trains if t.population.name in OUTPUT_LAYERS]
        if not outputs and trains:  # the run recorded other populations: say which, do not write none silently
            raise ConfigError(KEY, RECORD_OUTPUTS, f"this run's log holds no output layer ({', '.join(OUTPUT_LAYERS)}"
                              f"), only {', '.join(recorded)}; choose those (--populations {','.join(recorded)}) "
                              "or all")
        return outputs
    if choice == RECORD_ALL:
        return [Selected(t, _subsample(run, t, 1.0)) for t in trains]
    assert isinstance(choice, dict)
    for name in choice:
        if name not in recorded:
            have = ", ".join(recorded) or "no spikes (recording.spikes=off?)"
            raise ConfigError(KEY, escaped(name), f"its spikes are not in this run's log, which holds {have}; a run "
                              f"records a population with recording.populations=[{escaped(format_value(name))}, …] "
                              "or recording.populations=all")
    return [Selected(recorded[name], _subsample(run, recorded[name], fraction)) for name, fraction in choice.items()]


__all__ = ["Selected", "parse_populations", "select_populations"]
