"""The tonic olive (``coding.io_tonic``), the decode window (``coding.window_ms``) and the PC noise
(``coding.pc_noise_std``) of control/cerebellum.py.

With the tonic olive the climbing-fibre rule is least mean squares: both IO assemblies of a DOF fire at
α_IO_max/2 and the error moves them apart, so a window's change of a PC pair is in proportion to the error
(the paper's sign rule moves it by the same step whatever the error's size)."""

from __future__ import annotations

import numpy as np
import pytest
from cerebellum_factory import LOWER, POSTURE, UPPER, forward_model
from test_cerebellum import SEEDS

from cerebellum_lab.robot import PlanarUR3

THETA, THETA_DOT, X_DOT_REF = np.radians([-70.0, 105.0]), np.array([1.0, -2.0]), np.array([0.6, 0.8])
#: the preset controller/cb=lms, below ``controller.`` (the factory composes controller=dm_cb)
LMS = ("cb.coding.teaching=climbing_fibre", "cb.coding.io_tonic=true", "cb.coding.io_full_scale=1.0",
       "cb.coding.window_ms=240", "cb.coding.io_rate_hz=16.667", "cb.coding.cf_gain=0.01", "cb.coding.x_dot_max=4.0")


def test_the_tonic_olive_shares_its_rate_between_the_pair_by_the_error() -> None:
    cb = forward_model(*LMS, seed=0)
    alpha = cb.coding.io_rate_hz
    for e, expected_pos in ((0.0, alpha / 2), (0.25, alpha * 0.625), (-0.5, alpha * 0.25), (3.0, alpha),
                            (-3.0, 0.0)):
        (pos, neg), _ = cb.io_signal(np.array([e, 0.0]))
        assert pos == pytest.approx(expected_pos) and pos + neg == pytest.approx(alpha), e


def _pair_change(cb, e_x: float) -> tuple[float, float]:
    """The summed weight change of the x PC pair's fibres in one teaching window, from the same state."""
    net = cb.network
    target = net.synapses.target[net.projections["GC_PC"].as_slice()]
    snapshot, before = cb.snapshot(), cb.pf_weights().astype(np.float64)
    cb.drive(THETA, THETA_DOT, X_DOT_REF)
    cb.teach(THETA, THETA_DOT, X_DOT_REF, np.array([e_x, 0.0]))
    change = cb.pf_weights().astype(np.float64) - before
    cb.restore(snapshot)
    cb.load_weight_state(cb.initial_weights)
    sums = []
    for name in ("x_pos", "x_neg"):
        a = net.assemblies["PC"][name]
        sums.append(float(change[(target >= a.start) & (target < a.stop)].sum()))
    return sums[0], sums[1]


def test_a_window_moves_the_pair_in_proportion_to_the_error() -> None:
    # 50 Hz over 240 ms: 12 climbing-fibre spikes per IO neuron at full scale, 6 at rest, so the counts
    # resolve a quarter of the scale
    cb = forward_model(*LMS, "cb.coding.io_rate_hz=50", seed=3)
    quarter, half = _pair_change(cb, 0.25), _pair_change(cb, 0.5)
    still = _pair_change(cb, 0.0)
    assert quarter[0] > 0 > quarter[1] and half[0] > 0 > half[1]  # the taught PC potentiates, its partner depresses
    assert half[0] / quarter[0] == pytest.approx(2.0, rel=0.35)  # in proportion: least mean squares
    assert abs(still[0]) < 0.35 * abs(quarter[0])  # no error, (nearly) no change: the counts' dither only
    negative = _pair_change(cb, -0.5)
    assert negative[1] > 0 > negative[0]


def _questions(n: int, rng: np.random.Generator, robot: PlanarUR3) -> list[tuple[np.ndarray, ...]]:
    """(θ, θ̇_cmd, ẋ_ref, ẋ_true) in units of the speed: states over the joint box, references in every direction,
    commands a DM might give (rotated by up to ±29°, scaled by 0.7–1.3), so the motion depends on the command."""
    out: list[tuple[np.ndarray, ...]] = []
    while len(out) < n:
        theta = rng.uniform(LOWER + 0.15, UPPER - 0.15)
        jacobian = robot.jacobian(theta)
        angle, phi, gain = rng.uniform(0, 2 * np.pi), rng.uniform(-0.5, 0.5), rng.uniform(0.7, 1.3)
        x_dot_ref = np.array([np.cos(angle), np.sin(angle)])
        rotation = np.array([[np.cos(phi), -np.sin(phi)], [np.sin(phi), np.cos(phi)]])
        if abs(np.linalg.det(jacobian)) < 0.02:
            continue
        theta_dot = np.linalg.solve(jacobian, gain * rotation @ x_dot_ref)
        if np.abs(theta_dot).max() <= 7.0:  # inside the MF's θ̇ range (theta_dot_max 8)
            out.append((theta, theta_dot, x_dot_ref, jacobian @ theta_dot))
    return out


def _held_out_r2(cb, seed: int, n_train: int = 1000) -> np.ndarray:
    rng = np.random.default_rng(seed)
    robot = PlanarUR3(POSTURE, LOWER, UPPER)
    train, test = _questions(n_train, rng, robot), _questions(200, rng, robot)
    for theta, theta_dot, x_dot_ref, x_dot in train:
        predicted, _ = cb.predict(theta, theta_dot, x_dot_ref)
        cb.teach(theta, theta_dot, x_dot_ref, x_dot - predicted)
    predicted = np.array([cb.predict(theta, theta_dot, x_dot_ref)[0] for theta, theta_dot, x_dot_ref, _ in test])
    truth = np.array([q[3] for q in test])
    return 1.0 - ((predicted - truth) ** 2).mean(axis=0) / truth.var(axis=0)


