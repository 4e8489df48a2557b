"""FaStrip (Sichani, Enblom & Berg 2016, VSD 54(6):748-764): strip theory + FASTSIM directions.

Steps (as implemented in CONTACT ``original_fastrip`` [CONTACT]; docs/references.md), Hertzian
patch, steady rolling, leading edge at x = +a(y) (same convention as :mod:`fastsim`):

1. p0 = 1.5 Fn/(pi a b); Kalker C11, C22, C23 at a/b; flexibilities L1, L2, L3.
2. Heuristic normal-force compensation for the FASTSIM pass: Fn_mod = (1 + (1 - a/b)^4) Fn if
   a/b < 1, with the parabolic bound p_n = (2 Fn_mod/(pi a b))(1 - x^2/a^2 - y^2/b^2).
3. Non-dimensional creepages of strip theory:
   xi* = -G 4(1-nu) C11 xi/(2 mu p0 pi^2), eta* = -G 4(1-nu) C22 eta/(2 mu p0 pi^2),
   phi* = -G 3 sqrt(ab) C23 phi/(2 mu p0 pi).
4. On each strip y_j, half-length a_j = a sqrt(1 - y_j^2/b^2), FASTSIM with three flexibilities
   along the strip gives the traction directions (if the first point already slips, the strip is
   repeated with the single weighted flexibility L).
5. Slip-zone parameter d_j = [sqrt(eta*^2 + (1-phi*^2)(xi* - phi* y_j/a)^2) + eta* phi*]
   /(1 - phi*^2) * a/(1-nu); full sliding if phi*^2 = 1 (division by zero), the root is not
   real, d_j < 0 or d_j >= a_j (no adhesion area left). Adhesion area x > -a_j + 2 d_j. For
   |phi*| > 1 numerator and denominator change sign together near |phi*| = 1, so d_j is
   continuous there and the strip may still adhere.
6. Adhesion area (strip theory), N = sqrt((xi* - phi* y_j/a)^2 + (eta* + phi* d_j/a)^2),
   kappa = (xi* - phi* y_j/a)/N, lambda = (eta* + phi* d_j/a)/N, lambda' = lambda - phi*:
   p_x = mu p0/a [kappa sqrt(a_j^2 - x^2) - kappa sqrt((a_j - d_j)^2 - (x - d_j)^2)],
   p_y = mu p0/a [lambda sqrt(a_j^2 - x^2) - lambda' sqrt((a_j - d_j)^2 - (x - d_j)^2)];
   slip area: |p| = mu p_n with the Hertzian p_n = (p0/a) sqrt(a_j^2 - x^2), direction of the
   FASTSIM traction of the same element.

Discretisation (railwear's choice): ``ny`` strips of width 2b/ny, ``nx`` equal cells per strip
(as :mod:`fastsim`). Forces are the exact integrals of the step-6 tractions along each strip
(closed forms for the adhesion area; slip cells integrate mu p_n exactly over the cell, with the
cell's FASTSIM direction), so the x-discretisation error lives only in the traction directions
and the strip sum in y (midpoint). The traction maps of :func:`fastrip_solution` are cell
averages; local slip and work in slip cells as in :mod:`fastsim` (step slip
s = w + L (p_i - p_{i-1})/dq with the single weighted flexibility, work -(p_{i-1} + p_i)/2 . s dq
clipped at >= 0, trailing-edge exit step), scaled per strip to the strip's dissipation
-sum p.w dA; zero in the strip-theory adhesion area.
"""

from __future__ import annotations

import math
from collections.abc import Iterator
from typing import NamedTuple

import numpy as np
from numba import njit
from scipy.integrate import quad

from railwear.contact.fastsim import (
    MAP_PN,
    MAP_PX,
    MAP_PY,
    MAP_WORK,
    MAP_X,
    N_MAPS,
    ContactSolution,
    _normalise_strip_work,
    _solution_from_maps,
    _step_work,
    _store_slip_cell,
)
from railwear.contact.kalker import (
    check_patch,
    flexibilities,
    flexibilities_from_coefficients,
    kalker_coefficients,
    weighted_flexibility,
)


@njit(cache=True)
def _circ(u: float) -> float:
    """Antiderivative of sqrt(1 - u^2): 0.5 (u sqrt(1-u^2) + asin u), u clipped to [-1, 1]."""
    if u >= 1.0:
        return 0.25 * math.pi
    if u <= -1.0:
        return -0.25 * math.pi
    return 0.5 * (u * math.sqrt(1.0 - u * u) + math.asin(u))


@njit(cache=True)
def _circ_mom(u: float) -> float:
    """Antiderivative of u sqrt(1 - u^2): -(1 - u^2)^1.5 / 3, u clipped to [-1, 1]."""
    if u >= 1.0 or u <= -1.0:
        return 0.0
    w = 1.0 - u * u
    return -w * math.sqrt(w) / 3.0


#: cell-edge antiderivatives for nx <= _NX_TABLE (edges u_k = 1 - 2k/nx depend on nx only), so
#: that the hot kernel needs no asin per cell edge: _CU[nx, k] = _circ(u_k), _CM[nx, k] =
#: _circ_mom(u_k); numba freezes these module-level arrays as constants.
_NX_TABLE = 64
#: strips per block of the forces-only march (_fastrip_spin): one block covers the simulation's
#: ny = 10 (two 8-wide vectors); 8 and 4 were slower at ny = 10 (more block overhead).
_LANES = 16
_CU = np.zeros((_NX_TABLE + 1, _NX_TABLE + 1))
_CM = np.zeros((_NX_TABLE + 1, _NX_TABLE + 1))
for _n in range(1, _NX_TABLE + 1):
    for _k in range(_n + 1):
        _CU[_n, _k] = _circ.py_func(1.0 - 2.0 * _k / _n)
        _CM[_n, _k] = _circ_mom.py_func(1.0 - 2.0 * _k / _n)


