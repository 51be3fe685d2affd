"""NWB files that DANDI accepts: every phase of every paper experiment, checked by nwbinspector as ``dandi
validate`` checks them; the behaviour and the trials read back equal to the run's; the populations chosen.

The checks are DANDI's own (nwbinspector 0.7.2 with its ``dandi`` config), the values the log's and the
summary's, so a field missing from the file, a unit in the wrong frame or a trial off by a row fails here.
"""

from __future__ import annotations

import contextlib
import io
import json
from pathlib import Path

import numpy as np
import pynwb
import pytest
from nwbinspector import Importance, inspect_nwbfile, load_config

from cerebellum_lab.apps.export import main
from cerebellum_lab.jobs.paper import run_paper_experiment
from cerebellum_lab.jobs.runner import run_experiment
from cerebellum_lab.recording import read_run
from tests.experiments.conftest import make

#: Three paper experiments, each as small as it runs: a 300-iteration DM, one or two goals per phase.
SMALL = ("task.timeout_s=3", "paper.probe.n_states=4", "robot.camera.delay_periods=3",
         "controller.dm.babbling.iterations=300", "controller.dm.babbling.checkpoint_every=100")
EXPERIMENTS = {
    "radial": ("experiment=paper/radial", "task.n_targets=2", "task.repetitions=1", "paper.rounds=1",
               "paper.snapshots=[1]"),
    "random_reach": ("experiment=paper/random_reach", "task.n_targets=2", "paper.training_iterations=60"),
    "contour": ("experiment=paper/contour", "task.n_points=8", "paper.training_laps=1", "task.timeout_s=0.5"),
}
#: What DANDI refuses (CRITICAL) and what it counts as a violation of best practice.
REFUSED = (Importance.CRITICAL, Importance.BEST_PRACTICE_VIOLATION)


def export(*args: str) -> str:
    out = io.StringIO()
    with contextlib.redirect_stdout(out):
        assert main([*args]) == 0
    return out.getvalue()


@pytest.fixture(scope="module")
def dm_cache(tmp_path_factory) -> Path:
    return tmp_path_factory.mktemp("dm_cache")


@pytest.fixture(scope="module")
def paper_runs(tmp_path_factory, dm_cache) -> dict[str, Path]:
    root = tmp_path_factory.mktemp("paper")
    for name, overrides in EXPERIMENTS.items():
        run_paper_experiment(make(*overrides, *SMALL, f"controller.dm.cache_dir={dm_cache}"), root / name)
    return {name: root / name for name in EXPERIMENTS}


def _phases(folder: Path) -> list[Path]:
    return sorted(p.parent for p in folder.rglob("log.mcap"))


@pytest.mark.parametrize("experiment", list(EXPERIMENTS))
def test_nwbinspector_finds_nothing_dandi_refuses_in_any_phase(paper_runs, experiment) -> None:
    phases = _phases(paper_runs[experiment])
    assert {"without_cb", "untrained_cb", "trained_cb", "without_cb_held_out"} <= {p.name for p in phases}
    subjects = set()
    for phase in phases:
        line = export(str(phase))
        assert " 0 units" not in line, line  # a DM-alone phase exports the DM's output layer
        assert " 0 trials" not in line and " 0 behaviour series" not in line, line
        assert _refused(phase / "export.nwb") == [], phase
        with pynwb.NWBHDF5IO(str(phase / "export.nwb"), "r") as nwb_io:
            subjects.add(nwb_io.read().subject.subject_id)
    assert len(subjects) == 1, subjects  # one model: its phases, with and without the cerebellum, its sessions


def _refused(path: Path) -> list[str]:
    """What nwbinspector, configured as ``dandi validate`` runs it, reports that DANDI refuses or counts
    against best practice (an error inside one of its checks too)."""
    messages = [m for m in inspect_nwbfile(nwbfile_path=path, config=load_config("dandi")) if m is not None]
    return [f"{m.check_function_name}: {m.message}" for m in messages
            if m.importance in REFUSED or m.importance == Importance.ERROR]


def _series(nwb, name: str) -> tuple[np.ndarray, np.ndarray]:
    """(times, data) of a behaviour series, its clock rebuilt from rate and starting_time where it has them."""
    module = nwb.processing["behavior"]
    series = module["position"][name] if name in ("end_effector", "camera", "target") else module[name]
    data = np.asarray(series.data[:])
    if series.timestamps is not None:
        return np.asarray(series.timestamps[:]), data
    return series.starting_time + np.arange(len(data)) / series.rate, data


