"""The neuron-model registry: LIF against its analytic firing rate, models mixed in one network, a model
and a dynamics registered in this file, Izhikevich's 2003 classes, and bad input in one line.

The LIF neuron (``dynamics._update_lif``) integrates τ dv/dt = v_rest − v + R·I exactly over each 1-ms step
(the current is one value per step), so under a constant current its only departure from the continuous
model is that a spike lands on the step grid. From v_reset the continuous model reaches θ after

    x = τ · ln((v∞ − v_reset) / (v∞ − θ)),   v∞ = v_rest + R·I   (> θ, else never),

i.e. x = τ ln(RI / (RI − (θ − v_rest))) when v_reset = v_rest, and fires at 1 / (t_ref + x). The discrete
neuron is at v_k = v∞ + (v_reset − v∞)·e^(−k/τ) after k steps, so it fires on the first k ≥ x:
k* = ⌈x⌉ steps after it left the reset (the first spike is on step k* − 1 from a start at v_reset, 0-based),
then is held t_ref steps, so its spikes are t_ref + k* steps apart and in T steps it fires
⌊(T − k*) / (t_ref + k*)⌋ + 1 times. Its rate therefore lies in (1 / (t_ref + x + 1), 1 / (t_ref + x)]: the
continuous rate is the upper end, reached when x is a whole number.
"""

from __future__ import annotations

import json
import math
import os
import shutil
import subprocess
import sys
from dataclasses import dataclass
from pathlib import Path
from typing import ClassVar

import numba
import numpy as np
import pytest

from cerebellum_lab.network.compiler import compile_network
from cerebellum_lab.network.dynamics import (
    IZHIKEVICH,
    LIF,
    PARAMETER_ROWS,
    dynamics_id,
    dynamics_key,
    input_current,
    register_dynamics,
    unregister_dynamics,
)
from cerebellum_lab.network.engine import KERNELS, Simulation, available_threads
from cerebellum_lab.network.kernels import run_kernel_for
from cerebellum_lab.network.neuron_models import (
    IZHIKEVICH_2003_CLASSES,
    NeuronModel,
    NeuronModelError,
    neuron_model_names,
    register_neuron_model,
    unregister_neuron_model,
)
from cerebellum_lab.network.spec import SpecError, network_spec_from_config
from cerebellum_lab.plugins import PluginConflictError

HERE = Path(__file__).resolve().parent
LIF_NEURON = {"model": "lif", "tau_m": 10.0, "v_rest": -65.0, "v_reset": -65.0, "v_threshold": -50.0, "R": 1.0,
              "t_ref": 2.0}


def one_population(neuron: dict, size: int, v0: float, bias: float = 0.0, u0: float | None = None) -> dict:
    population = {"neuron": neuron, "assembly_size": size, "v0": v0, "bias": bias}
    if u0 is not None:
        population["u0"] = u0
    return {"name": "one", "populations": {"P": population}}


def simulate(config: dict, steps: int, current: np.ndarray | float | None = None) -> tuple[Simulation, np.ndarray]:
    """Run ``config``'s network for ``steps`` steps under a constant current per neuron; (sim, [steps, N] spikes)."""
    network = compile_network(network_spec_from_config(config), 0)
    sim = Simulation.from_network(network)
    n = network.n_neurons
    istim = None if current is None else np.broadcast_to(np.asarray(current, np.float32), (steps, n))
    train = sim.run(steps, istim)
    raster = np.zeros((steps, n), bool)
    raster[train.steps, train.neurons] = True
    return sim, raster


# --- LIF against outside numbers -------------------------------------------------------------------


