"""The neuron dynamics: the registry of update rules that the run kernels dispatch to, and the two built in.

A *dynamics* is an update rule for step 2 of a step (input current, membrane update, forced firing, reset,
history; see :mod:`.kernels`); a neuron *model* (:mod:`.neuron_models`) is a parameterisation of one, and
names it by its registered name (``dynamics: ClassVar[str] = "lif"``). A dynamics is one numba function with
the signature every kernel calls a range update with::

    update(kind, params, lo, hi, bias, v, u, hist, current, fired, isum, xs, fs) -> spikes in lo … hi − 1

for the neurons ``lo … hi − 1`` of one range of ``NeuronArrays.dynamics`` (whole arrays: ``params`` float32
[PARAMETER_ROWS, N] in the dynamics' own row order, ``isum`` the int64 [2 N] excitatory | inhibitory sums,
which it reads and clears; ``xs`` the step's istim row, NaN where none; ``fs`` the forced-firing row), written
``@numba.njit(nogil=True, inline="always")`` (inlined into the kernels, as the built-in ones are; they pass
slices of their range to a loop that runs from 0, which vectorises: :func:`_update_neurons` says why). It takes
its current from :func:`input_current`, so every dynamics sees the same synaptic input. It is registered with
:func:`register_dynamics`, which gives it an integer id (``NeuronArrays.dynamics``' first column).

So a new dynamics is one module, with no edit of the kernels, the arrays or the engine: its update, its
registration and a neuron model that names it. ``tests/network/test_neuron_models.py`` is the worked example
(a perfect integrator with a threshold, registered in the test file and run beside Izhikevich neurons on 1
and 2 threads). The kernels are built for the set of dynamics a network uses (:func:`dispatch_for`, the run
kernels' ``run_kernel_for``); a network of Izhikevich neurons only (every shipped one, NeMo's) runs the
kernel that knows no other dynamics.

Ids are the order of registration: the built-ins first, when this module is imported, Izhikevich 0 and LIF 1,
so that compiled arrays and saved data mean the same in every process. A dynamics registered later gets the
next id, and an id is never reused after :func:`unregister_dynamics` (a kernel built for an id keeps meaning
the update it was built with); the id of such a dynamics depends on what was registered before it, so
anything saved should name it, not number it.

``NeuronArrays.params`` has :data:`PARAMETER_ROWS` rows whatever is registered, so that a network's arrays
(and the kernels' inputs) do not depend on which other dynamics happen to be registered; a dynamics that
reads more rows is refused at registration with a message saying so: it needs this one constant raised.
"""

from __future__ import annotations

import inspect
from collections.abc import Callable, Iterable
from dataclasses import dataclass
from typing import Any

import numba
import numpy as np
from numba.extending import is_jitted

from cerebellum_lab.plugins import PluginConflictError, Provider, Registry, provider_of

__all__ = ["FRACTIONAL_BITS", "IZHIKEVICH", "LIF", "PARAMETER_ROWS", "Dynamics", "dispatch_for", "dynamics_id",
           "dynamics_key", "dynamics_name", "dynamics_names", "input_current", "register_dynamics",
           "registered_dynamics", "registered_ids", "unregister_dynamics", "UPDATE_SIGNATURE"]

#: NeMo's CPU backend keeps weights (and STDP values, and so the input sums) in Q11.20 fixed point.
FRACTIONAL_BITS = 20
#: Rows of ``NeuronArrays.params``: the most parameters a dynamics may read (LIF's six). Izhikevich's rows
#: 0 … 3 are a, b, c, d; LIF's 0 … 5 are decay, v_rest, gain, v_threshold, v_reset, refractory steps
#: (:func:`_update_lif`). Rows a dynamics does not read are 0. Fixed, not the registry's maximum: see the
#: module docstring.
PARAMETER_ROWS = 6
#: The range update's parameters, in order (:func:`register_dynamics` checks an update's count against it).
UPDATE_SIGNATURE = ("kind", "params", "lo", "hi", "bias", "v", "u", "hist", "current", "fired", "isum", "xs", "fs")

_FIX_INV = np.float32(2.0**-FRACTIONAL_BITS)
_INT32_MIN = np.int64(-(2**31))
_INT32_MAX = np.int64(2**31 - 1)
_F32_QUARTER = np.float32(0.25)
_F32_THIRTY = np.float32(30.0)
_F32_ZERO = np.float32(0.0)
_F32_ONE = np.float32(1.0)
_U64_ZERO = np.uint64(0)
_U64_ONE = np.uint64(1)


