"""cerebellum-lab-export: a real (small) dm_cb run exported to NWB and read back with pynwb's own reader.

Every spike of log.mcap must come back with its time and neuron, exactly; the DM's weights must be the
checkpoint's, on the connectivity the run's config compiles to; the file must pass ``pynwb.validate``.
"""

from __future__ import annotations

import contextlib
import io
import json
import shutil
from datetime import datetime
from pathlib import Path

import numpy as np
import pynwb
import pytest
import yaml

from cerebellum_lab.apps.export import main
from cerebellum_lab.control import load_plugins
from cerebellum_lab.jobs.runner import run_experiment
from cerebellum_lab.network.compiler import compile_network
from cerebellum_lab.network.spec import network_spec_from_config
from cerebellum_lab.recording import McapRecorder, read_run
from tests.experiments.conftest import make

load_plugins()

STEP_S = 1e-3
UR3_JOINTS = {"joints": 2}  # the run's robot (the paper's planar UR3): the controllers lay their networks out for it
DCN_TOPIC = "/cerebellum/dcn_spikes"
DM_OUTPUT_TOPIC = "/differential_map/output_spikes"
#: The units of the default export (--populations outputs): the DM's output layer (2 joints × 50), then the
#: cerebellum's 16 DCN, in the networks' order.
OUTPUTS = {DM_OUTPUT_TOPIC: ("output", "differential_map", 100), DCN_TOPIC: ("DCN", "cerebellum", 16)}
#: One reach of at most 4 s with a briefly babbled DM: the export, not the control, is under test.
SMALL_RUN = ["controller=dm_cb", "task=radial", "task.n_targets=1", "task.repetitions=1", "task.timeout_s=4",
             "controller.dm.babbling.iterations=300", "controller.dm.babbling.checkpoint_every=100"]


def export(*args: str) -> str:
    """Run the command in this process; returns what it printed."""
    out = io.StringIO()
    with contextlib.redirect_stdout(out):
        assert main([*args]) == 0
    return out.getvalue()


def read(path: Path):
    """The NWB file's contents, read whole with pynwb's reader (the file is closed afterwards)."""
    with pynwb.NWBHDF5IO(str(path), "r") as nwb_io:
        nwb = nwb_io.read()
        units = nwb.units
        rows = [{key: units[key][i] for key in ("population", "neuron", "network", "clock", "spike_topic")}
                | {"spike_times": np.asarray(units.get_unit_spike_times(i)),
                   "period_time": np.asarray(units["period_time"][i]),
                   "network_time": np.asarray(units["network_time"][i]),
                   "obs_intervals": np.asarray(units.get_unit_obs_intervals(i))}
                for i in range(len(units))] if units is not None else []
        network = nwb.processing["network"]
        tables = {name: network[name].to_dataframe() for name in network.data_interfaces}
        meta = {"identifier": nwb.identifier, "session_start_time": nwb.session_start_time,
                "session_description": nwb.session_description, "data_collection": nwb.data_collection,
                "notes": nwb.notes, "session_id": nwb.session_id}
    return rows, tables, meta


def expected_spikes(log: dict[str, np.ndarray], steps_per_period: int) -> tuple[str, np.ndarray, ...]:
    """(clock, times, period times, network times) per spike, as the doc of export.run_folder defines them."""
    period_t = np.asarray(log["t"])[log["message"]]
    steps = np.asarray(log["steps"], dtype=np.int64)
    network_t = (np.asarray(log["first_step"], dtype=np.int64)[log["message"]] + steps) * STEP_S
    if steps.max() >= steps_per_period:  # a log from before first_step: absolute steps, the network's clock
        return "network", network_t, period_t, network_t
    return "loop", period_t + steps * STEP_S, period_t, network_t


@pytest.fixture(scope="module")
def small_run(tmp_path_factory) -> Path:
    root = tmp_path_factory.mktemp("export")
    run_experiment(make(*SMALL_RUN, f"controller.dm.cache_dir={root / 'cache'}"), root / "run")
    return root / "run"


@pytest.fixture(scope="module")
def exported(small_run) -> dict:
    line = export(str(small_run))
    rows, tables, meta = read(small_run / "export.nwb")
    return {"line": line, "rows": rows, "tables": tables, "meta": meta, "path": small_run / "export.nwb"}


