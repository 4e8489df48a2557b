"""FaStrip (railwear.contact.fastrip): limits, invariants, reference agreement, maps.

Limits: Kalker's linear theory ([Kalker1990], Table E.3) and Coulomb saturation; FaStrip's strip
theory is built so that its small-creepage limit is the linear theory for xi, eta and phi.
"""

from __future__ import annotations

import numpy as np
import pytest

from railwear.contact.fastrip import (
    _fastrip_maps,
    fastrip_forces,
    fastrip_forces_many,
    fastrip_reference,
    fastrip_solution,
)
from railwear.contact.fastsim import N_MAPS
from railwear.contact.kalker import linear_forces
from railwear.errors import InputError

G, NU, MU, FN = 8.0e10, 0.28, 0.3, 8.0e4
SHAPES = [(6e-3, 4e-3), (3e-3, 9e-3), (9e-3, 2e-3), (5e-3, 5e-3)]


def test_zero_creepage_zero_force():
    assert fastrip_forces(6e-3, 4e-3, FN, G, NU, MU, 0.0, 0.0, 0.0, 20, 20) == (0.0, 0.0, 0.0)


@pytest.mark.parametrize("a, b", SHAPES)
def test_small_creepage_reproduces_linear_theory(a, b):
    """Within 1 % of the linear theory for xi, eta, phi on 20 x 20 (the x-integrals are exact;
    the y strip sum of a_j ~ sqrt(1 - y^2/b^2) leaves ~ 0.4 %)."""
    for cr, comp in (((1e-7, 0, 0), 0), ((0, 1e-7, 0), 1), ((0, 0, 1e-5), 1)):
        got = fastrip_forces(a, b, FN, G, NU, MU, *cr, 20, 20)
        lin = linear_forces(a, b, G, NU, *cr)
        assert got[comp] == pytest.approx(lin[comp], rel=1e-2)
        assert got[1 - comp] == pytest.approx(0.0, abs=1e-9 * abs(lin[comp]))


@pytest.mark.parametrize("a, b", SHAPES)
def test_large_creepage_saturates_at_mu_fn(a, b):
    """|F| = mu Fn within 0.5 % (the y strip sum of the Hertz pressure is +0.13 % at ny = 20)."""
    for cr in ((0.5, 0.0, 0.0), (0.0, -0.5, 0.0), (0.3, 0.4, 0.0), (0.05, -0.05, 1.0)):
        fx, fy, _ = fastrip_forces(a, b, FN, G, NU, MU, *cr, 20, 20)
        assert np.hypot(fx, fy) == pytest.approx(MU * FN, rel=5e-3)


def test_forces_are_odd_in_the_creepages():
    rng = np.random.default_rng(8)
    for _ in range(10):
        cr = rng.uniform(-4e-3, 4e-3, 3) * np.array([1, 1, 500])
        f1 = np.array(fastrip_forces(6e-3, 4e-3, FN, G, NU, MU, *cr, 20, 20))
        f2 = np.array(fastrip_forces(6e-3, 4e-3, FN, G, NU, MU, *(-cr), 20, 20))
        np.testing.assert_allclose(f2, -f1, rtol=1e-12, atol=1e-9)


def test_spin_gives_lateral_force_with_linear_theory_sign():
    for phi in (0.01, 0.5, 3.0, 20.0):
        fy = fastrip_forces(6e-3, 4e-3, FN, G, NU, MU, 0.0, 0.0, phi, 20, 20)[1]
        assert fy < 0.0


def test_compiled_matches_reference():
    """Fast kernel (closed-form integrals, strips vectorised), maps kernel (strip by strip) and
    the reference (NumPy FASTSIM directions + scipy quad of the step-6 tractions) agree to
    1e-9 of the force scale (quad tolerance 1e-12; Mz compared with 1e-9 x |F| x a)."""
    rng = np.random.default_rng(13)
    maps = np.zeros((N_MAPS, 14, 12))
    cases = [rng.uniform(-5e-3, 5e-3, 3) * np.array([1, 1, 400]) for _ in range(8)]
    cases += [np.array([0.0, -6e-4, 0.6]), np.array([1e-6, 0.0, 0.0]), np.array([0.3, 0.2, 0])]
    for cr in cases:
        a, b = rng.uniform(2e-3, 9e-3, 2)
        fn = rng.uniform(1e4, 1e5)
        f = np.array(fastrip_forces(a, b, fn, G, NU, MU, *cr, 12, 14))
        m = np.array(_fastrip_maps(a, b, fn, G, NU, MU, *cr, 12, 14, True, maps))
        r = np.array(fastrip_reference(a, b, fn, G, NU, MU, *cr, 12, 14))
        scale = np.array([1.0, 1.0, a]) * max(np.hypot(f[0], f[1]), 1e-9)
        assert np.all(np.abs(f - m) <= 1e-9 * scale)
        assert np.all(np.abs(f - r) <= 1e-9 * scale)


