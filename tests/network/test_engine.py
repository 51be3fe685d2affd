"""Engine behaviour against outside numbers: Izhikevich (2003) firing types, the documented NeMo
update and fixed-point rules (recomputed here independently, in plain Python/NumPy), stimuli
semantics, delays, saturation, STDP, non-finite detection, determinism and state round trips."""

from __future__ import annotations

import math

import numpy as np
import pytest

from cerebellum_lab.network.arrays import NeuronArrays, StdpTable, SynapseArrays
from cerebellum_lab.network.engine import KERNELS, NonFiniteStateError, Simulation

F32 = np.float32


def fix(x: float) -> int:
    """Q11.20 as documented: int32(trunc(float32(x) * 2**20))."""
    return int(np.trunc(F32(x) * F32(2**20)))


def unfix(w: int) -> np.float32:
    return F32(np.int32(w)) / F32(2**20)


def ref_step(v, u, a, b, c, d, current, forced=False):
    """One NeMo neuron step from the documented formula: v's right-hand side in double, u in float32."""
    v, u, a, b, current = F32(v), F32(u), F32(a), F32(b), F32(current)
    fired = False
    for _ in range(4):
        if not fired:
            vd = float(v)
            v = F32(vd + 0.25 * ((0.04 * vd + 5.0) * vd + 140.0 - float(u) + float(current)))
            u = F32(u + F32(0.25) * (a * (b * v - u)))
            fired = bool(v >= 30.0)
    fired = fired or forced
    if fired:
        v, u = F32(c), F32(u + F32(d))
    return v, u, fired


def neurons(params, v0=-70.0, bias=0.0) -> NeuronArrays:
    p = np.asarray(params, np.float32).reshape(-1, 4)
    n = p.shape[0]
    v0 = np.broadcast_to(np.asarray(v0, np.float32), (n,))
    return NeuronArrays.create(p[:, 0], p[:, 1], p[:, 2], p[:, 3], v0, p[:, 1] * v0, np.broadcast_to(bias, (n,)))


def synapses(source=(), target=(), delay=(), weight=(), plastic=None) -> SynapseArrays:
    plastic = np.zeros(len(source), bool) if plastic is None else plastic
    return SynapseArrays.create(source, target, delay, weight, plastic)


RS = (0.02, 0.2, -65.0, 8.0)
TYPES = {
    "RS": RS,
    "IB": (0.02, 0.2, -55.0, 4.0),
    "CH": (0.02, 0.2, -50.0, 2.0),
    "FS": (0.1, 0.2, -65.0, 2.0),
    "LTS": (0.02, 0.25, -65.0, 2.0),
}


# --------------------------------------------------------------------------------------------------
# Izhikevich (2003) firing types under a constant current of 10
# --------------------------------------------------------------------------------------------------


@pytest.fixture(scope="module")
def type_isis() -> dict[str, np.ndarray]:
    names = list(TYPES)
    sim = Simulation(neurons([TYPES[k] for k in names], bias=10.0), synapses())
    spikes = sim.run(1000)
    return {k: np.diff(spikes.steps[spikes.neurons == i]) for i, k in enumerate(names)}


def test_rs_adapts(type_isis) -> None:
    isi = type_isis["RS"]
    assert len(isi) >= 10
    assert isi[1] > 1.5 * isi[0]  # adaptation: intervals grow
    assert np.all(np.diff(isi[:3]) >= 0)
    assert np.all(isi >= 15)  # single spikes, no bursts


def test_ib_burst_then_tonic(type_isis) -> None:
    isi = type_isis["IB"]
    assert np.all(isi[:2] <= 6)  # initial burst of >= 3 spikes
    tonic = isi[3:]
    assert len(tonic) >= 10 and tonic.min() >= 20  # then single spikes
    assert tonic.max() - tonic.min() <= 2  # at a regular rate


