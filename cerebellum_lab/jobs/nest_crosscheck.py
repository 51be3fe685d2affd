"""The engine against NEST (issue 28): the same network, the same input spike trains, per-population rates; and
Izhikevich's published firing patterns from both.

**Open loop.** The network job (``cerebellum-lab-network``'s :func:`~cerebellum_lab.jobs.network_run.run_network`,
plasticity off: a frozen network) drives the network with its stimulus on this engine and writes every spike. The
populations the stimulus drives from outside (the MF by their receptive-field currents, the IO by their forced
trains) are then given to NEST as those same spike trains (``SpikeSourceArray``s, each spike at its step + 1 ms,
when NeMo delivers it); every other population runs its own dynamics in NEST, through the network's PyNN script
(:mod:`~cerebellum_lab.interop.pynn_script`, run in a subprocess with ``pyNN.nest``), so the check exercises the
exported script itself. The rates of the populations that are not inputs are the comparison.

**Patterns.** One neuron of each of Izhikevich's (2003) regular spiking, intrinsically bursting, chattering and fast
spiking parameter sets, a constant current of 10, 1 s on each engine: spike counts and the share of inter-spike
intervals under :data:`BURST_ISI_MS` (the bursts).
"""

from __future__ import annotations

import json
import subprocess
import sys
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

#: Izhikevich (2003), Fig. 2: (a, b, c, d) of the four patterns the issue names, driven by I = 10.
PATTERNS = {"regular_spiking": (0.02, 0.2, -65.0, 8.0), "intrinsically_bursting": (0.02, 0.2, -55.0, 4.0),
            "chattering": (0.02, 0.2, -50.0, 2.0), "fast_spiking": (0.1, 0.2, -65.0, 2.0)}
PATTERN_CURRENT = 10.0
#: An inter-spike interval below this is a burst's (ms): chattering's and bursting's intra-burst ISIs are 2–5 ms,
#: fast spiking's regular ones ~9 ms.
BURST_ISI_MS = 6.0


def nest_available() -> str | None:
    """None when NEST and PyNN are installed, else why not (the line a skipped test prints). Found without importing
    them: NEST runs only in subprocesses here (:func:`run_pynn_script`, :func:`nest_pattern`), because NEST loaded
    into a process that holds this package's other native libraries crashed in ``ResetKernel`` (a segmentation
    fault in a pytest worker, measured), while the same calls in a process of their own run."""
    from importlib.util import find_spec

    missing = [name for name in ("nest", "pyNN") if find_spec(name) is None]
    if missing:
        return f"NEST with PyNN is not installed (no {' or '.join(missing)}); pip install -e '.[nest]'"
    return None


def run_pynn_script(script: Path, duration_ms: float, inputs: Path | None, save: Path,
                    python: str = sys.executable, timestep_ms: float = 1.0) -> dict[str, float]:
    """Run an exported script on pyNN.nest in a subprocess: {population: rate (Hz)} from its JSON lines."""
    command = [python, str(script), "nest", "--duration", repr(float(duration_ms)), "--save", str(save),
               "--timestep", repr(float(timestep_ms))]
    if inputs is not None:
        command += ["--inputs", str(inputs)]
    done = subprocess.run(command, capture_output=True, text=True, timeout=3600)
    if done.returncode != 0:
        raise RuntimeError(f"the PyNN script failed ({done.returncode}): {done.stderr.strip().splitlines()[-1:]}")
    rates = {}
    for line in done.stdout.splitlines():
        if line.startswith("{"):
            record = json.loads(line)
            rates[record["population"]] = float(record["rate_hz"])
    return rates


def input_trains(network: Any, spikes: Any, populations: Sequence[str]) -> dict[str, np.ndarray]:
    """The spike trains of ``populations`` from this engine's spikes (``steps``, ``neurons``), as the script takes
    them: each spike at its step + 1 ms (a neuron that fires in NeMo's step t, the interval (t, t + 1] ms in NEST,
    is stamped t + 1 there), neurons numbered within their population."""
    steps, neurons = np.asarray(spikes["steps"]), np.asarray(spikes["neurons"])
    trains: dict[str, np.ndarray] = {}
    for name in populations:
        r = network.populations[name]
        inside = (neurons >= r.start) & (neurons < r.stop)
        trains[f"{name}/times_ms"] = steps[inside].astype(np.float64) + 1.0
        trains[f"{name}/neurons"] = (neurons[inside] - r.start).astype(np.int64)
    return trains


#: The stimulus of each shipped network for the check (the network job's, ``configs/network_run.yaml``, drives the
#: cerebellum's MF and IO; the DM's input layer takes the same receptive-field code, its output runs free).
STIMULI = {"differential_map": ["~stimulus.gaussian.MF", "+stimulus.gaussian.input={amplitude: 40.0, width: 1.0}",
                                   "~stimulus.forced_rate.IO"]}