@njit(cache=True)
def _strip_fastsim(
    aj: float, y: float, a: float, b: float, nx: int, l1: float, l2: float, l3: float,
    xi: float, eta: float, phi: float, mu: float, pmod: float, ex: np.ndarray, ey: np.ndarray,
) -> bool:
    """FASTSIM along one strip (parabolic bound pmod (1 - x^2/a^2 - y^2/b^2)); fills the
    traction directions ex, ey (zero where the traction is zero). Returns True if the first
    element slips."""
    px = 0.0
    py = 0.0
    x_prev = aj
    first_slip = False
    rr = 1.0 - (y / b) ** 2
    for i in range(nx):
        u = 1.0 - (2.0 * i + 1.0) / nx
        x = aj * u
        dq = x_prev - x
        xm = 0.5 * (x_prev + x)
        tx = px - dq * (xi / l1 - y * phi / l3)
        ty = py - dq * (eta / l2 + xm * phi / l3)
        bound = mu * pmod * max(0.0, rr - (x / a) ** 2)
        t2 = tx * tx + ty * ty
        if t2 > bound * bound:
            tabs = math.sqrt(t2)
            px = tx * bound / tabs
            py = ty * bound / tabs
            if i == 0:
                first_slip = True
        else:
            px = tx
            py = ty
        pa = math.sqrt(px * px + py * py)
        if pa > 0.0:
            ex[i] = px / pa
            ey[i] = py / pa
        else:
            ex[i] = 0.0
            ey[i] = 0.0
        x_prev = x
    return first_slip


@njit(cache=True)
def _strip_parameters(a, b, fn, g_mod, nu, mu, xi, eta, phi):
    """FaStrip steps 1-3 ([Sichani2016] via [CONTACT]): flexibilities L1-L3 and the weighted L, peak
    pressure p0 = 1.5 Fn/(pi a b), the compensated parabolic bound 2 Fn_mod/(pi a b) with
    Fn_mod = (1 + (1 - a/b)^4) Fn for a/b < 1, mu p0, and the strip-theory creepages
    xi*, eta*, phi*. Shared by the maps and the forces-only kernels."""
    pi = math.pi
    aob = a / b
    c11, c22, c23, _ = kalker_coefficients(aob, nu)
    l1, l2, l3 = flexibilities_from_coefficients(c11, c22, c23, a, b, g_mod)
    lw = weighted_flexibility(l1, l2, l3, a, b, xi, eta, phi)
    p0 = 1.5 * fn / (pi * a * b)
    fn_mod = fn
    if aob < 1.0:
        fn_mod = (1.0 + (1.0 - aob) ** 4) * fn
    pmod = 2.0 * fn_mod / (pi * a * b)
    mp0 = mu * p0
    xs = -g_mod * 4.0 * (1.0 - nu) * c11 * xi / (2.0 * mp0 * pi * pi)
    es = -g_mod * 4.0 * (1.0 - nu) * c22 * eta / (2.0 * mp0 * pi * pi)
    ps = -g_mod * 3.0 * math.sqrt(a * b) * c23 * phi / (2.0 * mp0 * pi)
    return l1, l2, l3, lw, p0, pmod, mp0, xs, es, ps


# Complexity cap (C901) waived: compiled kernel (maps path): one strip loop with its cell cases,
# held to fastrip_reference by tests/contact/test_fastrip.py.
@njit(cache=True)
def _fastrip_maps(  # noqa: C901
    a: float, b: float, fn: float, g_mod: float, nu: float, mu: float,
    xi: float, eta: float, phi: float, nx: int, ny: int,
    store: bool, maps: np.ndarray,
) -> tuple[float, float, float]:
    """Strip-by-strip FaStrip that also fills ``maps`` when ``store`` (non-hot path)."""
    if store and (maps.shape[0] < N_MAPS or maps.shape[1] < ny or maps.shape[2] < nx):
        raise ValueError("maps must have shape (N_MAPS, ny, nx)")
    if fn <= 0.0:
        if store:
            maps[:] = 0.0
        return 0.0, 0.0, 0.0
    pi = math.pi
    l1, l2, l3, lw, p0, pmod, mp0, xs, es, ps = _strip_parameters(a, b, fn, g_mod, nu, mu, xi,
                                                                  eta, phi)
    # cell-edge antiderivatives (depend on nx only): edges u_k = 1 - 2k/nx, k = 0..nx
    cu = np.empty(nx + 1)
    cm = np.empty(nx + 1)
    for k in range(nx + 1):
        u = 1.0 - 2.0 * k / nx
        cu[k] = _circ(u)
        cm[k] = _circ_mom(u)
    ex = np.empty(nx)
    ey = np.empty(nx)
    dy = 2.0 * b / ny
    fx = 0.0
    fy = 0.0
    mz = 0.0
    for j in range(ny):
        y = -b + (j + 0.5) * dy
        aj = a * math.sqrt(max(0.0, 1.0 - (y / b) ** 2))
        dx = 2.0 * aj / nx
        if _strip_fastsim(aj, y, a, b, nx, l1, l2, l3, xi, eta, phi, mu, pmod, ex, ey):
            _strip_fastsim(aj, y, a, b, nx, lw, lw, lw, xi, eta, phi, mu, pmod, ex, ey)
        # strip theory (step 5)
        xe = xs - ps * y / a
        full = True
        d = 0.0
        den = 1.0 - ps * ps
        if den != 0.0:
            arg = es * es + den * xe * xe
            if arg >= 0.0:
                d = (math.sqrt(arg) + es * ps) / den * a / (1.0 - nu)
                full = d < 0.0 or d >= aj
        kap = 0.0
        lam = 0.0
        lamp = 0.0
        x0 = aj  # adhesion area is x0 < x <= aj
        if not full:
            x0 = 2.0 * d - aj
            nn = math.sqrt(xe * xe + (es + ps * d / a) ** 2)
            if nn > 0.0:
                kap = xe / nn
                lam = (es + ps * d / a) / nn
            lamp = lam - ps  # its definition also where the direction is 0/0 (N = 0)
        # adhesion area, exact integrals along the strip (per unit strip width)
        sfx = 0.0
        sfy = 0.0
        smz = 0.0
        c0 = 0.0
        m0 = 0.0
        if not full:
            u0 = x0 / aj
            c0 = _circ(u0)
            m0 = _circ_mom(u0)
            big = aj * aj * (0.25 * pi - c0)  # int_{x0}^{aj} sqrt(aj^2 - x^2) dx
            big_m = aj ** 3 * (0.0 - m0)  # int x sqrt(aj^2 - x^2) dx
            rad = aj - d
            small = 0.5 * pi * rad * rad  # int of the adhesion circle over its support
            small_m = d * small
            k = mp0 / a
            sfx += k * kap * (big - small)
            sfy += k * (lam * big - lamp * small)
            smz += k * (lam * big_m - lamp * small_m) - y * k * kap * (big - small)
        # slip cells: mu p_n integrated over the slip part of each cell, FASTSIM direction
        kk = mp0 / a * aj * aj
        for i in range(nx):
            xl = aj * (1.0 - 2.0 * (i + 1.0) / nx)
            if xl >= x0:
                continue
            xr = aj * (1.0 - 2.0 * i / nx)
            if xr <= x0:
                cint = cu[i] - cu[i + 1]
                mint = cm[i] - cm[i + 1]
            else:
                cint = c0 - cu[i + 1]
                mint = m0 - cm[i + 1]
            ux = ex[i]
            uy = ey[i]
            if ux == 0.0 and uy == 0.0:
                ux = kap
                uy = lam
            f_cell = kk * cint
            m_cell = kk * aj * mint
            sfx += f_cell * ux
            sfy += f_cell * uy
            smz += m_cell * uy - y * f_cell * ux
        fx += sfx * dy
        fy += sfy * dy
        mz += smz * dy
        if store:
            _store_strip(maps, j, aj, y, a, d, x0, full, kap, lam, lamp, mp0, p0, nx, dx, ex, ey,
                         lw, xi, eta, phi)
    return fx, fy, mz