def test_ch_repeated_bursts(type_isis) -> None:
    isi = type_isis["CH"]
    short, long_ = isi[isi <= 6], isi[isi >= 30]
    assert len(short) + len(long_) == len(isi)  # bimodal: nothing in between
    assert len(long_) >= 10  # many bursts
    assert len(short) >= 2 * len(long_)  # of >= 3 spikes each


def test_fs_fast_without_adaptation(type_isis) -> None:
    isi = type_isis["FS"]
    assert len(isi) > 3 * len(type_isis["RS"])  # much higher rate than RS
    steady = isi[5:]
    assert steady.max() - steady.min() <= 1  # no adaptation once started
    assert steady.max() <= 12


def test_lts_high_frequency_onset_then_adapts(type_isis) -> None:
    isi = type_isis["LTS"]
    assert np.all(isi[:3] <= 5)  # high-frequency initial response
    assert isi[10:].min() >= 3 * isi[0]  # adaptation
    assert len(isi) > len(type_isis["RS"])


def test_rest_without_input() -> None:
    """Started at its resting point (v' = u' = 0: 0.04 v^2 + (5 - b) v + 140 = 0), a neuron stays there."""
    params = np.array([TYPES[k] for k in TYPES], np.float64)
    b = params[:, 1]
    v_rest = (-(5.0 - b) - np.sqrt((5.0 - b) ** 2 - 4 * 0.04 * 140.0)) / (2 * 0.04)
    sim = Simulation(neurons(params, v0=v_rest), synapses())
    spikes = sim.run(500)
    assert len(spikes) == 0
    assert np.all(np.abs(sim.v - v_rest) < 0.01)


# --------------------------------------------------------------------------------------------------
# The documented update, stimuli and delivery
# --------------------------------------------------------------------------------------------------


def test_update_matches_documented_formula_and_bias_semantics() -> None:
    """istim at one step replaces the bias for that step only; NaN leaves the bias in place."""
    bias = 6.0
    sim = Simulation(neurons([RS], bias=bias), synapses())
    t = 40
    istim = np.full((t, 1), np.nan, np.float32)
    istim[10, 0] = 0.0
    istim[20, 0] = -3.5
    spikes = sim.run(t, istim=istim)
    v, u = F32(-70.0), F32(-14.0)
    fired = []
    for step in range(t):
        current = bias if np.isnan(istim[step, 0]) else istim[step, 0]
        v, u, f = ref_step(v, u, *RS, current)
        if f:
            fired.append(step)
    assert spikes.steps.tolist() == fired
    assert sim.v[0] == v and sim.u[0] == u
    # and the override really mattered: without it the state differs
    other = Simulation(neurons([RS], bias=bias), synapses())
    other.run(t)
    assert other.v[0] != sim.v[0] or other.u[0] != sim.u[0]


def test_forced_firing() -> None:
    sim = Simulation(neurons([RS, RS]), synapses())
    fstim = np.zeros((10, 2), bool)
    fstim[5, 1] = True
    sim.run(5, fstim=fstim[:5])
    v_before, u_before = sim.v[1], sim.u[1]
    spikes = sim.run(5, fstim=fstim[5:])
    assert spikes.as_array().tolist() == [[5, 1]]
    assert spikes.counts.tolist() == [0, 1]
    # forced firing: the step integrates as usual, then resets (v = c, u += d)
    _, u_int, _ = ref_step(v_before, u_before, *RS, 0.0)
    sim2 = Simulation(neurons([RS, RS]), synapses())
    sim2.run(5)
    sim2.run(1, fstim=fstim[5:6])
    assert sim2.v[1] == F32(-65.0)
    assert sim2.u[1] == F32(u_int + F32(8.0))


@pytest.mark.parametrize("delay", [1, 2, 7, 31, 63, 64])
def test_delay_delivers_at_exactly_t_plus_d(delay: int) -> None:
    sim = Simulation(neurons([RS, RS]), synapses([0], [1], [delay], [100.0]))
    fstim = np.zeros((100, 2), bool)
    fstim[3, 0] = True
    spikes = sim.run(100, fstim=fstim)
    assert spikes.as_array().tolist() == [[3, 0], [3 + delay, 1]]


