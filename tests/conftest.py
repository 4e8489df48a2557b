"""Shared test fixtures: the published reference data the tests check against.

``tests/data/`` holds, with their sources and licences (tests/data/README.md): the Manchester
Contact Benchmark's tabulated S1002 and UIC60 profiles (``profiles/``, from the examples of
E.A.H. Vollebregt's CONTACT, Apache License 2.0) and the EN 15302 (UIC 519) reference profiles,
rolling-radius-difference functions and conicity results (``en15302/``, as tabulated in two
MIT-licensed public repositories). A plain clone runs every check against them.
"""

from __future__ import annotations

from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]
REFERENCE = REPO / "tests" / "data"


@pytest.fixture(scope="session")
def reference_dir() -> Path:
    """``tests/data``: the reference profiles and EN 15302 cases kept in the repository."""
    assert (REFERENCE / "profiles").is_dir() and (REFERENCE / "en15302").is_dir(), REFERENCE
    return REFERENCE
