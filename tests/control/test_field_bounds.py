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
