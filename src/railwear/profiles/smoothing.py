"""Smoothing of measured profiles: height, slope and Hertz curvature that noise cannot move.

**Why.** The contact geometry takes the height and slope of a profile for the contact search
and its second derivative for the Hertz curvatures. Through the points of a measured file an
interpolating spline passes every measurement error on to those derivatives: S1002 written to
1 um moved the wear of a 40 m curve by +76 % and 5 um of noise at 0.1 mm spacing by -13 %
(docs/vehicle-track.md 11.9). The surface a wheel rolls on is the profile without the error.

**Model: local quadratic fits with an adaptive window** (local polynomial approximation, LPA,
with the intersection-of-confidence-intervals rule, ICI [Goldenshluger1997] [Katkovnik1999]).
At every point x_i of the file and for a set of half-widths h_1 < h_2 < ... (a geometric series
from ``H_MIN_M`` to ``H_MAX_M``) the quadratic

    z(x) ~ c0 + c1 (x - x_i) + c2 (x - x_i)^2

is fitted by least squares to the points with |x - x_i| <= h_k. Each estimate has the standard
error se = sigma sqrt(((X^T X)^-1)_jj), sigma the noise of the file. A small window is unbiased
and noisy, a large one quiet and biased where the profile bends; ICI keeps, for each of c0, c1
and c2 separately, the largest window whose confidence interval [c - GAMMA se, c + GAMMA se]
still meets those of all smaller windows: the window grows while the fits agree within their
noise and stops where the shape, not the noise, changes the estimate. Nested windows share
their points, so a chance excursion of a small window's estimate stops the growth early at a
run of neighbouring points; the chosen window is therefore median-filtered along the profile
over ``ICI_FILTER`` points [Katkovnik1999].

Two passes. The height and slope (the geometry of the contact search) are c0 and c1 of the fit
of z against x. The Hertz curvature is fitted again in each point's tangent frame (the points
turned by the slope of the first pass, the normal offset against the tangential coordinate, so
that a steep flange flank is fitted like a flat tread and the window runs along the surface):
curvature kappa = 2 c2 / (1 + c1^2)^1.5 in that frame, returned as d2z/dx2 = kappa
(1 + z'^2)^1.5 at the smoothed slope z'.

**Scales.** The smallest window, ``H_MIN_M`` = 0.5 mm either side, is half the smallest contact
patch's lateral semi-axis (b = 0.7-1.7 mm at the flange root of S1002 on 60E1 on the study's
curve): no patch feels the profile at a finer scale. The largest, ``H_MAX_M`` = 6 mm, lies
between the median tread patch (b = 4.3 mm) and the largest (12.7 mm): Hertz theory takes the
curvature as constant over the patch ([Kalker1990] App. E), so the quadratic that fits the
surface over the patch's width is the curvature the patch sees, and a flat tread's curvature
is averaged over up to 12 mm while a flange-root radius is followed over 1 mm.

**Noise.** sigma is a difference-based pseudo-residual estimate ([Gasser1986], with the cubic
through two neighbours on either side in place of the chord, so that a coarsely sampled
profile's own bending does not count as noise), scaled to unit variance, with the median
absolute deviation (1.4826 MAD) so that the profile's sharp bends (a minority) do not enter. For
an exact file sigma is a few nanometres and every window stays at its smallest (the spline
through the points is recovered); 1 um rounding gives about 0.3 um, the quantisation's own
1/sqrt(12).

A file whose noise is below ``EXACT_BELOW_M`` (5 nm) is a computed profile, not a measured one,
and keeps the interpolating spline through its points.

Pure functions of the points (arrays in metres); the loaders (:mod:`railwear.profiles.loaders`)
call :func:`measured_smoothing` for every file.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numba import njit

__all__ = ["ProfileSmoothing", "smooth_profile_points", "measured_smoothing", "noise_sigma_m",
           "EXACT_BELOW_M", "GAMMA", "H_MIN_M",
           "H_MAX_M", "N_WINDOWS"]

#: ICI threshold: half-width of the confidence intervals in standard errors ([Katkovnik1999]
#: uses 1.5-3; 2.0 keeps a bend of 2 standard errors out of the window).
GAMMA = 2.5
#: Smallest and largest half-width of the fit window [m] and the number of windows between
#: (geometric). The smallest is half the smallest contact patch's lateral semi-axis (b =
#: 0.7-1.7 mm at the flange root of S1002 on 60E1 in the study's curve, 3.7-13 mm on the
#: tread): no patch feels the profile at a finer scale. It is raised to hold at least 2 points
#: on either side of a coarsely sampled file.
H_MIN_M = 0.5e-3
H_MAX_M = 6.0e-3
N_WINDOWS = 14
#: Noise below which a file is taken as computed, not measured [m]: no profile gauge resolves
#: 5 nm, and S1002 written to 1 nm (noise 0.3 nm) gives the wear of the analytic profile within
#: 0.07 % through the interpolating spline (docs/vehicle-track.md 11.9); such a file keeps the
#: spline through its points, where the smallest window would smooth a sharp flange tip by
#: half a micrometre.
EXACT_BELOW_M = 5e-9
#: Points over which the chosen window is median-filtered along the profile (odd).
ICI_FILTER = 9


@dataclass(frozen=True)
class ProfileSmoothing:
    """The smoothed profile at the file's points ``x`` [m]: height ``z`` [m], slope ``z1`` [-]
    and the Hertz curvature term ``z2`` (d2z/dx2 [1/m]); the noise ``sigma_m`` [m] it was
    smoothed for and the half-widths [m] ICI chose for the height and the curvature."""

    x: np.ndarray
    z: np.ndarray
    z1: np.ndarray
    z2: np.ndarray
    sigma_m: float
    window_height_m: np.ndarray
    window_curvature_m: np.ndarray

    def describe(self) -> str:
        """One line for a profile's ``source``: the noise and the windows used."""
        return (f"smoothed (local quadratic, adaptive window [Katkovnik1999]: noise "
                f"{self.sigma_m * 1e6:.3g} um, height over "
                f"{np.median(self.window_height_m) * 2e3:.2g} mm, curvature over "
                f"{np.median(self.window_curvature_m) * 2e3:.2g} mm, medians)")