@njit(cache=True)
def _slide_parameter(
    xe: float, es: float, ps: float, den: float, dfac: float, inv_a: float,
) -> tuple[bool, float, float, float, float]:
    """Step 5-6 of a strip with xi* - phi* y/a = xe: (real root, d, kappa, lambda, lambda')
    with d = (sqrt(eta*^2 + (1 - phi*^2) xe^2) + eta* phi*) dfac, dfac = a/((1-nu)(1-phi*^2)).
    kappa, lambda do not depend on a_j, so they are returned whether or not the strip slides."""
    ok = False
    d = 0.0
    kap = 0.0
    lam = 0.0
    lamp = 0.0
    if den != 0.0:
        arg = es * es + den * xe * xe
        if arg >= 0.0:
            ok = True
            d = (math.sqrt(arg) + es * ps) * dfac
            eb = es + ps * d * inv_a
            nn = math.sqrt(xe * xe + eb * eb)
            if nn > 0.0:
                r = 1.0 / nn
                kap = xe * r
                lam = eb * r
            lamp = lam - ps  # its definition also where the direction is 0/0 (N = 0)
    return ok, d, kap, lam, lamp


@njit(cache=True)
def _strip_adhesion(
    aj: float, inv_aj: float, y: float, ok: bool, d: float, kap: float, lam: float,
    lamp: float, k: float,
) -> tuple[float, float, float, float, float, float, float, float]:
    """Step 5-6 adhesion area of the strip (half-length aj, at y): (u0 = x0/aj, _circ(u0),
    _circ_mom(u0), kappa, lambda, and the strip's adhesion-area Fx, Fy, Mz per unit width).
    A fully sliding strip has u0 = 1, no adhesion force and kappa = lambda = 0."""
    if not ok or d < 0.0 or d >= aj:
        return 1.0, 0.25 * math.pi, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0
    u0 = (2.0 * d - aj) * inv_aj
    w0 = max(0.0, 1.0 - u0 * u0)
    sq = math.sqrt(w0)
    c0 = 0.5 * (u0 * sq + math.asin(min(1.0, max(-1.0, u0))))
    m0 = -w0 * sq / 3.0
    big = aj * aj * (0.25 * math.pi - c0)  # int_{x0}^{aj} sqrt(aj^2 - x^2) dx
    big_m = -aj * aj * aj * m0  # int_{x0}^{aj} x sqrt(aj^2 - x^2) dx
    rad = aj - d
    small = 0.5 * math.pi * rad * rad  # the adhesion circle over its support
    sfx = k * kap * (big - small)
    sfy = k * (lam * big - lamp * small)
    smz = k * (lam * big_m - lamp * d * small) - y * sfx
    return u0, c0, m0, kap, lam, sfx, sfy, smz


