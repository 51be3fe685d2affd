"""The loop's delays carry their unit (``*_periods``); the old names keep working everywhere a config is made."""

from __future__ import annotations

import contextlib

import pytest

from cerebellum_lab.config.renamed_keys import RENAMED, check_renamed_keys
from cerebellum_lab.errors import ConfigError
from cerebellum_lab.jobs.runner import check_job


def _get(cfg: dict, path: str):
    for part in path.split("."):
        cfg = cfg[part]
    return cfg


def _without_old_names(cfg: dict) -> dict:
    """``cfg`` with every old name's entry dropped (it is the one place the two spellings differ)."""
    cfg = {k: (_without_old_names(v) if isinstance(v, dict) else v) for k, v in cfg.items()}
    for old in RENAMED.values():
        parent, leaf = old.rsplit(".", 1)
        with contextlib.suppress(KeyError, TypeError):
            _get(cfg, parent).pop(leaf, None)
    return cfg


@pytest.mark.parametrize("setup", [
    ("controller=smith",),                       # controller.delay_periods follows the camera's
    ("experiment=paper/radial",),                # an experiment file that sets its own default (2)
    ("experiment=study/lesions",),               # … and one that sets 8
])
@pytest.mark.parametrize("periods", [0, 3])
def test_the_old_name_gives_the_same_config_as_the_new(make_cfg, setup, periods) -> None:
    new = make_cfg(*setup, f"robot.camera.delay_periods={periods}", f"robot.encoder.delay_periods={periods}")
    old = make_cfg(*setup, f"robot.camera.delay={periods}", f"robot.encoder.delay={periods}")
    assert _get(old, "robot.camera.delay_periods") == periods
    assert _get(old, "robot.encoder.delay_periods") == periods
    assert _without_old_names(old) == _without_old_names(new)
    check_job(old)
    check_job(new)


def test_defaults_come_from_the_yaml_when_neither_name_is_given(make_cfg) -> None:
    assert _get(make_cfg(), "robot.camera.delay_periods") == 0
    assert _get(make_cfg("experiment=paper/contour"), "robot.camera.delay_periods") == 2
    smith = make_cfg("controller=smith", "robot.camera.delay_periods=4")
    assert _get(smith, "controller.delay_periods") == 4 and _get(smith, "controller.delay") is None
    mismatched = make_cfg("controller=smith", "robot.camera.delay_periods=4", "controller.delay=1")
    assert _get(mismatched, "controller.delay_periods") == 1


def test_both_names_with_different_values_are_refused_naming_the_old_one(make_cfg) -> None:
    both = make_cfg("robot.camera.delay=4", "robot.camera.delay_periods=5")
    with pytest.raises(ConfigError, match=r"^robot\.camera\.delay=4: is the old name of robot\.camera\.delay_periods"):
        check_renamed_keys(both)
    check_renamed_keys(make_cfg("robot.camera.delay=4", "robot.camera.delay_periods=4"))  # the same value: fine


@pytest.mark.parametrize("typed, named", [
    ("robot.camera.delay=-1", "robot.camera.delay=-1"),
    ("robot.camera.delay_periods=-1", "robot.camera.delay_periods=-1"),
    ("robot.encoder.delay=-2", "robot.encoder.delay=-2"),
])
def test_a_refusal_names_the_key_as_the_user_typed_it(make_cfg, typed, named) -> None:
    with pytest.raises(ConfigError) as refused:
        check_job(make_cfg(typed))
    assert str(refused.value).startswith(named + ":"), str(refused.value)


def test_overrides_are_renamed_before_hydra_parses_them() -> None:
    from cerebellum_lab.config.renamed_keys import renamed_overrides

    assert renamed_overrides(["-m", "robot.camera.delay=0,3", "+robot.encoder.delay=1", "controller.delay=2",
                              "seed=1", "--config-dir", "x"]) == [
        "-m", "robot.camera.delay_periods=0,3", "+robot.encoder.delay_periods=1", "controller.delay_periods=2",
        "seed=1", "--config-dir", "x"]
    with pytest.raises(ConfigError, match=r"^robot\.camera\.delay: is the old name of robot\.camera\.delay_periods"):
        renamed_overrides(["robot.camera.delay=3", "robot.camera.delay_periods=3"])


@pytest.mark.parametrize("name", ["robot.camera.delay", "robot.camera.delay_periods"])
def test_an_old_name_sweep_replaces_the_experiment_files_sweep_of_the_new_name(name) -> None:
    """experiment=classical_table sweeps robot.camera.delay_periods: 0,3; the user's sweep of the same key
    under either name replaces it (Hydra would otherwise take the product of two keys)."""
    from hydra import initialize_config_dir
    from hydra.core.override_parser.overrides_parser import OverridesParser

    from cerebellum_lab.config.renamed_keys import renamed_overrides
    from cerebellum_lab.guards.preflight import _job_configs, split_argv
    from cerebellum_lab.paths import CONFIG_DIR

    argv = split_argv(renamed_overrides(["-m", "experiment=classical_table", f"{name}=5"]))
    with initialize_config_dir(str(CONFIG_DIR), version_base="1.3"):
        _, jobs, _ = _job_configs("config", argv, OverridesParser.create())
    delays = {o for job in jobs for o in job if o.startswith("robot.camera.delay")}
    assert delays == {"robot.camera.delay_periods=5"}, delays


def test_a_file_that_sets_only_the_old_name_gets_its_value_through_the_schema() -> None:
    """A user's own robot file written before the rename (``camera: {delay: 2}``) on the typed schema."""
    from omegaconf import OmegaConf

    from cerebellum_lab.config.schema import CameraConfig, register_schemas

    register_schemas()
    assert OmegaConf.merge(OmegaConf.structured(CameraConfig), {"delay": 2}).delay_periods == 2
    assert OmegaConf.merge(OmegaConf.structured(CameraConfig), {"delay_periods": 3}).delay_periods == 3
    with pytest.raises(Exception, match="set it, or its old name 'delay'"):
        _ = OmegaConf.merge(OmegaConf.structured(CameraConfig), {}).delay_periods
