"""Contact-patch histories of study cases as data-only files (``history/KEY.npz``).

A history (:func:`railwear.study.evaluators.patch_history`) is a dict of NumPy arrays and plain
numbers / strings. It is written with :func:`numpy.savez_compressed` (every entry a numeric or
unicode array, never an object array) and read with ``allow_pickle=False``, so a study folder
received from someone else cannot run code on the reader's machine: railwear 0.1 pickled the
histories (``history/KEY.pkl``) and unpickled them in ``study report``; such files are now
refused with a message (issue 9).
"""

from __future__ import annotations

import io
from pathlib import Path
from typing import Any

import numpy as np

from railwear.errors import InputError

__all__ = ["history_to_bytes", "read_history", "HISTORY_SUFFIX"]

HISTORY_SUFFIX = ".npz"
_PATCH = "patches/"


def history_to_bytes(hist: dict[str, Any]) -> bytes:
    """Serialise a patch history: arrays as they are, ``patches`` flattened to
    ``patches/<name>``, scalars and strings as 0-d arrays. Raises ``TypeError`` for anything
    else (a history must be plain data)."""
    flat: dict[str, np.ndarray] = {}
    for key, value in hist.items():
        if key == "patches":
            for name, arr in value.items():
                flat[_PATCH + name] = _plain_array(arr, f"patches.{name}")
        else:
            flat[key] = _plain_array(value, key)
    buf = io.BytesIO()
    np.savez_compressed(buf, **flat)
    return buf.getvalue()


def _plain_array(value: Any, name: str) -> np.ndarray:
    arr = np.asarray(value)
    if arr.dtype.kind not in "biufU":
        raise TypeError(f"history entry {name!r}: {arr.dtype} is not plain numeric or text data")
    return arr


def read_history(path: str | Path) -> dict[str, Any]:
    """Read a history written by :func:`history_to_bytes` (``allow_pickle=False``). A pickle
    or any other file is refused with an :class:`InputError` naming it."""
    p = Path(path)
    if p.suffix != HISTORY_SUFFIX:
        raise InputError(f"{p}: histories are read only from {HISTORY_SUFFIX} files; a pickled "
                         "history (.pkl, railwear 0.1) can carry code and is not opened: rerun "
                         "the study with this railwear to rewrite it")
    try:
        with np.load(p, allow_pickle=False) as data:
            out: dict[str, Any] = {"patches": {}}
            for key in data.files:
                arr = data[key]
                if key.startswith(_PATCH):
                    out["patches"][key[len(_PATCH):]] = arr
                elif arr.ndim == 0:
                    out[key] = arr.item()
                elif key == "measured_m":
                    out[key] = (float(arr[0]), float(arr[1]))
                else:
                    out[key] = arr
    except (ValueError, OSError, EOFError) as exc:
        raise InputError(f"{p}: not a readable history file ({exc})") from None
    return out