@njit(cache=True)
def _fastrip_nospin(
    a: float, b: float, mu: float, nu: float, xi: float, eta: float, nx: int, ny: int,
    l1: float, l2: float, lw: float, pmod: float, mp0: float, xs: float, es: float,
) -> tuple[float, float, float]:
    """Forces-only FaStrip for phi = 0: every strip's FASTSIM traction keeps the direction
    -w/|w| (no march), so the slip cells sum to the closed form mu p_n over [-a_j, x0]."""
    pi = math.pi
    dy = 2.0 * b / ny
    inv_b = 1.0 / b
    inv_nx = 1.0 / nx
    k = mp0 / a
    u_first = 1.0 - inv_nx
    sh0 = 1.0 - u_first * u_first
    # both branches of step 4 have a constant direction: three flexibilities or the weighted L
    wx3 = xi / l1
    we3 = eta / l2
    n3 = math.sqrt(wx3 * wx3 + we3 * we3)
    ux3 = 0.0
    uy3 = 0.0
    if n3 > 0.0:
        ux3 = -wx3 / n3
        uy3 = -we3 / n3
    wx1 = xi / lw
    we1 = eta / lw
    n1 = math.sqrt(wx1 * wx1 + we1 * we1)
    ux1 = 0.0
    uy1 = 0.0
    if n1 > 0.0:
        ux1 = -wx1 / n1
        uy1 = -we1 / n1
    # strip theory: xe = xi* on every strip, so d, kappa, lambda are shared
    den = 1.0
    ok, d, kap, lam, lamp = _slide_parameter(xs, es, 0.0, den, a / (1.0 - nu), 1.0 / a)
    fx = 0.0
    fy = 0.0
    mz = 0.0
    for j in range(ny):
        y = -b + (j + 0.5) * dy  # as the maps kernel: y is never rounded to exactly 0 there
        yb = y * inv_b
        rr = max(0.0, 1.0 - yb * yb)
        sr = math.sqrt(rr)
        aj = a * sr
        u0, c0, m0, kp, lm, sfx, sfy, smz = _strip_adhesion(aj, 1.0 / aj, y, ok, d, kap, lam,
                                                            lamp, k)
        # step 4: does the first element slip with three flexibilities?
        dq0 = aj * inv_nx
        b0 = mu * pmod * rr * sh0
        slip0 = dq0 * dq0 * n3 * n3 > b0 * b0
        ux = ux1 if slip0 else ux3
        uy = uy1 if slip0 else uy3
        # slip cells [-aj, x0]: int mu p_n = kk (c0 - _circ(-1)), moment kk aj m0
        kk = k * aj * aj
        f_s = kk * (c0 + 0.25 * pi)
        sfx += f_s * ux
        sfy += f_s * uy
        smz += kk * aj * m0 * uy - y * f_s * ux
        fx += sfx * dy
        fy += sfy * dy
        mz += smz * dy
    return fx, fy, mz


@njit(cache=True)
def _first_saturated_cell(
    i_s: int, aj: float, wx: float, we: float, wp: float, bp: float, inv_nx: float,
) -> int:
    """First cell (< i_s) where the FASTSIM march of the strip reaches its bound, else i_s
    (>= 0). Until then the march is the adhesion integral, whose value at a cell centre
    u = x/aj is |t| = aj (1 - u) |(wx, we + wp aj (1 + u)/2)| against the bound
    bp (1 - u^2): the test below is that comparison divided by (1 - u) > 0."""
    aj2 = aj * aj
    wx2 = wx * wx
    c = 0.5 * wp * aj
    i0 = 0
    while i0 < i_s:
        sc = 2.0 - (2.0 * i0 + 1.0) * inv_nx  # 1 + u of cell i0
        e = we + c * sc
        bs = bp * sc
        if aj2 * (wx2 + e * e) > bs * bs:
            break
        i0 += 1
    return max(i0, 0)


@njit(cache=True, inline="always")
def _block_march(work: np.ndarray, blk: int, nx: int, inv_nx: float) -> tuple[float, float, float]:
    """FASTSIM march of one block of _LANES strips (rows of ``wb``, module constant layout
    in :func:`_fastrip_spin`) from its start cell work[blk, 17, 0] to the trailing edge, with the
    slip-cell integrals of mu p_n in the march's directions: (sum over the block of the slip
    Fx, Fy, Mz per unit strip width). Strips inside, one SIMD vector op per field: the block
    has a constant width and its fields are rows of one array, so LLVM vectorises it."""
    i0 = int(work[blk, 17, 0])
    u_prev = 1.0
    if i0 > 0:
        u_prev = 1.0 - (2.0 * i0 - 1.0) * inv_nx
    # closed-form (unsaturated) state after cell i0 - 1
    m = 1.0 - u_prev
    h = 0.5 * (1.0 + u_prev)
    for ll in range(_LANES):
        work[blk, 11, ll] = -m * work[blk, 0, ll]
        work[blk, 12, ll] = -m * (work[blk, 1, ll] + h * work[blk, 2, ll])
        work[blk, 13, ll] = 0.0
        work[blk, 14, ll] = 0.0
        work[blk, 15, ll] = 0.0
    if nx <= _NX_TABLE:
        cu_hi = _CU[nx, i0]
        cm_hi = _CM[nx, i0]
    else:
        cu_hi = _circ(1.0 - 2.0 * i0 * inv_nx)
        cm_hi = _circ_mom(1.0 - 2.0 * i0 * inv_nx)
    for i in range(i0, nx):
        u = 1.0 - (2.0 * i + 1.0) * inv_nx
        u_lo = 1.0 - 2.0 * (i + 1.0) * inv_nx
        u_hi = 1.0 - 2.0 * i * inv_nx
        if nx <= _NX_TABLE:
            cu_lo = _CU[nx, i + 1]
            cm_lo = _CM[nx, i + 1]
        else:
            cu_lo = _circ(u_lo)
            cm_lo = _circ_mom(u_lo)
        du = u_prev - u
        um = 0.5 * (u_prev + u)
        shp = 1.0 - u * u
        for ll in range(_LANES):
            tx = work[blk, 11, ll] - du * work[blk, 0, ll]
            ty = work[blk, 12, ll] - du * (work[blk, 1, ll] + um * work[blk, 2, ll])
            tabs = math.sqrt(tx * tx + ty * ty)
            inv = 1.0 / max(tabs, 1e-300)
            fac = min(1.0, work[blk, 3, ll] * shp * inv)
            work[blk, 11, ll] = tx * fac
            work[blk, 12, ll] = ty * fac
            ux = tx * inv if tabs > 0.0 else work[blk, 7, ll]
            uy = ty * inv if tabs > 0.0 else work[blk, 8, ll]
            u0 = work[blk, 4, ll]
            whole = u_hi <= u0
            cint = (cu_hi if whole else work[blk, 5, ll]) - cu_lo
            mint = (cm_hi if whole else work[blk, 6, ll]) - cm_lo
            f_cell = work[blk, 9, ll] * cint if u_lo < u0 else 0.0
            m_cell = work[blk, 10, ll] * mint if u_lo < u0 else 0.0
            work[blk, 13, ll] += f_cell * ux
            work[blk, 14, ll] += f_cell * uy
            work[blk, 15, ll] += m_cell * uy
        u_prev = u
        cu_hi = cu_lo
        cm_hi = cm_lo
    fx = 0.0
    fy = 0.0
    mz = 0.0
    for ll in range(_LANES):
        fx += work[blk, 13, ll]
        fy += work[blk, 14, ll]
        mz += work[blk, 15, ll] - work[blk, 16, ll] * work[blk, 13, ll]
    return fx, fy, mz


