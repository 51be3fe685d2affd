"""The final synaptic weights of a run's networks, where something on disk holds them.

**The differential map.** A closed-loop run never changes the DM's weights (it infers with STDP off), so
its final weights are those of the DM checkpoint the run loaded, found exactly as the run found it
(:func:`cerebellum_lab.control.dm_controller.prepare_dm`): ``dm_checkpoint.npz`` in the run folder (checked
against the SHA-256 that ``summary.json``'s ``inputs`` records, where it does), else
the config's ``checkpoint``, else ``<cache_dir>/dm_<fingerprint>.npz`` with the fingerprint of the run's
DM config, babbling settings, robot and seed. A relative path is taken from the working directory, else
from each folder above the run folder (a run made in the repository root names ``runs/cache/dm``). The
checkpoint is checked against the network the config builds (sizes; for the cache, the fingerprint), and
the connectivity (pre, post, delay) is that network's, compiled again from the config and seed: a
checkpoint stores weights only, in the synapses' input order.

**The cerebellum.** It learns online; a closed-loop run leaves its final weights in
``cerebellum_weights.npz`` (:meth:`~cerebellum_lab.control.cb_controller.CerebellarSmithController.outputs`),
checked against the SHA-256 of ``summary.json``'s ``outputs``, on the connectivity the run's config and seed
compile to.  A run folder from before that file existed has none: :func:`find_weights` says so.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from cerebellum_lab.control.dm_controller import DM_IN_RUN  # a run's copy of the DM it loaded
from cerebellum_lab.errors import BadInputError
from cerebellum_lab.export.run_folder import NetworkConfig, RunFolder
from cerebellum_lab.storage.run_dir import sha256_of

#: Two weights closer than this are the same synapse: the engine holds weights in NeMo's Q11.20 fixed point
#: (steps of 2⁻²⁰), and a checkpoint's weight is the compiled one rounded to that grid.
FIXED_POINT_STEP = 2.0**-19


@dataclass(frozen=True)
class ProjectionWeights:
    """One projection's synapses: indices within the pre and post populations, weight, delay, plasticity."""

    network: str
    name: str
    pre_population: str
    post_population: str
    pre: np.ndarray  # int32 [S]
    post: np.ndarray  # int32 [S]
    weight: np.ndarray  # float32 [S], NeMo units (the current one spike adds)
    delay: np.ndarray  # int32 [S], steps of 1 ms
    plastic: np.ndarray  # bool [S]
    source: Path

    @property
    def size(self) -> int:
        return int(self.weight.size)


@dataclass(frozen=True)
class NetworkWeights:
    """The weights found for one network, or why there are none."""

    network: str
    projections: list[ProjectionWeights]
    source: Path | None
    source_sha256: str | None
    missing: str | None = None  # why no weights are exported (None when they are)


def _candidates(relative: str, run_dir: Path) -> list[Path]:
    path = Path(relative)
    if path.is_absolute():
        return [path]
    return [path, *(parent / path for parent in run_dir.resolve().parents)]  # first: from the working directory


def _first_file(relative: str, run_dir: Path) -> Path | None:
    return next((p for p in _candidates(relative, run_dir) if p.is_file()), None)


