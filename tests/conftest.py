"""Shared test helpers: where the repository and the shared reference material are."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

REPO_ROOT = Path(__file__).resolve().parents[1]
#: The two cases made by NeMo itself (from shared/reference/nemo/, copied so that a plain clone checks
#: exactness): the networks, their stimuli and NeMo's own spikes, final state and weights.
NEMO_CASES = Path(__file__).resolve().parent / "data" / "nemo"


@pytest.fixture
def nemo_case_dir() -> Path:
    return NEMO_CASES


@pytest.fixture(scope="session", autouse=True)
def every_summary_written_follows_the_schema(tmp_path_factory: pytest.TempPathFactory):
    """After the session: every summary.json any test's run wrote validates against summary.schema.json.

    The runs of the whole suite (every job kind, task, phase and lesion the tests make) are the sample,
    so a field added without its schema, or a type that changed, fails here."""
    yield
    from cerebellum_lab.storage.summary_schema import summary_problems

    root = tmp_path_factory.getbasetemp()
    bad = {}
    for path in sorted(root.rglob("summary.json")):
        try:
            summary = json.loads(path.read_text(encoding="utf-8"))
        except (OSError, ValueError):
            continue  # a test's deliberately broken file (the bad-input corpus)
        if not isinstance(summary, dict) or "provenance" not in summary:
            continue  # hand-made fixtures of readers, not written by a run
        problems = summary_problems(summary)
        if problems:
            bad[str(path.relative_to(root))] = problems[:3]
    assert not bad, f"summaries that break summary.schema.json: {json.dumps(bad, indent=1)[:4000]}"