@pytest.mark.parametrize("topic", list(OUTPUTS))
def test_every_logged_spike_is_in_the_units_table_at_its_time(small_run, exported, topic) -> None:
    log = read_run(small_run / "log.mcap")[topic]
    clock, times, period_t, network_t = expected_spikes(log, 80)
    assert clock == "loop"  # this tree logs steps within each window, and the window's first_step
    neurons = np.asarray(log["neurons"])
    population, network, size = OUTPUTS[topic]
    rows = [r for r in exported["rows"] if r["spike_topic"] == topic]
    assert len(rows) == size  # every neuron, silent or not
    assert sum(r["spike_times"].size for r in rows) == neurons.size > 0
    for i, row in enumerate(rows):
        assert (row["population"], row["neuron"], row["network"], row["clock"]) == (population, i, network, clock)
        mine = neurons == i
        order = np.argsort(times[mine], kind="stable")
        assert np.array_equal(row["spike_times"], times[mine][order])  # exact: float64 in, float64 out
        assert np.array_equal(row["period_time"], period_t[mine][order])
        assert np.array_equal(row["network_time"], network_t[mine][order])
        assert row["obs_intervals"].shape == (1, 2) and row["obs_intervals"][0, 1] >= row["spike_times"].max(
            initial=0.0)


def _weights(path: Path) -> np.ndarray:
    with np.load(path, allow_pickle=False) as data:
        return data["weights"]


def test_the_dm_weights_are_the_runs_checkpoint_on_the_compiled_connectivity(small_run, exported) -> None:
    tables = exported["tables"]
    projections = tables["projections"][tables["projections"]["network"] == "differential_map"]
    assert len(projections) == 3
    assert set(projections["source"]) == {str(small_run / "dm_checkpoint.npz")}  # the run's copy of its DM
    weights = np.concatenate([tables[t]["weight"].to_numpy() for t in projections["table"]])
    assert weights.dtype == np.float32 and np.array_equal(weights, _weights(small_run / "dm_checkpoint.npz"))
    config = yaml.safe_load((small_run / "config.yaml").read_text())
    spec = network_spec_from_config(config["controller"]["dm"]["network"], dimensions=UR3_JOINTS)
    network = compile_network(spec, config["seed"])
    for _, projection in projections.iterrows():
        table, part = tables[projection["table"]], network.projections[projection["projection"]].as_slice()
        pre, post = network.populations[projection["pre"]], network.populations[projection["post"]]
        assert np.array_equal(table["pre"].to_numpy(), network.synapses.source[part] - pre.start)
        assert np.array_equal(table["post"].to_numpy(), network.synapses.target[part] - post.start)
        assert np.array_equal(table["delay"].to_numpy(), network.synapses.delay[part])
        assert np.array_equal(table["plastic"].to_numpy(), network.synapses.plastic[part])


def test_the_cerebellums_weights_are_those_the_run_ended_with(small_run, exported) -> None:
    """The run folder keeps cerebellum_weights.npz (its SHA-256 in summary.json outputs); the export puts
    them on the connectivity the run's config and seed compile to, and learning has changed them."""
    tables = exported["tables"]
    projections = tables["projections"][tables["projections"]["network"] == "cerebellum"]
    assert set(projections["source"]) == {str(small_run / "cerebellum_weights.npz")}
    config = yaml.safe_load((small_run / "config.yaml").read_text())
    spec = network_spec_from_config(config["controller"]["cb"]["network"], dimensions=UR3_JOINTS)
    network = compile_network(spec, config["seed"])
    assert list(projections["projection"]) == list(network.projections)
    weights = np.concatenate([tables[t]["weight"].to_numpy() for t in projections["table"]])
    assert np.array_equal(weights, _weights(small_run / "cerebellum_weights.npz"))
    plastic = network.synapses.plastic
    assert not np.array_equal(weights[plastic], network.synapses.weight[plastic])  # GC→PC learnt
    # the fixed synapses as compiled, up to the engine's Q11.20 fixed point (steps of 2^-20)
    np.testing.assert_allclose(weights[~plastic], network.synapses.weight[~plastic], rtol=0, atol=2.0**-19)


def test_without_its_copy_the_dm_checkpoint_is_found_where_the_config_caches_it(small_run, tmp_path) -> None:
    run = tmp_path / "no_copy"
    shutil.copytree(small_run, run, ignore=shutil.ignore_patterns("*.nwb", "dm_checkpoint.npz"))
    line = export(str(run))
    (cached,) = sorted((small_run.parent / "cache").glob("dm_*.npz"))
    assert f"differential_map weights from {cached}" in line
    tables = read(run / "export.nwb")[1]
    dm = tables["projections"][tables["projections"]["network"] == "differential_map"]
    weights = np.concatenate([tables[t]["weight"].to_numpy() for t in dm["table"]])
    assert np.array_equal(weights, _weights(cached))


