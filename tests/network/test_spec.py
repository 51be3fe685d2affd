"""The network spec: the paper's table loads as printed, and bad input names its key."""

from __future__ import annotations

import numpy as np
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
        assert getattr(projection.connector, "n", None) == n and getattr(projection.connector, "p", None) == p, name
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


def test_each_plastic_projection_may_name_its_own_rule() -> None:
    """NeMo has one STDP function per network; here a projection names its rule (compiled in order of use)."""
    from cerebellum_lab.network.compiler import compile_network

    other = ["plasticity.other.rule=symmetric", "plasticity.other.S=0.1", "plasticity.other.tau_1=5",
             "plasticity.other.tau_2=8", "plasticity.other.pre_window=10", "plasticity.other.post_window=5",
             "plasticity.other.w_min_exc=0", "plasticity.other.w_max_exc=4", "plasticity.other.w_min_inh=0",
             "plasticity.other.w_max_inh=-4"]
    spec = load_network_spec("cerebellum", [*other, "projections.MF_DCN.plasticity=other"])
    network = compile_network(spec, 0)
    assert network.stdp_rules == ("other", "pf_stdp")  # MF_DCN is declared before GC_PC
    assert network.stdp_table("MF_DCN").prefire.size == 10 and network.stdp_table("GC_PC").prefire.size == 20
    rule = network.synapses.rule
    assert set(rule[network.projections["MF_DCN"].as_slice()]) == {0}
    assert set(rule[network.projections["GC_PC"].as_slice()]) == {1}
    assert set(rule[network.projections["IO_PC"].as_slice()]) == {-1}
    with pytest.raises(SpecError) as raised:  # a rule's numbers all come from the YAML: none is filled in
        load_network_spec("cerebellum", [*other[:4], "projections.MF_DCN.plasticity=other"])
    assert str(raised.value).startswith("network.plasticity.other.pre_window: is missing")


@pytest.mark.parametrize(
    ("override", "key", "allowed"),
    [
        ("projections.IO_PC.connector.assembly_map={x_pos: x_neg}", "network.projections.IO_PC.connector.assembly_map",
         "only GroupO2O takes an assembly_map, not O2O"),
        ("projections.MF_GC.connector.m=3", "network.projections.MF_GC.connector.m", "unknown key; FixedNumberPre has"),
        ("projections.MF_GC.connector.n=two", "network.projections.MF_GC.connector.n", "must be an integer"),
        ("projections.MF_GC.connector={p: 0.5}", "network.projections.MF_GC.connector.type", "is missing; choose"),
        ("projections.MF_GC.post=MF", "network.projections.MF_GC.connector.allow_self", "MF projects onto itself"),
    ],
)
def test_a_connector_is_checked_by_its_own_parameters(override: str, key: str, allowed: str) -> None:
    with pytest.raises(SpecError) as raised:
        load_network_spec("cerebellum", [override])
    message = str(raised.value)
    assert message.startswith(key + ":") and allowed in message, message


def test_a_parameter_of_another_connector_is_left_over_not_an_error() -> None:
    """Hydra merges ``connector={type: Prob, p: 0.1}`` onto a ``Rand``, which keeps its ``n``; a config saved
    before the registry holds every connector's parameters (null where unused). Both still load."""
    merged = "projections.MF_GC.connector={type: Prob, n: 4, p: 0.1, assembly_map: null}"
    spec = load_network_spec("cerebellum", [merged])
    assert spec.projections["MF_GC"].connector.p == 0.1 and not hasattr(spec.projections["MF_GC"].connector, "n")


def test_unknown_network_name() -> None:
    with pytest.raises(SpecError, match="known networks"):
        load_network_spec("cerebelum")