@pytest.mark.parametrize("seed", SEEDS)
def test_the_lms_cerebellum_generalises_the_forward_model_better_than_the_papers(seed) -> None:
    """Offline, on held-out questions (measured with 1000 teaching iterations: R² 0.75–0.81 against the paper's
    0.50–0.74 on seeds 0–2; benchmarks/cerebellum_probe.py gives the full measurement)."""
    lms = _held_out_r2(forward_model(*LMS, seed=seed), seed)
    paper = _held_out_r2(forward_model(seed=seed), seed)
    assert np.all(lms > 0.7), lms
    assert lms.mean() > paper.mean() + 0.05, (lms, paper)


def test_a_window_runs_window_ms_steps_after_its_settling() -> None:
    cb = forward_model("cb.coding.window_ms=150", seed=0)
    assert cb.coding.steps_per_iteration == 150
    start = cb.simulation.step
    cb.predict(THETA, THETA_DOT, X_DOT_REF)
    assert cb.simulation.step - start == cb.coding.settle_steps + 150
    assert cb.last_window_start == start + cb.coding.settle_steps
    assert forward_model(seed=0).coding.steps_per_iteration == 80  # null: the control period


def test_pc_noise_reaches_the_purkinje_cells_only_and_is_seeded() -> None:
    quiet, noisy = forward_model(seed=0), forward_model("cb.coding.pc_noise_std=3", seed=0)
    for cb in (quiet, noisy):
        cb.drive(THETA, THETA_DOT, X_DOT_REF)
    pc = quiet.network.populations["PC"].as_slice()
    a, b = noisy.window_currents, quiet.window_currents
    difference = (a != b) & ~(np.isnan(a) & np.isnan(b))  # NaN: a neuron without external current this step
    assert difference[:, pc].mean() > 0.99 and not np.delete(difference, np.r_[pc], axis=1).any()
    noise = noisy.window_currents[:, pc] - noisy.network.neurons.bias[pc]  # around the PC's constant inhibition
    assert np.std(noise) == pytest.approx(3.0, rel=0.1) and abs(np.mean(noise)) < 0.2
    again = forward_model("cb.coding.pc_noise_std=3", seed=0)
    again.drive(THETA, THETA_DOT, X_DOT_REF)
    assert np.array_equal(again.window_currents, noisy.window_currents, equal_nan=True)


def test_teaching_from_the_trace_pairs_the_prediction_windows_counts_without_running_the_network() -> None:
    traced = forward_model(*LMS, "cb.coding.eligibility=trace", "cb.coding.io_rate_hz=50", seed=4)
    replayed = forward_model(*LMS, "cb.coding.io_rate_hz=50", seed=4)
    e_pred = np.array([0.5, -0.25])
    for cb in (traced, replayed):
        cb.predict(THETA, THETA_DOT, X_DOT_REF)
    step, before = traced.simulation.step, traced.pf_weights().astype(np.float64)
    traced.teach(THETA, THETA_DOT, X_DOT_REF, e_pred, traced.last_trace)
    assert traced.simulation.step == step  # no network run
    # the same change, bit for bit, from the same trace (the olive's counts drawn from the same phase stream)
    trace = replayed.last_trace.copy()
    replayed._teach_trace(trace, e_pred)
    assert np.array_equal(traced.weight_state(), replayed.weight_state())
    change = traced.pf_weights().astype(np.float64) - before
    target = traced.network.synapses.target[traced.network.projections["GC_PC"].as_slice()]
    pc = traced.network.assemblies["PC"]
    def of(name: str) -> np.ndarray:
        return (target >= pc[name].start) & (target < pc[name].stop)
    assert change[of("x_pos")].sum() > 0 > change[of("x_neg")].sum()
    assert change[of("y_neg")].sum() > 0 > change[of("y_pos")].sum()
    # only fibres whose granule cell fired in the prediction window change
    source = traced.network.synapses.source[traced.network.projections["GC_PC"].as_slice()]
    assert np.all(change[trace[source] == 0] == 0) and np.any(change != 0)


def test_a_cerebellum_taught_from_its_traces_generalises_as_the_replayed_one() -> None:
    traced = _held_out_r2(forward_model(*LMS, "cb.coding.eligibility=trace", seed=0), 0)
    replayed = _held_out_r2(forward_model(*LMS, seed=0), 0)
    assert np.all(traced > 0.7) and abs(traced.mean() - replayed.mean()) < 0.06, (traced, replayed)


def test_the_update_of_kept_counts_is_the_update_of_their_spikes() -> None:
    a, b = forward_model(*LMS, seed=5), forward_model(*LMS, seed=5)
    rng = np.random.default_rng(0)
    neurons = rng.integers(0, a.network.n_neurons, 5000)
    a._taught.update(a.simulation, neurons)
    b._taught.update_counts(b.simulation, np.bincount(neurons, minlength=b.network.n_neurons))
    assert np.array_equal(a.weight_state(), b.weight_state())
    assert not np.array_equal(a.weight_state(), a.initial_weights)
