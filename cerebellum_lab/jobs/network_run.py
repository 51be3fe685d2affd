"""The network job of ``cerebellum-lab-network``: build a network from its YAML, drive it with the paper's
input code, and write its firing rates per population (``summary.json``) and every spike (``spikes.npz``).

The command (:mod:`cerebellum_lab.apps.network`) checks the job's config (:func:`check_network_job`) before
anything is written and hands the composed config to :func:`run_network`.
"""

from __future__ import annotations

import sys
import time
from pathlib import Path
from typing import Any

import numpy as np
from omegaconf import DictConfig, OmegaConf
from tqdm import tqdm

from cerebellum_lab.config.validate import thread_policy, validate_seed
from cerebellum_lab.errors import ConfigError
from cerebellum_lab.jobs.job_checks import add_networks
from cerebellum_lab.mappings import plain
from cerebellum_lab.network.coding import GaussianEncoder, firing_rates_hz, regular_spike_mask
from cerebellum_lab.network.compiler import compile_network
from cerebellum_lab.network.engine import Simulation
from cerebellum_lab.network.spec import network_spec_from_config
from cerebellum_lab.rng import named_rng
from cerebellum_lab.runtime.interrupt import STOP
from cerebellum_lab.runtime.resources import Footprint, limits_from_config
from cerebellum_lab.storage import run_dir as rd


def _whole(value: Any, key: str, low: int, high: int) -> int:
    if isinstance(value, bool) or not isinstance(value, int) or not low <= value <= high:
        raise ConfigError(key, value, f"must be an integer in {low} … {high}")
    return value


def _in_range(value: Any, key: str, low: float, high: float, unit: str) -> None:
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not low <= value <= high:
        raise ConfigError(key, value, f"must be a number in [{low:g}, {high:g}]{unit}")


def check_network_job(plain: dict[str, Any]) -> None:
    """Everything ``run_network`` needs of its config, checked before any work (the preflight calls it)."""
    validate_seed(plain.get("seed"))
    thread_policy(plain.get("engine"))
    for switch in ("learn", "progress"):
        if not isinstance(plain.get(switch), bool):
            raise ConfigError(switch, plain.get(switch), "must be true or false")
    limits = limits_from_config(plain.get("limits"))
    iterations = _whole(plain.get("iterations"), "iterations", 1, 10**9)
    steps = _whole(plain.get("steps_per_iteration"), "steps_per_iteration", 1, 10_000)
    spec = network_spec_from_config(plain["network"])
    if (plain.get("export") or {}).get("pynn") is not None:  # an export runs nothing: no stimulus, no run's size
        check_export(plain, spec)
        return
    stimulus = plain.get("stimulus")
    if not isinstance(stimulus, dict):
        raise ConfigError("stimulus", stimulus, "must be a mapping with gaussian, forced_rate and noise_std")
    for kind in ("gaussian", "forced_rate"):
        entries = stimulus.get(kind) or {}
        if not isinstance(entries, dict):
            raise ConfigError(f"stimulus.{kind}", entries, "must be a mapping {population: settings}")
        for population, settings in entries.items():
            if population not in spec.populations:
                raise ConfigError(f"stimulus.{kind}.{population}",
                                  f"unknown population; the network has {sorted(spec.populations)}")
            if not isinstance(settings, dict):
                raise ConfigError(f"stimulus.{kind}.{population}", settings, "must be a mapping of settings")
            names = ("amplitude", "width") if kind == "gaussian" else ("rate_hz", "p_active")
            unknown = sorted(set(settings) - set(names))
            if unknown:
                raise ConfigError(f"stimulus.{kind}.{population}.{unknown[0]}", settings[unknown[0]],
                                  f"unknown key; choose from {', '.join(names)}")
            for name in names:
                if name not in settings:
                    raise ConfigError(f"stimulus.{kind}.{population}.{name}", "is missing")
    for population, settings in (stimulus.get("gaussian") or {}).items():
        _in_range(settings["amplitude"], f"stimulus.gaussian.{population}.amplitude", -1e4, 1e4, "")
        _in_range(settings["width"], f"stimulus.gaussian.{population}.width", 1e-6, 1e6, "")
    for population, settings in (stimulus.get("forced_rate") or {}).items():
        _in_range(settings["p_active"], f"stimulus.forced_rate.{population}.p_active", 0.0, 1.0, " (a probability)")
        _in_range(settings["rate_hz"], f"stimulus.forced_rate.{population}.rate_hz", 0.0, 1000.0, " Hz")
    _in_range(stimulus.get("noise_std"), "stimulus.noise_std", 0.0, 1e4, " (NeMo current units)")
    fp = Footprint()
    add_networks({"network": plain["network"]}, float(iterations) * steps, fp, ("iterations", iterations))
    n = sum(p.size for p in spec.populations.values())
    # per-iteration stimulus buffers (float32 + bool per neuron and step) and the spikes kept (≤ 1 per ms)
    fp.add_memory("steps_per_iteration", steps, steps * n * 5.0, "the stimulus buffers of one iteration")
    fp.add_memory("iterations", iterations, float(iterations) * steps * n * 8.0 * 0.1, "the spikes kept")
    fp.check(limits)


