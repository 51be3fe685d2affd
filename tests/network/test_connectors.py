"""Connectors give the degrees and probabilities they promise (statistically, with fixed seeds)."""

from __future__ import annotations

import numpy as np
import pytest

from cerebellum_lab.network import connectors
from cerebellum_lab.network.connector_registry import ConnectorError, Ends, parse_connector
from cerebellum_lab.network.spec import IzhikevichSpec, PopulationSpec, SpecError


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
    return PopulationSpec(neuron=IzhikevichSpec(a=0.02, b=0.2, c=-65.0, d=8.0), assembly_size=size,
                          assemblies=assemblies, v0=-65.0, bias=0.0)


def _connector(**config):
    return parse_connector(config, "connector", SpecError)


def _within(population: PopulationSpec) -> Ends:
    return Ends("P", "P", population, population)


def test_group_o2o_connects_assembly_k_to_assembly_k_by_name() -> None:
    io = _population(2, ["x_pos", "x_neg", "y_pos", "y_neg"])
    dcn = _population(1, ["x_neg", "x_pos", "y_neg", "y_pos"])  # other order on purpose
    pre, post = connectors.group_one_to_one(io, dcn)
    assert pre.size == 8
    for assembly in io.assemblies:
        pre_index = io.assemblies.index(assembly) * 2 + np.arange(2)
        post_index = dcn.assemblies.index(assembly)
        assert set(post[np.isin(pre, pre_index)]) == {post_index}


def test_group_o2o_keeps_each_pair_of_its_assemblies_with_its_pair_probability() -> None:
    pc = _population(40, ["x_pos", "x_neg"])
    dcn = _population(50, ["x_pos", "x_neg"])
    ends = Ends("PC", "DCN", pc, dcn)
    every = _connector(type="GroupO2O")
    thinned = _connector(type="GroupO2O", pair_probability=0.3)
    all_pre, all_post = every.build(ends, _rng())
    pre, post = thinned.build(ends, _rng(5))
    kept = set(zip(pre.tolist(), post.tolist(), strict=True))
    assert kept < set(zip(all_pre.tolist(), all_post.tolist(), strict=True))
    n_pairs = all_pre.size  # 2 × 40 × 50 = 4000: Binomial(4000, 0.3) has sd 29
    assert abs(pre.size - 0.3 * n_pairs) < 4 * 29 and thinned.count(ends) == round(0.3 * n_pairs)
    # The post neurons of one assembly see different subsets of it: no two share all their inputs.
    subsets = {tuple(pre[post == j].tolist()) for j in range(dcn.size)}
    assert len(subsets) == dcn.size
    again = thinned.build(ends, _rng(5))
    assert np.array_equal(again[0], pre) and np.array_equal(again[1], post)
    # p = 1 draws nothing from the generator: the paper's wiring, and every stream after it, stay as they were.
    rng = _rng(7)
    every.build(ends, rng)
    assert rng.random() == _rng(7).random()
    with pytest.raises(ConnectorError, match="probability"):
        _connector(type="GroupO2O", pair_probability=1.5).check(ends)
    # a Prob's p left over from a Hydra merge ({type: Prob, p: 0.8} then {type: GroupO2O}) wires every pair
    merged = _connector(type="GroupO2O", p=0.8, n=None, pair_probability=None)
    assert merged.pair_probability == 1.0 and merged.count(ends) == n_pairs


def test_self_connections_dropped_within_one_population() -> None:
    population = _population(10, ["a", "b"])
    group = _connector(type="GroupO2O", allow_self=False)
    pre, post = group.build(_within(population), _rng())
    assert not np.any(pre == post)
    assert pre.size == 2 * 10 * 9 == group.count(_within(population))
    rand = _connector(type="Rand", n=3, allow_self=False)
    pre, post = rand.build(_within(population), _rng())
    assert not np.any(pre == post) and np.array_equal(np.bincount(post), np.full(20, 3))
    assert pre.size == rand.count(_within(population))


def test_rand_onto_its_own_population_without_self_needs_one_candidate_fewer() -> None:
    """n = the population's size cannot be drawn without the neuron itself: refused in the check (one line),
    not by numpy's sampler during the build."""
    population = _population(10, ["a", "b"])  # 20 neurons
    _connector(type="Rand", n=19, allow_self=False).check(_within(population))
    with pytest.raises(ConnectorError, match="n ≤ 19 .*allow_self is false"):
        _connector(type="Rand", n=20, allow_self=False).check(_within(population))
    _connector(type="Rand", n=20, allow_self=True).check(_within(population))


def test_pyNN_names_are_the_same_connectors() -> None:
    population = _population(5, ["a", "b"])
    a = _connector(type="Prob", p=0.3, allow_self=True).build(_within(population), _rng(7))
    b = _connector(type="FixedProbability", p=0.3, allow_self=True).build(_within(population), _rng(7))
    assert all(np.array_equal(x, y) for x, y in zip(a, b, strict=True))
    for canonical, alias in (("Rand", "FixedNumberPre"), ("RandPerAssembly", "FixedNumberPrePerAssembly"),
                             ("Prob", "FixedProbability"), ("A2A", "AllToAll"), ("O2O", "OneToOne"),
                             ("GroupO2O", "AssemblyToAssembly")):
        assert type(_connector(type=alias, n=1, p=0.5)) is type(_connector(type=canonical, n=1, p=0.5))
        assert type(_connector(type=alias, n=1, p=0.5)).name == canonical


def test_every_count_is_what_the_builder_makes() -> None:
    """The footprint's estimate is each connector's ``count``: exact for every deterministic wiring, within
    and between populations, with and without self-connections."""
    a, b = _population(6, ["x", "y", "z"]), _population(4, ["z", "y", "x"])
    cases = [{"type": "Rand", "n": 3}, {"type": "RandPerAssembly", "n": 2}, {"type": "A2A"},
             {"type": "GroupO2O"}, {"type": "GroupO2O", "assembly_map": {"x": "y", "y": "x"}}]
    for config in cases:
        for allow_self in (False, True):
            connector = _connector(**config, allow_self=allow_self)
            for ends in (Ends("a", "b", a, b), _within(a)):
                made = connector.build(ends, _rng(3))[0].size
                if config["type"] == "RandPerAssembly" and ends.same_population and not allow_self:
                    continue  # a self pair is drawn at random: its count is the expected number
                assert made == connector.count(ends), (config, allow_self, ends.pre_name)
    for allow_self in (False, True):
        o2o = _connector(type="O2O", allow_self=allow_self)
        assert o2o.build(_within(a), _rng())[0].size == o2o.count(_within(a)) == (18 if allow_self else 0)