# --------------------------------------------------------------------------------------------------
# The registry
# --------------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class Dynamics:
    """One registered dynamics: its ``name``, id ``kind``, range ``update`` and how many ``parameter_rows``
    of ``NeuronArrays.params`` it reads; ``provider`` says who registered it (for a clash's message)."""

    name: str
    kind: int
    update: Any
    parameter_rows: int
    provider: Provider


#: every dynamics ever registered in this process, by id (an unregistered one stays, so ids are never reused)
_BY_ID: list[Dynamics] = []


def _adopt_module_only(name: str, loaded: Any) -> None:
    raise TypeError(f"entry point {ENTRY_POINT_GROUP}:{name} gives {loaded!r}: a dynamics entry is a module that "
                    "calls register_dynamics on import (its update is a numba function with its parameter rows)")


#: The entry point group of dynamics from installed packages: modules that call :func:`register_dynamics`.
ENTRY_POINT_GROUP = "cerebellum_lab.neuron_dynamics"
#: The registered dynamics, by name (:class:`~cerebellum_lab.plugins.Registry`).
DYNAMICS: Registry[Dynamics] = Registry("neuron dynamics rule", ENTRY_POINT_GROUP, adopt=_adopt_module_only)


def register_dynamics(name: str, update: Callable[..., int], parameter_rows: int) -> int:
    """Register ``update`` (a numba range update, see the module docstring) as the dynamics ``name`` that reads
    ``parameter_rows`` rows of ``NeuronArrays.params``; returns its id.

    Registering the same update under its name again returns its id (a module imported twice); a name another
    update holds is refused in one line (:class:`~cerebellum_lab.plugins.PluginConflictError`, as the neuron
    models): which rule a population runs must not depend on import order."""
    held = DYNAMICS.held(name)
    if held is not None:
        if held.update is update and held.parameter_rows == parameter_rows:
            return held.kind
        raise PluginConflictError("neuron dynamics rule", name, held.provider, provider_of(update))
    _check_update(name, update, parameter_rows)
    entry = Dynamics(name, len(_BY_ID), update, int(parameter_rows), provider_of(update))
    _BY_ID.append(entry)
    DYNAMICS.add(name, entry, provider=entry.provider)
    return entry.kind


def _check_update(name: str, update: Any, parameter_rows: int) -> None:
    """Refuse, in one line, what the kernels could not call or the arrays could not hold."""
    if not (isinstance(name, str) and name):
        raise ValueError(f"a neuron dynamics needs a non-empty name, got {name!r}")
    if not is_jitted(update):
        raise TypeError(f"neuron dynamics {name!r}: the update must be a numba.njit function (inline='always'), "
                        f"got {update!r}")
    count = len(inspect.signature(update.py_func).parameters)
    if count != len(UPDATE_SIGNATURE):
        raise TypeError(f"neuron dynamics {name!r}: the update takes {count} arguments; a range update takes "
                        f"{len(UPDATE_SIGNATURE)}: ({', '.join(UPDATE_SIGNATURE)})")
    if not (isinstance(parameter_rows, int) and 0 <= parameter_rows <= PARAMETER_ROWS):
        raise ValueError(f"neuron dynamics {name!r} reads {parameter_rows!r} parameter rows; NeuronArrays.params "
                         f"has {PARAMETER_ROWS} (dynamics.PARAMETER_ROWS: raise it for a dynamics that reads more)")


def unregister_dynamics(name: str) -> None:
    """Remove ``name`` (a test's own dynamics, once the test is done); its id is not given out again."""
    entry = DYNAMICS.held(name)
    if entry is None:
        raise ValueError(f"no neuron dynamics {name!r} is registered; registered: {dynamics_names()}")
    if entry.kind in _BUILT_IN:
        raise ValueError(f"neuron dynamics {name!r} is built in (id {entry.kind}) and stays registered")
    DYNAMICS.unregister(name)


def registered_dynamics(name: str) -> Dynamics:
    """The registered dynamics ``name``, or a one-line ValueError naming the registered ones."""
    entry = DYNAMICS.held(name) or DYNAMICS.get(name)  # an installed package's is read at the first miss
    if entry is None:
        raise ValueError(f"unknown neuron dynamics {name!r}; registered: {dynamics_names()}")
    return entry


def dynamics_id(name: str) -> int:
    """The id of the registered dynamics ``name`` (``NeuronArrays.dynamics``' first column)."""
    return registered_dynamics(name).kind


def dynamics_name(kind: int) -> str:
    """The name of dynamics id ``kind`` (an unregistered one's too: a kernel built for it keeps its label)."""
    if not 0 <= int(kind) < len(_BY_ID):
        raise ValueError(f"no neuron dynamics has id {kind}; registered: {registered_ids()}")
    return _BY_ID[int(kind)].name


