"""Provenance of every result: railwear version, scenario hash, parameter set and seed."""

from __future__ import annotations

import hashlib
import json
import math
import platform
from dataclasses import asdict, is_dataclass
from pathlib import Path
from typing import Any

from railwear import __version__


def canonical_json(obj: Any) -> str:
    """A deterministic JSON text of ``obj`` (sorted keys, dataclasses as dicts, inf as a string)."""
    return json.dumps(_plain(obj), sort_keys=True, separators=(",", ":"))


def scenario_hash(obj: Any, *, with_version: bool = True) -> str:
    """SHA-256 (hex, first 16 characters) of the canonical JSON of ``obj`` and, by default,
    railwear's version: two runs share a hash only if they would compute the same numbers."""
    text = canonical_json(obj)
    if with_version:
        text = f"railwear {__version__}\n{text}"
    return hashlib.sha256(text.encode()).hexdigest()[:16]


def file_sha256(path: str | Path) -> str:
    """SHA-256 (hex) of a file's bytes: the identity of an input file (its content, not its
    name or date)."""
    h = hashlib.sha256()
    with open(path, "rb") as fh:
        for block in iter(lambda: fh.read(1 << 20), b""):
            h.update(block)
    return h.hexdigest()


def provenance(scenario: Any = None, *, seed: int | None = None, parameter_set: str = "") -> dict:
    """The provenance block attached to results."""
    out: dict[str, Any] = {
        "railwear_version": __version__,
        "python": platform.python_version(),
    }
    if scenario is not None:
        out["scenario_hash"] = scenario_hash(scenario)
    if parameter_set:
        out["parameter_set"] = parameter_set
    if seed is not None:
        out["seed"] = int(seed)
    return out


def _plain(obj: Any) -> Any:
    if is_dataclass(obj) and not isinstance(obj, type):
        return _plain(asdict(obj))
    if isinstance(obj, dict):
        return {str(k): _plain(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_plain(v) for v in obj]
    if isinstance(obj, float):
        if math.isnan(obj):
            return "nan"
        if math.isinf(obj):
            return "inf" if obj > 0 else "-inf"
        return obj
    if hasattr(obj, "tolist"):  # numpy scalars and arrays
        return _plain(obj.tolist())
    return obj


def plain(obj: Any) -> Any:
    """``obj`` as plain JSON data (dataclasses as tables, tuples as lists, nan and inf as the
    strings "nan" and "inf"), e.g. to echo a run's inputs in its results."""
    return _plain(obj)
