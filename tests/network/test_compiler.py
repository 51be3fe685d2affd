"""The compiled paper cerebellum has the sizes and weights of the table; compiling is reproducible."""

from __future__ import annotations

import numpy as np
import pytest

from cerebellum_lab.network.compiler import compile_network
from cerebellum_lab.network.loading import load_network_spec


@pytest.fixture(scope="module")
def cerebellum():
    return compile_network(load_network_spec("cerebellum"), seed=3)


def test_sizes_of_the_table(cerebellum) -> None:
    sizes = {name: s.size for name, s in cerebellum.populations.items()}
    assert sizes == {"MF": 6 * 20, "GC": 1000, "PC": 4 * 8, "IO": 4 * 8, "DCN": 4 * 4}
    assert cerebellum.n_neurons == 1200
    p = cerebellum.projections
    assert p["MF_GC"].size == 1000 * 4  # Rand P = 4: four MF per GC
    assert p["MF_DCN"].size == 120 * 16  # A2A
    assert abs(p["GC_PC"].size - 0.8 * 32000) < 5 * np.sqrt(32000 * 0.16)  # Prob 0.8
    assert p["IO_PC"].size == 32  # O2O
    assert p["IO_DCN"].size == 4 * 8 * 4 and p["PC_DCN"].size == 4 * 8 * 4  # group to group


def test_weights_and_types_of_the_table(cerebellum) -> None:
    w, s = cerebellum.synapses.weight, cerebellum.synapses
    expected = {"MF_GC": 1.6, "MF_DCN": 1.0, "GC_PC": 0.2, "IO_PC": 500.0, "IO_DCN": 1.7, "PC_DCN": -5.0}
    for name, weight in expected.items():
        assert np.all(w[cerebellum.projections[name].as_slice()] == np.float32(weight)), name
    plastic = np.zeros(s.n, bool)
    plastic[cerebellum.projections["GC_PC"].as_slice()] = True
    assert np.array_equal(s.plastic, plastic)
    assert np.array_equal(cerebellum.plastic_synapses, np.flatnonzero(plastic))
    assert np.all(s.delay == 1)
    assert cerebellum.stdp_rules == ("pf_stdp",)
    assert cerebellum.stdp_table("GC_PC").bounds[1] == 8.0  # ε_max
    assert cerebellum.stdp_table("MF_GC") is None
    assert np.array_equal(s.rule, np.where(plastic, 0, -1))
    pcs = cerebellum.populations["PC"]
    assert np.all(cerebellum.neurons.a[pcs.as_slice()] == 1.0)
    assert np.all(cerebellum.neurons.bias[pcs.as_slice()] < -63.4)  # a PC can rest
    assert np.all(cerebellum.neurons.u0 == cerebellum.neurons.b * cerebellum.neurons.v0)


def test_wiring_follows_the_groups(cerebellum) -> None:
    s = cerebellum.synapses
    io, pc, dcn = (cerebellum.assemblies[p] for p in ("IO", "PC", "DCN"))
    same = {a: a for a in io}
    crossed = {"x_pos": "x_neg", "x_neg": "x_pos", "y_pos": "y_neg", "y_neg": "y_pos"}
    for name, pre, post, pairing in (("IO_PC", io, pc, same), ("IO_DCN", io, dcn, same), ("PC_DCN", pc, dcn, crossed)):
        part = cerebellum.projections[name].as_slice()
        for assembly, pre_range in pre.items():
            from_here = np.isin(s.source[part], pre_range.indices())
            assert set(s.target[part][from_here]) == set(post[pairing[assembly]].indices()), (name, assembly)


def test_same_seed_same_arrays_other_seed_other_wiring() -> None:
    spec = load_network_spec("cerebellum")
    a, b, c = compile_network(spec, 11), compile_network(spec, 11), compile_network(spec, 12)
    for field in ("source", "target", "delay", "weight", "plastic"):
        assert np.array_equal(getattr(a.synapses, field), getattr(b.synapses, field))
    for field in ("a", "b", "c", "d", "v0", "u0", "bias"):
        assert np.array_equal(getattr(a.neurons, field), getattr(b.neurons, field))
    assert not np.array_equal(a.synapses.source, c.synapses.source)
    # Changing one projection leaves the random wiring of the others untouched.
    d = compile_network(load_network_spec("cerebellum", ["projections.GC_PC.connector.p=0.5"]), 11)
    mf_gc = a.projections["MF_GC"].as_slice()
    assert np.array_equal(a.synapses.source[mf_gc], d.synapses.source[mf_gc])


def test_compiled_network_is_immutable_and_reports_memory(cerebellum) -> None:
    with pytest.raises(ValueError):
        cerebellum.synapses.weight[0] = 1.0
    with pytest.raises(ValueError):
        cerebellum.neurons.a[0] = 1.0
    with pytest.raises(TypeError):
        cerebellum.populations["X"] = None
    report = cerebellum.memory_report()
    assert report["total"] == cerebellum.nbytes > cerebellum.synapses.nbytes > 0
    assert set(np.unique(cerebellum.synapses.weight.dtype.name)) == {"float32"}
    assert cerebellum.synapses.source.dtype == np.int32 and cerebellum.neurons.a.dtype == np.float32


def test_distance_profile_grows_with_distance() -> None:
    spec = load_network_spec(
        "cerebellum",
        ["projections.DCN_lateral={pre: MF, post: MF, connector: {type: GroupO2O, allow_self: false}, "
         "weight: -0.3, weight_profile: assembly_distance, delay: 1}"],
    )
    network = compile_network(spec, 0)
    part = network.projections["DCN_lateral"].as_slice()
    pre, post, w = network.synapses.source[part], network.synapses.target[part], network.synapses.weight[part]
    assert np.all(pre != post)
    distance = np.abs(pre % 20 - post % 20)
    assert np.allclose(w, -0.3 * distance / 19, atol=1e-7)
