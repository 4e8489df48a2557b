"""Shared test fixtures: where the team's reference data lives."""

from __future__ import annotations

from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]
REFERENCE = REPO.parent / "shared" / "reference"


@pytest.fixture(scope="session")
def reference_dir() -> Path:
    """``../shared/reference`` beside the checkout; tests that need it skip when it is absent."""
    if not REFERENCE.is_dir():
        pytest.skip(f"reference folder {REFERENCE} absent (../shared/reference beside the repo)")
    return REFERENCE