def test_several_delays_from_one_source() -> None:
    delays = [1, 4, 9, 64]
    n = 1 + len(delays)
    sim = Simulation(neurons([RS] * n), synapses([0] * len(delays), list(range(1, n)), delays, [100.0] * 4))
    fstim = np.zeros((80, n), bool)
    fstim[0, 0] = True
    spikes = sim.run(80, fstim=fstim)
    assert spikes.as_array().tolist() == [[0, 0]] + [[d, i + 1] for i, d in enumerate(delays)]


def test_int32_saturation_of_input_sums() -> None:
    """10 spikes of weight 500 arrive together: the exc sum saturates at 2**31 - 1 (≈ 2048)."""
    n_pre_e, n_pre_i = 10, 3
    n = n_pre_e + n_pre_i + 1
    post = n - 1
    src = list(range(n_pre_e + n_pre_i))
    w = [500.0] * n_pre_e + [-680.0] * n_pre_i
    sim = Simulation(neurons([RS] * n), synapses(src, [post] * len(src), [1] * len(src), w))
    fstim = np.zeros((1, n), bool)
    fstim[0, :-1] = True
    sim.run(1, fstim=fstim)
    v0, u0 = sim.v[post], sim.u[post]
    sim.run(1)
    exc = min(n_pre_e * fix(500.0), 2**31 - 1)
    inh = max(n_pre_i * fix(-680.0), -(2**31))
    saturated = F32(F32(exc) / F32(2**20) + F32(inh) / F32(2**20))
    assert saturated == F32(2048.0 - 2040.0)
    v_sat, u_sat, fired_sat = ref_step(v0, u0, *RS, saturated)
    assert not fired_sat
    assert sim.v[post] == v_sat and sim.u[post] == u_sat
    # the unsaturated sum (5000 - 2040) would have made it fire
    _, _, fired_raw = ref_step(v0, u0, *RS, 5000.0 - 2040.0)
    assert fired_raw


def test_inhibitory_sum_saturates_too() -> None:
    n = 11
    sim = Simulation(neurons([RS] * n), synapses(list(range(10)), [10] * 10, [1] * 10, [-500.0] * 10))
    fstim = np.zeros((1, n), bool)
    fstim[0, :10] = True
    sim.run(1, fstim=fstim)
    v0, u0 = sim.v[10], sim.u[10]
    sim.run(1)
    v, u, _ = ref_step(v0, u0, *RS, F32(-(2**31)) / F32(2**20))
    assert sim.v[10] == v and sim.u[10] == u


# --------------------------------------------------------------------------------------------------
# STDP
# --------------------------------------------------------------------------------------------------

PRE = [0.1, 0.05, 0.025]
POST = [-0.08, -0.04]
BOUNDS = [0.0, 8.0, 0.0, -8.0]


def pair_sim(weight=1.0, prefire=PRE, postfire=POST, bounds=BOUNDS, delay=1) -> Simulation:
    return Simulation(
        neurons([RS, RS]),
        synapses([0], [1], [delay], [weight], np.array([True])),
        StdpTable.create(prefire, postfire, bounds),
    )


def forced(t: int, pre=(), post=()) -> np.ndarray:
    f = np.zeros((t, 2), bool)
    f[list(pre), 0] = True
    f[list(post), 1] = True
    return f


def test_pre_before_post_adds_exactly_the_table_value() -> None:
    sim = pair_sim()
    sim.run(30, fstim=forced(30, pre=[10], post=[13]))  # arrival 11, two steps before the post spike
    assert sim.weights[0] == F32(1.0)  # nothing changes before apply_stdp
    sim.apply_stdp(1.0)
    expected = fix(1.0) + ((fix(1.0) * fix(PRE[2])) >> 20)
    assert sim.weights[0] == unfix(expected)