#: The only defaults a network spec dataclass may have: each means "absent", never a number of the model.
ABSENT_DEFAULTS = {
    ("PopulationSpec", "assemblies"): [],  # one anonymous assembly
    ("PopulationSpec", "u0"): None,  # b · v0, from the YAML's b and v0
    ("ProjectionSpec", "plasticity"): None,  # a static projection
    ("NetworkSpec", "projections"): {},
    ("NetworkSpec", "plasticity"): {},  # no plastic projection
    ("NetworkSpec", "dimensions"): {},  # no assembly families (names holding {joints})
    ("Connector", "allow_self"): None,  # only where pre is post, and there it must be given
    ("AssemblyToAssembly", "assembly_map"): None,  # pairs assemblies by name, else by position
    ("AssemblyToAssembly", "pair_probability"): 1.0,  # every pair of the paired assemblies: no thinning
    ("NeuronModel", "model"): None,  # Izhikevich's, as every config written before the neuron-model registry
}


def test_the_yaml_is_the_only_source_of_the_network_numbers() -> None:
    """No spec dataclass has a default of its own that a shipped YAML could silently rely on: every field
    without a default is set by each configs/network/*.yaml, and the defaults left mean "absent"."""
    import dataclasses

    import yaml

    from cerebellum_lab.network.connector_registry import connector_class, connector_names
    from cerebellum_lab.network.neuron_models import neuron_model_class, neuron_model_names
    from cerebellum_lab.network.plasticity import PLASTICITY_RULES
    from cerebellum_lab.network.spec import (
        IzhikevichSpec,
        NetworkSpec,
        PopulationSpec,
        ProjectionSpec,
    )
    from cerebellum_lab.paths import CONFIG_DIR

    classes = [IzhikevichSpec, PopulationSpec, ProjectionSpec, NetworkSpec, *PLASTICITY_RULES.classes(),
               *dict.fromkeys(connector_class(name) for name in connector_names()),
               *dict.fromkeys(neuron_model_class(name) for name in neuron_model_names())]
    found = {}
    for cls in classes:
        for f in dataclasses.fields(cls):
            owner = next(c for c in cls.__mro__ if f.name in getattr(c, "__annotations__", {}))
            if f.default is not dataclasses.MISSING:
                found[(owner.__name__, f.name)] = f.default
            elif f.default_factory is not dataclasses.MISSING:
                found[(owner.__name__, f.name)] = f.default_factory()
    assert found == ABSENT_DEFAULTS

    def required(cls) -> set[str]:
        return {f.name for f in dataclasses.fields(cls)
                if f.default is dataclasses.MISSING and f.default_factory is dataclasses.MISSING}

    # every field without a default is written in each shipped YAML itself (no schema fills it in)
    shipped = sorted((CONFIG_DIR / "network").glob("*.yaml"))
    assert {p.stem for p in shipped} >= {"cerebellum", "differential_map"}
    for path in shipped:
        load_network_spec(path)
        raw = yaml.safe_load(path.read_text(encoding="utf-8"))
        assert required(NetworkSpec) <= set(raw), path.stem
        for name, population in raw["populations"].items():
            assert required(PopulationSpec) <= set(population), (path.stem, name)
            model = neuron_model_class(population["neuron"].get("model", "izhikevich"))
            assert required(model) <= set(population["neuron"]), (path.stem, name)
        for name, projection in raw["projections"].items():
            assert required(ProjectionSpec) <= set(projection), (path.stem, name)
            cls = connector_class(projection["connector"]["type"])
            assert required(cls) <= set(projection["connector"]), (path.stem, name)
        for name, rule in raw.get("plasticity", {}).items():
            assert required(PLASTICITY_RULES.get(rule["rule"])) <= set(rule), (path.stem, name)