def test_vectorised_entry_matches_scalar_calls():
    rng = np.random.default_rng(4)
    n = 40
    a, b = rng.uniform(2e-3, 9e-3, (2, n))
    xi, eta = rng.uniform(-5e-3, 5e-3, (2, n))
    phi = rng.uniform(-2, 2, n)
    one = np.ones(n)
    fx, fy, mz = fastrip_forces_many(a, b, FN * one, G * one, NU * one, MU * one, xi, eta, phi,
                                     20, 20)
    for k in range(0, n, 7):
        assert (fx[k], fy[k], mz[k]) == fastrip_forces(a[k], b[k], FN, G, NU, MU, xi[k], eta[k],
                                                       phi[k], 20, 20)


def test_solution_maps():
    sol = fastrip_solution(6e-3, 4e-3, FN, G, NU, MU, 1e-3, 5e-4, 0.3, nx=20, ny=16)
    assert np.sum(sol.px * sol.area) == pytest.approx(sol.fx, rel=1e-10)
    assert np.sum(sol.py * sol.area) == pytest.approx(sol.fy, rel=1e-10)
    assert np.sum(sol.pn * sol.area) == pytest.approx(FN, rel=5e-3)  # y strip sum of Hertz
    assert 0.05 < sol.adhesion_fraction < 0.95
    assert not sol.slip[8, 0] and sol.slip[8, -1]
    assert np.all(sol.work >= 0.0) and np.any(sol.work > 0.0)
    assert np.all(sol.work[:, :-1][~sol.slip[:, :-1]] == 0.0)  # exit step in the last cell


def test_local_work_sums_to_creep_force_dissipation():
    """Sum of the local work = -(Fx xi + Fy eta + Mz phi): rel 1e-10 without spin (exact
    identity of the per-strip normalisation); with spin 1 % (the maps' cell-centre moment
    differs slightly from the kernel's exact Mz integral)."""
    for cr, tol in (((1e-4, 0, 0), 1e-10), ((2e-3, 1e-3, 0.0), 1e-10), ((0.06, 0.08, 0.0), 1e-10),
                    ((1e-3, 5e-4, 0.3), 1e-2), ((0, 0, 2.0), 1e-2), ((-3e-3, 2e-3, -1.5), 1e-2)):
        sol = fastrip_solution(6e-3, 4e-3, FN, G, NU, MU, *cr)
        diss = -(sol.fx * cr[0] + sol.fy * cr[1] + sol.mz * cr[2])
        assert np.sum(sol.work * sol.area) == pytest.approx(diss, rel=tol)


def test_grid_convergence_20_to_40():
    """Total force change 20 x 20 -> 40 x 40 below 2 % (spin-dominated partial slip is the
    slowest case, ~1.5 %); figures in docs/creep-and-wear.md."""
    for cr in ((1e-3, 5e-4, 0.3), (4e-3, -3e-3, 0.0), (0.0, 0.0, 2.0)):
        f20 = np.hypot(*fastrip_forces(6e-3, 4e-3, FN, G, NU, MU, *cr, 20, 20)[:2])
        f40 = np.hypot(*fastrip_forces(6e-3, 4e-3, FN, G, NU, MU, *cr, 40, 40)[:2])
        assert abs(f40 - f20) / f40 < 2e-2


def test_strip_theory_full_sliding_onset():
    """Strip theory: the central strip (a_j ~ a) slides fully once d >= a, i.e. for pure xi at
    |xi*| >= 1 - nu, xi* = G 4(1-nu) C11 xi/(2 mu p0 pi^2): just above that creepage |F| is the
    full-sliding value, well below it it is not."""
    from railwear.contact.kalker import kalker_coefficients

    a, b = 6e-3, 4e-3
    c11 = kalker_coefficients(a / b, NU)[0]
    p0 = 1.5 * FN / (np.pi * a * b)
    xi_sat = 2 * MU * p0 * np.pi**2 / (4 * G * c11)
    f_hi = abs(fastrip_forces(a, b, FN, G, NU, MU, 1.01 * xi_sat, 0, 0, 20, 40)[0])
    f_full = abs(fastrip_forces(a, b, FN, G, NU, MU, 1.0, 0, 0, 20, 40)[0])
    f_lo = abs(fastrip_forces(a, b, FN, G, NU, MU, 0.5 * xi_sat, 0, 0, 20, 40)[0])
    assert f_hi == pytest.approx(f_full, rel=1e-12)
    assert f_lo < 0.95 * f_full