@pytest.mark.parametrize("v_reset, t_ref", [(-65.0, 2.0), (-70.0, 0.0), (-68.0, 5.0)])
def test_lif_fires_at_its_analytic_rate(v_reset: float, t_ref: float) -> None:
    tau, v_rest, theta, R = 10.0, -65.0, -50.0, 1.0
    currents = np.array([15.5, 16.0, 18.0, 21.0, 25.0, 33.0, 47.0, 90.0, 250.0])
    steps = 3000
    neuron = {**LIF_NEURON, "v_reset": v_reset, "t_ref": t_ref}
    _, raster = simulate(one_population(neuron, currents.size, v0=v_reset), steps, currents)
    for k, current in enumerate(currents):
        v_inf = v_rest + R * current
        x = tau * math.log((v_inf - v_reset) / (v_inf - theta))  # ms from the reset to θ, continuous
        assert 1e-3 < x % 1.0 < 1 - 1e-3, "a current this close to a whole-step crossing would test float rounding"
        k_star = math.ceil(x)
        interval = t_ref + k_star
        spikes = np.flatnonzero(raster[:, k])
        assert spikes.size == (steps - k_star) // interval + 1, current
        assert np.array_equal(spikes, k_star - 1 + interval * np.arange(spikes.size)), current
        rate = 1.0 / interval  # per ms, from the spike train's constant interval
        continuous = 1.0 / (t_ref + x)  # the continuous model's rate
        assert 1.0 / (t_ref + x + 1.0) < rate <= continuous, current
        if v_reset == v_rest:  # the textbook form
            textbook = tau * math.log(R * current / (R * current - (theta - v_rest)))
            assert math.isclose(continuous, 1.0 / (t_ref + textbook))


def test_lif_below_the_rheobase_never_fires_and_settles_at_its_steady_state() -> None:
    """R·I < θ − v_rest: v rises towards v_rest + R·I < θ and never fires (15 mV is the rheobase here)."""
    currents = np.array([-20.0, 0.0, 5.0, 14.0, 14.9])
    sim, raster = simulate(one_population(LIF_NEURON, currents.size, v0=-65.0), 4000, currents)
    assert not raster.any()
    np.testing.assert_allclose(sim.v, -65.0 + currents, atol=1e-4)
    assert np.all(sim.u == 0)


@pytest.mark.parametrize("t_ref", [0.0, 1.0, 3.0, 7.0])
def test_lif_is_held_at_reset_while_refractory(t_ref: float) -> None:
    """A current far above the rheobase crosses θ in one step, so the spikes are t_ref + 1 steps apart; in
    the steps between, v stays at v_reset and u (the refractory steps left) counts down t_ref … 1."""
    neuron = {**LIF_NEURON, "v_reset": -72.0, "t_ref": t_ref}
    network = compile_network(network_spec_from_config(one_population(neuron, 1, v0=-72.0)), 0)
    sim = Simulation.from_network(network)
    fired, v, u = [], [], []
    for _ in range(30):
        fired.append(len(sim.run(1, np.full((1, 1), 5000.0, np.float32))) == 1)
        v.append(float(sim.v[0]))
        u.append(float(sim.u[0]))
    period = int(t_ref) + 1
    assert fired == [k % period == 0 for k in range(30)]
    assert v == [-72.0] * 30  # reset on each spike, held while refractory
    assert u == [float(t_ref - k % period) for k in range(30)]


def test_forced_firing_overrides_refractoriness_and_restarts_it() -> None:
    network = compile_network(network_spec_from_config(one_population({**LIF_NEURON, "t_ref": 5.0}, 1, -65.0)), 0)
    sim = Simulation.from_network(network)
    train = sim.run(3, None, np.array([[True], [False], [True]]))
    assert train.steps.tolist() == [0, 2]  # the second is forced inside the first's refractory period
    assert float(sim.u[0]) == 5.0  # and restarts it
    sim.run(4)
    assert float(sim.u[0]) == 1.0


# --- a mixed network -------------------------------------------------------------------------------


def mixed_models_config() -> dict:
    sys.path.insert(0, str(HERE))
    try:
        from threads_child import MIXED_MODELS
    finally:
        sys.path.remove(str(HERE))
    return MIXED_MODELS


