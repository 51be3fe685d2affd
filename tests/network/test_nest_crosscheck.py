"""The network as a PyNN script, run on NEST (issue 28): the export's conversions, the script on pyNN.nest, and
what the cross-check with this engine finds. The NEST tests skip, saying why, when the extra is not installed
(``pip install -e '.[nest]'``); CI installs it."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from cerebellum_lab.errors import ConfigError
from cerebellum_lab.interop.pynn_script import check_pynn_target, export_arrays, write_pynn_script
from cerebellum_lab.jobs.nest_crosscheck import nest_available, rates_agree
from cerebellum_lab.network.compiler import compile_network
from cerebellum_lab.network.loading import load_network_spec

NEST_MISSING = nest_available()
needs_nest = pytest.mark.skipif(NEST_MISSING is not None, reason=str(NEST_MISSING))


@pytest.fixture(scope="module")
def cerebellum():
    return compile_network(load_network_spec("cerebellum", []), 0)


def test_the_export_holds_every_compiled_synapse_with_its_sign_and_the_units_converted(cerebellum):
    arrays = export_arrays(cerebellum)
    total = sum(len(arrays[k]) for k in arrays if k.endswith("/pre"))
    assert total == cerebellum.n_synapses  # every synapse, none drawn again
    pc_dcn = cerebellum.projections["PC_DCN"]
    weights = cerebellum.synapses.weight[pc_dcn.start:pc_dcn.stop]
    np.testing.assert_array_equal(arrays["projection/PC_DCN/inhibitory/weight"], weights.astype(float))  # mV = w·1 ms
    assert len(arrays["projection/PC_DCN/excitatory/pre"]) == 0 and np.all(weights < 0)
    pc = cerebellum.populations["PC"]
    np.testing.assert_allclose(arrays["population/PC/i_offset"], cerebellum.neurons.bias[pc.start:pc.stop] / 1000.0)
    assert arrays["projection/IO_PC/excitatory/weight"].max() == 500.0
    mf_gc = cerebellum.projections["MF_GC"]
    pre = arrays["projection/MF_GC/excitatory/pre"]
    mf_start = cerebellum.populations["MF"].start
    np.testing.assert_array_equal(pre, cerebellum.synapses.source[mf_gc.start:mf_gc.stop] - mf_start)


def test_an_export_never_overwrites_and_names_its_key(tmp_path):
    (tmp_path / "net.py").write_text("")
    with pytest.raises(ConfigError, match=r"^export\.pynn=.*net\.py exists already"):
        check_pynn_target(str(tmp_path / "net.py"))
    (tmp_path / "other.npz").write_bytes(b"")
    with pytest.raises(ConfigError, match=r"other\.npz exists already"):
        check_pynn_target(str(tmp_path / "other.py"))
    with pytest.raises(ConfigError, match=r"must be the path of a new Python file"):
        check_pynn_target(str(tmp_path / "net.txt"))


def test_rates_agree_within_ten_percent_or_two_hz():
    assert rates_agree({"rate_hz": {"numba": 100.0, "nest": 91.0}})
    assert not rates_agree({"rate_hz": {"numba": 100.0, "nest": 88.0}})
    assert rates_agree({"rate_hz": {"numba": 1.0, "nest": 2.9}}) and not rates_agree({"rate_hz": {"numba": 1.0,
                                                                                                   "nest": None}})


@needs_nest
def test_the_exported_script_runs_on_pynn_nest_and_replays_its_input_trains_to_the_spike(cerebellum, tmp_path):
    """``python FILE.py nest``: the MF given as spike trains (one at 1 ms, the earliest a step-0 spike can be) come
    back as recorded, to the spike; with no input the DCN pacemakers fire on their bias alone."""
    script, _ = write_pynn_script(cerebellum, tmp_path / "cerebellum.py", "the test")
    times = np.array([1.0, 3.0, 7.0, 7.0, 150.0, 299.0])
    neurons = np.array([0, 5, 5, 6, 119, 0])
    np.savez(tmp_path / "in.npz", **{"MF/times_ms": times, "MF/neurons": neurons})
    command = [sys.executable, str(script), "nest", "--duration", "300", "--inputs", str(tmp_path / "in.npz"),
               "--save", str(tmp_path / "s.npz")]
    done = subprocess.run(command, capture_output=True, text=True, timeout=600, cwd=tmp_path)
    assert done.returncode == 0, done.stderr[-2000:]
    rates = {r["population"]: r for r in map(json.loads, (x for x in done.stdout.splitlines() if x.startswith("{")))}
    assert set(rates) == {"MF", "GC", "PC", "IO", "DCN"} and rates["MF"]["input"] and not rates["GC"]["input"]
    assert rates["DCN"]["rate_hz"] > 50.0  # the DCN are pacemakers (bias 20)
    with np.load(tmp_path / "s.npz", allow_pickle=False) as saved:
        order = np.lexsort((saved["MF/times_ms"], saved["MF/neurons"]))
        np.testing.assert_array_equal(saved["MF/neurons"][order], np.sort(neurons))
        expected = np.array(sorted(zip(neurons, times, strict=True)))[:, 1]
        np.testing.assert_array_equal(saved["MF/times_ms"][order], expected)


@pytest.mark.parametrize(("inputs", "problem"), [
    ({"Mossy/times_ms": [1.0], "Mossy/neurons": [0]}, "is not <population>/times_ms or /neurons"),
    ({"MF/times_ms": [1.0]}, "has no MF/neurons beside it"),
    ({"MF/times_ms": [1.0], "MF/neurons": [120]}, "neurons must be one per spike time, in 0 … 119"),
    ({"GC/times_ms": [1.0], "GC/neurons": [0]}, "GC receives projections")])
def test_the_script_refuses_bad_input_trains_in_one_line(cerebellum, tmp_path, inputs, problem):
    """Checked before PyNN is imported: refused in one line, exit 2, whether or not NEST is installed."""
    script, _ = write_pynn_script(cerebellum, tmp_path / "cerebellum.py", "the test")
    np.savez(tmp_path / "in.npz", **{k: np.asarray(v) for k, v in inputs.items()})
    done = subprocess.run([sys.executable, str(script), "nest", "--inputs", str(tmp_path / "in.npz")],
                          capture_output=True, text=True, timeout=300, cwd=tmp_path)
    assert done.returncode == 2 and problem in done.stderr and done.stderr.strip().count("\n") == 0, done.stderr


@needs_nest
def test_the_same_input_trains_give_the_granule_layer_the_same_rate_on_both_engines(tmp_path):
    """The cerebellum open loop, its MF and IO as this engine's spike trains in NEST: the inputs are reproduced to
    the spike and the granule cells, whose inputs are small (MF → GC 1.6), fire within 10 % (measured on seed 0:
    5.02 against 4.99 Hz). The PC and DCN do not agree: NEST's izhikevich takes the climbing fibre's weight 500 as
    one voltage step and the stiff PC then bursts (measured 246 Hz against 28.5), where NeMo holds a fired neuron
    for the rest of its step (cerebellum_lab/interop/pynn_script.py says it); this test pins that finding."""
    from cerebellum_lab.jobs.nest_crosscheck import open_loop

    # seed 1: an IO neuron fires in step 0, the earliest spike a train can hold
    records = {r["population"]: r for r in open_loop("cerebellum", 2.0, 1, tmp_path)}
    given = np.load(tmp_path / "inputs.npz", allow_pickle=False)
    replayed = np.load(tmp_path / "nest_spikes.npz", allow_pickle=False)
    for name in ("MF", "IO"):
        assert records[name]["input"] and records[name]["rate_hz"]["numba"] == records[name]["rate_hz"]["nest"]
        pairs = [sorted(zip(f[f"{name}/neurons"].tolist(), f[f"{name}/times_ms"].tolist(), strict=True))
                 for f in (given, replayed)]
        assert pairs[0] == pairs[1]  # every input spike, to the millisecond
    assert rates_agree(records["GC"], relative=0.10, absolute_hz=0.0)
    assert records["PC"]["rate_hz"]["nest"] > 3 * records["PC"]["rate_hz"]["numba"]


@needs_nest
def test_izhikevichs_four_patterns_come_out_of_both_engines():
    """Regular spiking, intrinsically bursting, chattering and fast spiking (Izhikevich 2003, I = 10, 1 s): the
    counts within 10 % and each pattern's kind the same: RS and FS never burst, IB bursts at its onset only, CH in
    most of its intervals."""
    from cerebellum_lab.jobs.nest_crosscheck import firing_patterns

    patterns = {r["pattern"]: r for r in firing_patterns()}
    for name, record in patterns.items():
        a, b = record["numba"]["spikes"], record["nest"]["spikes"]
        assert abs(a - b) <= 0.10 * max(a, b), (name, a, b)
    for engine in ("numba", "nest"):
        assert patterns["regular_spiking"][engine]["burst_isi_share"] == 0.0
        assert patterns["fast_spiking"][engine]["burst_isi_share"] == 0.0
        assert 0.0 < patterns["intrinsically_bursting"][engine]["burst_isi_share"] < 0.2
        assert patterns["chattering"][engine]["burst_isi_share"] > 0.5


def test_the_network_command_exports_and_refuses_an_existing_file(tmp_path):
    exe = Path(sys.executable).parent / "cerebellum-lab-network"
    done = subprocess.run([str(exe), "network=differential_map", "export.pynn=dm.py"], cwd=tmp_path,
                          capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr
    assert (tmp_path / "dm.py").is_file() and (tmp_path / "dm.npz").is_file() and "python dm.py nest" in done.stdout
    (folder,) = (tmp_path / "runs" / "network" / "differential_map").iterdir()
    assert json.loads((folder / "summary.json").read_text())["pynn_script"] == "dm.py"
    again = subprocess.run([str(exe), "network=differential_map", "export.pynn=dm.py"], cwd=tmp_path,
                           capture_output=True, text=True, timeout=300)
    assert again.returncode == 2 and again.stderr.count("\n") == 1 and "export.pynn=dm.py" in again.stderr
    assert len(list((tmp_path / "runs" / "network" / "differential_map").iterdir())) == 1  # no folder left behind