def test_the_behaviour_and_the_trials_read_back_as_the_run_logged_them(paper_runs) -> None:
    phase = paper_runs["radial"] / "with_cb"
    export(str(phase))
    log = read_run(phase / "log.mcap")
    summary = json.loads((phase / "summary.json").read_text())
    with pynwb.NWBHDF5IO(str(phase / "export.nwb"), "r") as nwb_io:
        nwb = nwb_io.read()
        for name, topic in (("end_effector", "/ee/true"), ("camera", "/ee/camera"), ("target", "/target")):
            t, data = _series(nwb, name)
            np.testing.assert_allclose(t, log[topic]["t"], rtol=0, atol=1e-9)  # the loop's clock, to the ns
            assert np.array_equal(data, log[topic]["xyz"])  # world frame, as logged
            assert nwb.processing["behavior"]["position"][name].unit == "meters"
        # the task plane's y is the world's z: the plane values come back through the world frame
        for name, topic in (("reference_velocity", "/velocity/reference"), ("camera_velocity", "/velocity/camera")):
            t, data = _series(nwb, name)
            assert np.array_equal(t, log[topic]["t"]) and np.array_equal(data[:, [0, 2]], log[topic]["values"])
            assert not data[:, 1].any()  # nothing moves out of the plane
        internals = log["/controller/internals"]
        for name, field in (("cerebellum_prediction", "x_dot_cereb"), ("dm_input_velocity", "x_dot_dm_input")):
            t, data = _series(nwb, name)
            assert np.array_equal(t, internals["t"]) and np.array_equal(data[:, [0, 2]], internals[field])
        t, data = _series(nwb, "joint_velocity_command")
        assert np.array_equal(data, log["/velocity/command"]["values"])
        t, data = _series(nwb, "joint_angles")
        np.testing.assert_allclose(t, log["/joint_states"]["t"], rtol=0, atol=1e-9)
        assert np.array_equal(data, log["/joint_states"]["position"])
        trials = nwb.trials.to_dataframe()
        reaches = summary["reaches"]
        assert len(trials) == len(reaches) == 2
        for (_, row), reach in zip(trials.iterrows(), reaches, strict=True):
            assert (row["start_time"], row["stop_time"], row["label"]) == (reach["t_start"], reach["t_end"],
                                                                            reach["label"])
            assert bool(row["reached"]) == reach["reached"]
            assert row["max_deviation"] == pytest.approx(reach["max_deviation_mm"] / 1e3, rel=1e-12)
            assert np.allclose(np.asarray(row["target"])[[0, 2]], reach["target"], rtol=0, atol=1e-12)
        subject = nwb.subject
        assert (subject.subject_id, subject.sex, subject.age) == ("cerebellum-lab-differential_map-seed0", "O", "P0D")
        assert subject.species.endswith("NCBITaxon_32630")


def test_a_contour_lap_is_one_trial_with_the_papers_error(paper_runs) -> None:
    phase = paper_runs["contour"] / "without_cb"
    export(str(phase))
    summary = json.loads((phase / "summary.json").read_text())
    with pynwb.NWBHDF5IO(str(phase / "export.nwb"), "r") as nwb_io:
        trials = nwb_io.read().trials.to_dataframe()
    assert len(trials) == 1
    assert trials["stop_time"].iloc[0] == summary["completion_time_s"]
    assert trials["max_deviation"].iloc[0] == pytest.approx(summary["max_error_mm"] / 1e3, rel=1e-12)
    assert bool(trials["reached"].iloc[0]) == (summary["skipped_points"] == 0)