def open_loop(network_name: str, seconds: float, seed: int, out: Path, python: str = sys.executable
              ) -> list[dict[str, Any]]:
    """The per-population rates of ``network_name`` on both engines with the same input trains (module docstring);
    one record per population: ``{"population", "rate_hz": {"numba", "nest"}, "input"}``."""
    from cerebellum_lab.interop.pynn_script import write_pynn_script
    from cerebellum_lab.jobs.network_run import network_config, run_network
    from cerebellum_lab.network.compiler import compile_network
    from cerebellum_lab.network.spec import network_spec_from_config
    from cerebellum_lab.storage.atomic_files import write_npz_atomic

    iterations = max(1, int(round(seconds / 0.08)))
    config = network_config([f"network={network_name}", f"iterations={iterations}", "learn=false",
                             "progress=false", f"seed={seed}", *STIMULI.get(network_name, [])])
    summary = run_network(config, out / "numba")
    network = compile_network(network_spec_from_config(config.network), seed)  # the network the job ran
    driven = sorted({*(config.stimulus.get("gaussian") or {}), *(config.stimulus.get("forced_rate") or {})})
    spikes = np.load(out / "numba" / "spikes.npz", allow_pickle=False)
    write_npz_atomic(out / "inputs.npz", input_trains(network, spikes, driven))
    script, _ = write_pynn_script(network, out / f"{network_name}.py", f"network={network_name}, seed {seed}")
    duration = iterations * int(config.steps_per_iteration)
    nest_rates = run_pynn_script(script, duration, out / "inputs.npz", out / "nest_spikes.npz", python)
    return [{"population": name, "rate_hz": {"numba": round(float(summary["rates_hz"][name]), 4),
                                              "nest": nest_rates.get(name)}, "input": name in driven}
            for name in network.populations]


def numba_pattern(parameters: tuple[float, float, float, float], duration_ms: int = 1000) -> np.ndarray:
    """Spike times (ms) of one Izhikevich neuron of ``parameters`` at a constant current on this engine."""
    from cerebellum_lab.network.arrays import NeuronArrays, SynapseArrays
    from cerebellum_lab.network.engine import Simulation

    a, b, c, d = parameters
    neurons = NeuronArrays.create([a], [b], [c], [d], [-65.0], [b * -65.0], [PATTERN_CURRENT])
    empty = SynapseArrays.create(np.zeros(0), np.zeros(0), np.ones(0), np.zeros(0), np.zeros(0, bool))
    spikes = Simulation(neurons, empty).run(duration_ms)
    return np.asarray(spikes.steps, float)


#: One Izhikevich neuron in NEST, in a process of its own (:func:`nest_available` says why): argv[1] is a JSON list
#: (a, b, c, d, I, duration ms, resolution ms); it prints the spike times as a JSON list.
_NEST_NEURON = """
import json, sys
import nest
a, b, c, d, current, duration, resolution = json.loads(sys.argv[1])
nest.set_verbosity("M_ERROR")
nest.resolution = resolution
cell = nest.Create("izhikevich", params={"a": a, "b": b, "c": c, "d": d, "I_e": current, "V_m": -65.0,
                                         "U_m": b * -65.0})
recorder = nest.Create("spike_recorder")
nest.Connect(cell, recorder)
nest.Simulate(duration)
print(json.dumps([float(t) for t in recorder.get("events")["times"]]))
"""


def nest_pattern(parameters: tuple[float, float, float, float], duration_ms: float = 1000.0,
                 resolution_ms: float = 1.0, python: str = sys.executable) -> np.ndarray:
    """The same neuron in NEST's ``izhikevich``, in a subprocess (NEST must be installed)."""
    arguments = json.dumps([*map(float, parameters), PATTERN_CURRENT, float(duration_ms), float(resolution_ms)])
    done = subprocess.run([python, "-c", _NEST_NEURON, arguments], capture_output=True, text=True, timeout=600)
    if done.returncode != 0:
        raise RuntimeError(f"NEST's izhikevich failed ({done.returncode}): {done.stderr.strip().splitlines()[-1:]}")
    return np.asarray(json.loads(done.stdout.strip().splitlines()[-1]), float)


def pattern_measures(times_ms: np.ndarray) -> dict[str, float]:
    """The spike count and the share of inter-spike intervals under :data:`BURST_ISI_MS` (0 for regular firing)."""
    isi = np.diff(np.sort(times_ms))
    return {"spikes": int(len(times_ms)), "burst_isi_share": float(np.mean(isi < BURST_ISI_MS)) if len(isi) else 0.0}


def firing_patterns() -> list[dict[str, Any]]:
    """Each pattern's measures on both engines: ``{"pattern", "numba": {...}, "nest": {...}}``."""
    return [{"pattern": name, "numba": pattern_measures(numba_pattern(p)), "nest": pattern_measures(nest_pattern(p))}
            for name, p in PATTERNS.items()]


def rates_agree(record: dict[str, Any], relative: float = 0.10, absolute_hz: float = 2.0) -> bool:
    """Whether two engines' rates agree within ``relative`` of the larger, or ``absolute_hz`` where rates are low."""
    a, b = record["rate_hz"]["numba"], record["rate_hz"]["nest"]
    return b is not None and abs(a - b) <= max(relative * max(a, b), absolute_hz)


__all__ = ["PATTERNS", "firing_patterns", "input_trains", "nest_available", "open_loop", "rates_agree",
           "run_pynn_script"]
