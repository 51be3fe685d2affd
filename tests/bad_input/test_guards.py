"""The guards' parts on their own: folders, limits, estimates, one-line messages, argument parsing."""

from __future__ import annotations

import os

import numpy as np
import pytest
import yaml

from cerebellum_lab.errors import ConfigError, ResourceError
from cerebellum_lab.guards.one_line import one_line
from cerebellum_lab.guards.preflight import split_argv
from cerebellum_lab.network.footprint import footprint, projection_synapses
from cerebellum_lab.network.spec import network_spec_from_config
from cerebellum_lab.runtime.resources import GB, Footprint, Limits, limits_from_config, machine_memory_bytes
from cerebellum_lab.runtime.run_folder import claim_run_folder, holds_results, remove_unfinished
from tests.control.cerebellum_factory import dm_cb_config


def test_a_claimed_name_that_is_taken_gets_the_next_free_one(tmp_path):
    first = claim_run_folder(tmp_path / "runs" / "t")
    second = claim_run_folder(tmp_path / "runs" / "t")
    assert (first.name, second.name) == ("t", "t-1") and first.is_dir() and second.is_dir()


def test_an_explicit_folder_is_used_as_given_empty_or_new_and_refused_with_files(tmp_path):
    assert claim_run_folder(tmp_path / "new" / "run", explicit=True) == tmp_path / "new" / "run"
    (tmp_path / "empty").mkdir()
    assert claim_run_folder(tmp_path / "empty", explicit=True) == tmp_path / "empty"
    (tmp_path / "used").mkdir()
    (tmp_path / "used" / "summary.json").write_text("{}")
    with pytest.raises(ConfigError, match="never reused"):
        claim_run_folder(tmp_path / "used", explicit=True)
    (tmp_path / "file").write_text("x")
    with pytest.raises(ConfigError, match="a part of the path is a file"):
        claim_run_folder(tmp_path / "file" / "run")


def test_a_refused_job_leaves_nothing_of_a_folder_it_claimed(tmp_path):
    folder = claim_run_folder(tmp_path / "a" / "b" / "run")
    (folder / ".hydra").mkdir()
    (folder / "cli.log").write_text("")
    assert not holds_results(folder)
    remove_unfinished(folder)
    assert not (tmp_path / "a").exists()


def test_a_folder_with_results_is_never_removed(tmp_path):
    folder = claim_run_folder(tmp_path / "run")
    (folder / "log.mcap").write_bytes(b"x")
    remove_unfinished(folder)
    assert (folder / "log.mcap").is_file()


def test_a_folder_the_user_made_stays_emptied_of_the_refused_jobs_files(tmp_path):
    (tmp_path / "mine").mkdir()
    folder = claim_run_folder(tmp_path / "mine", explicit=True)
    assert (folder / ".hydra").is_dir()  # the claim's own mark, which Hydra then writes into
    (folder / ".hydra" / "config.yaml").write_text("seed: 0\n")
    remove_unfinished(folder)
    assert folder.is_dir() and not any(folder.iterdir())


def test_limits_default_to_this_machine_and_accept_explicit_values():
    default = limits_from_config({"memory_gb": None, "max_hours": 1})
    assert default.memory_is_machine and default.memory_bytes == machine_memory_bytes() > 1 * GB
    assert limits_from_config({"memory_gb": 64, "max_hours": 2}).memory_bytes == 64 * GB
    for bad in ({"memory_gb": -1, "max_hours": 1}, {"memory_gb": float("inf"), "max_hours": 1},
                {"memory_gb": None, "max_hours": 0}, {"memory_gb": True, "max_hours": 1}, None):
        with pytest.raises(ConfigError):
            limits_from_config(bad)


def test_the_largest_item_is_named_when_a_job_does_not_fit():
    fp = Footprint()
    fp.add_memory("a.small", 1, 1e6, "small")
    fp.add_memory("b.big", 7, 30 * GB, "big")
    expected = r"^b\.big=7: needs about 30\.?\d* GB of memory \(big: 30 GB\).*limits\.memory_gb$"
    with pytest.raises(ResourceError, match=expected):
        fp.check(Limits(24 * GB, 3600.0, True))
    fp = Footprint()
    fp.add_time("task.n_targets", 10**9, 1e9, "goals")
    with pytest.raises(ResourceError, match="task.n_targets=1000000000: would run about .* years"):
        fp.check(Limits(24 * GB, 3600.0, True))


def _cerebellum(gc: int):
    config = dm_cb_config()["cb"]["network"]
    config["populations"]["GC"]["assembly_size"] = gc
    return network_spec_from_config(config)


def test_the_synapse_estimate_is_exact_or_the_expected_number_for_the_paper_cerebellum():
    from cerebellum_lab.network.compiler import compile_network

    spec = _cerebellum(1000)
    network = compile_network(spec, 0)
    for name, projection in spec.projections.items():
        estimate, made = projection_synapses(spec, projection), network.projections[name].size
        if projection.connector.name == "Prob":  # binomial: within 4 standard deviations
            p = projection.connector.p
            assert abs(made - estimate) <= 4 * np.sqrt(estimate * (1 - p)) + 1, name
        else:
            assert made == estimate, name


def test_the_default_limits_admit_a_cerebellum_of_300000_granule_cells_on_24_gb():
    size = footprint(_cerebellum(300_000))
    assert size.synapses > 9e6
    Footprint(memory=[("GC", 300_000, size.peak_bytes, "cerebellum")]).check(Limits(24 * GB, 3600.0, False))
    with pytest.raises(ResourceError):
        huge = footprint(_cerebellum(10**9))
        Footprint(memory=[("GC", 10**9, huge.peak_bytes, "cerebellum")]).check(Limits(24 * GB, 3600.0, False))