def test_a_checkpoint_other_than_the_one_the_run_loaded_is_not_exported(small_run, tmp_path) -> None:
    run = tmp_path / "swapped"
    shutil.copytree(small_run, run, ignore=shutil.ignore_patterns("*.nwb", "dm_checkpoint.npz"))
    with np.load(small_run / "dm_checkpoint.npz", allow_pickle=False) as data:
        arrays = {k: data[k] for k in data.files}
    arrays["weights"] = arrays["weights"] * np.float32(0.5)  # same network, other weights
    np.savez(run / "dm_checkpoint.npz", **arrays)
    line = export(str(run))
    assert "6 projections" in line and "differential_map weights not exported" in line and "SHA-256" in line


def test_the_file_is_valid_nwb_and_carries_the_runs_config_and_provenance(small_run, exported) -> None:
    assert pynwb.validate(path=str(exported["path"])) == []
    summary = json.loads((small_run / "summary.json").read_text())
    meta = exported["meta"]
    assert meta["session_start_time"] == datetime.fromisoformat(summary["provenance"]["started"])
    assert (small_run / "config.yaml").read_text() in meta["data_collection"]
    assert summary["provenance"]["git_commit"] in meta["notes"] and meta["session_id"] == small_run.name
    assert "weights not exported" not in meta["notes"]  # both networks' weights are in the file
    assert "dm_cb" in meta["session_description"]
    populations = exported["tables"]["populations"].set_index("population")
    assert populations.loc["DCN", "size"] == 16 and bool(populations.loc["DCN", "recorded"])
    assert populations.loc["GC", "size"] > 0 and not bool(populations.loc["GC", "recorded"])
    line = exported["line"].strip()
    assert "\n" not in line and line.startswith(f"wrote {exported['path']}: 116 units (output on the loop clock, "
                                                 "DCN on the loop clock)")
    assert (f"{sum(r['spike_times'].size for r in exported['rows'])} spikes, 9 projections, 9 behaviour series, "
            "1 trial") in line
    assert "not exported" not in line


def test_the_identifier_is_the_runs_and_out_puts_the_file_elsewhere(small_run, exported, tmp_path) -> None:
    line = export(str(small_run), "--out", str(tmp_path / "again.nwb"))
    assert line.startswith(f"wrote {tmp_path / 'again.nwb'}: ")
    assert read(tmp_path / "again.nwb")[2]["identifier"] == exported["meta"]["identifier"]
    # the same run gives the same file, byte for byte (object ids and the create date come from the run)
    assert (tmp_path / "again.nwb").read_bytes() == exported["path"].read_bytes()
    other = tmp_path / "other_run"  # another run (here: another summary) gets another identifier
    shutil.copytree(small_run, other, ignore=shutil.ignore_patterns("*.nwb"))
    with open(other / "summary.json", "a", encoding="utf-8") as f:
        f.write("\n")
    export(str(other))
    assert read(other / "export.nwb")[2]["identifier"] != exported["meta"]["identifier"]


def _copy_run(small_run: Path, folder: Path) -> Path:
    folder.mkdir()
    for name in ("config.yaml", "summary.json"):
        shutil.copy(small_run / name, folder / name)
    return folder


def test_a_raster_counted_within_each_period_is_on_the_loops_clock(small_run, tmp_path) -> None:
    """The raster schema's own reading (steps from the start of each period): t + step · 1 ms."""
    run = _copy_run(small_run, tmp_path / "relative")
    rng = np.random.default_rng(3)
    logged = []
    with McapRecorder(run / "log.mcap") as recorder:
        for k in range(6):
            steps, neurons = np.sort(rng.integers(0, 80, 20)), rng.integers(0, 16, 20)
            recorder.spikes(DCN_TOPIC, 0.08 * k, steps, neurons, first_step=300 * k + 120)
            logged.append((0.08 * k, steps, neurons, 300 * k + 120))
    export(str(run))
    rows = read(run / "export.nwb")[0]
    assert {r["clock"] for r in rows} == {"loop"}
    for i, row in enumerate(rows):
        want = np.sort(np.concatenate([round(t * 1e9) / 1e9 + s[n == i] * STEP_S for t, s, n, _ in logged]))
        network = np.sort(np.concatenate([(first + s[n == i]) * STEP_S for _, s, n, first in logged]))
        assert np.array_equal(row["spike_times"], want) and np.array_equal(row["network_time"], network)
        assert row["obs_intervals"][0].tolist() == [0.0, round(0.4 * 1e9) / 1e9 + 0.08]


