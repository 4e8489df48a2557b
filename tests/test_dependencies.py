"""constraints.txt, the tested dependency set that 'make install' pins (issue 22 item 1), and
the report that compares an environment with it (tools/dependency_report.py)."""

from __future__ import annotations

import importlib.util
import sys
import tomllib
from pathlib import Path

import pytest
from packaging.requirements import Requirement

ROOT = Path(__file__).resolve().parents[1]


def _report_module():
    spec = importlib.util.spec_from_file_location("dependency_report",
                                                  ROOT / "tools" / "dependency_report.py")
    mod = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = mod  # dataclasses look their module up there
    spec.loader.exec_module(mod)
    return mod


report = _report_module()


def _declared() -> list[Requirement]:
    meta = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]
    reqs = list(meta["dependencies"])
    for extra in ("test", "dataframe"):
        reqs += meta["optional-dependencies"][extra]
    return [Requirement(r) for r in reqs]


def test_every_declared_dependency_is_pinned_within_its_range():
    """Each direct dependency of pyproject.toml (and of the test and dataframe extras) has a
    pin in constraints.txt that satisfies the declared range (so the pins are installable)."""
    pins = report.read_pins(ROOT / "constraints.txt")
    for req in _declared():
        key = report.normalise(req.name)
        assert key in pins, f"{req.name} is not pinned in constraints.txt"
        assert req.specifier.contains(pins[key], prereleases=True), (req, pins[key])


def test_the_make_targets_use_the_constraints():
    make = (ROOT / "Makefile").read_text()
    assert "CONSTRAINTS ?= -c constraints.txt" in make
    assert "pip install --quiet $(CONSTRAINTS) -e" in make
    assert "dependency_report.py --check" in make


def test_differences_name_every_mismatch():
    pins = {"numpy": "2.4.6", "scipy": "1.17.1", "smt": "2.15.0"}
    got = report.differences(pins, {"numpy": "2.4.6", "scipy": "1.18.0", "tqdm": "4.67"})
    assert got == [report.Difference("scipy", "1.17.1", "1.18.0"),
                   report.Difference("smt", "2.15.0", None),
                   report.Difference("tqdm", None, "4.67")]
    assert report.differences(pins, dict(pins)) == []


def test_malformed_pin_is_refused(tmp_path):
    f = tmp_path / "c.txt"
    f.write_text("# comment\nnumpy==2.4.6\nscipy>=1.11\n")
    with pytest.raises(ValueError, match="line 3: expected 'name==version'"):
        report.read_pins(f)
    assert report.normalise("Scikit_Learn.x") == "scikit-learn-x"


def test_closure_of_the_installed_package_is_reported():
    """railwear's installed dependency closure holds its direct dependencies (the report
    compares that closure, not every package of the environment)."""
    got = report.installed_closure()
    for req in _declared():
        assert report.normalise(req.name) in got
    assert "railwear" not in got