def check_export(plain: dict[str, Any], spec: Any) -> None:
    """``export.pynn``: a new .py file, and a network PyNN's Izhikevich cells can say (one line naming the key)."""
    from cerebellum_lab.interop.pynn_script import check_pynn_target

    target = (plain.get("export") or {}).get("pynn")
    if target is None:
        return
    check_pynn_target(target)
    for name, population in spec.populations.items():
        if population.neuron.dynamics != "izhikevich":
            raise ConfigError(f"network.populations.{name}.neuron.model", population.neuron.name, "the PyNN export "
                              "writes PyNN's Izhikevich cells: a model with Izhikevich's dynamics only")


def export_pynn(config: DictConfig) -> dict[str, Any]:
    """Write the network's PyNN script (``export.pynn``) and its data file instead of running it."""
    from cerebellum_lab.interop.pynn_script import check_pynn_target, write_pynn_script

    target = check_pynn_target(config.export.pynn)
    network = compile_network(network_spec_from_config(config.network), int(config.seed))
    script, data = write_pynn_script(network, target, f"network={network.name}, seed {int(config.seed)}")
    return {"job": "network_export", "network": network.summary(), "seed": int(config.seed), "pynn_script": str(script),
            "pynn_data": str(data)}


def _draw_stimulus(config: DictConfig, network: Any, encoders: dict[str, GaussianEncoder], rng: np.random.Generator,
                   istim: np.ndarray, fstim: np.ndarray) -> None:
    """One iteration's stimulus (``stimulus.*``) into ``istim`` and ``fstim``: each Gaussian-coded assembly's
    current for a uniform value, each forced assembly's regular train with probability ``p_active``, noise."""
    n_steps = istim.shape[0]
    istim.fill(np.nan)
    fstim.fill(False)
    for name, encoder in encoders.items():
        for assembly in network.assemblies[name].values():
            istim[:, assembly.as_slice()] = encoder.currents(rng.random())
    for name, settings in (config.stimulus.get("forced_rate") or {}).items():
        for assembly in network.assemblies[name].values():
            if rng.random() < float(settings.p_active):
                phase = rng.random(assembly.size) * 1000.0 / max(float(settings.rate_hz), 1e-9)
                fstim[:, assembly.as_slice()] = regular_spike_mask(float(settings.rate_hz), n_steps, assembly.size,
                                                                   phase)
    if float(config.stimulus.noise_std) > 0:
        given = np.where(np.isnan(istim), network.neurons.bias[None, :], istim)
        istim[:] = given + rng.normal(0.0, float(config.stimulus.noise_std), istim.shape).astype(np.float32)


def network_config(overrides: list[str]) -> DictConfig:
    """The network job's config (``configs/network_run.yaml``) with ``overrides``, composed as the command does."""
    from hydra import compose, initialize_config_dir

    from cerebellum_lab.config.schema import register_schemas
    from cerebellum_lab.paths import CONFIG_DIR

    register_schemas()
    with initialize_config_dir(str(CONFIG_DIR), version_base="1.3"):
        return compose("network_run", overrides)


