"""STDP tables equal the paper's formulas sampled at 1 ms, in NeMo's prefire/postfire layout."""

from __future__ import annotations

import math

import numpy as np

from cerebellum_lab.network.plasticity import AntisymmetricSTDP, SymmetricSTDP, sample_stdp_table


def test_antisymmetric_table_is_the_papers_rule_read_as_decaying() -> None:
    rule = AntisymmetricSTDP(rule="antisymmetric", S_a=0.3, S_b=0.2, tau_a=15.0, tau_b=10.0,
                          pre_window=25, post_window=30, w_min_exc=0.0, w_max_exc=8.0, w_min_inh=0.0, w_max_inh=-8.0)
    table = sample_stdp_table(rule)
    assert table.prefire.shape == (25,) and table.postfire.shape == (30,)
    # prefire[k]: arrival k ms before the post spike, Δt = t_post − t_pre = k; k = 0 is "Δt ≤ 0".
    assert table.prefire[0] == np.float32(-0.3)
    for k in range(1, 25):
        assert table.prefire[k] == np.float32(0.2 * math.exp(-k / 10.0))
    # postfire[k]: arrival k + 1 ms after it, Δt = −(k + 1): depression decaying in |Δt|.
    for k in range(30):
        assert table.postfire[k] == np.float32(-0.3 * math.exp(-(k + 1) / 15.0))
    assert np.all(np.diff(table.postfire) > 0)  # bounded: decays toward 0, never grows
    assert np.array_equal(table.bounds, np.array([0.0, 8.0, 0.0, -8.0], np.float32))


def test_symmetric_table_matches_the_nemo_reference_case(nemo_case_dir) -> None:
    # The NeMo case was made with f(k) = 0.02·(1 − (k/6)²)·exp(−k/8), prefire[k] = f(k),
    # postfire[k] = f(k + 1): the same Mexican hat as the DM's rule with S = 0.02, τ1 = 6, τ2 = 8.
    case = np.load(nemo_case_dir / "dm_symmetric.npz")
    rule = SymmetricSTDP(rule="symmetric", S=0.02, tau_1=6.0, tau_2=8.0, pre_window=20, post_window=20,
                          w_min_exc=0.0, w_max_exc=2.0, w_min_inh=0.0, w_max_inh=-2.0)
    table = sample_stdp_table(rule)
    assert np.array_equal(table.prefire, case["stdp_prefire"])
    assert np.array_equal(table.postfire, case["stdp_postfire"])
    assert np.array_equal(table.bounds, case["stdp_bounds"])
    # Positive inside |Δt| < τ1, zero at τ1, negative beyond: a Mexican hat.
    assert table.prefire[0] > 0 and table.prefire[6] == 0 and table.prefire[10] < 0
