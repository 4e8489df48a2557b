"""Wear: T-gamma, the USFD and BRR wear functions, and the wear distribution over a wheel profile.

T-gamma ([GENSYS-doc]; study eq. 10 [Study]): the energy the creep forces dissipate per metre
rolled, Tgamma = |Fx xi| + |Fy eta| (+ |Mz phi| on request) [N]. The absolute values make it
>= 0 whatever the sign convention; with Kalker's convention (forces oppose slip) and no spin it
equals -(Fx xi + Fy eta).

USFD wear function (Lewis & Dwyer-Joyce 2004; Braghin, Lewis, Dwyer-Joyce & Bruni, Wear 261,
2006 [Braghin2006], as coded in [USFD-code]; docs/references.md): wear rate K [ug/(m mm^2)]
(mass lost per metre rolled per mm^2 of contact) against the wear index I = Tgamma/A [N/mm^2]:

    mild          I < 10.4          K = 5.3 I
    severe        10.4 <= I <= 77.2 K = 55.0
    catastrophic  I > 77.2          K = max(55.0, 61.9 I - 4778.7)

**Discontinuity choice (pinned by tests):** the published catastrophic line gives about 0 at
77.2 and exceeds 55 only above I = 4833.7/61.9 = 78.089 N/mm^2. railwear keeps the plateau
55 until the line crosses it (the ``max``), so K(I) is continuous and non-decreasing above 10.4;
a literal reading would make the wear rate drop by two orders of magnitude when the index rises
past 77.2, which is unphysical. At 10.4 the mild line gives 55.12 and the plateau 55.0 (a 0.2 %
step down is kept, as published: K(10.4) = 55.0).

BRR function (Pearce & Sherratt, Wear 144, 1991 [PearceSherratt1991]; **[unverified]**), patch
level: wear rate [ug/m] against the patch's Tgamma [N]: 0.25 Tgamma below 100 N, 25.0 up to
200 N, 1.19 Tgamma - 154 above.

Wear distribution (the study's Hertz-FaStrip-USFD method): for each contact patch of a history
(position on the wheel profile, contact angle, ellipse, creepages, normal force, mu, travelled
distance ds per sample) the local frictional work of FaStrip (or FASTSIM) on its strip grid
(``ContactSolution.work`` [N/m^2 per metre rolled], summing to the patch's creep-force
dissipation, see :mod:`railwear.contact.fastsim`) gives the local USFD index
I = work x 1e-6 [N/mm^2], the local wear rate K and the mass removed per element,
dm = K dA ds. Mass bookkeeping (stated):

* a strip of the patch at contact-plane lateral offset y_j (width dy) lies on the wheel profile
  along the profile arc; its lateral wheel coordinate is S = S_c + sigma y_j cos(delta), with
  S_c the patch centre, delta the contact angle (the angle of the contact plane to the wheel
  axis, so that dS = cos(delta) dy), sigma = +1 for the left wheel and -1 for the right wheel
  (contact-plane y points to the left, track-frame y; left wheel S = y - y_tape, right wheel
  S = -y - y_tape, docs/nomenclature.md);
* the strip's volume dm/rho is spread uniformly over its S-interval of width cos(delta) dy and
  around the whole wheel circumference 2 pi r0 (the wheel turns, every point of the running
  circle passes the patch);
* the result is the **radial** depth Delta r(S) [m] averaged around the circumference (the
  change of the profile height F(S) of docs/nomenclature.md); the depth normal to the surface is
  Delta r cos(delta). Hence rho 2 pi r0 integral Delta r dS = sum of the patch masses exactly
  (the conservation test), for the part of the strips inside the grid; mass falling outside the
  grid is reported.
"""

from __future__ import annotations

import hashlib
import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numba import njit

from railwear.contact.fastrip import _fastrip_core, fastrip_forces_many, fastrip_solution
from railwear.contact.fastsim import (
    MAP_WORK,
    N_MAPS,
    _fastsim_core,
    fastsim_forces_many,
    fastsim_solution,
)
from railwear.contact.kalker import check_patch, linear_forces
from railwear.contact.polach import polach_forces_many
from railwear.conventions import CreepModel
from railwear.errors import InputError, require_choice, require_range
from railwear.provenance import provenance

