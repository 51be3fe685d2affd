"""The threaded engine gives the same spikes, weights and accumulators as one thread, bit for bit.

The cases run in a child process (``threads_child.py``) started with ``NUMBA_NUM_THREADS=3``, so that
1, 2 and 3 threads can be compared on any machine (3 threads split the neurons into other blocks than
2 do). ``OMP_WAIT_POLICY=passive`` keeps threads that outnumber the free cores (CI, the test workers)
from spinning against each other: it changes the speed, never the result.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

from cerebellum_lab.network.arrays import NeuronArrays, SynapseArrays
from cerebellum_lab.network.engine import Simulation, available_threads
from cerebellum_lab.network.thread_policy import ThreadPolicy

COUNTS = (1, 2, 3)
CASES = ("izh2003", "dm_symmetric", "cerebellum", "mixed_network", "hub_and_tiny", "mixed_models", "non_finite")


@pytest.fixture(scope="module")
def results() -> dict:
    env = {**os.environ, "NUMBA_NUM_THREADS": str(max(COUNTS)), "OMP_WAIT_POLICY": "passive"}
    done = subprocess.run([sys.executable, str(Path(__file__).with_name("threads_child.py")), *map(str, COUNTS)],
                          capture_output=True, text=True, env=env, timeout=900)
    assert done.returncode == 0, done.stderr[-3000:]
    return json.loads(done.stdout.strip().splitlines()[-1])


@pytest.mark.parametrize("case", CASES)
def test_every_thread_count_gives_the_one_thread_result(results: dict, case: str) -> None:
    one = results["1"][case]
    for count in COUNTS[1:]:
        own = {"threads_used": count} if case == "cerebellum" else {}
        if case == "mixed_models":  # the blocks differ with the count (that is the point); the results may not
            own = {"blocks": results[str(count)][case]["blocks"]}
        assert results[str(count)][case] == {**one, **own}, (case, count)


@pytest.mark.parametrize("case", ["izh2003", "dm_symmetric"])
def test_threaded_replays_equal_nemo_itself(results: dict, case: str) -> None:
    for count in COUNTS:
        assert results[str(count)][case]["equals_nemo"], (case, count)
        assert results[str(count)][case]["spikes"] > 1000


def test_the_cases_exercise_the_engine(results: dict) -> None:
    """A case that produced nothing would pass the comparison trivially."""
    assert results["1"]["cerebellum"]["dcn_spikes"] > 100
    assert results["1"]["hub_and_tiny"]["hub_synapses"] > 2 * 4096  # several STDP work items per rule
    assert [results[str(k)]["cerebellum"]["threads_used"] for k in COUNTS] == list(COUNTS)
    # Izhikevich and LIF neurons all fire, in blocks that never straddle two models (4 ranges: ≥ 4 blocks)
    mixed = results["1"]["mixed_models"]
    assert all(count > 20 for count in mixed["spikes_per_population"].values()), mixed
    assert [results[str(k)]["mixed_models"]["blocks"] for k in COUNTS] == [4, 8, 12]
    bad = results["1"]["non_finite"]
    assert bad["message"] is not None and "neuron 23" in bad["message"] and bad["step"] == 10 + 1


def test_thread_count_is_checked() -> None:
    neurons = NeuronArrays.create([0.02], [0.2], [-65.0], [8.0], [-65.0], [-13.0])
    synapses = SynapseArrays.create([], [], [], [], [])
    for bad in (0, -1, available_threads() + 1, 1.5, True, "2"):
        with pytest.raises(ValueError, match="threads must be an integer from 1 to"):
            Simulation(neurons, synapses, threads=bad)  # type: ignore[arg-type]
    assert Simulation(neurons, synapses, threads=available_threads()).threads == available_threads()


def test_auto_uses_the_cores_only_for_large_networks() -> None:
    auto = ThreadPolicy(threads=None, cores=4, auto_min_neurons=20_000)
    assert auto.for_network(1_200) == 1
    assert auto.for_network(19_999) == 1
    assert auto.for_network(20_000) == 4
    assert ThreadPolicy(threads=None, cores=1).for_network(10**6) == 1  # a sweep job: one core
    assert ThreadPolicy(threads=3, cores=1).for_network(10) == 3  # a number is used as given
    assert auto.describe() == "auto (4 cores, from 20000 neurons)"


def test_each_kernel_is_compiled_once(results: dict) -> None:
    """1, 2 and 3 threads, every case: one compiled signature per kernel (no silent second one)."""
    signatures = results["signatures"]
    # the mixed_models case: its kernels, built for Izhikevich + LIF on first use, once for every count
    assert signatures["run"] == 1 and signatures["run[izhikevich+lif]"] == 1
    assert signatures["threaded_run"] == 1 and signatures["threaded_run[izhikevich+lif]"] == 1
    assert signatures["threaded_apply_stdp"] == 1
    assert all(count <= 1 for count in signatures.values()), signatures


def test_the_shipped_auto_keeps_the_papers_cerebellum_on_one_thread() -> None:
    """configs/config.yaml's engine: the 1200-neuron cerebellum (slower on 2 threads: 1.34×, measured)
    runs on 1 thread; a 10 000-neuron one on every core the run may use."""
    from hydra import compose, initialize_config_dir
    from omegaconf import OmegaConf

    from cerebellum_lab.config.schema import register_schemas
    from cerebellum_lab.config.validate import thread_policy
    from cerebellum_lab.paths import CONFIG_DIR

    register_schemas()
    with initialize_config_dir(str(CONFIG_DIR), version_base="1.3"):
        engine = OmegaConf.to_container(compose("config", ["engine.cores=2"]).engine)
    policy = thread_policy(engine) if available_threads() >= 2 else None
    if policy is not None:
        assert policy.for_network(1200) == 1 and policy.for_network(10_000) == 2
    assert engine["threads"] == "auto" and 1200 < engine["auto_min_neurons"] <= 10_000
