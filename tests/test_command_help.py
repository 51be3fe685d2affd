"""Every command's ``--help``: exit 0, its own name first, no reStructuredText literals from docstrings."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

COMMANDS = ["cerebellum-lab", "cerebellum-lab-network", "cerebellum-lab-paper", "cerebellum-lab-report",
            "cerebellum-lab-grade-dm", "cerebellum-lab-aggregate", "cerebellum-lab-replay", "cerebellum-lab-export"]


@pytest.mark.parametrize("command", COMMANDS)
def test_help_is_plain_text_under_the_commands_name(command: str, tmp_path: Path) -> None:
    p = subprocess.run([str(Path(sys.executable).parent / command), "--help"], cwd=tmp_path, capture_output=True,
                       text=True, timeout=120)
    assert p.returncode == 0, p.stderr
    assert command in p.stdout.splitlines()[0]
    assert "``" not in p.stdout and "powered by Hydra" not in p.stdout
    assert not list(tmp_path.iterdir())  # help writes nothing


def test_the_commands_are_the_installed_scripts() -> None:
    """COMMANDS is every console script the package installs (a new command gets --help and --version tests)."""
    import tomllib

    scripts = tomllib.loads((Path(__file__).parents[1] / "pyproject.toml").read_text())["project"]["scripts"]
    assert sorted(scripts) == sorted(COMMANDS)


@pytest.mark.parametrize("command", COMMANDS)
def test_version_names_the_package_version_and_commit(command: str, tmp_path: Path) -> None:
    """``--version`` prints the installed package's version and the checkout's commit (Hydra's own would print
    "Hydra 1.3.8"), exit 0, and writes nothing."""
    import importlib.metadata

    p = subprocess.run([str(Path(sys.executable).parent / command), "--version"], cwd=tmp_path, capture_output=True,
                       text=True, timeout=120)
    assert p.returncode == 0, p.stderr
    line = p.stdout.strip()
    version = importlib.metadata.version("cerebellum-lab")
    assert len(p.stdout.splitlines()) == 1 and line.startswith(f"{command} {version} (")
    head = subprocess.run(["git", "-C", str(Path(__file__).parents[1]), "rev-parse", "HEAD"], capture_output=True,
                          text=True)
    if head.returncode == 0:  # a checkout (CI's is one); from an unpacked sdist there is no commit to name
        assert f"commit {head.stdout.strip()[:12]}" in line
    assert "Hydra" not in line and not list(tmp_path.iterdir())
