"""A new connector is one class: registered here, in the test file, it is checked, built, counted and run
from a YAML network like the built-in ones, and Hydra's schema learns its parameter."""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import numpy as np
import pytest

from cerebellum_lab.network.compiler import compile_network
from cerebellum_lab.network.connector_registry import (
    Connector,
    ConnectorError,
    Ends,
    Pairs,
    connector_names,
    register_connector,
    sorted_pairs,
    unregister_connector,
)
from cerebellum_lab.network.engine import Simulation
from cerebellum_lab.network.footprint import footprint, projection_synapses
from cerebellum_lab.network.loading import load_network_spec
from cerebellum_lab.network.spec import SpecError


@dataclass(frozen=True, kw_only=True)
class Ring(Connector):
    """Neuron j receives from the neurons within ``width`` places of it on a ring (pre and post the same size).

    Within one population the pair (j, j) is left out unless ``allow_self``; between two it is the middle
    of the ring's window."""

    width: int

    def check(self, ends: Ends) -> None:
        if ends.pre.size != ends.post.size:
            raise ConnectorError("type", f"ring needs equal sizes, got {ends.pre.size} and {ends.post.size}")
        if not (self.width >= 0 and 2 * self.width + 1 <= ends.pre.size):
            raise ConnectorError("width", f"{self.width} is not allowed; need 0 ≤ 2·width + 1 ≤ {ends.pre.size}")

    def build(self, ends: Ends, rng: np.random.Generator) -> Pairs:
        n = ends.post.size
        offsets = [k for k in range(-self.width, self.width + 1) if k or not self.exclude_self(ends)]
        post = np.repeat(np.arange(n), len(offsets))
        pre = (post + np.tile(offsets, n)) % n
        return sorted_pairs(pre, post)

    def count(self, ends: Ends) -> int:
        return ends.post.size * (2 * self.width + (0 if self.exclude_self(ends) else 1))


NETWORK_YAML = """
name: ring_test
populations:
  driver:
    neuron: {a: 0.02, b: 0.2, c: -65.0, d: 8.0}
    assembly_size: 30
    v0: -65.0
    bias: 0.0
  layer:
    neuron: {a: 0.02, b: 0.2, c: -65.0, d: 8.0}
    assembly_size: 30
    v0: -65.0
    bias: 0.0
projections:
  driver_layer:
    pre: driver
    post: layer
    connector: {type: ring, width: 2}
    weight: 40.0
    weight_profile: constant
    delay: 1
  layer_lateral:
    pre: layer
    post: layer
    connector: {type: Ring, width: 1, allow_self: false}
    weight: 2.0
    weight_profile: constant
    delay: 2
"""


@pytest.fixture
def ring():
    register_connector("ring", "Ring")(Ring)
    yield Ring
    unregister_connector("ring")


def test_a_connector_registered_in_a_test_compiles_runs_and_is_counted(ring, tmp_path) -> None:
    path = tmp_path / "ring_test.yaml"
    path.write_text(NETWORK_YAML)
    spec = load_network_spec(path)
    assert isinstance(spec.projections["driver_layer"].connector, Ring)
    network = compile_network(spec, 0)
    for name, projection in spec.projections.items():  # the resource check's estimate is the built count
        assert projection_synapses(spec, projection) == network.projections[name].size, name
    assert footprint(spec).synapses == network.n_synapses == 30 * 5 + 30 * 2
    part = network.projections["layer_lateral"].as_slice()
    pre, post = network.synapses.source[part], network.synapses.target[part]
    assert np.all(pre != post) and set(np.abs((pre - post + 15) % 30 - 15)) == {1}
    # drive neuron 0 of the driver hard: its ring neighbours in the layer fire, far ones do not
    sim = Simulation.from_network(network)
    istim = np.full((200, network.n_neurons), np.nan, np.float32)
    istim[:, network.populations["driver"].start] = 20.0
    counts = sim.run(200, istim).counts[network.populations["layer"].as_slice()]
    assert counts[[0, 1, 2, 28, 29]].min() > 0 and counts[10:20].sum() == 0


def test_the_new_connector_is_checked_and_named_like_the_built_in_ones(ring, tmp_path) -> None:
    assert "ring" in connector_names() and "Ring" in connector_names()
    path = tmp_path / "ring_test.yaml"
    path.write_text(NETWORK_YAML.replace("width: 2", "width: 20"))
    with pytest.raises(SpecError) as raised:
        load_network_spec(path)
    assert str(raised.value).startswith("network.projections.driver_layer.connector.width: 20 is not allowed")
    path.write_text(NETWORK_YAML.replace("width: 2", "widht: 2"))
    with pytest.raises(SpecError, match=r"driver_layer\.connector\.widht: unknown key; Ring has: type, allow_self"):
        load_network_spec(path)


def test_hydra_types_the_new_parameter_and_forgets_it_when_unregistered(ring) -> None:
    from cerebellum_lab.config.schema import network_schema

    def connector_fields() -> set[str]:
        projections = next(f for f in dataclasses.fields(network_schema()) if f.name == "projections")
        projection = projections.type.__args__[1]  # dict[str, ProjectionSpec]
        connector = next(f for f in dataclasses.fields(projection) if f.name == "connector")
        return {f.name for f in dataclasses.fields(connector.default_factory)}

    assert {"type", "n", "p", "allow_self", "assembly_map", "pair_probability", "width"} == connector_fields()
    unregister_connector("ring")
    assert "width" not in connector_fields() and "ring" not in connector_names()
    register_connector("ring", "Ring")(Ring)  # for the fixture's teardown
