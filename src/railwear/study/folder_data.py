"""A study folder read as untrusted data (issue 21 item 4).

A folder received for review may be damaged or planted. Every file of it is parsed here
defensively, and anything that is not what railwear writes is an :class:`InputError` in one
line naming the file and the field, before anything is written:

- JSON documents (``summary.json``, ``study.json``): unreadable, not UTF-8, not JSON, not a
  table, or a known table whose fields have the wrong type (:func:`read_json_table`,
  :func:`check_summary`);
- ``.npz`` arrays (response maps, patch histories): loaded without pickles, every array of a
  numeric type (:func:`load_numeric_npz`);
- paths named inside a document (``maps[].file``, ``history_file``): relative, resolved inside
  the folder (no ``..``, no absolute path, no symlink out of it) (:func:`inside_folder`).
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import numpy as np

from railwear.errors import InputError

__all__ = ["check_summary", "inside_folder", "load_numeric_npz", "read_json_table"]


def read_json_table(path: Path, what: str) -> dict[str, Any]:
    """The JSON object in ``path``; ``what`` names it in messages (e.g. ``summary.json``)."""
    try:
        text = Path(path).read_bytes().decode("utf-8")
    except OSError as exc:
        raise InputError(f"{what}: cannot be read ({exc.strerror})") from None
    except UnicodeDecodeError:
        raise InputError(f"{what}: not UTF-8 text (damaged?)") from None
    try:
        doc = json.loads(text)
    except (ValueError, RecursionError) as exc:
        raise InputError(f"{what}: not valid JSON ({str(exc)[:80]})") from None
    if not isinstance(doc, dict):
        raise InputError(f"{what}: expected a JSON object, got {type(doc).__name__}")
    return doc


def inside_folder(folder: Path, rel: Any, what: str) -> Path:
    """The file ``rel`` named by a document of ``folder``, resolved inside ``folder``: a
    relative path without ``..`` whose target (symlinks followed) stays in the folder."""
    if not isinstance(rel, str) or not rel.strip():
        raise InputError(f"{what}: expected a file name inside the study folder, got {rel!r}")
    p = Path(rel)
    if p.is_absolute() or ".." in p.parts:
        raise InputError(f"{what}: {rel!r} is outside the study folder (a folder reads only "
                         "its own files)")
    root = Path(folder).resolve()
    full = (root / p).resolve()
    if not full.is_relative_to(root):
        raise InputError(f"{what}: {rel!r} leads outside the study folder (a symlink?)")
    return full


def load_numeric_npz(path: Path, what: str) -> dict[str, np.ndarray]:
    """The arrays of an ``.npz`` written by railwear: no pickles, every array numeric."""
    try:
        with np.load(path, allow_pickle=False) as data:
            arrs = {k: data[k] for k in data.files}
    except (OSError, ValueError, EOFError, KeyError) as exc:
        raise InputError(f"{what}: not a plain numeric .npz ({str(exc)[:80]})") from None
    for k, a in arrs.items():
        if a.dtype.kind not in "biuf":
            raise InputError(f"{what}: array {k!r} is of type {a.dtype}, not numeric")
    return arrs


#: the type of each summary.json table a reader relies on
_SUMMARY_TYPES: dict[str, type | tuple[type, ...]] = {
    "study": str, "quick": bool, "objective": str, "variables": list, "factors": dict,
    "responses": list, "sampling": dict, "constraints": list, "surrogate": dict,
    "optimal_line": list, "optimum": dict, "optimal_region": dict, "validation": list,
    "comparison": list, "failed_cases": list, "checks": dict, "maps": list,
    "optimisation": dict, "provenance": dict, "n_cases": int, "n_failed": int, "n_done": int,
    "n_pending": int, "timings_s": dict, "pareto": dict, "traffic": list,
}


def check_summary(doc: dict[str, Any], what: str = "summary.json") -> dict[str, Any]:
    """``doc`` if its tables have the types railwear writes (absent ones are allowed: an
    older summary), the variables and maps as tables with their names and files."""
    for k, t in _SUMMARY_TYPES.items():
        if k in doc and not isinstance(doc[k], t):
            raise InputError(f"{what}: {k} is a {type(doc[k]).__name__}, expected a "
                             f"{t.__name__ if isinstance(t, type) else t}")
    for i, v in enumerate(doc.get("variables", [])):
        if not (isinstance(v, dict) and isinstance(v.get("name"), str)):
            raise InputError(f"{what}: variables[{i}] is not a table with a name")
    for i, m in enumerate(doc.get("maps", [])):
        if not (isinstance(m, dict) and isinstance(m.get("file"), str)
                and isinstance(m.get("level", ""), str)):
            raise InputError(f"{what}: maps[{i}] is not a table with a file and a level")
    for key in ("comparison", "failed_cases", "validation", "optimal_line", "constraints"):
        for i, c in enumerate(doc.get(key, [])):
            if not isinstance(c, dict):
                raise InputError(f"{what}: {key}[{i}] is not a table")
    return doc
