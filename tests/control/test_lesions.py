"""The paper's "cerebellar disfunctions" as lesions of the model: each does what its name says."""

from __future__ import annotations

import numpy as np
import pytest
from cerebellum_factory import LOWER, UPPER, dm_cb_config

from cerebellum_lab.control.cb_controller import cb_coding
from cerebellum_lab.control.cerebellum import CerebellarForwardModel, Lesion
from cerebellum_lab.network.compiler import compile_network
from cerebellum_lab.network.spec import network_spec_from_config

THETA = 0.5 * (LOWER + UPPER)
THETA_DOT = np.array([0.3, -0.2])
X_DOT_REF = np.array([0.6, 0.8])
E_PRED = np.array([0.5, -0.5])


def model(kind: str = "none", fraction: float = 0.0, seed: int = 0) -> CerebellarForwardModel:
    cb = dm_cb_config("cb.network.populations.GC.assembly_size=200")["cb"]
    network = compile_network(network_spec_from_config(cb["network"], key="controller.cb.network"), seed)
    return CerebellarForwardModel(network, cb_coding(cb["coding"], LOWER, UPPER, 0.08), seed, Lesion(kind, fraction))


def taught(m: CerebellarForwardModel, n: int = 5) -> np.ndarray:
    before = m.pf_weights().copy()
    for _ in range(n):
        m.teach(THETA, THETA_DOT, X_DOT_REF, E_PRED)
    return m.pf_weights() - before


def test_the_intact_cerebellum_learns_and_the_io_and_pf_lesions_do_not():
    assert np.any(taught(model("none")) != 0)
    for kind in ("io", "pf_plasticity"):
        assert np.all(taught(model(kind)) == 0), kind


def test_the_pf_lesion_keeps_the_climbing_fibre_drive_and_the_io_lesion_removes_it():
    def pc_spikes(kind: str) -> int:
        m = model(kind)
        pc = m.network.populations["PC"]
        m.teach(THETA, THETA_DOT, X_DOT_REF, E_PRED)
        state = m.simulation.get_state()
        return int(np.sum(state["history"][pc.as_slice()] != 0))
    assert pc_spikes("pf_plasticity") > pc_spikes("io")


def test_silenced_purkinje_cells_have_no_synapse_and_never_fire():
    m = model("pc")
    pc = m.network.populations["PC"]
    syn = m.network.synapses
    touches = (syn.source >= pc.start) & (syn.source < pc.stop) | (syn.target >= pc.start) & (syn.target < pc.stop)
    assert np.all(m.simulation.weights[touches] == 0)
    m.teach(THETA, THETA_DOT, X_DOT_REF, E_PRED)
    spikes = m.simulation.run(80, m.window_currents, None, learn=False)
    assert not np.any((spikes.neurons >= pc.start) & (spikes.neurons < pc.stop))


def test_a_cut_output_predicts_nothing_while_the_network_runs():
    x_dot, dcn_rates = model("dcn").predict(THETA, THETA_DOT, X_DOT_REF)
    assert np.array_equal(x_dot, np.zeros(2)) and np.any(dcn_rates > 0)
    assert np.any(model("none").predict(THETA, THETA_DOT, X_DOT_REF)[0] != 0)


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_a_granule_lesion_removes_that_fraction_of_the_cells_by_seed(seed):
    m = model("gc_fraction", 0.5, seed)
    gc, syn, w = m.network.populations["GC"], m.network.synapses, m.simulation.weights
    alive = np.zeros(gc.size, bool)
    for side in (syn.source, syn.target):
        inside = (side >= gc.start) & (side < gc.stop)
        np.logical_or.at(alive, side[inside] - gc.start, w[inside] != 0)
    assert alive.sum() == gc.size - 100
    again = model("gc_fraction", 0.5, seed)
    assert np.array_equal(again.simulation.weights, w)


def test_a_bad_lesion_is_refused():
    with pytest.raises(ValueError, match="choose one of"):
        Lesion("cortex", 0.0)
    with pytest.raises(ValueError, match=r"\[0, 1\)"):
        Lesion("gc_fraction", 1.0)