def _dm_weights(run: RunFolder, network: NetworkConfig) -> NetworkWeights:
    from cerebellum_lab.control.dm_controller import cache_path, dm_setup
    from cerebellum_lab.control.dm_training import load_checkpoint
    from cerebellum_lab.jobs.dm_babbling import babbling_context

    section: dict[str, Any] = dict(network.section)
    compiled, _, _, meta = dm_setup(section, babbling_context(run.config))
    in_run = run.path / DM_IN_RUN
    if in_run.is_file():  # the babbling job's own, or the copy a run keeps of the checkpoint it loaded
        path, same_fingerprint = in_run, False
        kept = (run.summary.get("inputs") or {}).get(DM_IN_RUN) if isinstance(run.summary.get("inputs"), dict) else None
        if isinstance(kept, dict) and kept.get("sha256") not in (None, sha256_of(in_run)):
            return NetworkWeights(network.name, [], in_run, None, f"{in_run} is not the file the run loaded (its "
                                  "SHA-256 differs from summary.json's inputs)")
    elif section.get("checkpoint"):
        path, same_fingerprint = _first_file(str(section["checkpoint"]), run.path), False
        if path is None:
            return NetworkWeights(network.name, [], None, None, f"its checkpoint {section['checkpoint']} is not found")
    else:
        cached = cache_path(section, meta)
        path, same_fingerprint = _first_file(str(cached), run.path), True
        if path is None:
            return NetworkWeights(network.name, [], None, None, f"its cached checkpoint {cached} is not found "
                                  f"(from the working directory or above {run.name})")
    try:
        weights = np.asarray(load_checkpoint(path, meta, require_same_fingerprint=same_fingerprint)["weights"])
    except BadInputError as error:
        return NetworkWeights(network.name, [], path, None, f"{path} does not fit the run's DM ({error})")
    synapses = compiled.synapses
    fixed = ~synapses.plastic  # never changed by learning: the compiled network must give the checkpoint's values
    if np.any(np.abs(weights[fixed] - synapses.weight[fixed]) > FIXED_POINT_STEP):
        return NetworkWeights(network.name, [], path, None, f"the network compiled from the run's config does not "
                              f"fit {path} (its fixed synapses differ: made by another version of the compiler?)")
    return NetworkWeights(network.name, _projections(network, compiled, weights, path), path, sha256_of(path))


def _projections(network: NetworkConfig, compiled: Any, weights: np.ndarray, path: Path) -> list[ProjectionWeights]:
    """The compiled network's synapses, projection by projection, with ``weights`` (in synapse order)."""
    from cerebellum_lab.network.spec import network_spec_from_config

    spec = network_spec_from_config(network.section["network"], key=f"{network.key}.network")
    synapses, projections = compiled.synapses, []
    for name, where in compiled.projections.items():
        projection = spec.projections[name]
        part = where.as_slice()
        pre_start = compiled.populations[projection.pre].start
        post_start = compiled.populations[projection.post].start
        projections.append(ProjectionWeights(
            network.name, name, projection.pre, projection.post,
            (synapses.source[part] - pre_start).astype(np.int32), (synapses.target[part] - post_start).astype(np.int32),
            weights[part].astype(np.float32), synapses.delay[part].astype(np.int32),
            synapses.plastic[part].astype(bool), path))
    return projections


def _cerebellum_weights(run: RunFolder, network: NetworkConfig) -> NetworkWeights:
    from cerebellum_lab.control.cb_controller import CB_WEIGHTS_FORMAT, CB_WEIGHTS_IN_RUN
    from cerebellum_lab.network.compiler import compile_network
    from cerebellum_lab.network.spec import network_spec_from_config
    from cerebellum_lab.storage.file_checks import read_npz

    path = run.path / CB_WEIGHTS_IN_RUN
    if not path.is_file():
        return NetworkWeights(network.name, [], None, None, f"the run folder has no {CB_WEIGHTS_IN_RUN} (a run "
                              "from before runs kept the cerebellum's final weights)")
    kept = (run.summary.get("outputs") or {}).get(CB_WEIGHTS_IN_RUN) if isinstance(run.summary.get("outputs"),
                                                                                   dict) else None
    digest = sha256_of(path)
    if isinstance(kept, dict) and kept.get("sha256") not in (None, digest):
        return NetworkWeights(network.name, [], path, None, f"{path} is not the file the run wrote (its SHA-256 "
                              "differs from summary.json's outputs)")
    arrays = read_npz(path, {"format": ("U", 0), "weights": ("f", 1)})
    if str(arrays["format"]) != CB_WEIGHTS_FORMAT:
        return NetworkWeights(network.name, [], path, None, f"{path} is not a cerebellum-weights file")
    spec = network_spec_from_config(network.section["network"], key=f"{network.key}.network")
    compiled = compile_network(spec, int(run.config["seed"]))
    weights = np.asarray(arrays["weights"])
    if weights.shape != (compiled.n_synapses,):
        return NetworkWeights(network.name, [], path, None, f"{path} holds {weights.size} weights; the run's config "
                              f"compiles to {compiled.n_synapses} synapses")
    return NetworkWeights(network.name, _projections(network, compiled, weights, path), path, digest)


def find_weights(run: RunFolder) -> list[NetworkWeights]:
    """For every network of the run, its final weights, or the reason they cannot be exported."""
    return [_dm_weights(run, network) if network.is_dm else _cerebellum_weights(run, network)
            for network in run.networks]