def dynamics_names() -> list[str]:
    """The registered dynamics' names, in the order of their ids."""
    return DYNAMICS.names()


def registered_ids() -> dict[int, str]:
    """id → name of every registered dynamics."""
    return {entry.kind: entry.name for entry in DYNAMICS.values()}


# --------------------------------------------------------------------------------------------------
# The dispatch the mixed kernels are built on
# --------------------------------------------------------------------------------------------------


def dynamics_key(kinds: Iterable[int]) -> tuple[int, ...]:
    """The kernels' cache key of a network whose ranges have dynamics ``kinds``: its distinct ids, sorted;
    a network of no range (no neurons) updates nothing and runs the Izhikevich kernel. Refuses, in one line,
    an id that is not registered now."""
    key = tuple(sorted({int(k) for k in kinds})) or (IZHIKEVICH,)
    unknown = [k for k in key if k not in registered_ids()]
    if unknown:
        raise ValueError(f"neuron dynamics id(s) {unknown} are not registered; registered: {registered_ids()}")
    return key


def dispatch_for(kinds: Iterable[int]) -> Callable[..., int]:
    """One range update that runs each of the dynamics ``kinds``: ``if kind == k: return update_k(...)`` for
    each but the last, which takes the rest (the key says every range is one of them). Built from closures
    over the registered updates, so that numba sees plain calls of known functions (and inlines them); the
    caller (``kernels.run_kernel_for``) caches the kernel built on it, so each kernel keeps one signature."""
    key = dynamics_key(kinds)
    dispatch = _BY_ID[key[-1]].update
    for kind in reversed(key[:-1]):
        dispatch = _first_or(kind, _BY_ID[kind].update, dispatch)
    return dispatch


def _first_or(kind_id: int, update: Callable[..., int], otherwise: Callable[..., int]) -> Callable[..., int]:
    """A range update that runs ``update`` for a range of dynamics ``kind_id``, else ``otherwise``."""

    @numba.njit(nogil=True, inline="always")
    def dispatch(kind, params, lo, hi, bias, v, u, hist, current, fired, isum, xs, fs):
        if kind == kind_id:
            return update(kind, params, lo, hi, bias, v, u, hist, current, fired, isum, xs, fs)
        return otherwise(kind, params, lo, hi, bias, v, u, hist, current, fired, isum, xs, fs)

    return dispatch


# --------------------------------------------------------------------------------------------------
# What every dynamics shares, and the built-in two
# --------------------------------------------------------------------------------------------------


@numba.njit(nogil=True, inline="always")
def input_current(exc, inh, x, bias):
    """A neuron's input current this step (float32), the same for every dynamics: the excitatory and
    inhibitory fixed-point sums saturated to int32, plus the external current (istim, NaN when not given,
    replaces the bias)."""
    e = np.int32(min(max(exc, _INT32_MIN), _INT32_MAX))
    h = np.int32(min(max(inh, _INT32_MIN), _INT32_MAX))
    return (np.float32(e) * _FIX_INV + np.float32(h) * _FIX_INV) + (x if x == x else bias)


@numba.njit(nogil=True)
def _update_neurons(a, b, c, d, bias, v, u, hist, current, fired, exc, inh, xs, fs):
    """Step 2 of a step for a run of neurons: every argument that run's slice (all neurons in the serial
    kernel, one block in the threaded one); ``exc``, ``inh`` its halves of the input sums. Returns how
    many fired.

    2a the input current: the saturated fixed-point sums plus the external current (istim replaces the
    bias; without istim ``xs`` is a row of NaN, so the loop has no branch and vectorises); 2b the four
    0.25-ms Izhikevich sub-steps, one pass over the neurons per sub-step (each neuron's arithmetic is its
    own, the same operations in the same order as four sub-steps in a row, so the passes are bit-identical
    to a per-neuron loop, and each pass is independent work that vectorises without waiting on the previous
    sub-step's latency; a neuron stops once v ≥ 30, ``fired`` holds it); 2c forced firing (``fs``), reset,
    the firing history. A function over slices so that its loops run from 0: Numba then knows an index is
    never negative and drops the wraparound check that keeps a loop from vectorising (measured: the same
    loops over ``range(lo, hi)`` of whole arrays ran 2.5× slower)."""
    m = v.shape[0]
    for i in range(m):
        current[i] = input_current(exc[i], inh[i], xs[i], bias[i])
        exc[i] = 0
        inh[i] = 0
        fired[i] = False
    for _ in range(4):
        for i in range(m):
            vi = v[i]
            ui = u[i]
            fi = fired[i]
            vd = np.float64(vi)
            vn = np.float32(vd + 0.25 * ((0.04 * vd + 5.0) * vd + 140.0 - np.float64(ui) + np.float64(current[i])))
            un = ui + _F32_QUARTER * (a[i] * (b[i] * vn - ui))
            v[i] = vi if fi else vn
            u[i] = ui if fi else un
            fired[i] = fi | (vn >= _F32_THIRTY)
    count = 0
    for i in range(m):
        fi = fired[i] | fs[i]
        fired[i] = fi
        hist[i] = (hist[i] << _U64_ONE) | (_U64_ONE if fi else _U64_ZERO)
        vi = c[i] if fi else v[i]
        ui = (u[i] + d[i]) if fi else u[i]
        v[i] = vi
        u[i] = ui
        count += 1 if fi else 0
    return count


