"""The files a bad-input case needs, made in the case's empty folder: ``MAKERS[name](folder) -> path``.

Checkpoints are made from a real (untrained) DM of the default config, so that each damaged variant
differs from a good one in exactly the way its name says.
"""

from __future__ import annotations

import json
import shutil
from collections.abc import Callable
from functools import lru_cache
from pathlib import Path

import numpy as np
import yaml

from tests.conftest import NEMO_CASES


def _write(path: Path, text: str) -> Path:
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(text, encoding="utf-8")
    return path


def text_file(folder: Path) -> Path:
    return _write(folder / "notes.txt", "not a folder, not a checkpoint\n")


def empty_folder(folder: Path) -> Path:
    (folder / "empty").mkdir()
    return folder / "empty"


def earlier_run(folder: Path) -> Path:
    run = folder / "earlier"
    _write(run / "summary.json", json.dumps({"job": "servo", "mean_max_deviation_mm": 1.0}) + "\n")
    _write(run / "config.yaml", "seed: 0\n")
    _write(run / ".hydra" / "config.yaml", "seed: 0\n")
    (run / "log.mcap").write_bytes(b"\x89MCAP0\r\n" + b"\0" * 64)
    return run


def earlier_sweep(folder: Path) -> Path:
    sweep = folder / "sweep"
    _write(sweep / "multirun.yaml", "hydra: {}\n")
    _write(sweep / "0_radial_jacobian_seed0" / "summary.json", "{}\n")
    return sweep


def user_configs(folder: Path) -> Path:
    """A user's config folder with broken YAML files in the network and task groups."""
    root = folder / "user_configs"
    _write(root / "network" / "broken.yaml", "name: broken\npopulations:\n  PC: {neuron: [a: 1\n")
    _write(root / "network" / "duplicate.yaml", "name: duplicate\npopulations: {}\npopulations: {}\n")
    _write(root / "network" / "python_tag.yaml", "name: !!python/object/apply:os.system ['true']\n")
    _write(root / "task" / "broken.yaml", "name: radial\nspeed: : 0.02\n")
    _write(root / "network" / "old_schema.yaml", "defaults:\n  - network_schema\n  - _self_\nname: old\n")
    return root


@lru_cache(maxsize=1)
def _dm_checkpoint_arrays() -> dict[str, np.ndarray]:
    """The arrays of an untrained DM's checkpoint for the default config (made once per session)."""
    from hydra import compose, initialize_config_dir
    from omegaconf import OmegaConf

    from cerebellum_lab.config.schema import register_schemas
    from cerebellum_lab.control import load_plugins
    from cerebellum_lab.control.differential_map import DifferentialMap
    from cerebellum_lab.control.dm_controller import build_babbling_arm, dm_setup
    from cerebellum_lab.control.dm_training import BabblingTrainer
    from cerebellum_lab.jobs.dm_babbling import babbling_context
    from cerebellum_lab.paths import CONFIG_DIR

    register_schemas()
    load_plugins()
    with initialize_config_dir(str(CONFIG_DIR), version_base="1.3"):
        plain = OmegaConf.to_container(compose("config", ["controller=dm", "progress=false"]), resolve=True)
    ctx = babbling_context(plain)
    network, coding, settings, meta = dm_setup(plain["controller"], ctx)
    trainer = BabblingTrainer(DifferentialMap(network, coding, ctx.seed), build_babbling_arm(ctx), settings, ctx.seed,
                              meta)
    return trainer.checkpoint_arrays()


def _checkpoint(folder: Path, name: str, change: Callable[[dict[str, np.ndarray]], None] | None = None,
) -> Path:
    arrays = dict(_dm_checkpoint_arrays())
    if change is not None:
        change(arrays)
    path = folder / name
    np.savez(path, **arrays)  # np.savez pickles object arrays: the object-array case relies on it
    return path


def _meta(arrays: dict[str, np.ndarray]) -> dict:
    return json.loads(str(arrays["meta"]))


def dm_checkpoint(folder: Path) -> Path:
    return _checkpoint(folder, "dm.npz")