def run_network(config: DictConfig, output_dir: Path | None = None) -> dict[str, Any]:
    """Run the network job described by ``config`` (see configs/network_run.yaml)."""
    spec = network_spec_from_config(config.network)
    started = time.perf_counter()
    network = compile_network(spec, int(config.seed))
    compile_s = time.perf_counter() - started
    threads = thread_policy(plain(config).get("engine")).for_network(network.n_neurons)
    simulation = Simulation.from_network(network, threads=threads)
    n_steps, n = int(config.steps_per_iteration), network.n_neurons
    rng = named_rng(int(config.seed), "stimulus")
    encoders = {
        name: GaussianEncoder(0.0, 1.0, spec.populations[name].assembly_size, float(s.amplitude), float(s.width))
        for name, s in (config.stimulus.get("gaussian") or {}).items()
    }
    counts = np.zeros(n, np.int64)
    steps, neurons = [], []
    istim = np.empty((n_steps, n), np.float32)
    fstim = np.zeros((n_steps, n), np.bool_)
    started = time.perf_counter()
    done, first_s = 0, 0.0
    for _ in tqdm(range(int(config.iterations)), desc=f"{spec.name}", unit="it", disable=not config.progress,
                  file=sys.stderr):
        if STOP:  # SIGINT / SIGTERM: keep the iterations done so far
            break
        _draw_stimulus(config, network, encoders, rng, istim, fstim)
        spikes = simulation.run(n_steps, istim, fstim, learn=bool(config.learn))
        if config.learn and any(table.enabled for table in network.stdp):
            simulation.apply_stdp(1.0)
        counts += spikes.counts
        steps.append(spikes.steps)
        neurons.append(spikes.neurons)
        done += 1
        if done == 1:  # the first iteration compiles the kernels (seconds): the rest is the network's speed
            first_s = time.perf_counter() - started
    run_s = time.perf_counter() - started
    total_steps = n_steps * max(done, 1)
    rates = firing_rates_hz(counts, total_steps)
    summary = {
        "job": "network",
        "network": network.summary(),
        "seed": int(config.seed),
        "iterations": done,
        "interrupted": STOP.signum is not None and done < int(config.iterations),
        "simulated_s": total_steps * 1e-3,
        "compile_s": compile_s,
        "wall_s": run_s,
        # after the first iteration, which compiles the kernels: the network's own speed
        "wall_s_after_first_iteration": run_s - first_s,
        "wall_s_per_simulated_s": (run_s - first_s) / (n_steps * (done - 1) * 1e-3) if done > 1 else None,
        "engine_threads": threads,
        "rates_hz": {name: float(rates[s.as_slice()].mean()) for name, s in network.populations.items()},
        "assembly_rates_hz": {
            name: {a: float(rates[s.as_slice()].mean()) for a, s in assemblies.items()}
            for name, assemblies in network.assemblies.items()
        },
        "weights": {
            name: {"mean": float(simulation.weights[s.as_slice()].mean()) if s.size else 0.0,
                   "min": float(simulation.weights[s.as_slice()].min()) if s.size else 0.0,
                   "max": float(simulation.weights[s.as_slice()].max()) if s.size else 0.0}
            for name, s in network.projections.items()
        },
    }
    if output_dir is not None:
        rd.write_text_atomic(output_dir / "config.yaml", OmegaConf.to_yaml(config, resolve=True))
        rd.write_npz_atomic(output_dir / "spikes.npz", {
            "steps": np.concatenate(steps).astype(np.int32) if steps else np.zeros(0, np.int32),
            "neurons": np.concatenate(neurons).astype(np.int32) if neurons else np.zeros(0, np.int32)})
        rd.write_summary(output_dir, summary)
    return summary


def format_rates(summary: dict[str, Any]) -> str:
    """The table the command prints."""
    lines = [f"{'population':<12}{'neurons':>8}{'rate (Hz)':>12}"]
    for name, rate in summary["rates_hz"].items():
        lines.append(f"{name:<12}{summary['network']['populations'][name]:>8}{rate:>12.1f}")
    lines.append(
        f"{summary['network']['neurons']} neurons, {summary['network']['synapses']} synapses "
        f"({summary['network']['plastic_synapses']} plastic), {summary['simulated_s']:.2f} s simulated "
        f"in {summary['wall_s']:.2f} s on {summary['engine_threads']} thread(s)"
        + (f"; {summary['wall_s_per_simulated_s']:.3f} s per simulated s after the first iteration's compilation"
           if summary["wall_s_per_simulated_s"] is not None else "")
    )
    return "\n".join(lines)
