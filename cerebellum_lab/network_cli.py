"""``cerebellum-lab-network``: build a network from YAML, drive it, print firing rates per population.

    cerebellum-lab-network                                  # the paper's cerebellum, 50 iterations
    cerebellum-lab-network network.populations.PC.bias=-60 iterations=20
    cerebellum-lab-network -m seed=0,1,2                   # a sweep, one folder per job

Each run writes ``config.yaml`` (the resolved config), ``summary.json`` (rates, sizes, timing) and
``spikes.npz`` (step, neuron of every spike) into its folder under ``runs/network/``.
"""

from __future__ import annotations

import json
import sys
import time
from pathlib import Path
from typing import Any

import hydra
import numpy as np
from hydra.core.hydra_config import HydraConfig
from omegaconf import DictConfig, OmegaConf
from tqdm import tqdm

from cerebellum_lab.errors import ConfigError, bad_input_exits, run_with_clear_errors
from cerebellum_lab.network.coding import GaussianEncoder, firing_rates_hz, regular_spike_mask
from cerebellum_lab.network.compiler import CompiledNetwork, compile_network
from cerebellum_lab.network.spec import network_spec_from_config, register_configs
from cerebellum_lab.paths import CONFIG_DIR
from cerebellum_lab.rng import named_rng


def _check_stimulus(config: DictConfig, network: CompiledNetwork) -> None:
    for kind in ("gaussian", "forced_rate"):
        for population in config.stimulus.get(kind) or {}:
            if population not in network.populations:
                raise ConfigError(
                    f"stimulus.{kind}.{population}",
                    f"unknown population; the network has {sorted(network.populations)}",
                )
    for population, settings in (config.stimulus.get("forced_rate") or {}).items():
        if not 0.0 <= float(settings.p_active) <= 1.0:
            raise ConfigError(f"stimulus.forced_rate.{population}.p_active", "a probability must be in [0, 1]")
        if not 0.0 <= float(settings.rate_hz) <= 1000.0:
            raise ConfigError(f"stimulus.forced_rate.{population}.rate_hz", "a rate must be in [0, 1000] Hz")
    if int(config.iterations) < 1:
        raise ConfigError("iterations", f"{config.iterations} is not allowed; at least 1 iteration")
    if not 1 <= int(config.steps_per_iteration) <= 10_000:
        raise ConfigError("steps_per_iteration", "must be in 1 … 10000 steps")


def run_network(config: DictConfig, output_dir: Path | None = None) -> dict[str, Any]:
    """Run the network job described by ``config`` (see configs/network_run.yaml)."""
    spec = network_spec_from_config(config.network)
    started = time.perf_counter()
    network = compile_network(spec, int(config.seed))
    compile_s = time.perf_counter() - started
    _check_stimulus(config, network)
    simulation = network.new_simulation()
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
    for _ in tqdm(range(int(config.iterations)), desc=f"{spec.name}", unit="it", disable=not config.progress,
                  file=sys.stderr):
        istim.fill(np.nan)
        fstim.fill(False)
        for name, encoder in encoders.items():
            for assembly in network.assemblies[name].values():
                istim[:, assembly.as_slice()] = encoder.currents(rng.random())
        for name, settings in (config.stimulus.get("forced_rate") or {}).items():
            for assembly in network.assemblies[name].values():
                if rng.random() < float(settings.p_active):
                    phase = rng.random(assembly.size) * 1000.0 / max(float(settings.rate_hz), 1e-9)
                    fstim[:, assembly.as_slice()] = regular_spike_mask(
                        float(settings.rate_hz), n_steps, assembly.size, phase
                    )
        if float(config.stimulus.noise_std) > 0:
            given = np.where(np.isnan(istim), network.neurons.bias[None, :], istim)
            istim[:] = given + rng.normal(0.0, float(config.stimulus.noise_std), istim.shape).astype(np.float32)
        spikes = simulation.run(n_steps, istim, fstim, learn=bool(config.learn))
        if config.learn and network.stdp.enabled:
            simulation.apply_stdp(1.0)
        counts += spikes.counts
        steps.append(spikes.steps)
        neurons.append(spikes.neurons)
    run_s = time.perf_counter() - started
    total_steps = n_steps * int(config.iterations)
    rates = firing_rates_hz(counts, total_steps)
    summary = {
        "network": network.summary(),
        "seed": int(config.seed),
        "iterations": int(config.iterations),
        "simulated_s": total_steps * 1e-3,
        "compile_s": compile_s,
        "wall_s": run_s,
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
        output_dir.mkdir(parents=True, exist_ok=True)
        (output_dir / "config.yaml").write_text(OmegaConf.to_yaml(config, resolve=True))
        (output_dir / "summary.json").write_text(json.dumps(summary, indent=2))
        np.savez_compressed(
            output_dir / "spikes.npz",
            steps=np.concatenate(steps).astype(np.int32),
            neurons=np.concatenate(neurons).astype(np.int32),
        )
    return summary


def format_rates(summary: dict[str, Any]) -> str:
    """The table the command prints."""
    lines = [f"{'population':<12}{'neurons':>8}{'rate (Hz)':>12}"]
    for name, rate in summary["rates_hz"].items():
        lines.append(f"{name:<12}{summary['network']['populations'][name]:>8}{rate:>12.1f}")
    lines.append(
        f"{summary['network']['neurons']} neurons, {summary['network']['synapses']} synapses "
        f"({summary['network']['plastic_synapses']} plastic), {summary['simulated_s']:.2f} s simulated "
        f"in {summary['wall_s']:.2f} s"
    )
    return "\n".join(lines)


PROG = "cerebellum-lab-network"
register_configs()


@hydra.main(config_path=str(CONFIG_DIR), config_name="network_run", version_base="1.3")
def _hydra_main(config: DictConfig) -> None:
    output_dir = Path(HydraConfig.get().runtime.output_dir)
    with bad_input_exits(PROG):
        summary = run_network(config, output_dir)
    print(format_rates(summary))
    print(f"run folder: {output_dir}")


def main() -> None:
    run_with_clear_errors(_hydra_main, prog=PROG)


if __name__ == "__main__":
    main()