#: creep-force methods of the ``railwear creep`` interface
METHODS = ("linear", "fastsim", "fastsim-elliptic", "fastrip", "polach")

#: steel density used by the wear functions' depth conversion [kg/m^3] (7.8 mg/mm^3)
STEEL_DENSITY_KG_M3 = 7800.0

USFD_MILD_LIMIT_N_MM2 = 10.4
USFD_SEVERE_LIMIT_N_MM2 = 77.2
USFD_SEVERE_RATE = 55.0


# --------------------------------------------------------------------------------------------
# T-gamma and the wear functions
# --------------------------------------------------------------------------------------------


def tgamma(fx, fy, xi, eta, mz=0.0, phi=0.0, include_spin: bool = False):
    """Wear number T-gamma = |Fx xi| + |Fy eta| (+ |Mz phi|) [N] ([GENSYS-doc]; [Study] eq. 10).

    fx, fy [N], xi, eta [-], mz [N m], phi [1/m]; scalars or arrays (broadcast). Always >= 0.
    """
    out = np.abs(np.multiply(fx, xi)) + np.abs(np.multiply(fy, eta))
    if include_spin:
        out = out + np.abs(np.multiply(mz, phi))
    return float(out) if np.ndim(out) == 0 else out


@njit(cache=True)
def usfd_rate_scalar(index_n_mm2: float) -> float:
    """USFD wear rate K [ug/(m mm^2)] at wear index Tgamma/A [N/mm^2] (module docstring)."""
    i = index_n_mm2
    if i <= 0.0:
        return 0.0
    if i < USFD_MILD_LIMIT_N_MM2:
        return 5.3 * i
    if i <= USFD_SEVERE_LIMIT_N_MM2:
        return USFD_SEVERE_RATE
    return max(USFD_SEVERE_RATE, 61.9 * i - 4778.7)


def usfd_wear_rate(index_n_mm2):
    """USFD wear rate K [ug/(m mm^2)] for wear index Tgamma/A [N/mm^2] (scalar or array).

    Regimes of Braghin et al. (2006); above 77.2 N/mm^2 K = max(55, 61.9 I - 4778.7) (the
    discontinuity choice of the module docstring). Negative or zero index gives 0.
    """
    i = np.asarray(index_n_mm2, dtype=float)
    k = np.where(
        i < USFD_MILD_LIMIT_N_MM2,
        5.3 * i,
        np.where(i <= USFD_SEVERE_LIMIT_N_MM2, USFD_SEVERE_RATE,
                 np.maximum(USFD_SEVERE_RATE, 61.9 * i - 4778.7)),
    )
    k = np.where(i > 0.0, k, 0.0)
    return float(k) if k.ndim == 0 else k


@njit(cache=True)
def brr_rate_scalar(tgamma_n: float) -> float:
    """BRR wear rate [ug/m] per patch at T-gamma [N] (Pearce & Sherratt 1991, [unverified])."""
    t = tgamma_n
    if t <= 0.0:
        return 0.0
    if t < 100.0:
        return 0.25 * t
    if t < 200.0:
        return 25.0
    return 1.19 * t - 154.0


def brr_wear_rate(tgamma_n):
    """BRR wear rate [ug/m] (mass per metre rolled, per patch) at patch T-gamma [N]."""
    t = np.asarray(tgamma_n, dtype=float)
    k = np.where(t < 100.0, 0.25 * t, np.where(t < 200.0, 25.0, 1.19 * t - 154.0))
    k = np.where(t > 0.0, k, 0.0)
    return float(k) if k.ndim == 0 else k


def depth_per_passage_m(rate_ug_m_mm2: float, length_m: float,
                        density_kg_m3: float = STEEL_DENSITY_KG_M3) -> float:
    """Depth removed from a wheel strip per passage through the patch [m] (K of [Braghin2006]).

    depth = K dx / rho summed along the strip; K [ug/(m mm^2)] = 1e-3 kg/(m m^2), dx [m].
    Example: K = 55, 10 mm patch length, rho 7800 kg/m^3 -> 7.05e-8 m (71 nm).
    """
    return rate_ug_m_mm2 * 1e-3 * length_m / density_kg_m3