def noise_sigma_m(x: np.ndarray, z: np.ndarray) -> float:
    """Noise standard deviation [m] of the points (x, z) (x strictly increasing), from
    difference-based pseudo-residuals [Gasser1986]: each point's distance from the cubic through
    its two neighbours on either side, e_i = z_i - sum_j w_ij z_j (Lagrange weights w_ij, j =
    i-2, i-1, i+1, i+2), which a profile's own shape (up to its third derivative) does not
    enter; for independent errors Var(e_i) = sigma^2 (1 + sum_j w_ij^2). sigma = 1.4826 median
    |e_i| / sqrt(1 + sum_j w_ij^2) (the median keeps the profile's few sharp bends out)."""
    x = np.asarray(x, dtype=float)
    z = np.asarray(z, dtype=float)
    if x.size < 5:
        return 0.0
    xi = x[2:-2]
    nb = [x[:-4], x[1:-3], x[3:-1], x[4:]]
    zb = [z[:-4], z[1:-3], z[3:-1], z[4:]]
    e = z[2:-2].copy()
    norm = np.ones_like(xi)
    for j in range(4):
        w = np.ones_like(xi)
        for m in range(4):
            if m != j:
                w *= (xi - nb[m]) / (nb[j] - nb[m])
        e -= w * zb[j]
        norm += w * w
    return float(1.4826 * np.median(np.abs(e) / np.sqrt(norm)))


@njit(cache=True)
def _solve3(m00, m01, m02, m11, m12, m22, r0, r1, r2):
    """Symmetric 3 x 3 solve by the adjugate: (c0, c1, c2) and the diagonal of the inverse."""
    a00 = m11 * m22 - m12 * m12
    a01 = m02 * m12 - m01 * m22
    a02 = m01 * m12 - m02 * m11
    det = m00 * a00 + m01 * a01 + m02 * a02
    if not det > 0.0:
        return False, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0
    a11 = m00 * m22 - m02 * m02
    a12 = m01 * m02 - m00 * m12
    a22 = m00 * m11 - m01 * m01
    c0 = (a00 * r0 + a01 * r1 + a02 * r2) / det
    c1 = (a01 * r0 + a11 * r1 + a12 * r2) / det
    c2 = (a02 * r0 + a12 * r1 + a22 * r2) / det
    return True, c0, c1, c2, a00 / det, a11 / det, a22 / det


@njit(cache=True)
def _add_point(mom, d, v):
    """Accumulate the point (d, v) into the moments [sum d^0..d^4, sum v d^0..d^2]."""
    d2 = d * d
    mom[0] += 1.0
    mom[1] += d
    mom[2] += d2
    mom[3] += d2 * d
    mom[4] += d2 * d2
    mom[5] += v
    mom[6] += d * v
    mom[7] += d2 * v


@njit(cache=True)
def _local(x, z, i, j, cs, sn, scale):
    """Point j in the frame of point i turned by the tangent (cs, sn): (tangential, normal)
    coordinates, the first scaled by ``scale``."""
    dx = x[j] - x[i]
    dz = z[j] - z[i]
    return (dx * cs + dz * sn) / scale, dz * cs - dx * sn