def test_a_mixed_network_is_laid_out_in_ranges_of_one_dynamics() -> None:
    network = compile_network(network_spec_from_config(mixed_models_config()), 2)
    p = network.populations
    assert network.neurons.dynamics.tolist() == [[IZHIKEVICH, p["A"].start, p["A"].stop], [LIF, p["L"].start,
                                                 p["L"].stop], [IZHIKEVICH, p["B"].start, p["B"].stop],
                                                 [LIF, p["M"].start, p["M"].stop]]
    lif = network.neurons.params[:, p["L"].as_slice()]
    assert np.all(lif[0] == np.float32(math.exp(-0.1))) and np.all(lif[2] == np.float32(2.0 * (1 - math.exp(-0.1))))
    assert np.all(network.neurons.u0[p["L"].as_slice()] == 0)  # not refractory at the start


def test_izhikevich_neurons_beside_lif_ones_fire_as_on_their_own() -> None:
    """The ranges are updated independently: an Izhikevich population keeps its spikes, bit for bit, when a
    LIF population is put before and after it (no projections between them)."""
    izh = {"neuron": {"a": 0.02, "b": 0.2, "c": -65.0, "d": 8.0}, "assembly_size": 30, "v0": -65.0, "bias": 0.0}
    lif = {"neuron": LIF_NEURON, "assembly_size": 11, "v0": -65.0, "bias": 0.0}
    rng = np.random.default_rng(3)
    drive = rng.normal(8.0, 5.0, (400, 30)).astype(np.float32)
    alone = compile_network(network_spec_from_config({"name": "alone", "populations": {"I": izh}}), 0)
    sim = Simulation.from_network(alone)
    expected = sim.run(400, drive).as_array()
    mixed = compile_network(network_spec_from_config({"name": "mixed", "populations": {"L1": lif, "I": izh,
                                                                                       "L2": lif}}), 0)
    sim_mixed = Simulation.from_network(mixed)
    istim = np.full((400, mixed.n_neurons), 20.0, np.float32)
    istim[:, mixed.populations["I"].as_slice()] = drive
    train = sim_mixed.run(400, istim).as_array()
    own = (train[:, 1] >= 11) & (train[:, 1] < 41)
    assert np.array_equal(train[own] - [0, 11], expected) and expected.shape[0] > 50
    assert np.array_equal(sim_mixed.v[11:41], sim.v) and np.array_equal(sim_mixed.u[11:41], sim.u)
    assert (~own).sum() > 100  # the LIF neurons fired too (20 > the 15 of the rheobase)


# --- a model registered here: a perfect integrate-and-fire, on LIF's dynamics ------------------------


@dataclass(frozen=True, kw_only=True)
class PerfectIntegrator(NeuronModel):
    """C dv/dt = I (no leak), fire at v_threshold, reset to v_reset, refractory t_ref ms: LIF's update with
    decay 1 and gain 1/C (``dynamics._update_lif``: v ← v_rest + (v − v_rest)·1 + I/C)."""

    C: float
    v_reset: float
    v_threshold: float
    t_ref: float

    dynamics: ClassVar[str] = "lif"
    takes_u0: ClassVar[bool] = False

    def check(self) -> None:
        super().check()
        if not self.C > 0:
            raise NeuronModelError("C", f"{self.C} is not allowed; a capacitance must be > 0")

    def kernel_parameters(self) -> tuple[float, ...]:
        return (1.0, 0.0, 1.0 / self.C, self.v_threshold, self.v_reset, self.t_ref)

    def initial_u(self, v0: float) -> float:
        return 0.0


@pytest.fixture
def pif():
    register_neuron_model("pif")(PerfectIntegrator)
    try:
        yield
    finally:
        unregister_neuron_model("pif")


