"""A third-party package, made in a temporary folder and put on the path as an installed distribution (its
``.dist-info`` with ``entry_points.txt``), adds one of each kind through the entry point groups, with no file
of this repository touched: a controller, a task, a neuron dynamics, a neuron model, a connector and a
plasticity rule. Its YAML files are in a user's config folder (``--config-dir``). The commands run in fresh
processes, so that nothing but the entry points tells the registries about the package."""

from __future__ import annotations

import json
import os
import subprocess
import sys
import textwrap
from pathlib import Path

import numpy as np

PACKAGE = '''\
"""cl_demo_plugin: one of each kind of plugin, for cerebellum_lab's entry point groups."""

from dataclasses import dataclass
from typing import Any, ClassVar

import numpy as np
from omegaconf import MISSING

from cerebellum_lab.closed_loop.plan import Goal, TaskPlan
from cerebellum_lab.closed_loop.task_registry import ReachingTask
from cerebellum_lab.config.schema import TaskConfig
from cerebellum_lab.config.validate import check_in_workspace, check_pair
from cerebellum_lab.control.base import Command, Controller
from cerebellum_lab.network.connector_registry import Connector, sorted_pairs
from cerebellum_lab.network.neuron_models import NeuronModel
from cerebellum_lab.network.plasticity import PlasticityRule


class Still(Controller):
    """Commands nothing: the arm stays where it starts."""

    name = "demo_still"

    def step(self, obs):
        return Command(np.zeros(len(obs.theta)), {"demo": 1.0})


def make_still(cfg, ctx):
    return Still()


@dataclass
class PointTaskConfig(TaskConfig):
    target: list = MISSING


class PointTask(ReachingTask):
    """One reach, to ``task.target``."""

    name = "demo_point"
    schema = PointTaskConfig

    def validate(self, t):
        check_pair(t["target"], "task.target")

    def goal_count(self, t):
        return "task.target", 1.0

    def plan(self, t, robot, seed, margin):
        start = np.array([0.30, 0.18])
        target = np.asarray(list(t["target"]), float)
        check_in_workspace(robot, target, margin, "task.target", list(target), "the target")
        return TaskPlan("demo_point", start, [Goal(target, t["tolerance"], t["timeout_s"], label="point")])


@dataclass(frozen=True, kw_only=True)
class Ring(Connector):
    """pre i → post (i + shift) mod n, for populations of one size."""

    shift: int

    def build(self, ends, rng):
        pre = np.arange(ends.pre.size)
        return sorted_pairs(pre, (pre + self.shift) % ends.post.size)

    def count(self, ends):
        return ends.pre.size


@dataclass(frozen=True, kw_only=True)
class Counter(NeuronModel):
    """A perfect integrator with a threshold (its dynamics: cl_demo_plugin.dynamics)."""

    v_threshold: float
    v_reset: float

    dynamics: ClassVar[str] = "demo_integrator"
    takes_u0: ClassVar[bool] = False

    def kernel_parameters(self):
        return (self.v_threshold, self.v_reset)

    def initial_u(self, v0):
        return 0.0


@dataclass(frozen=True, kw_only=True)
class Hebb(PlasticityRule):
    """Δw = rate·exp(−|Δt|/tau): potentiation for any pairing, nearer is more."""

    rate: float
    tau: float

    def change(self, dt):
        return self.rate * np.exp(-np.abs(np.asarray(dt, np.float64)) / self.tau)
'''

DYNAMICS = '''\
"""The demo's dynamics: registered on import (entry point group cerebellum_lab.neuron_dynamics)."""

import numba
import numpy as np

from cerebellum_lab.network.dynamics import input_current, register_dynamics

_ONE = np.uint64(1)
_ZERO = np.uint64(0)


@numba.njit(nogil=True, inline="always")
def update(kind, params, lo, hi, bias, v, u, hist, current, fired, isum, xs, fs):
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
        hist[i] = (hist[i] << _ONE) | (_ONE if fi else _ZERO)
        v[i] = params[1, i] if fi else vn
        count += 1 if fi else 0
    return count


register_dynamics("demo_integrator", update, 2)
'''

ENTRY_POINTS = '''\
[cerebellum_lab.controllers]
demo_still = cl_demo_plugin:make_still

[cerebellum_lab.tasks]
demo_point = cl_demo_plugin:PointTask

[cerebellum_lab.connectors]
demo_ring = cl_demo_plugin:Ring

[cerebellum_lab.neuron_dynamics]
demo_integrator = cl_demo_plugin.dynamics

[cerebellum_lab.neuron_models]
demo_counter = cl_demo_plugin:Counter

[cerebellum_lab.plasticity_rules]
demo_hebb = cl_demo_plugin:Hebb
'''