def test_the_dm_alone_exports_the_spikes_each_command_was_decoded_from(paper_runs) -> None:
    """The DM controller logs its output layer's count per period (internals dm_output_spikes, from the
    decoder's own counts): the logged raster and the units must hold exactly those spikes."""
    phase = paper_runs["radial"] / "without_cb"
    log = read_run(phase / "log.mcap")
    raster, internals = log["/differential_map/output_spikes"], log["/controller/internals"]
    assert raster["t"].tolist() == internals["t"].tolist()
    assert raster["count"].tolist() == internals["dm_output_spikes"].astype(int).tolist()
    export(str(phase))
    with pynwb.NWBHDF5IO(str(phase / "export.nwb"), "r") as nwb_io:
        nwb = nwb_io.read()
        units = nwb.units
        assert set(units["population"][:]) == {"output"} and len(units) == 100
        assert sum(len(units.get_unit_spike_times(i)) for i in range(len(units))) == int(raster["count"].sum())
        # without a Smith predictor the DM is asked for ẋ_ref itself
        assert np.array_equal(_series(nwb, "dm_input_velocity")[1], _series(nwb, "reference_velocity")[1])


@pytest.fixture(scope="module")
def recorded_run(tmp_path_factory, dm_cache) -> Path:
    """A servo run that records three cerebellar populations, with the metadata keys set."""
    out = tmp_path_factory.mktemp("recorded") / "run"
    run_experiment(make("controller=dm_cb", "task=radial", "task.n_targets=1", "task.repetitions=1",
                        "task.timeout_s=2", *SMALL[3:], f"controller.dm.cache_dir={dm_cache}",
                        "recording.populations=[GC,PC,DCN]", 'export.experimenter=["Doe, Jane"]',
                        "export.institution=Somewhere"), out)
    return out


def test_populations_choose_the_units_and_a_fraction_keeps_a_seeded_subsample(recorded_run, tmp_path) -> None:
    log = read_run(recorded_run / "log.mcap")
    assert {t for t in log if t.endswith("_spikes")} == {"/cerebellum/gc_spikes", "/cerebellum/pc_spikes",
                                                        "/cerebellum/dcn_spikes"}
    line = export(str(recorded_run), "--populations", "GC:0.1,DCN", "--out", str(tmp_path / "a.nwb"))
    assert "116 units (GC 100 of 1000 on the loop clock, DCN on the loop clock)" in line, line
    export(str(recorded_run), "--populations", "GC:0.1,DCN", "--out", str(tmp_path / "b.nwb"))
    assert (tmp_path / "a.nwb").read_bytes() == (tmp_path / "b.nwb").read_bytes()  # the same subsample
    gc = log["/cerebellum/gc_spikes"]
    with pynwb.NWBHDF5IO(str(tmp_path / "a.nwb"), "r") as nwb_io:
        nwb = nwb_io.read()
        units = nwb.units
        rows = [i for i in range(len(units)) if units["population"][i] == "GC"]
        neurons = [int(units["neuron"][i]) for i in rows]
        assert len(set(neurons)) == 100 and neurons == sorted(neurons) and max(neurons) < 1000
        for i, neuron in zip(rows, neurons, strict=True):  # each kept neuron has all its logged spikes
            assert len(units.get_unit_spike_times(i)) == int(np.sum(gc["neurons"] == neuron))
        assert nwb.experimenter == ("Doe, Jane",) and nwb.institution == "Somewhere"
    everything = export(str(recorded_run), "--populations", "all", "--out", str(tmp_path / "all.nwb"))
    assert everything.split(": ", 1)[1].startswith("1048 units (GC on the loop clock, PC on the loop clock, DCN")


def test_a_silent_population_and_a_run_of_two_periods_still_pass_dandis_checks(recorded_run, dm_cache,
                                                                            tmp_path) -> None:
    """Two files nwbinspector cannot read as a session: a units table without one spike (its own checks fail
    on it) and series of two samples and three columns (read as transposed). Neither is written."""
    line = export(str(recorded_run), "--populations", "PC:0.01", "--out", str(tmp_path / "pc.nwb"))
    if " 0 spikes" in line:  # the sampled PC stayed silent in every logged window
        assert "0 units (none written: the neurons chosen (1 of PC) fired no spike" in line
    assert _refused(tmp_path / "pc.nwb") == []
    short = tmp_path / "short"
    run_experiment(make("controller=dm_cb", "task=radial", "task.n_targets=1", "task.repetitions=1",
                        "task.timeout_s=0.08", *SMALL[3:], f"controller.dm.cache_dir={dm_cache}"), short)
    line = export(str(short))
    assert _refused(short / "export.nwb") == [], line
    with pynwb.NWBHDF5IO(str(short / "export.nwb"), "r") as nwb_io:
        nwb = nwb_io.read()
        assert "Left out, with fewer samples than columns" in nwb.processing["behavior"].description