def test_a_model_registered_in_one_file_runs_at_its_analytic_rate(pif) -> None:
    """A perfect integrator reaches θ from v_reset after C·(θ − v_reset)/I ms: its spikes are
    t_ref + ⌈C·(θ − v_reset)/I⌉ steps apart (dyadic currents: every v on the way is exact in float32)."""
    assert "pif" in neuron_model_names()
    currents = np.array([0.75, 1.5, 3.0, 6.25, 0.0])
    neuron = {"model": "pif", "C": 1.0, "v_reset": -70.0, "v_threshold": -60.0, "t_ref": 3.0}
    _, raster = simulate(one_population(neuron, currents.size, v0=-70.0), 500, currents)
    for k, current in enumerate(currents[:-1]):
        k_star = math.ceil(10.0 / current)
        spikes = np.flatnonzero(raster[:, k])
        assert np.array_equal(spikes, k_star - 1 + (3 + k_star) * np.arange(spikes.size)) and spikes.size > 10
    assert not raster[:, -1].any()
    with pytest.raises(SpecError, match=r"^network\.populations\.P\.neuron\.C: "):
        network_spec_from_config(one_population({**neuron, "C": 0.0}, 1, -70.0))


def test_hydra_types_a_registered_model_from_the_registry(pif) -> None:
    """The schema is the union of the registered models' parameters: a model registered now is composable
    at once (``register_schemas`` rebuilds it), and a key no model has is refused at composition."""
    from hydra import compose, initialize_config_dir
    from omegaconf import OmegaConf

    from cerebellum_lab.config.schema import register_schemas
    from cerebellum_lab.paths import CONFIG_DIR

    register_schemas()
    try:
        gc = "network.populations.GC.neuron"
        overrides = [f"{gc}.{k}=null" for k in "abcd"] + [f"{gc}.model=pif", f"{gc}.C=2.0", f"{gc}.v_reset=-70",
                                                           f"{gc}.v_threshold=-60", f"{gc}.t_ref=1"]
        with initialize_config_dir(str(CONFIG_DIR), version_base="1.3"):
            cfg = compose("network_run", overrides)
            with pytest.raises(Exception, match="tau_x"):
                compose("network_run", [f"{gc}.tau_x=1"])
        spec = network_spec_from_config(OmegaConf.to_container(cfg.network))
        assert isinstance(spec.populations["GC"].neuron, PerfectIntegrator)
    finally:
        unregister_neuron_model("pif")
        register_schemas()


# --- a dynamics registered here: a perfect integrator with a threshold, beside Izhikevich neurons ---------
#
# Everything a new dynamics needs, in this file only: its range update (the kernels' one signature), its
# registration (``register_dynamics``: an id, and the kernels are built for it on demand) and a neuron model
# that names it. No edit of kernels.py, work_split.py, arrays.py or engine.py.

#: the dynamics' registered name; it reads rows 0 (threshold) and 1 (reset) of ``NeuronArrays.params``
INTEGRATOR = "test_threshold_integrator"
_U64_ONE = np.uint64(1)
_U64_ZERO = np.uint64(0)


@numba.njit(nogil=True, inline="always")
def _update_integrator_range(kind, params, lo, hi, bias, v, u, hist, current, fired, isum, xs, fs):
    """v ← v + I each step, in float32 (no leak, no refractory period: not LIF's rule); a spike when v ≥ θ
    (or forced), then v ← v_reset; u counts the neuron's spikes (a dynamics' second variable is its own)."""
    n = v.shape[0]
    count = 0
    for i in range(lo, hi):
        ci = input_current(isum[i], isum[n + i], xs[i], bias[i])
        isum[i] = 0
        isum[n + i] = 0
        current[i] = ci
        vn = v[i] + ci
        fi = (vn >= params[0, i]) | fs[i]
        fired[i] = fi
        hist[i] = (hist[i] << _U64_ONE) | (_U64_ONE if fi else _U64_ZERO)
        v[i] = params[1, i] if fi else vn
        u[i] = u[i] + np.float32(1.0) if fi else u[i]
        count += 1 if fi else 0
    return count


@dataclass(frozen=True, kw_only=True)
class ThresholdIntegrator(NeuronModel):
    """C dv/dt = I with C = 1 ms: v rises by I each step until v_threshold, then resets to v_reset."""

    v_threshold: float
    v_reset: float

    dynamics: ClassVar[str] = INTEGRATOR
    takes_u0: ClassVar[bool] = False

    def check(self) -> None:
        super().check()
        if not self.v_threshold > self.v_reset:
            raise NeuronModelError("v_threshold", f"{self.v_threshold} is not allowed; above v_reset, please")

    def kernel_parameters(self) -> tuple[float, ...]:
        return (self.v_threshold, self.v_reset)

    def initial_u(self, v0: float) -> float:
        return 0.0  # no spikes yet


