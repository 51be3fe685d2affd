"""Shared test helpers: where the repository and the shared reference material are."""

from __future__ import annotations

from pathlib import Path

import pytest

REPO_ROOT = Path(__file__).resolve().parents[1]
#: The two cases made by NeMo itself (from shared/reference/nemo/, copied so that a plain clone checks
#: exactness): the networks, their stimuli and NeMo's own spikes, final state and weights.
NEMO_CASES = Path(__file__).resolve().parent / "data" / "nemo"


@pytest.fixture
def nemo_case_dir() -> Path:
    return NEMO_CASES
