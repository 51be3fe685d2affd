"""Shared test helpers: where the repository and the shared reference material are."""

from __future__ import annotations

from pathlib import Path

import pytest

REPO_ROOT = Path(__file__).resolve().parents[1]
SHARED = REPO_ROOT.parent / "shared"
NEMO_CASES = SHARED / "reference" / "nemo"


@pytest.fixture
def nemo_case_dir() -> Path:
    if not NEMO_CASES.is_dir():
        pytest.skip(f"NeMo reference cases not found at {NEMO_CASES}")
    return NEMO_CASES