def test_post_before_pre_and_both_sign_groups() -> None:
    sim = pair_sim(delay=2)
    # post at 19; pre at 18 arrives 20 (one step after: postfire[0]); pre at 10 arrives 12 (too early)
    sim.run(40, fstim=forced(40, pre=[10, 18], post=[19]))
    sim.apply_stdp(1.0)
    assert sim.weights[0] == unfix(fix(1.0) + fix(POST[0]))


def test_nearest_arrival_per_sign_group() -> None:
    """Two arrivals before the post spike: only the nearest potentiating one counts."""
    sim = pair_sim()
    sim.run(30, fstim=forced(30, pre=[9, 11], post=[12]))  # arrivals 10 (dt 2) and 12 (dt 0)
    sim.apply_stdp(1.0)
    assert sim.weights[0] == unfix(fix(1.0) + fix(PRE[0]))


def test_negative_reward_floors() -> None:
    sim = pair_sim()
    sim.run(30, fstim=forced(30, pre=[10], post=[13]))
    sim.apply_stdp(-0.5)
    change = (fix(-0.5) * fix(PRE[2])) >> 20  # Python's >> on ints is arithmetic (floor)
    assert change == math.floor(fix(-0.5) * fix(PRE[2]) / 2**20) < 0
    assert sim.weights[0] == unfix(fix(1.0) + change)


def test_reward_zero_leaves_weights_and_clears_accumulators() -> None:
    sim = pair_sim()
    sim.run(30, fstim=forced(30, pre=[10], post=[13]))
    sim.apply_stdp(0.0)
    assert sim.weights[0] == F32(1.0)
    sim.apply_stdp(1.0)  # nothing left to apply
    assert sim.weights[0] == F32(1.0)


def test_learn_false_skips_bookkeeping() -> None:
    sim = pair_sim()
    sim.run(30, fstim=forced(30, pre=[10], post=[13]), learn=False)
    sim.apply_stdp(1.0)
    assert sim.weights[0] == F32(1.0)


def test_bounds_hold_and_sign_never_flips() -> None:
    big_up = Simulation(
        neurons([RS, RS, RS]),
        synapses([0, 0], [1, 2], [1, 1], [1.0, -1.0], np.array([True, True])),
        StdpTable.create([5.0], [], [0.0, 2.0, 0.0, -1.5]),
    )
    f = np.zeros((20, 3), bool)
    f[5, 0] = True
    f[6, 1:] = True  # both posts fire as the spike arrives
    big_up.run(20, fstim=f)
    big_up.apply_stdp(1.0)
    assert big_up.weights.tolist() == [2.0, 0.0]  # exc clamped to maxE; inh clamped at 0 (no flip)
    big_down = Simulation(
        neurons([RS, RS, RS]),
        synapses([0, 0], [1, 2], [1, 1], [1.0, -1.0], np.array([True, True])),
        StdpTable.create([-5.0], [], [0.0, 2.0, 0.0, -1.5]),
    )
    big_down.run(20, fstim=f)
    big_down.apply_stdp(1.0)
    assert big_down.weights.tolist() == [0.0, -1.5]  # exc floored at 0; inh clamped to maxI
    # a weight that reached 0 stays 0, whatever the STDP says
    up = StdpTable.create([5.0], [], [0.0, 2.0, 0.0, -1.5])
    again = Simulation(neurons([RS, RS, RS]), synapses([0], [1], [1], [1.0], np.array([True])), up)
    again.set_weights(np.array([0.0], np.float32))
    again.run(20, fstim=f)
    again.apply_stdp(1.0)
    assert again.weights.tolist() == [0.0]