def test_a_log_from_before_first_step_is_on_the_networks_clock(small_run, tmp_path) -> None:
    """Older logs carry the network's absolute step in steps: exported exactly, on the network's clock."""
    run = _copy_run(small_run, tmp_path / "absolute")
    logged = [(0.0, np.array([120, 121, 150]), np.array([0, 5, 0])), (0.08, np.array([420, 499]), np.array([5, 0]))]
    with McapRecorder(run / "log.mcap") as recorder:
        for t, steps, neurons in logged:
            recorder.spikes(DCN_TOPIC, t, steps, neurons)
    line = export(str(run))
    assert "DCN on the network clock" in line
    rows = read(run / "export.nwb")[0]
    assert rows[0]["clock"] == "network"
    assert np.array_equal(rows[0]["spike_times"], np.array([120, 150, 499]) * STEP_S)
    assert rows[0]["period_time"].tolist() == [0, 0, 0.08]
    assert np.array_equal(rows[5]["spike_times"], np.array([121, 420]) * STEP_S) and rows[1]["spike_times"].size == 0


def test_a_log_of_another_network_is_refused_before_anything_is_written(small_run, tmp_path, capsys) -> None:
    run = _copy_run(small_run, tmp_path / "bad_index")
    with McapRecorder(run / "log.mcap") as recorder:
        recorder.spikes(DCN_TOPIC, 0.0, np.array([3]), np.array([16]))  # the DCN has 16 neurons: 0 … 15
    before = sorted(p.name for p in run.iterdir())
    with pytest.raises(SystemExit) as stop:
        main([str(run)])
    assert stop.value.code == 2
    err = capsys.readouterr().err.strip()
    assert "\n" not in err and "log.mcap" in err and "neuron index 16" in err, err
    assert sorted(p.name for p in run.iterdir()) == before


def test_a_failed_write_leaves_no_file_and_the_old_one_as_it_was(small_run, tmp_path, monkeypatch) -> None:
    out = tmp_path / "keep.nwb"
    out.write_bytes(b"an earlier export")

    def broken(self, *args, **kwargs):
        raise OSError("disk full")

    monkeypatch.setattr(pynwb.NWBHDF5IO, "write", broken)
    with pytest.raises(OSError, match="disk full"):
        main([str(small_run), "--out", str(out)])
    assert sorted(p.name for p in tmp_path.iterdir()) == ["keep.nwb"]
    assert out.read_bytes() == b"an earlier export"


def test_an_interrupted_export_says_so_in_one_line_and_leaves_no_file(small_run, tmp_path, monkeypatch,
                                                                    capsys) -> None:
    """SIGINT while the file is written: one line and exit 130, as the other commands give, not a
    KeyboardInterrupt traceback and −2; the file is written whole or not at all."""
    import os
    import signal

    out = tmp_path / "cut.nwb"
    write = pynwb.NWBHDF5IO.write
    before = signal.getsignal(signal.SIGINT)  # Python's default, or SIG_IGN where a shell started the tests in
    # the background

    def interrupted(self, *args, **kwargs):
        os.kill(os.getpid(), signal.SIGINT)  # the handler runs here, before the write goes on
        return write(self, *args, **kwargs)

    monkeypatch.setattr(pynwb.NWBHDF5IO, "write", interrupted)
    with pytest.raises(SystemExit) as stop:
        main([str(small_run), "--out", str(out)])
    assert stop.value.code == 130
    err = capsys.readouterr().err.strip()
    assert err.startswith("cerebellum-lab-export: interrupted by SIGINT; nothing was written") and "\n" not in err
    assert not list(tmp_path.iterdir())
    assert signal.getsignal(signal.SIGINT) is before  # the handler is put back


def test_neo_reads_the_spike_trains(small_run, exported) -> None:
    """What PyNN users get: Neo's NWBIO, one SpikeTrain per unit (optional: only where neo is installed)."""
    import neo  # the test extra installs it: Neo is how PyNN users read data
    blocks = neo.NWBIO(str(exported["path"]), mode="r").read_all_blocks()
    trains = [st for block in blocks for segment in block.segments for st in segment.spiketrains]
    assert [st.name for st in trains] == ([f"differential_map.output[{i}]" for i in range(100)]
                                          + [f"cerebellum.DCN[{i}]" for i in range(16)])
    for st, row in zip(trains, exported["rows"], strict=True):
        assert np.array_equal(st.rescale("s").magnitude, row["spike_times"])
