"""Ranges declared with the field (``Annotated[float, Bounds(...)]``), one validator naming the key (issue 26).

The outside reference is the refusal each key gave before the bounds moved next to the fields (the same words,
the value as written), and the interval arithmetic of the bounds themselves."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Annotated

import pytest

from cerebellum_lab.control.cb_controller import SmithSettings, cb_coding, smith_settings
from cerebellum_lab.control.cerebellum import CBCoding
from cerebellum_lab.control.differential_map import DMCoding
from cerebellum_lab.control.dm_controller import dm_coding
from cerebellum_lab.errors import ConfigError
from cerebellum_lab.typed_config import Bounds, check_bounds, field_bounds
from tests.control.cerebellum_factory import LOWER, UPPER, dm_cb_config


@dataclass
class _Probe:
    rate: Annotated[float, Bounds("must be > 0", low=0.0, low_open=True), Bounds("at most 1000", high=1000.0)]
    steps: Annotated[int, Bounds("a whole number in [0, 10]", 0, 10, integer=True)]
    reward: Annotated[float, Bounds("0 or in [-10, -0.001]", -10.0, -1e-3, also=(0.0,))]
    mode: Annotated[str, Bounds("choose a or b", choices=("a", "b"))]
    free: float


@pytest.mark.parametrize(("values", "key", "words"), [
    ({"rate": 0.0}, "p.rate", "must be > 0"),
    ({"rate": 1000.5}, "p.rate", "at most 1000"),
    ({"rate": math.nan}, "p.rate", "must be > 0"),
    ({"rate": True}, "p.rate", "must be > 0"),
    ({"steps": 2.5}, "p.steps", "a whole number in [0, 10]"),
    ({"steps": 11}, "p.steps", "a whole number in [0, 10]"),
    ({"reward": -0.0001}, "p.reward", "0 or in [-10, -0.001]"),
    ({"mode": "c"}, "p.mode", "choose a or b"),
])
def test_each_bound_refuses_what_it_does_not_admit_naming_the_key(values, key, words):
    with pytest.raises(ConfigError) as caught:
        check_bounds(_Probe, values, "p", ConfigError)
    value = next(iter(values.values()))
    assert (caught.value.key, caught.value.allowed) == (key, words)
    assert caught.value.value is value  # the value as written, not converted


def test_what_the_bounds_admit_passes_and_a_field_without_bounds_is_not_read():
    check_bounds(_Probe, {"rate": 1000, "steps": 10, "reward": 0, "mode": "b", "free": math.inf}, "p", ConfigError)
    check_bounds(_Probe, {"reward": -10.0, "steps": 0.0}, "p", ConfigError)
    assert set(field_bounds(_Probe)) == {"rate", "steps", "reward", "mode"}


@pytest.mark.parametrize(("key", "value", "words"), [
    ("coding.mf_amplitude", 0.0, "must be > 0"),
    ("coding.mf_amplitude", 2000.0, "must be in (0, 1000] (NeMo current)"),
    ("coding.io_rate_hz", 2000.0, "at most one spike per 1-ms step"),
    ("coding.cf_gain", 1.5, "must be in (0, 1] (weight per PF-CF pair)"),
    ("coding.settle_steps", 1001, "must be an integer in [0, 1000]"),
    ("coding.opposite_reward", -20.0, "must be 0 or in [-10, -0.001]"),
    ("coding.teaching", "hebb", "choose one of ['push_pull', 'gate', 'global', 'climbing_fibre']"),
])
def test_the_cerebellums_coding_is_refused_by_its_fields_bounds(key, value, words):
    coding = {**dm_cb_config()["cb"]["coding"], key.split(".")[1]: value}
    with pytest.raises(ConfigError) as caught:
        cb_coding(coding, LOWER, UPPER, 0.08)
    assert (caught.value.key, caught.value.value, caught.value.allowed) == (f"controller.cb.{key}", value, words)


def test_the_smith_settings_are_refused_by_their_fields_bounds_and_the_shipped_ones_pass():
    shipped = dm_cb_config()["smith"]
    assert isinstance(smith_settings(shipped), SmithSettings)
    assert isinstance(cb_coding(dm_cb_config()["cb"]["coding"], LOWER, UPPER, 0.08), CBCoding)
    for key, value, words in (("gain", 0.0, "must be in (0, 2]"), ("max_input_ratio", 0.5, "must be ≥ 1"),
                              ("teach_with", "later", "choose 'replay' or 'current'")):
        with pytest.raises(ConfigError) as caught:
            smith_settings({**shipped, key: value})
        assert (caught.value.key, caught.value.value, caught.value.allowed) == (f"controller.smith.{key}", value, words)


@dataclass
class _Optional:
    cap: Annotated[float | None, Bounds("in [1, 100]", 1.0, 100.0)]
    count: Annotated[int, Bounds("≥ 0", low=0, integer=True)]


def test_a_null_passes_a_field_typed_optional_and_is_refused_by_any_other():
    check_bounds(_Optional, {"cap": None, "count": 3}, "o", ConfigError)
    with pytest.raises(ConfigError) as caught:
        check_bounds(_Optional, {"count": None}, "o", ConfigError)
    assert (caught.value.key, caught.value.allowed) == ("o.count", "≥ 0")


def _shipped_dm() -> dict:
    """``controller=dm`` composed (the conjunctive input code, the even babbling), as a plain dict."""
    from hydra import compose, initialize_config_dir
    from omegaconf import OmegaConf

    from cerebellum_lab.apps.main import CONFIG_DIR

    with initialize_config_dir(config_dir=str(CONFIG_DIR), version_base="1.3"):
        return OmegaConf.to_container(compose(config_name="config", overrides=["controller=dm"]).controller,
                                      resolve=True)


@pytest.mark.parametrize(("key", "value", "words"), [  # the words each key gave before its bounds moved
    ("x_dot_max", 0.0, "must be > 0"),
    ("width", -1.0, "must be > 0"),
    ("input_amplitude", 5000.0, "must be at most 1000 (NeMo current units)"),
    ("noise_std", -0.5, "must be ≥ 0"),
    ("reference_speed", math.nan, "must be ≥ 0"),
    ("input_code.directions", 2, "must be an integer in 3 … 360"),
    ("input_code.theta_width", 0.0, "must be in (0, 10] (spacings of the preferred values)"),
    ("input_code.normalise", "sum", "choose one of ['max', 'none']"),
    ("input_code.min_speed", 1.0, "must be a speed in [0, 1) m/s"),
])
def test_the_dms_coding_is_refused_by_its_fields_bounds_naming_the_dms_own_key(key, value, words):
    dm = _shipped_dm()
    *parents, name = key.split(".")
    node = dm["coding"]
    for parent in parents:
        node = node[parent]
    node[name] = value
    with pytest.raises(ConfigError) as caught:
        dm_coding(dm, LOWER, UPPER, 0.08, "controller.dm")
    assert (caught.value.key, caught.value.value, caught.value.allowed) == (f"controller.dm.coding.{key}", value, words)


def test_the_conjunctive_code_needs_a_reference_speed_a_check_across_fields_beside_its_class():
    dm = _shipped_dm()
    assert dm["coding"]["input_code"] is not None  # the shipped DM uses the conjunctive code
    assert isinstance(dm_coding(dm, LOWER, UPPER, 0.08), DMCoding)
    dm["coding"]["reference_speed"] = 0.0
    with pytest.raises(ConfigError, match="needs a reference speed > 0") as caught:
        dm_coding(dm, LOWER, UPPER, 0.08)
    assert caught.value.key == "controller.coding.reference_speed"


@pytest.mark.parametrize(("changes", "key", "words"), [
    ({"iterations": -1}, "iterations", "must be an integer ≥ 0"),
    ({"theta_dot_max": 0.0}, "theta_dot_max", "must be > 0 rad/s"),
    ({"grid": 0}, "grid", "must be an integer in 1 … 100 (cells per joint)"),
    ({"checkpoint_every": -5}, "checkpoint_every", "must be an integer ≥ 0 (0: only at the end)"),
    ({"teach_velocity": "guessed"}, "teach_velocity", "choose 'measured' (encoder Δθ/Δt) or 'commanded'"),
    ({"strategy": "spiral"}, "strategy", "choose one of 'random', 'coverage', 'even'"),
    ({"strategy": "even", "drift": 2.0}, "drift", "the even strategy needs a drift in [0, 1]"),
    ({"strategy": "even", "drift": None}, "drift", "the even strategy needs a drift in [0, 1]"),  # across fields
    ({"novelty_directions": 12, "novelty_cap": None}, "novelty_cap", "novelty weighting needs a cap in [1, 100]"),
    ({"revisit": "least_visited", "probe_every": 2}, "probe_every",
     "only with an error-driven revisit (largest_error…); null otherwise"),
])
def test_the_babbling_settings_are_refused_by_their_bounds_and_their_checks_across_fields(changes, key, words):
    from cerebellum_lab.control.dm_controller import babbling_settings

    dm = _shipped_dm()
    dm["babbling"].update(changes)
    with pytest.raises(ConfigError) as caught:
        babbling_settings(dm, "controller.dm")
    assert (caught.value.key, caught.value.allowed) == (f"controller.dm.babbling.{key}", words)


@pytest.mark.parametrize(("key", "value", "words"), [
    ("rotation_amplitude_deg", 90.0, "must be in [0, 90) degrees (a larger rotation makes the loop diverge)"),
    ("gain_amplitude", 1.0, "must be in [0, 1)"),
    ("n_modes", 0, "must be an integer in 1 … 1000"),
    ("max_wavenumber", 101, "must be an integer in 1 … 100"),
])
def test_the_coarse_maps_ranges_live_with_its_settings(key, value, words):
    from cerebellum_lab.control.classical import CoarseSettings, coarse_settings

    shipped = {"rotation_amplitude_deg": 30.0, "gain_amplitude": 0.3, "n_modes": 6, "max_wavenumber": 2}
    assert coarse_settings(shipped) == CoarseSettings(30.0, 0.3, 6, 2)
    with pytest.raises(ConfigError) as caught:
        coarse_settings({**shipped, key: value})
    assert (caught.value.key, caught.value.value, caught.value.allowed) == (f"controller.{key}", value, words)
