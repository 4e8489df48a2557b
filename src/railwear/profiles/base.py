"""Wheel and rail profile objects: validated point sets in side-local coordinates.

Coordinates (docs/nomenclature.md, "Profiles"), SI units:

- :class:`WheelProfile`: ``s`` [m] lateral position on the wheel, 0 at the taping line, negative
  toward the flange (the S of the S1002 definition, EN 13715); ``f`` [m] radial height of the
  profile over the taping-line radius, positive = larger radius (so the flange tip is at
  f = +0.028 m for S1002). Rolling radius at s: r(s) = r0 + f(s).
- :class:`RailProfile`: ``u`` [m] lateral position in the rail's own (un-inclined) axes,
  0 on the rail's vertical axis of symmetry, negative toward the gauge side; ``h`` [m] height of
  the surface relative to the rail top, positive up (so h <= 0, h = 0 at the crown for a new
  rail).

Both are single-valued functions on a strictly increasing abscissa. They are interpolated by a
C2 cubic spline (scipy ``CubicSpline``, not-a-knot ends) through the points, which gives height,
slope and curvature everywhere on the profile; analytic profiles are sampled densely (0.05 mm) so
the spline error is far below a micrometre. A profile read from a file carries its
:class:`~railwear.profiles.smoothing.ProfileSmoothing` (``smoothing``): then the height and slope
are the cubic Hermite interpolant of the smoothed heights and slopes at the points, and the
second derivative (used only for the Hertz curvatures) is the smoothed curvature term,
interpolated linearly; the points ``s, f`` / ``u, h`` stay as measured.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import cached_property

import numpy as np
from scipy.interpolate import CubicHermiteSpline, CubicSpline

from railwear.errors import InputError
from railwear.profiles.smoothing import ProfileSmoothing

#: Fewest points a profile may have.
MIN_POINTS = 20


def _check_points(what: str, x: np.ndarray, z: np.ndarray, xname: str, zname: str) -> None:
    if x.ndim != 1 or z.ndim != 1 or x.shape != z.shape:
        raise InputError(f"{what}: {xname} and {zname} must be 1-D arrays of equal length")
    if x.size < MIN_POINTS:
        raise InputError(
            f"{what}: only {x.size} points; a profile needs at least {MIN_POINTS} points"
        )
    if not (np.all(np.isfinite(x)) and np.all(np.isfinite(z))):
        bad = int(np.flatnonzero(~(np.isfinite(x) & np.isfinite(z)))[0])
        raise InputError(f"{what}: non-finite value at point {bad}")
    dx = np.diff(x)
    if np.any(dx <= 0.0):
        i = int(np.flatnonzero(dx <= 0.0)[0])
        raise InputError(
            f"{what}: {xname} must increase strictly after orientation (point {i + 1}: "
            f"{x[i + 1] * 1e3:.4f} mm after {x[i] * 1e3:.4f} mm); the profile is not single-valued "
            "in the lateral coordinate or is wrongly oriented"
        )


@dataclass(frozen=True, eq=False)
class WheelProfile:
    """A wheel profile: f(s) in side-local coordinates (see module docstring).

    Validated on construction: finite, at least :data:`MIN_POINTS` points, strictly increasing s,
    a plausible size (lateral extent 60-200 mm, a flange 15-45 mm high on the negative-s side) and
    the shape of a wheel (the flange rises above the tread), so that a rail file or a file in the
    wrong unit is rejected with a message instead of silently giving wrong contacts.
    """

    s: np.ndarray
    f: np.ndarray
    name: str = "wheel"
    source: str = ""
    smoothing: ProfileSmoothing | None = field(default=None, repr=False, compare=False)
    _spline: CubicSpline = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        s = np.ascontiguousarray(self.s, dtype=float)
        f = np.ascontiguousarray(self.f, dtype=float)
        what = f"wheel profile {self.name!r}"
        _check_points(what, s, f, "s", "f")
        span = s[-1] - s[0]
        if not 0.060 <= span <= 0.200:
            raise InputError(
                f"{what}: lateral extent {span * 1e3:.3g} mm is outside the plausible range "
                "[60, 200] mm (wrong length unit?)"
            )
        flange = s < 0.0
        if not np.any(flange) or not np.any(s >= 0.0):
            raise InputError(
                f"{what}: s must span the taping line (s = 0) with the flange at negative s; "
                f"got s in [{s[0] * 1e3:.4g}, {s[-1] * 1e3:.4g}] mm"
            )
        tread_f = float(np.interp(0.0, s, f))
        height = float(np.max(f[flange])) - tread_f
        if not 0.015 <= height <= 0.045:
            raise InputError(
                f"{what}: flange height {height * 1e3:.3g} mm over the taping line is outside the "
                "plausible range [15, 45] mm (a rail profile, a mirrored wheel, or a wrong unit?)"
            )
        object.__setattr__(self, "s", s)
        object.__setattr__(self, "f", f)
        object.__setattr__(self, "_spline", _interpolant(s, f, self.smoothing, what))

    @property
    def s_range(self) -> tuple[float, float]:
        return float(self.s[0]), float(self.s[-1])

    def height(self, s: np.ndarray | float, nu: int = 0) -> np.ndarray:
        """f(s) [m] (``nu`` = 1: slope df/ds [-], 2: d2f/ds2 [1/m], the smoothed curvature
        term of a file's profile)."""
        return _evaluate(self._spline, self.smoothing, s, nu)

    @cached_property
    def flange_tip_s(self) -> float:
        """s [m] of the flange tip (highest f on the flange side)."""
        i = int(np.argmax(np.where(self.s < 0.0, self.f, -np.inf)))
        return float(self.s[i])


@dataclass(frozen=True, eq=False)
class RailProfile:
    """A rail head profile: h(u) in the rail's own axes (see module docstring).

    Validated on construction: finite, enough points, strictly increasing u, plausible size
    (head 40-120 mm wide, 10-120 mm deep as given) and the shape of a rail (the crown is the
    highest part, the sides fall away), so that a wheel file or a wrong unit is rejected.
    """

    u: np.ndarray
    h: np.ndarray
    name: str = "rail"
    source: str = ""
    #: the head's own cant [rad] found in a measured file (railwear.profiles.sanity; 0 for an
    #: upright or analytic profile): a head already inclined must not be inclined again
    head_cant_rad: float = 0.0
    smoothing: ProfileSmoothing | None = field(default=None, repr=False, compare=False)
    _spline: CubicSpline = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        u = np.ascontiguousarray(self.u, dtype=float)
        h = np.ascontiguousarray(self.h, dtype=float)
        what = f"rail profile {self.name!r}"
        _check_points(what, u, h, "u", "h")
        width = u[-1] - u[0]
        if not 0.040 <= width <= 0.120:
            raise InputError(
                f"{what}: head width {width * 1e3:.3g} mm is outside the plausible range "
                "[40, 120] mm (wrong length unit?)"
            )
        depth = float(np.max(h) - min(h[0], h[-1]))
        if not 0.005 <= depth <= 0.120:
            raise InputError(
                f"{what}: the sides fall {depth * 1e3:.3g} mm below the crown, outside the "
                "plausible range [5, 120] mm (a wheel profile, wrong orientation or unit?)"
            )
        itop = int(np.argmax(h))
        if itop in (0, u.size - 1):
            raise InputError(
                f"{what}: the highest point is at an end of the profile; a rail head must have "
                "its crown inside (a wheel profile, or z up/down swapped?)"
            )
        object.__setattr__(self, "u", u)
        object.__setattr__(self, "h", h)
        object.__setattr__(self, "_spline", _interpolant(u, h, self.smoothing, what))

    @property
    def u_range(self) -> tuple[float, float]:
        return float(self.u[0]), float(self.u[-1])

    def height(self, u: np.ndarray | float, nu: int = 0) -> np.ndarray:
        """h(u) [m] (``nu`` = 1: slope [-], 2: second derivative [1/m], the smoothed curvature
        term of a file's profile)."""
        return _evaluate(self._spline, self.smoothing, u, nu)


def _interpolant(x: np.ndarray, z: np.ndarray, smoothing: ProfileSmoothing | None,
                 what: str) -> CubicSpline | CubicHermiteSpline:
    """The interpolating spline through the points, or the Hermite interpolant of the smoothed
    heights and slopes (the smoothing must belong to these points)."""
    if smoothing is None:
        return CubicSpline(x, z)
    if smoothing.x.shape != x.shape or not np.array_equal(smoothing.x, x):
        raise InputError(f"{what}: the smoothing was computed for other points")
    return CubicHermiteSpline(x, smoothing.z, smoothing.z1)


def _evaluate(spline, smoothing: ProfileSmoothing | None, x, nu: int) -> np.ndarray:
    if nu == 2 and smoothing is not None:
        return np.interp(x, smoothing.x, smoothing.z2)
    return spline(x, nu)


def spline_top(u: np.ndarray, h: np.ndarray) -> tuple[float, float]:
    """Highest point of the cubic spline through (u, h), u strictly increasing (to ~1e-8 m):
    a rail head's top (used by the loaders and the sanity checks alike)."""
    spline = CubicSpline(u, h)
    j = int(np.argmax(h))
    uu = np.linspace(u[max(j - 2, 0)], u[min(j + 2, u.size - 1)], 4001)
    k = int(np.argmax(spline(uu)))
    return float(uu[k]), float(spline(uu[k]))