@njit(cache=True)
def _fastrip_spin(
    a: float, b: float, mu: float, nu: float, xi: float, eta: float, phi: float, nx: int,
    ny: int, l1: float, l2: float, l3: float, lw: float, pmod: float, mp0: float, xs: float,
    es: float, ps: float,
) -> tuple[float, float, float]:
    """Forces-only FaStrip with spin (see :func:`_fastrip_fast`): strip theory per strip, then
    the FASTSIM march in blocks of _LANES strips, from the first cell of the block that slips
    or saturates. work[blk, field, lane], strip j = blk _LANES + lane; fields: 0-2 a_j wx,
    a_j we, a_j^2 wp (the march's rigid slip per unit du), 3 the bound mu pmod (1 - y^2/b^2),
    4-6 u0 = x0/a_j, _circ(u0), _circ_mom(u0), 7-8 kappa, lambda (direction where the march
    traction is zero), 9-10 kk = mu p0 a_j^2/a and kk a_j, 11-12 the march traction, 13-15 the
    slip Fx, Fy, x-moment sums, 16 y, and work[blk, 17, 0] the block's first marched cell.
    Padding lanes are zero (no traction, no slip)."""
    dy = 2.0 * b / ny
    inv_b = 1.0 / b
    inv_nx = 1.0 / nx
    inv_a = 1.0 / a
    k = mp0 / a
    u_first = 1.0 - inv_nx
    sh0 = 1.0 - u_first * u_first
    den = 1.0 - ps * ps
    dfac = 0.0
    if den != 0.0:
        dfac = a / (1.0 - nu) / den
    wx3 = xi / l1
    we3 = eta / l2
    wp3 = phi / l3
    wx1 = xi / lw
    we1 = eta / lw
    wp1 = phi / lw
    nblk = (ny + _LANES - 1) // _LANES
    work = np.empty((nblk, 18, _LANES))
    for blk in range(nblk):
        work[blk, 17, 0] = nx
    for jl in range(ny - (nblk - 1) * _LANES, _LANES):  # padding lanes: no traction, no slip
        for f in range(17):
            work[nblk - 1, f, jl] = 0.0
    fx = 0.0
    fy = 0.0
    mz = 0.0
    for j in range(ny):
        blk = j // _LANES
        jl = j - blk * _LANES
        y = -b + (j + 0.5) * dy  # as the maps kernel: y is never rounded to exactly 0 there
        yb = y * inv_b
        rr = max(0.0, 1.0 - yb * yb)
        aj = a * math.sqrt(rr)
        inv_aj = 1.0 / aj
        bp = mu * pmod * rr
        # step 4: three flexibilities unless the first element already slips
        dq0 = aj * inv_nx
        xm0 = aj * (1.0 - 0.5 * inv_nx)
        t0x = dq0 * (wx3 - y * wp3)
        t0y = dq0 * (we3 + xm0 * wp3)
        b0 = bp * sh0
        if t0x * t0x + t0y * t0y > b0 * b0:
            wx = wx1 - y * wp1
            we = we1
            wp = wp1
        else:
            wx = wx3 - y * wp3
            we = we3
            wp = wp3
        # steps 5-6: strip theory
        ok, d, kap, lam, lamp = _slide_parameter(xs - ps * y * inv_a, es, ps, den, dfac, inv_a)
        u0, c0, m0, kap, lam, sfx, sfy, smz = _strip_adhesion(aj, inv_aj, y, ok, d, kap, lam,
                                                              lamp, k)
        fx += sfx * dy
        fy += sfy * dy
        mz += smz * dy
        # first cell the march needs: the first slip cell (less one, for rounding), or the
        # first cell where the closed-form adhesion traction reaches the bound
        i_s = min(int((1.0 - u0) * nx * 0.5) - 1, int(work[blk, 17, 0]))
        i0 = _first_saturated_cell(i_s, aj, wx, we, wp, bp, inv_nx)
        if i0 < work[blk, 17, 0]:
            work[blk, 17, 0] = i0
        aj2 = aj * aj
        kk = k * aj2
        work[blk, 0, jl] = aj * wx
        work[blk, 1, jl] = aj * we
        work[blk, 2, jl] = aj2 * wp
        work[blk, 3, jl] = bp
        work[blk, 4, jl] = u0
        work[blk, 5, jl] = c0
        work[blk, 6, jl] = m0
        work[blk, 7, jl] = kap
        work[blk, 8, jl] = lam
        work[blk, 9, jl] = kk
        work[blk, 10, jl] = kk * aj
        work[blk, 16, jl] = y
    for blk in range(nblk):
        if work[blk, 17, 0] < nx:
            bfx, bfy, bmz = _block_march(work, blk, nx, inv_nx)
            fx += bfx * dy
            fy += bfy * dy
            mz += bmz * dy
    return fx, fy, mz


