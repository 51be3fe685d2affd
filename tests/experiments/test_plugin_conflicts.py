"""Two providers of one name (a task, a controller, a connector): one line naming the name and both
providers, exit 2, never a traceback (cerebellum_lab/plugins.py).

The installed packages are faked: ``importlib.metadata.entry_points`` is replaced by one that returns
entry points of a distribution "other-pkg 1.2", as an installed package that declares them would.
"""

from __future__ import annotations

import importlib.metadata
import sys
from dataclasses import dataclass

import pytest

from cerebellum_lab.closed_loop import task_registry
from cerebellum_lab.closed_loop.task_registry import ReachingTask
from cerebellum_lab.control import base
from cerebellum_lab.network import connector_registry, neuron_models
from cerebellum_lab.network.connector_registry import Connector, register_connector
from cerebellum_lab.plugins import PluginConflictError
from tests.registries import isolate


class FakeDistribution:
    name = "other-pkg"
    version = "1.2"


class FakeEntryPoint:
    """An entry point of the distribution other-pkg 1.2; ``load`` returns (or runs) ``target``."""

    dist = FakeDistribution()

    def __init__(self, group: str, name: str, target):
        self.group, self.name, self.target = group, name, target

    def load(self):
        return self.target() if getattr(self.target, "_runs_on_import", False) else self.target


def _installed(monkeypatch: pytest.MonkeyPatch, *entries: FakeEntryPoint) -> None:
    """Make ``entries`` the installed entry points; the registries are copies, restored afterwards."""
    monkeypatch.setattr(importlib.metadata, "entry_points",
                        lambda group: [e for e in entries if e.group == group])
    isolate(monkeypatch, base.CONTROLLERS, task_registry.TASKS, connector_registry.CONNECTORS,
            neuron_models.NEURON_MODELS, reload=True)


def other_jacobian(cfg, ctx):  # a package's controller that claims the shipped name "jacobian"
    raise AssertionError("never built")


def test_a_controller_name_taken_by_the_package_names_both_providers(monkeypatch):
    _installed(monkeypatch, FakeEntryPoint(base.ENTRY_POINT_GROUP, "jacobian", other_jacobian))
    with pytest.raises(PluginConflictError) as refused:
        base.load_plugins()
    line = str(refused.value)
    assert "\n" not in line and line.startswith("controller 'jacobian' is already registered, by "
                                                "cerebellum_lab.control.classical (cerebellum-lab ")
    assert (f"; {__name__} (other-pkg 1.2, entry point cerebellum_lab.controllers:jacobian) registers it too"
            in line)
    with pytest.raises(PluginConflictError):  # not cached as loaded: the CLI's own call meets it again
        base.load_plugins()


def test_two_packages_with_one_task_name_are_named_both(monkeypatch):
    @dataclass
    class ProbeConfig:
        name: str = "conflict_probe"

    class First(ReachingTask):
        name = "conflict_probe"
        schema = ProbeConfig

        def goal_count(self, t):
            return "task.n", 1.0

        def plan(self, t, robot, seed, margin):
            raise AssertionError("never planned")

    class Second(First):
        pass

    first = FakeEntryPoint(task_registry.ENTRY_POINT_GROUP, "conflict_probe", First)
    second = FakeEntryPoint(task_registry.ENTRY_POINT_GROUP, "conflict_probe_too", Second)
    second.dist = type("Dist", (), {"name": "third-pkg", "version": "0.3"})()
    _installed(monkeypatch, first, second)
    with pytest.raises(PluginConflictError) as refused:
        task_registry.available_tasks()
    line = str(refused.value)
    assert line.startswith(f"task 'conflict_probe' is already registered, by {__name__} (other-pkg 1.2, entry "
                           "point cerebellum_lab.tasks:conflict_probe); ")
    assert f"{__name__} (third-pkg 0.3, entry point cerebellum_lab.tasks:conflict_probe_too) registers it" in line


def test_a_plugin_module_that_registers_a_shipped_connector_name_is_refused_on_import(monkeypatch):
    """A connector registers when its module is imported, here through a task entry point."""

    def plugin_module():  # what importing the plugin's module does
        @register_connector("Rand")
        @dataclass(frozen=True, kw_only=True)
        class MyRand(Connector):
            n: int = 1

    plugin_module._runs_on_import = True
    _installed(monkeypatch, FakeEntryPoint(task_registry.ENTRY_POINT_GROUP, "with_a_connector", plugin_module))
    with pytest.raises(PluginConflictError) as refused:
        task_registry.load_task_plugins()
    line = str(refused.value)
    assert line.startswith("connector 'Rand' is already registered, by cerebellum_lab.network.connectors "
                           "(cerebellum-lab ")
    assert "(other-pkg 1.2, entry point cerebellum_lab.tasks:with_a_connector) registers it too" in line
    assert connector_registry.connector_class("Rand").__module__ == "cerebellum_lab.network.connectors"


