"""User-facing input errors and the small validation helpers every domain object uses.

Every check names the field, the value it got and the allowed range, so that a user who typed a
wrong unit or an impossible layout is told what to change (DESIGN.md, "Inputs").
"""

from __future__ import annotations

import math
from collections.abc import Iterable


class InputError(ValueError):
    """A user-facing input is malformed or out of its allowed range.

    The CLI prints the message without a traceback and exits with status 2.
    """


def require_finite(name: str, value: float, unit: str = "") -> float:
    """Return ``float(value)`` or raise :class:`InputError` if it is not a finite number."""
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise InputError(f"{name}: expected a number{_u(unit)}, got {value!r}") from None
    if not math.isfinite(v):
        raise InputError(f"{name}: expected a finite number{_u(unit)}, got {value!r}")
    return v


def require_range(
    name: str,
    value: float,
    lo: float | None = None,
    hi: float | None = None,
    unit: str = "",
    *,
    lo_open: bool = False,
    hi_open: bool = False,
    hint: str = "",
) -> float:
    """Check ``lo <= value <= hi`` (open ends with ``lo_open``/``hi_open``) and return the value.

    ``lo``/``hi`` of None mean unbounded. The message names the field, the value, the unit and
    the allowed range; ``hint`` may add a likely cause (for example a unit mistake).
    """
    v = require_finite(name, value, unit)
    bad_lo = lo is not None and (v <= lo if lo_open else v < lo)
    bad_hi = hi is not None and (v >= hi if hi_open else v > hi)
    if bad_lo or bad_hi:
        left = "(" if lo_open else "["
        right = ")" if hi_open else "]"
        lo_s = "-inf" if lo is None else f"{lo:g}"
        hi_s = "inf" if hi is None else f"{hi:g}"
        rng = f"{left}{lo_s}, {hi_s}{right}"
        msg = f"{name}: {v:g}{_u(unit, ' ')} is outside the allowed range {rng}"
        if unit:
            msg += f" {unit}"
        if hint:
            msg += f" ({hint})"
        raise InputError(msg)
    return v


def require_choice(name: str, value: str, choices: Iterable[str]) -> str:
    """Check that ``value`` is one of ``choices``."""
    choices = list(choices)
    if value not in choices:
        raise InputError(f"{name}: {value!r} is not one of {', '.join(map(repr, choices))}")
    return value


def _u(unit: str, sep: str = " in ") -> str:
    return f"{sep}{unit}" if unit else ""


class SolverError(RuntimeError):
    """A numerical solver did not reach its tolerance (not an input error): the command line
    prints it as one line and exits with status 1."""