def dm_checkpoint_huge_network(folder: Path) -> Path:
    """25 kB that name a DM of 10⁹ neurons per assembly: must be refused before it is built."""
    def change(arrays):
        meta = _meta(arrays)
        population = next(iter(meta["controller"]["network"]["populations"]))
        meta["controller"]["network"]["populations"][population]["assembly_size"] = 10**9
        arrays["meta"] = np.array(json.dumps(meta))
    return _checkpoint(folder, "huge.npz", change)


def dm_checkpoint_wrong_shape(folder: Path) -> Path:
    def change(arrays):
        arrays["weights"] = arrays["weights"][:-3]
    return _checkpoint(folder, "short.npz", change)


def other_format_checkpoint(folder: Path) -> Path:
    def change(arrays):
        arrays["format"] = np.array("someone_else.weights/7")
    return _checkpoint(folder, "other.npz", change)


def checkpoint_bad_meta(folder: Path) -> Path:
    def change(arrays):
        arrays["meta"] = np.array("{not json")
    return _checkpoint(folder, "bad_meta.npz", change)


def checkpoint_object_array(folder: Path) -> Path:
    def change(arrays):
        arrays["weights"] = np.array([{"w": 1}], dtype=object)
    return _checkpoint(folder, "objects.npz", change)


def other_config_checkpoint(folder: Path) -> Path:
    """A checkpoint of the same network made with another babbling configuration (fingerprint)."""
    def change(arrays):
        meta = _meta(arrays)
        meta["fingerprint"] = "0123456789abcdef"
        arrays["meta"] = np.array(json.dumps(meta))
    return _checkpoint(folder, "other_config.npz", change)


def npy_named_npz(folder: Path) -> Path:
    path = folder / "weights.npz"
    with open(path, "wb") as f:
        np.save(f, np.zeros(10))
    return path


