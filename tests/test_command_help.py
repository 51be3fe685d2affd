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
