"""Shared test fixtures: the published reference data the tests check against.

``tests/data/`` holds, with their sources and licences (tests/data/README.md): the Manchester
Contact Benchmark's tabulated S1002 and UIC60 profiles (``profiles/``, from the examples of
E.A.H. Vollebregt's CONTACT, Apache License 2.0) and the EN 15302 (UIC 519) reference profiles,
rolling-radius-difference functions and conicity results (``en15302/``, as tabulated in two
MIT-licensed public repositories). A plain clone runs every check against them.
"""

from __future__ import annotations

import atexit
import os
import shutil
import tempfile
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]
REFERENCE = REPO / "tests" / "data"

# The contact-table disk cache (railwear.contact.table_cache) of a test session lives in a
# temporary directory: the tests never read tables an earlier session or the user wrote.
if "RAILWEAR_CACHE_DIR" not in os.environ:
    _cache = tempfile.mkdtemp(prefix="railwear-test-cache-")
    os.environ["RAILWEAR_CACHE_DIR"] = _cache
    atexit.register(shutil.rmtree, _cache, ignore_errors=True)


@pytest.fixture(scope="session")
def reference_dir() -> Path:
    """``tests/data``: the reference profiles and EN 15302 cases kept in the repository."""
    assert (REFERENCE / "profiles").is_dir() and (REFERENCE / "en15302").is_dir(), REFERENCE
    return REFERENCE


@pytest.fixture
def guided_variant(tmp_path):
    """A factory: the bundled guided Sgnss file with its axlebox guide stiffness set to
    ``k_guide`` [N/m], written to ``tmp_path`` (issue 20's yaw-restraint probes); returns its
    path."""
    from importlib import resources

    text = (resources.files("railwear") / "data" / "sgnss_y25_guided.toml").read_text()

    def make(k_guide: float) -> str:
        new = text.replace("stiffness_N_per_m = { value = 100.0e6",
                           f"stiffness_N_per_m = {{ value = {k_guide!r}", 1)
        assert new != text
        f = tmp_path / f"guide_{k_guide:.0e}.toml"
        f.write_text(new)
        return str(f)

    return make
