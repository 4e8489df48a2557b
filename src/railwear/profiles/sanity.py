"""Sanity checks of measured profiles: a rail head's own cant, spikes and kinks (issue 9).

**Head cant.** A new rail head is symmetric about its vertical axis. A file whose head is
already inclined (the Manchester benchmark's ``MBench_UIC60_v3.prr``, "already canted", or an
EN 15302 rail file measured in track) and is then inclined again by the track's rail
inclination gives a wrong contact geometry without any visible error (1:40 twice: Delta r at
2 mm 0.037 mm instead of 0.80 mm). :func:`head_cant_rad` estimates the head's cant as the
rotation that makes the head most nearly symmetric: for each trial angle t the profile is
rotated by -t about its highest point and its asymmetry is measured as the mean square of
h(c + q) - h(c - q) over the head (within ``HEAD_DEPTH_M`` of the crown), minimised over the
axis position c (:func:`railwear.profiles.loaders._symmetry_axis`); t is then refined by a
bounded scalar minimisation. A new 60E1 gives below 1 mrad; the 1:40 files give 25 mrad.

**Spikes and kinks.** A profile is a smooth surface: its points lie on a curve whose local
radius is no smaller than the smallest radius of a wheel or rail profile (S1002's flange root
and 60E1's R13 gauge corner; a few millimetres). :func:`profile_outliers` compares each point
with the quadratic fitted by least squares to its neighbours within ``WINDOW_M`` on either side
(the point itself left out): a point further than ``SPIKE_M`` (0.1 mm) from it is a spike, a
measurement artefact (dust, a scratch on the probe) and not wear, which changes the wear by
less than that over the wheel's life. A kink is a change of the tangent direction between
neighbouring segments larger than ``KINK_RAD`` (0.35 rad, 20 deg) plus ds / R_MIN_M (the turn
of a smooth surface of 3 mm radius over the segment length ds), where both segments are shorter
than 2 mm.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.optimize import minimize_scalar

__all__ = ["head_cant_rad", "profile_outliers", "smooth_outliers", "Outlier", "CANT_LIMIT_RAD",
           "SPIKE_M", "KINK_RAD", "WINDOW_M", "OUTLIER_POLICIES"]

#: Depth below the crown used for the symmetry of the head [m] (the running surface and the
#: upper gauge and field corners, above the gauge-measuring point at 14 mm).
HEAD_DEPTH_M = 0.012
#: A head canted by more than this [rad] is "already inclined" (1:100 = 10 mrad; a new head
#: measures below 1 mrad, a 1:40 file 25 mrad).
CANT_LIMIT_RAD = 0.010
#: Spike threshold: distance of a point from the fit of its neighbours [m].
SPIKE_M = 1.0e-4
#: Neighbourhood of the local fit on either side [m].
WINDOW_M = 1.5e-3
#: Kink threshold: turn of the tangent between neighbouring segments [rad], on top of the turn
#: ds / R_MIN_M that a smooth surface of the smallest profile radius makes over a segment ds.
KINK_RAD = 0.35
R_MIN_M = 3.0e-3
#: What to do with spikes and kinks: stop with a message, replace spikes by the local fit,
#: or use the points as they are.
OUTLIER_POLICIES = ("refuse", "smooth", "accept")


def _asymmetry(u: np.ndarray, h: np.ndarray) -> float:
    from scipy.interpolate import CubicSpline

    from railwear.profiles.base import spline_top

    u_top, h_top = spline_top(u, h)
    sel = h >= h_top - HEAD_DEPTH_M
    idx = np.flatnonzero(sel)
    lo, hi = idx[0], idx[-1]
    uu, hh = u[lo:hi + 1], h[lo:hi + 1]
    if uu.size < 8:
        return math.inf
    spline = CubicSpline(uu, hh)
    q_max = min(u_top - uu[0], uu[-1] - u_top) - 0.2e-3
    if q_max < 3e-3:
        return math.inf
    q = np.linspace(0.0, q_max, 401)

    def asym(c: float) -> float:
        return float(np.mean((spline(np.clip(c + q, uu[0], uu[-1]))
                              - spline(np.clip(c - q, uu[0], uu[-1]))) ** 2))

    res = minimize_scalar(asym, bounds=(u_top - 3e-3, u_top + 3e-3), method="bounded",
                          options={"xatol": 1e-9})
    return float(res.fun)


def _rotated(u: np.ndarray, h: np.ndarray, t: float) -> tuple[np.ndarray, np.ndarray] | None:
    i = int(np.argmax(h))
    du, dh = u - u[i], h - h[i]
    ur = du * math.cos(t) + dh * math.sin(t)
    hr = -du * math.sin(t) + dh * math.cos(t)
    if not np.all(np.diff(ur) > 0.0):
        return None
    return ur, hr


def head_cant_rad(u: np.ndarray, h: np.ndarray, max_rad: float = 0.08) -> float:
    """The rail head's own cant [rad] (module docstring): positive when the head is turned
    toward the gauge side (u < 0), i.e. inclined as a rail in track; ``u`` [m] strictly
    increasing, ``h`` [m] up."""
    u = np.asarray(u, float)
    h = np.asarray(h, float)

    def score(t: float) -> float:
        r = _rotated(u, h, t)
        return math.inf if r is None else _asymmetry(*r)

    grid = np.linspace(-max_rad, max_rad, 33)
    vals = [score(t) for t in grid]
    k = int(np.argmin(vals))
    a, b = grid[max(k - 1, 0)], grid[min(k + 1, grid.size - 1)]
    res = minimize_scalar(score, bounds=(a, b), method="bounded", options={"xatol": 1e-5})
    # rotating by +t (toward +u) undoes a head canted toward -u (the gauge side)
    return float(res.x)


@dataclass(frozen=True)
class Outlier:
    kind: str  # "spike" | "kink"
    index: int
    position_m: float
    size: float  # spike: distance from the fit [m]; kink: turn of the tangent [rad]

    def describe(self) -> str:
        if self.kind == "spike":
            return (f"spike at {self.position_m * 1e3:.2f} mm ({self.size * 1e3:+.3f} mm off "
                    "the fit of its neighbours)")
        return (f"kink at {self.position_m * 1e3:.2f} mm (tangent turns by "
                f"{math.degrees(self.size):.1f} deg)")


def _local_fit(x: np.ndarray, z: np.ndarray, i: int) -> float | None:
    """Signed normal distance [m] of point i from the quadratic fitted to its neighbours within
    ``WINDOW_M`` of arc length on either side, in the local frame of their chord (so that a
    steep flank or a vertical flange back is fitted as well as the tread). None at the ends."""
    if i == 0 or i == x.size - 1:
        return None
    seg = np.hypot(np.diff(x), np.diff(z))
    arc = np.concatenate(([0.0], np.cumsum(seg)))
    # arc length along the profile with point i left out (a spike must not stretch it)
    bridge = math.hypot(x[i + 1] - x[i - 1], z[i + 1] - z[i - 1])
    arc[i + 1:] += bridge - (seg[i - 1] + seg[i])
    s_i = arc[i - 1] + 0.5 * bridge
    sel = np.abs(arc - s_i) <= WINDOW_M
    sel[i] = False
    idx = np.flatnonzero(sel)
    if idx.size < 4 or not (idx[0] < i < idx[-1]):
        return None
    t = np.array([x[idx[-1]] - x[idx[0]], z[idx[-1]] - z[idx[0]]])
    t /= np.hypot(*t)
    n = np.array([-t[1], t[0]])
    dx, dz = x[idx] - x[i], z[idx] - z[i]
    xi = dx * t[0] + dz * t[1]
    zeta = dx * n[0] + dz * n[1]
    if not (np.all(np.isfinite(xi)) and np.all(np.isfinite(zeta))):
        return None
    try:
        c = np.polyfit(xi, zeta, 2)
    except np.linalg.LinAlgError:  # degenerate neighbourhood: no fit, no verdict
        return None
    # the fit passes at zeta = c[2] where the point sits at zeta = 0: its offset is -c[2],
    # signed along the normal (up for a profile running in +x)
    return float(-c[2])


def profile_outliers(x: np.ndarray, z: np.ndarray) -> list[Outlier]:
    """Spikes and kinks of a profile given as points (x [m] increasing, z [m]); module
    docstring for the criteria."""
    x = np.asarray(x, float)
    z = np.asarray(z, float)
    out: list[Outlier] = []
    spikes = set()
    for i in range(x.size):
        off = _local_fit(x, z, i)
        if off is not None and abs(off) > SPIKE_M:
            # keep the worst of a run of neighbouring flagged points (the spike's flanks are
            # pulled off their fit by the spike itself)
            out.append(Outlier("spike", i, float(x[i]), off))
            spikes.add(i)
    out = _worst_of_runs(out)
    dx, dz = np.diff(x), np.diff(z)
    seg = np.hypot(dx, dz)
    ang = np.arctan2(dz, dx)
    for i in range(1, ang.size):
        turn = abs(ang[i] - ang[i - 1])
        # a smooth surface of radius >= R_MIN sampled every ds turns by at most ds / R_MIN
        allowed = KINK_RAD + max(seg[i], seg[i - 1]) / R_MIN_M
        if (turn > allowed and seg[i] < 2e-3 and seg[i - 1] < 2e-3
                and not ({i - 1, i, i + 1} & spikes)):
            out.append(Outlier("kink", i, float(x[i]), float(turn)))
    return sorted(out, key=lambda o: o.position_m)


def _worst_of_runs(spikes: list[Outlier]) -> list[Outlier]:
    if not spikes:
        return spikes
    runs: list[list[Outlier]] = [[spikes[0]]]
    for o in spikes[1:]:
        if o.index == runs[-1][-1].index + 1:
            runs[-1].append(o)
        else:
            runs.append([o])
    return [max(r, key=lambda o: abs(o.size)) for r in runs]


def smooth_outliers(x: np.ndarray, z: np.ndarray, outliers: list[Outlier]) -> np.ndarray:
    """z with every spike moved onto the fit of its neighbours (along z; kinks are left: a kink
    has no single wrong point to replace)."""
    z = np.asarray(z, float).copy()
    for o in outliers:
        if o.kind != "spike":
            continue
        sel = np.abs(x - x[o.index]) <= WINDOW_M
        sel[o.index] = False
        if np.count_nonzero(sel) >= 4:
            c = np.polyfit(x[sel] - x[o.index], z[sel], 2)
            z[o.index] = c[2]
    return z
