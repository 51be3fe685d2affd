"""``cerebellum-lab-network``: build a network from YAML, drive it, print firing rates per population.

    cerebellum-lab-network                                  # the paper's cerebellum, 50 iterations
    cerebellum-lab-network network.populations.PC.bias=-60 iterations=20
    cerebellum-lab-network -m seed=0,1,2                   # a sweep, one folder per job
    cerebellum-lab-network network=cerebellum export.pynn=cerebellum.py   # a PyNN script: python cerebellum.py nest

Each run writes ``config.yaml`` (the resolved config), ``summary.json`` (rates, sizes, timing) and
``spikes.npz`` (step, neuron of every spike) into its folder under ``runs/network/``.
"""

from __future__ import annotations

from pathlib import Path

import hydra
from hydra.core.hydra_config import HydraConfig
from omegaconf import DictConfig

from cerebellum_lab.apps.hydra_start import load_plugins_at_import, start_hydra_app
from cerebellum_lab.config.sweep_cores import share_cores_in_sweeps
from cerebellum_lab.console import report
from cerebellum_lab.guards.one_line import bad_input_exits
from cerebellum_lab.jobs.network_run import check_network_job, export_pynn, format_rates, run_network
from cerebellum_lab.paths import CONFIG_SEARCH_PATH
from cerebellum_lab.runtime.interrupt import STOP, RunInterruptedError, stop_at_safe_points
from cerebellum_lab.storage.run_dir import write_summary

PROG = "cerebellum-lab-network"
load_plugins_at_import()  # the schemas with the installed packages' connectors, neuron models and rules


@hydra.main(config_path=CONFIG_SEARCH_PATH, config_name="network_run", version_base="1.3")
def _hydra_main(config: DictConfig) -> None:
    output_dir = Path(HydraConfig.get().runtime.output_dir)
    share_cores_in_sweeps(config)
    with bad_input_exits(PROG, run_folder=output_dir), stop_at_safe_points():
        if config.export.pynn is not None:
            exported = export_pynn(config)
            write_summary(output_dir, exported)  # the export's provenance beside the run's config and log
            report(f"PyNN script: {exported['pynn_script']} (its connections: {exported['pynn_data']}); run it with "
                   f"`python {exported['pynn_script']} nest`", f"run folder: {output_dir}")
            return
        summary = run_network(config, output_dir)
        report(format_rates(summary), f"run folder: {output_dir}")
        if summary["interrupted"]:
            raise RunInterruptedError(STOP.signum or 2, f"{summary['iterations']} iterations kept in {output_dir}")


def main() -> None:
    # job_name "network_cli": the Hydra log's name, as before the apps had a package of their own
    start_hydra_app(PROG, _hydra_main, "network_run", check_network_job, "network_cli")


if __name__ == "__main__":
    main()
