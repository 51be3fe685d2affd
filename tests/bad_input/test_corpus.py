"""The bad-input corpus (cases.yaml): each case refused in one line, exit 2, nothing on disk changed.

Every case runs its console script's entry point in a process of its own, in a fresh empty folder (its
working directory), after the files it needs are made there. The folder's contents — every path and
every file's SHA-256 — are taken before and after: a refusal must not write, change or remove anything,
nor leave a run folder. The cases run once per session, a few processes at a time, each forked from one
process that imported the entry points once (``forked_commands.py``: the imports cost more than a
refusal); each test checks one.
"""

from __future__ import annotations

import hashlib
import json
import os
import shutil
import subprocess
import sys
from dataclasses import dataclass
from pathlib import Path

import pytest
import yaml

from tests.bad_input.makers import MAKERS
from tests.conftest import REPO_ROOT

CASES = yaml.safe_load((Path(__file__).with_name("cases.yaml")).read_text(encoding="utf-8"))
#: Memory a refusal may take: a regression that starts allocating fails the case, not the machine.
MEMORY_LIMIT_BYTES = 6 * 2**30


@dataclass
class Outcome:
    returncode: int
    stdout: str
    stderr: str
    before: dict[str, str]
    after: dict[str, str]
    key: str


def _tree(folder: Path) -> dict[str, str]:
    """Every path under ``folder`` → the SHA-256 of its bytes ('dir' for a folder; a FIFO or another special
    file by its kind and change time, since reading it would block)."""
    listing = {}
    for path in sorted(folder.rglob("*")):
        name = str(path.relative_to(folder))
        if path.is_dir():
            listing[name] = "dir"
        elif path.is_file():
            listing[name] = hashlib.sha256(path.read_bytes()).hexdigest()
        else:
            listing[name] = f"special {path.lstat().st_mode:o} {path.lstat().st_ctime_ns}"
    return listing


def _prepare_case(case: dict, root: Path) -> dict:
    """Make the case's folder and files; the job ``forked_commands`` runs, with the tree taken before."""
    folder = root / case["id"]
    folder.mkdir()
    made = {name: MAKERS[maker](folder) for name, maker in (case.get("make") or {}).items()}

    def fill(text: str) -> str:
        for name, path in made.items():
            text = text.replace("{" + name + "}", str(path.relative_to(folder)))
        return text

    logs = root / "_logs"
    return {"id": case["id"], "prog": case["prog"], "args": [fill(str(a)) for a in case["args"]],
            "cwd": str(folder), "stdout": str(logs / f"{case['id']}.out"), "stderr": str(logs / f"{case['id']}.err"),
            "memory_limit_bytes": MEMORY_LIMIT_BYTES, "timeout_s": 300,
            "env": {"HYDRA_FULL_ERROR": "1", "PYTHONWARNINGS": "ignore"},
            "before": _tree(folder), "key": fill(str(case["key"]))}


@pytest.fixture(scope="session")
def outcomes(tmp_path_factory) -> dict[str, Outcome]:
    root = tmp_path_factory.mktemp("bad_input")
    (root / "_logs").mkdir()
    # checkpoints are made here once, before the cases run (the makers cache the DM's arrays)
    MAKERS["dm_checkpoint"](tmp_path_factory.mktemp("warm"))
    jobs = [_prepare_case(case, root) for case in CASES]
    spec_file = root / "_logs" / "jobs.json"
    spec_file.write_text(json.dumps({"jobs": jobs, "workers": max(2, min(4, (os.cpu_count() or 2) + 1))}),
                         encoding="utf-8")
    env = {**os.environ, "NUMBA_NUM_THREADS": "1", "PYTHONWARNINGS": "ignore"}
    env.pop("PYTEST_CURRENT_TEST", None)
    done = subprocess.run([sys.executable, "-m", "tests.bad_input.forked_commands", str(spec_file)], cwd=REPO_ROOT,
                          env=env, capture_output=True, text=True, timeout=3600)
    assert done.returncode == 0, done.stderr[-3000:]
    results = {}
    for job in json.loads(spec_file.read_text(encoding="utf-8"))["jobs"]:
        results[job["id"]] = Outcome(job["returncode"], Path(job["stdout"]).read_text(encoding="utf-8"),
                                     Path(job["stderr"]).read_text(encoding="utf-8"), job["before"],
                                     _tree(Path(job["cwd"])), job["key"])
    shutil.rmtree(root, ignore_errors=True)
    return results


def test_the_corpus_covers_every_category_with_at_least_100_cases():
    ids = [case["id"] for case in CASES]
    assert len(ids) >= 100 and len(set(ids)) == len(ids)
    programs = {case["prog"] for case in CASES}
    assert programs == {"cerebellum-lab", "cerebellum-lab-network", "cerebellum-lab-paper", "cerebellum-lab-grade-dm",
                        "cerebellum-lab-report", "cerebellum-lab-replay", "cerebellum-lab-aggregate",
                        "cerebellum-lab-export"}
    for maker in {m for case in CASES for m in (case.get("make") or {}).values()}:
        assert maker in MAKERS, maker


@pytest.mark.parametrize("case", CASES, ids=[case["id"] for case in CASES])
def test_refused_in_one_line_and_nothing_changes(case, outcomes):
    outcome = outcomes[case["id"]]
    lines = [line for line in outcome.stderr.splitlines() if line.strip()]
    assert outcome.returncode == 2, f"exit {outcome.returncode}\n{outcome.stderr[-3000:]}"
    assert "Traceback" not in outcome.stderr
    assert len(lines) == 1, outcome.stderr
    assert lines[0].startswith(f"{case['prog']}: error: "), lines[0]
    assert outcome.key in lines[0], f"{outcome.key!r} not named in: {lines[0]}"
    assert outcome.after == outcome.before, "files changed on disk: " + str(
        sorted(set(outcome.after.items()) ^ set(outcome.before.items())))
