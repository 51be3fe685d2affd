"""The built-in connectors: one registered class per connection rule (see ``connector_registry``).

Each class holds the rule's parameters, its checks, its builder and its synapse count. Indices are local
to the two populations (0 … size − 1); the compiler offsets them. Every builder takes its random draws
from the generator it is given, so a projection's wiring depends only on the run's seed and the
projection's name. Pairs come out sorted by post neuron, then pre neuron, which keeps the synapse order
(the synapse's identity) independent of implementation details.

Names are the paper's (``Rand``, ``Prob``, ``A2A``, ``O2O``) with the PyNN names as aliases, plus
``RandPerAssembly`` and ``GroupO2O`` for the per-assembly wirings the text describes.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from cerebellum_lab.network.connector_registry import (
    EXCLUSIVE,
    Connector,
    ConnectorError,
    Ends,
    Pairs,
    PopulationShape,
    drop_self,
    register_connector,
    sorted_pairs,
)

#: A ``Prob`` connector draws one float64 per (pre, post) pair, plus its mask.
BYTES_PER_PROB_PAIR = 9


# --- the rules as functions of sizes (tested on their own) ---------------------------------------


def fixed_number_pre(n_pre: int, n_post: int, n: int, rng: np.random.Generator, *, exclude_self: bool = False) -> Pairs:
    """``n`` distinct random pre neurons for every post neuron (in-degree exactly ``n``)."""
    pre_rows = []
    for post in range(n_post):
        if exclude_self and post < n_pre:
            candidates = np.delete(np.arange(n_pre), post)
        else:
            candidates = np.arange(n_pre)
        pre_rows.append(rng.choice(candidates, size=n, replace=False))
    pre = np.concatenate(pre_rows) if pre_rows else np.zeros(0, np.int64)
    post = np.repeat(np.arange(n_post), n)
    return sorted_pairs(pre, post)


def fixed_number_pre_per_assembly(
    pre_assembly_size: int, n_pre_assemblies: int, n_post: int, n: int, rng: np.random.Generator
) -> Pairs:
    """``n`` distinct random pre neurons from each pre assembly per post neuron."""
    pre_rows = []
    for _post in range(n_post):
        for assembly in range(n_pre_assemblies):
            chosen = rng.choice(pre_assembly_size, size=n, replace=False)
            pre_rows.append(assembly * pre_assembly_size + chosen)
    pre = np.concatenate(pre_rows) if pre_rows else np.zeros(0, np.int64)
    post = np.repeat(np.arange(n_post), n * n_pre_assemblies)
    return sorted_pairs(pre, post)


def fixed_probability(n_pre: int, n_post: int, p: float, rng: np.random.Generator) -> Pairs:
    """Every (pre, post) pair independently with probability ``p``."""
    mask = rng.random((n_post, n_pre)) < p
    post, pre = np.nonzero(mask)
    return sorted_pairs(pre, post)


def all_to_all(n_pre: int, n_post: int) -> Pairs:
    """Every pair."""
    post, pre = np.meshgrid(np.arange(n_post), np.arange(n_pre), indexing="ij")
    return sorted_pairs(pre.ravel(), post.ravel())


def one_to_one(n: int) -> Pairs:
    """pre i → post i."""
    index = np.arange(n)
    return sorted_pairs(index, index)


def assembly_pairing(
    pre: PopulationShape, post: PopulationShape, assembly_map: dict[str, str] | None
) -> list[tuple[int, int]]:
    """(pre assembly, post assembly) index pairs of a group-wise one-to-one.

    By ``assembly_map`` ({pre: post}; unmapped pre assemblies connect nowhere) when given, else by name
    when the two populations name the same set of assemblies (so the order in YAML cannot silently cross
    the wiring), otherwise by position.
    """
    pre_names, post_names = pre.assembly_names, post.assembly_names
    if assembly_map is not None:
        return [(k, post_names.index(assembly_map[name])) for k, name in enumerate(pre_names) if name in assembly_map]
    if set(pre_names) == set(post_names):
        return [(k, post_names.index(name)) for k, name in enumerate(pre_names)]
    return [(k, k) for k in range(len(pre_names))]


def group_one_to_one(
    pre: PopulationShape,
    post: PopulationShape,
    assembly_map: dict[str, str] | None = None,
    p: float = 1.0,
    rng: np.random.Generator | None = None,
) -> Pairs:
    """All of pre assembly k → all of post assembly k (paired as :func:`assembly_pairing` says).

    With ``p`` < 1 each such pair is kept with probability ``p`` (one uniform draw per pair of each paired
    assembly, in the pairing's order, from ``rng``), so that the post neurons of an assembly see different
    subsets of their pre assembly; ``p`` = 1 draws nothing.
    """
    pre_rows, post_rows = [], []
    for pre_assembly, post_assembly in assembly_pairing(pre, post, assembly_map):
        pre_index = pre_assembly * pre.assembly_size + np.arange(pre.assembly_size)
        post_index = post_assembly * post.assembly_size + np.arange(post.assembly_size)
        grid_post, grid_pre = np.meshgrid(post_index, pre_index, indexing="ij")
        if p < 1.0:
            keep = rng.random(grid_pre.shape) < p
            grid_pre, grid_post = grid_pre[keep], grid_post[keep]
        pre_rows.append(grid_pre.ravel())
        post_rows.append(grid_post.ravel())
    if not pre_rows:
        return sorted_pairs(np.zeros(0, np.int64), np.zeros(0, np.int64))
    return sorted_pairs(np.concatenate(pre_rows), np.concatenate(post_rows))


def _self_pairs(ends: Ends, exclude: bool) -> int:
    """Pairs (i, i) that an all-pairs wiring of ``ends`` contains and leaves out."""
    return min(ends.pre.size, ends.post.size) if exclude else 0


# --- the registered connectors ---------------------------------------------------------------------


@register_connector("Rand", "FixedNumberPre")
@dataclass(frozen=True, kw_only=True)
class FixedNumberPre(Connector):
    """``n`` distinct random pre neurons per post neuron (the paper's ``Rand``, PyNN's ``FixedNumberPre``)."""

    n: int

    def check(self, ends: Ends) -> None:
        # onto its own population without self-synapses, a neuron has one candidate fewer
        available = ends.pre.size - (1 if self.exclude_self(ends) else 0)
        if not 1 <= self.n <= available:
            raise ConnectorError("n", f"{self.n} is not allowed; {self.type} needs 1 ≤ n ≤ {available} "
                                      f"(pre neurons in {ends.pre_name}"
                                      + (", less the neuron itself: allow_self is false)" if available < ends.pre.size
                                         else ")"))

    def build(self, ends: Ends, rng: np.random.Generator) -> Pairs:
        return fixed_number_pre(ends.pre.size, ends.post.size, self.n, rng, exclude_self=self.exclude_self(ends))

    def count(self, ends: Ends) -> int:
        return self.n * ends.post.size


@register_connector("RandPerAssembly", "FixedNumberPrePerAssembly")
@dataclass(frozen=True, kw_only=True)
class FixedNumberPrePerAssembly(Connector):
    """``n`` distinct random pre neurons from *each* pre assembly per post neuron (the text's "one random
    MF neuron from each assembly" is ``n: 1``)."""

    n: int

    def check(self, ends: Ends) -> None:
        if not 1 <= self.n <= ends.pre.assembly_size:
            raise ConnectorError("n", f"{self.n} is not allowed; {self.type} needs 1 ≤ n ≤ {ends.pre.assembly_size} "
                                      "(pre neurons per assembly)")

    def build(self, ends: Ends, rng: np.random.Generator) -> Pairs:
        pairs = fixed_number_pre_per_assembly(ends.pre.assembly_size, ends.pre.n_assemblies, ends.post.size,
                                              self.n, rng)
        return drop_self(pairs, self.exclude_self(ends))

    def count(self, ends: Ends) -> int:
        """Exact between two populations; within one, the expected number (a self pair is drawn at random)."""
        total = self.n * ends.pre.n_assemblies * ends.post.size
        if self.exclude_self(ends):
            total -= round(ends.post.size * self.n / ends.pre.assembly_size)
        return total


@register_connector("Prob", "FixedProbability")
@dataclass(frozen=True, kw_only=True)
class FixedProbability(Connector):
    """Each (pre, post) pair with probability ``p`` in (0, 1] (the paper's ``Prob``)."""

    p: float

    def check(self, ends: Ends) -> None:
        if not 0.0 < self.p <= 1.0:
            raise ConnectorError("p", f"{self.p} is not allowed; a probability must be in (0, 1]")

    def build(self, ends: Ends, rng: np.random.Generator) -> Pairs:
        pairs = fixed_probability(ends.pre.size, ends.post.size, self.p, rng)
        return drop_self(pairs, self.exclude_self(ends))

    def count(self, ends: Ends) -> int:
        """The expected number (binomial)."""
        pairs = ends.pre.size * ends.post.size - _self_pairs(ends, self.exclude_self(ends))
        return int(round(self.p * pairs))

    def build_bytes(self, ends: Ends) -> int:
        return BYTES_PER_PROB_PAIR * ends.pre.size * ends.post.size


@register_connector("A2A", "AllToAll")
@dataclass(frozen=True, kw_only=True)
class AllToAll(Connector):
    """Every pair (the paper's ``A2A``)."""

    def build(self, ends: Ends, rng: np.random.Generator) -> Pairs:
        return drop_self(all_to_all(ends.pre.size, ends.post.size), self.exclude_self(ends))

    def count(self, ends: Ends) -> int:
        return ends.pre.size * ends.post.size - _self_pairs(ends, self.exclude_self(ends))


@register_connector("O2O", "OneToOne")
@dataclass(frozen=True, kw_only=True)
class OneToOne(Connector):
    """pre i → post i; both populations have the same size (the paper's ``O2O``)."""

    def check(self, ends: Ends) -> None:
        if ends.pre.size != ends.post.size:
            raise ConnectorError("type", f"O2O needs equal sizes but {ends.pre_name} has {ends.pre.size} and "
                                         f"{ends.post_name} has {ends.post.size} neurons; use GroupO2O to connect "
                                         "assembly to assembly")

    def build(self, ends: Ends, rng: np.random.Generator) -> Pairs:
        return drop_self(one_to_one(ends.pre.size), self.exclude_self(ends))

    def count(self, ends: Ends) -> int:
        return 0 if self.exclude_self(ends) else ends.pre.size


@register_connector("GroupO2O", "AssemblyToAssembly")
@dataclass(frozen=True, kw_only=True)
class AssemblyToAssembly(Connector):
    """The one-to-one of *groups* that PC, IO and DCN need: every neuron of pre assembly k connects to every
    neuron of post assembly k. Assemblies are matched by name when both populations use the same names,
    otherwise by position; ``assembly_map`` ({pre assembly: post assembly}) pairs them explicitly (e.g.
    crossed, x_pos → x_neg)."""

    assembly_map: dict[str, str] | None = field(default=None, metadata={EXCLUSIVE: True})
    #: The probability of each pair of a paired assembly (PyNN's FixedProbabilityConnector between two
    #: assemblies). 1, the paper's, wires all pairs; below 1 the post neurons of an assembly see different
    #: subsets of their pre assembly. Not named ``p``: Hydra's connector node holds every connector's
    #: parameters, and a ``Prob``'s ``p`` left over from a merge must not thin a GroupO2O.
    pair_probability: float = 1.0

    def check(self, ends: Ends) -> None:
        pre, post = ends.pre, ends.post
        if not 0.0 < self.pair_probability <= 1.0:
            raise ConnectorError("pair_probability", f"{self.pair_probability} is not allowed; a probability must "
                                 "be in (0, 1]")
        if pre.n_assemblies != post.n_assemblies:
            raise ConnectorError("type", f"GroupO2O needs as many assemblies in {ends.pre_name} ({pre.n_assemblies}) "
                                         f"as in {ends.post_name} ({post.n_assemblies})")
        for pre_name, post_name in (self.assembly_map or {}).items():
            if pre_name not in pre.assembly_names:
                raise ConnectorError(f"assembly_map.{pre_name}",
                                     f"unknown assembly of {ends.pre_name}; it has {pre.assembly_names}")
            if post_name not in post.assembly_names:
                raise ConnectorError(f"assembly_map.{pre_name}", f"unknown assembly {post_name!r} of "
                                                                  f"{ends.post_name}; it has {post.assembly_names}")

    def build(self, ends: Ends, rng: np.random.Generator) -> Pairs:
        pairs = group_one_to_one(ends.pre, ends.post, self.assembly_map, self.pair_probability, rng)
        return drop_self(pairs, self.exclude_self(ends))

    def count(self, ends: Ends) -> int:
        """Exact for p = 1, else the expected number (binomial)."""
        pre, post = ends.pre, ends.post
        exclude = self.exclude_self(ends)
        pairs = sum(pre.assembly_size * post.assembly_size - (pre.assembly_size if exclude and k == m else 0)
                    for k, m in assembly_pairing(pre, post, self.assembly_map))
        return pairs if self.pair_probability >= 1.0 else int(round(self.pair_probability * pairs))

    def build_bytes(self, ends: Ends) -> int:
        if self.pair_probability >= 1.0:
            return 0
        return BYTES_PER_PROB_PAIR * ends.pre.assembly_size * ends.post.assembly_size
