"""Connection rules: one function per connector, each returning (pre, post) local index arrays.

Indices are local to the two populations (0 … size − 1); the compiler offsets them. Every function
takes its random draws from the generator it is given, so a projection's wiring depends only on the
run's seed and the projection's name. Pairs come out sorted by post neuron, then pre neuron, which
keeps the synapse order (the synapse's identity) independent of implementation details.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from cerebellum_lab.network.spec import CONNECTOR_ALIASES, ConnectorSpec, PopulationSpec

Pairs = tuple[np.ndarray, np.ndarray]


def _pairs(pre: np.ndarray, post: np.ndarray) -> Pairs:
    pre = np.asarray(pre, dtype=np.int64)
    post = np.asarray(post, dtype=np.int64)
    order = np.lexsort((pre, post))
    return pre[order], post[order]


def _drop_self(pre: np.ndarray, post: np.ndarray, same_population: bool, allow_self: bool) -> Pairs:
    if same_population and not allow_self:
        keep = pre != post
        return pre[keep], post[keep]
    return pre, post


def fixed_number_pre(n_pre: int, n_post: int, n: int, rng: np.random.Generator, *, exclude_self: bool = False) -> Pairs:
    """``Rand``: ``n`` distinct random pre neurons for every post neuron (in-degree exactly ``n``)."""
    pre_rows = []
    for post in range(n_post):
        if exclude_self and post < n_pre:
            candidates = np.delete(np.arange(n_pre), post)
        else:
            candidates = np.arange(n_pre)
        pre_rows.append(rng.choice(candidates, size=n, replace=False))
    pre = np.concatenate(pre_rows) if pre_rows else np.zeros(0, np.int64)
    post = np.repeat(np.arange(n_post), n)
    return _pairs(pre, post)


def fixed_number_pre_per_assembly(
    pre_assembly_size: int, n_pre_assemblies: int, n_post: int, n: int, rng: np.random.Generator
) -> Pairs:
    """``RandPerAssembly``: ``n`` distinct random pre neurons from each pre assembly per post neuron."""
    pre_rows = []
    for _post in range(n_post):
        for assembly in range(n_pre_assemblies):
            chosen = rng.choice(pre_assembly_size, size=n, replace=False)
            pre_rows.append(assembly * pre_assembly_size + chosen)
    pre = np.concatenate(pre_rows) if pre_rows else np.zeros(0, np.int64)
    post = np.repeat(np.arange(n_post), n * n_pre_assemblies)
    return _pairs(pre, post)


def fixed_probability(n_pre: int, n_post: int, p: float, rng: np.random.Generator) -> Pairs:
    """``Prob``: every (pre, post) pair independently with probability ``p``."""
    mask = rng.random((n_post, n_pre)) < p
    post, pre = np.nonzero(mask)
    return _pairs(pre, post)


def all_to_all(n_pre: int, n_post: int) -> Pairs:
    """``A2A``: every pair."""
    post, pre = np.meshgrid(np.arange(n_post), np.arange(n_pre), indexing="ij")
    return _pairs(pre.ravel(), post.ravel())


def one_to_one(n: int) -> Pairs:
    """``O2O``: pre i → post i."""
    index = np.arange(n)
    return _pairs(index, index)


def group_one_to_one(pre: PopulationSpec, post: PopulationSpec, assembly_map: dict[str, str] | None = None) -> Pairs:
    """``GroupO2O``: all of pre assembly k → all of post assembly k.

    Assemblies are paired by ``assembly_map`` ({pre: post}; unmapped pre assemblies connect nowhere)
    when given, else by name when the two populations name the same set of assemblies (so the order
    in YAML cannot silently cross the wiring), otherwise by position.
    """
    pre_names, post_names = pre.assembly_names, post.assembly_names
    if assembly_map is not None:
        post_of_pre = [post_names.index(assembly_map[name]) if name in assembly_map else None for name in pre_names]
    elif set(pre_names) == set(post_names):
        post_of_pre = [post_names.index(name) for name in pre_names]
    else:
        post_of_pre = list(range(len(pre_names)))
    pre_rows, post_rows = [], []
    for pre_assembly, post_assembly in enumerate(post_of_pre):
        if post_assembly is None:
            continue
        pre_index = pre_assembly * pre.assembly_size + np.arange(pre.assembly_size)
        post_index = post_assembly * post.assembly_size + np.arange(post.assembly_size)
        grid_post, grid_pre = np.meshgrid(post_index, pre_index, indexing="ij")
        pre_rows.append(grid_pre.ravel())
        post_rows.append(grid_post.ravel())
    return _pairs(np.concatenate(pre_rows), np.concatenate(post_rows))


def connect(
    connector: ConnectorSpec,
    pre: PopulationSpec,
    post: PopulationSpec,
    rng: np.random.Generator,
    *,
    same_population: bool = False,
) -> Pairs:
    """Dispatch a validated :class:`ConnectorSpec` to its rule; returns local (pre, post) indices."""
    kind = CONNECTOR_ALIASES[connector.type]
    builders: dict[str, Callable[[], Pairs]] = {
        "Rand": lambda: fixed_number_pre(
            pre.size, post.size, int(connector.n), rng, exclude_self=same_population and not connector.allow_self
        ),
        "RandPerAssembly": lambda: fixed_number_pre_per_assembly(
            pre.assembly_size, pre.n_assemblies, post.size, int(connector.n), rng
        ),
        "Prob": lambda: fixed_probability(pre.size, post.size, float(connector.p), rng),
        "A2A": lambda: all_to_all(pre.size, post.size),
        "O2O": lambda: one_to_one(pre.size),
        "GroupO2O": lambda: group_one_to_one(pre, post, connector.assembly_map),
    }
    pre_index, post_index = builders[kind]()
    if kind != "Rand":
        pre_index, post_index = _drop_self(pre_index, post_index, same_population, connector.allow_self)
    return pre_index, post_index
