"""Replay a NeMo reference case with the engine: ``cerebellum-lab-replay CASE.npz --out RESULT.npz``.

The case format is that of ``shared/reference/nemo/README.md``. The replay reads only the inputs
(network, stimuli, STDP schedule), never the expected outputs (``spikes``, ``final_v``, ``final_u``,
``final_weight``), so that comparing its result with them is a real test. It writes ``spikes``
(int32 [K, 2], rows step, neuron), ``final_v``, ``final_u`` (float32 [N]) and ``final_weight``
(float32 [S], input order).

Bad input gives one line on stderr naming the key and what is allowed, and exit code 2; the output
file is only replaced (atomically, through a temporary file in the same folder) after a successful
run.
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path

import numpy as np

from cerebellum_lab.errors import BadInputError
from cerebellum_lab.network.arrays import (
    MAX_ABS_WEIGHT,
    MAX_DELAY,
    MAX_STDP_WINDOW,
    NeuronArrays,
    StdpTable,
    SynapseArrays,
)
from cerebellum_lab.network.engine import Simulation
from cerebellum_lab.storage.atomic_files import write_npz_atomic

#: The keys a case must have (the expected outputs are deliberately not among them).
INPUT_KEYS = (
    "a", "b", "c", "d", "u0", "v0",
    "syn_source", "syn_target", "syn_delay", "syn_weight", "syn_plastic",
    "stdp_prefire", "stdp_postfire", "stdp_bounds",
    "istim", "fstim", "stdp_apply_step", "stdp_apply_reward",
)  # fmt: skip
#: NeMo's outputs stored in a case; never read here.
EXPECTED_KEYS = ("spikes", "final_v", "final_u", "final_weight")


class CaseError(BadInputError):
    """A case that does not follow the reference format; the message names the key."""


def _get(arrays: Mapping[str, np.ndarray], key: str) -> np.ndarray:
    if key not in arrays:
        raise CaseError(f"key {key!r} is missing (a case needs: {', '.join(INPUT_KEYS)})")
    try:
        return np.asarray(arrays[key])
    except ValueError as exc:  # e.g. an object array refused without pickle
        raise CaseError(f"key {key!r} cannot be read without pickle: {exc}") from None


def _real(arrays, key: str, shape: tuple[int | None, ...], finite: bool = True) -> np.ndarray:
    """A float32 array of ``shape`` (None = any length) from a real-valued (int or float) key."""
    array = _get(arrays, key)
    _check_shape(key, array, shape)
    if array.dtype.kind not in "iuf":
        raise CaseError(f"key {key!r} must hold real numbers (float32), got dtype {array.dtype}")
    out = np.ascontiguousarray(array, dtype=np.float32)
    if finite and out.size and not np.all(np.isfinite(out)):
        raise CaseError(f"key {key!r} must hold finite values only")
    return out


def _integer(arrays, key: str, shape: tuple[int | None, ...]) -> np.ndarray:
    array = _get(arrays, key)
    _check_shape(key, array, shape)
    if array.dtype.kind not in "iu":
        raise CaseError(f"key {key!r} must hold integers (int32), got dtype {array.dtype}")
    if array.size and (array.min() < np.iinfo(np.int32).min or array.max() > np.iinfo(np.int32).max):
        raise CaseError(f"key {key!r} must fit in int32")
    return np.ascontiguousarray(array, dtype=np.int32)


def _boolean(arrays, key: str, shape: tuple[int | None, ...]) -> np.ndarray:
    array = _get(arrays, key)
    _check_shape(key, array, shape)
    if array.dtype.kind == "b":
        return np.ascontiguousarray(array, dtype=np.bool_)
    if array.dtype.kind in "iu" and np.all((array == 0) | (array == 1)):
        return np.ascontiguousarray(array, dtype=np.bool_)
    raise CaseError(f"key {key!r} must hold booleans (bool, or integers 0/1), got dtype {array.dtype}")


def _check_shape(key: str, array: np.ndarray, shape: tuple[int | None, ...]) -> None:
    ok = array.ndim == len(shape) and all(
        want is None or want == got for want, got in zip(shape, array.shape, strict=True)
    )
    if not ok:
        text = "[" + ", ".join("any" if s is None else str(s) for s in shape) + "]"
        raise CaseError(f"key {key!r} has shape {list(array.shape)}, expected {text}")


def load_case(arrays: Mapping[str, np.ndarray]):
    """Validate a case; return (neurons, synapses, stdp, istim, fstim, apply steps, apply rewards)."""
    a = _real(arrays, "a", (None,))
    n = a.shape[0]
    b, c, d, u0, v0 = (_real(arrays, key, (n,)) for key in ("b", "c", "d", "u0", "v0"))

    source = _integer(arrays, "syn_source", (None,))
    s = source.shape[0]
    target = _integer(arrays, "syn_target", (s,))
    delay = _integer(arrays, "syn_delay", (s,))
    weight = _real(arrays, "syn_weight", (s,))
    plastic = _boolean(arrays, "syn_plastic", (s,))
    for key, values in (("syn_source", source), ("syn_target", target)):
        if s and (values.min() < 0 or values.max() >= n):
            raise CaseError(f"key {key!r} must hold neuron indices 0 ... {n - 1}")
    if s and (delay.min() < 1 or delay.max() > MAX_DELAY):
        bad = int(np.flatnonzero((delay < 1) | (delay > MAX_DELAY))[0])
        raise CaseError(
            f"key 'syn_delay' must be in 1 ... {MAX_DELAY} steps (synapse {bad} has {int(delay[bad])})"
        )
    if s and not np.all(np.abs(weight) < MAX_ABS_WEIGHT):
        bad = int(np.flatnonzero(~(np.abs(weight) < MAX_ABS_WEIGHT))[0])
        raise CaseError(
            f"key 'syn_weight' must satisfy |w| < {MAX_ABS_WEIGHT:g} "
            f"(Q11.20; synapse {bad} has {weight[bad]})"
        )

    prefire = _real(arrays, "stdp_prefire", (None,))
    postfire = _real(arrays, "stdp_postfire", (None,))
    if prefire.size + postfire.size > MAX_STDP_WINDOW:
        raise CaseError(
            f"keys 'stdp_prefire' + 'stdp_postfire' hold {prefire.size + postfire.size} entries; "
            f"at most {MAX_STDP_WINDOW} are allowed"
        )
    bounds = _real(arrays, "stdp_bounds", (4,))
    min_e, max_e, min_i, max_i = (float(x) for x in bounds)
    if not (0.0 <= min_e <= max_e and max_i <= min_i <= 0.0):
        raise CaseError(f"key 'stdp_bounds' = {bounds.tolist()}: needs 0 <= minE <= maxE and maxI <= minI <= 0 "
                        "(NeMo's excitatory range, then the inhibitory one, most negative first)")

    istim = _real(arrays, "istim", (None, n), finite=False)
    t = istim.shape[0]
    fstim = _boolean(arrays, "fstim", (t, n))
    apply_step = _integer(arrays, "stdp_apply_step", (None,))
    apply_reward = _real(arrays, "stdp_apply_reward", (apply_step.shape[0],))
    if apply_step.size and (apply_step.min() < 0 or apply_step.max() >= t):
        raise CaseError(f"key 'stdp_apply_step' must hold 0-based steps 0 ... {t - 1}")
    if apply_step.size and prefire.size + postfire.size == 0:
        raise CaseError("key 'stdp_apply_step' is not empty, but 'stdp_prefire' and 'stdp_postfire' are")

    neurons = NeuronArrays.create(a, b, c, d, v0, u0)
    synapses = SynapseArrays.create(source, target, delay, weight, plastic)
    stdp = StdpTable.create(prefire, postfire, bounds)
    return neurons, synapses, stdp, istim, fstim, apply_step, apply_reward


def replay_case(arrays: Mapping[str, np.ndarray], threads: int = 1) -> dict[str, np.ndarray]:
    """Run a case (any mapping of its arrays) on ``threads`` threads and return NeMo's four outputs as
    the engine gives them (the same on every thread count).

    ``applyStdp(reward)`` runs right after each listed 0-based step, in step order (entries for the
    same step in the order given). Raises CaseError for a malformed case.
    """
    neurons, synapses, stdp, istim, fstim, apply_step, apply_reward = load_case(arrays)
    sim = Simulation(neurons, synapses, stdp if stdp.enabled else None, threads=threads)
    t_total = istim.shape[0]
    spikes = []
    done = 0
    for r in np.argsort(apply_step, kind="stable"):
        until = int(apply_step[r]) + 1
        if until > done:
            spikes.append(sim.run(until - done, istim[done:until], fstim[done:until]).as_array())
            done = until
        sim.apply_stdp(float(apply_reward[r]))
    if done < t_total:
        spikes.append(sim.run(t_total - done, istim[done:], fstim[done:]).as_array())
    return {
        "spikes": np.concatenate(spikes) if spikes else np.zeros((0, 2), np.int32),
        "final_v": sim.v,
        "final_u": sim.u,
        "final_weight": sim.weights,
    }


def write_result(path: Path, result: Mapping[str, np.ndarray]) -> None:
    """Write ``result`` as .npz to a temporary file beside ``path``, then rename it over ``path``."""
    write_npz_atomic(path, result)