CONTROLLER_YAML = "name: demo_still\n"
TASK_YAML = """\
defaults:
  - /schema/task/demo_point@_here_
  - _self_

name: demo_point
target: [0.32, 0.20]
speed: 0.02
tolerance: 0.001
timeout_s: 2.0
"""
NETWORK_YAML = """\
defaults:
  - /schema/network@_here_
  - _self_

name: demo_net
dimensions: {}
populations:
  Q: {neuron: {model: demo_counter, v_threshold: 1.0, v_reset: 0.0}, assembly_size: 10, v0: 0.0, bias: 0.25}
  I: {neuron: {a: 0.02, b: 0.2, c: -65.0, d: 8.0}, assembly_size: 10, v0: -65.0, bias: 0.0}
projections:
  Q_I: {pre: Q, post: I, connector: {type: demo_ring, shift: 3}, weight: 40.0, weight_profile: constant, delay: 1,
        plasticity: hebbian}
plasticity:
  hebbian: {rule: demo_hebb, rate: 0.01, tau: 5.0, pre_window: 10, post_window: 10, w_min_exc: 0.0,
            w_max_exc: 100.0, w_min_inh: 0.0, w_max_inh: -100.0}
"""


def _install(tmp_path: Path) -> tuple[Path, Path]:
    """The package and its distribution metadata in ``site``, its YAML in ``configs``."""
    site, configs = tmp_path / "site", tmp_path / "configs"
    (site / "cl_demo_plugin").mkdir(parents=True)
    (site / "cl_demo_plugin" / "__init__.py").write_text(PACKAGE)
    (site / "cl_demo_plugin" / "dynamics.py").write_text(DYNAMICS)
    info = site / "cl_demo_plugin-0.1.dist-info"
    info.mkdir()
    (info / "METADATA").write_text("Metadata-Version: 2.1\nName: cl-demo-plugin\nVersion: 0.1\n")
    (info / "entry_points.txt").write_text(ENTRY_POINTS)
    for group, name, text in (("controller", "demo_still", CONTROLLER_YAML), ("task", "demo_point", TASK_YAML),
                              ("network", "demo_net", NETWORK_YAML)):
        (configs / group).mkdir(parents=True, exist_ok=True)
        (configs / group / f"{name}.yaml").write_text(text)
    return site, configs


def _run(args: list[str], site: Path, cwd: Path) -> subprocess.CompletedProcess:
    env = {**os.environ, "PYTHONPATH": os.pathsep.join([str(site), os.environ.get("PYTHONPATH", "")])}
    return subprocess.run([sys.executable, "-c", *args], cwd=cwd, env=env, capture_output=True, text=True,
                          timeout=300)


def test_a_package_adds_every_kind_of_plugin_through_entry_points(tmp_path):
    site, configs = _install(tmp_path)
    script = textwrap.dedent(f"""
        import json, sys
        from pathlib import Path
        from cerebellum_lab.apps.main import main
        from cerebellum_lab.apps.network import main as network_main
        from cerebellum_lab.control.base import available_controllers
        from cerebellum_lab.closed_loop.task_registry import available_tasks
        from cerebellum_lab.network.connector_registry import CONNECTORS
        from cerebellum_lab.network.neuron_models import NEURON_MODELS
        from cerebellum_lab.network.plasticity import PLASTICITY_RULES
        from cerebellum_lab.network.dynamics import dynamics_names
        found = {{"controller": "demo_still" in available_controllers(), "task": "demo_point" in available_tasks(),
                 "connector": "demo_ring" in CONNECTORS.names(),
                 "model": "demo_counter" in NEURON_MODELS.names(), "dynamics": "demo_integrator" in dynamics_names(),
                 "rule": "demo_hebb" in PLASTICITY_RULES.names(),
                 "provider": CONNECTORS.provider("demo_ring").describe()}}
        print(json.dumps(found))
        sys.argv = ["cerebellum-lab", "--config-dir", "{configs}", "task=demo_point", "controller=demo_still",
                    "hydra.run.dir=run", "progress=false", "figures=false"]
        try:
            main()
        except SystemExit as stop:
            assert not stop.code, stop.code
        sys.argv = ["cerebellum-lab-network", "--config-dir", "{configs}", "network=demo_net", "iterations=3",
                    "learn=true", "progress=false", "~stimulus.gaussian.MF", "~stimulus.forced_rate.IO",
                    "hydra.run.dir=net"]
        try:
            network_main()
        except SystemExit as stop:
            assert not stop.code, stop.code
    """)
    done = _run([script], site, tmp_path)
    assert done.returncode == 0, done.stderr[-3000:]
    found = json.loads(done.stdout.splitlines()[0])
    assert all(found[k] for k in ("controller", "task", "connector", "model", "dynamics", "rule")), found
    assert "cl-demo-plugin 0.1, entry point cerebellum_lab.connectors:demo_ring" in found["provider"]
    # the run: the plugin's controller held the arm on the plugin's task (one reach, timed out at its start)
    summary = json.loads((tmp_path / "run" / "summary.json").read_text())
    assert summary["task"] == "demo_point" and summary["controller"] == "demo_still"
    assert len(summary["reaches"]) == 1 and not summary["reaches"][0]["reached"]
    # the network: the plugin's integrators fire at their analytic rate (bias 0.25, threshold 1: a spike every
    # 4 steps, 250 Hz), drive the Izhikevich cells through the ring, and the plugin's rule changed the weights
    network = json.loads((tmp_path / "net" / "summary.json").read_text())
    assert network["rates_hz"]["Q"] == 250.0
    assert network["rates_hz"]["I"] > 0
    assert network["network"]["plastic_synapses"] == 10
    assert network["weights"]["Q_I"]["mean"] > 40.0  # the Hebbian rule only potentiates
    spikes = np.load(tmp_path / "net" / "spikes.npz", allow_pickle=False)
    assert spikes["neurons"].size > 0
