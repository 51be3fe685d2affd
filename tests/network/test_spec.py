"""The network spec: the paper's table loads as printed, and bad input names its key."""

from __future__ import annotations

import pytest

from cerebellum_lab.network.loading import load_network_spec
from cerebellum_lab.network.spec import SpecError


def test_cerebellum_yaml_holds_the_papers_table() -> None:
    spec = load_network_spec("cerebellum")
    # Table "CB Network Parameters", properties of neurons: a, b, c, d as printed.
    table = {
        "MF": (0.1, 0.2, -65.0, 2.0),
        "GC": (0.02, 0.25, -65.0, 2.0),
        "PC": (1.0, 1.5, -60.0, 0.0),
        "IO": (0.1, 0.2, -65.0, 2.0),
        "DCN": (0.05, 0.1, -65.0, 2.0),
    }
    for name, (a, b, c, d) in table.items():
        neuron = spec.populations[name].neuron
        assert (neuron.a, neuron.b, neuron.c, neuron.d) == (a, b, c, d), name
    # N: 20 per MF assembly, 1000 GC, 8 PC, 8 IO and 4 DCN per assembly (the column read per assembly).
    assert spec.populations["MF"].assembly_size == 20
    assert spec.populations["GC"].size == 1000
    assert spec.populations["PC"].assembly_size == 8
    assert spec.populations["IO"].assembly_size == 8
    assert spec.populations["DCN"].assembly_size == 4
    for name in ("PC", "IO", "DCN"):  # n_TS = 2 DOF × (positive, negative)
        assert spec.populations[name].assemblies == ["x_pos", "x_neg", "y_pos", "y_neg"]
    # Properties of synapses: type, P, ε_init.
    rows = {
        "MF_GC": ("MF", "GC", "Rand", 4, None, 1.6),
        "MF_DCN": ("MF", "DCN", "A2A", None, None, 1.0),
        "GC_PC": ("GC", "PC", "Prob", None, 0.8, 0.2),
        "IO_PC": ("IO", "PC", "O2O", None, None, 500.0),
        "IO_DCN": ("IO", "DCN", "GroupO2O", None, None, 1.7),
        "PC_DCN": ("PC", "DCN", "GroupO2O", None, None, -5.0),
    }
    for name, (pre, post, kind, n, p, weight) in rows.items():
        projection = spec.projections[name]
        assert (projection.pre, projection.post, projection.connector.type) == (pre, post, kind), name
        assert projection.connector.n == n and projection.connector.p == p, name
        assert projection.weight == weight, name
    # ε_max 8.0 of GC→PC, read as NeMo's [0, maxW] excitatory range.
    rule = spec.plasticity[spec.projections["GC_PC"].plasticity]
    # The lower bound is not the table's: NeMo's 0 lets parallel fibres die for good (a weight of exactly
    # 0 never changes), so the YAML keeps them at ≥ 0.01 (its comment gives the measurements).
    assert rule.w_max_exc == 8.0 and 0.0 < rule.w_min_exc <= 0.01
    assert [p.plasticity for p in spec.projections.values()].count(None) == 5


@pytest.mark.parametrize(
    ("override", "key", "allowed"),
    [
        ("projections.MF_GC.pre=XX", "network.projections.MF_GC.pre", "known populations"),
        ("projections.GC_PC.connector.p=1.5", "network.projections.GC_PC.connector.p", "(0, 1]"),
        ("projections.GC_PC.connector.p=0", "network.projections.GC_PC.connector.p", "(0, 1]"),
        ("populations.GC.assembly_size=-5", "network.populations.GC.assembly_size", "≥ 1"),
        ("projections.MF_GC.delay=0", "network.projections.MF_GC.delay", "1 … 64"),
        ("projections.MF_GC.delay=65", "network.projections.MF_GC.delay", "1 … 64"),
        ("projections.IO_PC.weight=2048", "network.projections.IO_PC.weight", "|w| < 2048"),
        ("projections.PC_DCN.weight=-3000", "network.projections.PC_DCN.weight", "|w| < 2048"),
        ("projections.MF_GC.connector.type=Random", "network.projections.MF_GC.connector.type", "choose one of"),
        ("projections.MF_GC.connector.n=500", "network.projections.MF_GC.connector.n", "1 ≤ n ≤ 120"),
        ("projections.GC_PC.plasticity=nope", "network.projections.GC_PC.plasticity", "defined rules"),
        ("plasticity.pf_stdp.tau_a=-1", "network.plasticity.pf_stdp.tau_a", "> 0"),
        ("plasticity.pf_stdp.rule=hebb", "network.plasticity.pf_stdp.rule", "antisymmetric"),
        ("projections.IO_DCN.connector.type=O2O", "network.projections.IO_DCN.connector.type", "GroupO2O"),
        ("populations.PC.bias=nan", "network.populations.PC.bias", "finite"),
    ],
)
def test_bad_values_name_their_key_and_what_is_allowed(override: str, key: str, allowed: str) -> None:
    with pytest.raises(SpecError) as raised:
        load_network_spec("cerebellum", [override])
    message = str(raised.value)
    assert message.startswith(key + ":"), message
    assert allowed in message, message
    assert "\n" not in message


def test_misspelled_key_is_refused_with_its_path() -> None:
    with pytest.raises(SpecError) as raised:
        load_network_spec("cerebellum", ["populations.MF.assembly_sise=20"])
    message = str(raised.value)
    assert "populations.MF.assembly_sise" in message and "unknown key" in message
    assert "\n" not in message


def test_one_stdp_rule_per_network() -> None:
    with pytest.raises(SpecError, match="one STDP function per network"):
        load_network_spec(
            "cerebellum",
            [
                "plasticity.other.rule=symmetric", "plasticity.other.S=0.1", "plasticity.other.tau_1=5",
                "plasticity.other.tau_2=8", "projections.MF_DCN.plasticity=other",
            ],
        )


def test_unknown_network_name() -> None:
    with pytest.raises(SpecError, match="known networks"):
        load_network_spec("cerebelum")