@pytest.fixture
def integrator():
    """The dynamics and its model, registered for one test (the dynamics' id is returned)."""
    kind = register_dynamics(INTEGRATOR, _update_integrator_range, 2)
    register_neuron_model("threshold_integrator")(ThresholdIntegrator)
    try:
        yield kind
    finally:
        unregister_neuron_model("threshold_integrator")
        unregister_dynamics(INTEGRATOR)


#: constant currents of the integrators: dyadic ones (every v on the way exact, so the analytic spike times
#: hold), one that rounds (0.3: only the float32 loop predicts it), one that never reaches θ
INTEGRATOR_CURRENTS = np.array([0.5, 1.25, 3.0, 7.5, 0.3, 0.0], np.float32)
IZHIKEVICH_POPULATION = {"neuron": {"a": 0.02, "b": 0.2, "c": -65.0, "d": 8.0}, "assembly_size": 30, "v0": -65.0,
                         "bias": 0.0}
#: recurrent Izhikevich synapses: the Izhikevich part is a network, not independent neurons
IZHIKEVICH_RECURRENT = {"pre": "I", "post": "I", "connector": {"type": "Prob", "p": 0.2, "allow_self": False},
                        "weight": 3.0, "weight_profile": "constant", "delay": 2}
STEPS = 400


def integrator_network() -> dict:
    """Integrators, then Izhikevich neurons, then integrators again (three ranges, two dynamics)."""
    q = {"neuron": {"model": "threshold_integrator", "v_threshold": -60.0, "v_reset": -70.0},
         "assembly_size": INTEGRATOR_CURRENTS.size, "v0": -70.0, "bias": 0.0}
    return {"name": "integrators", "populations": {"Q1": q, "I": IZHIKEVICH_POPULATION, "Q2": q},
            "projections": {"I_I": IZHIKEVICH_RECURRENT}}


def integrator_reference(currents: np.ndarray, steps: int, v0: float, theta: float, reset: float) -> np.ndarray:
    """The same rule in numpy, float32 throughout: bool [steps, n] spikes."""
    v = np.full(currents.size, v0, np.float32)
    raster = np.zeros((steps, currents.size), bool)
    for t in range(steps):
        v = v + currents
        raster[t] = v >= np.float32(theta)
        v = np.where(raster[t], np.float32(reset), v)
    return raster


def run_integrators(threads: int) -> tuple[Simulation, np.ndarray, dict]:
    """The integrator network under constant currents (Izhikevich neurons: a noisy drive); (sim, spikes [K, 2],
    populations)."""
    network = compile_network(network_spec_from_config(integrator_network()), 4)
    sim = Simulation.from_network(network, threads=threads)
    istim = np.zeros((STEPS, network.n_neurons), np.float32)
    for name in ("Q1", "Q2"):
        istim[:, network.populations[name].as_slice()] = INTEGRATOR_CURRENTS
    istim[:, network.populations["I"].as_slice()] = izhikevich_drive()
    return sim, sim.run(STEPS, istim).as_array(), network.populations


def izhikevich_drive() -> np.ndarray:
    return np.random.default_rng(8).normal(7.0, 5.0, (STEPS, IZHIKEVICH_POPULATION["assembly_size"])).astype(
        np.float32)


