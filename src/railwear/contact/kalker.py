"""Kalker's creepage coefficients and the linear theory of rolling contact.

Conventions (docs/nomenclature.md, "Creepages and creep forces"): contact-plane axes x in the
rolling direction, y lateral, n normal; semi-axis ``a`` along x, ``b`` along y; c = sqrt(a b).
Kalker's sign convention, the one CONTACT uses: creepages are the rigid slip of the wheel relative
to the rail divided by the rolling speed, and the creep force **on the wheel** opposes the slip:

    Fx = -G c^2 C11 xi
    Fy = -G c^2 (C22 eta + c C23 phi)
    Mz =  G c^3 (C23 eta - c C33 phi)

Sources: Kalker (1990) "Three-dimensional elastic bodies in rolling contact", Table E.3, as coded
in CONTACT ``src/m_hertz.f90`` subroutine ``linrol`` ([Kalker1990] [CONTACT], identical in
[ORVD]; docs/references.md). C33 is not in CONTACT; its values are Kalker's published table
as commonly reproduced and are **[unverified]** (not traced to [Kalker1990]).

Interpolation (CONTACT's scheme): the table is indexed by g = min(a/b, b/a) in two branches
(a <= b and a > b); linear interpolation in g between rows, then quadratic Lagrange interpolation
in Poisson's ratio through nu = 0, 0.25, 0.5 applied to 1/C (not to C).

Outside the table (g < 0.1) the asymptotes of ``linrol`` are used for C11, C22, C23 (a/b -> 0 and
b/a -> 0). CONTACT switches to them abruptly (a jump of up to about 5 % at g = 0.1); railwear
multiplies each asymptote by a correction that equals table/asymptote at g = 0.1 and decays
linearly to 1 at g = 0, so the coefficients are continuous at g = 0.1 (a vehicle simulation must
not see a jump) and tend to the published asymptote as g -> 0. C33 has no published asymptote
at hand; it is extrapolated below g = 0.1 with the power law through the g = 0.1 and 0.2 rows.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from railwear.errors import InputError, require_range

# --------------------------------------------------------------------------------------------
# Table E.3 (Kalker 1990). Shape (2, 10, 3): [branch, row, nu], branch 0: a <= b with
# g = a/b = 0.1 ... 1.0; branch 1: a > b with g = b/a = 0.1 ... 1.0; nu = 0, 0.25, 0.5.
# --------------------------------------------------------------------------------------------

KALKER_G_NODES = np.array([0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9, 1.0])
KALKER_NU_NODES = np.array([0.0, 0.25, 0.5])

C11_TABLE = np.array(
    [
        [  # a/b = 0.1 ... 1.0
            [2.51, 3.31, 4.85], [2.59, 3.37, 4.81], [2.68, 3.44, 4.80], [2.78, 3.53, 4.82],
            [2.88, 3.62, 4.83], [2.98, 3.72, 4.91], [3.09, 3.81, 4.97], [3.19, 3.91, 5.05],
            [3.29, 4.01, 5.12], [3.40, 4.12, 5.20],
        ],
        [  # b/a = 0.1 ... 1.0
            [10.7, 11.7, 12.9], [6.96, 7.78, 8.82], [5.57, 6.34, 7.34], [4.84, 5.57, 6.57],
            [4.37, 5.10, 6.11], [4.06, 4.78, 5.80], [3.82, 4.54, 5.58], [3.65, 4.36, 5.42],
            [3.51, 4.22, 5.30], [3.40, 4.12, 5.20],
        ],
    ]
)
C22_TABLE = np.array(
    [
        [
            [2.51, 2.52, 2.53], [2.59, 2.63, 2.66], [2.68, 2.75, 2.81], [2.78, 2.88, 2.98],
            [2.88, 3.01, 3.14], [2.98, 3.14, 3.31], [3.09, 3.28, 3.48], [3.19, 3.41, 3.65],
            [3.29, 3.54, 3.82], [3.40, 3.67, 3.98],
        ],
        [
            [10.7, 12.8, 16.0], [6.96, 8.14, 9.79], [5.57, 6.40, 7.51], [4.84, 5.48, 6.31],
            [4.37, 4.90, 5.56], [4.06, 4.50, 5.04], [3.82, 4.21, 4.67], [3.65, 3.99, 4.39],
            [3.51, 3.81, 4.16], [3.40, 3.67, 3.98],
        ],
    ]
)
C23_TABLE = np.array(
    [
        [
            [0.334, 0.473, 0.731], [0.483, 0.603, 0.809], [0.607, 0.715, 0.889],
            [0.720, 0.823, 0.977], [0.827, 0.929, 1.07], [0.930, 1.03, 1.18],
            [1.03, 1.14, 1.29], [1.13, 1.25, 1.40], [1.23, 1.36, 1.51], [1.33, 1.47, 1.63],
        ],
        [
            [12.2, 14.6, 18.0], [5.72, 6.63, 7.89], [3.79, 4.32, 5.01], [2.88, 3.24, 3.70],
            [2.35, 2.62, 2.96], [2.01, 2.23, 2.50], [1.76, 1.95, 2.18], [1.58, 1.75, 1.94],
            [1.44, 1.59, 1.77], [1.33, 1.47, 1.63],
        ],
    ]
)
#: C33 [unverified]: Kalker's table as commonly reproduced ([Kalker1990], docs/references.md).
C33_TABLE = np.array(
    [
        [
            [6.42, 8.28, 11.7], [3.46, 4.27, 5.66], [2.49, 2.96, 3.72], [2.02, 2.32, 2.77],
            [1.74, 1.93, 2.22], [1.56, 1.68, 1.86], [1.43, 1.50, 1.60], [1.34, 1.37, 1.42],
            [1.27, 1.27, 1.27], [1.21, 1.19, 1.16],
        ],
        [
            [0.795, 0.526, 0.228], [0.828, 0.601, 0.341], [0.868, 0.674, 0.446],
            [0.912, 0.747, 0.549], [0.958, 0.819, 0.650], [1.01, 0.892, 0.751],
            [1.05, 0.965, 0.852], [1.10, 1.04, 0.954], [1.16, 1.11, 1.06], [1.21, 1.19, 1.16],
        ],
    ]
)

_G_MIN_TABLE = 0.1


@njit(cache=True)
def _lagrange_inverse(c0: float, c1: float, c2: float, nu: float) -> float:
    """1 / P(nu), P the quadratic through (0, 1/c0), (0.25, 1/c1), (0.5, 1/c2) (CONTACT)."""
    inv = (
        (nu - 0.25) * (nu - 0.5) * 8.0 / c0
        - (nu - 0.5) * nu * 16.0 / c1
        + nu * (nu - 0.25) * 8.0 / c2
    )
    return 1.0 / inv


@njit(cache=True)
def _table_value(table: np.ndarray, branch: int, g: float, nu: float) -> float:
    """Linear in g between rows (0.1 <= g <= 1), then Lagrange in nu on 1/C."""
    t = 10.0 * g - 1.0
    i = int(t)
    if i > 8:
        i = 8
    if i < 0:
        i = 0
    f = t - i
    c0 = (1.0 - f) * table[branch, i, 0] + f * table[branch, i + 1, 0]
    c1 = (1.0 - f) * table[branch, i, 1] + f * table[branch, i + 1, 1]
    c2 = (1.0 - f) * table[branch, i, 2] + f * table[branch, i + 1, 2]
    return _lagrange_inverse(c0, c1, c2, nu)


@njit(cache=True)
def _asymptotes(branch: int, g: float, nu: float) -> tuple[float, float, float]:
    """Kalker/CONTACT asymptotes (``linrol``) for g -> 0: branch 0 a/b -> 0, branch 1 b/a -> 0."""
    pi = math.pi
    if branch == 0:
        c11 = pi * pi / 4.0 / (1.0 - nu)
        c22 = pi * pi / 4.0
        c23 = pi * math.sqrt(g) / 3.0 / (1.0 - nu) * (1.0 + nu * (math.log(16.0 / g) - 5.0))
    else:
        lam = math.log(16.0 / (g * g))
        ln4 = math.log(4.0)
        c11 = 2.0 * pi / (lam - 2.0 * nu) / g * (1.0 + (3.0 - ln4) / (lam - 2.0 * nu))
        den = (1.0 - nu) * lam + 2.0 * nu
        c22 = 2.0 * pi / g * (1.0 + (1.0 - nu) * (3.0 - ln4) / den) / den
        c23 = 2.0 * pi / 3.0 / g**1.5 / ((1.0 - nu) * lam - 2.0 + 4.0 * nu)
    return c11, c22, c23


@njit(cache=True)
def kalker_coefficients(a_over_b: float, nu: float) -> tuple[float, float, float, float]:
    """Kalker's creepage coefficients (C11, C22, C23, C33) [-] at ellipse ratio a/b and nu.

    a/b: semi-axis in the rolling direction over the lateral one [-] (any positive value);
    nu: Poisson's ratio [-] (0 <= nu <= 0.5). Table E.3 of Kalker (1990) with CONTACT's
    interpolation (linear in g = min(a/b, b/a), quadratic Lagrange in nu on 1/C), continuous
    asymptotes below g = 0.1 (module docstring). Compiled; no input checks (see
    :func:`check_patch`).
    """
    if a_over_b <= 1.0:
        branch = 0
        g = a_over_b
    else:
        branch = 1
        g = 1.0 / a_over_b
    if g >= _G_MIN_TABLE:
        c11 = _table_value(C11_TABLE, branch, g, nu)
        c22 = _table_value(C22_TABLE, branch, g, nu)
        c23 = _table_value(C23_TABLE, branch, g, nu)
        c33 = _table_value(C33_TABLE, branch, g, nu)
        return c11, c22, c23, c33
    # below the table: asymptote x correction, continuous at g = 0.1, -> 1 as g -> 0
    a11, a22, a23 = _asymptotes(branch, g, nu)
    e11, e22, e23 = _asymptotes(branch, _G_MIN_TABLE, nu)
    w = g / _G_MIN_TABLE
    t11 = _table_value(C11_TABLE, branch, _G_MIN_TABLE, nu)
    t22 = _table_value(C22_TABLE, branch, _G_MIN_TABLE, nu)
    t23 = _table_value(C23_TABLE, branch, _G_MIN_TABLE, nu)
    c11 = a11 * (1.0 + (t11 / e11 - 1.0) * w)
    c22 = a22 * (1.0 + (t22 / e22 - 1.0) * w)
    c23 = a23 * (1.0 + (t23 / e23 - 1.0) * w)
    q1 = _table_value(C33_TABLE, branch, 0.1, nu)
    q2 = _table_value(C33_TABLE, branch, 0.2, nu)
    expo = math.log(q2 / q1) / math.log(2.0)
    c33 = q1 * (g / 0.1) ** expo
    return c11, c22, c23, c33


def kalker_coefficients_reference(a_over_b: float, nu: float) -> tuple[float, float, float, float]:
    """Readable reference of :func:`kalker_coefficients` (NumPy interpolation, same scheme)."""
    if a_over_b <= 1.0:
        branch, g = 0, a_over_b
    else:
        branch, g = 1, 1.0 / a_over_b
    nodes = KALKER_G_NODES

    def table(tab: np.ndarray, gg: float) -> float:
        inv_at_nodes = [1.0 / np.interp(gg, nodes, tab[branch, :, k]) for k in range(3)]
        # quadratic through the three (nu, 1/C) points, evaluated at nu
        poly = np.polyfit(KALKER_NU_NODES, inv_at_nodes, 2)
        return float(1.0 / np.polyval(poly, nu))

    if g >= _G_MIN_TABLE:
        return tuple(table(t, g) for t in (C11_TABLE, C22_TABLE, C23_TABLE, C33_TABLE))
    a_now = _asymptotes.py_func(branch, g, nu)
    a_edge = _asymptotes.py_func(branch, _G_MIN_TABLE, nu)
    out = []
    for tab, an, ae in zip((C11_TABLE, C22_TABLE, C23_TABLE), a_now, a_edge, strict=True):
        ratio = table(tab, _G_MIN_TABLE) / ae
        out.append(an * (1.0 + (ratio - 1.0) * g / _G_MIN_TABLE))
    q1, q2 = table(C33_TABLE, 0.1), table(C33_TABLE, 0.2)
    out.append(q1 * (g / 0.1) ** (np.log(q2 / q1) / np.log(2.0)))
    return tuple(out)


# --------------------------------------------------------------------------------------------
# Linear theory and the flexibilities of the simplified theory
# --------------------------------------------------------------------------------------------


@njit(cache=True)
def linear_forces(
    a: float, b: float, g_mod: float, nu: float, xi: float, eta: float, phi: float
) -> tuple[float, float, float]:
    """Kalker's linear theory: creep forces on the wheel (Fx, Fy [N], Mz [N m]).

    Fx = -G c^2 C11 xi;  Fy = -G c^2 (C22 eta + c C23 phi);  Mz = G c^3 (C23 eta - c C33 phi),
    c = sqrt(a b). a, b semi-axes [m] (a in the rolling direction), g_mod shear modulus G [Pa],
    nu [-], xi, eta [-], phi [1/m]. Valid for vanishing creepage (no saturation).
    Source: Kalker (1990) [Kalker1990], Table E.3 via [CONTACT]; docs/nomenclature.md;
    docs/references.md.
    """
    c11, c22, c23, c33 = kalker_coefficients(a / b, nu)
    c2 = a * b
    c = math.sqrt(c2)
    fx = -g_mod * c2 * c11 * xi
    fy = -g_mod * c2 * (c22 * eta + c * c23 * phi)
    mz = g_mod * c2 * c * (c23 * eta - c * c33 * phi)
    return fx, fy, mz


def linear_forces_reference(
    a: float, b: float, g_mod: float, nu: float, xi: float, eta: float, phi: float
) -> tuple[float, float, float]:
    """Readable reference of :func:`linear_forces` (matrix form of the linear theory)."""
    c11, c22, c23, c33 = kalker_coefficients_reference(a / b, nu)
    c = math.sqrt(a * b)
    k = -g_mod * np.array(
        [[c**2 * c11, 0.0, 0.0], [0.0, c**2 * c22, c**3 * c23], [0.0, -(c**3) * c23, c**4 * c33]]
    )
    fx, fy, mz = k @ np.array([xi, eta, phi])
    return float(fx), float(fy), float(mz)


@njit(cache=True)
def flexibilities(a: float, b: float, g_mod: float, nu: float) -> tuple[float, float, float]:
    """Flexibilities L1, L2, L3 [m/Pa] of Kalker's simplified theory (u = L p).

    L1 = 8a/(3 C11 G), L2 = 8a/(3 C22 G), L3 = pi a sqrt(a/b)/(4 C23 G) (CONTACT ``simpflex``,
    Kalker 1982 [Kalker1982] [CONTACT]): with them the full-adhesion limit of FASTSIM reproduces
    Fx, Fy of the linear theory. Units: surface displacement [m] = L [m/Pa] x traction [Pa].
    """
    c11, c22, c23, _ = kalker_coefficients(a / b, nu)
    return flexibilities_from_coefficients(c11, c22, c23, a, b, g_mod)


@njit(cache=True)
def flexibilities_from_coefficients(
    c11: float, c22: float, c23: float, a: float, b: float, g_mod: float
) -> tuple[float, float, float]:
    """:func:`flexibilities` from already looked-up C11, C22, C23 (one table lookup per call
    in a kernel that needs both the coefficients and the flexibilities)."""
    l1 = 8.0 * a / (3.0 * c11 * g_mod)
    l2 = 8.0 * a / (3.0 * c22 * g_mod)
    l3 = math.pi * a * math.sqrt(a / b) / (4.0 * c23 * g_mod)
    return l1, l2, l3


@njit(cache=True)
def weighted_flexibility(
    l1: float, l2: float, l3: float, a: float, b: float, xi: float, eta: float, phi: float
) -> float:
    """Single flexibility L = (|xi| L1 + |eta| L2 + sqrt(ab)|phi| L3) / sqrt(xi^2+eta^2+ab phi^2).

    CONTACT FaStrip full-sliding branch ([CONTACT] ``flx_t``); L1 at zero creepage.
    """
    c = math.sqrt(a * b)
    den = math.sqrt(xi * xi + eta * eta + c * c * phi * phi)
    if den <= 0.0:
        return l1
    return (abs(xi) * l1 + abs(eta) * l2 + c * abs(phi) * l3) / den


@njit(cache=True)
def blended_flexibilities(
    a: float, b: float, fn: float, g_mod: float, nu: float, mu: float,
    xi: float, eta: float, phi: float,
) -> tuple[float, float, float, float]:
    """FASTSIM flexibilities blended from three (small creepage) to one (large creepage).

    CONTACT's M = 3 scheme (``simpflex`` in CONTACT's ``m_hertz.f90`` [CONTACT]; Vollebregt &
    Voltr 2023 [VollebregtVoltr2023]), reproduced term by term:

        L_c = (xi^2 + eta^2 + q^2) / (xi^2/L1 + eta^2/L2 + q^2/L3),  q = phi * 3 pi a/32
              (q = phi f4/f3 with f3 = 8a/3, f4 = pi a^2/4)
        f = sqrt((xi^2 + eta^2 + phi_mm^2) / (xi_ch^2 + eta_ch^2 + phi_ch,mm^2)),
        xi_ch = mu Fn/(c^2 G C11), eta_ch = mu Fn/(c^2 G C22), phi_ch = mu Fn/(c^3 G C23),
        w = min(1, f/3),  L_k <- (1 - w) L_k + w L_c.

    CONTACT works in mm and adds the spin creepage in rad/mm to the dimensionless ones in f;
    railwear does the same (phi_mm = phi * 1e-3 [1/mm]) so that its FASTSIM reproduces
    CONTACT's published results (tests/contact/test_fastsim.py). Small creepage keeps the three
    flexibilities (linear theory reproduced for combined creepages); large creepage uses one,
    so that the sliding traction opposes the rigid slip. Returns (L1, L2, L3, L) [m/Pa], L the
    single weighted flexibility of :func:`weighted_flexibility` (used for the local slip).
    """
    l1, l2, l3 = flexibilities(a, b, g_mod, nu)
    lw = weighted_flexibility(l1, l2, l3, a, b, xi, eta, phi)
    c11, c22, c23, _ = kalker_coefficients(a / b, nu)
    q = phi * 3.0 * math.pi * a / 32.0
    num = xi * xi + eta * eta + q * q
    if num <= 0.0:
        return l1, l2, l3, lw
    l_c = num / (xi * xi / l1 + eta * eta / l2 + q * q / l3)
    c2g = a * b * g_mod
    xch = mu * fn / (c2g * c11)
    ech = mu * fn / (c2g * c22)
    pch_mm = mu * fn / (c2g * math.sqrt(a * b) * c23) * 1e-3
    phi_mm = phi * 1e-3
    den = xch * xch + ech * ech + pch_mm * pch_mm
    if den <= 0.0:
        return l1, l2, l3, lw
    w = min(1.0, math.sqrt((xi * xi + eta * eta + phi_mm * phi_mm) / den) / 3.0)
    return (1.0 - w) * l1 + w * l_c, (1.0 - w) * l2 + w * l_c, (1.0 - w) * l3 + w * l_c, lw


# --------------------------------------------------------------------------------------------
# Input checks shared by the creep models (user-facing entry points, not the kernels)
# --------------------------------------------------------------------------------------------

_AXIS_HINT = "semi-axes are in metres; 6 mm is 0.006"


def check_patch(
    a_m: float,
    b_m: float,
    fn_n: float,
    g_pa: float,
    nu: float,
    mu: float,
    xi: float,
    eta: float,
    phi_per_m: float,
    nx: int | None = None,
    ny: int | None = None,
) -> tuple[float, float, float, float, float, float, float, float, float]:
    """Validate one contact patch's inputs; return them as floats or raise InputError.

    a_m, b_m in (0, 0.5] m; fn_n >= 0 N; g_pa > 0 Pa; nu in [0, 0.5]; mu > 0; creepages finite;
    grid sizes nx, ny (if given) integers in [1, 1000].
    """
    a = require_range("a_m", a_m, 0.0, 0.5, "m", lo_open=True, hint=_AXIS_HINT)
    b = require_range("b_m", b_m, 0.0, 0.5, "m", lo_open=True, hint=_AXIS_HINT)
    fn = require_range("fn_n", fn_n, 0.0, None, "N")
    g = require_range("g_pa", g_pa, 0.0, None, "Pa", lo_open=True)
    v = require_range("nu", nu, 0.0, 0.5)
    m = require_range("mu", mu, 0.0, None, lo_open=True)
    x = require_range("xi", xi)
    e = require_range("eta", eta)
    p = require_range("phi_per_m", phi_per_m, unit="1/m")
    for name, n in (("nx", nx), ("ny", ny)):
        if n is None:
            continue
        if isinstance(n, bool):
            raise InputError(f"{name}: expected an integer number of grid cells, got {n!r}")
        nv = require_range(name, n, 1, 1000)
        if int(nv) != nv:
            raise InputError(f"{name}: expected an integer number of grid cells, got {n!r}")
    return a, b, fn, g, v, m, x, e, p
