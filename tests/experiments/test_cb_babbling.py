"""The cerebellum's developmental phase (controller.cb.babbling, control/cerebellum_babbling.py)."""

from __future__ import annotations

import numpy as np


def test_babbling_teaches_the_cerebellum_and_leaves_the_dm_as_it_was(make_cfg, tmp_path) -> None:
    """The developmental phase changes the cerebellum's weights, not the DM's state or noise stream, and the
    babbled cerebellum predicts held-out motions better than the untrained one."""
    from cerebellum_lab.jobs.forward_probe import ProbeSettings, draw_probe, probe_cerebellum
    from cerebellum_lab.jobs.preparation import prepared_run

    common = ("controller=dm_cb", "controller.dm.babbling.iterations=300", f"controller.dm.cache_dir={tmp_path}")
    plain = prepared_run(make_cfg(*common)).controller
    babbled = prepared_run(make_cfg(*common, "controller.cb.babbling.iterations=400")).controller
    assert not np.array_equal(babbled.cb.weight_state(), babbled.cb.initial_weights)
    assert np.array_equal(babbled.cb.initial_weights, plain.cb.initial_weights)
    assert np.array_equal(babbled.cb.babbled_weights, babbled.cb.weight_state())
    dm_a, dm_b = plain.dm.simulation.get_state(), babbled.dm.simulation.get_state()
    assert all(np.array_equal(dm_a[k], dm_b[k]) for k in dm_a)
    assert plain.dm.noise_rng.bit_generator.state == babbled.dm.noise_rng.bit_generator.state
    probe = draw_probe(prepared_run(make_cfg(*common)).robot, babbled.dm,
                       np.array([0.315, 0.175]), 0.1, 0.005, ProbeSettings(20, 8, 0.3), seed=5)
    before = np.mean(probe_cerebellum(plain.cb, probe)["r2"])
    after = np.mean(probe_cerebellum(babbled.cb, probe)["r2"])
    assert after > before + 0.2, (before, after)