@njit(cache=True)
def _fastrip_fast(
    a: float, b: float, fn: float, g_mod: float, nu: float, mu: float,
    xi: float, eta: float, phi: float, nx: int, ny: int,
) -> tuple[float, float, float]:
    """Forces-only FaStrip: the forces of :func:`_fastrip_maps` (same model, same cells, equal
    to rounding, ~1e-16 of mu Fn; tests/contact/test_fastrip.py) with fewer operations.

    What it does, and why it is the same model:

    - Steps 1-3 once (:func:`_strip_parameters`, one Kalker table lookup); the per-strip
      quotients xi/L1, eta/L2, phi/L3, xi/L, ... hoisted out of the strip loop.
    - Steps 5-6 per strip (:func:`_slide_parameter`, :func:`_strip_adhesion`): the closed-form
      adhesion-area integrals, as in the maps kernel.
    - The FASTSIM directions are only *used* in slip cells (x < x0, the trailing part of a
      strip). Until the march first reaches its bound, its traction is exactly the adhesion
      integral t(x) = -[(a_j - x) wx, (a_j - x) we + wp (a_j^2 - x^2)/2] (the march's midpoint
      rule in x is exact for the linear rigid slip), and its direction is that of t.
    - phi = 0 (:func:`_fastrip_nospin`): w is the same in every cell, so the traction of the
      march, saturated or not, is a positive multiple of -w and every cell's direction is
      -w/|w| (w from the three flexibilities or, if the first element slips, from L). The slip
      cells then sum to mu p_n over [-a_j, x0] in that one direction: closed form, no march,
      no array (d, kappa, lambda are the same on every strip since phi* = 0).
    - phi != 0 (:func:`_fastrip_spin`): the march runs on blocks of _LANES strips (cells
      outside, strips inside, one SIMD vector per field: the block's fields are rows of one
      local array of constant width, which LLVM vectorises; the old row-per-field layout did
      not vectorise at ny = 10), starting at the first cell of the block that slips (strip
      theory, one cell early for rounding) or saturates (:func:`_first_saturated_cell`), from
      the closed-form state of the cell before; earlier cells have no slip integral and their
      march is the closed form, so skipping them changes nothing.
    """
    if fn <= 0.0:
        return 0.0, 0.0, 0.0
    l1, l2, l3, lw, p0, pmod, mp0, xs, es, ps = _strip_parameters(a, b, fn, g_mod, nu, mu, xi,
                                                                  eta, phi)
    if phi == 0.0:
        return _fastrip_nospin(a, b, mu, nu, xi, eta, nx, ny, l1, l2, lw, pmod, mp0, xs, es)
    return _fastrip_spin(a, b, mu, nu, xi, eta, phi, nx, ny, l1, l2, l3, lw, pmod, mp0, xs, es,
                         ps)


@njit(cache=True)
def _fastrip_core(
    a: float, b: float, fn: float, g_mod: float, nu: float, mu: float,
    xi: float, eta: float, phi: float, nx: int, ny: int,
    store: bool, maps: np.ndarray,
) -> tuple[float, float, float]:
    if store:
        return _fastrip_maps(a, b, fn, g_mod, nu, mu, xi, eta, phi, nx, ny, True, maps)
    return _fastrip_fast(a, b, fn, g_mod, nu, mu, xi, eta, phi, nx, ny)


@njit(cache=True)
def _circle_int(xl: float, xr: float, rad: float, cen: float) -> float:
    """int_{xl}^{xr} sqrt(rad^2 - (x - cen)^2) dx (zero outside the circle)."""
    if rad <= 0.0 or xr <= xl:
        return 0.0
    return rad * rad * (_circ((xr - cen) / rad) - _circ((xl - cen) / rad))


@njit(cache=True)
def _store_strip(
    maps: np.ndarray, j: int, aj: float, y: float, a: float, d: float, x0: float, full: bool,
    kap: float, lam: float, lamp: float, mp0: float, p0: float, nx: int, dx: float,
    ex: np.ndarray, ey: np.ndarray, lw: float, xi: float, eta: float, phi: float,
) -> None:
    """Cell-averaged tractions, pressure, slip flag and local slip of strip j (non-hot path)."""
    px_prev = 0.0
    py_prev = 0.0
    x_prev = aj
    for i in range(nx):
        xr = aj * (1.0 - 2.0 * i / nx)
        xl = aj * (1.0 - 2.0 * (i + 1.0) / nx)
        xc = 0.5 * (xl + xr)
        pn_int = p0 / a * _circle_int(xl, xr, aj, 0.0)
        px = 0.0
        py = 0.0
        if not full and xr > x0:
            lo = max(xl, x0)
            big = _circle_int(lo, xr, aj, 0.0)
            small = _circle_int(lo, xr, aj - d, d)
            px += mp0 / a * kap * (big - small)
            py += mp0 / a * (lam * big - lamp * small)
        if xl < x0:
            hi = min(xr, x0)
            sl = mp0 / a * _circle_int(xl, hi, aj, 0.0)
            ux = ex[i]
            uy = ey[i]
            if ux == 0.0 and uy == 0.0:
                ux = kap
                uy = lam
            px += sl * ux
            py += sl * uy
        px /= dx
        py /= dx
        maps[MAP_X, j, i] = xc
        maps[MAP_PX, j, i] = px
        maps[MAP_PY, j, i] = py
        maps[MAP_PN, j, i] = pn_int / dx
        dq = x_prev - xc
        xm = 0.5 * (x_prev + xc)
        _store_slip_cell(maps, j, i, xc < x0, px_prev, py_prev, px, py, dq, xi - y * phi,
                         eta + xm * phi, lw, dx)
        px_prev = px
        py_prev = py
        x_prev = xc
    # exit step: the traction falls to zero at the trailing edge by sliding
    dq = 0.5 * dx
    _, _, wk = _step_work(px_prev, py_prev, 0.0, 0.0, dq, xi - y * phi,
                          eta + (x_prev - 0.5 * dq) * phi, lw)
    maps[MAP_WORK, j, nx - 1] += wk / dx
    _normalise_strip_work(maps, j, nx, y, xi, eta, phi)


