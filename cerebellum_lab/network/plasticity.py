"""STDP rules of the paper, sampled into NeMo's prefire/postfire tables.

NeMo measures spike timing from the spike's *arrival* at the synapse: ``prefire[k]`` is the change for
an arrival k steps before (k = 0: in the same step as) the postsynaptic spike, i.e. Δt = t_post −
t_arrival = k ≥ 0; ``postfire[k]`` is the change for an arrival k + 1 steps after it, Δt = −(k + 1).
The paper's formulas are written in Δt = t_post − t_pre; with the synaptic delay folded into the
arrival time the two are the same thing.

Readings of the printed formulas (see also configs/network/*.yaml):
- antisymmetric: the printed exponents ``exp(−Δt/τ_a)`` for Δt ≤ 0 grows without bound; it is read as
  ``exp(−|Δt|/τ_a)``, a depression that decays away from coincidence. Δt = 0 belongs to the
  depression branch, as printed (``Δt ≤ 0``).
- symmetric: the printed ``exp(|Δt|/τ_2)`` is read as ``exp(−|Δt|/τ_2)``: a Mexican hat, positive for
  |Δt| < τ_1 and negative beyond.
Values are computed in float64 and stored as float32, as NeMo's user API receives them.
"""

from __future__ import annotations

import numpy as np

from cerebellum_lab.network.arrays import StdpTable
from cerebellum_lab.network.spec import PlasticitySpec


def antisymmetric_stdp(dt: np.ndarray, S_a: float, S_b: float, tau_a: float, tau_b: float) -> np.ndarray:
    """The paper's antisymmetric rule at Δt = t_post − t_pre (ms): potentiation for pre before post."""
    dt = np.asarray(dt, dtype=np.float64)
    return np.where(dt > 0, S_b * np.exp(-dt / tau_b), -S_a * np.exp(-np.abs(dt) / tau_a))


def symmetric_stdp(dt: np.ndarray, S: float, tau_1: float, tau_2: float) -> np.ndarray:
    """The paper's symmetric rule read as a Mexican hat: S·(1 − (Δt/τ₁)²)·exp(−|Δt|/τ₂)."""
    dt = np.asarray(dt, dtype=np.float64)
    return S * (1.0 - (dt / tau_1) ** 2) * np.exp(-np.abs(dt) / tau_2)


def rule_function(rule: PlasticitySpec):
    """The rule as a function of Δt (ms), with its parameters bound."""
    if rule.rule == "antisymmetric":
        return lambda dt: antisymmetric_stdp(dt, rule.S_a, rule.S_b, rule.tau_a, rule.tau_b)
    if rule.rule == "symmetric":
        return lambda dt: symmetric_stdp(dt, rule.S, rule.tau_1, rule.tau_2)
    raise ValueError(f"unknown STDP rule {rule.rule!r}")


def sample_stdp_table(rule: PlasticitySpec) -> StdpTable:
    """Sample ``rule`` at 1 ms into NeMo's tables, with the rule's weight bounds."""
    function = rule_function(rule)
    prefire = function(np.arange(rule.pre_window, dtype=np.float64))
    postfire = function(-np.arange(1, rule.post_window + 1, dtype=np.float64))
    bounds = [rule.w_min_exc, rule.w_max_exc, rule.w_min_inh, rule.w_max_inh]
    return StdpTable.create(prefire.astype(np.float32), postfire.astype(np.float32), bounds)
