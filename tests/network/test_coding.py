"""Gaussian receptive fields (the paper's MF equation), rate decoding, the DCN read-out."""

from __future__ import annotations

import math

import numpy as np
import pytest

from cerebellum_lab.network.coding import (
    EncoderBank,
    GaussianEncoder,
    dcn_decode,
    firing_rates_hz,
    io_rates,
    regular_spike_mask,
)


def test_encoder_is_the_papers_gaussian() -> None:
    encoder = GaussianEncoder(lo=-1.0, hi=1.0, n=21, amplitude=10.0)
    assert encoder.sigma == pytest.approx(0.1)
    value = 0.237
    for i, centre in enumerate(encoder.centres):
        expected = math.exp(-((value - centre) ** 2) / (2 * 0.1**2))
        assert encoder.activation(value)[i] == pytest.approx(expected, rel=1e-12)
    assert encoder.currents(value).dtype == np.float32
    assert encoder.currents(value).max() == pytest.approx(10.0 * math.exp(-(0.037**2) / 0.02), rel=1e-6)


def test_encoder_clips_and_refuses_nan() -> None:
    encoder = GaussianEncoder(0.0, 1.0, 11)
    assert np.array_equal(encoder.activation(5.0), encoder.activation(1.0))
    with pytest.raises(ValueError, match="non-finite"):
        encoder.activation(float("nan"))


def test_population_vector_recovers_encoded_values() -> None:
    encoder = GaussianEncoder(-0.5, 0.5, 20)
    for value in np.linspace(-0.4, 0.4, 9):
        counts = np.round(100 * encoder.activation(value))
        assert encoder.decode(counts) == pytest.approx(value, abs=0.01)
    assert math.isnan(encoder.decode(np.zeros(20)))


def test_dcn_decode_equation() -> None:
    # (Σα+ − Σα−)/(α_max·n_DCN)·ẋ_max: two neurons per assembly.
    assert dcn_decode([100, 60], [20, 0], rate_max_hz=200.0, x_dot_max=0.05) == pytest.approx(
        (160 - 20) / (200 * 2) * 0.05
    )
    assert dcn_decode([50], [50], 100.0, 1.0) == 0.0


def test_io_rule_and_rates() -> None:
    assert io_rates(0.3, 10.0) == (10.0, 0.0)
    assert io_rates(-0.3, 10.0) == (0.0, 10.0)
    assert io_rates(0.0, 10.0) == (0.0, 0.0)
    assert np.allclose(firing_rates_hz(np.array([8, 0]), 80), [100.0, 0.0])


@pytest.mark.parametrize("rate", [5.0, 12.5, 50.0, 250.0])
def test_regular_mask_fires_at_the_rate(rate: float) -> None:
    mask = regular_spike_mask(rate, 4000, 3, phase=np.array([0.0, 13.0, 57.0]))
    assert np.all(np.abs(mask.sum(axis=0) - rate * 4.0) <= 1)


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_an_encoder_bank_gives_each_encoders_currents_bit_for_bit(seed):
    """The bank is the encoders' own arithmetic, element by element: the controllers' inputs (and with them
    every spike of a run) do not change when they encode through it."""
    rng = np.random.default_rng(seed)
    for _ in range(50):
        n = int(rng.integers(2, 60))
        encoders = []
        for _ in range(int(rng.integers(1, 9))):
            lo = float(rng.uniform(-3.0, 1.0))
            encoders.append(GaussianEncoder(lo, lo + float(rng.uniform(0.01, 5.0)), n, float(rng.uniform(1.0, 80.0)),
                                            float(rng.uniform(0.3, 2.0))))
        bank = EncoderBank(encoders)
        for _ in range(10):  # inside, outside (clipped) and on the bounds of each range
            values = np.array([rng.choice([rng.uniform(e.lo - 1.0, e.hi + 1.0), e.lo, e.hi]) for e in encoders])
            expected = np.stack([e.currents(float(v)) for e, v in zip(encoders, values, strict=True)])
            got = bank.currents(values)
            assert got.dtype == np.float32 and np.array_equal(got.view(np.uint32), expected.view(np.uint32))


def test_an_encoder_bank_refuses_what_its_encoders_refuse():
    bank = EncoderBank([GaussianEncoder(0.0, 1.0, 5), GaussianEncoder(-1.0, 1.0, 5)])
    with pytest.raises(ValueError, match="non-finite"):
        bank.currents([0.5, np.nan])
    with pytest.raises(ValueError, match="expected 2 values"):
        bank.currents([0.5])
    with pytest.raises(ValueError, match="one size"):
        EncoderBank([GaussianEncoder(0.0, 1.0, 5), GaussianEncoder(0.0, 1.0, 6)])


@pytest.mark.parametrize("layout", ["back_to_back", "scattered"])
def test_an_encoder_bank_writes_each_encoders_currents_into_its_neurons(layout):
    encoders = [GaussianEncoder(-1.0, 1.0, 4, 10.0), GaussianEncoder(0.0, 2.0, 4, 5.0), GaussianEncoder(0.0, 1.0, 4)]
    starts = (2, 6, 10) if layout == "back_to_back" else (14, 2, 8)
    slices = [slice(a, a + 4) for a in starts]
    values = np.array([0.3, 1.7, -2.0])
    rows = np.random.default_rng(0).normal(size=(3, 20)).astype(np.float32)
    expected_set, expected_add = rows.copy(), rows.copy()
    for encoder, part, value in zip(encoders, slices, values, strict=True):
        expected_set[:, part] = encoder.currents(float(value))
        expected_add[:, part] += encoder.currents(float(value))
    bank = EncoderBank(encoders, slices)
    added = rows.copy()
    bank.write(added, values, add=True)
    bank.write(rows, values)
    assert np.array_equal(rows, expected_set) and np.array_equal(added, expected_add)
    with pytest.raises(ValueError, match="needs as many slices"):
        EncoderBank(encoders, slices[:2])