def test_a_config_saved_before_the_connector_registry_builds_the_same_network() -> None:
    """Run folders and DM checkpoints keep the config as Hydra composed it then: every connector with every
    connector's parameters (null where unused) and ``allow_self: false``. It compiles to the same arrays."""
    import yaml

    from cerebellum_lab.network.compiler import compile_network
    from cerebellum_lab.network.loading import network_config_path
    from cerebellum_lab.network.spec import network_spec_from_config

    for name in ("cerebellum", "differential_map"):
        config = yaml.safe_load(network_config_path(name).read_text(encoding="utf-8"))
        for projection in config["projections"].values():
            projection["connector"] = {"n": None, "p": None, "allow_self": False, "assembly_map": None,
                                       **projection["connector"]}
        saved = compile_network(network_spec_from_config(config), 3)
        shipped = compile_network(load_network_spec(name), 3)
        for field in ("source", "target", "delay", "weight", "plastic", "rule"):
            assert np.array_equal(getattr(saved.synapses, field), getattr(shipped.synapses, field)), (name, field)


# --- assembly families: names holding a dimension ({joints}) ---------------------------------------------


def _dm_config(**dimensions) -> dict:
    return {"name": "dm", "dimensions": dimensions,
            "populations": {"input": {"neuron": {"a": 0.02, "b": 0.2, "c": -65.0, "d": 8.0}, "assembly_size": 3,
                                      "assemblies": ["x_dot_1", "x_dot_2", "theta_{joints}"], "v0": -65.0,
                                      "bias": 0.0}}}


def test_an_assembly_family_expands_to_one_assembly_per_joint() -> None:
    from cerebellum_lab.network.spec import network_spec_from_config

    for joints in (1, 2, 3, 6):
        spec = network_spec_from_config(_dm_config(joints=None), dimensions={"joints": joints})
        names = spec.populations["input"].assemblies
        assert names == ["x_dot_1", "x_dot_2", *(f"theta_{k}" for k in range(1, joints + 1))]
        assert spec.populations["input"].size == 3 * (2 + joints) and spec.dimensions == {"joints": joints}
    written = network_spec_from_config(_dm_config(joints=2))  # on its own: the count written
    assert written.populations["input"].assemblies == ["x_dot_1", "x_dot_2", "theta_1", "theta_2"]


def test_the_shipped_networks_on_their_own_are_the_papers_two_joint_layout() -> None:
    """No shipped name changed: the DM's and the cerebellum's assemblies read as they did when they were listed."""
    from cerebellum_lab.network.spec import laid_out_config

    dm, cb = load_network_spec("differential_map"), load_network_spec("cerebellum")
    assert dm.populations["input"].assemblies == ["x_dot_1", "x_dot_2", "theta_1", "theta_2"]
    assert dm.populations["output"].assemblies == ["theta_dot_1", "theta_dot_2"]
    assert cb.populations["MF"].assemblies == ["JS_theta_1", "JS_theta_2", "JS_theta_dot_1", "JS_theta_dot_2",
                                               "TS_x_dot_ref_1", "TS_x_dot_ref_2"]
    laid_out = laid_out_config(_dm_config(joints=None), dm)
    assert "dimensions" not in laid_out and laid_out["populations"]["input"]["assemblies"][2:] == ["theta_1",
                                                                                                   "theta_2"]


@pytest.mark.parametrize(("config", "given", "key", "allowed"), [
    (_dm_config(joints=None), None, "network.dimensions.joints", "needs a count of joints"),
    (_dm_config(joints=2), {"joints": 3}, "network.dimensions.joints", "this network is built for 3 joints"),
    (_dm_config(joints=0), None, "network.dimensions.joints", "a count must be 1 … 1000"),
    (_dm_config(links=2), None, "network.populations.input.assemblies", "does not declare"),
])
def test_a_dimension_without_a_count_or_against_the_builders_is_refused(config, given, key, allowed) -> None:
    from cerebellum_lab.network.spec import network_spec_from_config

    with pytest.raises(SpecError) as error:
        network_spec_from_config(config, dimensions=given)
    assert error.value.key == key and allowed in error.value.problem


def test_an_assembly_name_holds_one_dimension_at_most() -> None:
    from cerebellum_lab.network.spec import network_spec_from_config

    config = _dm_config(joints=2, links=2)
    config["populations"]["input"]["assemblies"] = ["theta_{joints}_{links}"]
    with pytest.raises(SpecError, match="an assembly name may hold one"):
        network_spec_from_config(config)
