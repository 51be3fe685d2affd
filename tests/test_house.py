"""The house rules: no import cycle (between modules, nor between packages, not even through the imports only a
type checker reads), no function over 80 lines outside the run kernels, and the core packages (network, robot,
control) importable and usable without Hydra or OmegaConf."""

from __future__ import annotations

import ast
import subprocess
import sys
from pathlib import Path

PACKAGE = Path(__file__).resolve().parents[1] / "cerebellum_lab"
CORE = ("network", "robot", "control")


def _modules() -> dict[str, Path]:
    out = {}
    for path in PACKAGE.rglob("*.py"):
        parts = path.relative_to(PACKAGE.parent).with_suffix("").parts
        out[".".join(parts[:-1] if parts[-1] == "__init__" else parts)] = path
    return out


def _imports(name: str, path: Path, modules: dict[str, Path] | None = None, typing_too: bool = False) -> set[str]:
    """Every module ``path`` imports, inside functions too; those under ``if TYPE_CHECKING:`` with ``typing_too``."""
    tree = ast.parse(path.read_text(encoding="utf-8"))
    skip = set() if typing_too else {
        id(n) for node in ast.walk(tree) if isinstance(node, ast.If) and "TYPE_CHECKING" in ast.unparse(node.test)
        for b in node.body for n in ast.walk(b)}
    base = name if path.name == "__init__.py" else name.rpartition(".")[0]
    found = set()
    for node in ast.walk(tree):
        if id(node) in skip:
            continue
        if isinstance(node, ast.Import):
            found |= {a.name for a in node.names}
        elif isinstance(node, ast.ImportFrom):
            module = node.module or ""
            if node.level:
                parts = base.split(".")[: len(base.split(".")) - (node.level - 1)]
                module = ".".join(parts + ([module] if module else []))
            submodules = {f"{module}.{a.name}" for a in node.names}
            known = modules or {}
            found |= {m for m in submodules if m in known}
            if not all(m in known for m in submodules):  # a name defined in the module itself
                found.add(module)
    return found


def _graph(level: str, typing_too: bool = False) -> dict[str, set[str]]:
    modules = _modules()

    def node(module: str) -> str:
        parts = module.split(".")
        return ".".join(parts[:2]) if level == "package" else module

    graph: dict[str, set[str]] = {}
    for name, path in modules.items():
        targets = {node(m) for m in _imports(name, path, modules, typing_too) if m in modules}
        graph.setdefault(node(name), set()).update(t for t in targets if t != node(name))
    return graph


def _cycles(graph: dict[str, set[str]]) -> list[list[str]]:
    cycles, state, stack = [], {}, []

    def visit(v: str) -> None:
        state[v] = "open"
        stack.append(v)
        for w in sorted(graph.get(v, ())):
            if state.get(w) == "open":
                cycles.append(stack[stack.index(w):] + [w])
            elif w not in state:
                visit(w)
        stack.pop()
        state[v] = "done"

    for v in sorted(graph):
        if v not in state:
            visit(v)
    return cycles


def test_no_module_imports_itself_through_others():
    assert _cycles(_graph("module")) == []


def test_no_circle_even_through_the_imports_only_a_type_checker_reads():
    """A circle under ``if TYPE_CHECKING:`` is still two modules that need each other to be understood."""
    assert _cycles(_graph("module", typing_too=True)) == []


#: The run kernel: one loop, the steps of a network step in order, which a split would hide.
KERNELS = ("network/kernels.py",)


def test_no_function_is_longer_than_80_lines_outside_the_kernels():
    long = []
    for path in PACKAGE.rglob("*.py"):
        if str(path.relative_to(PACKAGE)) in KERNELS:
            continue
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
            if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)) and node.end_lineno - node.lineno >= 80:
                long.append(f"{path.relative_to(PACKAGE)}:{node.name} ({node.end_lineno - node.lineno + 1} lines)")
    assert long == []


def test_only_the_apps_import_the_command_line_and_nothing_imports_hydras_private_modules():
    """Every command is an app (``cerebellum_lab/apps``); nothing below them imports the apps or ``guards``
    (one-line refusals, argument parsing, the preflight), and no module imports ``hydra._internal``."""
    import tomllib

    modules = _modules()
    # __main__: ``python -m cerebellum_lab``, the main command's second entry point
    below = {name: path for name, path in modules.items()
             if not name.startswith(("cerebellum_lab.apps", "cerebellum_lab.guards", "cerebellum_lab.__main__"))}
    climbing = {name: sorted(m for m in _imports(name, path, modules, typing_too=True)
                             if m.startswith(("cerebellum_lab.apps", "cerebellum_lab.guards")))
                for name, path in below.items()}
    assert {name: found for name, found in climbing.items() if found} == {}
    private = [name for name, path in modules.items() if "hydra._internal" in path.read_text(encoding="utf-8")]
    assert private == []
    scripts = tomllib.loads((PACKAGE.parent / "pyproject.toml").read_text())["project"]["scripts"]
    assert len(scripts) == 8 and all(target.startswith("cerebellum_lab.apps.") for target in scripts.values())


def test_no_top_level_module_holds_a_job_or_a_command():
    """The package's top level holds only the small shared pieces; jobs are in ``jobs``, commands in ``apps``."""
    top = sorted(p.stem for p in PACKAGE.glob("*.py"))
    assert top == ["__init__", "__main__", "console", "errors", "mappings", "paths", "plugins", "rng",
                   "task_measures", "typed_config"]


def test_no_package_imports_itself_through_others():
    graph = _graph("package")
    assert "cerebellum_lab.storage" in graph and "cerebellum_lab.jobs" in graph
    assert _cycles(graph) == []


def test_the_core_packages_name_neither_hydra_nor_omegaconf():
    for name, path in _modules().items():
        if name.split(".")[1:2] and name.split(".")[1] in CORE:
            named = {m.split(".")[0] for m in _imports(name, path)}
            assert not named & {"hydra", "omegaconf"}, name


BLOCKED = r"""
import importlib.abc, sys
class Block(importlib.abc.MetaPathFinder):
    def find_spec(self, name, path=None, target=None):
        if name.split(".")[0] in ("hydra", "omegaconf"):
            raise ImportError(f"{name} is blocked: the core must not need it")
sys.meta_path.insert(0, Block())
import pkgutil, importlib
import cerebellum_lab.network, cerebellum_lab.robot, cerebellum_lab.control
for package in (cerebellum_lab.network, cerebellum_lab.robot, cerebellum_lab.control):
    for info in pkgutil.walk_packages(package.__path__, package.__name__ + "."):
        importlib.import_module(info.name)
import numpy as np
from cerebellum_lab.network.loading import load_network_spec
from cerebellum_lab.network.compiler import compile_network
from cerebellum_lab.network.engine import Simulation
network = compile_network(load_network_spec("cerebellum", ["populations.GC.assembly_size=50"]), 0)
spikes = Simulation.from_network(network).run(80, np.full((80, network.n_neurons), np.nan, np.float32))
from cerebellum_lab.robot import PlanarUR3
assert not any(m.split(".")[0] in ("hydra", "omegaconf") for m in sys.modules)
print("ok", network.n_neurons, int(spikes.counts.sum()) >= 0)
"""


def test_the_core_imports_and_runs_with_hydra_and_omegaconf_blocked():
    done = subprocess.run([sys.executable, "-c", BLOCKED], capture_output=True, text=True, timeout=300,
                          cwd=PACKAGE.parent)
    assert done.returncode == 0, done.stderr[-3000:]
    assert done.stdout.startswith("ok ")