# --------------------------------------------------------------------------------------------
# Dispatch over the creep-force methods (validated, user-facing)
# --------------------------------------------------------------------------------------------


def creep_forces(
    method: str, a_m: float, b_m: float, fn_n: float, g_pa: float, nu: float, mu: float,
    xi: float, eta: float, phi_per_m: float, nx: int = 20, ny: int = 20,
) -> tuple[float, float, float]:
    """Creep forces (Fx [N], Fy [N], Mz [N m]) of one patch by ``method`` (one of METHODS).

    Validated entry for user code and the CLI; the hot kernels are the modules' ``*_forces``.
    """
    fx, fy, mz = creep_forces_many(method, a_m, b_m, fn_n, g_pa, nu, mu, xi, eta, phi_per_m,
                                   nx=nx, ny=ny)
    return float(fx[0]), float(fy[0]), float(mz[0])


def creep_forces_many(
    method: str, a_m, b_m, fn_n, g_pa, nu, mu, xi, eta, phi_per_m, nx: int = 20, ny: int = 20,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Vectorised creep forces over arrays of patches (inputs broadcast to a common 1-D shape).

    Returns arrays (Fx [N], Fy [N], Mz [N m]). Inputs are validated (all of them, vectorised),
    then the compiled ``*_forces_many`` loop of the method runs over the patches.
    """
    require_choice("method", method, METHODS)
    arrs = np.broadcast_arrays(*(np.atleast_1d(np.asarray(v, dtype=float)) for v in
                                 (a_m, b_m, fn_n, g_pa, nu, mu, xi, eta, phi_per_m)))
    arrs = [np.ascontiguousarray(v.ravel()) for v in arrs]
    _check_many(arrs, nx, ny)
    a, b, fn, g, v, m, x, e, p = arrs
    if method == "linear":
        fx, fy, mz = _linear_many(a, b, g, v, x, e, p)
    elif method in ("fastsim", "fastsim-elliptic"):
        fx, fy, mz = fastsim_forces_many(a, b, fn, g, v, m, x, e, p, int(nx), int(ny),
                                         method == "fastsim-elliptic")
    elif method == "fastrip":
        fx, fy, mz = fastrip_forces_many(a, b, fn, g, v, m, x, e, p, int(nx), int(ny))
    else:
        fx, fy, mz = polach_forces_many(a, b, fn, g, v, m, x, e, p)
    return fx, fy, mz


@njit(cache=True)
def _linear_many(a, b, g, nu, xi, eta, phi):
    n = a.shape[0]
    fx = np.empty(n)
    fy = np.empty(n)
    mz = np.empty(n)
    for k in range(n):
        fx[k], fy[k], mz[k] = linear_forces(a[k], b[k], g[k], nu[k], xi[k], eta[k], phi[k])
    return fx, fy, mz


def _check_many(arrs, nx, ny) -> None:
    names = ("a_m", "b_m", "fn_n", "g_pa", "nu", "mu", "xi", "eta", "phi_per_m")
    # find the first offending patch and let check_patch word the message
    a, b, fn, g, v, m, x, e, p = arrs
    ok = (
        np.isfinite(np.stack(arrs)).all(axis=0)
        & (a > 0) & (a <= 0.5) & (b > 0) & (b <= 0.5) & (fn >= 0) & (g > 0)
        & (v >= 0) & (v <= 0.5) & (m > 0)
    )
    if not ok.all():
        k = int(np.flatnonzero(~ok)[0])
        try:
            check_patch(*(float(arr[k]) for arr in arrs))
        except InputError as exc:
            raise InputError(f"patch {k}: {exc}") from None
        values = {nm: float(r[k]) for nm, r in zip(names, arrs, strict=True)}
        raise InputError(f"patch {k}: invalid input {values}")
    check_patch(a[0], b[0], fn[0], g[0], v[0], m[0], x[0], e[0], p[0], nx, ny)


# --------------------------------------------------------------------------------------------
# Wear distribution over the wheel profile
# --------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class WearDistribution:
    """Material removed from a wheel (or a rail) over a patch history, on a lateral grid of the
    profile.

    ``depth_m[k]`` is the radial depth [m] (change of the profile height F(S)) averaged around
    the circumference, in the bin ``s_edges_m[k] .. s_edges_m[k+1]`` of the wheel coordinate S
    [m] (docs/nomenclature.md). ``patch_mass_kg`` is the mass removed by each sample;
    ``mass_outside_kg`` the part that fell outside the grid.
    """

    s_edges_m: np.ndarray
    depth_m: np.ndarray
    patch_mass_kg: np.ndarray
    mass_outside_kg: float
    wheel_radius_m: float
    density_kg_m3: float
    method: str
    wear_function: str
    provenance: dict = field(default_factory=dict)
    #: the length the worn volume is spread along [m]: the wheel's circumference 2 pi r0, or
    #: for a rail (:func:`rail_wear_distribution`) the length of rail the history covers
    spread_length_m: float = 0.0

    @property
    def s_centres_m(self) -> np.ndarray:
        return 0.5 * (self.s_edges_m[1:] + self.s_edges_m[:-1])

    @property
    def depth_mm(self) -> np.ndarray:
        return self.depth_m * 1e3

    @property
    def total_mass_kg(self) -> float:
        return float(np.sum(self.patch_mass_kg))

    def grid_mass_kg(self) -> float:
        """rho L sum(depth dS): the mass the depth profile represents [kg], L the spread length
        (2 pi r0 for a wheel)."""
        ds = np.diff(self.s_edges_m)
        length = self.spread_length_m or 2.0 * math.pi * self.wheel_radius_m
        return float(self.density_kg_m3 * length * np.sum(self.depth_m * ds))


@njit(cache=True)
def _scatter(edges, depth, s_lo, s_hi, volume, circumference) -> float:
    """Spread ``volume`` uniformly over [s_lo, s_hi] into radial depth per bin; returns the
    volume that fell outside the grid."""
    width = s_hi - s_lo
    nb = edges.shape[0] - 1
    if width <= 0.0:
        k = np.searchsorted(edges, s_lo, side="right") - 1
        if 0 <= k < nb:
            depth[k] += volume / (circumference * (edges[k + 1] - edges[k]))
            return 0.0
        return volume
    inside = 0.0
    k = np.searchsorted(edges, s_lo, side="right") - 1
    if k < 0:
        k = 0
    while k < nb and edges[k] < s_hi:
        lo = max(s_lo, edges[k])
        hi = min(s_hi, edges[k + 1])
        if hi > lo:
            v = volume * (hi - lo) / width
            depth[k] += v / (circumference * (edges[k + 1] - edges[k]))
            inside += v
        k += 1
    return volume - inside


@njit(cache=True)
def _wear_accumulate(
    method: int, elliptic: bool, edges, s_c, delta, a, b, fn, g, nu, mu, xi, eta, phi, ds,
    nx: int, ny: int, side: float, spread_m: float, density: float, brr: bool,
    depth, patch_mass,
) -> float:
    """Compiled loop of :func:`wear_distribution` (``method`` the creep model's code,
    :data:`WEAR_METHODS`: FaStrip or FASTSIM, with ``elliptic`` its elliptic bound). Fills
    depth [m] and patch_mass [kg]; returns the mass outside the grid. ``spread_m``: the length
    the worn volume is spread along (a wheel's circumference, or the length of rail the
    history covers)."""
    maps = np.empty((N_MAPS, ny, nx))
    strip_mass = np.empty(ny)
    circ = spread_m
    outside = 0.0
    for k in range(s_c.shape[0]):
        if method == _FASTRIP_CODE:
            fx, fy, _ = _fastrip_core(a[k], b[k], fn[k], g[k], nu[k], mu[k], xi[k], eta[k],
                                      phi[k], nx, ny, True, maps)
        else:
            fx, fy, _ = _fastsim_core(a[k], b[k], fn[k], g[k], nu[k], mu[k], xi[k], eta[k],
                                      phi[k], nx, ny, elliptic, True, maps)
        dy = 2.0 * b[k] / ny
        total = 0.0
        for j in range(ny):
            y = -b[k] + (j + 0.5) * dy
            aj = a[k] * math.sqrt(max(0.0, 1.0 - (y / b[k]) ** 2))
            da = 2.0 * aj / nx * dy
            sm = 0.0
            for i in range(nx):
                w = maps[MAP_WORK, j, i]
                if w <= 0.0:
                    continue
                if brr:
                    sm += w * da  # weight only, scaled below
                else:
                    # K [ug/(m mm^2)] * 1e-3 -> [kg/(m m^2)]; times area [m^2] and ds [m]
                    sm += usfd_rate_scalar(w * 1e-6) * 1e-3 * da * ds[k]
            strip_mass[j] = sm
            total += sm
        if brr:
            tg = abs(fx * xi[k]) + abs(fy * eta[k])
            m_patch = brr_rate_scalar(tg) * 1e-9 * ds[k]
            if total > 0.0:
                for j in range(ny):
                    strip_mass[j] *= m_patch / total
            total = m_patch if total > 0.0 else 0.0
        patch_mass[k] = total
        cosd = math.cos(delta[k])
        for j in range(ny):
            if strip_mass[j] <= 0.0:
                continue
            y = -b[k] + (j + 0.5) * dy
            s1 = s_c[k] + side * cosd * (y - 0.5 * dy)
            s2 = s_c[k] + side * cosd * (y + 0.5 * dy)
            lo = min(s1, s2)
            hi = max(s1, s2)
            vol = strip_mass[j] / density
            outside += _scatter(edges, depth, lo, hi, vol, circ) * density
    return outside


#: the strip-march methods of the wear distribution: (creep model of the march, its code in
#: ``railwear.conventions.CreepModel``; FASTSIM's elliptic traction bound instead of its
#: parabolic one)
WEAR_METHODS = {"fastrip": (CreepModel.FASTRIP, False), "fastsim": (CreepModel.FASTSIM, False),
                "fastsim-elliptic": (CreepModel.FASTSIM, True)}
_FASTRIP_CODE = int(CreepModel.FASTRIP)


def wear_distribution(
    s_edges_m,
    wheel_s_m,
    contact_angle_rad,
    a_m,
    b_m,
    fn_n,
    xi,
    eta,
    phi_per_m,
    mu,
    distance_m,
    *,
    g_pa: float,
    nu: float,
    wheel_radius_m: float,
    side: str = "left",
    method: str = "fastrip",
    wear_function: str = "usfd",
    nx: int = 20,
    ny: int = 20,
    density_kg_m3: float = STEEL_DENSITY_KG_M3,
) -> WearDistribution:
    """Wear distribution over the wheel profile from a history of contact patches.

    Per sample k: patch centre S_c = wheel_s_m[k] on the wheel profile [m], contact angle
    [rad], semi-axes a, b [m], normal force [N], creepages xi, eta [-], phi [1/m], mu, and the
    distance travelled during the sample [m]. g_pa [Pa], nu: material; wheel_radius_m: nominal
    rolling radius r0 (circumference bookkeeping); side: "left" or "right" wheel (direction of
    S relative to the contact-plane y). method: "fastrip" (the study's Hertz-FaStrip-USFD) or
    "fastsim"/"fastsim-elliptic"; wear_function "usfd" (local) or "brr" (patch rate spread over
    the patch in proportion to the local frictional work). Mass bookkeeping: module docstring.
    """
    r0 = require_range("wheel_radius_m", wheel_radius_m, 0.05, 2.0, "m",
                       hint="radius in metres, 0.46 for a 920 mm wheel")
    return _distribution(
        "wheel_s_m", (-0.2, 0.2), s_edges_m,
        (wheel_s_m, contact_angle_rad, a_m, b_m, fn_n, xi, eta, phi_per_m, mu, distance_m),
        g_pa=g_pa, nu=nu, side=side, method=method, wear_function=wear_function, nx=nx, ny=ny,
        density_kg_m3=density_kg_m3, spread=lambda ds: 2.0 * math.pi * r0, wheel_radius_m=r0)


def rail_wear_distribution(
    u_edges_m,
    rail_u_m,
    contact_angle_rad,
    a_m,
    b_m,
    fn_n,
    xi,
    eta,
    phi_per_m,
    mu,
    distance_m,
    *,
    g_pa: float,
    nu: float,
    side: str = "left",
    method: str = "fastrip",
    wear_function: str = "usfd",
    nx: int = 20,
    ny: int = 20,
    density_kg_m3: float = STEEL_DENSITY_KG_M3,
) -> WearDistribution:
    """Wear distribution over a **rail** profile from the same patch history: the rail's side
    of each contact (one frictional work, shared by the two bodies).

    As :func:`wear_distribution`, with the patch centre given in the rail profile's own lateral
    coordinate ``rail_u_m`` [m] (that of its file or definition; it increases toward the
    field side in the side-local frame, as the wheel's S does, so ``side`` keeps its meaning)
    and one change of bookkeeping: a rail point is under a given wheel once, so the volume worn
    over the distance ds of a sample is spread along that length of rail, not around a wheel.
    The depth ``depth_m`` [m] is the change of the rail's height averaged along the rail the
    history covers (sum of ``distance_m``), per passage of the wheel(s) whose patches are given.
    The wear function is the one named: the USFD function was measured on R8T wheel against
    UIC60 900A rail discs and is applied to the rail as to the wheel ([L]: a rail-steel
    function, e.g. for R260, is not in the references).
    """
    return _distribution(
        "rail_u_m", (-0.1, 0.1), u_edges_m,
        (rail_u_m, contact_angle_rad, a_m, b_m, fn_n, xi, eta, phi_per_m, mu, distance_m),
        g_pa=g_pa, nu=nu, side=side, method=method, wear_function=wear_function, nx=nx, ny=ny,
        density_kg_m3=density_kg_m3, spread=lambda ds: float(np.sum(ds)), wheel_radius_m=0.0)


def _distribution(coord_name: str, coord_range: tuple[float, float], edges_m: Any,
                  columns: tuple, *, g_pa: float, nu: float, side: str, method: str,
                  wear_function: str, nx: int, ny: int, density_kg_m3: float,
                  spread: Any, wheel_radius_m: float) -> WearDistribution:
    """The checks and the compiled accumulation shared by the wheel's and the rail's
    distribution; ``spread(ds)`` the length the worn volume is spread along [m]."""
    require_choice("method", method, tuple(WEAR_METHODS))
    require_choice("wear_function", wear_function, ("usfd", "brr"))
    require_choice("side", side, ("left", "right"))
    rho = require_range("density_kg_m3", density_kg_m3, 0.0, None, "kg/m^3", lo_open=True)
    edge_name = "s_edges_m" if coord_name == "wheel_s_m" else "u_edges_m"
    edges = np.ascontiguousarray(np.asarray(edges_m, dtype=float).ravel())
    if edges.size < 2 or not np.all(np.isfinite(edges)) or np.any(np.diff(edges) <= 0):
        raise InputError(f"{edge_name}: expected at least 2 finite, strictly increasing bin "
                         "edges in metres")
    cols = np.broadcast_arrays(*(np.atleast_1d(np.asarray(v, dtype=float)) for v in columns))
    s_c, delta, a, b, fn, x, e, p, m, ds = (np.ascontiguousarray(c.ravel()) for c in cols)
    n = s_c.size
    g = np.full(n, require_range("g_pa", g_pa, 0.0, None, "Pa", lo_open=True))
    v = np.full(n, require_range("nu", nu, 0.0, 0.5))
    _check_many([a, b, fn, g, v, m, x, e, p], nx, ny)
    for name, arr, lo, hi in ((coord_name, s_c, *coord_range),
                              ("contact_angle_rad", delta, -1.5, 1.5),
                              ("distance_m", ds, 0.0, None)):
        bad = ~np.isfinite(arr) | (arr < lo) | ((arr > hi) if hi is not None else False)
        if bad.any():
            k = int(np.flatnonzero(bad)[0])
            require_range(f"{name}[{k}]", arr[k], lo, hi)
    length = float(spread(ds))
    if not length > 0.0:
        raise InputError("distance_m: the history covers no distance (sum of distance_m is 0)")
    depth = np.zeros(edges.size - 1)
    patch_mass = np.zeros(n)
    code, elliptic = WEAR_METHODS[method]
    outside = _wear_accumulate(int(code), elliptic, edges, s_c, delta, a, b, fn, g, v, m, x,
                               e, p, ds, int(nx), int(ny), 1.0 if side == "left" else -1.0,
                               length, rho, wear_function == "brr", depth, patch_mass)
    digest = hashlib.sha256()
    for arr in (edges, s_c, delta, a, b, fn, x, e, p, m, ds):
        digest.update(np.ascontiguousarray(arr, dtype=float).tobytes())
    body = ({"wheel_radius_m": wheel_radius_m} if coord_name == "wheel_s_m"
            else {"body": "rail", "rail_length_m": length})
    prov = provenance({"method": method, "wear_function": wear_function, "n_patches": n,
                       "nx": int(nx), "ny": int(ny), "g_pa": float(g_pa), "nu": float(nu),
                       **body, "density_kg_m3": rho, "side": side,
                       "history_sha256": digest.hexdigest()[:16]})
    return WearDistribution(edges, depth, patch_mass, float(outside), wheel_radius_m, rho,
                            method, wear_function, prov, spread_length_m=length)


def wear_distribution_reference(
    s_edges_m, wheel_s_m, contact_angle_rad, a_m, b_m, fn_n, xi, eta, phi_per_m, mu,
    distance_m, *, g_pa: float, nu: float, wheel_radius_m: float, side: str = "left",
    method: str = "fastrip", nx: int = 20, ny: int = 20,
    density_kg_m3: float = STEEL_DENSITY_KG_M3,
) -> tuple[np.ndarray, np.ndarray]:
    """Readable reference of :func:`wear_distribution` (USFD only): per patch the
    :class:`~railwear.contact.fastsim.ContactSolution` maps, NumPy wear rates, and a fine
    sub-sampling of each strip's S-interval (500 points) for the binning. Returns
    (depth_m per bin, mass_kg per patch)."""
    edges = np.asarray(s_edges_m, dtype=float)
    cols = np.broadcast_arrays(*(np.atleast_1d(np.asarray(v, dtype=float)) for v in
                                 (wheel_s_m, contact_angle_rad, a_m, b_m, fn_n, xi, eta,
                                  phi_per_m, mu, distance_m)))
    depth = np.zeros(edges.size - 1)
    masses = []
    sign = 1.0 if side == "left" else -1.0
    circ = 2 * math.pi * wheel_radius_m
    widths = np.diff(edges)
    for s_c, dl, a, b, fn, x, e, p, m, ds in zip(*(c.ravel() for c in cols), strict=True):
        if method == "fastrip":
            sol = fastrip_solution(a, b, fn, g_pa, nu, m, x, e, p, nx, ny)
        else:
            sol = fastsim_solution(a, b, fn, g_pa, nu, m, x, e, p, nx, ny,
                                   elliptic_bound=(method == "fastsim-elliptic"))
        rate = usfd_wear_rate(sol.work * 1e-6)  # [ug/(m mm^2)]
        strip_mass = np.sum(rate * 1e-3 * sol.area, axis=1) * ds  # [kg] per strip
        masses.append(strip_mass.sum())
        for j in range(ny):
            y = sol.y[j, 0]
            sub = y + (np.arange(500) + 0.5) / 500 * sol.dy - 0.5 * sol.dy
            s = s_c + sign * math.cos(dl) * sub
            vol = strip_mass[j] / density_kg_m3 / 500
            idx = np.searchsorted(edges, s, side="right") - 1
            ok = (idx >= 0) & (idx < depth.size)
            np.add.at(depth, idx[ok], vol / (circ * widths[idx[ok]]))
    return depth, np.array(masses)