def test_static_synapses_do_not_learn_and_report_truncated_weights() -> None:
    w = 0.1  # not representable: NeMo reports the Q11.20-truncated value
    sim = Simulation(
        neurons([RS, RS]), synapses([0], [1], [1], [w], np.array([False])), StdpTable.create(PRE, POST, BOUNDS)
    )
    sim.run(30, fstim=forced(30, pre=[10], post=[11]))
    sim.apply_stdp(1.0)
    assert sim.weights[0] == unfix(fix(w)) and sim.weights[0] != F32(w)


# --------------------------------------------------------------------------------------------------
# Non-finite state, determinism, state round trip
# --------------------------------------------------------------------------------------------------

LABELS = [("GC", 0, 2), ("PC", 2, 4)]


def test_infinite_istim_raises_naming_the_population() -> None:
    sim = Simulation(neurons([RS] * 4), synapses(), labels=LABELS)
    istim = np.full((10, 4), np.nan, np.float32)
    istim[3, 2] = np.inf
    with pytest.raises(NonFiniteStateError, match=r"population 'PC' \(neuron 2, .*\) at step 3"):
        sim.run(10, istim=istim)
    assert sim.step == 4  # stopped right after the step that produced it


def test_nan_initial_v_raises() -> None:
    sim = Simulation(neurons([RS] * 3, v0=[-70.0, np.nan, -70.0]), synapses())
    with pytest.raises(NonFiniteStateError, match=r"neuron 1 \(v=nan.*\) at step 0"):
        sim.run(5)
    assert issubclass(NonFiniteStateError, FloatingPointError)


def random_network(seed: int = 1, n: int = 60) -> tuple[NeuronArrays, SynapseArrays, StdpTable]:
    rng = np.random.default_rng(seed)
    s = 600
    src = rng.integers(0, n, s)
    tgt = rng.integers(0, n, s)
    w = np.where(rng.random(s) < 0.8, 6.0 * rng.random(s), -6.0 * rng.random(s)).astype(np.float32)
    delay = rng.integers(1, 20, s)
    return (
        neurons([RS] * n, bias=0.0),
        synapses(src, tgt, delay, w, rng.random(s) < 0.5),
        StdpTable.create(PRE, POST, [0.0, 8.0, 0.0, -8.0]),
    )


def drive(t: int, n: int, seed: int) -> np.ndarray:
    return (7.0 * np.random.default_rng(seed).standard_normal((t, n))).astype(np.float32)


def test_determinism() -> None:
    runs = []
    for _ in range(2):
        sim = Simulation(*random_network())
        spikes = sim.run(300, istim=drive(300, 60, 5))
        sim.apply_stdp(1.0)
        runs.append((spikes.as_array(), sim.v, sim.u, sim.weights))
    assert len(runs[0][0]) > 100
    for a, b in zip(runs[0], runs[1], strict=True):
        assert np.array_equal(a, b)


def test_state_round_trip_resumes_bit_exactly(tmp_path) -> None:
    istim = drive(400, 60, 9)
    whole = Simulation(*random_network())
    first = whole.run(200, istim=istim[:200])
    whole.apply_stdp(1.0)
    state = whole.get_state()
    np.savez(tmp_path / "state.npz", **state)
    rest = whole.run(200, istim=istim[200:])
    resumed = Simulation(*random_network())
    with np.load(tmp_path / "state.npz", allow_pickle=False) as npz:
        resumed.set_state({k: npz[k] for k in npz.files})
    assert resumed.step == 200
    again = resumed.run(200, istim=istim[200:])
    assert len(first) > 0 and len(rest) > 0
    assert np.array_equal(rest.as_array(), again.as_array())
    assert rest.steps.min() >= 200
    whole.apply_stdp(1.0)
    resumed.apply_stdp(1.0)
    assert np.array_equal(whole.weights, resumed.weights)
    assert np.array_equal(whole.v, resumed.v) and np.array_equal(whole.u, resumed.u)


