"""Connectors give the degrees and probabilities they promise (statistically, with fixed seeds)."""

from __future__ import annotations

import numpy as np

from cerebellum_lab.network import connectors
from cerebellum_lab.network.spec import ConnectorSpec, IzhikevichSpec, PopulationSpec


def _rng(seed: int = 0) -> np.random.Generator:
    return np.random.default_rng(seed)


def test_rand_gives_exactly_n_distinct_pre_per_post_uniformly() -> None:
    pre, post = connectors.fixed_number_pre(120, 1000, 4, _rng())
    assert np.array_equal(np.bincount(post, minlength=1000), np.full(1000, 4))
    for j in range(1000):
        assert np.unique(pre[post == j]).size == 4
    # Every pre neuron is equally likely: out-degree ~ Binomial(1000, 4/120); chi-square over 120 cells.
    out_degree = np.bincount(pre, minlength=120)
    expected = 1000 * 4 / 120
    chi2 = ((out_degree - expected) ** 2 / expected).sum()
    assert chi2 < 170  # 119 degrees of freedom: p ≈ 0.002 at 170


def test_rand_per_assembly_takes_n_from_each_assembly() -> None:
    pre, post = connectors.fixed_number_pre_per_assembly(20, 6, 500, 1, _rng())
    for j in range(500):
        assemblies = np.sort(pre[post == j] // 20)
        assert np.array_equal(assemblies, np.arange(6))


def test_prob_connects_each_pair_with_probability_p() -> None:
    n_pre, n_post, p = 1000, 8, 0.8
    pre, post = connectors.fixed_probability(n_pre, n_post, p, _rng(1))
    total = n_pre * n_post
    # Binomial count: mean 6400, sd 35.8; 5 sd bounds.
    assert abs(pre.size - p * total) < 5 * np.sqrt(total * p * (1 - p))
    assert np.unique(pre.astype(np.int64) * n_post + post).size == pre.size  # no duplicate pairs
    in_degree = np.bincount(post, minlength=n_post)
    assert np.all(np.abs(in_degree - p * n_pre) < 5 * np.sqrt(n_pre * p * (1 - p)))


def test_all_to_all_and_one_to_one() -> None:
    pre, post = connectors.all_to_all(120, 4)
    assert pre.size == 480 and np.unique(pre * 4 + post).size == 480
    pre, post = connectors.one_to_one(8)
    assert np.array_equal(pre, post) and np.array_equal(pre, np.arange(8))


def _population(size: int, assemblies: list[str]) -> PopulationSpec:
    return PopulationSpec(neuron=IzhikevichSpec(), assembly_size=size, assemblies=assemblies)


def test_group_o2o_connects_assembly_k_to_assembly_k_by_name() -> None:
    io = _population(2, ["x_pos", "x_neg", "y_pos", "y_neg"])
    dcn = _population(1, ["x_neg", "x_pos", "y_neg", "y_pos"])  # other order on purpose
    pre, post = connectors.group_one_to_one(io, dcn)
    assert pre.size == 8
    for assembly in io.assemblies:
        pre_index = io.assemblies.index(assembly) * 2 + np.arange(2)
        post_index = dcn.assemblies.index(assembly)
        assert set(post[np.isin(pre, pre_index)]) == {post_index}


def test_self_connections_dropped_within_one_population() -> None:
    population = _population(10, ["a", "b"])
    spec = ConnectorSpec(type="GroupO2O", allow_self=False)
    pre, post = connectors.connect(spec, population, population, _rng(), same_population=True)
    assert not np.any(pre == post)
    assert pre.size == 2 * 10 * 9
    pre, post = connectors.connect(ConnectorSpec(type="Rand", n=3), population, population, _rng(),
                                   same_population=True)
    assert not np.any(pre == post) and np.array_equal(np.bincount(post), np.full(20, 3))


def test_pyNN_names_are_the_same_connectors() -> None:
    population = _population(5, ["a", "b"])
    a = connectors.connect(ConnectorSpec(type="Prob", p=0.3), population, population, _rng(7))
    b = connectors.connect(ConnectorSpec(type="FixedProbability", p=0.3), population, population, _rng(7))
    assert all(np.array_equal(x, y) for x, y in zip(a, b, strict=True))