@njit(cache=True)
def _lpa_fits(x, z, cos_t, sin_t, hs, est, var):
    """For every point i and half-width hs[k]: the least-squares quadratic of the normal offset
    against the tangential coordinate in the frame of i turned by (cos_t[i], sin_t[i]) (no
    turn: z - z_i against x - x_i), over the points within hs[k] along the tangent. Writes the
    coefficients (c0, c1, c2) to est[i, k] and the diagonal of (X^T X)^-1 to var[i, k] (NaN
    where the window holds fewer than five points). The moments accumulate as the window
    widens, so each point costs one pass over its widest window."""
    n = x.size
    nh = hs.size
    scale = hs[nh - 1]
    mom = np.zeros(8)
    for i in range(n):
        cs = cos_t[i]
        sn = sin_t[i]
        mom[:] = 0.0
        mom[0] = 1.0  # the point itself, at (0, 0)
        lo = i
        hi = i
        for k in range(nh):
            h = hs[k] / scale
            while lo > 0:
                d, v = _local(x, z, i, lo - 1, cs, sn, scale)
                if -d > h:
                    break
                lo -= 1
                _add_point(mom, d, v)
            while hi < n - 1:
                d, v = _local(x, z, i, hi + 1, cs, sn, scale)
                if d > h:
                    break
                hi += 1
                _add_point(mom, d, v)
            ok = False
            if hi - lo >= 4:
                ok, c0, c1, c2, v0, v1, v2 = _solve3(mom[0], mom[1], mom[2], mom[2], mom[3],
                                                     mom[4], mom[5], mom[6], mom[7])
            if not ok:
                est[i, k, :] = np.nan
                var[i, k, :] = np.nan
                continue
            est[i, k, 0] = c0
            est[i, k, 1] = c1 / scale
            est[i, k, 2] = c2 / (scale * scale)
            var[i, k, 0] = max(v0, 0.0)
            var[i, k, 1] = max(v1, 0.0) / (scale * scale)
            var[i, k, 2] = max(v2, 0.0) / scale ** 4


def _ici(est: np.ndarray, var: np.ndarray, sigma: float, gamma: float,
         hs: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """ICI for each point and coefficient (module docstring), then the chosen window index
    median-filtered along the profile over ``ICI_FILTER`` points, so that a single early stop
    (a chance miss of the intervals, which 14 windows make likely somewhere on a profile of a
    thousand points) takes the window of its neighbours [Katkovnik1999]: the estimates (n, 3)
    and the chosen half-widths (n, 3)."""
    from scipy.ndimage import median_filter

    se = sigma * np.sqrt(var)
    lo = np.fmax.accumulate(np.where(np.isnan(est), -np.inf, est - gamma * se), axis=1)
    up = np.fmin.accumulate(np.where(np.isnan(est), np.inf, est + gamma * se), axis=1)
    valid = ~np.isnan(est)
    agree = np.logical_and.accumulate((lo <= up) | ~valid, axis=1) & valid
    nh = est.shape[1]
    last = np.where(agree.any(axis=1), nh - 1 - np.argmax(agree[:, ::-1, :], axis=1), 0)
    k = median_filter(last, size=(ICI_FILTER, 1), mode="nearest")
    first_valid = np.argmax(valid, axis=1)
    k = np.maximum(k, first_valid)
    pick = np.take_along_axis(est, k[:, None, :], axis=1)[:, 0, :]
    return np.nan_to_num(pick), hs[k]


def smooth_profile_points(x: np.ndarray, z: np.ndarray, *, sigma_m: float | None = None,
                          gamma: float | None = None) -> ProfileSmoothing:
    """Height, slope and Hertz curvature term of the profile through the points (x, z) [m]
    (x strictly increasing), smoothed as the module docstring says; ``sigma_m`` the noise
    [m] (default: estimated, :func:`noise_sigma_m`)."""
    x = np.ascontiguousarray(x, dtype=float)
    z = np.ascontiguousarray(z, dtype=float)
    sigma = noise_sigma_m(x, z) if sigma_m is None else float(sigma_m)
    gamma = GAMMA if gamma is None else float(gamma)
    spacing = float(np.median(np.diff(x))) if x.size > 1 else H_MIN_M
    h_min = max(H_MIN_M, 2.05 * spacing)
    h_max = max(H_MAX_M, 2.0 * h_min)
    hs = np.geomspace(h_min, h_max, N_WINDOWS)
    est = np.zeros((x.size, hs.size, 3))
    var = np.zeros((x.size, hs.size, 3))
    # pass 1: height and slope, z - z_i against x - x_i
    _lpa_fits(x, z, np.ones(x.size), np.zeros(x.size), hs, est, var)
    geo, win = _ici(est, var, sigma, float(gamma), hs)
    zs = z + geo[:, 0]
    slope = geo[:, 1]
    # pass 2: the curvature in each point's tangent frame (the fit window along the surface,
    # so that a steep flank is fitted like a flat tread), then as d2z/dx2 at the slope
    turn = 1.0 / np.sqrt(1.0 + slope * slope)
    _lpa_fits(x, z, turn, slope * turn, hs, est, var)
    cur, win2 = _ici(est, var, sigma, float(gamma), hs)
    kappa = 2.0 * cur[:, 2] / (1.0 + cur[:, 1] ** 2) ** 1.5
    z2 = kappa * (1.0 + slope * slope) ** 1.5
    return ProfileSmoothing(x, zs, slope, z2, sigma, win[:, 0].copy(), win2[:, 2].copy())


def measured_smoothing(x: np.ndarray, z: np.ndarray) -> ProfileSmoothing | None:
    """The smoothing of a file's points, or None for a computed profile (noise below
    :data:`EXACT_BELOW_M`: the interpolating spline is kept)."""
    sigma = noise_sigma_m(x, z)
    if sigma < EXACT_BELOW_M:
        return None
    return smooth_profile_points(x, z, sigma_m=sigma)