@numba.njit(nogil=True)
def _update_lif(decay, v_rest, gain, v_threshold, v_reset, t_ref, bias, v, u, hist, current, fired, exc, inh, xs, fs):
    """Step 2 for a run of leaky integrate-and-fire neurons (current-based): the same slices and the same
    input current as :func:`_update_neurons`, its own membrane update; returns how many fired.

    τ dv/dt = v_rest − v + R·I with I held for the 1-ms step (the engine's current is one value per step),
    integrated exactly: v ← v_rest + (v − v_rest)·decay + gain·I, decay = exp(−1 ms/τ), gain = R·(1 − decay)
    (``neuron_models.LifModel``), in double, v rounded to float32 as Izhikevich's. Exact, so the only
    approximation is the 1-ms grid of spike times (a 1-ms Euler step would be off by Δt/2τ: 5 % at
    τ = 10 ms). A neuron fires when v ≥ v_threshold (or is forced, ``fs``); then v ← v_reset and u, its
    refractory steps left, ← t_ref: for the next t_ref steps v is held and only u counts down. One pass,
    branch-free (selects), so it vectorises as the Izhikevich passes do."""
    m = v.shape[0]
    count = 0
    for i in range(m):
        ci = input_current(exc[i], inh[i], xs[i], bias[i])
        exc[i] = 0
        inh[i] = 0
        current[i] = ci
        vi = v[i]
        ui = u[i]
        held = ui > _F32_ZERO
        rest = np.float64(v_rest[i])
        vn = np.float32(rest + (np.float64(vi) - rest) * np.float64(decay[i]) + np.float64(gain[i]) * np.float64(ci))
        vn = vi if held else vn
        fi = ((vn >= v_threshold[i]) & (not held)) | fs[i]
        fired[i] = fi
        hist[i] = (hist[i] << _U64_ONE) | (_U64_ONE if fi else _U64_ZERO)
        v[i] = v_reset[i] if fi else vn
        u[i] = t_ref[i] if fi else (ui - _F32_ONE if held else ui)
        count += 1 if fi else 0
    return count


@numba.njit(nogil=True, inline="always")
def _update_izhikevich_range(kind, params, lo, hi, bias, v, u, hist, current, fired, isum, xs, fs):
    """Izhikevich's range update: :func:`_update_neurons` over the slices of neurons ``lo … hi − 1`` (loops
    from 0). ``kind`` is there for the one range-update signature (the module docstring)."""
    n = v.shape[0]
    return _update_neurons(params[0, lo:hi], params[1, lo:hi], params[2, lo:hi], params[3, lo:hi], bias[lo:hi],
                           v[lo:hi], u[lo:hi], hist[lo:hi], current[lo:hi], fired[lo:hi], isum[lo:hi],
                           isum[n + lo:n + hi], xs[lo:hi], fs[lo:hi])


@numba.njit(nogil=True, inline="always")
def _update_lif_range(kind, params, lo, hi, bias, v, u, hist, current, fired, isum, xs, fs):
    """LIF's range update: :func:`_update_lif` over the slices of neurons ``lo … hi − 1``."""
    n = v.shape[0]
    return _update_lif(params[0, lo:hi], params[1, lo:hi], params[2, lo:hi], params[3, lo:hi], params[4, lo:hi],
                       params[5, lo:hi], bias[lo:hi], v[lo:hi], u[lo:hi], hist[lo:hi], current[lo:hi], fired[lo:hi],
                       isum[lo:hi], isum[n + lo:n + hi], xs[lo:hi], fs[lo:hi])


#: The built-in dynamics, registered first and in this order, so their ids never change: NeMo's Izhikevich
#: (every shipped network) and the current-based LIF.
IZHIKEVICH = register_dynamics("izhikevich", _update_izhikevich_range, 4)
LIF = register_dynamics("lif", _update_lif_range, 6)
_BUILT_IN = frozenset({IZHIKEVICH, LIF})