def test_bad_input_messages():
    with pytest.raises(InputError, match=r"b_m: -0.004 m is outside the allowed range"):
        fastrip_solution(6e-3, -4e-3, FN, G, NU, MU, 0, 0, 0)
    with pytest.raises(InputError, match=r"mu: -0.2 is outside the allowed range \(0, inf\]"):
        fastrip_solution(6e-3, 4e-3, FN, G, NU, -0.2, 0, 0, 0)
    with pytest.raises(InputError, match=r"ny: 0 is outside the allowed range \[1, 1000\]"):
        fastrip_solution(6e-3, 4e-3, FN, G, NU, MU, 0, 0, 0, ny=0)
    with pytest.raises(InputError, match=r"phi_per_m: expected a finite number in 1/m, got nan"):
        fastrip_solution(6e-3, 4e-3, FN, G, NU, MU, 0, 0, float("nan"))


def test_continuous_through_critical_spin():
    """Around |phi*| = 1 (phi ~ 0.624 /m for the CONTACT fastsim.inp patch) d_j is a 0/0 limit;
    the force must vary smoothly: Fy changes by < 1 % for a 0.5 % change of phi across it."""
    args = (8e-3, 4e-3, 82e3, 8.2e10, 0.28, 0.3, 0.0, -6.25e-4)
    lo = fastrip_forces(*args, 0.622, 40, 40)[1]
    hi = fastrip_forces(*args, 0.626, 40, 40)[1]
    assert abs(hi - lo) < 1e-2 * abs(lo)


def test_against_contact_exact_solution():
    """CONTACT examples/fastsim.ref_out case 1 (exact half-space theory; a = 8 mm, b = 4 mm,
    Fn = 82 kN, G = 82 GPa, nu = 0.28, mu = 0.3, eta = -6.25e-4, phi = 0.625 /m):
    Fy = -1.494e4 N, Mz = -48.21 N m. FaStrip is an approximate model: railwear's FaStrip
    (200 x 200) is +5.5 % on Fy and -2.3 % on Mz; the bounds 7 % / 4 % pin that model error
    (a sign or strip-theory slip in the implementation would move it far outside)."""
    fx, fy, mz = fastrip_forces(8e-3, 4e-3, 82e3, 8.2e10, 0.28, 0.3, 0.0, -6.25e-4, 0.625,
                                200, 200)
    assert fy == pytest.approx(-1.494e4, rel=0.07)
    assert mz == pytest.approx(-48.21, rel=0.04)


def test_edge_table_and_direct_path_agree():
    """nx <= 64 uses tabulated cell-edge antiderivatives, larger nx computes them: both paths
    agree with the strip-by-strip maps kernel to 1e-10 (nx = 64 and 70)."""
    for nx in (64, 70):
        maps = np.zeros((N_MAPS, 10, nx))
        cr = (1e-3, -5e-4, 0.4)
        f = np.array(fastrip_forces(6e-3, 4e-3, FN, G, NU, MU, *cr, nx, 10))
        m = np.array(_fastrip_maps(6e-3, 4e-3, FN, G, NU, MU, *cr, nx, 10, True, maps))
        np.testing.assert_allclose(f, m, rtol=1e-10, atol=1e-9)


def _spread(n, seed):
    """Random patches over the simulation's range: semi-axes 1.5-9 mm, Fn 20-100 kN, creepages
    of magnitude 1e-5..3e-2 in each direction (spin as phi sqrt(ab)), every other one without
    spin, some with one creepage zero: from full adhesion to full sliding."""
    rng = np.random.default_rng(seed)
    a, b = rng.uniform(1.5e-3, 9e-3, (2, n))
    fn = rng.uniform(2e4, 1e5, n)
    xi, eta, sp = rng.choice([-1.0, 1.0], (3, n)) * 10 ** rng.uniform(-5, np.log10(3e-2), (3, n))
    phi = sp / np.sqrt(a * b)
    phi[::2] = 0.0
    xi[1::7] = 0.0
    eta[3::11] = 0.0
    return a, b, fn, xi, eta, phi