def truncated_checkpoint(folder: Path) -> Path:
    path = dm_checkpoint(folder)
    data = path.read_bytes()
    path.write_bytes(data[: len(data) // 2])
    return path


def nemo_case(folder: Path) -> Path:
    return Path(shutil.copy(NEMO_CASES / "izh2003.npz", folder / "case.npz"))


def truncated_nemo_case(folder: Path) -> Path:
    path = nemo_case(folder)
    data = path.read_bytes()
    path.write_bytes(data[: len(data) // 3])
    return path


def nemo_case_missing_keys(folder: Path) -> Path:
    path = folder / "case.npz"
    np.savez(path, steps=np.array(10))
    return path


def _paper_run(folder: Path, summary_text: str | None = None, rasters: str | None = None) -> Path:
    run = folder / "paper_run"
    summary = {"job": "paper", "experiment": "radial", "without_cb": {}, "with_cb": {}, "reduction": {},
               "dcn_rasters": rasters}
    _write(run / "summary.json", summary_text if summary_text is not None else json.dumps(summary))
    for phase in ("without_cb", "with_cb"):
        _write(run / phase / "summary.json", json.dumps({"job": "servo", "reaches": []}))
        (run / phase / "log.mcap").write_bytes(b"this is not an mcap file" * 10)
    return run


def paper_run(folder: Path) -> Path:
    return _paper_run(folder)


paper_run_garbage_mcap = paper_run


def paper_run_garbage_summary(folder: Path) -> Path:
    return _paper_run(folder, summary_text="{not json")


def paper_run_rasters_outside(folder: Path) -> Path:
    _write(folder / "outside.npz", "secret")
    return _paper_run(folder, rasters="../outside.npz")




def user_configs_binary(folder: Path) -> Path:
    root = user_configs(folder)
    (root / "network" / "binary.yaml").write_bytes(b"name: \xff\xfe\x00binary\n")
    return root


def nemo_case_tiny_reward(folder: Path) -> Path:
    """The DM case with rewards below NeMo's fixed-point resolution (they would round to 0)."""
    with np.load(NEMO_CASES / "dm_symmetric.npz", allow_pickle=False) as data:
        arrays = {k: data[k] for k in data.files}
    arrays["stdp_apply_reward"] = np.full_like(arrays["stdp_apply_reward"], 1e-12)
    path = folder / "tiny_reward.npz"
    np.savez(path, **arrays)
    return path


def _add_crafted_member(path: Path, name: str) -> None:
    """Append to the zip at ``path`` a member whose .npy header declares 80 GB over 64 bytes of data."""
    import io
    import zipfile

    header = io.BytesIO()
    np.lib.format.write_array_header_1_0(header, {"descr": "<f8", "fortran_order": False, "shape": (10**10,)})
    with zipfile.ZipFile(path, "a") as archive:
        archive.writestr(f"{name}.npy", header.getvalue() + b"\0" * 64)


def npz_bomb(folder: Path) -> Path:
    """A few hundred bytes whose .npy header declares 80 GB: numpy would allocate what the header says."""
    path = folder / "bomb.npz"
    _add_crafted_member(path, "istim")
    return path


def dm_checkpoint_nan_meta(folder: Path) -> Path:
    def change(arrays):
        meta = _meta(arrays)
        meta["robot"]["control_period"] = float("nan")
        arrays["meta"] = np.array(json.dumps(meta))
    return _checkpoint(folder, "nan_meta.npz", change)


def sweep_garbage_summary(folder: Path) -> Path:
    sweep = earlier_sweep(folder)
    _write(sweep / "1_radial_jacobian_seed1" / "summary.json", "{not json")
    return sweep


def _sweep(folder: Path, jobs: list[tuple[str | bytes, dict]]) -> Path:
    """A sweep folder of jobs (``.hydra/overrides.yaml`` text, summary) as aggregate reads them."""
    sweep = folder / "sweep"
    for number, (overrides, summary) in enumerate(jobs):
        job = sweep / f"{number}_radial_dm_cb_seed{number}"
        path = job / ".hydra" / "overrides.yaml"
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_bytes(overrides if isinstance(overrides, bytes) else overrides.encode())
        _write(job / "summary.json", json.dumps(summary))
    return sweep


_PAPER_JOB = {"job": "paper", "seed": 0, "trained_cb": {"mean_max_deviation_mm": 5.0},
              "untrained_cb": {"mean_max_deviation_mm": 6.0}}


def _with_overrides(text: str | bytes) -> Callable[[Path], Path]:
    """A maker of a two-job sweep whose second job's overrides file holds ``text``."""
    def make(folder: Path) -> Path:
        return _sweep(folder, [("- seed=0\n", _PAPER_JOB), (text, _PAPER_JOB)])
    return make


sweep_overrides_scalar = _with_overrides("42\n")
sweep_overrides_mapping = _with_overrides("seed: 1\n")
sweep_overrides_binary = _with_overrides(b"- seed=\xff\xfe\x00\n")
sweep_overrides_deep = _with_overrides("[" * 20000)
sweep_overrides_alias_bomb = _with_overrides(
    "a: &a [x, x, x, x, x, x, x, x, x]\nb: &b [*a, *a, *a, *a, *a, *a, *a, *a, *a]\n"
    "c: &c [*b, *b, *b, *b, *b, *b, *b, *b, *b]\nd: &d [*c, *c, *c, *c, *c, *c, *c, *c, *c]\n"
    "e: [*d, *d, *d, *d, *d, *d, *d, *d, *d]\n")


def sweep_metric_strings(folder: Path) -> Path:
    written_as_text = {**_PAPER_JOB, "trained_cb": {"mean_max_deviation_mm": "5.0"}}
    return _sweep(folder, [("- seed=0\n", _PAPER_JOB), ("- seed=1\n", written_as_text)])


def sweep_mixed_kinds(folder: Path) -> Path:
    servo = {"job": "servo", "seed": 1, "mean_max_deviation_mm": 3.0}
    return _sweep(folder, [("- seed=0\n", _PAPER_JOB), ("- seed=1\n", servo)])


def sweep_two_delays(folder: Path) -> Path:
    servo = {"job": "servo", "mean_max_deviation_mm": 3.0}
    return _sweep(folder, [(f"- robot.camera.delay_periods={d}\n- seed=0\n", servo) for d in (2, 4)])


def _with_metric(value_text: str) -> Callable[[Path], Path]:
    """A two-job sweep whose second summary holds ``trained_cb.mean_max_deviation_mm`` as ``value_text`` (JSON)."""
    def make(folder: Path) -> Path:
        sweep = _sweep(folder, [("- seed=0\n", _PAPER_JOB), ("- seed=1\n", _PAPER_JOB)])
        text = json.dumps({**_PAPER_JOB, "trained_cb": {"mean_max_deviation_mm": 12345.0}})
        _write(sweep / "1_radial_dm_cb_seed1" / "summary.json", text.replace("12345.0", value_text))
        return sweep
    return make


sweep_metric_overflow = _with_metric("1" + "0" * 400)
sweep_metric_bool = _with_metric("true")
sweep_metric_nan = _with_metric("NaN")
sweep_metric_infinite = _with_metric("Infinity")


def sweep_summary_fifo(folder: Path) -> Path:
    """A job whose summary.json is a named pipe: reading it would block for ever."""
    import os

    sweep = _sweep(folder, [("- seed=0\n", _PAPER_JOB), ("- seed=1\n", _PAPER_JOB)])
    (sweep / "1_radial_dm_cb_seed1" / "summary.json").unlink()
    os.mkfifo(sweep / "1_radial_dm_cb_seed1" / "summary.json")
    return sweep


def sweep_without_metrics(folder: Path) -> Path:
    return _sweep(folder, [("- seed=0\n", {"job": "juggle"}), ("- seed=1\n", {"job": "juggle"})])


def nemo_case_bad_bounds(folder: Path) -> Path:
    with np.load(NEMO_CASES / "dm_symmetric.npz", allow_pickle=False) as data:
        arrays = {k: data[k] for k in data.files}
    arrays["stdp_bounds"] = np.array([1.0, 5.0, 1.0, 5.0], dtype=arrays["stdp_bounds"].dtype)
    path = folder / "bounds.npz"
    np.savez(path, **arrays)
    return path


def nemo_case_with_bomb(folder: Path) -> Path:
    """A case that lacks its neuron arrays but carries an unused member whose header declares 80 GB."""
    path = folder / "case.npz"
    np.savez(path, steps=np.array(10))
    _add_crafted_member(path, "notes_big")
    return path


def dm_checkpoint_nan_weights(folder: Path) -> Path:
    def change(arrays):
        arrays["weights"] = np.full_like(arrays["weights"], np.nan)
    return _checkpoint(folder, "nan_weights.npz", change)


def dm_checkpoint_float16(folder: Path) -> Path:
    def change(arrays):
        arrays["weights"] = arrays["weights"].astype(np.float16)
    return _checkpoint(folder, "half.npz", change)


def dm_checkpoint_deep_meta(folder: Path) -> Path:
    def change(arrays):
        arrays["meta"] = np.array("[" * 200000)
    return _checkpoint(folder, "deep.npz", change)


def dm_checkpoint_negative_iteration(folder: Path) -> Path:
    def change(arrays):
        arrays["iteration"] = np.array(-5, np.int64)
    return _checkpoint(folder, "negative.npz", change)


def paper_run_wrong_types(folder: Path) -> Path:
    run = _paper_run(folder)
    summary = json.loads((run / "summary.json").read_text())
    summary.update({"reduction": {"max_deviation_reduction_pct": "12 %"}, "phases": "fast", "snapshots": [1, 2]})
    (run / "summary.json").write_text(json.dumps(summary))
    return run


def paper_run_deep_json(folder: Path) -> Path:
    return _paper_run(folder, summary_text="[" * 200000)


def _export_run(folder: Path, config: str, summary: str, log: bytes | None) -> Path:
    """A run folder for cerebellum-lab-export: config.yaml, summary.json and (unless None) log.mcap."""
    run = folder / "run"
    _write(run / "config.yaml", config)
    _write(run / "summary.json", summary)
    if log is not None:
        (run / "log.mcap").write_bytes(log)
    return run


_RUN_CONFIG = "seed: 0\nrobot: {control_period: 0.08}\ncontroller: {name: dm_cb}\n"
_RUN_SUMMARY = json.dumps({"job": "servo", "provenance": {"started": "2026-12-17T21:18:35+00:00"}})


def run_without_log(folder: Path) -> Path:
    """A run with log_mcap=false: its config and summary, no log.mcap."""
    return _export_run(folder, _RUN_CONFIG, _RUN_SUMMARY, None)


def run_garbage_log(folder: Path) -> Path:
    return _export_run(folder, _RUN_CONFIG, _RUN_SUMMARY, b"this is not an mcap file" * 10)


def run_without_provenance(folder: Path) -> Path:
    """A summary.json from before provenance existed: no session start time for the NWB file."""
    return _export_run(folder, _RUN_CONFIG, json.dumps({"job": "servo"}), b"this is not an mcap file")


def run_empty_log(folder: Path) -> Path:
    """A log killed before its first flush: the MCAP magic and nothing readable after it."""
    return _export_run(folder, _RUN_CONFIG, _RUN_SUMMARY, b"\x89MCAP0\r\n" + b"\0" * 64)


def run_garbage_summary(folder: Path) -> Path:
    return _export_run(folder, _RUN_CONFIG, "{not json", b"this is not an mcap file")


def jacobian_run(folder: Path) -> Path:
    """A real (one-message) log of a classical controller: no network, no spikes, nothing for NWB."""
    from cerebellum_lab.recording import McapRecorder

    run = _export_run(folder, _RUN_CONFIG.replace("dm_cb", "jacobian"), _RUN_SUMMARY, None)
    with McapRecorder(run / "log.mcap") as recorder:
        recorder.point("/ee/true", 0.0, np.zeros(2))
    return run


def run_lying_compact_raster(folder: Path) -> Path:
    """A 1-kB log whose compact spike raster declares 10⁵ neurons × 10⁵ steps (1.25 GB of bits) and holds one
    byte: the reader must refuse it, not allocate what it declares."""
    from unittest import mock

    from cerebellum_lab.recording import McapRecorder
    from cerebellum_lab.recording import spikes as sp

    lie = sp.SpikeBitmap(n_neurons=100_000, n_steps=100_000, raster=b"\x01").SerializeToString()
    run = _export_run(folder, _RUN_CONFIG, _RUN_SUMMARY, None)
    with mock.patch.object(sp, "encode_compact", lambda *_: lie), \
            McapRecorder(run / "log.mcap", spikes="compact") as recorder:
        recorder.spikes("/spikes/DCN", 0.08, np.array([0]), np.array([0]))
    return run


def _logged_run(folder: Path, change: Callable[[dict], None]) -> Path:
    """A run of controller=dm (its resolved config, changed by ``change``) with a one-message log."""
    from cerebellum_lab.jobs.dm_curve import compose_config
    from cerebellum_lab.recording import McapRecorder

    config = compose_config(["controller=dm"])
    change(config)
    run = _export_run(folder, yaml.safe_dump(config), _RUN_SUMMARY, None)
    with McapRecorder(run / "log.mcap") as recorder:
        recorder.point("/ee/true", 0.0, np.zeros(2))
    return run


def run_of_a_huge_network(folder: Path) -> Path:
    """A run folder whose config.yaml names a DM of 10⁹ neurons per assembly (a few kB on disk)."""
    def change(config: dict) -> None:
        population = next(iter(config["controller"]["network"]["populations"]))
        config["controller"]["network"]["populations"][population]["assembly_size"] = 10**9
    return _logged_run(folder, change)


def run_with_negative_seed(folder: Path) -> Path:
    return _logged_run(folder, lambda config: config.update(seed=-5))


def run_of_an_unknown_controller(folder: Path) -> Path:
    return _logged_run(folder, lambda config: config["controller"].update(name="magic"))


def logged_dm_run(folder: Path) -> Path:
    """A run of controller=dm as it was resolved, with a one-message log (no spikes recorded)."""
    return _logged_run(folder, lambda config: None)


def run_with_bad_export_species(folder: Path) -> Path:
    """A run folder whose config.yaml gives the NWB subject a species DANDI refuses."""
    return _logged_run(folder, lambda config: config["export"]["subject"].update(species="mouse"))


def nwb_named_folder(folder: Path) -> Path:
    (folder / "out.nwb").mkdir()
    return folder / "out.nwb"


MAKERS: dict[str, Callable[[Path], Path]] = {
    name: f for name, f in globals().items()
    if callable(f) and not name.startswith("_")
    and name not in ("lru_cache", "Callable", "Path", "json", "shutil", "yaml")
    and getattr(f, "__module__", None) == __name__
}
MAKERS["paper_run_garbage_mcap"] = paper_run_garbage_mcap
