"""Compare the installed dependency versions with the pins of constraints.txt.

Usage: python tools/dependency_report.py [--constraints FILE] [--check]

Prints one line per package whose installed version differs from its pin (or that is pinned but
not installed, or installed as a dependency of railwear but not pinned), then a summary line.
``--check`` exits 1 when there is any difference (the constrained install must match exactly).
"""

from __future__ import annotations

import argparse
import re
import sys
from dataclasses import dataclass
from importlib import metadata
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
_PIN = re.compile(r"^\s*([A-Za-z0-9][A-Za-z0-9._-]*)\s*==\s*([^\s;#]+)\s*(?:#.*)?$")


def normalise(name: str) -> str:
    """PEP 503 normalised project name."""
    return re.sub(r"[-_.]+", "-", name).lower()


def read_pins(path: Path) -> dict[str, str]:
    """{normalised name: version} of a constraints file of ``name==version`` lines."""
    pins: dict[str, str] = {}
    for n, line in enumerate(path.read_text().splitlines(), 1):
        if not line.strip() or line.lstrip().startswith("#"):
            continue
        m = _PIN.match(line)
        if m is None:
            raise ValueError(f"{path.name} line {n}: expected 'name==version', got {line!r}")
        pins[normalise(m.group(1))] = m.group(2)
    return pins


@dataclass(frozen=True)
class Difference:
    name: str
    pinned: str | None
    installed: str | None


def differences(pins: dict[str, str], installed: dict[str, str]) -> list[Difference]:
    """Packages whose installed version is not the pin (``installed`` holds every package of
    the environment that railwear depends on, directly or not)."""
    out = []
    for name in sorted(set(pins) | set(installed)):
        p, i = pins.get(name), installed.get(name)
        if p != i:
            out.append(Difference(name, p, i))
    return out


def installed_closure(root: str = "railwear", extras: tuple[str, ...] = ("test", "dataframe")
                      ) -> dict[str, str]:
    """{normalised name: version} of the installed packages that ``root`` with ``extras``
    requires, recursively, each requirement's environment marker evaluated with the extras
    asked of it (``root`` itself left out)."""
    from packaging.requirements import Requirement

    seen: dict[str, str] = {}
    todo: list[tuple[str, tuple[str, ...]]] = [(root, extras)]
    done: set[tuple[str, tuple[str, ...]]] = set()
    while todo:
        name, want = todo.pop()
        if (normalise(name), want) in done:
            continue
        done.add((normalise(name), want))
        try:
            dist = metadata.distribution(name)
        except metadata.PackageNotFoundError:
            continue
        seen[normalise(dist.metadata["Name"])] = dist.version
        for text in dist.requires or []:
            req = Requirement(text)
            envs = [{"extra": e} for e in want] or [{"extra": ""}]
            if req.marker is None or any(req.marker.evaluate(env) for env in envs):
                todo.append((req.name, tuple(sorted(req.extras))))
    seen.pop(normalise(root), None)
    return seen


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--constraints", type=Path, default=ROOT / "constraints.txt")
    ap.add_argument("--check", action="store_true", help="exit 1 on any difference")
    a = ap.parse_args(argv)
    pins = read_pins(a.constraints)
    diff = differences(pins, installed_closure())
    for d in diff:
        print(f"  {d.name:28s} pinned {d.pinned or '-':12s} installed {d.installed or '-'}")
    print(f"dependency report: {len(diff)} of {len(pins)} pinned packages differ from "
          f"{a.constraints.name}")
    return 1 if (a.check and diff) else 0


if __name__ == "__main__":
    sys.exit(main())