@pytest.mark.parametrize("nx, ny", [(10, 10), (7, 13), (12, 20), (10, 33), (70, 10)])
def test_forces_kernel_matches_maps_kernel_on_random_patches(nx, ny):
    """The forces-only kernel (closed-form no-spin path, blocked march from the first slipping or
    saturating cell) against the strip-by-strip maps kernel (every cell marched): the same model
    and cells, so equal to rounding; 1e-11 of mu Fn (Mz: of mu Fn sqrt(ab)) leaves room for the
    reordered sums only. Grids: the simulation's 10 x 10, odd sizes, several blocks of strips
    (ny = 20, 33) and the computed cell edges (nx > 64)."""
    maps = np.zeros((N_MAPS, ny, nx))
    for p in zip(*_spread(150, 21), strict=True):
        a, b, fn, xi, eta, phi = (float(v) for v in p)
        f = np.array(fastrip_forces(a, b, fn, G, NU, MU, xi, eta, phi, nx, ny))
        m = np.array(_fastrip_maps(a, b, fn, G, NU, MU, xi, eta, phi, nx, ny, True, maps))
        scale = MU * fn * np.array([1.0, 1.0, np.sqrt(a * b)])
        assert np.all(np.abs(f - m) <= 1e-11 * scale), (p, f, m)


def test_no_spin_march_keeps_one_direction():
    """Without spin the FASTSIM march of a strip, saturated or not, points along -w in every
    cell (w = (xi/L1, eta/L2), or (xi, eta)/L once the first element slips): what the no-spin
    path of the forces kernel uses instead of marching. Checked on strips from full adhesion
    to full sliding, and that both flexibility branches occur."""
    from railwear.contact.fastrip import _strip_fastsim, _strip_parameters

    ex = np.empty(10)
    ey = np.empty(10)
    branches = set()
    for a, b, fn, xi, eta, _ in zip(*_spread(60, 5), strict=True):
        if xi == 0.0 and eta == 0.0:
            continue  # no traction at all
        l1, l2, l3, lw, _, pmod, *_ = _strip_parameters(a, b, fn, G, NU, MU, xi, eta, 0.0)
        for y in (-0.9 * b, -0.3 * b, 0.0, 0.55 * b):
            aj = a * np.sqrt(1.0 - (y / b) ** 2)
            w = np.array([xi / l1, eta / l2])
            first_slips = _strip_fastsim(aj, y, a, b, 10, l1, l2, l3, xi, eta, 0.0, MU, pmod,
                                         ex, ey)
            if first_slips:
                _strip_fastsim(aj, y, a, b, 10, lw, lw, lw, xi, eta, 0.0, MU, pmod, ex, ey)
                w = np.array([xi, eta]) / lw
            branches.add(first_slips)
            u = -w / np.hypot(*w)
            np.testing.assert_allclose(ex, u[0], rtol=0, atol=1e-14)
            np.testing.assert_allclose(ey, u[1], rtol=0, atol=1e-14)
    assert len(branches) == 2


def test_no_spin_path_is_the_zero_spin_limit():
    """phi = 0 takes the closed-form path, any phi != 0 the march: the two agree in the limit
    (phi = 1e-12 /m moves the forces by far less than 1e-9 of mu Fn)."""
    for a, b, fn, xi, eta, _ in zip(*_spread(40, 9), strict=True):
        f0 = np.array(fastrip_forces(a, b, fn, G, NU, MU, xi, eta, 0.0, 10, 10))
        f1 = np.array(fastrip_forces(a, b, fn, G, NU, MU, xi, eta, 1e-12, 10, 10))
        assert np.all(np.abs(f1 - f0) <= 1e-9 * MU * fn * np.array([1.0, 1.0, np.sqrt(a * b)]))


def test_pure_spin_strip_on_the_centre_line_is_continuous():
    """Pure spin (xi = eta = 0) with a strip exactly on y = 0 (ny odd): there the strip
    theory's slip N = |(xi* - phi* y/a, eta* + phi* d/a)| is 0, its direction 0/0, and d = 0
    (adhesion over the whole strip), whose traction p_y = mu p0/a (lambda - lambda')
    sqrt(a_j^2 - x^2) = mu p0/a phi* sqrt(a_j^2 - x^2) does not depend on the direction.
    lambda' = lambda - phi* must hold there too (it was set to 0, dropping the strip's lateral
    force): every kernel equals the limit xi -> 0 within 1e-7 of mu Fn."""
    args = (6e-3, 4e-3, FN, G, NU, MU)
    for nx, ny in ((10, 11), (10, 1), (20, 21)):
        at = np.array(fastrip_forces(*args, 0.0, 0.0, 0.3, nx, ny))
        near = np.array(fastrip_forces(*args, 1e-13, 0.0, 0.3, nx, ny))
        maps = np.zeros((N_MAPS, ny, nx))
        at_maps = np.array(_fastrip_maps(*args, 0.0, 0.0, 0.3, nx, ny, True, maps))
        at_ref = np.array(fastrip_reference(*args, 0.0, 0.0, 0.3, nx, ny))
        for got in (at, at_maps, at_ref):
            np.testing.assert_allclose(got, near, rtol=0, atol=1e-7 * MU * FN)
        assert abs(at[1]) > 1e-3 * MU * FN  # a real lateral force from the spin