def test_a_dynamics_registered_in_one_file_runs_beside_izhikevich_neurons(integrator) -> None:
    """The integrators fire exactly when the float32 loop of their rule (and, for dyadic currents, the formula:
    ⌈(θ − v_reset)/I⌉ steps apart, the first after as many from v_reset) says; the Izhikevich neurons between
    them fire, and end, bit for bit as the same Izhikevich network alone; a second network of the same mix
    runs the same kernel, compiled once."""
    assert (dynamics_id("izhikevich"), dynamics_id("lif"), dynamics_id(INTEGRATOR)) == (IZHIKEVICH, LIF, integrator)
    assert integrator > LIF  # the built-ins keep their ids; a registered dynamics comes after them
    sim, train, populations = run_integrators(threads=1)
    expected = integrator_reference(INTEGRATOR_CURRENTS, STEPS, -70.0, -60.0, -70.0)
    for name in ("Q1", "Q2"):
        piece = populations[name]
        own = train[(train[:, 1] >= piece.start) & (train[:, 1] < piece.stop)]
        raster = np.zeros((STEPS, piece.stop - piece.start), bool)
        raster[own[:, 0], own[:, 1] - piece.start] = True
        assert np.array_equal(raster, expected), name
        for k, current in enumerate(INTEGRATOR_CURRENTS[:4]):  # the dyadic ones: the formula
            k_star = math.ceil(10.0 / float(current))
            assert np.array_equal(np.flatnonzero(raster[:, k]), k_star - 1 + k_star * np.arange(STEPS // k_star))
        assert raster[:, 4].sum() > 5 and not raster[:, 5].any()
        assert np.array_equal(sim.u[piece.as_slice()], raster.sum(axis=0).astype(np.float32))  # its spike count

    alone_config = {"name": "alone", "populations": {"I": IZHIKEVICH_POPULATION},
                    "projections": {"I_I": IZHIKEVICH_RECURRENT}}
    alone = Simulation.from_network(compile_network(network_spec_from_config(alone_config), 4))
    alone_train = alone.run(STEPS, izhikevich_drive()).as_array()
    izh = populations["I"]
    mine = train[(train[:, 1] >= izh.start) & (train[:, 1] < izh.stop)]
    assert np.array_equal(mine - [0, izh.start], alone_train) and alone_train.shape[0] > 200
    assert np.array_equal(sim.v[izh.as_slice()], alone.v) and np.array_equal(sim.u[izh.as_slice()], alone.u)

    name = f"run[izhikevich+{INTEGRATOR}]"
    kernel = KERNELS[name]
    assert run_kernel_for(dynamics_key([integrator, IZHIKEVICH, integrator])) is kernel
    again, again_train, _ = run_integrators(threads=1)
    assert np.array_equal(again_train, train) and len(kernel.signatures) == 1


@pytest.mark.skipif(available_threads() < 2, reason="needs Numba's pool of 2 threads (NUMBA_NUM_THREADS >= 2)")
def test_a_registered_dynamics_gives_the_one_thread_result_on_two(integrator) -> None:
    """Threaded, the integrators and the Izhikevich neurons are cut into blocks of one dynamics each; the spikes
    and the final state are those of one thread, bit for bit."""
    one, train_one, _ = run_integrators(threads=1)
    two, train_two, _ = run_integrators(threads=2)
    assert np.array_equal(train_one, train_two) and train_one.shape[0] > 300
    assert np.array_equal(one.v, two.v) and np.array_equal(one.u, two.u)
    assert len(KERNELS[f"threaded_run[izhikevich+{INTEGRATOR}]"].signatures) == 1


def test_a_dynamics_that_clashes_or_does_not_fit_is_refused_in_one_line(integrator) -> None:
    with pytest.raises(PluginConflictError) as clash:
        register_dynamics("lif", _update_integrator_range, 2)
    assert "'lif' is already registered" in str(clash.value) and "\n" not in str(clash.value)
    assert register_dynamics(INTEGRATOR, _update_integrator_range, 2) == integrator  # the same again: its id
    refusals = [
        (lambda: register_dynamics("wide", _update_integrator_range, PARAMETER_ROWS + 1), ValueError,
         "PARAMETER_ROWS"),
        (lambda: register_dynamics("plain", _update_integrator_range.py_func, 2), TypeError, "numba.njit"),
        (lambda: register_dynamics("short", numba.njit(lambda kind, params: 0), 2), TypeError, "takes 2 arguments"),
        (lambda: register_neuron_model("orphan")(type("Orphan", (ThresholdIntegrator,), {"dynamics": "none"})),
         ValueError, "unknown neuron dynamics 'none'"),
        (lambda: unregister_dynamics("lif"), ValueError, "built in"),
    ]
    for attempt, error, needle in refusals:
        with pytest.raises(error) as refused:
            attempt()
        assert needle in str(refused.value) and "\n" not in str(refused.value), needle


# --- Izhikevich (2003)'s named classes -------------------------------------------------------------


def test_the_izhikevich_classes_are_the_papers_table() -> None:
    """Izhikevich (2003), Fig. 2 (a, b, c, d of each class), and NeMo's own izh2003 network built from them:
    its excitatory neurons lie on the line from RS (r = 0) to CH (r = 1), c = −65 + 15r², d = 8 − 6r², its
    inhibitory ones on the line from LTS to FS, a = 0.02 + 0.08r, b = 0.25 − 0.05r."""
    assert IZHIKEVICH_2003_CLASSES == {
        "RS": (0.02, 0.2, -65.0, 8.0), "IB": (0.02, 0.2, -55.0, 4.0), "CH": (0.02, 0.2, -50.0, 2.0),
        "FS": (0.1, 0.2, -65.0, 2.0), "LTS": (0.02, 0.25, -65.0, 2.0), "TC": (0.02, 0.25, -65.0, 0.05),
        "RZ": (0.1, 0.26, -65.0, 2.0),
    }
    with np.load(HERE.parent / "data" / "nemo" / "izh2003.npz", allow_pickle=False) as case:
        a, b, c, d = (case[k].astype(np.float64) for k in "abcd")
    excitatory = b == np.float32(0.2)
    rs, ch = IZHIKEVICH_2003_CLASSES["RS"], IZHIKEVICH_2003_CLASSES["CH"]
    lts, fs = IZHIKEVICH_2003_CLASSES["LTS"], IZHIKEVICH_2003_CLASSES["FS"]
    r2 = (c[excitatory] - rs[2]) / (ch[2] - rs[2])
    np.testing.assert_allclose(d[excitatory], rs[3] + (ch[3] - rs[3]) * r2, atol=1e-5)
    r = (a[~excitatory] - lts[0]) / (fs[0] - lts[0])
    np.testing.assert_allclose(b[~excitatory], lts[1] + (fs[1] - lts[1]) * r, atol=1e-6)
    assert r2.min() >= 0 and r2.max() <= 1 and r.min() >= 0 and r.max() <= 1 and excitatory.sum() == 800


def test_a_class_name_is_its_parameters() -> None:
    explicit = compile_network(network_spec_from_config(one_population(
        {"a": 0.1, "b": 0.2, "c": -65.0, "d": 2.0}, 5, -65.0)), 0)
    named = compile_network(network_spec_from_config(one_population(
        {"model": "izhikevich_class", "cell": "FS"}, 5, -65.0)), 0)
    assert np.array_equal(explicit.neurons.params, named.neurons.params)
    assert np.array_equal(explicit.neurons.u0, named.neurons.u0)
    # fast spiking fires faster than regular spiking under the same current (the paper's Fig. 2)
    rates = {}
    for cell in ("RS", "FS"):
        _, raster = simulate(one_population({"model": "izhikevich_class", "cell": cell}, 1, -65.0), 1000, 10.0)
        rates[cell] = int(raster.sum())
    assert rates["FS"] > 2 * rates["RS"] > 0


# --- bad input -------------------------------------------------------------------------------------


@pytest.mark.parametrize("neuron, u0, key, needle", [
    ({"model": "hodgkin_huxley"}, None, "neuron.model", "unknown neuron model 'hodgkin_huxley'"),
    ({**LIF_NEURON, "tau_m": 0.0}, None, "neuron.tau_m", "> 0 ms"),
    ({**LIF_NEURON, "tau_m": float("nan")}, None, "neuron.tau_m", "finite"),
    ({**LIF_NEURON, "R": -1.0}, None, "neuron.R", "> 0"),
    ({**LIF_NEURON, "v_threshold": -70.0}, None, "neuron.v_threshold", "above v_reset"),
    ({**LIF_NEURON, "t_ref": 1.5}, None, "neuron.t_ref", "whole number"),
    ({**LIF_NEURON, "t_ref": -1.0}, None, "neuron.t_ref", "whole number"),
    ({**LIF_NEURON, "a": 0.02}, None, "neuron.a", "is a parameter of izhikevich, not of the lif model"),
    ({"a": 0.02, "b": 0.2, "c": -65.0, "d": 8.0, "tau_m": 10.0}, None, "neuron.tau_m", "not of the izhikevich"),
    ({"a": 0.02, "b": 0.2, "c": -65.0}, None, "neuron.d", "is missing"),
    ({**{k: v for k, v in LIF_NEURON.items() if k != "R"}}, None, "neuron.R", "is missing"),
    ({**LIF_NEURON, "tau": 10.0}, None, "neuron.tau", "unknown key"),
    (LIF_NEURON, -3.0, "u0", "takes no u0"),
    ({"model": "izhikevich_class", "cell": "XX"}, None, "neuron.cell", "Izhikevich (2003) names"),
])
def test_bad_neuron_input_is_one_line_naming_the_key(neuron, u0, key, needle) -> None:
    with pytest.raises(SpecError) as refused:
        network_spec_from_config(one_population(neuron, 2, -65.0, u0=u0))
    message = str(refused.value)
    assert message.startswith(f"network.populations.P.{key}: ") and needle in message and "\n" not in message


# --- the network command ----------------------------------------------------------------------------

LIF_NETWORK_YAML = """\
# MF (Izhikevich) drive LIF granule cells, which drive Izhikevich IO: a network of two models.
defaults:
  - /schema/network@_here_
  - _self_
name: lif_relay
populations:
  MF:
    neuron: {a: 0.1, b: 0.2, c: -65.0, d: 2.0}
    assembly_size: 20
    assemblies: [m1, m2]
    v0: -65.0
    bias: 0.0
  GC:
    neuron: {model: lif, tau_m: 10.0, v_rest: -65.0, v_reset: -65.0, v_threshold: -50.0, R: 1.0, t_ref: 2}
    assembly_size: 200
    v0: -65.0
    bias: 0.0
  IO:
    neuron: {a: 0.1, b: 0.2, c: -65.0, d: 2.0}
    assembly_size: 8
    assemblies: [i1, i2]
    v0: -65.0
    bias: 0.0
projections:
  MF_GC: {pre: MF, post: GC, connector: {type: Rand, n: 4}, weight: 80.0, weight_profile: constant, delay: 1}
  GC_IO: {pre: GC, post: IO, connector: {type: Prob, p: 0.2}, weight: 1.0, weight_profile: constant, delay: 1}
"""


def test_the_network_command_runs_a_yaml_with_a_lif_population(tmp_path) -> None:
    (tmp_path / "configs" / "network").mkdir(parents=True)
    (tmp_path / "configs" / "network" / "lif_relay.yaml").write_text(LIF_NETWORK_YAML, encoding="utf-8")
    exe = shutil.which("cerebellum-lab-network", path=str(Path(sys.executable).parent)) or "cerebellum-lab-network"
    env = {k: v for k, v in os.environ.items() if k != "HYDRA_FULL_ERROR"}
    done = subprocess.run([exe, "--config-dir", str(tmp_path / "configs"), "network=lif_relay", "iterations=4",
                           "progress=false"], cwd=tmp_path, capture_output=True, text=True, timeout=300, env=env)
    assert done.returncode == 0, done.stderr
    (folder,) = tmp_path.glob("runs/network/lif_relay/*")
    summary = json.loads((folder / "summary.json").read_text())
    assert summary["network"]["populations"] == {"MF": 40, "GC": 200, "IO": 16}
    assert summary["rates_hz"]["MF"] > 0 and summary["rates_hz"]["GC"] > 0
