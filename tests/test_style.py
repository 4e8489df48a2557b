"""The style rules `make test` enforces: ruff clean (pyproject's rules, with the complexity cap
of 15 branches per function), and a waived cap only on compiled kernels, each with its reason."""

from __future__ import annotations

import re
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def _ruff(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "ruff", *args], cwd=ROOT, text=True,
                          capture_output=True, check=False)


def test_the_code_is_ruff_clean_with_the_complexity_cap():
    r = _ruff("check", "--output-format", "concise", ".")
    assert r.returncode == 0, r.stdout + r.stderr
    cfg = (ROOT / "pyproject.toml").read_text()
    assert '"C90"' in cfg and re.search(r"max-complexity\s*=\s*15\b", cfg)


def test_the_cap_fails_on_a_complex_function(tmp_path):
    """The rule is live: a 17-branch function is reported (ruff with the project's config)."""
    body = "\n".join(f"    if x == {i}:\n        return {i}" for i in range(17))
    src = tmp_path / "complex_function.py"
    src.write_text(f"def f(x):\n{body}\n    return -1\n")
    r = _ruff("check", "--config", str(ROOT / "pyproject.toml"), "--select", "C901",
              "--output-format", "concise", str(src))
    assert r.returncode == 1 and "C901" in r.stdout, r.stdout + r.stderr


def test_a_waived_cap_is_a_compiled_kernel_with_its_reason():
    waived = []
    for p in sorted((ROOT / "src").rglob("*.py")):
        lines = p.read_text().splitlines()
        for i, line in enumerate(lines):
            if "noqa: C901" in line:
                waived.append(p.name)
                above = lines[max(0, i - 4):i]
                assert any(ln.startswith("@njit") for ln in above), (
                    f"{p}:{i + 1}: the complexity cap is waived only on compiled kernels")
                assert any("C901) waived:" in ln for ln in above), (
                    f"{p}:{i + 1}: say why the cap is waived in the comment above")
    assert len(waived) <= 4, waived