@pytest.mark.parametrize(("args", "key", "words"), [
    (["--populations", "IO"], "--populations", "not in this run's log"),
    (["--populations", "GC:0"], "--populations", "(0, 1]"),
    (["--populations", "GC:1.5,DCN"], "--populations", "(0, 1]"),
    (["--populations", "GC:٠.٥"], "--populations", "(0, 1]"),  # digits of another script are not a number here
    (["--populations", "all,DCN"], "--populations", "stands alone"),
    (["--set", "export.subject.sex=X"], "export.subject.sex", "M, F, O, U"),
    (["--set", "export.subject.species=mouse"], "export.subject.species", "NCBI Taxonomy"),
    (["--set", "export.subject.subject_id=a/b"], "export.subject.subject_id", "'/'"),
    (["--set", "export.colour=red"], "export.colour", "not an export key"),
    (["--set", "export.subject.age=two weeks"], "export.subject.age", "ISO 8601"),
    (["--set", "export.subject.age=P1Y/P12M"], "export.subject.age", "below its upper end"),
    (["--set", "export.subject.species=Caenorhabditis elegans"], "export.subject.sex", "XO"),
    (["--set", 'export.lab="a\\u0000b"'], "export.lab", "control character"),
    (["--set", "export.experimenter=&a [*a]"], "export.experimenter", "text"),
])
def test_a_bad_choice_is_one_line_and_writes_nothing(recorded_run, tmp_path, capsys, args, key, words) -> None:
    out = tmp_path / "never.nwb"
    with pytest.raises(SystemExit) as stop:
        main([str(recorded_run), "--out", str(out), *args])
    assert stop.value.code == 2
    err = capsys.readouterr().err.strip()
    assert "\n" not in err and key in err and words in err and len(err) < 1000, err
    assert not out.exists() and list(tmp_path.iterdir()) == []


def test_a_fault_in_the_runs_own_export_keys_names_its_config(recorded_run, tmp_path, capsys) -> None:
    import shutil

    import yaml

    run = tmp_path / "run"
    shutil.copytree(recorded_run, run, ignore=shutil.ignore_patterns("*.nwb"))
    config = yaml.safe_load((run / "config.yaml").read_text())
    config["export"] = 5
    (run / "config.yaml").write_text(yaml.safe_dump(config))
    before = sorted(p.name for p in run.iterdir())
    with pytest.raises(SystemExit) as stop:
        main([str(run)])
    err = capsys.readouterr().err.strip()
    assert stop.value.code == 2 and "config.yaml" in err and "export=5" in err and "mapping" in err, err
    assert sorted(p.name for p in run.iterdir()) == before


def test_the_default_outputs_of_a_log_without_them_is_refused_naming_what_it_holds(dm_cache, tmp_path,
                                                                                  capsys) -> None:
    run = tmp_path / "pc_only"
    run_experiment(make("controller=dm_cb", "task=radial", "task.n_targets=1", "task.repetitions=1",
                        "task.timeout_s=1", *SMALL[3:], f"controller.dm.cache_dir={dm_cache}",
                        "recording.populations=[PC]"), run)
    with pytest.raises(SystemExit) as stop:
        main([str(run)])
    err = capsys.readouterr().err.strip()
    assert stop.value.code == 2 and "--populations=outputs" in err and "only PC" in err, err
    assert not (run / "export.nwb").exists()
    line = export(str(run), "--populations", "PC")  # asked for, what it holds is exported
    assert "32 units (PC on the loop clock)" in line or "0 units (none written: the neurons chosen (32 of PC)" in line


def test_the_set_metadata_goes_into_the_file(recorded_run, tmp_path) -> None:
    out = tmp_path / "meta.nwb"
    export(str(recorded_run), "--out", str(out), "--set", "export.subject.subject_id=model-7",
           "--set", "export.lab=Cerebellum Lab", "--set", "export.keywords=[cerebellum, spiking]")
    with pynwb.NWBHDF5IO(str(out), "r") as nwb_io:
        nwb = nwb_io.read()
        assert nwb.subject.subject_id == "model-7" and nwb.lab == "Cerebellum Lab"
        assert list(nwb.keywords[:]) == ["cerebellum", "spiking"]
        assert nwb.experimenter == ("Doe, Jane",)  # the run's own keys stay where --set says nothing