def test_a_plugin_module_that_registers_a_shipped_neuron_model_name_is_refused_on_import(monkeypatch):
    def plugin_module():
        @neuron_models.register_neuron_model("lif")
        @dataclass(frozen=True, kw_only=True)
        class MyLif(neuron_models.NeuronModel):
            tau: float = 5.0

    plugin_module._runs_on_import = True
    _installed(monkeypatch, FakeEntryPoint(task_registry.ENTRY_POINT_GROUP, "with_a_neuron", plugin_module))
    with pytest.raises(PluginConflictError) as refused:
        task_registry.load_task_plugins()
    line = str(refused.value)
    assert "\n" not in line and line.startswith("neuron model 'lif' is already registered, by "
                                                "cerebellum_lab.network.neuron_models (cerebellum-lab ")
    assert "(other-pkg 1.2, entry point cerebellum_lab.tasks:with_a_neuron) registers it too" in line
    assert neuron_models.neuron_model_class("lif").__module__ == "cerebellum_lab.network.neuron_models"


def test_the_command_prints_one_line_and_exits_2(monkeypatch, capsys, tmp_path):
    import cerebellum_lab.apps.main as cli

    _installed(monkeypatch, FakeEntryPoint(base.ENTRY_POINT_GROUP, "jacobian", other_jacobian))
    monkeypatch.chdir(tmp_path)
    monkeypatch.setattr(sys, "argv", ["cerebellum-lab", "task=radial", "controller=jacobian"])
    with pytest.raises(SystemExit) as stop:
        cli.main()
    assert stop.value.code == 2
    err = [line for line in capsys.readouterr().err.splitlines() if line.strip()]
    assert len(err) == 1 and err[0].startswith("cerebellum-lab: error: controller 'jacobian' is already registered")
    assert "other-pkg 1.2" in err[0] and "cerebellum_lab.control.classical" in err[0]
    assert list(tmp_path.iterdir()) == []  # nothing written


def test_a_connector_of_a_package_that_takes_a_shipped_name_is_one_line_from_the_command(monkeypatch, capsys,
                                                                                      tmp_path):
    """The connectors' entry point group is read inside the command's guard (the schema holds their parameters)."""
    import cerebellum_lab.apps.main as app

    @dataclass(frozen=True, kw_only=True)
    class OtherRand(Connector):
        n: int = 1

    OtherRand.name = ""  # not registered: the entry point's name is its name
    _installed(monkeypatch, FakeEntryPoint(connector_registry.ENTRY_POINT_GROUP, "Rand", OtherRand))
    monkeypatch.chdir(tmp_path)
    monkeypatch.setattr(sys, "argv", ["cerebellum-lab", "task=radial", "controller=jacobian"])
    with pytest.raises(SystemExit) as stop:
        app.main()
    assert stop.value.code == 2
    err = [line for line in capsys.readouterr().err.splitlines() if line.strip()]
    assert len(err) == 1 and err[0].startswith("cerebellum-lab: error: connector 'Rand' is already registered")
    assert "other-pkg 1.2, entry point cerebellum_lab.connectors:Rand" in err[0]
    assert list(tmp_path.iterdir()) == []


def test_an_entry_naming_the_factory_its_module_registers_keeps_the_modules_preparer(monkeypatch):
    """A package's module registers ``pkg_dm`` with a preparer on import and its entry point names the factory:
    the registration stands (no conflict with itself, the preparer kept)."""
    def factory(cfg, ctx):
        raise AssertionError("never built")

    def preparer(cfg, ctx, progress):
        return "prepared"

    def plugin_module():  # importing the entry's module registers the controller, then the entry names it
        base.register_controller("pkg_dm", factory, prepare=preparer)
        return factory

    plugin_module._runs_on_import = True
    _installed(monkeypatch, FakeEntryPoint(base.ENTRY_POINT_GROUP, "pkg_dm", plugin_module))
    assert base.needs_preparation({"name": "pkg_dm"})
    assert base.prepare_controller({"name": "pkg_dm"}, None) == "prepared"


def test_a_subclass_of_a_shipped_rule_from_an_entry_point_takes_the_entrys_name(monkeypatch):
    """A class inherits its registered parent's ``name``; the registry reads the class's own, else the entry's."""
    from cerebellum_lab.network import plasticity

    @dataclass(frozen=True, kw_only=True)
    class Stronger(plasticity.AntisymmetricSTDP):
        pass

    _installed(monkeypatch, FakeEntryPoint(plasticity.ENTRY_POINT_GROUP, "stronger", Stronger))
    isolate(monkeypatch, plasticity.PLASTICITY_RULES, reload=True)
    assert plasticity.PLASTICITY_RULES.get("stronger") is Stronger
    assert plasticity.PLASTICITY_RULES.get("antisymmetric") is plasticity.AntisymmetricSTDP
