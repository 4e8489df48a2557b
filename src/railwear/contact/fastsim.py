"""FASTSIM: Kalker's (1982) simplified theory of rolling contact on an elliptic Hertz patch.

Model (Kalker 1982, VSD 11:1-13 [Kalker1982]; CONTACT user guide [CONTACT-UG] and ``simpflex``
[CONTACT]; docs/references.md):
the surface displacement difference is u = L p (independent springs, "Winkler" layer) with three
flexibilities L1 (xi), L2 (eta), L3 (phi) from Kalker's coefficients, so that the full-adhesion
limit reproduces the linear theory for Fx and Fy:

    L1 = 8a/(3 C11 G),  L2 = 8a/(3 C22 G),  L3 = pi a sqrt(a/b)/(4 C23 G)    [m/Pa]

blended towards one combined flexibility as the creepage grows (CONTACT's M = 3 scheme of
``simpflex``, reproduced term by term in :func:`railwear.contact.kalker.blended_flexibilities`):
with three different flexibilities the sliding traction would point along (xi/L1, eta/L2)
instead of against the slip (xi, eta). Validated against CONTACT's published FASTSIM results
(examples/fastsim.ref_out; tests/contact/test_fastsim.py).

Rigid slip (Kalker's convention, docs/nomenclature.md): w_x = xi - phi y, w_y = eta + phi x.
Material enters the patch at the **leading edge x = +a(y)**, a(y) = a sqrt(1 - y^2/b^2), and
leaves at x = -a(y). Marching from the leading edge (p = 0 there) over a rolled step dq, the
adhesion trial is

    p_x(x - dq) = p_x(x) - dq (xi/L1 - y phi/L3),   p_y(x - dq) = p_y(x) - dq (eta/L2 + x phi/L3)

and where |p| exceeds the traction bound g = mu p_n the traction is scaled back to g p/|p|
(slip). Forces on the wheel: Fx = sum p_x dA, Fy = sum p_y dA, Mz = sum (x p_y - y p_x) dA.
These signs give Fx = -G c^2 C11 xi, Fy = -G c^2 (C22 eta + c C23 phi) for small creepage.

Traction bound: parabolic p_n = (2Fn/(pi a b))(1 - x^2/a^2 - y^2/b^2) (Kalker's original,
``elliptic_bound=False``) or elliptic/Hertzian p_n = (3Fn/(2 pi a b)) sqrt(1 - x^2/a^2 - y^2/b^2)
(``elliptic_bound=True``, CONTACT's advice).

Discretisation (railwear's choice, documented in docs/creep-and-wear.md): ``ny`` strips of equal
width 2b/ny across the patch, strip centre y_j; each strip cut into ``nx`` equal elements of
length dx_j = 2 a(y_j)/nx; tractions live at element centres; the step from the leading edge to
the first centre is dx_j/2, then dx_j; the rigid slip of a step is taken at its midpoint (exact
for the linear-in-x slip of steady rolling, so the full-adhesion tractions are exact at the
centres). The discrete normal pressure is scaled so that its sum equals Fn exactly, hence full
sliding gives |F| = mu Fn to round-off.

Local slip and work (for the wear distribution): in a slip element reached by the rolled step
dq in which the traction goes p_{i-1} -> p_i, s = w + L (p_i - p_{i-1})/dq [-] (L the single
weighted flexibility [Kalker1982] [CONTACT]; for one flexibility this is (L/dq)(p - p_trial),
antiparallel to p) and the work is -(p_{i-1} + p_i)/2 . s dq per unit width, plus an exit step
at the trailing edge where the traction falls to zero by sliding (for one flexibility the
elastic terms then telescope; -p_i.s_i alone loses the elastic energy released at the
trailing edge, about half of T-gamma at small creepage on 20 elements). Finally the work of
each strip is scaled to the strip's creep-force dissipation -sum p.w dA (steady-rolling energy
balance, :func:`_normalise_strip_work`), so that the local work of the patch sums exactly to
-(Fx xi + Fy eta + Mz phi) = T-gamma + the spin dissipation. In adhesion the work is zero
(the exit step is credited to the last element of each strip).

Mz: FASTSIM's Mz is not Kalker's linear-theory Mz (C33 and the eta-moment are not among the
three flexibilities); it is the moment of the computed tractions.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from numba import njit

from railwear.contact.kalker import blended_flexibilities, check_patch

#: rows of the ``maps`` work array filled when ``store`` is set
MAP_X, MAP_PX, MAP_PY, MAP_PN, MAP_SX, MAP_SY, MAP_SLIP, MAP_WORK = 0, 1, 2, 3, 4, 5, 6, 7
N_MAPS = 8


@njit(cache=True)
def _step_work(
    px0: float, py0: float, px1: float, py1: float, dq: float, wx: float, wy: float, lw: float,
) -> tuple[float, float, float]:
    """Slip and frictional work of one rolled step dq in which the traction goes p0 -> p1.

    s = w + L (p1 - p0)/dq [-] (w the rigid slip at the step midpoint, L the single weighted
    flexibility), work = max(0, -(p0 + p1)/2 . s) dq [N/m per unit strip width]. Summed over
    the steps of a strip from p = 0 at the leading edge to p = 0 at the trailing edge, the
    elastic terms telescope and the work equals -sum p_mean . w dq, the strip's share of
    -(Fx xi + Fy eta + Mz phi) (energy-consistent discrete dissipation).
    """
    sx = wx + lw * (px1 - px0) / dq
    sy = wy + lw * (py1 - py0) / dq
    d = -0.5 * ((px0 + px1) * sx + (py0 + py1) * sy) * dq
    return sx, sy, max(0.0, d)


@njit(cache=True)
def _store_slip_cell(maps, j, i, slip, px0, py0, px1, py1, dq, wx, wy, lw, dx):
    """Write the slip and frictional-work maps of cell (j, i): the step's slip and work
    (:func:`_step_work`) per unit length in a slip cell, zeros in an adhesion cell."""
    if slip:
        sx, sy, wk = _step_work(px0, py0, px1, py1, dq, wx, wy, lw)
        maps[MAP_SX, j, i] = sx
        maps[MAP_SY, j, i] = sy
        maps[MAP_SLIP, j, i] = 1.0
        maps[MAP_WORK, j, i] = wk / dx
    else:
        maps[MAP_SX, j, i] = 0.0
        maps[MAP_SY, j, i] = 0.0
        maps[MAP_SLIP, j, i] = 0.0
        maps[MAP_WORK, j, i] = 0.0


@njit(cache=True)
def _normalise_strip_work(
    maps: np.ndarray, j: int, nx: int, y: float, xi: float, eta: float, phi: float,
) -> None:
    """Scale the work of strip j so that it sums to the strip's creep-force dissipation.

    Steady-rolling energy balance: the frictional work of a strip per rolled metre equals
    -sum p.w dA over the strip (w the rigid slip), whatever the elastic model; summed over the
    strips this is exactly -(Fx xi + Fy eta + Mz phi) of the patch. The step model of
    :func:`_step_work` gives the distribution along the strip; this fixes its magnitude (it
    matters for FaStrip, whose adhesion tractions are not those of the Winkler layer).
    A strip with non-positive dissipation gets zero work.
    """
    target = 0.0
    have = 0.0
    for i in range(nx):
        x = maps[MAP_X, j, i]
        target -= maps[MAP_PX, j, i] * (xi - phi * y) + maps[MAP_PY, j, i] * (eta + phi * x)
        have += maps[MAP_WORK, j, i]
    if target <= 0.0 or have <= 0.0:
        for i in range(nx):
            maps[MAP_WORK, j, i] = 0.0
        return
    f = target / have
    for i in range(nx):
        maps[MAP_WORK, j, i] *= f


@njit(cache=True)
def _pressure_scale(a: float, b: float, fn: float, nx: int, ny: int, elliptic: bool) -> float:
    """Factor k with p_n(x_i, y_j) = k * shape so that sum p_n dA = fn on the grid.

    shape = (a_j/a)^2 (1 - u^2) (parabolic) or (a_j/a) sqrt(1 - u^2) (elliptic), u = x/a_j.
    """
    s_u = 0.0
    for i in range(nx):
        u = 1.0 - (2.0 * i + 1.0) / nx
        if elliptic:
            s_u += math.sqrt(max(0.0, 1.0 - u * u))
        else:
            s_u += 1.0 - u * u
    s_u *= 2.0 / nx  # integral over u in (-1, 1) of the shape, per unit a_j
    dy = 2.0 * b / ny
    tot = 0.0
    for j in range(ny):
        y = -b + (j + 0.5) * dy
        r = math.sqrt(max(0.0, 1.0 - (y / b) ** 2))
        aj = a * r
        if elliptic:
            tot += r * aj * s_u * dy
        else:
            tot += r * r * aj * s_u * dy
    if tot <= 0.0:
        return 0.0
    return fn / tot


@njit(cache=True)
def _fastsim_maps(
    a: float, b: float, fn: float, g_mod: float, nu: float, mu: float,
    xi: float, eta: float, phi: float, nx: int, ny: int, elliptic: bool,
    store: bool, maps: np.ndarray,
) -> tuple[float, float, float]:
    """Strip-by-strip march that also fills ``maps`` when ``store`` (non-hot path)."""
    if store and (maps.shape[0] < N_MAPS or maps.shape[1] < ny or maps.shape[2] < nx):
        raise ValueError("maps must have shape (N_MAPS, ny, nx)")
    if fn <= 0.0:
        if store:
            maps[:] = 0.0
        return 0.0, 0.0, 0.0
    l1, l2, l3, lw = blended_flexibilities(a, b, fn, g_mod, nu, mu, xi, eta, phi)
    kp = _pressure_scale(a, b, fn, nx, ny, elliptic)
    dy = 2.0 * b / ny
    fx = 0.0
    fy = 0.0
    mz = 0.0
    inv_nx = 1.0 / nx
    for j in range(ny):
        y = -b + (j + 0.5) * dy
        r = math.sqrt(max(0.0, 1.0 - (y / b) ** 2))
        aj = a * r
        dx = 2.0 * aj * inv_nx
        wx_l = xi / l1 - y * phi / l3  # rate of -p_x per unit rolled distance
        eta_l = eta / l2
        phi_l = phi / l3
        px = 0.0
        py = 0.0
        x_prev = aj
        sfx = 0.0
        sfy = 0.0
        smz = 0.0
        for i in range(nx):
            u = 1.0 - (2.0 * i + 1.0) * inv_nx
            x = aj * u
            dq = x_prev - x
            xm = 0.5 * (x_prev + x)
            tx = px - dq * wx_l
            ty = py - dq * (eta_l + xm * phi_l)
            if elliptic:
                pn = kp * r * math.sqrt(max(0.0, 1.0 - u * u))
            else:
                pn = kp * r * r * (1.0 - u * u)
            bound = mu * pn
            t2 = tx * tx + ty * ty
            slip = t2 > bound * bound
            px_old = px
            py_old = py
            if slip:
                tabs = math.sqrt(t2)
                fac = bound / tabs
                px = tx * fac
                py = ty * fac
            else:
                px = tx
                py = ty
            sfx += px
            sfy += py
            smz += x * py - y * px
            if store:
                maps[MAP_X, j, i] = x
                maps[MAP_PX, j, i] = px
                maps[MAP_PY, j, i] = py
                maps[MAP_PN, j, i] = pn
                _store_slip_cell(maps, j, i, slip, px_old, py_old, px, py, dq,
                                 xi - y * phi, eta + xm * phi, lw, dx)
            x_prev = x
        if store and nx > 0:
            # exit step: the traction falls to zero at the trailing edge by sliding
            dq = 0.5 * dx
            _, _, wk = _step_work(px, py, 0.0, 0.0, dq, xi - y * phi,
                                  eta + (x_prev - 0.5 * dq) * phi, lw)
            maps[MAP_WORK, j, nx - 1] += wk / dx
            _normalise_strip_work(maps, j, nx, y, xi, eta, phi)
        da = dx * dy
        fx += sfx * da
        fy += sfy * da
        mz += smz * da
    return fx, fy, mz


#: strips per block of the forces-only march (:func:`_fastsim_fast`): one block covers the
#: simulation's ny = 10 (two 8-wide vectors), as FaStrip's ``_LANES``.
_LANES = 16
#: fields of the block work array work[blk, field, lane] of :func:`_fastsim_fast`
_F_WX, _F_WE, _F_WP, _F_BND, _F_AJ, _F_Y, _F_PX, _F_PY, _F_SX, _F_SY, _F_SM = range(11)
_N_FIELDS = 11


@njit(cache=True, inline="always")
def _first_saturated_cell(work: np.ndarray, blk: int, nx: int, inv_nx: float,
                          elliptic: bool) -> int:
    """First cell of block blk where the march of any of its strips reaches its bound, else nx.

    Until then the march is the adhesion integral, at the cell centre u = x/a_j
    t = -(1 - u) (wx, we + wp (1 + u)/2) (wx, we, wp: the rigid slip per unit du, fields 0-2 of
    :func:`_fastsim_fast`), against the bound bnd (1 - u^2) (parabolic) or
    bnd sqrt(1 - u^2) (elliptic); the tests below are |t|^2 > bound^2 divided by (1 - u)^2
    or (1 - u) (> 0). Lanes inside (a vectorised count), cells outside; padding lanes are zero
    and never saturate."""
    i0 = 0
    while i0 < nx:
        s = 2.0 - (2.0 * i0 + 1.0) * inv_nx  # 1 + u of cell i0
        hs = 0.5 * s
        cl = (2.0 - s) if elliptic else 1.0
        cr = s if elliptic else s * s
        hits = 0
        for ll in range(_LANES):
            wx = work[blk, _F_WX, ll]
            e = work[blk, _F_WE, ll] + hs * work[blk, _F_WP, ll]
            bnd = work[blk, _F_BND, ll]
            hits += 1 if cl * (wx * wx + e * e) > cr * (bnd * bnd) else 0
        if hits > 0:
            break
        i0 += 1
    return i0


@njit(cache=True, inline="always")
def _block_march(
    work: np.ndarray, blk: int, i0: int, nx: int, inv_nx: float, elliptic: bool,
) -> tuple[float, float, float]:
    """Forces of one block of _LANES strips (fields in :func:`_fastsim_fast`): cells before i0
    in closed form, then the march from cell i0 to the trailing edge, strips inside (one SIMD
    vector op per field: constant block width, fields rows of one array). Returns the block's
    sums of a_j p_x, a_j p_y and a_j (x p_y - y p_x) over its cells."""
    # cells i < i0: p = -(1 - u_i) (wx, we + wp (1 + u_i)/2), sums of the polynomials in u_i
    s1 = 0.0  # sum (1 - u)
    s2 = 0.0  # sum (1 - u^2)/2
    s3 = 0.0  # sum u (1 - u)
    s4 = 0.0  # sum u (1 - u^2)/2
    for i in range(i0):
        u = 1.0 - (2.0 * i + 1.0) * inv_nx
        m = 1.0 - u
        h = 0.5 * m * (1.0 + u)
        s1 += m
        s2 += h
        s3 += u * m
        s4 += u * h
    u_prev = 1.0
    if i0 > 0:
        u_prev = 1.0 - (2.0 * i0 - 1.0) * inv_nx
    m = 1.0 - u_prev
    h = 0.5 * m * (1.0 + u_prev)
    for ll in range(_LANES):
        wx = work[blk, _F_WX, ll]
        we = work[blk, _F_WE, ll]
        wp = work[blk, _F_WP, ll]
        aj = work[blk, _F_AJ, ll]
        work[blk, _F_PX, ll] = -m * wx
        work[blk, _F_PY, ll] = -(m * we + h * wp)
        sx = -s1 * wx
        work[blk, _F_SX, ll] = sx
        work[blk, _F_SY, ll] = -(s1 * we + s2 * wp)
        work[blk, _F_SM, ll] = -aj * (s3 * we + s4 * wp) - work[blk, _F_Y, ll] * sx
    for i in range(i0, nx):
        u = 1.0 - (2.0 * i + 1.0) * inv_nx
        du = u_prev - u
        um = 0.5 * (u_prev + u)
        if elliptic:
            shp = math.sqrt(max(0.0, 1.0 - u * u))
        else:
            shp = 1.0 - u * u
        for ll in range(_LANES):
            tx = work[blk, _F_PX, ll] - du * work[blk, _F_WX, ll]
            ty = work[blk, _F_PY, ll] - du * (work[blk, _F_WE, ll] + um * work[blk, _F_WP, ll])
            bound = work[blk, _F_BND, ll] * shp
            tabs = math.sqrt(tx * tx + ty * ty)
            fac = bound / max(max(tabs, bound), 1e-300)
            p1 = tx * fac
            p2 = ty * fac
            work[blk, _F_PX, ll] = p1
            work[blk, _F_PY, ll] = p2
            work[blk, _F_SX, ll] += p1
            work[blk, _F_SY, ll] += p2
            work[blk, _F_SM, ll] += work[blk, _F_AJ, ll] * u * p2 - work[blk, _F_Y, ll] * p1
        u_prev = u
    fx = 0.0
    fy = 0.0
    mz = 0.0
    for ll in range(_LANES):
        aj = work[blk, _F_AJ, ll]
        fx += work[blk, _F_SX, ll] * aj
        fy += work[blk, _F_SY, ll] * aj
        mz += work[blk, _F_SM, ll] * aj
    return fx, fy, mz


@njit(cache=True, inline="always")
def _block_march_nospin(
    work: np.ndarray, blk: int, i0: int, nx: int, inv_nx: float, elliptic: bool,
) -> tuple[float, float, float]:
    """phi = 0: :func:`_block_march` on the traction magnitude. The rigid slip w is the same
    in every cell of a strip, so the trial traction p - dq w stays a positive multiple of -w
    and the march reduces to q_i = min(bound_i, q_{i-1} + du a_j |w|) (field _F_WX holds
    a_j |w|); no square root or division per cell. Returns the block's sums of a_j q,
    a_j x q and a_j y q over its cells (the caller applies the direction -w/|w|)."""
    s1 = 0.0  # sum (1 - u)
    s3 = 0.0  # sum u (1 - u)
    for i in range(i0):
        u = 1.0 - (2.0 * i + 1.0) * inv_nx
        s1 += 1.0 - u
        s3 += u * (1.0 - u)
    u_prev = 1.0
    if i0 > 0:
        u_prev = 1.0 - (2.0 * i0 - 1.0) * inv_nx
    for ll in range(_LANES):
        w = work[blk, _F_WX, ll]
        work[blk, _F_PX, ll] = (1.0 - u_prev) * w
        work[blk, _F_SX, ll] = s1 * w
        work[blk, _F_SY, ll] = s3 * w
    for i in range(i0, nx):
        u = 1.0 - (2.0 * i + 1.0) * inv_nx
        du = u_prev - u
        if elliptic:
            shp = math.sqrt(max(0.0, 1.0 - u * u))
        else:
            shp = 1.0 - u * u
        for ll in range(_LANES):
            q = min(work[blk, _F_PX, ll] + du * work[blk, _F_WX, ll], work[blk, _F_BND, ll] * shp)
            work[blk, _F_PX, ll] = q
            work[blk, _F_SX, ll] += q
            work[blk, _F_SY, ll] += u * q
        u_prev = u
    sq = 0.0
    sxq = 0.0
    syq = 0.0
    for ll in range(_LANES):
        aj = work[blk, _F_AJ, ll]
        sq += work[blk, _F_SX, ll] * aj
        sxq += work[blk, _F_SY, ll] * aj * aj
        syq += work[blk, _F_SX, ll] * aj * work[blk, _F_Y, ll]
    return sq, sxq, syq


@njit(cache=True)
def _fastsim_rows(
    a: float, b: float, fn: float, g_mod: float, nu: float, mu: float,
    xi: float, eta: float, phi: float, nx: int, ny: int, elliptic: bool,
) -> tuple[float, float, float]:
    """Forces-only march for many strips (ny > 2 _LANES, where the blocks of
    :func:`_fastsim_fast` were slower: 40 x 40 1.2x): elements of a row (x) outside, strips (y)
    inside, so that the independent strips advance together. Same arithmetic as
    :func:`_fastsim_maps`."""
    if fn <= 0.0:
        return 0.0, 0.0, 0.0
    l1, l2, l3, _ = blended_flexibilities(a, b, fn, g_mod, nu, mu, xi, eta, phi)
    kp = _pressure_scale(a, b, fn, nx, ny, elliptic)
    dy = 2.0 * b / ny
    inv_nx = 1.0 / nx
    work = np.zeros((9, ny))  # one allocation, rows are per-strip vectors
    yv = work[0]
    ajv = work[1]
    bnd = work[2]
    wx = work[3]
    px = work[4]
    py = work[5]
    sx = work[6]
    sy = work[7]
    sm = work[8]
    for j in range(ny):
        y = -b + (j + 0.5) * dy
        r = math.sqrt(max(0.0, 1.0 - (y / b) ** 2))
        yv[j] = y
        ajv[j] = a * r
        bnd[j] = mu * kp * (r if elliptic else r * r)
        wx[j] = xi / l1 - y * phi / l3
    eta_l = eta / l2
    phi_l = phi / l3
    u_prev = 1.0
    for i in range(nx):
        u = 1.0 - (2.0 * i + 1.0) * inv_nx
        du = u_prev - u
        um = 0.5 * (u_prev + u)
        if elliptic:
            shp = math.sqrt(max(0.0, 1.0 - u * u))
        else:
            shp = 1.0 - u * u
        for j in range(ny):
            aj = ajv[j]
            dq = aj * du
            tx = px[j] - dq * wx[j]
            ty = py[j] - dq * (eta_l + aj * um * phi_l)
            bound = bnd[j] * shp
            tabs = math.sqrt(tx * tx + ty * ty)
            fac = bound / max(max(tabs, bound), 1e-300)
            p1 = tx * fac
            p2 = ty * fac
            px[j] = p1
            py[j] = p2
            sx[j] += p1
            sy[j] += p2
            sm[j] += aj * u * p2 - yv[j] * p1
        u_prev = u
    fx = 0.0
    fy = 0.0
    mz = 0.0
    for j in range(ny):
        da = 2.0 * ajv[j] * inv_nx * dy
        fx += sx[j] * da
        fy += sy[j] * da
        mz += sm[j] * da
    return fx, fy, mz


@njit(cache=True)
def _fastsim_fast(
    a: float, b: float, fn: float, g_mod: float, nu: float, mu: float,
    xi: float, eta: float, phi: float, nx: int, ny: int, elliptic: bool,
) -> tuple[float, float, float]:
    """Forces-only FASTSIM: the forces of :func:`_fastsim_maps` (same model, same cells, equal
    to rounding; tests/contact/test_fastsim.py) with fewer operations.

    - Until the march of a strip first reaches its traction bound, its traction is exactly the
      adhesion integral t(u) = -(1 - u) (wx, we + wp (1 + u)/2) (per unit du: the march's
      midpoint rule is exact for the linear rigid slip), so the cells before the first cell
      of a block of strips that saturates (:func:`_first_saturated_cell`, closed-form test)
      are summed in closed form (sums over the cells of polynomials in the cell centres) and
      the march starts there from the closed-form state.
    - The strips march in blocks of _LANES (cells outside, strips inside, one local array of
      constant row width: LLVM vectorises it; rows of a (9, ny) array did not at ny = 10).
    - phi = 0 (:func:`_block_march_nospin`): the rigid slip w is the same in every cell, so
      the traction stays a positive multiple of -w (as in FaStrip's no-spin path) and the
      march is one on its magnitude, min(bound, q + du a_j |w|): no sqrt or division per cell.
    - The pressure scale of :func:`_pressure_scale` is accumulated in the strip loop (the
      parabolic sum over the cells in closed form).

    More than 2 _LANES strips (finer grids than the simulation's): :func:`_fastsim_rows`.

    Fields of work[blk, field, lane], strip j = blk _LANES + lane: a_j (xi/L1 - y phi/L3),
    a_j eta/L2, a_j^2 phi/L3 (the rigid slip per unit du), the bound per unit shape
    (mu k_p (a_j/a)^2 or mu k_p a_j/a), a_j, y, the march traction p_x, p_y and the sums of
    p_x, p_y, x p_y - y p_x over the strip's cells. Padding lanes are zero (no force).
    """
    if ny > 2 * _LANES:
        return _fastsim_rows(a, b, fn, g_mod, nu, mu, xi, eta, phi, nx, ny, elliptic)
    if fn <= 0.0:
        return 0.0, 0.0, 0.0
    l1, l2, l3, _ = blended_flexibilities(a, b, fn, g_mod, nu, mu, xi, eta, phi)
    dy = 2.0 * b / ny
    inv_nx = 1.0 / nx
    inv_b = 1.0 / b
    wx0 = xi / l1
    wy0 = phi / l3
    we0 = eta / l2
    # integral over u in (-1, 1) of the shape per unit a_j, as _pressure_scale
    if elliptic:
        s_u = 0.0
        for i in range(nx):
            u = 1.0 - (2.0 * i + 1.0) * inv_nx
            s_u += math.sqrt(max(0.0, 1.0 - u * u))
        s_u *= 2.0 * inv_nx
    else:  # (2/nx) sum (1 - u_i^2) over the midpoints u_i
        s_u = 4.0 / 3.0 + 2.0 / 3.0 * inv_nx * inv_nx
    nblk = (ny + _LANES - 1) // _LANES
    work = np.empty((nblk, _N_FIELDS, _LANES))
    for jl in range(ny - (nblk - 1) * _LANES, _LANES):  # padding lanes
        for f in range(_N_FIELDS):
            work[nblk - 1, f, jl] = 0.0
    tot = 0.0
    for j in range(ny):
        blk = j // _LANES
        jl = j - blk * _LANES
        y = -b + (j + 0.5) * dy
        yb = y * inv_b
        rr = max(0.0, 1.0 - yb * yb)
        r = math.sqrt(rr)
        aj = a * r
        shape_r = r if elliptic else rr
        tot += shape_r * r
        work[blk, _F_WX, jl] = aj * (wx0 - y * wy0)
        work[blk, _F_WE, jl] = aj * we0
        work[blk, _F_WP, jl] = aj * aj * wy0
        work[blk, _F_BND, jl] = shape_r
        work[blk, _F_AJ, jl] = aj
        work[blk, _F_Y, jl] = y
    tot *= a * s_u * dy
    kp = fn / tot if tot > 0.0 else 0.0
    mkp = mu * kp
    fx = 0.0
    fy = 0.0
    mz = 0.0
    nospin = phi == 0.0
    wabs = math.sqrt(wx0 * wx0 + we0 * we0)
    if nospin and wabs == 0.0:
        return 0.0, 0.0, 0.0
    for blk in range(nblk):
        for jl in range(_LANES):
            work[blk, _F_BND, jl] *= mkp
        i0 = _first_saturated_cell(work, blk, nx, inv_nx, elliptic)
        if nospin:
            for jl in range(_LANES):
                work[blk, _F_WX, jl] = work[blk, _F_AJ, jl] * wabs
            sq, sxq, syq = _block_march_nospin(work, blk, i0, nx, inv_nx, elliptic)
            dxw = -wx0 / wabs
            dyw = -we0 / wabs
            fx += sq * dxw
            fy += sq * dyw
            mz += sxq * dyw - syq * dxw
        else:
            bfx, bfy, bmz = _block_march(work, blk, i0, nx, inv_nx, elliptic)
            fx += bfx
            fy += bfy
            mz += bmz
    da = 2.0 * inv_nx * dy
    return fx * da, fy * da, mz * da


@njit(cache=True)
def _fastsim_core(
    a: float, b: float, fn: float, g_mod: float, nu: float, mu: float,
    xi: float, eta: float, phi: float, nx: int, ny: int, elliptic: bool,
    store: bool, maps: np.ndarray,
) -> tuple[float, float, float]:
    if store:
        return _fastsim_maps(a, b, fn, g_mod, nu, mu, xi, eta, phi, nx, ny, elliptic, True, maps)
    return _fastsim_fast(a, b, fn, g_mod, nu, mu, xi, eta, phi, nx, ny, elliptic)


@njit(cache=True)
def fastsim_forces(
    a: float, b: float, fn: float, g_mod: float, nu: float, mu: float,
    xi: float, eta: float, phi: float, nx: int, ny: int, elliptic_bound: bool,
) -> tuple[float, float, float]:
    """FASTSIM creep forces on the wheel: (Fx [N], Fy [N], Mz [N m]).

    a, b semi-axes [m] (a rolling direction), fn normal force [N], g_mod G [Pa], nu [-], mu [-],
    xi, eta [-], phi [1/m], nx x ny grid, elliptic_bound: Hertzian instead of parabolic bound.
    Compiled kernel; no input checks (use :func:`fastsim_solution` or
    :func:`railwear.contact.kalker.check_patch` at user boundaries). Model: module docstring.
    """
    return _fastsim_fast(a, b, fn, g_mod, nu, mu, xi, eta, phi, nx, ny, elliptic_bound)


@njit(cache=True)
def fastsim_forces_many(
    a: np.ndarray, b: np.ndarray, fn: np.ndarray, g_mod: np.ndarray, nu: np.ndarray,
    mu: np.ndarray, xi: np.ndarray, eta: np.ndarray, phi: np.ndarray,
    nx: int, ny: int, elliptic_bound: bool,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Vectorised :func:`fastsim_forces` over equal-length 1-D arrays of patches."""
    n = a.shape[0]
    fx = np.empty(n)
    fy = np.empty(n)
    mz = np.empty(n)
    for k in range(n):
        fx[k], fy[k], mz[k] = _fastsim_fast(a[k], b[k], fn[k], g_mod[k], nu[k], mu[k], xi[k],
                                            eta[k], phi[k], nx, ny, elliptic_bound)
    return fx, fy, mz


def fastsim_reference(
    a: float, b: float, fn: float, g_mod: float, nu: float, mu: float,
    xi: float, eta: float, phi: float, nx: int, ny: int, elliptic_bound: bool,
) -> tuple[float, float, float]:
    """Readable NumPy reference of :func:`fastsim_forces`: all strips marched at once."""
    if fn <= 0.0:
        return 0.0, 0.0, 0.0
    l1, l2, l3, _ = blended_flexibilities.py_func(a, b, fn, g_mod, nu, mu, xi, eta, phi)
    dy = 2.0 * b / ny
    y = -b + (np.arange(ny) + 0.5) * dy  # strip centres
    r = np.sqrt(1.0 - (y / b) ** 2)
    aj = a * r
    u = 1.0 - (2.0 * np.arange(nx) + 1.0) / nx  # element centres / a_j, leading edge first
    x = aj[:, None] * u[None, :]
    dx = 2.0 * aj / nx
    if elliptic_bound:
        shape = r[:, None] * np.sqrt(1.0 - u**2)[None, :]
    else:
        shape = (r**2)[:, None] * (1.0 - u**2)[None, :]
    pn = shape * fn / np.sum(shape * dx[:, None] * dy)  # discrete sum equals fn
    bound = mu * pn
    px = np.zeros((ny, nx))
    py = np.zeros((ny, nx))
    p_prev_x = np.zeros(ny)
    p_prev_y = np.zeros(ny)
    x_prev = aj.copy()
    for i in range(nx):
        dq = x_prev - x[:, i]
        xm = 0.5 * (x_prev + x[:, i])
        tx = p_prev_x - dq * (xi / l1 - y * phi / l3)
        ty = p_prev_y - dq * (eta / l2 + xm * phi / l3)
        tabs = np.hypot(tx, ty)
        fac = np.where(tabs > bound[:, i], bound[:, i] / np.where(tabs > 0, tabs, 1.0), 1.0)
        px[:, i] = tx * fac
        py[:, i] = ty * fac
        p_prev_x, p_prev_y, x_prev = px[:, i], py[:, i], x[:, i]
    da = dx[:, None] * dy
    fx = float(np.sum(px * da))
    fy = float(np.sum(py * da))
    mz = float(np.sum((x * py - y[:, None] * px) * da))
    return fx, fy, mz


@dataclass(frozen=True)
class ContactSolution:
    """Tangential solution of one patch on its strip grid (arrays of shape (ny, nx)).

    Axes: contact-plane x (rolling direction, leading edge at +a), y lateral. Units: x, y, dx
    [m], tractions px, py, pn [Pa], slip sx, sy [-] (slip velocity / rolling speed), forces on
    the wheel [N], [N m]. ``work`` is the local frictional work per unit rolled distance and
    area [N/m^2] (>= 0; zero in adhesion except the trailing-edge exit step credited to the
    last element of each strip), see :func:`_step_work`. ``slip`` is True where the element
    slips.
    """

    method: str
    fx: float
    fy: float
    mz: float
    x: np.ndarray
    y: np.ndarray
    dx: np.ndarray
    dy: float
    px: np.ndarray
    py: np.ndarray
    pn: np.ndarray
    sx: np.ndarray
    sy: np.ndarray
    slip: np.ndarray
    work: np.ndarray
    inputs: dict = field(default_factory=dict)

    @property
    def area(self) -> np.ndarray:
        """Element areas dx_j dy [m^2], shape (ny, nx)."""
        return np.broadcast_to(self.dx[:, None] * self.dy, self.px.shape)

    @property
    def adhesion_fraction(self) -> float:
        """Area fraction of the patch in adhesion [-]."""
        a = self.area
        return float(np.sum(a * (~self.slip)) / np.sum(a))


def _solution_from_maps(method: str, forces, maps, a, b, ny, inputs) -> ContactSolution:
    dy = 2.0 * b / ny
    y = -b + (np.arange(ny) + 0.5) * dy
    aj = a * np.sqrt(np.maximum(0.0, 1.0 - (y / b) ** 2))
    nx = maps.shape[2]
    return ContactSolution(
        method=method,
        fx=float(forces[0]), fy=float(forces[1]), mz=float(forces[2]),
        x=maps[MAP_X].copy(), y=np.broadcast_to(y[:, None], maps[MAP_X].shape).copy(),
        dx=2.0 * aj / nx, dy=dy,
        px=maps[MAP_PX].copy(), py=maps[MAP_PY].copy(), pn=maps[MAP_PN].copy(),
        sx=maps[MAP_SX].copy(), sy=maps[MAP_SY].copy(), slip=maps[MAP_SLIP] > 0.5,
        work=maps[MAP_WORK].copy(),
        inputs=inputs,
    )


def fastsim_solution(
    a_m: float, b_m: float, fn_n: float, g_pa: float, nu: float, mu: float,
    xi: float, eta: float, phi_per_m: float, nx: int = 20, ny: int = 20,
    elliptic_bound: bool = False,
) -> ContactSolution:
    """Validated FASTSIM call returning forces plus the adhesion/slip map, the local tractions
    and slips on the strip grid (for plots and the wear distribution). Not a hot path."""
    a, b, fn, g, v, m, x, e, p = check_patch(a_m, b_m, fn_n, g_pa, nu, mu, xi, eta, phi_per_m,
                                             nx, ny)
    nx, ny = int(nx), int(ny)
    maps = np.zeros((N_MAPS, ny, nx))
    forces = _fastsim_core(a, b, fn, g, v, m, x, e, p, nx, ny, bool(elliptic_bound), True, maps)
    method = "fastsim-elliptic" if elliptic_bound else "fastsim"
    inputs = dict(a_m=a, b_m=b, fn_n=fn, g_pa=g, nu=v, mu=m, xi=x, eta=e, phi_per_m=p,
                  nx=nx, ny=ny, elliptic_bound=bool(elliptic_bound))
    return _solution_from_maps(method, forces, maps, a, b, ny, inputs)