def test_hydra_flags_are_told_from_overrides():
    args = split_argv(["-m", "seed=0,1", "--config-dir", "mine", "-cn", "other", "task=radial"])
    assert args.multirun and args.config_dir == "mine" and args.config_name == "other"
    assert args.overrides == ["seed=0,1", "task=radial"]
    assert split_argv(["--cfg", "job"]).informational and split_argv(["--help"]).informational
    assert split_argv(["--config-dir=mine"]).config_dir == "mine"


def test_a_yaml_error_is_one_line_naming_the_file_and_line(tmp_path):
    path = tmp_path / "broken.yaml"
    path.write_text("a: 1\nb: [1, 2\n")
    with pytest.raises(yaml.YAMLError) as info, open(path) as f:
        yaml.safe_load(f)
    line = one_line(info.value, "prog")
    assert line.startswith(f"prog: error: {path}:") and "\n" not in line and "invalid YAML" in line


def test_files_are_written_with_the_users_umask(tmp_path):
    from cerebellum_lab.storage.atomic_files import FILE_MODE, write_npz_atomic, write_text_atomic

    write_text_atomic(tmp_path / "a.json", "{}")
    write_npz_atomic(tmp_path / "b.npz", {"x": np.zeros(2)})
    mask = os.umask(0)
    os.umask(mask)
    assert 0o666 & ~mask == FILE_MODE
    for name in ("a.json", "b.npz"):
        assert (tmp_path / name).stat().st_mode & 0o777 == FILE_MODE
    with pytest.raises(TypeError, match="pickle"):
        write_npz_atomic(tmp_path / "c.npz", {"x": np.array([{}], dtype=object)})
    assert not (tmp_path / "c.npz").exists()


@pytest.mark.parametrize("text", ["name: x\npopulations: {PC: [a: 1\n", "name: x\nname: y\n",
                                  "name: !!python/object/apply:os.system ['true']\n"])
def test_a_broken_network_yaml_is_one_spec_error_naming_the_file(tmp_path, text):
    from cerebellum_lab.network.loading import load_network_spec
    from cerebellum_lab.network.spec import SpecError

    path = tmp_path / "net.yaml"
    path.write_text(text)
    with pytest.raises(SpecError) as info:
        load_network_spec(path)
    assert str(path) in str(info.value) and "\n" not in str(info.value)


def _raised(make):
    try:
        make()
    except Exception as error:  # noqa: BLE001 - the error itself is what is checked
        return error
    raise AssertionError("nothing was raised")


def test_one_line_follows_the_chain_python_prints():
    def replaced():  # ``raise … from None``: the library's error is not part of the refusal
        try:
            int("x")
        except ValueError:
            raise ConfigError("seed", "x", "must be an integer ≥ 0") from None

    def caused():
        try:
            int("x")
        except ValueError as error:
            raise ConfigError("seed", "x", "must be an integer ≥ 0") from error

    assert one_line(_raised(replaced), "prog") == "prog: error: seed=x: must be an integer ≥ 0"
    assert "invalid literal" in one_line(_raised(caused), "prog")


def test_an_error_line_echoes_a_long_value_shortened_to_its_ends_and_its_length():
    line = str(ConfigError("--at", list(range(10**6)), "must be distinct"))
    assert line == "--at=[0, 1, 2, 3, 4, 5, …, 999998, 999999] (1000000 items): must be distinct"
    huge = str(ConfigError("task.name", "x" * 10**6, "choose one of radial, random"))
    assert len(huge) < 300 and huge.endswith("(1000000 characters): choose one of radial, random")
    assert str(ConfigError("seed", [1, 2, 3], "x")) == "seed=[1, 2, 3]: x"  # short values as typed


def test_an_explicit_folder_is_claimed_by_the_output_folder_hydra_will_fill(tmp_path) -> None:
    """The claim makes Hydra's own output folder (hydra.output_subdir), so a run that names another, or none,
    is not left with an empty .hydra beside its files."""
    assert (claim_run_folder(tmp_path / "a", explicit=True, subdir=".meta") / ".meta").is_dir()
    assert not (tmp_path / "a" / ".hydra").exists()
    assert list(claim_run_folder(tmp_path / "b", explicit=True, subdir=None).iterdir()) == []
    assert (claim_run_folder(tmp_path / "c", explicit=True) / ".hydra").is_dir()  # Hydra's default


def _refuse_in_a_worker() -> None:
    raise ConfigError("controller.dm.reliable_region", {"center": None}, "give its center and radius")


def test_a_refusal_raised_in_a_worker_process_is_one_line_without_the_workers_traceback():
    """concurrent.futures chains the worker's traceback (text) to the error it sends back; the one line is the
    error's alone (cerebellum-lab-paper runs its experiments in a process pool)."""
    from concurrent.futures import ProcessPoolExecutor

    with ProcessPoolExecutor(1) as pool, pytest.raises(ConfigError) as caught:
        pool.submit(_refuse_in_a_worker).result()
    assert type(caught.value.__cause__).__name__ == "_RemoteTraceback"  # the chain this guards against
    line = one_line(caught.value, "cerebellum-lab-paper")
    assert line == ("cerebellum-lab-paper: error: controller.dm.reliable_region={'center': None}: give its center "
                    "and radius")