def test_spike_train_layout_and_long_runs() -> None:
    sim = Simulation(neurons([TYPES["FS"]] * 3000, bias=10.0), synapses())
    spikes = sim.run(400)  # > 65536 spikes: the kernel's buffer grows
    arr = spikes.as_array()
    assert arr.dtype == np.int32 and arr.shape[1] == 2 and len(arr) > 65536
    order = np.lexsort((arr[:, 1], arr[:, 0]))
    assert np.array_equal(order, np.arange(len(arr)))
    assert spikes.counts.sum() == len(arr) and spikes.n_steps == 400


def test_input_normalisation_keeps_one_signature() -> None:
    sim = Simulation(*random_network())
    istim64 = drive(20, 60, 3).astype(np.float64)
    sim.run(20, istim=istim64)  # float64
    sim.run(20, istim=np.asfortranarray(drive(20, 60, 4)))  # non-contiguous
    ro = drive(20, 60, 5)
    ro.setflags(write=False)
    sim.run(20, istim=ro, fstim=np.broadcast_to(np.zeros(60, bool), (20, 60)))  # read-only, broadcast
    for name, kernel in KERNELS.items():
        assert len(kernel.signatures) <= 1, name


@pytest.mark.parametrize("closed", [False, True])
def test_a_probe_leaves_the_network_as_it_found_it(closed) -> None:
    """Runs inside ``probe()`` change nothing that follows: the same spikes, weights and state as a
    simulation that never probed (open and closed STDP windows, spikes in flight across the probe)."""
    istim = drive(300, 60, 11)
    plain, probed = Simulation(*random_network()), Simulation(*random_network())
    for sim in (plain, probed):
        sim.run(150, istim=istim[:150], closed_window=closed)
    with probed.probe():
        answer = probed.run(80, istim=drive(80, 60, 12), learn=False)
        with pytest.raises(RuntimeError, match="must not learn"):
            probed.run(1)
        with pytest.raises(RuntimeError, match="leave the weights"):
            probed.apply_stdp(1.0)
    assert len(answer) > 0 and probed.step == plain.step == 150
    rest = [sim.run(150, istim=istim[150:], closed_window=closed) for sim in (plain, probed)]
    for sim in (plain, probed):
        sim.apply_stdp(1.0)
    assert len(rest[0]) > 0 and np.array_equal(rest[0].as_array(), rest[1].as_array())
    assert np.array_equal(plain.weights, probed.weights)
    assert not np.array_equal(plain.weights, random_network()[1].weight)
    assert np.array_equal(plain.v, probed.v) and np.array_equal(plain.u, probed.u)


@pytest.mark.parametrize("settle", [1, 20, 79])
def test_a_window_opened_inside_a_call_is_two_calls_in_one(settle) -> None:
    """``window_from``: a learn=False settling run followed by a closed window, fused into one call, gives
    the same spikes, weights and state, bit for bit (spikes in flight and pending evaluations across the
    boundary included)."""
    istim, fstim = drive(100, 60, 21), np.random.default_rng(22).random((100, 60)) < 0.02
    two, one = Simulation(*random_network()), Simulation(*random_network())
    for sim in (two, one):
        sim.run(120, istim=drive(120, 60, 20), closed_window=True)
        sim.apply_stdp(1.0)
    first = two.run(settle, istim=istim[:settle], fstim=fstim[:settle], learn=False)
    second = two.run(100 - settle, istim=istim[settle:], fstim=fstim[settle:], closed_window=True)
    fused = one.run(100, istim=istim, fstim=fstim, closed_window=True, window_from=settle)
    assert np.array_equal(np.concatenate([first.as_array(), second.as_array()]), fused.as_array())
    for sim in (two, one):
        sim.apply_stdp(1.0)
        sim.run(50, istim=drive(50, 60, 23))  # an open run after it starts where the window ended
        sim.apply_stdp(1.0)
    assert np.array_equal(two.weights, one.weights) and np.array_equal(two.v, one.v)
    before = random_network()[1].weight
    assert not np.array_equal(one.weights, before)
    with pytest.raises(ValueError, match="window_from"):
        one.run(10, window_from=3)