@njit(cache=True)
def fastrip_forces(
    a: float, b: float, fn: float, g_mod: float, nu: float, mu: float,
    xi: float, eta: float, phi: float, nx: int, ny: int,
) -> tuple[float, float, float]:
    """FaStrip creep forces on the wheel: (Fx [N], Fy [N], Mz [N m]).

    Same inputs and units as :func:`railwear.contact.fastsim.fastsim_forces` (no bound option:
    FaStrip uses the Hertzian pressure in the slip area). Compiled; no input checks.
    """
    return _fastrip_fast(a, b, fn, g_mod, nu, mu, xi, eta, phi, nx, ny)


@njit(cache=True)
def fastrip_forces_many(
    a: np.ndarray, b: np.ndarray, fn: np.ndarray, g_mod: np.ndarray, nu: np.ndarray,
    mu: np.ndarray, xi: np.ndarray, eta: np.ndarray, phi: np.ndarray, nx: int, ny: int,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Vectorised :func:`fastrip_forces` over equal-length 1-D arrays of patches."""
    n = a.shape[0]
    fx = np.empty(n)
    fy = np.empty(n)
    mz = np.empty(n)
    for k in range(n):
        fx[k], fy[k], mz[k] = _fastrip_fast(a[k], b[k], fn[k], g_mod[k], nu[k], mu[k], xi[k],
                                            eta[k], phi[k], nx, ny)
    return fx, fy, mz


class _ReferencePatch(NamedTuple):
    """Inputs and step 1-3 quantities of :func:`fastrip_reference` (its units)."""

    a: float
    b: float
    nu: float
    mu: float
    xi: float
    eta: float
    phi: float
    l1: float
    l2: float
    l3: float
    lw: float
    pmod: float
    mp0: float
    xs: float
    es: float
    ps: float


def _reference_patch(
    a: float, b: float, fn: float, g_mod: float, nu: float, mu: float,
    xi: float, eta: float, phi: float,
) -> _ReferencePatch:
    """FaStrip steps 1-3 in plain Python (module docstring): flexibilities L1-L3 and the
    weighted L, the compensated parabolic bound 2 Fn_mod/(pi a b) with Fn_mod =
    (1 + (1 - a/b)^4) Fn for a/b < 1, mu p0 with p0 = 1.5 Fn/(pi a b), and the strip-theory
    creepages xi*, eta*, phi*."""
    pi = math.pi
    c11, c22, c23, _ = kalker_coefficients.py_func(a / b, nu)
    l1, l2, l3 = flexibilities.py_func(a, b, g_mod, nu)
    lw = weighted_flexibility.py_func(l1, l2, l3, a, b, xi, eta, phi)
    p0 = 1.5 * fn / (pi * a * b)
    aob = a / b
    fn_mod = (1.0 + (1.0 - aob) ** 4) * fn if aob < 1.0 else fn
    pmod = 2.0 * fn_mod / (pi * a * b)
    mp0 = mu * p0
    xs = -g_mod * 4 * (1 - nu) * c11 * xi / (2 * mp0 * pi**2)
    es = -g_mod * 4 * (1 - nu) * c22 * eta / (2 * mp0 * pi**2)
    ps = -g_mod * 3 * math.sqrt(a * b) * c23 * phi / (2 * mp0 * pi)
    return _ReferencePatch(a, b, nu, mu, xi, eta, phi, l1, l2, l3, lw, pmod, mp0, xs, es, ps)


def _reference_march(
    pt: _ReferencePatch, xc: np.ndarray, y: float, aj: float, f1: float, f2: float, f3: float,
) -> tuple[np.ndarray, np.ndarray]:
    """FASTSIM march along the strip y (half-length aj) over the cell points ``xc``, with the
    flexibilities f1, f2, f3 and the parabolic bound mu pmod (1 - y^2/b^2 - x^2/a^2): (unit
    traction directions (nx, 2), zero where the traction is zero; per-cell slip flags)."""
    nx = xc.size
    px = py = 0.0
    x_prev = aj
    dirs = np.zeros((nx, 2))
    slips = np.zeros(nx, bool)
    for i, x in enumerate(xc):
        dq, xm = x_prev - x, 0.5 * (x_prev + x)
        t = np.array([px - dq * (pt.xi / f1 - y * pt.phi / f3),
                      py - dq * (pt.eta / f2 + xm * pt.phi / f3)])
        bound = pt.mu * pt.pmod * max(0.0, 1 - (y / pt.b) ** 2 - (x / pt.a) ** 2)
        n = np.hypot(*t)
        slips[i] = n > bound
        p = t * bound / n if slips[i] else t
        px, py = p
        npn = np.hypot(px, py)
        dirs[i] = p / npn if npn > 0 else 0.0
        x_prev = x
    return dirs, slips


def _reference_directions(pt: _ReferencePatch, nx: int, y: float, aj: float) -> np.ndarray:
    """Step 4: FASTSIM directions on the strip's ``nx`` coarse cells (vector march) with
    L1-L3, repeated with the weighted L if the first cell already slips."""
    u = 1.0 - (2.0 * np.arange(nx) + 1.0) / nx
    xc = aj * u
    dirs, slips = _reference_march(pt, xc, y, aj, pt.l1, pt.l2, pt.l3)
    if slips[0]:
        dirs, _ = _reference_march(pt, xc, y, aj, pt.lw, pt.lw, pt.lw)
    return dirs


def _reference_adhesion(
    pt: _ReferencePatch, y: float, aj: float,
) -> tuple[bool, float, float, float, float, float]:
    """Steps 5 and 6 of the strip y: (full sliding, d_j, x0 the start of the adhesion area
    x0 < x <= aj, kappa, lambda, lambda')."""
    a, nu, es, ps = pt.a, pt.nu, pt.es, pt.ps
    xe = pt.xs - ps * y / a
    full, d = True, 0.0
    if 1 - ps**2 != 0 and es**2 + (1 - ps**2) * xe**2 >= 0:
        d = (math.sqrt(es**2 + (1 - ps**2) * xe**2) + es * ps) / (1 - ps**2) * a / (1 - nu)
        full = d < 0 or d >= aj
    x0 = aj if full else 2 * d - aj
    kap = lam = lamp = 0.0
    if not full:
        nn = math.hypot(xe, es + ps * d / a)
        if nn > 0:
            kap, lam = xe / nn, (es + ps * d / a) / nn
        lamp = lam - ps  # lambda' = lambda - phi*, also where N = 0 (lambda then 0)
    return full, d, x0, kap, lam, lamp


def _reference_strip_forces(
    pt: _ReferencePatch, nx: int, y: float, aj: float, dy: float, dirs: np.ndarray,
    full: bool, d: float, x0: float, kap: float, lam: float, lamp: float,
) -> Iterator[tuple[float, float, float]]:
    """Step 6 on the strip y of width dy: the contributions (dFx, dFy, dMz) of the adhesion
    area [x0, aj] and then of the slip part of each cell (mu p_n in the cell's FASTSIM
    direction, or (kappa, lambda) where it has none), in the order they are summed, each
    integrated by adaptive quadrature."""
    k = pt.mp0 / pt.a

    def big(x):
        return math.sqrt(max(0.0, aj * aj - x * x))

    def small(x):
        return math.sqrt(max(0.0, (aj - d) ** 2 - (x - d) ** 2))

    def adh_px(x):
        return k * kap * (big(x) - small(x))

    def adh_py(x):
        return k * (lam * big(x) - lamp * small(x))

    def slip_p(x):
        return k * big(x)

    tol = dict(epsabs=1e-13 * k * aj * aj, epsrel=1e-12, limit=200)
    if not full:  # adhesion area [x0, aj], integrated by adaptive quadrature
        fx_s = quad(adh_px, x0, aj, **tol)[0]
        fy_s = quad(adh_py, x0, aj, **tol)[0]
        mx_s = quad(lambda x: x * adh_py(x), x0, aj, **tol)[0]
        yield fx_s * dy, fy_s * dy, (mx_s - y * fx_s) * dy
    for i in range(nx):  # slip part of each cell, FASTSIM direction of the cell
        xr = aj * (1 - 2 * i / nx)
        xl = aj * (1 - 2 * (i + 1) / nx)
        hi = min(xr, x0)
        if hi <= xl:
            continue
        ux, uy = dirs[i] if np.any(dirs[i] != 0.0) else (kap, lam)
        f_c = quad(slip_p, xl, hi, **tol)[0]
        m_c = quad(lambda x: x * slip_p(x), xl, hi, **tol)[0]
        yield f_c * ux * dy, f_c * uy * dy, (m_c * uy - y * f_c * ux) * dy


def fastrip_reference(
    a: float, b: float, fn: float, g_mod: float, nu: float, mu: float,
    xi: float, eta: float, phi: float, nx: int, ny: int,
) -> tuple[float, float, float]:
    """Readable reference of :func:`fastrip_forces`.

    Same steps, written per strip in plain Python/NumPy: the FASTSIM directions from a NumPy
    march, and the step-6 tractions integrated with scipy's adaptive ``quad`` (adhesion area
    and the slip part of each cell) instead of the kernel's closed-form antiderivatives.
    Agreement with the kernel is to the quadrature tolerance (1e-12 relative).
    """
    if fn <= 0.0:
        return 0.0, 0.0, 0.0
    pt = _reference_patch(a, b, fn, g_mod, nu, mu, xi, eta, phi)
    dy = 2 * b / ny
    fx = fy = mz = 0.0
    for j in range(ny):
        y = -b + (j + 0.5) * dy
        aj = a * math.sqrt(1 - (y / b) ** 2)
        dirs = _reference_directions(pt, nx, y, aj)
        adhesion = _reference_adhesion(pt, y, aj)
        for dfx, dfy, dmz in _reference_strip_forces(pt, nx, y, aj, dy, dirs, *adhesion):
            fx += dfx
            fy += dfy
            mz += dmz
    return fx, fy, mz


def fastrip_solution(
    a_m: float, b_m: float, fn_n: float, g_pa: float, nu: float, mu: float,
    xi: float, eta: float, phi_per_m: float, nx: int = 20, ny: int = 20,
) -> ContactSolution:
    """Validated FaStrip call returning forces plus adhesion/slip map, cell-averaged tractions,
    Hertzian pressure and local slip on the strip grid. Not a hot path."""
    a, b, fn, g, v, m, x, e, p = check_patch(a_m, b_m, fn_n, g_pa, nu, mu, xi, eta, phi_per_m,
                                             nx, ny)
    nx, ny = int(nx), int(ny)
    maps = np.zeros((N_MAPS, ny, nx))
    forces = _fastrip_core(a, b, fn, g, v, m, x, e, p, nx, ny, True, maps)
    inputs = dict(a_m=a, b_m=b, fn_n=fn, g_pa=g, nu=v, mu=m, xi=x, eta=e, phi_per_m=p,
                  nx=nx, ny=ny)
    return _solution_from_maps("fastrip", forces, maps, a, b, ny, inputs)
